#pragma once
/// \file forcing.hpp
/// The forcing hook: boundary terms of dT/dt = A T + b that depend on the time or on the
/// temperature, rewritten in the semi-discrete problem before every rate evaluation.
///
/// A temperature-dependent condition n' . grad T = kappa(T) is linearised about the stage
/// temperatures T*, kappa = c0 + c1 T with c1 = kappa'(T*) and c0 = kappa(T*) - c1 T*, so the rate
/// A(T*) T* + b(T*) is the exact (nonlinear) rate at T*. Explicit integrators refresh about each
/// stage; implicit ones iterate the refresh about their latest iterate (Newton on the face terms).
/// (Minimal version of the hook of branch "vardata", for radiation; the two are to be reconciled.)

#include <memory>

#include <Eigen/Core>

namespace sphheat {

struct SemiDiscrete;

/// The time- and temperature-dependent parts of a SemiDiscrete problem.
class Forcing {
public:
    virtual ~Forcing() = default;
    /// Rewrites the dependent entries of `p` (diagonal of p.direct, p.direct_b) for the time
    /// `time` and the linearisation about the N temperatures `t_star`.
    /// \throws std::runtime_error for a temperature the condition cannot take (naming the particle).
    virtual void update(SemiDiscrete& p, double time, const Eigen::VectorXd& t_star) = 0;
    /// \returns true when update depends on the temperatures (implicit steps then iterate).
    virtual bool nonlinear() const = 0;
    /// \returns the temperatures about which an explicit stability limit is to be taken, given the
    /// current ones: an upper bound of what the linearised diagonal reaches while temperatures
    /// stay within the range of the initial and ambient ones (radiation: max(T_i, ambient)).
    virtual Eigen::VectorXd stiffest(const Eigen::VectorXd& t) const = 0;
};

}  // namespace sphheat
