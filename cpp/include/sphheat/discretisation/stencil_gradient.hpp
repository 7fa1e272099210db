#pragma once
/// \file stencil_gradient.hpp
/// The gradient the positive scheme reports (its flux output), evaluated on output only from the
/// stencils it already has: no operator is built or stored.
///
/// At a particle i with a stencil (weights w_ij >= 0, PositiveLaplacian::weights), grad T_i is the
/// weighted least-squares fit g minimising sum_j w_ij (T_j - T_i - g . x_ji)^2, subject to the
/// face conditions n'_m . g = kappa_m of its ghost memberships m (one at a face, two or three at an
/// edge or corner; nearly parallel ones, |n'_a . n'_b| > 0.9, count once):
///
///     g = g_u + M^{-1} N (N^T M^{-1} N)^{-1} (kappa - N^T g_u),   g_u = M^{-1} sum_j w_ij (T_j - T_i) x_ji,
///
/// with M = sum_j w_ij x_ji x_ji^T (= 2 Lambda_i wherever the stencil meets every second moment).
/// Exact for linear fields that meet the conditions; the conditions hold to round-off. Particles
/// without a stencil (Dirichlet) take the paper's plain gradient (eqs. 3-4), as in the paper.

#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/operators.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// \returns grad T (N x 3) as described in the file comment.
/// \param weights N x N stencil weights (rows of particles without a stencil empty).
/// \param ghost_normal M x 3 unit constraint directions n'_m of the ghost memberships (zero rows
/// for memberships without a ghost), ParticleSet membership order.
/// \param kappa M values: the right-hand sides kappa_m of the ghosts at the current temperatures.
/// \param t N temperatures.
/// Parallel over particles, each writing its own row: bit-identical for any thread count.
/// \throws std::invalid_argument naming the particle when its fit is degenerate (moment matrix
/// with reciprocal condition below 1e-8), or when the sizes do not match.
Points stencil_gradient(const StencilContext& ctx, const SparseRowMatrix& weights, const Points& ghost_normal,
                        const Eigen::VectorXd& kappa, const Eigen::VectorXd& t, int threads = 0);

}  // namespace sphheat
