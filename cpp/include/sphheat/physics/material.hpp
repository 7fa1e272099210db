#pragma once
/// \file material.hpp
/// Per-particle material properties and the broadcasting rules that fill them.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/types.hpp"

namespace sphheat {

/// Material of each particle. Units (SI shown, any consistent set works): rho in kg/m^3, c in
/// J/(kg K), conductivity in W/(m K), one value per axis (lambda_x, lambda_y, lambda_z, eq. 6).
struct Material {
    Eigen::VectorXd rho;  ///< N densities, > 0
    Eigen::VectorXd c;    ///< N specific heats, > 0
    Points conductivity;  ///< N x 3 conductivities along x, y, z, > 0

    /// \returns rho = c = lambda = 1 for n particles (the paper's non-dimensional material).
    static Material unit(int n);
};

/// A read-only view of a dense array of any shape (as handed over by NumPy), C order.
struct ArrayView {
    const double* data = nullptr;
    std::vector<long> shape;
    /// \returns the number of elements.
    long size() const;
};

/// \returns a per-particle scalar from a scalar (shape () or (1,)) or an (n,) array.
/// \throws std::invalid_argument naming `what` on another shape or a non-finite or non-positive
/// entry when `positive`, or a non-finite one otherwise.
Eigen::VectorXd broadcast_scalar(const ArrayView& v, int n, const std::string& what, bool positive);

/// \returns N x 3 conductivities from a scalar (isotropic), a (3,) array (per axis), an (n,)
/// array (isotropic per particle) or an (n, 3) array. For n == 3, a (3,) array means per axis.
/// \throws std::invalid_argument naming the shape or the first non-positive entry.
Points broadcast_conductivity(const ArrayView& v, int n);

}  // namespace sphheat
