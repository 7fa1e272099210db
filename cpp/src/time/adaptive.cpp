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

double ladder_dt(double dt) {
    if (!(dt > 0.0) || !std::isfinite(dt)) return dt;
    // dt = m 2^e with m in [0.5, 1): the rung is 2^(e-1) times the largest of 1, 2^(1/4), 2^(1/2),
    // 2^(3/4) not above 2 m. Built from the mantissa, so a rung maps to itself and twice a rung is
    // a rung, both exactly.
    static const double c[4] = {1.0, std::pow(2.0, 0.25), std::sqrt(2.0), std::pow(2.0, 0.75)};
    int e = 0;
    const double m = 2.0 * std::frexp(dt, &e);  // in [1, 2)
    int r = 3;
    while (r > 0 && c[r] > m) --r;
    return std::ldexp(c[r], e - 1);
}

AdaptiveReport advance_adaptive(Integrator& integrator, SemiDiscrete& p, double& time, Eigen::VectorXd& t,
                                double t_end, const AdaptiveOptions& o,
                                const std::function<bool(double, const AdaptiveReport&)>& after_step) {
    if (!(o.rtol >= 0.0) || !(o.atol >= 0.0) || !(o.rtol > 0.0 || o.atol > 0.0) || !std::isfinite(o.rtol) || !std::isfinite(o.atol))
        throw std::invalid_argument("adaptive steps need rtol >= 0 and atol >= 0, not both 0");
    if (!(o.dt_initial >= 0.0) || !std::isfinite(o.dt_initial) || !(o.dt_max >= 0.0) || !std::isfinite(o.dt_max))
        throw std::invalid_argument("adaptive steps need finite dt_initial >= 0 and dt_max >= 0 (0: the default)");
    AdaptiveReport rep;
    const double origin = std::isnan(o.origin) ? time : o.origin;
    if (!std::isfinite(origin) || origin > time)
        throw std::invalid_argument("adaptive steps: origin must be finite and not after the current time");
    if (!(t_end > time)) return rep;
    const double span = t_end - origin;
    const int order = integrator_order(integrator.options());
    integrator.begin_adaptive();
    const double cap = o.dt_max > 0.0 ? o.dt_max : span;
    auto rung = [&](double dt) { return o.ladder ? ladder_dt(dt) : dt; };
    double dt = rung(std::min(o.dt_initial > 0.0 ? o.dt_initial : span / 100.0, cap));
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
            // On the ladder a step grows only by whole doublings: the half steps of the doubled
            // step are the step just taken, whose factorisation is cached, so a run that keeps
            // growing factorises once per doubling, not once per rung.
            if (o.ladder && !last) dt = dt >= 2.0 * h ? rung(2.0 * h) : dt >= h ? h : rung(dt);
            rep.next_dt = dt;
            if (after_step && !after_step(time, rep)) return rep;
        } else {
            ++rep.rejected;
            dt = rung(h * factor);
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
