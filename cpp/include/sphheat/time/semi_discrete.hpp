#pragma once
/// \file semi_discrete.hpp
/// The semi-discrete heat equation dT/dt = A T + b: the two-pass scheme (paper eqs. 5-6) or the
/// positive scheme's single matrix,
/// applied matrix-free over the precomputed operators, or assembled for analysis.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/operators.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

class Forcing;  // time/forcing.hpp

/// Everything a step needs, all of it precomputed:
/// grad T = g T + g0 (boundary conditions folded in), q = Lambda grad T (per axis),
/// dT/dt = (div q + Q) / (rho c) with div the plain gradient applied component-wise
/// (sum_d div.comp[d] q_d), and dT/dt = 0 at fixed (Dirichlet) particles.
/// Note the sign convention: q here is lambda grad T (the paper's), i.e. minus the heat flux vector.
struct SemiDiscrete {
    VectorOperator g;            ///< N x N per component, one shared pattern
    Points g0;                   ///< N x 3 constant part of the gradient (prescribed flux, ambient)
    VectorOperator div;          ///< N x N per component, one shared pattern
    Points lambda;               ///< N x 3 conductivities
    Eigen::VectorXd inv_rho_c;   ///< N values of 1 / (rho c)
    Eigen::VectorXd source;      ///< N volumetric heat sources Q (W/m^3)
    /// Optional damping of the "damped" scheme (empty damp_s: none):
    /// dT/dt -= damp_outer .* (S (damp_inner .* (S T))), S = pairwise_laplacian.
    SparseRowMatrix damp_s;
    Eigen::VectorXd damp_inner;  ///< N values of 1 / (V lambda_mean)
    Eigen::VectorXd damp_outer;  ///< N values of beta h^2 / (V rho c)
    /// The "positive" scheme's operator in one matrix (empty otherwise): then
    /// dT/dt = direct T + direct_b + Q / (rho c) at free particles, and g, g0, div serve only the
    /// flux output. Rows of fixed particles are empty.
    SparseRowMatrix direct;
    Eigen::VectorXd direct_b;    ///< N boundary-data terms (prescribed flux, ambient) / (rho c)
    /// Optional float32 copy of `direct` for the explicit step (storage "float32", step_kernel.hpp;
    /// empty: the step reads `direct` in double): direct's values rounded to float on its pattern,
    /// 0 on the diagonal, and the N row sums of `direct` in double. Kept in step with `direct`
    /// by refresh_float_row when a forcing changes a diagonal.
    std::vector<float> direct_f;
    Eigen::VectorXd direct_row_sum;  ///< N row sums of direct (with direct_f only)
    std::vector<char> fixed;     ///< N flags: 1 at Dirichlet particles
    Eigen::VectorXd fixed_value; ///< N imposed temperatures (used where fixed)
    int threads = 0;
    /// Data that vary in time or with the temperature (empty: none, b and A are constant).
    /// Integrators call at_stage (forcing.hpp) before each rate evaluation when it is set.
    std::shared_ptr<Forcing> forcing;
    /// Counts the changes of A made by the forcing (theta refactorises when it moves).
    unsigned long operator_version = 0;
    /// Start vector of power iterations on this problem (spectral_radius_estimate(p, iterations));
    /// empty: power_iteration_start(N). A solver working in an internal order sets it to the
    /// cloud-order start mapped in, so that estimates do not depend on that order.
    Eigen::VectorXd power_start;

    int size() const { return static_cast<int>(inv_rho_c.size()); }
};

/// Writes q = Lambda (g T + affine * g0) into `q` (N x 3, sized by the caller). Parallel over rows.
void apply_flux(const SemiDiscrete& p, const Eigen::VectorXd& t, Points& q, bool affine);

/// Writes dT/dt = (div q + affine * Q) / (rho c), 0 at fixed particles, into `out` (sized N).
void apply_divergence(const SemiDiscrete& p, const Points& q, Eigen::VectorXd& out, bool affine);

/// Subtracts the damping term from `out` at free particles (no-op without damping); `tmp` is
/// work space of N values.
void apply_damping(const SemiDiscrete& p, const Eigen::VectorXd& t, Eigen::VectorXd& tmp, Eigen::VectorXd& out);

/// Writes dT/dt = direct T + affine * (direct_b + Q / (rho c)), 0 at fixed particles, into `out`.
void apply_direct(const SemiDiscrete& p, const Eigen::VectorXd& t, Eigen::VectorXd& out, bool affine);

/// Writes dT/dt = A T + affine * b into `out` with whichever form the problem has (direct, or flux
/// then divergence then damping); `w_q` (N x 3) and `tmp` (N) are work space.
void apply_rate(const SemiDiscrete& p, const Eigen::VectorXd& t, Points& w_q, Eigen::VectorXd& tmp,
                Eigen::VectorXd& out, bool affine);

/// \returns the assembled N x N matrix A (rows of fixed particles are zero).
SparseRowMatrix assemble_matrix(const SemiDiscrete& p);
/// \returns the assembled vector b (zero at fixed particles).
Eigen::VectorXd assemble_vector(const SemiDiscrete& p);

}  // namespace sphheat
