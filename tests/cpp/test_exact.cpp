// Truths: the roots satisfy mu tan mu = Bi; the exact solutions start from T = 1.
#include <cmath>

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
