#pragma once
/// \file boundary_conditions.hpp
/// The three kinds of thermal boundary condition (paper eq. 7), one per patch, with data that may
/// vary in space and time (datum.hpp).

#include <cstdint>
#include <string>

#include "sphheat/physics/datum.hpp"

namespace sphheat {

/// Kind of a patch's boundary condition.
enum class BoundaryKind : std::uint8_t {
    temperature = 0,  ///< 1st kind: T = value.
    flux = 1,         ///< 2nd kind: lambda dT/dn = value (heat flux density into the body; > 0 heats).
    convection = 2,   ///< 3rd kind: lambda dT/dn = alpha (ambient - T).
};

/// A boundary condition. Units: temperatures in K (or any consistent unit), flux in W/m^2,
/// alpha in W/(m^2 K), with n the outward unit normal. A patch with no condition set is
/// insulated: flux 0. Each datum is a constant, one value per particle of the patch (in the
/// order of Solver::patch_particles) or a table in time (Datum).
struct BoundaryCondition {
    BoundaryKind kind = BoundaryKind::flux;
    Datum value = 0.0;    ///< prescribed temperature (temperature) or flux density (flux)
    Datum alpha = 0.0;    ///< heat transfer coefficient (convection), >= 0
    Datum ambient = 0.0;  ///< ambient temperature (convection)

    /// \returns T = t on the patch.
    static BoundaryCondition temperature(Datum t) { return {BoundaryKind::temperature, std::move(t), 0.0, 0.0}; }
    /// \returns lambda dT/dn = q on the patch (q > 0 heats the body).
    static BoundaryCondition flux(Datum q) { return {BoundaryKind::flux, std::move(q), 0.0, 0.0}; }
    /// \returns lambda dT/dn = alpha (ambient - T) on the patch.
    static BoundaryCondition convection(Datum alpha, Datum ambient) {
        return {BoundaryKind::convection, 0.0, std::move(alpha), std::move(ambient)};
    }

    /// \returns true when the face data must be evaluated afresh at every stage: a datum is a table
    /// in time (a condition that depends on the temperature would return true as well).
    bool varies() const;
    /// \returns true when the coefficient c1 of the face form (face_coefficients) can change between
    /// stages (a convection alpha table), so that the operator A changes, not only b.
    bool operator_varies() const;
};

/// The condition on one boundary membership in the unit-normal form n' . grad T = c0 + c1 T.
struct FaceCoefficients {
    double c0 = 0.0, c1 = 0.0;
};

/// \returns c0, c1 of `bc` at `time` for the particle at position `index` of the patch's
/// per-particle order, with scale = 1 / |Lambda n| (flux: c0 = q scale; convection:
/// c0 = alpha Ta scale, c1 = -alpha scale; temperature: 0, 0). `temperature` is the particle's
/// temperature, about which a temperature-dependent condition is linearised (unused by these
/// three kinds).
FaceCoefficients face_coefficients(const BoundaryCondition& bc, double time, Eigen::Index index, double scale,
                                   double temperature);

/// \returns "temperature", "flux" or "convection".
std::string to_string(BoundaryKind kind);

/// Throws std::invalid_argument, naming `where` and the entry, when a value is non-finite or
/// alpha < 0 (in any entry of its datum).
void validate(const BoundaryCondition& bc, const std::string& where);

}  // namespace sphheat
