#include "sphheat/verification/exact.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>

namespace sphheat::exact {

namespace {

constexpr double pi = 3.14159265358979323846;

void check_time(double t) {
    if (!(t >= 0.0) || !std::isfinite(t)) {
        std::ostringstream s;
        s << "exact solution: time " << t << " must be finite and >= 0";
        throw std::invalid_argument(s.str());
    }
}

// Terms are dropped once exp(-mu^2 t) is below this: far below double precision of a sum of O(1).
constexpr double tail = 1e-17;

}  // namespace

static void check_biot(double biot) {
    if (!(biot > 0.0) || !std::isfinite(biot)) throw std::invalid_argument("exact solution: biot must be finite and > 0");
}

std::vector<double> convection_roots(double biot, int count) {
    check_biot(biot);
    if (count < 0) throw std::invalid_argument("convection_roots: count = " + std::to_string(count) + " must be >= 0");
    std::vector<double> mu(static_cast<size_t>(count));
    for (int n = 0; n < count; ++n) {
        // g(mu) = mu sin mu - biot cos mu changes sign on (n pi, n pi + pi/2); bisect to the last bit.
        double lo = n * pi, hi = n * pi + 0.5 * pi;
        auto g = [&](double m) { return m * std::sin(m) - biot * std::cos(m); };
        const double glo = g(lo);
        for (int it = 0; it < 200 && hi - lo > 0.0; ++it) {
            const double mid = 0.5 * (lo + hi);
            if (mid <= lo || mid >= hi) break;
            if ((g(mid) > 0.0) == (glo > 0.0)) lo = mid; else hi = mid;
        }
        mu[static_cast<size_t>(n)] = 0.5 * (lo + hi);
    }
    return mu;
}

namespace {

// Enough roots that exp(-mu^2 t) < tail: mu > sqrt(-ln(tail)/t), and mu_n > n pi.
int convection_terms(double t) { return static_cast<int>(std::ceil(std::sqrt(-std::log(tail) / t) / pi)) + 2; }

// The terms of theta(., t) that matter at time t > 0: roots and coefficients times exp(-mu^2 t).
struct ConvectionSeries {
    std::vector<double> mu, weight;
    ConvectionSeries(double t, double biot) : ConvectionSeries(t, convection_roots(biot, convection_terms(t))) {}
    // From the first convection_terms(t) roots or more (the surplus is not used).
    ConvectionSeries(double t, const std::vector<double>& roots)
        : mu(roots.begin(), roots.begin() + std::min<std::ptrdiff_t>(convection_terms(t), static_cast<std::ptrdiff_t>(roots.size()))) {
        for (double m : mu) weight.push_back(4.0 * std::sin(m) / (2.0 * m + std::sin(2.0 * m)) * std::exp(-m * m * t));
    }
    double operator()(double x) const {
        double sum = 0.0;
        for (size_t n = mu.size(); n-- > 0;) sum += weight[n] * std::cos(mu[n] * x);  // smallest terms first
        return sum;
    }
};

}  // namespace

double convection_slab(double x, double t, double biot) {
    check_time(t);
    check_biot(biot);
    if (t == 0.0) return 1.0;
    return ConvectionSeries(t, biot)(x);
}

double flux_slab(double x, double t) {
    check_time(t);
    if (t == 0.0) return 0.0;
    const int count = convection_terms(t);
    double sum = 0.0;
    for (int n = count; n >= 1; --n) {  // smallest terms first
        const double sign = (n % 2 == 0) ? 1.0 : -1.0;
        sum += sign / (double(n) * n) * std::exp(-double(n) * n * pi * pi * t) * std::cos(n * pi * x);
    }
    return t + (3.0 * x * x - 1.0) / 6.0 - 2.0 / (pi * pi) * sum;
}

Eigen::VectorXd case_r(const Points& x, double t, double biot) {
    check_time(t);
    check_biot(biot);
    Eigen::VectorXd out(x.rows());
    if (t == 0.0) return out.setOnes();
    const ConvectionSeries theta(t, biot);
    for (Eigen::Index i = 0; i < x.rows(); ++i) out[i] = theta(x(i, 0)) * theta(x(i, 1)) * theta(x(i, 2));
    return out;
}

CaseR::CaseR(double biot) : biot_(biot) { check_biot(biot); }

const std::vector<double>& CaseR::roots(double t) {
    const int count = convection_terms(t);
    if (static_cast<int>(roots_.size()) < count) roots_ = convection_roots(biot_, count);  // each root is found alone
    return roots_;
}

Eigen::VectorXd CaseR::operator()(const Points& x, double t) {
    check_time(t);
    Eigen::VectorXd out(x.rows());
    if (t == 0.0) return out.setOnes();
    const ConvectionSeries theta(t, roots(t));
    for (Eigen::Index i = 0; i < x.rows(); ++i) out[i] = theta(x(i, 0)) * theta(x(i, 1)) * theta(x(i, 2));
    return out;
}

std::vector<double> CaseR::slab(const std::vector<double>& x, double t) {
    check_time(t);
    if (t == 0.0) return std::vector<double>(x.size(), 1.0);
    const ConvectionSeries theta(t, roots(t));
    std::vector<double> out(x.size());
    for (size_t k = 0; k < x.size(); ++k) out[k] = theta(x[k]);
    return out;
}

Eigen::VectorXd case_n(const Points& x, double t) {
    Eigen::VectorXd out(x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i)
        out[i] = 1.0 + flux_slab(x(i, 0), t) + flux_slab(x(i, 1), t) + flux_slab(x(i, 2), t);
    return out;
}

}  // namespace sphheat::exact
