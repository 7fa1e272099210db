#pragma once
/// \file stepping.hpp
/// Time integration of the semi-discrete problem: forward Euler (the paper's). Its step limits
/// are in stability.hpp.

#include <Eigen/Core>

#include "sphheat/time/semi_discrete.hpp"

namespace sphheat {

/// Work arrays of a step, sized once so a step allocates nothing.
struct StepWorkspace {
    Points q;              ///< N x 3 flux lambda grad T
    Eigen::VectorXd next;  ///< N temperatures at the new time
    Eigen::VectorXd tmp;   ///< N values of work space for the damping term
    explicit StepWorkspace(int n = 0) : q(n, 3), next(n), tmp(n) {}
};

/// Advances `t` by one forward Euler step of length dt: T <- T + dt (A T + b), then the imposed
/// temperatures at fixed particles. One fused pass over the positive scheme's matrix
/// (fused_euler, step_kernel.hpp: rate, update and fixed rows together; float32 values when
/// p.direct_f is set), or apply_rate then an update pass over the paper's operators; no allocation.
/// \returns the index of the first particle whose new temperature is not finite, or -1
/// (the state is then left at the new, non-finite values for inspection).
int euler_step(const SemiDiscrete& p, Eigen::VectorXd& t, StepWorkspace& w, double dt);

}  // namespace sphheat
