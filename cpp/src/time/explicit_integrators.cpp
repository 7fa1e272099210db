#include "sphheat/time/explicit_integrators.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sphheat/parallel.hpp"
#include "sphheat/time/forcing.hpp"
#include "sphheat/time/stability.hpp"
#include "sphheat/time/step_kernel.hpp"

namespace sphheat {

namespace {

void ensure(Eigen::VectorXd& v, int n) {
    if (v.size() != n) v.resize(n);
}

void ensure(StepWorkspace& w, int n) {
    if (w.next.size() != n) w = StepWorkspace(n);
}

// \returns the first non-finite entry of t, or -1 (serial: a min-reduction of indices is exact,
// but this keeps the scan trivially deterministic).
int first_non_finite(const Eigen::VectorXd& t) {
    for (int i = 0; i < t.size(); ++i)
        if (!std::isfinite(t[i])) return i;
    return -1;
}

}  // namespace

int EulerIntegrator::step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) {
    ensure(work_, p.size());
    stats_.steps += 1;
    stats_.rate_evaluations += 1;
    stats_.stages = 1;
    at_stage(p, time, t);
    const int bad = euler_step(p, t, work_, dt);
    // The imposed temperatures of the new time (a no-op without forcing).
    at_stage(p, time + dt, t);
    return bad;
}

int Rk2Integrator::step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) {
    const int n = p.size();
    ensure(work_, n);
    ensure(k1_, n);
    ensure(k2_, n);
    ensure(y_, n);
    // Stage times t and t + dt; with imposed temperatures g(stage time) this is Heun's method on
    // the free particles' ODE, whose b(t) carries g (see at_stage).
    at_stage(p, time, t);
    if (has_fused_kernel(p)) {
        // One pass a stage (step_kernel.hpp): the same arithmetic as the two-pass form below.
        fused_rate_update(p, t, k1_, dt, y_);
        at_stage(p, time + dt, y_);
        fused_heun_finish(p, y_, k1_, dt, t);
    } else {
        apply_rate(p, t, work_.q, work_.tmp, k1_, true);
        const int threads = resolve_thread_count(p.threads);
#pragma omp parallel for schedule(static) num_threads(threads)
        for (int i = 0; i < n; ++i) y_[i] = t[i] + dt * k1_[i];
        at_stage(p, time + dt, y_);
        apply_rate(p, y_, work_.q, work_.tmp, k2_, true);
#pragma omp parallel for schedule(static) num_threads(threads)
        for (int i = 0; i < n; ++i)
            t[i] = p.fixed[static_cast<size_t>(i)] ? p.fixed_value[i] : t[i] + 0.5 * dt * (k1_[i] + k2_[i]);
    }
    stats_.steps += 1;
    stats_.rate_evaluations += 2;
    stats_.stages = 2;
    return first_non_finite(t);
}

int Rkl2Integrator::stages_for(double dt, double rho) {
    // Stable for dt rho <= (s^2 + s - 2) / 2 (the stability polynomial a_s + b_s T_s(1 + w1 z)
    // stays in [-1, 1] for z in [-2 / w1, 0], w1 = 4 / (s^2 + s - 2)).
    const double r = dt * rho;
    int s = static_cast<int>(std::ceil(0.5 * (-1.0 + std::sqrt(9.0 + 8.0 * r))));
    while (0.5 * (static_cast<double>(s) * s + s - 2.0) < r) ++s;  // guard the rounding of the root
    return std::max(s, 2);
}

