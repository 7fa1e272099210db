#pragma once
/// \file exact.hpp
/// Exact solutions of the paper's benchmark cube [-1, 1]^3, rho = c = lambda = 1, T(0) = 1.

#include <vector>

#include <Eigen/Core>

#include "sphheat/types.hpp"

namespace sphheat::exact {

/// \returns the first `count` positive roots of mu tan mu = biot (biot > 0), mu_n in
/// (n pi, n pi + pi/2), to machine precision.
std::vector<double> convection_roots(double biot, int count);

/// \returns theta(x, t) = sum_n C_n exp(-mu_n^2 t) cos(mu_n x), C_n = 4 sin mu_n / (2 mu_n + sin 2 mu_n):
/// the slab |x| <= 1 cooling from 1 into ambient 0 with Biot number `biot`. The series is summed
/// until its terms fall below 1e-17. t >= 0; at t = 0 it returns 1.
double convection_slab(double x, double t, double biot = 1.0);

/// \returns u(x, t) = t + (3x^2 - 1)/6 - (2/pi^2) sum_n (-1)^n/n^2 exp(-n^2 pi^2 t) cos(n pi x): the
/// slab |x| <= 1, insulated interior, unit flux into both faces, from 0. t >= 0.
double flux_slab(double x, double t);

/// \returns case R at each row of `x` (N x 3): theta(x) theta(y) theta(z), biot = alpha * 1 / lambda.
Eigen::VectorXd case_r(const Points& x, double t, double biot = 1.0);

/// Case R with its roots kept between calls: a run evaluates the exact solution at many times
/// (every step at the probes), and the roots mu_n, found by bisection, do not depend on t. Only
/// the temporal factors C_n exp(-mu_n^2 t) are made again for each t. The series is truncated as
/// in case_r (terms below 1e-17), and the result is the same bits as case_r / convection_slab
/// (tests/cpp/test_exact.cpp).
class CaseR {
public:
    explicit CaseR(double biot = 1.0);  ///< \throws std::invalid_argument unless biot > 0 and finite
    /// \returns case_r(x, t, biot).
    Eigen::VectorXd operator()(const Points& x, double t);
    /// \returns convection_slab(x_k, t, biot) for each value x_k.
    std::vector<double> slab(const std::vector<double>& x, double t);

private:
    const std::vector<double>& roots(double t);  // at least as many roots as time t needs
    double biot_;
    std::vector<double> roots_;
};

/// \returns case N at each row of `x`: 1 + u(x) + u(y) + u(z), for q = 1 on every face.
Eigen::VectorXd case_n(const Points& x, double t);

}  // namespace sphheat::exact
