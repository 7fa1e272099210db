#pragma once
/// \file boundary_conditions.hpp
/// The kinds of thermal boundary condition (paper eq. 7, and radiation), one per patch.

#include <cstdint>
#include <string>

namespace sphheat {

/// Kind of a patch's boundary condition.
enum class BoundaryKind : std::uint8_t {
    temperature = 0,  ///< 1st kind: T = value.
    flux = 1,         ///< 2nd kind: lambda dT/dn = value (heat flux density into the body; > 0 heats).
    convection = 2,   ///< 3rd kind: lambda dT/dn = alpha (ambient - T).
    radiation = 3,    ///< radiation alone: lambda dT/dn = eps sigma (Ta^4 - T^4) (T, Ta in kelvin).
};

/// The Stefan-Boltzmann constant sigma, W/(m^2 K^4) (CODATA 2018, exact since the 2019 SI).
constexpr double stefan_boltzmann = 5.670374419e-8;

/// A boundary condition. Units: temperatures in K (or any consistent unit; in kelvin where the
/// patch radiates), flux in W/m^2, alpha in W/(m^2 K), with n the outward unit normal. A patch
/// with no condition set is insulated: flux 0.
///
/// Radiation is a term added to a flux or convection condition (or alone, kind radiation, on an
/// otherwise insulated patch): with emissivity > 0 the patch's condition becomes
/// lambda dT/dn = [q or alpha (ambient - T) or 0] + emissivity sigma (radiation_ambient^4 - T^4).
struct BoundaryCondition {
    BoundaryKind kind = BoundaryKind::flux;
    double value = 0.0;    ///< prescribed temperature (temperature) or flux density (flux)
    double alpha = 0.0;    ///< heat transfer coefficient (convection), >= 0
    double ambient = 0.0;  ///< ambient temperature (convection)
    double emissivity = 0.0;         ///< radiation: in (0, 1]; 0 means the patch does not radiate
    double radiation_ambient = 0.0;  ///< radiation: temperature of the surroundings, K, > 0

    /// \returns true when the patch radiates (emissivity > 0).
    bool radiates() const { return emissivity > 0.0; }

    /// \returns T = t on the patch.
    static BoundaryCondition temperature(double t) { return {BoundaryKind::temperature, t, 0.0, 0.0}; }
    /// \returns lambda dT/dn = q on the patch (q > 0 heats the body).
    static BoundaryCondition flux(double q) { return {BoundaryKind::flux, q, 0.0, 0.0}; }
    /// \returns lambda dT/dn = alpha (ambient - T) on the patch.
    static BoundaryCondition convection(double alpha, double ambient) {
        return {BoundaryKind::convection, 0.0, alpha, ambient};
    }
    /// \returns lambda dT/dn = emissivity sigma (ambient^4 - T^4) on an otherwise insulated patch.
    static BoundaryCondition radiation(double emissivity, double ambient) {
        return {BoundaryKind::radiation, 0.0, 0.0, 0.0, emissivity, ambient};
    }
    /// \returns this condition with radiation (emissivity, ambient) added (replacing any it had).
    BoundaryCondition with_radiation(double emissivity_, double ambient_) const {
        BoundaryCondition b = *this;
        b.emissivity = emissivity_;
        b.radiation_ambient = ambient_;
        return b;
    }
};

/// \returns "temperature", "flux", "convection" or "radiation".
std::string to_string(BoundaryKind kind);

/// Throws std::invalid_argument, naming `where`, when a value is non-finite, alpha < 0, a
/// radiating condition has an emissivity outside (0, 1] or an ambient temperature <= 0 K, or a
/// temperature condition carries radiation.
void validate(const BoundaryCondition& bc, const std::string& where);

}  // namespace sphheat
