#pragma once
/// \file linear_solve.hpp
/// Sparse linear solves K x = r for the implicit integrators and the steady state: BiCGSTAB with a
/// diagonal (Jacobi) or an incomplete-LU (ILUT) preconditioner, a sparse LU factorisation
/// (Eigen::SparseLU) with iterative refinement, or "auto", the chain of the three from the cheap
/// to the robust; each set up once per matrix and reused. A solve has converged when its normwise
/// backward error |K x - r|_inf / (|K|_inf |x|_inf + |r|_inf) is at most tol.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "sphheat/types.hpp"

namespace sphheat {

/// Iterations and residual of one solve.
struct SolveReport {
    int iterations = 0;     ///< BiCGSTAB iterations, summed over the stages "auto" tried (1 for the direct solver)
    double residual = 0.0;  ///< backward error |K x - r|_inf / (|K|_inf |x|_inf + |r|_inf) reached
    int refinements = 0;    ///< iterative-refinement steps after the direct solve
    std::string method;     ///< the solver that reached tol: "bicgstab", "bicgstab_ilut" or "direct"
};

/// \returns the normwise backward error |K x - r|_inf / (|K|_inf |x|_inf + |r|_inf) of x, with
/// k_norm = |K|_inf (the largest absolute row sum); 0 when x and r are zero, infinity for a
/// non-finite x.
double backward_error(const SparseRowMatrix& k, double k_norm, const Eigen::VectorXd& x, const Eigen::VectorXd& r);

/// A factorised sparse matrix K (N x N) and its solver.
class LinearSolver {
public:
    /// \param method "auto" (BiCGSTAB with the diagonal preconditioner, then with ILUT, then sparse
    /// LU with refinement, each from the best iterate so far, until one reaches tol), or one of
    /// them alone: "bicgstab" (diagonal preconditioner), "bicgstab_ilut" or "direct".
    /// \param tol backward error a solve must reach (in (0, 1); double precision reaches ~1e-16
    /// with the direct solver); max_iterations the BiCGSTAB budget of one solve, per stage.
    /// \throws std::invalid_argument for an unknown method.
    LinearSolver(std::string method, double tol, int max_iterations);
    ~LinearSolver();
    LinearSolver(LinearSolver&&) noexcept;
    LinearSolver& operator=(LinearSolver&&) noexcept;

    /// Factorises K (square): sets up the chosen solver, or the first stage of "auto" (the later
    /// ones when a solve first needs them). \throws std::runtime_error if the factorisation fails
    /// (`what` names the problem in the message).
    void factorise(const SparseRowMatrix& k, const std::string& what);
    /// Solves K x = r, starting BiCGSTAB from the given x (N values; another size or a non-finite
    /// entry starts from 0). BiCGSTAB runs in rounds of 200 iterations from the best iterate and
    /// stops when three rounds in a row do not halve the backward error; "auto" then moves to its
    /// next stage, and after a stage has failed once later solves with this K start past it.
    /// \throws std::runtime_error naming `what`, the solvers tried, their iterations and backward
    /// errors when tol is not reached.
    SolveReport solve(const Eigen::VectorXd& r, Eigen::VectorXd& x, const std::string& what) const;
    /// Solves K^T x = r to relative residual |K^T x - r|_2 / |r|_2 <= `tol`, starting BiCGSTAB from
    /// the given x: "direct" and "auto" use K's sparse LU (SparseLU's transpose view, made now if
    /// needed) with iterative refinement; the iterative ones run BiCGSTAB
    /// on K^T with their preconditioner built afresh for K^T (diagonal: no cost; ILUT: a second
    /// incomplete factorisation).
    /// \throws std::runtime_error naming `what`, the iterations and the residual when `tol` is not
    /// reached (the advice then names max_iterations and 'direct', not the solver's tol).
    SolveReport solve_transposed(const Eigen::VectorXd& r, Eigen::VectorXd& x, const std::string& what, double tol) const;

private:
    void set_up(int stage) const;  // stage 0 Jacobi, 1 ILUT, 2 LU; made once per factorise()
    SolveReport solve_stage(int stage, const Eigen::VectorXd& r, Eigen::VectorXd& x) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string method_;
    double tol_;
    int max_iterations_;
};

/// \returns true for the names LinearSolver accepts.
bool is_linear_solver(const std::string& method);

}  // namespace sphheat
