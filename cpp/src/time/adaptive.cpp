#include "sphheat/time/adaptive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sphheat {

int integrator_order(const IntegratorOptions& o) {
    if (o.name == "rk2" || o.name == "rkl2") return 2;
    if (o.name == "theta" && o.theta == 0.5) return 2;
    return 1;
}

AdaptiveReport advance_adaptive(Integrator& integrator, SemiDiscrete& p, double& time, Eigen::VectorXd& t,
                                double t_end, const AdaptiveOptions& o, const std::function<bool(double)>& after_step) {
    if (!(o.rtol >= 0.0) || !(o.atol >= 0.0) || !(o.rtol > 0.0 || o.atol > 0.0) || !std::isfinite(o.rtol) || !std::isfinite(o.atol))
        throw std::invalid_argument("adaptive steps need rtol >= 0 and atol >= 0, not both 0");
    AdaptiveReport rep;
    const double span = t_end - time;
    if (!(span > 0.0)) return rep;
    const int order = integrator_order(integrator.options());
    const double cap = o.dt_max > 0.0 ? o.dt_max : span;
    double dt = std::min(o.dt_initial > 0.0 ? o.dt_initial : span / 100.0, cap);
    Eigen::VectorXd full, half;
    while (time < t_end) {
        // The 1e-12 keeps round-off from leaving a sliver of a step before t_end.
        const bool last = time + dt >= t_end - 1e-12 * span;
        const double h = last ? t_end - time : dt;
        full = t;
        int bad = integrator.step(p, time, full, h);
        half = t;
        if (bad < 0) bad = integrator.step(p, time, half, 0.5 * h);
        if (bad < 0) bad = integrator.step(p, time + 0.5 * h, half, 0.5 * h);
        double err = 0.0;
        if (bad < 0) {
            const double scale = 1.0 / (std::pow(2.0, order) - 1.0);
            for (int i = 0; i < t.size(); ++i)
                err = std::max(err, scale * std::abs(half[i] - full[i]) / (o.atol + o.rtol * std::abs(half[i])));
        } else {
            err = std::numeric_limits<double>::infinity();
        }
        // Standard controller: dt_new = 0.9 dt err^(-1/(p+1)), limited to [0.2, 2] dt.
        const double grow = err > 0.0 ? 0.9 * std::pow(err, -1.0 / (order + 1.0)) : 2.0;
        const double factor = std::isfinite(grow) ? std::clamp(grow, 0.2, 2.0) : 0.2;
        if (err <= 1.0) {
            t.swap(half);
            time = last ? t_end : time + h;
            ++rep.accepted;
            rep.last_dt = h;
            dt = std::min(cap, h * factor);
            if (!last) dt = std::max(dt, 0.0);
            rep.next_dt = dt;
            if (after_step && !after_step(time)) return rep;
        } else {
            ++rep.rejected;
            dt = h * factor;
            if (dt < 1e-12 * span) {
                std::ostringstream s;
                s << "adaptive step fell to " << dt << " at t = " << time
                  << (bad >= 0 ? " (a temperature became non-finite at particle " + std::to_string(bad) + ")" : "")
                  << "; loosen rtol/atol or choose another integrator";
                throw std::runtime_error(s.str());
            }
        }
    }
    return rep;
}

}  // namespace sphheat
