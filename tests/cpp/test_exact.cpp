// Truths: the roots satisfy mu tan mu = Bi; the exact solutions start from T = 1.
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sphheat/verification/exact.hpp"

using namespace sphheat;

TEST(Exact, ConvectionRootsSolveTheirEquation) {
    for (double bi : {0.1, 1.0, 10.0}) {
        const auto mu = exact::convection_roots(bi, 50);
        for (size_t n = 0; n < mu.size(); ++n) {
            // Bisection to the last bit: the residual is round-off of mu sin mu at mu ~ n pi.
            EXPECT_NEAR(mu[n] * std::sin(mu[n]) - bi * std::cos(mu[n]), 0.0, 1e-12 * (1.0 + mu[n])) << n;
            EXPECT_GT(mu[n], n * M_PI);
            EXPECT_LT(mu[n], n * M_PI + M_PI / 2);
        }
    }
}

TEST(Exact, InitialValues) {
    Points x(2, 3);
    x << 0.0, 0.3, -0.9, 1.0, 1.0, 1.0;
    EXPECT_EQ(exact::case_r(x, 0.0), Eigen::VectorXd::Ones(2));
    EXPECT_EQ(exact::case_n(x, 0.0), Eigen::VectorXd::Ones(2));
    // Deep inside, nothing has happened yet at t = 1e-4 (the boundary is 1/sqrt(t) = 100 diffusion lengths away).
    EXPECT_NEAR(exact::convection_slab(0.0, 1e-4), 1.0, 1e-14);
    EXPECT_NEAR(exact::flux_slab(0.0, 1e-4), 0.0, 1e-14);
}

TEST(Exact, CachedCaseRIsTheSameBitsAsCaseR) {
    // The cache keeps the roots; the temporal factors are made per t exactly as case_r makes them.
    // Times in an order that makes it grow (a smaller t needs more roots) and shrink.
    Points x(4, 3);
    x << 0.0, 0.3, -0.9, 1.0, 1.0, 1.0, -0.05, 0.5, 0.95, 0.7, -0.7, 0.1;
    const std::vector<double> coords = {-1.0, -0.35, 0.0, 0.123, 1.0};
    for (double bi : {1.0, 4.0}) {
        exact::CaseR cached(bi);
        for (double t : {0.2, 0.05, 0.001, 0.5, 1e-4, 0.0, 0.01, 2.0}) {
            const Eigen::VectorXd a = cached(x, t), b = exact::case_r(x, t, bi);
            EXPECT_TRUE((a.array() == b.array()).all()) << "biot " << bi << ", t " << t;
            const std::vector<double> s = cached.slab(coords, t);
            for (size_t k = 0; k < coords.size(); ++k) EXPECT_EQ(s[k], exact::convection_slab(coords[k], t, bi)) << t;
        }
    }
    EXPECT_THROW(exact::CaseR(0.0), std::invalid_argument);
    exact::CaseR c;
    EXPECT_THROW(c(x, -1.0), std::invalid_argument);
}
