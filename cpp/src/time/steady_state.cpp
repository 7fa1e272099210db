#include "sphheat/time/steady_state.hpp"
#include "sphheat/geometry/particles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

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
// |C^T b| below this fraction of C^T |b| means the inputs balance when weighed by the particle
// heat capacities (exact data, no solve involved): only the refusal's advice depends on it.
constexpr double zero_input = 1e-9;
// Existence (see solve_steady): z_p abs(rate_p) over sum_{i != p} z_i abs(rate_i) is at most 1
// for a balanced problem (an identity; z's own error moves it by ~1e-11 relative), and a net
// input above 10x what the other rows' residuals carry is a refusal. The z-free figure with C
// for z decides alone only when it is <= 1 (then z is not solved) or when z's solve fails (then
// with 100: on a box z_i / C_i runs from 1/8 at a corner to 1 inside, so a balanced problem
// stays below 8x).
constexpr double drift_margin = 10.0;
constexpr double drift_margin_without_z = 1e2;
// The relative residual the conserved heat capacities are solved to (whatever the steady tol:
// they give the refusal's figures, printed to 6 digits, and the public function's result).
constexpr double z_tol = 1e-11;

// A with each row in `rows` replaced by the identity's: fixed particles (whose rows of A are
// zero) and, for an all-flux cloud, the pinned one.
SparseRowMatrix identity_rows(const SparseRowMatrix& a, const std::vector<int>& rows) {
    SparseRowMatrix k = a;
    std::vector<Eigen::Triplet<double>> id;
    id.reserve(rows.size());
    for (int i : rows) {
        k.row(i) *= 0.0;
        id.emplace_back(i, i, 1.0);
    }
    SparseRowMatrix d(k.rows(), k.cols());
    d.setFromTriplets(id.begin(), id.end());
    k += d;
    k.prune(0.0);
    return k;
}

// A with row p replaced by e_p^T (regular for a strongly connected all-flux cloud).
SparseRowMatrix pin_row(const SparseRowMatrix& a, int p) { return identity_rows(a, {p}); }

const char* not_connected =
    "the cloud is not one connected body (its directed stencil graph is not strongly connected: some particles "
    "do not exchange heat both ways with the rest, so each part has its own level)";

// z from K = pin_row(A, p) (given as k), factorised in `solver`: for z with A^T z = 0, K^T z = z_p (e_p - a_p),
// a_p = A^T e_p; so z = z_p K^-T (e_p - a_p). Scaled so that sum z = sum C.
Eigen::VectorXd null_vector(const LinearSolver& solver, const SparseRowMatrix& a, const SparseRowMatrix& k,
                            const Eigen::VectorXd& heat_capacity, int p) {
    const int n = static_cast<int>(a.rows());
    Eigen::VectorXd r = -(a.transpose() * Eigen::VectorXd::Unit(n, p));
    r[p] += 1.0;
    Eigen::VectorXd z = heat_capacity / heat_capacity[p];  // BiCGSTAB's start: exact for a symmetric scheme
    const std::string what = "the conserved heat capacities (the left null vector of the all-flux rate matrix)";
    solver.solve_transposed(r, z, what, z_tol);
    // Two steps of iterative refinement: the heat balances weighed by z (Solver::boundary_heat_rate)
    // close only as well as z^T A = 0 holds, and one LU solve leaves z^T A at the round-off of
    // A's largest entries times the condition number.
    for (int step = 0; step < 2; ++step) {
        const Eigen::VectorXd e = r - k.transpose() * z;
        Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
        solver.solve_transposed(e, d, what, z_tol);
        z += d;
    }
    if (!(z.minCoeff() > 1e-12 * z.cwiseAbs().maxCoeff()))
        throw std::invalid_argument(std::string("the conserved heat capacities are not all positive (min ") + fmt(z.minCoeff()) +
                                    " against max " + fmt(z.maxCoeff()) + "): " + not_connected);
    z *= heat_capacity.sum() / z.sum();
    return z;
}

}  // namespace

