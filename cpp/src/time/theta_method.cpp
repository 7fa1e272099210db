#include "sphheat/time/theta_method.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sphheat/parallel.hpp"
#include "sphheat/time/forcing.hpp"

namespace sphheat {

namespace {

IntegratorOptions checked(IntegratorOptions o) {
    if (!(o.theta >= 0.5 && o.theta <= 1.0)) {
        std::ostringstream s;
        s << "theta = " << o.theta << " must be in [0.5, 1] (1 backward Euler, 0.5 Crank-Nicolson; below 0.5 the method "
             "is only conditionally stable: use an explicit integrator)";
        throw std::invalid_argument(s.str());
    }
    return o;
}

}  // namespace

ThetaIntegrator::ThetaIntegrator(IntegratorOptions options)
    : Integrator(checked(std::move(options))),
      newton_solver_(options_.linear_solver, options_.tol, options_.max_iterations) {}  // refuses a bad method now

void ThetaIntegrator::reset() {
    have_a_ = false;
    a_ = SparseRowMatrix();
    cache_.clear();
}

void ThetaIntegrator::begin(SemiDiscrete& p, double first_dt) {
    // A fixed-dt sequence reuses only the latest factorisation, as the integrator did before it
    // had a cache: a second advance whose dt differs from an older cached one by round-off then
    // factorises that dt anew, and its results stay bit for bit what they were.
    any_cached_ = false;
    // A nonlinear step factorises per iteration: nothing to prepare.
    if (!nonlinear(p)) factorise_for(p, first_dt);
}

const LinearSolver& ThetaIntegrator::factorise_for(const SemiDiscrete& p, double dt) {
    const int n = p.size();
    const double theta = options_.theta;
    // A forcing that changed A (operator_version moved) makes the assembled A stale.
    if (!have_a_ || a_version_ != p.operator_version) {
        a_ = assemble_matrix(p);  // rows of fixed particles are zero
        have_a_ = true;
        cache_.clear();
        a_version_ = p.operator_version;
    }
    ++uses_;
    // Steps of one advance differ from dt by round-off (t0 + k dt - t_prev): those reuse the
    // factorisation; the mismatch in K is then of the order of the round-off itself. A lookup
    // depends only on the dt asked for and the cache's dts, so a resumed run that meets the same
    // dts uses factorisations of the same dts (each one a deterministic function of its dt).
    for (Factorisation& f : cache_) {
        if (!any_cached_ && f.last_used != uses_ - 1) continue;  // only the latest
        // Adaptive steps (on the ladder) match exactly: a near-rung last step t_end - t then gets
        // its own factorisation in both an uninterrupted and a resumed run, which start with
        // different caches, so the two stay equal bit for bit.
        const bool same = any_cached_ ? dt == f.dt : std::abs(dt - f.dt) <= 1e-10 * dt;
        if (same) {
            f.last_used = uses_;
            return f.solver;
        }
    }
    // K = I - theta dt A: fixed particles get identity rows (their A rows are zero).
    SparseRowMatrix k = (-theta * dt) * a_;
    SparseRowMatrix id(n, n);
    id.setIdentity();
    k += id;
    LinearSolver solver(options_.linear_solver, options_.tol, options_.max_iterations);
    solver.factorise(k, "theta step");
    stats_.factorisations += 1;
    // A fixed-dt sequence can only reuse the latest: keep no older factorisation (memory).
    if (!any_cached_) cache_.clear();
    if (static_cast<int>(cache_.size()) < kCacheSize) {
        cache_.push_back(Factorisation{dt, uses_, std::move(solver)});
        return cache_.back().solver;
    }
    auto lru = std::min_element(cache_.begin(), cache_.end(),
                                [](const Factorisation& a, const Factorisation& b) { return a.last_used < b.last_used; });
    *lru = Factorisation{dt, uses_, std::move(solver)};
    return lru->solver;
}

int ThetaIntegrator::step(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) {
    if (nonlinear(p)) return step_nonlinear(p, time, t, dt);
    const int n = p.size();
    const double theta = options_.theta;
    const LinearSolver* solver = nullptr;
    if (work_.next.size() != n) work_ = StepWorkspace(n);
    for (Eigen::VectorXd* v : {&rate_, &at_, &rhs_}) if (v->size() != n) v->resize(n);
    const int threads = resolve_thread_count(p.threads);
    if (!p.forcing) {
        solver = &factorise_for(p, dt);
        // rate = A T + b, at = A T, so b = rate - at; the data b is constant in time here.
        apply_rate(p, t, work_.q, work_.tmp, rate_, true);
        apply_rate(p, t, work_.q, work_.tmp, at_, false);
#pragma omp parallel for schedule(static) num_threads(threads)
        for (int i = 0; i < n; ++i) {
            rhs_[i] = p.fixed[static_cast<size_t>(i)] ? p.fixed_value[i]
                                                       : t[i] + dt * ((1.0 - theta) * at_[i] + (rate_[i] - at_[i]));
        }
    } else {
        // rhs = T + dt ((1 - theta) A(t) T + b(t) + theta (b(t + dt) - b(t))), the data at t and
        // t + dt (linearised about T), K = I - theta dt A(t + dt). b(t) is taken as rate - at, as
        // above, and the correction b(t + dt) - b(t) from two evaluations of b alone, so that
        // constant data (a difference of exactly 0) reproduce the path above bit for bit.
        for (Eigen::VectorXd* v : {&zero_, &b0_, &b1_}) if (v->size() != n) v->setZero(n);
        zero_.setZero();
        at_stage(p, time, t);
        apply_rate(p, t, work_.q, work_.tmp, rate_, true);
        apply_rate(p, t, work_.q, work_.tmp, at_, false);
        apply_rate(p, zero_, work_.q, work_.tmp, b0_, true);
        p.forcing->apply(p, time + dt, t);
        apply_rate(p, zero_, work_.q, work_.tmp, b1_, true);
        solver = &factorise_for(p, dt);
        stats_.rate_evaluations += 2;
#pragma omp parallel for schedule(static) num_threads(threads)
        for (int i = 0; i < n; ++i) {
            rhs_[i] = p.fixed[static_cast<size_t>(i)]
                          ? p.fixed_value[i]
                          : t[i] + dt * ((1.0 - theta) * at_[i] + ((rate_[i] - at_[i]) + theta * (b1_[i] - b0_[i])));
        }
    }
    next_ = t;
    for (int i = 0; i < n; ++i)
        if (p.fixed[static_cast<size_t>(i)]) next_[i] = p.fixed_value[i];
    const SolveReport r = solver->solve(rhs_, next_, "theta step");
    stats_.steps += 1;
    stats_.rate_evaluations += 2;
    stats_.stages = 1;
    stats_.linear_solves += 1;
    stats_.linear_iterations += r.iterations;
    stats_.max_linear_iterations = std::max(stats_.max_linear_iterations, r.iterations);
    stats_.max_linear_residual = std::max(stats_.max_linear_residual, r.residual);
    t.swap(next_);
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(t[i])) return i;
    return -1;
}

