#pragma once
/// \file explicit_integrators.hpp
/// Matrix-free integrators: forward Euler (the paper's), Heun's second-order Runge-Kutta, and
/// second-order Runge-Kutta-Legendre super-time-stepping (RKL2, Meyer, Balsara & Aslam,
/// J. Comput. Phys. 257 (2014) 594-626).

#include "sphheat/time/integrator.hpp"
#include "sphheat/time/stepping.hpp"

namespace sphheat {

/// T <- T + dt (A T + b): first order, stable for dt <= stable_dt().
class EulerIntegrator : public Integrator {
public:
    using Integrator::Integrator;
    int step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) override;
    bool is_explicit_limited() const override { return true; }

private:
    StepWorkspace work_;
};

/// Heun: k1 = f(T), k2 = f(T + dt k1), T <- T + dt (k1 + k2) / 2. Second order; on the real
/// axis its stability interval is forward Euler's, so dt <= stable_dt().
class Rk2Integrator : public Integrator {
public:
    using Integrator::Integrator;
    int step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) override;
    bool is_explicit_limited() const override { return true; }

private:
    StepWorkspace work_;
    Eigen::VectorXd k1_, k2_, y_;
};

/// RKL2 super-time-stepping: s stages of a Legendre-polynomial recursion give a second-order,
/// matrix-free step stable for dt <= (s^2 + s - 2) / (2 rho) with rho >= rho(A) real-axis
/// spectral radius. s is chosen per step from dt and rho, s >= 2. While A is fixed, rho =
/// spectral_radius_with_margin() (the power-iteration estimate with stable_dt()'s 5 % margin, capped
/// by the Gershgorin bound max_i sum_j |A_ij|; computed once per operator): on the positive scheme's
/// case R the Gershgorin bound is 1.86x the estimate, so this takes about sqrt(1.86) = 1.36x fewer
/// stages. When a forcing changes A (an alpha table, radiation), rho is the provable Gershgorin bound,
/// recomputed every step: on A linearised about Forcing::stiffest of the step's initial temperatures
/// (radiation), at both ends of the step when data also vary in time.
class Rkl2Integrator : public Integrator {
public:
    using Integrator::Integrator;
    int step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) override;
    bool is_explicit_limited() const override { return false; }
    void reset() override { rho_ = -1.0; }
    /// \returns the stage count for a step of dt under the spectral bound rho (>= 2).
    static int stages_for(double dt, double rho);

private:
    double rho_ = -1.0;  // < 0: not computed for this operator yet
    StepWorkspace work_;
    Eigen::VectorXd y0_, f0_, y1_, y2_, f_;
};

}  // namespace sphheat
