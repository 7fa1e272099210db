#include "sphheat/time/stepping.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sphheat/parallel.hpp"

namespace sphheat {

int euler_step(const SemiDiscrete& p, Eigen::VectorXd& t, StepWorkspace& w, double dt) {
    const int n = p.size();
    apply_rate(p, t, w.q, w.tmp, w.next, true);
    int bad = n;
#pragma omp parallel for schedule(static) num_threads(resolve_thread_count(p.threads)) reduction(min : bad)
    for (int i = 0; i < n; ++i) {
        const double v = p.fixed[static_cast<size_t>(i)] ? p.fixed_value[i] : t[i] + dt * w.next[i];
        w.next[i] = v;
        if (!std::isfinite(v)) bad = std::min(bad, i);
    }
    t.swap(w.next);
    return bad < n ? bad : -1;
}

double spectral_radius_estimate(const SemiDiscrete& p, int iterations) {
    const int n = p.size();
    Eigen::VectorXd v(n), av(n);
    // Fixed start with components in every mode: a 64-bit linear congruential sequence.
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < n; ++i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        v[i] = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
    }
    StepWorkspace w(n);
    double estimate = 0.0;
    v /= v.norm();
    for (int k = 0; k < iterations; ++k) {
        apply_rate(p, v, w.q, w.tmp, av, false);
        const double norm = av.norm();
        if (!(norm > 0.0)) return 0.0;
        // A complex dominant pair makes the ratio oscillate: keep the largest of the last few.
        if (k >= iterations - 10) estimate = std::max(estimate, norm);
        v = av / norm;
    }
    return estimate;
}

}  // namespace sphheat
