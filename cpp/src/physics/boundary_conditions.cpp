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
    }
    return "unknown";
}

void validate(const BoundaryCondition& bc, const std::string& where) {
    std::ostringstream s;
    if (!std::isfinite(bc.value) || !std::isfinite(bc.alpha) || !std::isfinite(bc.ambient)) {
        s << to_string(bc.kind) << " condition on " << where << " has a non-finite value";
        throw std::invalid_argument(s.str());
    }
    if (bc.kind == BoundaryKind::convection && bc.alpha < 0.0) {
        s << "convection coefficient alpha = " << bc.alpha << " on " << where << " must be >= 0";
        throw std::invalid_argument(s.str());
    }
}

}  // namespace sphheat
