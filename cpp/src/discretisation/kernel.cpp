#include "sphheat/discretisation/kernel.hpp"

#include <cmath>
#include <stdexcept>

#include "sphheat/discretisation/cubic_spline.hpp"

namespace sphheat {

double CubicSplineKernel::value(double d, double h) const { return cubic_spline_value(d, h); }

double CubicSplineKernel::derivative(double d, double h) const { return cubic_spline_derivative(d, h); }

std::shared_ptr<const Kernel> make_kernel(const std::string& name) {
    if (name == "cubic_spline") return std::make_shared<CubicSplineKernel>();
    throw std::invalid_argument("unknown kernel '" + name + "'; known kernels: cubic_spline");
}

}  // namespace sphheat
