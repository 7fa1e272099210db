#include "sphheat/physics/boundary_conditions.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sphheat {

std::string to_string(BoundaryKind kind) {
    switch (kind) {
        case BoundaryKind::temperature: return "temperature";
        case BoundaryKind::flux: return "flux";
        case BoundaryKind::convection: return "convection";
        case BoundaryKind::radiation: return "radiation";
    }
    return "unknown";
}

bool BoundaryCondition::varies() const {
    if (radiates()) return true;
    if (kind == BoundaryKind::convection) return alpha.varies_in_time() || ambient.varies_in_time();
    return value.varies_in_time();
}

bool BoundaryCondition::operator_varies() const {
    return radiates() || (kind == BoundaryKind::convection && alpha.varies_in_time());
}

FaceCoefficients face_coefficients(const BoundaryCondition& bc, double time, Eigen::Index index, double scale,
                                   double temperature) {
    FaceCoefficients f;
    if (bc.kind == BoundaryKind::flux) {
        f.c0 = bc.value.at(time, index) * scale;
    } else if (bc.kind == BoundaryKind::convection) {
        const double alpha = bc.alpha.at(time, index);
        f.c0 = alpha * bc.ambient.at(time, index) * scale;
        f.c1 = -alpha * scale;
    }
    if (bc.radiates() && bc.kind != BoundaryKind::temperature) {
        // kappa_rad = k (Ta^4 - T^4) about T*: k (Ta^4 - T*^4) - 4 k T*^3 (T - T*).
        const double k = bc.emissivity * stefan_boltzmann * scale;
        const double t3 = temperature * temperature * temperature;
        const double ta2 = bc.radiation_ambient * bc.radiation_ambient;
        f.c1 -= 4.0 * k * t3;
        f.c0 += k * (ta2 * ta2 + 3.0 * t3 * temperature);
    }
    return f;
}

void validate(const BoundaryCondition& bc, const std::string& where) {
    const std::string kind = to_string(bc.kind) + " condition on " + where + ": ";
    if (bc.kind == BoundaryKind::convection) {
        check_datum(bc.alpha, kind + "convection coefficient alpha", true, 0.0);
        check_datum(bc.ambient, kind + "ambient");
    } else if (bc.kind != BoundaryKind::radiation) {
        check_datum(bc.value, kind + (bc.kind == BoundaryKind::flux ? "q" : "value"));
    }
    const bool radiating = bc.kind == BoundaryKind::radiation || bc.emissivity != 0.0;
    if (!radiating) return;
    std::ostringstream s;
    if (bc.kind == BoundaryKind::temperature) {
        s << "radiation on " << where << ", which has a temperature condition: radiation needs a flux, convection or "
             "insulated patch (set_temperature clears it)";
        throw std::invalid_argument(s.str());
    }
    if (!(bc.emissivity > 0.0 && bc.emissivity <= 1.0)) {
        s << "emissivity = " << bc.emissivity << " on " << where << " must be in (0, 1]";
        throw std::invalid_argument(s.str());
    }
    if (!(bc.radiation_ambient > 0.0) || !std::isfinite(bc.radiation_ambient)) {
        s << "radiation ambient temperature = " << bc.radiation_ambient << " K on " << where
          << " must be finite and > 0: radiation uses absolute temperatures in kelvin";
        throw std::invalid_argument(s.str());
    }
}

}  // namespace sphheat
