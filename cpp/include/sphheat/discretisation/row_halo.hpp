#pragma once
/// \file row_halo.hpp
/// A set of rows and the halo their stencils need, found without a global neighbour list: the
/// first step of assembling the rows one process owns (positive_rows.hpp).

#include <vector>

#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// Rows (particles whose stencils are wanted) and their halo (the other particles within the
/// search radius of a row), numbered locally in increasing global id.
struct RowHalo {
    /// L global ids of the local particles, increasing: the rows and their halo.
    std::vector<int> local_to_global;
    /// L flags: 1 for a row, 0 for a halo particle.
    std::vector<char> is_row;
    /// R local ids of the rows, in the order they were given.
    std::vector<int> row_local;
    /// Over the L local particles: each row's neighbours in local ids, increasing (the particles
    /// find_neighbours finds on the whole cloud, in the same order); empty lists for halo particles.
    NeighbourList neighbours;
};

/// \returns the rows' halo. Only the particles in the rows' bounding box widened by `radius` are
/// searched (one pass over the positions selects them; a cell-list search from the rows follows), so
/// the work and memory scale with the rows and their halo, not with N (beyond that one pass).
/// \param positions N x 3, the whole cloud (the only global input).
/// \param rows R distinct particle ids in [0, N), in any order.
/// \param radius the neighbour radius (the kernel's support, 2h), as for find_neighbours.
/// \throws std::invalid_argument for no rows, a row out of range or repeated (naming it), or a bad radius.
RowHalo find_row_halo(const Points& positions, const std::vector<int>& rows, double radius, int threads = 0);

}  // namespace sphheat
