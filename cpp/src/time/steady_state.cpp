#include "sphheat/time/steady_state.hpp"
#include "sphheat/geometry/particles.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sphheat/time/integrator.hpp"
#include "sphheat/time/stability.hpp"
#include "sphheat/time/linear_solve.hpp"
#include "sphheat/time/forcing.hpp"
#include "sphheat/time/stepping.hpp"

namespace sphheat {

namespace {

std::string fmt(double v) { return format_number(v, 6); }

// A 1 = 0 to this fraction of the Gershgorin bound means no row loses heat to a fixed or
// convective boundary: rows then sum to zero up to round-off (measured ~1e-15 relative).
constexpr double singular_rows = 1e-10;
// |z^T b| below this fraction of z^T |b| is a zero net input: opposite fluxes on a symmetric cloud
// cancel to round-off, while a real imbalance is a finite fraction.
constexpr double zero_input = 1e-9;

}  // namespace

Eigen::VectorXd conserved_heat_capacities(const SparseRowMatrix& a, const Eigen::VectorXd& heat_capacity,
                                          const SteadyOptions& o) {
    const int n = static_cast<int>(a.rows());
    const int p = o.pinned;
    // K = A with row p replaced by e_p^T is regular (it is the steady solve's matrix). For z with
    // A^T z = 0: K^T z = z_p (e_p - a_p), a_p = A^T e_p; so z = z_p K^-T (e_p - a_p).
    SparseRowMatrix k = a;
    k.row(p) *= 0.0;
    std::vector<Eigen::Triplet<double>> id{{p, p, 1.0}};
    SparseRowMatrix d(n, n);
    d.setFromTriplets(id.begin(), id.end());
    k += d;
    k.prune(0.0);
    const SparseRowMatrix kt = k.transpose();
    Eigen::VectorXd r = -a.transpose() * Eigen::VectorXd::Unit(n, p);
    r[p] += 1.0;
    // z decides whether a steady state exists (|z^T b| <= zero_input z^T |b|), so it is solved
    // to well below that threshold whatever the steady tolerance.
    LinearSolver solver(o.linear_solver, std::min(o.tol, 1e-11), o.max_iterations);
    solver.factorise(kt, "steady state (the conserved heat capacities)");
    Eigen::VectorXd z = heat_capacity;  // BiCGSTAB's start: exact for a symmetric scheme
    z /= heat_capacity[p];
    solver.solve(r, z, "steady state (the conserved heat capacities)");
    z *= heat_capacity.sum() / z.sum();
    return z;
}

SteadyReport solve_steady(const SemiDiscrete& p, const Eigen::VectorXd& heat_capacity, const SteadyOptions& o,
                          Eigen::VectorXd& t) {
    const int n = p.size();
    if (!(o.tol > 0.0 && o.tol < 1.0)) throw std::invalid_argument("steady tol = " + fmt(o.tol) + " must be in (0, 1)");
    if (o.max_iterations < 1) throw std::invalid_argument("steady max_iterations must be >= 1");
    if (o.has_reference && !std::isfinite(o.reference)) throw std::invalid_argument("steady reference must be finite");
    const SparseRowMatrix a = assemble_matrix(p);
    const Eigen::VectorXd b = assemble_vector(p);
    bool any_fixed = false;
    for (int i = 0; i < n; ++i) any_fixed = any_fixed || p.fixed[static_cast<size_t>(i)];
    const double rho = gershgorin_radius(a);
    const bool singular = !any_fixed && (a * Eigen::VectorXd::Ones(n)).cwiseAbs().maxCoeff() <= singular_rows * rho;
    if (singular && (o.pinned < 0 || o.pinned >= n))
        throw std::invalid_argument("steady state: the pinned particle " + std::to_string(o.pinned) + " is not one of the " + std::to_string(n));
    SteadyReport rep;
    if (singular) {
        // The heat the scheme conserves is z^T T with z^T A = 0, not C^T T: its stencils are
        // not symmetric. By the Fredholm alternative a steady state exists iff z^T b = 0.
        const Eigen::VectorXd z = conserved_heat_capacities(a, heat_capacity, o);
        const double input = z.dot(b);
        const double scale = z.dot(b.cwiseAbs());
        if (std::abs(input) > zero_input * scale) {
            // Inputs balanced by the particle volumes but not by z: the user's data balance, the
            // scheme's discrete balance (its consistency error) does not.
            const bool balanced_by_volume =
                std::abs(heat_capacity.dot(b)) <= zero_input * heat_capacity.dot(b.cwiseAbs());
            throw std::invalid_argument(
                "no steady state exists: every boundary is a prescribed flux and the mean temperature rises by " +
                fmt(input / heat_capacity.sum()) + " K/s for ever (a net heat input of " + fmt(input) +
                " W into the particles' heat capacity of " + fmt(heat_capacity.sum()) + " J/K, in the scheme's own heat balance); " +
                (balanced_by_volume
                     ? std::string("the inputs balance when weighed by the particle volumes, but the positive scheme does not "
                                   "conserve those exactly on this cloud; step in time instead, or add a temperature or "
                                   "convection boundary")
                     : std::string("balance the inputs or add a temperature or convection boundary")));
        }
        if (!o.has_reference) {
            throw std::invalid_argument(
                "the steady temperature level is undetermined: every boundary is a prescribed flux with zero net heat "
                "input, so T + any constant is also steady; give a reference level (the heat-weighted mean temperature)");
        }
        rep.level_fixed = true;
    } else if (o.has_reference) {
        throw std::invalid_argument(
            "a reference level was given, but the temperature or convection boundaries already fix the steady level; "
            "drop the reference");
    }
    // K T = r: A's rows at free particles, identity rows (A's are zero) at fixed ones; for the
    // singular case the pinned particle's equation (o.pinned, particle 0 by default) is replaced by
    // T = 0 and the level set afterwards.
    const int pin0 = o.pinned;
    SparseRowMatrix k = a;
    Eigen::VectorXd r = -b;
    std::vector<Eigen::Triplet<double>> id;
    for (int i = 0; i < n; ++i) {
        const bool pin = p.fixed[static_cast<size_t>(i)] || (singular && i == pin0);
        if (!pin) continue;
        id.emplace_back(i, i, 1.0);
        r[i] = singular ? 0.0 : p.fixed_value[i];
    }
    if (singular) k.row(pin0) *= 0.0;
    SparseRowMatrix d(n, n);
    d.setFromTriplets(id.begin(), id.end());
    k += d;
    k.prune(0.0);
    LinearSolver solver(o.linear_solver, o.tol, o.max_iterations);
    solver.factorise(k, "steady state");
    if (t.size() != n) t = Eigen::VectorXd::Zero(n);
    const SolveReport s = solver.solve(r, t, "steady state");
    if (singular) t.array() += o.reference - heat_capacity.dot(t) / heat_capacity.sum();
    rep.iterations = s.iterations;
    rep.residual = s.residual;
    Eigen::VectorXd rate = a * t + b;
    for (int i = 0; i < n; ++i)
        if (p.fixed[static_cast<size_t>(i)]) rate[i] = 0.0;
    rep.rate_residual = rate.cwiseAbs().maxCoeff();
    // The existence test above weighs the input by the conserved heat capacities z (z^T A = 0),
    // so a zero input there is the exact solvability condition; this check remains for a z solved
    // too loosely, where the solve would put the drift into the pinned particle's dropped equation.
    if (singular) {
        const double allowed = 1e3 * o.tol * (b.cwiseAbs().maxCoeff() + rho * t.cwiseAbs().maxCoeff());
        if (std::abs(rate[pin0]) > allowed) {
            throw std::invalid_argument(
                "no steady state of the discrete problem: every boundary is a prescribed flux, and although the net heat "
                "input is zero, the scheme's discrete balance is not (a drift of " + fmt(rate[pin0]) +
                " K/s remains at particle " + std::to_string(o.pinned_label >= 0 ? o.pinned_label : pin0) + "; the positive scheme is not exactly conservative on irregular clouds); "
                "step in time instead, or add a temperature or convection boundary");
        }
    }
    return rep;
}

SteadyReport solve_steady(SemiDiscrete& p, const Eigen::VectorXd& heat_capacity, const SteadyOptions& o, Eigen::VectorXd& t,
                          double time) {
    if (!nonlinear(p)) {
        if (p.forcing) at_stage(p, time, t);
        return solve_steady(static_cast<const SemiDiscrete&>(p), heat_capacity, o, t);
    }
    if (!(o.nonlinear_tol > 0.0 && o.nonlinear_tol < 1.0))
        throw std::invalid_argument("steady nonlinear_tol = " + fmt(o.nonlinear_tol) + " must be in (0, 1)");
    if (o.max_nonlinear_iterations < 1) throw std::invalid_argument("steady max_nonlinear_iterations must be >= 1");
    const int n = p.size();
    Eigen::VectorXd star = p.forcing->stiffest(time, t), next;
    SteadyReport rep;
    for (int it = 1;; ++it) {
        at_stage(p, time, star);  // also writes the imposed temperatures into star
        next = star;
        rep = solve_steady(static_cast<const SemiDiscrete&>(p), heat_capacity, o, next);
        const double change = (next - star).cwiseAbs().maxCoeff();
        const double size = next.cwiseAbs().maxCoeff();
        star.swap(next);
        rep.nonlinear_iterations = it;
        if (change <= o.nonlinear_tol * size) break;
        if (it >= o.max_nonlinear_iterations || !std::isfinite(change)) {
            throw std::runtime_error("steady state: the radiation linearisation did not converge in " + std::to_string(it) +
                                     " iterations (last change " + fmt(change) + " K against nonlinear_tol " +
                                     fmt(o.nonlinear_tol) + " x " + fmt(size) + " K); raise max_nonlinear_iterations");
        }
    }
    t = star;
    // The residual of the nonlinear rate: relinearised about the solution itself.
    at_stage(p, time, t);
    StepWorkspace w(n);
    Eigen::VectorXd rate(n);
    apply_rate(p, t, w.q, w.tmp, rate, true);
    rep.rate_residual = rate.cwiseAbs().maxCoeff();
    return rep;
}

}  // namespace sphheat
