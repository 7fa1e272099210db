#pragma once
/// \file boundary_conditions.hpp
/// The three kinds of thermal boundary condition (paper eq. 7), one per patch.

#include <cstdint>
#include <string>

namespace sphheat {

/// Kind of a patch's boundary condition.
enum class BoundaryKind : std::uint8_t {
    temperature = 0,  ///< 1st kind: T = value.
    flux = 1,         ///< 2nd kind: lambda dT/dn = value (heat flux density into the body; > 0 heats).
    convection = 2,   ///< 3rd kind: lambda dT/dn = alpha (ambient - T).
};

/// A boundary condition. Units: temperatures in K (or any consistent unit), flux in W/m^2,
/// alpha in W/(m^2 K), with n the outward unit normal. A patch with no condition set is
/// insulated: flux 0.
struct BoundaryCondition {
    BoundaryKind kind = BoundaryKind::flux;
    double value = 0.0;    ///< prescribed temperature (temperature) or flux density (flux)
    double alpha = 0.0;    ///< heat transfer coefficient (convection), >= 0
    double ambient = 0.0;  ///< ambient temperature (convection)

    /// \returns T = t on the patch.
    static BoundaryCondition temperature(double t) { return {BoundaryKind::temperature, t, 0.0, 0.0}; }
    /// \returns lambda dT/dn = q on the patch (q > 0 heats the body).
    static BoundaryCondition flux(double q) { return {BoundaryKind::flux, q, 0.0, 0.0}; }
    /// \returns lambda dT/dn = alpha (ambient - T) on the patch.
    static BoundaryCondition convection(double alpha, double ambient) {
        return {BoundaryKind::convection, 0.0, alpha, ambient};
    }
};

/// \returns "temperature", "flux" or "convection".
std::string to_string(BoundaryKind kind);

/// Throws std::invalid_argument, naming `where`, when a value is non-finite or alpha < 0.
void validate(const BoundaryCondition& bc, const std::string& where);

}  // namespace sphheat
