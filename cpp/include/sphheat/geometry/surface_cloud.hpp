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
    /// Vertices closer than this times the bounding-box diagonal are merged (>= 0; 0: bit-equal only).
    double weld_tolerance = 1e-7;
    /// "union": shells that intersect or touch are united into one body; "keep": each stays a
    /// body of its own (the overlap is given to the body of lower id).
    std::string bodies = "union";
};

/// \returns the cloud of the solids bounded by `mesh` at spacing dx (see surface_sampling.hpp
/// for the boundary particles and surface_fill.hpp for the interior lattice, whose origin is the
/// surface's bounding-box minimum). Boundary particles come first, then interior ones. Interior
/// particles get dx^3; the boundary particles share the rest of the enclosed volume in proportion
/// to their inside fraction, so the volumes add up to the mesh's volume.
/// The mesh is checked and oriented first (check_and_orient; a flip is reported in
/// report->warnings). Each shell is sampled on its own; disjoint shells are separate bodies whose
/// patch names get the prefix "bodyK." (K from 1) when there are several; shells nested in
/// another are cavities of its body. Shells that overlap or touch are united (options.bodies):
/// lattice points inside any of them, boundary particles of each kept only outside the others
/// by the clearance; the overlap volume (counted on a lattice of dx / 4 inside two shells) is
/// taken off the body's volume and given in a warning. The particles' body ids are set. When `report` is given it is filled (summarise_cloud, plus the boundary
/// volume scale, feature edge count and time per stage).
/// \throws std::invalid_argument for a bad surface (see check_and_orient), dx <= 0, dx larger
/// than the part's thinnest bounding-box extent, a part too small to hold its interior lattice,
/// a part thinner than 0.3 dx somewhere (naming the two particles that come that close), two
/// bodies closer than 0.3 dx, or an unknown options.bodies.
ParticleSet make_surface_cloud(SurfaceMesh mesh, double dx, const SurfaceCloudOptions& options = {},
                               CloudReport* report = nullptr);

/// \returns make_surface_cloud(read_surface(path, options.scale), dx, options, report).
ParticleSet read_surface_cloud(const std::string& path, double dx, const SurfaceCloudOptions& options = {},
                               CloudReport* report = nullptr);

}  // namespace sphheat