Eigen::VectorXd conserved_heat_capacities(const SparseRowMatrix& a, const Eigen::VectorXd& heat_capacity,
                                          const SteadyOptions& o) {
    const int n = static_cast<int>(a.rows());
    const std::string w = "conserved_heat_capacities: ";
    if (a.cols() != n || n < 1)
        throw std::invalid_argument(w + "the rate matrix is " + std::to_string(n) + " x " + std::to_string(a.cols()) +
                                    "; it must be square and not empty");
    if (heat_capacity.size() != n)
        throw std::invalid_argument(w + "heat_capacity has " + std::to_string(heat_capacity.size()) +
                                    " values; the rate matrix has " + std::to_string(n) + " rows");
    if (o.pinned < 0 || o.pinned >= n)
        throw std::invalid_argument(w + "the pinned particle " + std::to_string(o.pinned) + " is not one of the " +
                                    std::to_string(n));
    if (!(std::isfinite(heat_capacity[o.pinned]) && heat_capacity[o.pinned] != 0.0))
        throw std::invalid_argument(w + "heat_capacity[" + std::to_string(o.pinned) + "] (the pinned particle's) is " +
                                    fmt(heat_capacity[o.pinned]) + "; it must be finite and non-zero");
    // Bodies that share no stencil entry (several shells in one file) each conserve their own heat:
    // z is found per connected component of the stencil graph, scaled to that component's heat
    // capacity.
    std::vector<int> parent(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) parent[static_cast<size_t>(i)] = i;
    const auto root = [&](int i) {
        while (parent[static_cast<size_t>(i)] != i) i = parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
        return i;
    };
    for (int i = 0; i < n; ++i)
        for (SparseRowMatrix::InnerIterator it(a, i); it; ++it) {
            const int ri = root(i), rj = root(static_cast<int>(it.col()));
            if (ri != rj) parent[static_cast<size_t>(std::max(ri, rj))] = std::min(ri, rj);
        }
    // The particles of each component, in increasing index (a component's root is its first).
    std::vector<int> slot(static_cast<size_t>(n), -1);
    std::vector<std::vector<int>> members;
    for (int i = 0; i < n; ++i) {
        const int r = root(i);
        if (r == i) slot[static_cast<size_t>(i)] = static_cast<int>(members.size()), members.emplace_back();
        members[static_cast<size_t>(slot[static_cast<size_t>(r)])].push_back(i);
    }
    // "auto" solves K^T z with K's sparse LU (LinearSolver::solve_transposed): factorised here,
    // where a failure means the cloud is not one body.
    const auto solve_one = [&](const SparseRowMatrix& sub, const Eigen::VectorXd& c, int pinned) {
        LinearSolver solver(o.linear_solver == "auto" ? std::string("direct") : o.linear_solver, z_tol, o.max_iterations);
        const SparseRowMatrix k = pin_row(sub, pinned);
        try {
            solver.factorise(k, "the conserved heat capacities");
        } catch (const std::runtime_error& e) {
            throw std::invalid_argument(std::string(e.what()) + ": " + not_connected);
        }
        return null_vector(solver, sub, k, c, pinned);
    };
    if (members.size() == 1) return solve_one(a, heat_capacity, o.pinned);
    Eigen::VectorXd z(n);
    std::vector<int> local(static_cast<size_t>(n), -1);
    for (const std::vector<int>& ids : members) {
        const int m = static_cast<int>(ids.size());
        for (int q = 0; q < m; ++q) local[static_cast<size_t>(ids[static_cast<size_t>(q)])] = q;
        std::vector<Eigen::Triplet<double>> entries;
        Eigen::VectorXd c(m);
        for (int q = 0; q < m; ++q) {
            c[q] = heat_capacity[ids[static_cast<size_t>(q)]];
            for (SparseRowMatrix::InnerIterator it(a, ids[static_cast<size_t>(q)]); it; ++it)
                entries.emplace_back(q, local[static_cast<size_t>(it.col())], it.value());
        }
        SparseRowMatrix sub(m, m);
        sub.setFromTriplets(entries.begin(), entries.end());
        // The pinned particle of the component: o.pinned where it lies in it, else its first.
        const int pinned = root(o.pinned) == ids.front() ? local[static_cast<size_t>(o.pinned)] : 0;
        if (!(std::isfinite(c[pinned]) && c[pinned] != 0.0))
            throw std::invalid_argument(w + "heat_capacity[" + std::to_string(ids[static_cast<size_t>(pinned)]) +
                                        "] is " + fmt(c[pinned]) + "; it must be finite and non-zero");
        const Eigen::VectorXd zc = solve_one(sub, c, pinned);
        for (int q = 0; q < m; ++q) z[ids[static_cast<size_t>(q)]] = zc[q];
    }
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
    if (!singular && o.has_reference) {
        throw std::invalid_argument(
            "a reference level was given, but the temperature or convection boundaries already fix the steady level; "
            "drop the reference");
    }
    // K T = r: A's rows at free particles, identity rows (A's are zero) at fixed ones; for the
    // singular case the pinned particle's equation (o.pinned, particle 0 by default) is replaced by
    // T = 0 and the level set afterwards.
    const int pin0 = o.pinned;
    Eigen::VectorXd r = -b;
    std::vector<int> pins;
    for (int i = 0; i < n; ++i) {
        const bool pin = p.fixed[static_cast<size_t>(i)] || (singular && i == pin0);
        if (!pin) continue;
        pins.push_back(i);
        r[i] = singular ? 0.0 : p.fixed_value[i];
    }
    // For an all-flux cloud (no fixed particle) this is pin_row(a, pin0), the K whose
    // factorisation null_vector reuses below.
    const SparseRowMatrix k = identity_rows(a, pins);
    LinearSolver solver(o.linear_solver, o.tol, o.max_iterations);
    if (t.size() != n) t = Eigen::VectorXd::Zero(n);
    SolveReport s;
    try {
        solver.factorise(k, "steady state");
    } catch (const std::runtime_error& e) {
        // With every boundary a flux, K is regular iff the stencil graph is strongly connected.
        if (singular) throw std::invalid_argument(std::string(e.what()) + "; with every boundary a prescribed flux, this means that " + not_connected);
        throw;
    }
    // An all-flux solve that misses tol still decides existence from its iterate (a net input
    // makes BiCGSTAB stagnate near tol: the refusal is then the useful message).
    std::string unconverged;
    try {
        s = solver.solve(r, t, "steady state");
    } catch (const std::runtime_error& e) {
        if (!singular || !t.allFinite()) throw;
        unconverged = e.what();
    }
    // The rates, the floor and the existence test below use the solve's own answer (T_p = 0), not
    // the field shifted to the reference level: A 1 = 0 only to round-off, so a shift by a large
    // level (300 K) would raise the floor and let a larger imbalance pass than at level 0.
    rep.iterations = s.iterations;
    rep.residual = s.residual;
    rep.linear_solver = s.method;
    Eigen::VectorXd rate = a * t + b;
    for (int i = 0; i < n; ++i)
        if (p.fixed[static_cast<size_t>(i)]) rate[i] = 0.0;
    rep.rate_residual = rate.cwiseAbs().maxCoeff();
    if (singular) {
        // Existence (Fredholm: a steady state exists iff z^T b = 0, z^T A = 0, z > 0 the heat
        // capacities the scheme conserves, not C: its stencils are not symmetric). It is decided
        // here, from the solve, not from z: the rows i != p of K T = r say rate_i = (A T + b)_i = 0
        // to the solve's residual, so z^T b = z^T rate = z_p rate_p + sum_{i != p} z_i rate_i
        // exactly. A net input therefore collects at the pinned particle, C_p rate_p ~ z^T b,
        // whatever the tolerance, while for z^T b = 0 it can only be what the other rows leave,
        // at most sum_{i != p} z_i abs(rate_i) / z_p (C for z: within max(z_i / C_i) / (z_p / C_p)).
        // A threshold on z^T b / z^T abs(b) would instead sit near z's own accuracy (1e-11 and
        // worse on big clouds, growing with K's condition number): here z only weighs residuals.
        // No z solve when the C-weighted ratio is <= 1 (b = 0, or a balanced problem whose drift
        // sits in the noise).
        const double eps = std::numeric_limits<double>::epsilon();
        const double floor = 16.0 * eps * heat_capacity.cwiseAbs().sum() * (b.cwiseAbs().maxCoeff() + rho * t.cwiseAbs().maxCoeff());
        auto drift_ratio = [&](const Eigen::VectorXd& w) {
            double held = 0.0;
            for (int i = 0; i < n; ++i)
                if (i != pin0) held += std::abs(w[i] * rate[i]);
            return std::abs(w[pin0] * rate[pin0]) / (held + floor);
        };
        rep.drift_ratio = drift_ratio(heat_capacity);
        bool refuse = false;
        std::string figures;
        if (rep.drift_ratio > 1.0) {
            try {
                const Eigen::VectorXd z = null_vector(solver, a, k, heat_capacity, pin0);
                rep.drift_ratio = drift_ratio(z);
                refuse = rep.drift_ratio > drift_margin;
                figures = "the mean temperature rises by " + fmt(z.dot(b) / z.sum()) +
                          " K/s for ever (weighted by the heat capacities the scheme conserves; times the body's heat "
                          "capacity, this is the net heat input in W)";
            } catch (const std::runtime_error& e) {  // BiCGSTAB on K^T did not converge (a z not positive,
                                                     // std::invalid_argument, is not one body: it propagates)
                refuse = rep.drift_ratio > drift_margin_without_z;
                figures = "the net input collects as a drift of " + fmt(rate[pin0]) + " K/s at particle " +
                          std::to_string(o.pinned_label >= 0 ? o.pinned_label : pin0) +
                          " (the mean rise is not given: " + e.what() + ")";
            }
        }
        if (refuse) {
            const bool balanced_by_volume =
                std::abs(heat_capacity.dot(b)) <= zero_input * heat_capacity.dot(b.cwiseAbs());
            const std::string advice =
                balanced_by_volume
                    ? std::string("the inputs balance when weighed by the particle volumes, but the positive scheme does not "
                                  "conserve those exactly on this cloud; step in time instead, or add a temperature or "
                                  "convection boundary")
                    : std::string("balance the inputs or add a temperature or convection boundary");
            throw std::invalid_argument("no steady state exists: every boundary is a prescribed flux and " + figures + "; " +
                                        advice);
        }
        if (!unconverged.empty()) throw std::runtime_error(unconverged);
        if (!o.has_reference) {
            throw std::invalid_argument(
                "the steady temperature level is undetermined: every boundary is a prescribed flux with zero net heat "
                "input, so T + any constant is also steady; give a reference level (the heat-weighted mean temperature)");
        }
        t.array() += o.reference - heat_capacity.dot(t) / heat_capacity.sum();
        rep.level_fixed = true;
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
