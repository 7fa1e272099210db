#include "sphheat/time/stability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sphheat/time/stepping.hpp"

namespace sphheat {

double gershgorin_dt(const SparseRowMatrix& a, const std::vector<char>& fixed) {
    const Eigen::Index n = a.rows();
    if (a.cols() != n) throw std::invalid_argument("gershgorin_dt: the operator must be square");
    if (!fixed.empty() && static_cast<Eigen::Index>(fixed.size()) != n)
        throw std::invalid_argument("gershgorin_dt: one fixed flag per row is needed");
    double top = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
        if (!fixed.empty() && fixed[static_cast<size_t>(i)]) continue;
        double diag = 0.0, sum = 0.0, abs_sum = 0.0;
        int terms = 0;
        for (SparseRowMatrix::InnerIterator it(a, i); it; ++it, ++terms) {
            const double v = it.value();
            if (it.col() == i) {
                diag += v;
            } else if (v < 0.0) {
                std::ostringstream s;
                s << "gershgorin_dt: row " << i << " has the negative off-diagonal entry " << v << " in column "
                  << it.col() << "; the bound needs a Metzler matrix (the positive scheme's)";
                throw std::invalid_argument(s.str());
            }
            sum += v;
            abs_sum += std::abs(v);
        }
        // The row sums are zero in exact arithmetic in the interior. The diagonal is minus the sum
        // of the weights taken in another order, so the computed sum carries the round-off of
        // summing k terms twice: at most about 2 k eps of the absolute sum (a bound, not the
        // typical sqrt(k) eps, so that no valid row of a wide stencil is refused).
        if (sum > 2.0 * (terms + 1) * std::numeric_limits<double>::epsilon() * abs_sum) {
            std::ostringstream s;
            s << "gershgorin_dt: row " << i << " sums to " << sum << " > 0; the bound needs row sums <= 0";
            throw std::invalid_argument(s.str());
        }
        top = std::max(top, std::abs(diag));
    }
    return top > 0.0 ? 1.0 / top : std::numeric_limits<double>::infinity();
}

double gershgorin_radius(const SparseRowMatrix& a) {
    double rho = 0.0;
    for (Eigen::Index i = 0; i < a.outerSize(); ++i) {
        double s = 0.0;
        for (SparseRowMatrix::InnerIterator it(a, i); it; ++it) s += std::abs(it.value());
        rho = std::max(rho, s);
    }
    return rho;
}

double gershgorin_radius(const SemiDiscrete& p) {
    // The positive scheme's `direct` is A itself (its fixed rows are empty, as in assemble_matrix).
    return p.direct.rows() > 0 ? gershgorin_radius(p.direct) : gershgorin_radius(assemble_matrix(p));
}

Eigen::VectorXd power_iteration_start(int n) {
    Eigen::VectorXd v(n);
    // Fixed start with components in every mode: a 64-bit linear congruential sequence.
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < n; ++i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        v[i] = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
    }
    return v;
}

double spectral_radius_estimate(const SemiDiscrete& p, int iterations) {
    if (p.power_start.size() == p.size()) return spectral_radius_estimate(p, p.power_start, iterations);
    return spectral_radius_estimate(p, power_iteration_start(p.size()), iterations);
}

double spectral_radius_estimate(const SemiDiscrete& p, const Eigen::VectorXd& start, int iterations) {
    const int n = p.size();
    if (start.size() != n) throw std::invalid_argument("spectral_radius_estimate: the start vector needs N values");
    Eigen::VectorXd v = start, av(n);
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

double spectral_radius_with_margin(const SemiDiscrete& p) {
    return std::min(1.05 * spectral_radius_estimate(p), gershgorin_radius(p));
}

}  // namespace sphheat
