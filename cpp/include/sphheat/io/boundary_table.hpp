#pragma once
/// \file boundary_table.hpp
/// What `sphheat run` reports per boundary patch (boundaries.csv) and the heat balance of a run
/// (run.json, "heat_balance"); docs/guide/outputs.md describes both files.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/physics/datum.hpp"
#include "sphheat/solver.hpp"

namespace sphheat {

/// The rows of boundaries.csv: per patch of the cloud (ParticleSet::patch_names, in that order),
/// the heat rate into the body through it (W, Solver::boundary_heat_rate: positive = heat into
/// the body), its area (m^2, the sum of Solver::boundary_areas over its memberships) and the
/// min / mean / max temperature of its particles (K; the mean unweighted, over
/// Solver::patch_particles). The rate and area columns exist only where the scheme has boundary
/// areas: the positive scheme, with conserved volumes found. Otherwise (the paper and damped
/// schemes, conserved volumes refused, or not asked for) the table has the temperature columns
/// only and unavailable() says why.
class BoundaryTable {
public:
    /// Finds each patch's particles and, where available and `rates` is true, its area (this
    /// solves the conserved volumes once, Solver::boundary_areas; `rates` false skips that, the
    /// case's output.heat_rates = false).
    explicit BoundaryTable(Solver& s, bool rates = true);
    /// \returns true when the table carries the heat rate and area columns.
    bool has_rates() const { return unavailable_.empty(); }
    /// \returns why the rates are missing (empty when they are there).
    const std::string& unavailable() const { return unavailable_; }
    const std::vector<std::string>& patches() const { return patches_; }
    /// \returns the area of each patch (m^2; empty without rates).
    const Eigen::VectorXd& areas() const { return areas_; }
    /// \returns the comment lines and the column names, each line ending in a newline.
    std::string header() const;
    /// \returns one line per patch at the solver's current state, its first cell `t`.
    std::string rows(Solver& s, double t) const;

private:
    std::vector<std::string> patches_;
    std::vector<std::vector<int>> members_;  // each patch's particles (cloud order)
    Eigen::VectorXd areas_;
    std::string unavailable_;
};

/// The heat balance of a run, weighted by the conserved volumes y (Solver::conserved_volumes): the
/// net heat input, sources sum_i y_i Q_i(t) plus the boundary heat rates of every patch (W),
/// against the change of the conserved heat content H = sum_i y_i rho_i c_i T_i (J). Over each step
/// of length dt the input is integrated as dt ((1 - w) P(t) + w P(t + dt)), P the net input at the
/// step's ends and w the integrator's weight of the end: 0 for euler, theta for theta (both make
/// the integral equal to the change of H to round-off, or to the linear solver's tolerance, where
/// prescribed temperatures do not vary in time), 1/2 for rk2 and rkl2 (the trapezoidal rule:
/// second order in dt, not round-off).
class HeatBalance {
public:
    /// \param table its has_rates() says whether a balance can be given.
    /// \param source the volumetric source Q (W/m^3) as the case gives it (a constant or a table).
    /// \param integrator the integrator's name; \param theta its theta (integrator "theta").
    HeatBalance(const BoundaryTable& table, const Datum& source, const std::string& integrator, double theta);
    bool available() const { return available_; }
    /// Starts the integral at the solver's current state.
    void start(Solver& s);
    /// Adds the step that has just brought the solver to its current state.
    void after_step(Solver& s);
    /// \returns the sources at the current state (W, weighted by y).
    double sources(Solver& s) const;
    /// \returns sum_i y_i rho_i c_i T_i at the current state (J).
    static double conserved_heat_content(Solver& s);
    /// \returns the run.json object of a run (from start() to the current state), or, without
    /// rates, an object giving the reason.
    std::string json(Solver& s) const;
    /// \returns the run.json object of a steady state (its SteadyReport's net input and balance).
    static std::string steady_json(const BoundaryTable& table, Solver& s, const SteadyReport& report, const Datum& source);

private:
    bool available_;
    std::string unavailable_;
    Datum source_;
    double weight_;  // of the step's end
    std::string rule_;
    double t0_ = 0.0, h0_ = 0.0, plain0_ = 0.0, t_ = 0.0, last_ = 0.0, integral_ = 0.0;
    long steps_ = 0;
};

}  // namespace sphheat
