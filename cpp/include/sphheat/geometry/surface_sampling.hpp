#pragma once
/// \file surface_sampling.hpp
/// Boundary particles on a triangle surface: corners fixed, patch-boundary edges sampled at
/// spacing dx, then the faces at about dx (a square lattice on flat patches, random sequential
/// (Poisson-disk) sampling on curved ones).

#include <vector>

#include <Eigen/Core>

#include "sphheat/geometry/mesh_features.hpp"

namespace sphheat {

/// Boundary particles with their patch memberships, grouped by particle.
struct SurfaceSamples {
    std::vector<Eigen::Vector3d> position;  ///< Nb positions on the surface
    /// Nb: the fraction of a small ball around the particle that lies inside the solid
    /// (1/2 on a face, interior dihedral / 2 pi on an edge, interior solid angle / 4 pi at a corner).
    std::vector<double> inside_fraction;
    std::vector<int> begin;                 ///< Nb + 1 offsets into patch and normal
    std::vector<int> patch;                 ///< memberships: patch id
    std::vector<Eigen::Vector3d> normal;    ///< memberships: outward unit normal of that patch
    int n_corner = 0, n_edge = 0, n_face = 0;  ///< particles placed at corners, on edges, on faces
};

/// \returns the boundary particles of the oriented surface `mesh` with its `edges` and `patches`.
/// Corners are particles at their vertex on every patch that meets there (the patch's vertex
/// normal each). Each chain of patch-boundary edges between corners (or closed loop) of length L
/// gets round(L / dx) equal steps, each point on both patches, with the normals of the two
/// triangles of its mesh edge. Face candidates (flat patches: a square lattice of step dx in the patch's plane,
/// started at one of its corners and aligned with an edge there; curved patches: 12 random points
/// per dx^2, fixed seed) are accepted in turn when no accepted particle lies closer than
/// 0.7 dx (flat) or 0.8 dx (curved), particles on facing walls (normals more than 120 degrees
/// apart) excepted; an accepted curved-face particle gets the interpolated vertex normal.
/// Deterministic; serial.
SurfaceSamples sample_surface(const SurfaceMesh& mesh, const MeshEdges& edges, const SurfacePatches& patches, double dx);

}  // namespace sphheat
