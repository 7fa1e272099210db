#pragma once
/// \file cloud.hpp
/// The particle cloud of a shape: boundary particles from its surface sampler, interior particles
/// on a lattice, volumes adding up to the solid's, and a report of how good the cloud is.

#include <string>
#include <vector>

#include "sphheat/geometry/particles.hpp"
#include "sphheat/geometry/shape.hpp"

namespace sphheat {

/// Options of make_cloud.
struct CloudOptions {
    /// Interior lattice nodes closer to the surface than interior_depth * dx are left out
    /// (dimensionless, > 0).
    double interior_depth = 0.5;
    /// Two particles closer than min_spacing * dx make the shape a sliver too thin for the
    /// spacing: an error (dimensionless, >= 0).
    double min_spacing = 0.4;
    int threads = 0;  ///< 0: OMP_NUM_THREADS, else 2
};

/// Figures of merit of a cloud.
struct CloudReport {
    double dx = 0.0;
    int interior = 0, faces = 0, edges = 0, corners = 0;  ///< particles by feature kind
    std::vector<int> per_patch;  ///< particles on each patch (P entries, edge particles counted on each)
    double volume = 0.0;         ///< the solid's volume (exact, or integrated: see volume_exact)
    bool volume_exact = true;
    double volume_sum = 0.0;     ///< sum of the particle volumes
    double relative_volume_error = 0.0;  ///< (volume_sum - volume) / volume
    double smallest_spacing = 0.0;       ///< over dx
    int closest[2] = {-1, -1};           ///< the closest pair
    /// \returns a few lines for `sphheat check` and users: counts per class and patch, volume
    /// check, smallest spacing.
    std::string text(const std::vector<std::string>& patch_names) const;
};

/// A cloud and its report; feature[i] is the FeatureKind of boundary particle i, 255 inside.
struct ShapeCloud {
    ParticleSet particles;
    CloudReport report;
    std::vector<std::uint8_t> feature;
};

/// \returns the cloud of `shape` at spacing dx: boundary particles first (corners, edges,
/// faces), then interior ones in lattice order. Patches that get no particle are dropped.
/// Interior particles carry a lattice cell (dx^3); the boundary ones share the rest of the
/// volume (lattice_fill.hpp), the volume being the shape's exact one or, for CSG, its integral
/// at volume_resolution(shape, dx).
/// \throws std::invalid_argument when dx exceeds the smallest extent of the shape, when no
/// lattice node lies inside, or when two particles are closer than options.min_spacing dx (a
/// sliver thinner than the spacing), naming the particles and their positions.
ShapeCloud make_cloud(const Shape& shape, double dx, const CloudOptions& options = {});

/// \returns the cell size of the CSG volume integral: max(dx / 32, largest extent / 2048).
double volume_resolution(const Shape& shape, double dx);

/// \returns the report of any cloud against a reference volume (<= 0: unknown, no volume
/// check); features are counted from the membership counts (1 face, 2 edge, >= 3 corner).
CloudReport report_cloud(const ParticleSet& particles, double dx, double volume, bool volume_exact = true);

}  // namespace sphheat
