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

namespace sphheat {

/// For the positive scheme I - theta dt A is a non-singular M-matrix for every dt (off-diagonals
/// of A >= 0, rows summing to <= 0), so backward Euler keeps the discrete maximum principle at
/// any step. The matrix is assembled once per operator and factorised once per dt (and again
/// whenever a forcing changed A, as a convection coefficient that varies in time does).
class ThetaIntegrator : public Integrator {
public:
    /// \throws std::invalid_argument for theta outside [0.5, 1] or an unknown linear solver.
    explicit ThetaIntegrator(IntegratorOptions options);
    /// \throws std::runtime_error (besides the linear solve's) when the radiation iteration does
    /// not converge within max_nonlinear_iterations, naming the time, the last change and tol.
    int step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) override;
    bool is_explicit_limited() const override { return false; }
    void reset() override;
    void begin(SemiDiscrete& p, double first_dt) override;

private:
    // Assembles A and factorises I - theta dt A unless the factorisation in place has this dt
    // (to 1e-10 relative).
    void factorise_for(const SemiDiscrete& p, double dt);
    // A step with a temperature-dependent forcing (radiation): see the file comment.
    int step_nonlinear(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt);

    bool have_a_ = false;
    unsigned long a_version_ = 0;  // SemiDiscrete::operator_version of a_
    SparseRowMatrix a_;
    double factor_dt_ = -1.0;  // dt of the current factorisation (< 0: none)
    LinearSolver solver_;
    StepWorkspace work_;
    Eigen::VectorXd rate_, at_, rhs_, next_, zero_, b0_, b1_, base_, prev_;
};

}  // namespace sphheat
