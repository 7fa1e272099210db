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

bool BoundaryCondition::varies() const {
    if (kind == BoundaryKind::convection) return alpha.varies_in_time() || ambient.varies_in_time();
    return value.varies_in_time();
}

bool BoundaryCondition::operator_varies() const {
    return kind == BoundaryKind::convection && alpha.varies_in_time();
}

FaceCoefficients face_coefficients(const BoundaryCondition& bc, double time, Eigen::Index index, double scale, double) {
    FaceCoefficients f;
    if (bc.kind == BoundaryKind::flux) {
        f.c0 = bc.value.at(time, index) * scale;
    } else if (bc.kind == BoundaryKind::convection) {
        const double alpha = bc.alpha.at(time, index);
        f.c0 = alpha * bc.ambient.at(time, index) * scale;
        f.c1 = -alpha * scale;
    }
    return f;
}

void validate(const BoundaryCondition& bc, const std::string& where) {
    const std::string kind = to_string(bc.kind) + " condition on " + where + ": ";
    if (bc.kind == BoundaryKind::convection) {
        check_datum(bc.alpha, kind + "convection coefficient alpha", true, 0.0);
        check_datum(bc.ambient, kind + "ambient");
    } else {
        check_datum(bc.value, kind + (bc.kind == BoundaryKind::flux ? "q" : "value"));
    }
}

}  // namespace sphheat
