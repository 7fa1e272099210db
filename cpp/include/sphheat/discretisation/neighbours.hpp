#pragma once
/// \file neighbours.hpp
/// Fixed-radius neighbour search (linked cells) and its brute-force oracle.

#include <vector>

#include "sphheat/types.hpp"

namespace sphheat {

/// Neighbours in compressed-row form: the neighbours of particle i are
/// indices[offsets[i] .. offsets[i+1]), in increasing index, never i itself.
struct NeighbourList {
    std::vector<int> offsets;  ///< N + 1
    std::vector<int> indices;  ///< sum of the counts
    /// \returns the number of neighbours of particle i.
    int count(int i) const { return offsets[static_cast<size_t>(i) + 1] - offsets[static_cast<size_t>(i)]; }
    /// \returns N.
    int size() const { return static_cast<int>(offsets.size()) - 1; }
};

/// \returns every pair with distance strictly below `radius` (a point exactly at the radius is
/// excluded, as the kernel vanishes there), found with a cell list in O(N). Coincident points are
/// neighbours of each other. Parallel over particles with `threads` threads; the result does not
/// depend on the thread count.
/// \throws std::invalid_argument when radius is not finite and positive.
NeighbourList find_neighbours(const Points& positions, double radius, int threads = 0);

/// \returns the lists of find_neighbours for the particles flagged in `query` (N flags), empty lists
/// for the others: the same neighbours, in the same order, from the same cell-list search.
/// \throws std::invalid_argument for a bad radius or a flag count other than N.
NeighbourList find_neighbours_of(const Points& positions, const std::vector<char>& query, double radius,
                                 int threads = 0);

/// \returns the same list as find_neighbours by testing all N^2 pairs (the test oracle).
NeighbourList find_neighbours_brute_force(const Points& positions, double radius);

}  // namespace sphheat