int ThetaIntegrator::step_nonlinear(SemiDiscrete& p, double time, Eigen::VectorXd& t, double dt) {
    const int n = p.size();
    const double theta = options_.theta;
    if (p.direct.rows() == 0) throw std::logic_error("internal: a temperature-dependent forcing needs the positive scheme's matrix");
    if (work_.next.size() != n) work_ = StepWorkspace(n);
    for (Eigen::VectorXd* v : {&rate_, &rhs_, &base_, &prev_}) if (v->size() != n) v->resize(n);
    // The explicit part, (1 - theta) f(T): the rate linearised about T itself is the exact one.
    at_stage(p, time, t);
    apply_rate(p, t, work_.q, work_.tmp, rate_, true);
    for (int i = 0; i < n; ++i)
        base_[i] = p.fixed[static_cast<size_t>(i)] ? p.fixed_value[i] : t[i] + dt * (1.0 - theta) * rate_[i];
    next_ = t;
    SparseRowMatrix id(n, n);
    id.setIdentity();
    int it = 0;
    double change = 0.0, size = 0.0;
    for (;;) {
        ++it;
        // The data at t + dt (imposed temperatures written into next_), radiation about next_.
        at_stage(p, time + dt, next_);
        for (int i = 0; i < n; ++i) {
            rhs_[i] = p.fixed[static_cast<size_t>(i)] ? p.fixed_value[i]
                                                       : base_[i] + dt * theta * (p.direct_b[i] + p.source[i] * p.inv_rho_c[i]);
        }
        // K = I - theta dt A(T*): fixed particles get identity rows (their A rows are empty).
        SparseRowMatrix k = (-theta * dt) * p.direct;
        k += id;
        newton_solver_.factorise(k, "theta step (radiation)");
        stats_.factorisations += 1;
        prev_ = next_;
        const SolveReport r = newton_solver_.solve(rhs_, next_, "theta step (radiation)");
        stats_.linear_solves += 1;
        stats_.linear_iterations += r.iterations;
        stats_.max_linear_iterations = std::max(stats_.max_linear_iterations, r.iterations);
        stats_.max_linear_residual = std::max(stats_.max_linear_residual, r.residual);
        change = (next_ - prev_).cwiseAbs().maxCoeff();
        size = next_.cwiseAbs().maxCoeff();
        if (!std::isfinite(change)) break;  // reported below as a non-finite temperature
        if (change <= options_.nonlinear_tol * size) break;
        if (it >= options_.max_nonlinear_iterations) {
            std::ostringstream s;
            s << "theta step from t = " << time << " (dt = " << dt << "): the radiation linearisation did not converge in "
              << it << " iterations (last change " << change << " K against nonlinear_tol " << options_.nonlinear_tol
              << " x " << size << " K); reduce dt or raise max_nonlinear_iterations";
            throw std::runtime_error(s.str());
        }
    }
    stats_.steps += 1;
    stats_.rate_evaluations += 1;
    stats_.stages = 1;
    stats_.nonlinear_iterations += it;
    stats_.max_nonlinear_iterations = std::max(stats_.max_nonlinear_iterations, it);
    t.swap(next_);
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(t[i])) return i;
    return -1;
}

}  // namespace sphheat
