#pragma once
/// \file error_measures.hpp
/// The paper's error measures (eq. 17).

#include <Eigen/Core>

namespace sphheat {

/// Re1 = sqrt(sum (Tp - Tf)^2 / sum Tf^2) and Re2 = max |Tp - Tf| / |Tf| over all particles, and
/// where Re2 is attained.
struct ErrorMeasures {
    double re1 = 0.0;
    double re2 = 0.0;
    int re2_at = -1;  ///< particle index of the largest relative error
};

/// \returns the error measures of `computed` against `exact` (equal sizes; exact nonzero).
/// \throws std::invalid_argument on a size mismatch or an exact value of zero.
ErrorMeasures error_measures(const Eigen::VectorXd& computed, const Eigen::VectorXd& exact);

}  // namespace sphheat
