#pragma once
/// \file curve_order.hpp
/// Particle orders that keep neighbours close in memory: a Morton (Z-order) curve over a grid of
/// cubic cells. Used to reorder a cloud before a solver is built (see docs/performance.md,
/// "Locality") and to cut a cloud into contiguous pieces for a distributed run.

#include <vector>

#include "sphheat/types.hpp"

namespace sphheat {

/// \returns the permutation p (N entries) that lists the particles along a Morton curve over cubic
/// cells of side `cell` anchored at the cloud's lower corner (21 bits an axis), particles of one
/// cell in increasing index: particle k of the reordered cloud is particle p[k]. Deterministic.
/// With cell = 2h (the neighbour search's cells) a row's neighbours lie in its own and the
/// adjacent cells.
/// \throws std::invalid_argument when cell is not finite and positive, or the cloud spans more
/// than 2^21 cells on an axis (naming the axis).
std::vector<int> morton_order(const Points& positions, double cell);

}  // namespace sphheat
