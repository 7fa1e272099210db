#pragma once
/// \file stability.hpp
/// Time-step limits of forward Euler on the semi-discrete problem dT/dt = A T + b.
///
/// Two limits, one provable and one estimated:
/// - gershgorin_dt: for a Metzler A (a_ij >= 0 for j != i) with row sums sum_j a_ij <= 0, as the
///   positive scheme assembles it, every step with dt <= 1 / max_i |a_ii| keeps the maximum
///   principle. Proof: I + dt A is then entry-wise non-negative (its diagonal 1 - dt |a_ii| >= 0,
///   its off-diagonal dt a_ij >= 0) with row sums 1 + dt sum_j a_ij <= 1, so
///   ||I + dt A||_inf <= 1: no perturbation grows in the max norm at any step, and each new
///   temperature is a convex combination (weights summing to at most 1) of the old ones plus
///   dt b. The same bound holds for the spectrum: ||A||_inf = max_i (|a_ii| + sum_{j!=i} a_ij)
///   <= 2 max_i |a_ii|, so rho(A) <= 2 max_i |a_ii| and dt = 2 / (2 max_i |a_ii|) is the same
///   number. Free: one pass over the diagonal and the row sums.
/// - spectral_radius_estimate: power iteration on A (any scheme); 2 / rho(A) is the asymptotic
///   limit of a real-dominated spectrum. It is an estimate, not a bound.

#include <vector>

#include "sphheat/time/semi_discrete.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// \returns 1 / max_i |a_ii| over the rows of `a` not flagged in `fixed` (N flags; empty means
/// none is fixed), the forward Euler step that provably keeps the maximum principle (see the file
/// comment); infinite when every free diagonal is 0.
/// \throws std::invalid_argument when `a` is not square, has a negative off-diagonal entry or a
/// row sum above round-off (4 eps of the row's absolute sum) in a free row, naming the row: the
/// bound does not hold for such a matrix.
double gershgorin_dt(const SparseRowMatrix& a, const std::vector<char>& fixed);

/// \returns an estimate of the spectral radius of A by power iteration (`iterations` products,
/// from a fixed pseudo-random start, so the estimate is reproducible). It approaches rho(A) from
/// below.
double spectral_radius_estimate(const SemiDiscrete& p, int iterations = 60);
/// As above from the start vector `start` (N values, not all zero), e.g. power_iteration_start(N)
/// laid out in another particle order.
double spectral_radius_estimate(const SemiDiscrete& p, const Eigen::VectorXd& start, int iterations = 60);
/// \returns the fixed start of the power iteration (N values in [-0.5, 0.5), a 64-bit linear
/// congruential sequence with components in every mode).
Eigen::VectorXd power_iteration_start(int n);

/// \returns a provable bound on the spectral radius of `a`: the largest absolute row sum
/// max_i sum_j |a_ij| (Gershgorin). For the positive scheme's A it equals 2 max |A_ii|.
double gershgorin_radius(const SparseRowMatrix& a);

/// \returns the spectral radius an explicit step may assume: min(1.05 spectral_radius_estimate(p),
/// gershgorin_radius(p)), the power-iteration estimate with the 5 % margin Solver::stable_dt()
/// takes (the estimate approaches rho from below, measured 0.6-1.9 % low), never above the
/// provable bound. For the positive scheme 2 / it is stable_dt(). Costs 60 products with A.
double spectral_radius_with_margin(const SemiDiscrete& p);

/// \returns gershgorin_radius of the problem's A: its assembled matrix when it has one (the
/// positive scheme, no copy), else assemble_matrix(p).
double gershgorin_radius(const SemiDiscrete& p);

}  // namespace sphheat
