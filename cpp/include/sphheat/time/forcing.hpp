#pragma once
/// \file forcing.hpp
/// The forcing hook: what a SemiDiscrete carries when its data vary in time (or with the
/// temperature), and at_stage; the fold of face conditions into the positive scheme's rate is
/// fold_face_conditions (discretisation/positive_laplacian.hpp).
///
/// An integrator calls at_stage(p, stage time, stage temperatures) before every rate evaluation
/// (and once at the end of a step, for the imposed temperatures there). Without a forcing
/// (p.forcing empty: nothing varies) at_stage does nothing, so the constant-data path is
/// unchanged, bit for bit and in cost.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/positive_laplacian.hpp"
#include "sphheat/time/semi_discrete.hpp"

namespace sphheat {

/// Rewrites the time- and temperature-dependent parts of a SemiDiscrete: direct_b and the
/// diagonal of direct (positive scheme), g0 (two-pass schemes), fixed_value and source.
/// Implementations must be deterministic and cost O(boundary memberships) per call.
class Forcing {
public:
    virtual ~Forcing() = default;
    /// Brings `p` to stage time `time`, with temperature-dependent data linearised about the stage
    /// temperatures `t` (N values): kappa = c0 + c1 T exact at T = t. Increments
    /// p.operator_version when an entry of A changed (implicit integrators then refactorise).
    virtual void apply(SemiDiscrete& p, double time, const Eigen::VectorXd& t) = 0;
    /// \returns true when apply can change A (not only b): RKL2 then re-bounds its spectral radius.
    virtual bool changes_operator() const = 0;
    /// \returns true when apply depends on the temperatures (radiation): the linearisation is then
    /// iterated by implicit steps and the steady state (Newton on the face terms).
    virtual bool nonlinear() const { return false; }
    /// \returns the temperatures about which explicit stability limits are taken, given the N
    /// current ones `t` at `time`: for radiation t with each radiating particle raised to its
    /// ambient, max(T_i, Ta), the stiffest linearisation met while temperatures move between the
    /// body's and its surroundings'. The default is t itself.
    virtual Eigen::VectorXd stiffest(double time, const Eigen::VectorXd& t) const {
        (void)time;
        return t;
    }
};

/// \returns true when p has a forcing that depends on the temperatures.
inline bool nonlinear(const SemiDiscrete& p) { return p.forcing && p.forcing->nonlinear(); }

/// If p has a forcing: applies it at (time, t), then writes the imposed temperatures of fixed
/// particles into t. Does nothing otherwise.
void at_stage(SemiDiscrete& p, double time, Eigen::VectorXd& t);

}  // namespace sphheat
