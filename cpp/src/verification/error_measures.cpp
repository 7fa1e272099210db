#include "sphheat/verification/error_measures.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sphheat {

ErrorMeasures error_measures(const Eigen::VectorXd& computed, const Eigen::VectorXd& exact) {
    if (computed.size() != exact.size()) {
        throw std::invalid_argument("error_measures: " + std::to_string(computed.size()) + " computed values against " +
                                    std::to_string(exact.size()) + " exact ones");
    }
    ErrorMeasures e;
    double num = 0.0, den = 0.0;
    for (Eigen::Index i = 0; i < exact.size(); ++i) {
        if (exact[i] == 0.0) throw std::invalid_argument("error_measures: exact value at particle " + std::to_string(i) + " is 0; Re2 is undefined");
        const double d = computed[i] - exact[i];
        num += d * d;
        den += exact[i] * exact[i];
        const double rel = std::abs(d / exact[i]);
        if (!(rel <= e.re2)) {  // also catches a NaN
            e.re2 = rel;
            e.re2_at = static_cast<int>(i);
        }
    }
    e.re1 = std::sqrt(num / den);
    return e;
}

}  // namespace sphheat
