#pragma once
/// \file theta_method.hpp
/// The implicit theta method: (I - theta dt A) T' = T + dt ((1 - theta) A T + b); theta = 1 is
/// backward Euler (first order, L-stable), theta = 0.5
/// Crank-Nicolson (second order, A-stable). With data that vary in time (SemiDiscrete::forcing)
/// the step is (I - theta dt A(t + dt)) T' = T + dt ((1 - theta) (A(t) T + b(t)) + theta b(t + dt)).
/// Rows of fixed particles are identity rows with their imposed temperature at t + dt on the right.
///
/// With a temperature-dependent forcing (radiation) each step solves
/// T' = T + dt ((1 - theta) f(t, T) + theta f(t + dt, T')), f the exact nonlinear rate, by
/// iterating (I - theta dt A(T*)) T' = T + dt ((1 - theta) f(t, T) + theta b(T*)) with A and b
/// linearised about the latest iterate T* (from T* = T): Newton's method on the face terms (the
/// edge and corner terms, products of two faces' c1, are held at T*), until
/// max abs(T' - T*) <= nonlinear_tol max abs(T'). K changes with T*, so it is refactorised every
/// iteration (cheap for the Jacobi-preconditioned BiCGSTAB, a full LU for "direct").

#include "sphheat/time/integrator.hpp"
#include "sphheat/time/linear_solve.hpp"
#include "sphheat/time/stepping.hpp"

#include <vector>

namespace sphheat {

/// For the positive scheme I - theta dt A is a non-singular M-matrix for every dt (off-diagonals
/// of A >= 0, rows summing to <= 0), so backward Euler keeps the discrete maximum principle at
/// any step. The matrix is assembled once per operator and factorised once per dt (and again
/// whenever a forcing changed A, as a convection coefficient that varies in time does); the last
/// kCacheSize factorisations are kept (least recently used dropped), so that an adaptive run,
/// whose steps the controller puts on the geometric ladder ladder_dt(), and the step-doubling
/// half steps, factorise each ladder rung once.
class ThetaIntegrator : public Integrator {
public:
    /// \throws std::invalid_argument for theta outside [0.5, 1] or an unknown linear solver.
    explicit ThetaIntegrator(IntegratorOptions options);
    /// \throws std::runtime_error (besides the linear solve's) when the radiation iteration does
    /// not converge within max_nonlinear_iterations, naming the time, the last change and tol.
    int step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) override;
    bool is_explicit_limited() const override { return false; }
    /// True for "direct" and "bicgstab_ilut", whose set-up costs many solves (measured: ILUT at
    /// dx = 0.05 about 12 solves); the Jacobi preconditioner of "bicgstab" is only the diagonal,
    /// so its adaptive steps are left free (measured: the ladder took 1.6x the backward Euler
    /// steps of a free controller on case R, dx = 0.1, to t = 2).
    /// "auto" may reach the sparse LU, so it steps on the ladder too.
    bool reuses_factorisations() const override { return options_.linear_solver != "bicgstab"; }
    void reset() override;
    void begin(SemiDiscrete& p, double first_dt) override;
    void begin_adaptive() override { any_cached_ = true; }

    /// Factorisations kept at once (an adaptive step of dt needs dt and dt / 2; the controller
    /// moves between neighbouring rungs).
    static constexpr int kCacheSize = 4;

private:
    struct Factorisation {
        double dt;
        long last_used;
        LinearSolver solver;
    };
    // Assembles A and returns a factorisation of I - theta dt A: a cached one whose dt matches
    // (to 1e-10 relative), else a new one replacing the least recently used.
    const LinearSolver& factorise_for(const SemiDiscrete& p, double dt);
    // A step with a temperature-dependent forcing (radiation): see the file comment.
    int step_nonlinear(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt);

    bool have_a_ = false;
    unsigned long a_version_ = 0;  // SemiDiscrete::operator_version of a_
    SparseRowMatrix a_;
    std::vector<Factorisation> cache_;  // at most kCacheSize
    long uses_ = 0;
    bool any_cached_ = true;  // false after begin(): only the latest factorisation is reused
    LinearSolver newton_solver_;  // radiation: refactorised at every Newton iteration (not cached)
    StepWorkspace work_;
    Eigen::VectorXd rate_, at_, rhs_, next_, zero_, b0_, b1_, base_, prev_;
};

}  // namespace sphheat
