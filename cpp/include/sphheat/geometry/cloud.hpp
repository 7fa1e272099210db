#pragma once
/// \file cloud.hpp
/// The particle cloud of a shape: boundary particles from its surface sampler, interior particles
/// on a lattice, volumes adding up to the solid's, and a report of how good the cloud is.

#include <string>
#include <vector>

#include "sphheat/geometry/cloud_report.hpp"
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

}  // namespace sphheat
