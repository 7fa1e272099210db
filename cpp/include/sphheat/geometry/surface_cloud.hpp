#pragma once
/// \file surface_cloud.hpp
/// A particle cloud from a closed triangle surface: check, features and patches, boundary
/// particles, interior lattice, volumes.

#include <string>

#include "sphheat/geometry/cloud_report.hpp"
#include "sphheat/geometry/particles.hpp"
#include "sphheat/geometry/surface_mesh.hpp"

namespace sphheat {

/// Options of the surface cloud generator.
struct SurfaceCloudOptions {
    double feature_angle = 30.0;  ///< degrees: a dihedral angle above this is a sharp edge
    double scale = 1.0;           ///< multiplies the file's coordinates (e.g. 1e-3 for mm -> m)
    double clearance = 0.5;       ///< interior lattice points keep clearance * dx from the surface
    int threads = 0;              ///< 0: default thread count
};

/// \returns the cloud of the solid bounded by `mesh` at spacing dx (see surface_sampling.hpp
/// for the boundary particles and surface_fill.hpp for the interior lattice, whose origin is the
/// surface's bounding-box minimum). Boundary particles come first, then interior ones. Interior
/// particles get dx^3; the boundary particles share the rest of the enclosed volume in proportion
/// to their inside fraction, so the volumes add up to the mesh's volume.
/// The mesh is checked and oriented first (check_and_orient; a flip is reported in
/// report->warnings). When `report` is given it is filled (summarise_cloud, plus the boundary
/// volume scale, feature edge count and time per stage).
/// \throws std::invalid_argument for a bad surface (see check_and_orient), dx <= 0, dx larger
/// than the part's thinnest bounding-box extent, a part too small to hold its interior lattice,
/// or a part thinner than 0.3 dx somewhere (naming the two particles that come that close).
ParticleSet make_surface_cloud(SurfaceMesh mesh, double dx, const SurfaceCloudOptions& options = {},
                               CloudReport* report = nullptr);

/// \returns make_surface_cloud(read_surface(path, options.scale), dx, options, report).
ParticleSet read_surface_cloud(const std::string& path, double dx, const SurfaceCloudOptions& options = {},
                               CloudReport* report = nullptr);

}  // namespace sphheat
