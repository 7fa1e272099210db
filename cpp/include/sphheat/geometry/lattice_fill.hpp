#pragma once
/// \file lattice_fill.hpp
/// Filling a solid given by a signed distance: interior particles on a lattice, and the volumes
/// of the boundary particles so that all volumes add up to the solid's volume. Shared by every
/// generator (analytic shapes, triangulated surfaces).

#include <functional>

#include <Eigen/Core>

#include "sphheat/types.hpp"

namespace sphheat {

/// Signed distance to a solid's surface: < 0 inside, > 0 outside, 0 on it. It need not be the
/// exact distance, but |d(p)| must not exceed it (1-Lipschitz, as min/max of exact distances
/// are). Length unit of the inputs; must be safe to call from several threads at once.
using SignedDistance = std::function<double(const Eigen::Vector3d&)>;

/// A lattice origin + (i, j, k) * step, 0 <= (i, j, k) < count.
struct Lattice {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    Eigen::Vector3d step = Eigen::Vector3d::Ones();  ///< spacing per axis (length, > 0)
    Eigen::Array3i count = Eigen::Array3i::Zero();
    /// \returns the node (i, j, k).
    Eigen::Vector3d node(int i, int j, int k) const {
        return origin + Eigen::Vector3d(i * step[0], j * step[1], k * step[2]);
    }
    /// \returns the volume of one cell, step_x step_y step_z.
    double cell_volume() const { return step.prod(); }
};

/// \returns a cubic lattice of spacing dx, centred on the box [lower, upper] and covering it with
/// one node to spare on every side. \throws std::invalid_argument for dx <= 0 or more than 2e9
/// nodes (naming dx and the count).
Lattice centred_lattice(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double dx);

/// \returns the N x 3 nodes p of `lattice` with sdf(p) <= -min_depth (the interior particles),
/// in lattice order (x fastest). OpenMP over lattice layers; identical for any thread count.
Points fill_interior(const SignedDistance& sdf, const Lattice& lattice, double min_depth, int threads = 0);

/// Volumes of the boundary particles (B x 3 `boundary`), given that every interior particle
/// carries one lattice cell (`n_interior` cells of lattice.cell_volume()): the part of the solid
/// not covered by the interior particles' cells (each cell centred on its node) goes to the
/// nearest boundary particle, measured by the midpoint rule on `sub`^3 sub-cells of each lattice
/// cell near the surface; the shares are then scaled to add up to
/// `total_volume - n_interior * cell_volume`, so that the whole cloud has volume `total_volume`.
/// A boundary particle that no sub-cell reaches gets a tenth of the mean share (before scaling),
/// so that no volume is zero.
/// \returns B volumes (length^3, > 0); `scale`, when given, receives the factor applied to the
/// measured shares (near 1 when the boundary sampling density is right; CloudReport::boundary_volume_scale).
/// \throws std::invalid_argument when the interior cells alone reach total_volume (the solid is
/// too thin for the lattice, naming both volumes) or when there are no boundary particles.
Eigen::VectorXd boundary_volumes(const SignedDistance& sdf, const Lattice& lattice, const Points& interior,
                                 const Points& boundary, double total_volume, int sub = 4, int threads = 0, double* scale = nullptr);

/// \returns the volume {sdf < 0} inside [lower, upper] by adaptive subdivision: a cube whose
/// centre is farther from the surface than its half diagonal is wholly in or out; the others are
/// split down to side `resolution`, where the midpoint rule is used (error of order
/// area * resolution^2 / curvature radius). OpenMP over the top cells, summed in a fixed order.
double integrate_volume(const SignedDistance& sdf, const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                        double resolution, int threads = 0);

}  // namespace sphheat
