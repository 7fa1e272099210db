#pragma once
/// \file surface_fill.hpp
/// The interior lattice of a closed triangle surface: lattice points at spacing dx inside the
/// solid and at least a given distance from its surface.

#include "sphheat/geometry/surface_mesh.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// \returns the points lower + (i, j, k) dx (lower = the surface's bounding-box minimum) that lie
/// inside the closed, outward-wound `mesh` and at distance >= clearance from it, ordered with z
/// fastest, then y, then x.
/// Inside is decided by ray parity along each lattice line parallel to z (the crossings found
/// through a 2-D bucket grid of the triangles' xy extents; the line is moved by 1e-7 dx off
/// the lattice so that it misses edges and vertices that lie exactly on lattice lines); points
/// whose crossing distance along the line is >= clearance are tested against the triangles of a
/// 3-D bucket grid (cells of size dx holding the triangles within clearance), the narrow band.
/// Lines run in parallel over `threads` (0: default), each writing its own points; the result does
/// not depend on the thread count.
/// With `origin`, the lattice is origin + (i, j, k) dx instead (the nodes within the surface's
/// bounding box); with box_lo / box_hi, only nodes inside that box are made.
/// \throws std::invalid_argument when dx <= 0, clearance < 0, or the lattice would exceed 2e9 points.
Points fill_surface_interior(const SurfaceMesh& mesh, double dx, double clearance, int threads = 0,
                             const Eigen::Vector3d* origin = nullptr, const Eigen::Vector3d* box_lo = nullptr,
                             const Eigen::Vector3d* box_hi = nullptr);

/// \returns the distance from p to triangle (a, b, c).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

}  // namespace sphheat
