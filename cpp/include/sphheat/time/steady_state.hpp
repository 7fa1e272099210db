#pragma once
#include <limits>
/// \file steady_state.hpp
/// The steady state of the semi-discrete problem: A T = -b, with the imposed temperatures of
/// fixed particles as identity rows, by a sparse solve (linear_solve.hpp).

#include <string>

#include <Eigen/Core>

#include "sphheat/time/semi_discrete.hpp"

namespace sphheat {

/// How the steady state is solved.
struct SteadyOptions {
    /// Normwise backward error |K T - r|_inf / (|K|_inf |T|_inf + |r|_inf) the linear solve must reach.
    double tol = 1e-12;
    /// "auto" (BiCGSTAB-Jacobi, then BiCGSTAB-ILUT, then sparse LU with refinement, until one
    /// reaches tol), or one alone: "bicgstab", "bicgstab_ilut" or "direct" (linear_solve.hpp).
    std::string linear_solver = "auto";
    int max_iterations = 5000;              ///< BiCGSTAB budget
    bool has_reference = false;             ///< a reference level is given (all-flux problems only)
    double reference = 0.0;                 ///< heat-weighted mean temperature sum C T / sum C for it
    /// With a temperature-dependent condition (radiation): iterate the linearisation until
    /// max_i abs(T_new - T_old) <= nonlinear_tol max_i abs(T_new).
    double nonlinear_tol = 1e-9;
    int max_nonlinear_iterations = 100;     ///< linearisations solved before it is an error
    /// All-flux problems: the particle whose equation is replaced by the level (an index of the
    /// problem's order), and the number that messages give it (-1: the same index).
    int pinned = 0;
    int pinned_label = -1;
};

/// What the solve did.
struct SteadyReport {
    int iterations = 0;         ///< BiCGSTAB iterations, summed over the stages tried (1 for the direct solver)
    double residual = 0.0;      ///< backward error of the linear solve (SteadyOptions::tol)
    std::string linear_solver;  ///< the solver that reached tol: "bicgstab", "bicgstab_ilut" or "direct"
    double rate_residual = 0.0; ///< max_i |(A T + b)_i| at the solution (K/s), over all particles
    bool level_fixed = false;   ///< true for an all-flux problem solved at the reference level
    /// All-flux problems: z_p abs(rate_p) at the pinned particle over sum_{i != p} z_i abs(rate_i)
    /// (plus a round-off floor; at most 1 when balanced), z the conserved heat capacities; above 10
    /// the solve refuses. With C for z when that is <= 1 (z is then not solved) or z's solve failed
    /// (refused above 100). 0 for other problems.
    double drift_ratio = 0.0;
    int nonlinear_iterations = 0;  ///< linearisations solved (0 for a linear problem)
    /// Positive scheme (Solver::solve_steady): the net heat input at the solution, W: the boundary
    /// heat rates of every patch (Solver::boundary_heat_rate) plus the sources, weighted by the
    /// conserved volumes; NaN otherwise.
    double net_heat_input = std::numeric_limits<double>::quiet_NaN();
    /// Positive scheme: the discrete balance at the solution, sum_i y_i (rho c)_i (A T + b)_i in W
    /// (y the conserved volumes): the rate at which the conserved heat content changes, which
    /// equals net_heat_input to round-off; NaN otherwise.
    double heat_balance = std::numeric_limits<double>::quiet_NaN();
    /// Positive scheme: why net_heat_input and heat_balance could not be given (the conserved
    /// volumes were refused, e.g. a one-way stencil graph); empty when they were. The solution
    /// itself does not depend on them.
    std::string balance_unavailable;
};

/// The heat capacities that the scheme conserves when A 1 = 0 (every boundary a prescribed flux):
/// the left null vector z of A (z^T A = 0; positive, and unique up to scale for a connected
/// cloud), scaled so that sum z = sum heat_capacity (J/K, N values); for a cloud of several bodies
/// that share no stencil entry, per body (its connected component), each scaled to its own heat
/// capacity. Then d/dt z^T T = z^T b
/// exactly: for a positive scheme z differs from heat_capacity, its stencils not being symmetric.
/// Solved (transposed, K^T) with options.linear_solver to a relative residual of 1e-11 whatever options.tol,
/// the equation of particle options.pinned replaced (as in the steady solve).
/// \throws std::invalid_argument for a non-square `a`, a heat_capacity of the wrong size, options.pinned
/// out of range or heat_capacity[pinned] zero or not finite, and when K's factorisation fails or z is not
/// positive (the cloud is not one connected body: its directed stencil graph is not strongly connected);
/// std::runtime_error when the iterative solve does not converge.
Eigen::VectorXd conserved_heat_capacities(const SparseRowMatrix& a, const Eigen::VectorXd& heat_capacity,
                                          const SteadyOptions& options);

/// Solves A T = -b into `t` (N values; its input is the iterative solver's start).
///
/// When no particle is fixed and A 1 = 0 (every boundary a prescribed flux, no convection), A is
/// singular: with a net heat input P = sum_i z_i b_i != 0 (z the conserved heat capacities above,
/// from C_i = V_i rho_i c_i, N values) no steady state exists; with P = 0 the level is undetermined and is set
/// by options.reference (the equation of particle options.pinned is dropped, then T shifted so that its
/// C-weighted mean is the reference). Existence is decided after that solve from the drift left at the
/// pinned particle (SteadyReport::drift_ratio); z is solved only when that drift is above the noise.
/// \throws std::invalid_argument for those two cases (the first naming the z-weighted mean rise z^T b / sum z in K/s), or for a reference
/// given to a problem whose level the boundary data fix; std::runtime_error when the solve does
/// not converge.
SteadyReport solve_steady(const SemiDiscrete& p, const Eigen::VectorXd& heat_capacity, const SteadyOptions& options,
                          Eigen::VectorXd& t);

/// As above, for a problem that may carry a forcing (forcing.hpp): without a temperature-dependent
/// one it is the linear solve at the data of `time`; with one (radiation) the linearisation is
/// iterated (Newton on the face terms), starting from Forcing::stiffest(t) (from above, where
/// T^4's convexity makes the iterates fall monotonically for radiation alone), each linear solve
/// started from the last iterate, until max abs(T_new - T_old) <= options.nonlinear_tol max abs(T_new).
/// rate_residual is then that of the nonlinear rate.
/// \throws as above, and std::runtime_error when the iteration does not converge in
/// options.max_nonlinear_iterations (naming the last change) or an iterate is negative at a
/// radiating particle.
SteadyReport solve_steady(SemiDiscrete& p, const Eigen::VectorXd& heat_capacity, const SteadyOptions& options,
                          Eigen::VectorXd& t, double time);

}  // namespace sphheat
