#pragma once
/// \file integrator.hpp
/// The interface of a time integrator over the semi-discrete problem dT/dt = A T + b, and the
/// factory that builds one by name ("euler", "rk2", "rkl2", "theta").

#include <limits>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "sphheat/time/semi_discrete.hpp"

namespace sphheat {

/// How a time integrator is chosen and tuned. The linear-solver fields serve only "theta".
struct IntegratorOptions {
    std::string name = "euler";             ///< "euler" (default), "rk2", "rkl2" or "theta"
    double theta = 1.0;                     ///< theta method: 1 backward Euler, 0.5 Crank-Nicolson; in [0.5, 1]
    /// "auto" (BiCGSTAB-Jacobi, then BiCGSTAB-ILUT, then sparse LU with refinement, until one reaches
    /// tol), or one alone: "bicgstab", "bicgstab_ilut" or "direct" (linear_solve.hpp)
    std::string linear_solver = "auto";
    /// normwise backward error |K x - r|_inf / (|K|_inf |x|_inf + |r|_inf) a linear solve must reach
    double tol = 1e-12;
    int max_iterations = 1000;              ///< iterations a BiCGSTAB solve may take before it is an error
    /// theta with a temperature-dependent condition (radiation): each step iterates the
    /// linearisation about its latest iterate until max_i abs(T_new - T_old) <= nonlinear_tol max_i abs(T_new).
    double nonlinear_tol = 1e-9;
    int max_nonlinear_iterations = 50;      ///< iterations a step may take before it is an error

    bool operator==(const IntegratorOptions& o) const {
        return name == o.name && theta == o.theta && linear_solver == o.linear_solver && tol == o.tol &&
               max_iterations == o.max_iterations && nonlinear_tol == o.nonlinear_tol &&
               max_nonlinear_iterations == o.max_nonlinear_iterations;
    }
    bool operator!=(const IntegratorOptions& o) const { return !(*this == o); }
};

/// Counters of an integrator since it was built (or since the operator last changed for the
/// factorisation count).
struct IntegratorStats {
    long steps = 0;                 ///< steps taken
    long rate_evaluations = 0;      ///< products A T (+ b), the cost unit of explicit integrators
    int stages = 0;                 ///< stages of the last rkl2 step (1 for euler, 2 for rk2)
    long linear_solves = 0;         ///< sparse solves (theta)
    long linear_iterations = 0;     ///< BiCGSTAB iterations summed over all solves
    int max_linear_iterations = 0;  ///< largest iteration count of one solve
    double max_linear_residual = 0.0;  ///< largest backward error reached by a solve (IntegratorOptions::tol)
    long factorisations = 0;        ///< LU or incomplete-LU factorisations (once per operator and dt)
    long nonlinear_iterations = 0;  ///< theta with radiation: linearisations solved, summed over steps
    int max_nonlinear_iterations = 0;  ///< largest count of one step
};

/// One integrator of dT/dt = A T + b(t) (SemiDiscrete), with the imposed temperatures of fixed
/// (Dirichlet) particles held at every stage. A problem with a forcing (forcing.hpp) is brought to
/// every stage's time and temperatures (at_stage) before its rate evaluation. Implementations own their work arrays and any
/// factorisation, reused while the operator and dt stay the same. Results do not depend on the
/// thread count.
class Integrator {
public:
    explicit Integrator(IntegratorOptions options) : options_(std::move(options)) {}
    virtual ~Integrator() = default;

    /// Advances `t` (N temperatures at time `time`) by one step of length dt.
    /// \returns the first particle whose new temperature is not finite, or -1.
    /// \throws std::runtime_error when a linear solve does not converge.
    virtual int step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) = 0;
    /// \returns true when dt is bounded by the forward Euler limit (euler, rk2).
    virtual bool is_explicit_limited() const = 0;
    /// \returns true when the integrator keeps work per step length (a factorisation), so that
    /// adaptive steps should come from a small set of dts (AdaptiveOptions::ladder).
    virtual bool reuses_factorisations() const { return false; }
    /// Drops everything derived from the operator (call after the problem changed).
    virtual void reset() {}
    /// Called before a sequence of steps whose first step has length `first_dt`: prepares what
    /// that step would (the theta factorisation), so that a sequence resumed midway, whose first
    /// step differs from it by round-off, still uses the very same factorisation.
    virtual void begin(SemiDiscrete& p, double first_dt) { (void)p; (void)first_dt; }
    /// Called before a sequence of adaptive steps (advance_adaptive): the theta method then reuses
    /// any cached factorisation whose dt matches, where after begin() it reuses only the latest
    /// (so that fixed-dt runs take the factorisations they took before the cache, bit for bit).
    virtual void begin_adaptive() {}

    const IntegratorOptions& options() const { return options_; }
    const IntegratorStats& stats() const { return stats_; }

protected:
    IntegratorOptions options_;
    IntegratorStats stats_;
};

/// \returns the integrator named by options.name.
/// \throws std::invalid_argument for an unknown name, theta outside [0.5, 1], an unknown linear
/// solver, tol or nonlinear_tol not in (0, 1), or max_iterations or max_nonlinear_iterations < 1.
std::unique_ptr<Integrator> make_integrator(const IntegratorOptions& options);

}  // namespace sphheat
