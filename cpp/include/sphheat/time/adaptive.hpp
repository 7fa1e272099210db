#pragma once
/// \file adaptive.hpp
/// Adaptive step control by step doubling: each step of dt is compared with two steps of dt / 2
/// of the same integrator; their difference estimates the local error.

#include <functional>

#include <Eigen/Core>

#include "sphheat/time/integrator.hpp"

namespace sphheat {

/// Tolerances and limits of the controller.
struct AdaptiveOptions {
    double rtol = 1e-3;     ///< relative tolerance on each temperature
    double atol = 1e-6;     ///< absolute tolerance (K)
    double dt_initial = 0;  ///< first trial step (0: (t_end - t) / 100)
    double dt_max = 0;      ///< largest step (0: none; the Solver passes stable_dt() for euler and rk2)
};

/// What the controller did.
struct AdaptiveReport {
    long accepted = 0;   ///< steps accepted
    long rejected = 0;   ///< steps rejected and retried with a smaller dt
    double last_dt = 0;  ///< the last accepted step
    double next_dt = 0;  ///< the step the controller would try next
};

/// Advances `t` from `time` to `t_end` with steps chosen so that the step-doubling estimate
/// |T(dt/2, dt/2) - T(dt)| / (2^p - 1), p the integrator's order, stays within
/// atol + rtol |T| at every particle (max norm). The more accurate two-half-step result is kept
/// (local extrapolation is not applied). `after_step(time)` runs after each accepted step; a false
/// return stops there.
/// \throws std::invalid_argument for bad tolerances; std::runtime_error when dt falls below
/// 1e-12 (t_end - time) or a temperature becomes non-finite (naming the particle index).
AdaptiveReport advance_adaptive(Integrator& integrator, SemiDiscrete& p, double& time, Eigen::VectorXd& t,
                                double t_end, const AdaptiveOptions& options,
                                const std::function<bool(double)>& after_step);

/// \returns the order of the named integrator (euler 1, rk2 2, rkl2 2, theta 1 or 2 for 0.5).
int integrator_order(const IntegratorOptions& options);

}  // namespace sphheat
