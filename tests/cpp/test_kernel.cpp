// Truths: the cubic spline of paper eq. 2 has unit volume integral, vanishes from 2h on, and its
// derivative is the derivative of its value.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sphheat/discretisation/kernel.hpp"

using sphheat::CubicSplineKernel;

TEST(CubicSpline, IntegratesToOne) {
    const CubicSplineKernel w;
    for (double h : {1e-3, 0.075, 1.0, 1e3}) {
        // Composite Simpson on [0, 2h] of 4 pi r^2 W; the integrand is piecewise cubic times r^2,
        // so with the break at r = h on a node the rule's error is round-off only.
        const int m = 2000;
        const double step = 2.0 * h / m;
        double sum = 0.0;
        for (int k = 0; k <= m; ++k) {
            const double r = k * step;
            const double f = 4.0 * M_PI * r * r * w.value(r, h);
            sum += f * (k == 0 || k == m ? 1.0 : (k % 2 ? 4.0 : 2.0));
        }
        EXPECT_NEAR(sum * step / 3.0, 1.0, 1e-12) << "h = " << h;
    }
}

TEST(CubicSpline, VanishesFromTwoH) {
    const CubicSplineKernel w;
    const double h = 0.3;
    EXPECT_EQ(w.value(2.0 * h, h), 0.0);
    EXPECT_EQ(w.value(2.5 * h, h), 0.0);
    EXPECT_EQ(w.derivative(2.0 * h, h), 0.0);
    EXPECT_GT(w.value(std::nextafter(2.0 * h, 0.0), h), 0.0);
    EXPECT_EQ(w.support_factor(), 2.0);
}

TEST(CubicSpline, ValueAtOriginMatchesEquation2) {
    const CubicSplineKernel w;
    const double h = 0.5;
    EXPECT_DOUBLE_EQ(w.value(0.0, h), 3.0 / (2.0 * M_PI * h * h * h) * 2.0 / 3.0);
    // Continuity at xi = 1: both branches give 1/6.
    EXPECT_NEAR(w.value(h, h), 3.0 / (2.0 * M_PI * h * h * h) / 6.0, 1e-14);
}

TEST(CubicSpline, DerivativeMatchesFiniteDifferences) {
    const CubicSplineKernel w;
    const double h = 0.7;
    for (double xi = 0.05; xi < 2.0; xi += 0.0731) {
        const double d = xi * h, e = 1e-6 * h;
        const double fd = (w.value(d + e, h) - w.value(d - e, h)) / (2 * e);
        // Central differences: error O(e^2 W''') ~ 1e-12 relative to W/h; the bound leaves 100x room.
        EXPECT_NEAR(w.derivative(d, h), fd, 1e-8 * std::abs(w.value(0, h) / h)) << "xi = " << xi;
    }
}

TEST(Kernel, UnknownNameIsAnError) {
    EXPECT_THROW(sphheat::make_kernel("gaussian"), std::invalid_argument);
    EXPECT_EQ(sphheat::make_kernel("cubic_spline")->name(), "cubic_spline");
}
