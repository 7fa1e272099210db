#include "sphheat/discretisation/kernel.hpp"

#include <cmath>
#include <stdexcept>

namespace sphheat {

namespace {
constexpr double pi = 3.14159265358979323846;
}

double CubicSplineKernel::value(double d, double h) const {
    const double xi = d / h;
    const double norm = 3.0 / (2.0 * pi * h * h * h);
    if (xi < 1.0) return norm * (2.0 / 3.0 - xi * xi + 0.5 * xi * xi * xi);
    if (xi < 2.0) {
        const double r = 2.0 - xi;
        return norm * r * r * r / 6.0;
    }
    return 0.0;
}

double CubicSplineKernel::derivative(double d, double h) const {
    const double xi = d / h;
    const double norm = 3.0 / (2.0 * pi * h * h * h * h);
    if (xi < 1.0) return norm * (-2.0 * xi + 1.5 * xi * xi);
    if (xi < 2.0) {
        const double r = 2.0 - xi;
        return -norm * 0.5 * r * r;
    }
    return 0.0;
}

std::shared_ptr<const Kernel> make_kernel(const std::string& name) {
    if (name == "cubic_spline") return std::make_shared<CubicSplineKernel>();
    throw std::invalid_argument("unknown kernel '" + name + "'; known kernels: cubic_spline");
}

}  // namespace sphheat
