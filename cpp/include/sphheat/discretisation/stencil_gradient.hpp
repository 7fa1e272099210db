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

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/operators.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// The fit with everything that does not depend on T factored once, for repeated outputs.
/// Written out, the fit is linear in the right-hand sides:
///
///     g = P rhs + C kappa_sel,   rhs = sum_j w_ij (T_j - T_i) x_ji,
///     P = M^{-1} - Z N^T M^{-1},  C = Z = M^{-1} N (N^T M^{-1} N)^{-1},
///
/// so a particle keeps P (3 x 3), C (3 x 3, unused columns zero) and the memberships whose kappa
/// C multiplies; each output then costs one pass over the stencil (3 multiply-adds a neighbour)
/// and two 3 x 3 products a particle, instead of a moment matrix, its factorisation, a condition
/// check and the constraint solve. About 157 B a particle. Equal to the direct fit to round-off
/// (tests/cpp/test_output.cpp keeps the direct fit as its reference and checks it).
struct StencilGradientFit {
    std::vector<Eigen::Matrix3d> p;           ///< N: the projected inverse of the moment matrix
    std::vector<Eigen::Matrix3d> c;           ///< N: columns for the kept face conditions (zero when unused)
    std::vector<std::array<int, 3>> member;   ///< N: membership index of each column of c, -1 when unused
    std::vector<std::uint8_t> plain;          ///< N: 1 where the row has no stencil (kernel weights over the neighbours)
};

/// \returns the factors of the fit for these stencils and ghost normals.
/// \param weights N x N stencil weights (rows of particles without a stencil empty).
/// \param ghost_normal M x 3 unit constraint directions n'_m of the ghost memberships (zero rows
/// for memberships without a ghost), ParticleSet membership order.
/// Parallel over particles: bit-identical for any thread count.
/// \throws std::invalid_argument naming the particle when its fit is degenerate (moment matrix
/// with reciprocal condition below 1e-8), or when the sizes do not match.
StencilGradientFit factor_stencil_gradient(const StencilContext& ctx, const SparseRowMatrix& weights, const Points& ghost_normal,
                                           int threads = 0);

/// \returns grad T (N x 3) from the factors: the fit of the file comment, to round-off.
/// \param kappa M values: the right-hand sides kappa_m of the ghosts at the current temperatures.
/// \param t N temperatures. `weights` must be the matrix the factors were made from. Bit-identical for any
/// thread count. \throws std::invalid_argument when the sizes do not match.
Points apply_stencil_gradient(const StencilGradientFit& fit, const StencilContext& ctx, const SparseRowMatrix& weights,
                              const Eigen::VectorXd& kappa, const Eigen::VectorXd& t, int threads = 0);

}  // namespace sphheat
