#pragma once
/// \file run.hpp
/// Running a case file: building the solver it describes, stepping it with progress, and writing
/// the outputs (fields as .vtu/.pvd, probes.csv, errors.csv, run.json).

#include <atomic>
#include <string>

#include "sphheat/io/case_file.hpp"
#include "sphheat/solver.hpp"

namespace sphheat {

/// How a run reports and where it writes.
struct RunOptions {
    std::string out_dir = "out";
    int threads = 0;                          ///< 0: OMP_NUM_THREADS, else 2
    bool quiet = false;                       ///< no progress output
    const std::atomic<int>* stop = nullptr;   ///< set to a signal number to stop after the current step
    /// Non-empty: continue the run whose outputs are in this folder (which then is out_dir) from
    /// its last complete field output, with the same case file (checked by its hash, restart.hpp).
    /// probes.csv and errors.csv are cut after the restart step and series.pvd after its time;
    /// field files of later steps are removed. A run killed at any step and resumed ends equal,
    /// bit for bit, to the uninterrupted run.
    std::string resume_dir;
};

/// The cloud a case describes and its smoothing length, before any solver is made.
struct CaseCloud {
    ParticleSet particles;
    double h;  ///< method.h, or h_over_dx * dx (the value build_solver gives the solver)
};

/// \returns the cloud of the case's geometry (box, shape, surface or particle files), made without
/// neighbours, stencils or checks of the solver, so that it can be written and looked at where
/// the solver refuses it (`sphheat check --write-cloud`). `cloud` receives its report; warnings
/// of a surface are printed to stderr as "warning: ...".
/// \throws std::invalid_argument naming the case file for a bad geometry.
CaseCloud build_cloud(const CaseFile& cf, int threads = 0, CloudReport* cloud = nullptr);

/// \returns the patch names of boundary entry `b` on `particles`: its names (a surface group
/// split at sharp edges expanded to its patches "GROUP_1", ...) and, for each place, the patch it
/// selects (select_patch). \throws std::invalid_argument when a place matches no or several patches.
std::vector<std::string> boundary_patches(const CaseFile& cf, const BoundarySpec& b, const ParticleSet& particles);

/// \returns the solver the case describes (geometry, material, conditions, initial state).
/// \throws std::invalid_argument naming the case file, line and key for a face that does not
/// exist, a bad particle file, or the solver's own complaints.
/// For geometry = "surface", `cloud` (when given) receives the cloud's report; its warnings are
/// also printed to stderr as "warning: ...". A boundary patch that names a surface group split
/// at sharp edges selects all its patches "GROUP_1", "GROUP_2", ...
Solver build_solver(const CaseFile& cf, int threads = 0, CloudReport* cloud = nullptr);
/// \returns the same solver, on a cloud already made by build_cloud(cf).
Solver build_solver(const CaseFile& cf, CaseCloud cloud, int threads = 0);

/// \returns the text of `sphheat check`: particle counts per class, neighbour statistics and the
/// explicit stability limit. Validates the probes too.
/// With `cloud` (geometry = "surface"), also its counts per patch and class, volume check and
/// smallest spacing.
std::string check_report(const CaseFile& cf, Solver& solver, const CloudReport* cloud = nullptr);

/// Runs the case. \returns 0 when t_end was reached, 128 + the signal number when stopped.
/// \throws std::invalid_argument, with resume_dir set, for a missing folder, one without a field
/// output, a steady case, or a case file whose hash differs from the one that wrote the fields
/// (naming both hashes).
int run_case(const CaseFile& cf, const RunOptions& options);

}  // namespace sphheat
