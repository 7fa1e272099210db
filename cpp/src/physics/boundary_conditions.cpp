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

void validate(const BoundaryCondition& bc, const std::string& where) {
    std::ostringstream s;
    if (!std::isfinite(bc.value) || !std::isfinite(bc.alpha) || !std::isfinite(bc.ambient) || !std::isfinite(bc.emissivity) ||
        !std::isfinite(bc.radiation_ambient)) {
        s << to_string(bc.kind) << " condition on " << where << " has a non-finite value";
        throw std::invalid_argument(s.str());
    }
    if (bc.kind == BoundaryKind::convection && bc.alpha < 0.0) {
        s << "convection coefficient alpha = " << bc.alpha << " on " << where << " must be >= 0";
        throw std::invalid_argument(s.str());
    }
    const bool radiating = bc.kind == BoundaryKind::radiation || bc.emissivity != 0.0;
    if (!radiating) return;
    if (bc.kind == BoundaryKind::temperature) {
        s << "radiation on " << where << ", which has a temperature condition: radiation needs a flux, convection or "
             "insulated patch (set_temperature clears it)";
        throw std::invalid_argument(s.str());
    }
    if (!(bc.emissivity > 0.0 && bc.emissivity <= 1.0)) {
        s << "emissivity = " << bc.emissivity << " on " << where << " must be in (0, 1]";
        throw std::invalid_argument(s.str());
    }
    if (!(bc.radiation_ambient > 0.0)) {
        s << "radiation ambient temperature = " << bc.radiation_ambient << " K on " << where
          << " must be > 0: radiation uses absolute temperatures in kelvin";
        throw std::invalid_argument(s.str());
    }
}

}  // namespace sphheat
