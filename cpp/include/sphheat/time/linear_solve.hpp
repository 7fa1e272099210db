#pragma once
/// \file linear_solve.hpp
/// Sparse linear solves K x = r for the implicit integrators and the steady state: BiCGSTAB with a
/// diagonal (Jacobi) or an incomplete-LU (ILUT) preconditioner, or a sparse LU factorisation
/// (Eigen::SparseLU), each set up once per matrix and reused.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "sphheat/types.hpp"

namespace sphheat {

/// Iterations and residual of one solve.
struct SolveReport {
    int iterations = 0;     ///< BiCGSTAB iterations (1 for the direct solver)
    double residual = 0.0;  ///< |K x - r| / |r| reached
};

/// A factorised sparse matrix K (N x N) and its solver.
class LinearSolver {
public:
    /// \param method "bicgstab" (diagonal preconditioner), "bicgstab_ilut" or "direct".
    /// \param tol relative residual a solve must reach; max_iterations the BiCGSTAB budget.
    /// \throws std::invalid_argument for an unknown method.
    LinearSolver(std::string method, double tol, int max_iterations);
    ~LinearSolver();
    LinearSolver(LinearSolver&&) noexcept;
    LinearSolver& operator=(LinearSolver&&) noexcept;

    /// Factorises K (square). \throws std::runtime_error if the factorisation fails (`what` names
    /// the problem in the message).
    void factorise(const SparseRowMatrix& k, const std::string& what);
    /// Solves K x = r, starting BiCGSTAB from the given x.
    /// \throws std::runtime_error naming `what`, the iterations and the residual when the
    /// tolerance is not reached.
    SolveReport solve(const Eigen::VectorXd& r, Eigen::VectorXd& x, const std::string& what) const;
    /// Solves K^T x = r to relative residual `tol`, starting BiCGSTAB from the given x: the direct
    /// solver reuses K's factorisation (SparseLU's transpose view); the iterative ones run BiCGSTAB
    /// on K^T with their preconditioner built afresh for K^T (diagonal: no cost; ILUT: a second
    /// incomplete factorisation).
    /// \throws std::runtime_error naming `what`, the iterations and the residual when `tol` is not
    /// reached (the advice then names max_iterations and 'direct', not the solver's tol).
    SolveReport solve_transposed(const Eigen::VectorXd& r, Eigen::VectorXd& x, const std::string& what, double tol) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string method_;
    double tol_;
    int max_iterations_;
};

/// \returns true for the names LinearSolver accepts.
bool is_linear_solver(const std::string& method);

}  // namespace sphheat
