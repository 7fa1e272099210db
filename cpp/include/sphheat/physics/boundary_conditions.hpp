#pragma once
/// \file boundary_conditions.hpp
/// The kinds of thermal boundary condition (paper eq. 7, and radiation), one per patch, with data
/// that may vary in space and time (datum.hpp).

#include <cstdint>
#include <string>

#include "sphheat/physics/datum.hpp"

namespace sphheat {

/// Kind of a patch's boundary condition.
enum class BoundaryKind : std::uint8_t {
    temperature = 0,  ///< 1st kind: T = value.
    flux = 1,         ///< 2nd kind: lambda dT/dn = value (heat flux density into the body; > 0 heats).
    convection = 2,   ///< 3rd kind: lambda dT/dn = alpha (ambient - T).
    radiation = 3,    ///< radiation alone: lambda dT/dn = eps sigma (Ta^4 - T^4) (T, Ta in kelvin).
};

/// The Stefan-Boltzmann constant sigma, W/(m^2 K^4) (CODATA 2018).
constexpr double stefan_boltzmann = 5.670374419e-8;

/// A boundary condition. Units: temperatures in K (or any consistent unit), flux in W/m^2,
/// alpha in W/(m^2 K), with n the outward unit normal. A patch with no condition set is
/// insulated: flux 0. Each datum is a constant, one value per particle of the patch (in the
/// order of Solver::patch_particles) or a table in time (Datum).
///
/// Radiation is a term added to a flux or convection condition (or alone, kind radiation, on an
/// otherwise insulated patch): with emissivity > 0 the patch's condition becomes
/// lambda dT/dn = [q or alpha (ambient - T) or 0] + emissivity sigma (radiation_ambient^4 - T^4),
/// temperatures in kelvin. Its two data are constants.
struct BoundaryCondition {
    BoundaryKind kind = BoundaryKind::flux;
    Datum value = 0.0;    ///< prescribed temperature (temperature) or flux density (flux)
    Datum alpha = 0.0;    ///< heat transfer coefficient (convection), >= 0
    Datum ambient = 0.0;  ///< ambient temperature (convection)
    double emissivity = 0.0;         ///< radiation: in (0, 1]; 0 means the patch does not radiate
    double radiation_ambient = 0.0;  ///< radiation: temperature of the surroundings, K, > 0

    /// \returns true when the patch radiates (emissivity > 0).
    bool radiates() const { return emissivity > 0.0; }

    /// \returns T = t on the patch.
    static BoundaryCondition temperature(Datum t) { return {BoundaryKind::temperature, std::move(t), 0.0, 0.0}; }
    /// \returns lambda dT/dn = q on the patch (q > 0 heats the body).
    static BoundaryCondition flux(Datum q) { return {BoundaryKind::flux, std::move(q), 0.0, 0.0}; }
    /// \returns lambda dT/dn = alpha (ambient - T) on the patch.
    static BoundaryCondition convection(Datum alpha, Datum ambient) {
        return {BoundaryKind::convection, 0.0, std::move(alpha), std::move(ambient)};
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

    /// \returns true when the face data must be evaluated afresh at every stage: a datum is a table
    /// in time, or the patch radiates (its linearisation follows the temperature).
    bool varies() const;
    /// \returns true when the coefficient c1 of the face form (face_coefficients) can change between
    /// stages (a convection alpha table, radiation), so that the operator A changes, not only b.
    bool operator_varies() const;
};

/// The condition on one boundary membership in the unit-normal form n' . grad T = c0 + c1 T.
struct FaceCoefficients {
    double c0 = 0.0, c1 = 0.0;
};

/// \returns c0, c1 of `bc` at `time` for the particle at position `index` of the patch's
/// per-particle order, with scale = 1 / |Lambda n| (flux: c0 = q scale; convection:
/// c0 = alpha Ta scale, c1 = -alpha scale; temperature: 0, 0). `temperature` is the particle's
/// temperature T*, about which radiation is linearised, exact at T = T*: it adds
/// c1 -= 4 eps sigma T*^3 scale (so c1 stays <= 0) and c0 += eps sigma (Ta^4 + 3 T*^4) scale.
FaceCoefficients face_coefficients(const BoundaryCondition& bc, double time, Eigen::Index index, double scale,
                                   double temperature);

/// \returns "temperature", "flux", "convection" or "radiation".
std::string to_string(BoundaryKind kind);

/// Throws std::invalid_argument, naming `where` and the entry, when a value is non-finite or
/// alpha < 0 (in any entry of its datum), or a radiating condition has an emissivity outside
/// (0, 1], an ambient temperature <= 0 K, or is a temperature condition.
void validate(const BoundaryCondition& bc, const std::string& where);

}  // namespace sphheat
