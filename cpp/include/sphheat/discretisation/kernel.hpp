#pragma once
/// \file kernel.hpp
/// Smoothing kernels W(d, h). The operators only see this interface, so another kernel can be
/// added without touching them.

#include <memory>
#include <string>

namespace sphheat {

/// A radially symmetric kernel W(d, h) in three dimensions, normalised so that its volume
/// integral is 1. Lengths in any consistent unit; W has the unit 1/length^3.
class Kernel {
public:
    virtual ~Kernel() = default;
    /// \returns W(d, h) for a distance d >= 0 and smoothing length h > 0.
    virtual double value(double d, double h) const = 0;
    /// \returns dW/dd at distance d.
    virtual double derivative(double d, double h) const = 0;
    /// \returns the support radius in units of h: W(d, h) = 0 for d >= support_factor() * h.
    virtual double support_factor() const = 0;
    /// \returns the kernel's name, e.g. "cubic_spline".
    virtual std::string name() const = 0;
};

/// Cubic spline of the paper (eq. 2): W = 3/(2 pi h^3) * {2/3 - xi^2 + xi^3/2 on [0,1);
/// (2-xi)^3/6 on [1,2); 0 beyond}, xi = d/h. Support radius 2h.
class CubicSplineKernel final : public Kernel {
public:
    double value(double d, double h) const override;
    double derivative(double d, double h) const override;
    double support_factor() const override { return 2.0; }
    std::string name() const override { return "cubic_spline"; }
};

/// \returns the kernel registered under `name` ("cubic_spline"); throws std::invalid_argument
/// naming the known kernels otherwise.
std::shared_ptr<const Kernel> make_kernel(const std::string& name);

}  // namespace sphheat
