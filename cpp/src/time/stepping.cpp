#include "sphheat/time/stepping.hpp"

#include <algorithm>
#include <cmath>

#include "sphheat/parallel.hpp"
#include "sphheat/time/step_kernel.hpp"

namespace sphheat {

int euler_step(const SemiDiscrete& p, Eigen::VectorXd& t, StepWorkspace& w, double dt) {
    const int n = p.size();
    if (has_fused_kernel(p)) {
        // The positive scheme: rate and update in one pass over A (step_kernel.hpp), same bits.
        const int first = fused_euler(p, t, w.next, dt);
        t.swap(w.next);
        return first;
    }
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

}  // namespace sphheat