int Rkl2Integrator::step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) {
    const int n = p.size();
    if (nonlinear(p)) {
        // Radiation: the stage count must cover the stiffest linearisation the step can meet,
        // A about max(T, ambient) (Forcing::stiffest); one extra pass over A per step.
        Eigen::VectorXd hot = p.forcing->stiffest(time, t);
        at_stage(p, time, hot);
        rho_ = gershgorin_radius(p);
        if (p.forcing->changes_operator()) {
            at_stage(p, time + dt, hot);
            rho_ = std::max(rho_, gershgorin_radius(p));
        }
        at_stage(p, time, t);
    } else if (p.forcing && p.forcing->changes_operator()) {
        // A varies: bound its spectral radius at both ends of the step (A is affine in alpha per
        // row but for the edge terms, so the ends bound it up to the breakpoints of a table).
        at_stage(p, time + dt, t);
        const double end = gershgorin_radius(p);
        at_stage(p, time, t);
        rho_ = std::max(end, gershgorin_radius(p));
    } else {
        at_stage(p, time, t);
        if (rho_ < 0.0) rho_ = spectral_radius_with_margin(p);
    }
    ensure(work_, n);
    for (Eigen::VectorXd* v : {&y0_, &f0_, &y1_, &y2_, &f_}) ensure(*v, n);
    const int s = stages_for(dt, rho_);
    const double sd = static_cast<double>(s);
    // Coefficients of Meyer, Balsara & Aslam (2014), eqs. 16-17: b_j = (j^2 + j - 2) / (2 j (j + 1))
    // for j >= 2, b_0 = b_1 = b_2 = 1/3, a_j = 1 - b_j, w1 = 4 / (s^2 + s - 2).
    std::vector<double> b(static_cast<size_t>(s) + 1);
    for (int j = 0; j <= s; ++j) {
        const double jd = j;
        b[static_cast<size_t>(j)] = j < 2 ? 1.0 / 3.0 : (jd * jd + jd - 2.0) / (2.0 * jd * (jd + 1.0));
    }
    const double w1 = 4.0 / (sd * sd + sd - 2.0);
    const int threads = resolve_thread_count(p.threads);

    y0_ = t;
    const double mu1 = b[1] * w1;
    const bool fused = has_fused_kernel(p);  // one pass a stage (step_kernel.hpp), same arithmetic
    if (fused) {
        fused_rate_update(p, y0_, f0_, mu1 * dt, y1_);
    } else {
        apply_rate(p, y0_, work_.q, work_.tmp, f0_, true);
#pragma omp parallel for schedule(static) num_threads(threads)
        for (int i = 0; i < n; ++i) y1_[i] = y0_[i] + mu1 * dt * f0_[i];
    }
    // y2_ holds Y_{j-2}, y1_ Y_{j-1}; the new stage is written into y2_ and the roles swapped.
    y2_ = y0_;
    // Stage times c_j dt: the recursion applied to dy/dt = 1, c_0 = 0, c_1 = mu~_1.
    double c_prev = 0.0, c_last = mu1;
    for (int j = 2; j <= s; ++j) {
        const double jd = j;
        const size_t k = static_cast<size_t>(j);
        const double mu = (2.0 * jd - 1.0) / jd * b[k] / b[k - 1];
        const double nu = -(jd - 1.0) / jd * b[k] / b[k - 2];
        const double mut = mu * w1;
        const double gat = -(1.0 - b[k - 1]) * mut;
        at_stage(p, time + c_last * dt, y1_);
        if (fused) {
            fused_rkl2_stage(p, y1_, y2_, y0_, f0_, mu, nu, mut, gat, dt);
        } else {
            apply_rate(p, y1_, work_.q, work_.tmp, f_, true);
#pragma omp parallel for schedule(static) num_threads(threads)
            for (int i = 0; i < n; ++i)
                y2_[i] = mu * y1_[i] + nu * y2_[i] + (1.0 - mu - nu) * y0_[i] + mut * dt * f_[i] + gat * dt * f0_[i];
        }
        y1_.swap(y2_);
        const double c = mu * c_last + nu * c_prev + mut + gat;
        c_prev = c_last;
        c_last = c;
    }
    // The imposed temperatures of the new time (a no-op without forcing; c_s = 1 up to round-off).
    at_stage(p, time + dt, y1_);
    // Rates vanish at fixed particles, so every stage keeps their values; set them exactly.
    for (int i = 0; i < n; ++i) t[i] = p.fixed[static_cast<size_t>(i)] ? p.fixed_value[i] : y1_[i];
    stats_.steps += 1;
    stats_.rate_evaluations += s;
    stats_.stages = s;
    return first_non_finite(t);
}

}  // namespace sphheat
