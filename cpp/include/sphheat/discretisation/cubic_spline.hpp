#pragma once
/// \file cubic_spline.hpp
/// The cubic spline kernel's formulas, inline for the loops over neighbours that would otherwise
/// make one virtual Kernel call per pair. CubicSplineKernel (kernel.hpp) calls these, so both give
/// the same bits.

namespace sphheat {

/// pi, for the cubic spline's normalisation 3 / (2 pi h^3).
inline constexpr double cubic_spline_pi = 3.14159265358979323846;

/// \returns W(d, h) of the cubic spline (eq. 2 of the paper), 3/(2 pi h^3) * {2/3 - xi^2 + xi^3/2
/// on [0,1); (2-xi)^3/6 on [1,2); 0 beyond}, xi = d/h.
inline double cubic_spline_value(double d, double h) {
    const double xi = d / h;
    const double norm = 3.0 / (2.0 * cubic_spline_pi * h * h * h);
    if (xi < 1.0) return norm * (2.0 / 3.0 - xi * xi + 0.5 * xi * xi * xi);
    if (xi < 2.0) {
        const double r = 2.0 - xi;
        return norm * r * r * r / 6.0;
    }
    return 0.0;
}

/// \returns dW/dd of the cubic spline at distance d.
inline double cubic_spline_derivative(double d, double h) {
    const double xi = d / h;
    const double norm = 3.0 / (2.0 * cubic_spline_pi * h * h * h * h);
    if (xi < 1.0) return norm * (-2.0 * xi + 1.5 * xi * xi);
    if (xi < 2.0) {
        const double r = 2.0 - xi;
        return -norm * 0.5 * r * r;
    }
    return 0.0;
}

}  // namespace sphheat
