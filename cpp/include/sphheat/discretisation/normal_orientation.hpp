#pragma once
/// \file normal_orientation.hpp
/// The check that user-given boundary normals point out of the solid.

#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/geometry/particles.hpp"

namespace sphheat {

/// Checks that the boundary normals of `particles` point outward, as the Solver's general
/// constructor does for normals it cannot trust by construction (ParticleSet::normals_oriented()
/// false). Two local signals are combined, per membership (particle i, patch p, normal n):
/// - the side: the neighbours within `nb` that witness solid (interior particles, and boundary
///   particles j with x_i on the inner side of each of j's normals) must lie on the inner side of
///   n, weighted by solid angle, over those within 45 degrees of the normal line (ahead of or
///   behind the face) and nearer than the nearest boundary particle there that faces i (x_i on
///   the outer side of one of its normals: the far side of a hole, a gap or a concave edge, past
///   which the solid is not i's): sum_j n . (x_j - x_i) / |x_j - x_i|^3 < 0. This holds at
///   concave edges, across small holes and gaps and in walls too thin for interior particles;
/// - the agreement: most neighbours on patch p carry a normal for p with n . n_j > 0.
/// A membership is refused when both fail (a single flipped normal), and a patch when the side
/// fails at more than half of its memberships (a patch given inward normals: its normals then
/// agree with one another).
/// \param nb neighbour lists of the particles (any radius of a few spacings; the Solver's 2h).
/// \param threads OpenMP threads (the result does not depend on them).
/// \throws std::invalid_argument naming the normal, the particle (its source_index and
/// position) and the patch.
void check_outward_normals(const ParticleSet& particles, const NeighbourList& nb, int threads);

}  // namespace sphheat
