#pragma once
/// \file probes.hpp
/// Values at arbitrary points: the nearest particle and the first-order-consistent interpolation
/// of paper eqs. 14-16 centred on the point.

#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/kernel.hpp"
#include "sphheat/geometry/particles.hpp"

namespace sphheat {

/// Interpolation weights at one point: f(p) ~ sum_k weight[k] f[index[k]], exact for linear f.
struct Probe {
    Eigen::Vector3d point;
    int nearest = -1;            ///< index of the nearest particle
    std::vector<int> index;      ///< particles within 2h of the point
    std::vector<double> weight;  ///< What_pj V_j
    /// \returns the interpolated value of the per-particle field f.
    double interpolate(const Eigen::VectorXd& f) const;
};

/// \returns one Probe per row of `points` (M x 3).
/// \throws std::invalid_argument naming the probe (index and position) when no particle lies
/// within 2h of it (it is outside the domain) or its moment matrix is degenerate.
std::vector<Probe> make_probes(const ParticleSet& particles, const Kernel& kernel, double h, const Points& points);

}  // namespace sphheat
