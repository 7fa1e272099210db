#pragma once
/// \file restart.hpp
/// Restarting a case run (`sphheat run CASE --resume DIR`): the state a field file carries, the
/// case-file hash that ties it to its case, and finding the last complete field output of a run.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sphheat {

/// \returns the 64-bit FNV-1a hash of `text` (the case file's bytes), stable across machines.
std::uint64_t case_hash(const std::string& text);

/// \returns `hash` as 16 lower-case hex digits, the form error messages and run.json use.
std::string case_hash_hex(std::uint64_t hash);

/// Field-data names of the restart state in a field .vtu (besides "TimeValue").
inline constexpr const char* kRestartStep = "sphheat_step";        ///< Int64: steps taken
inline constexpr const char* kRestartTime = "sphheat_time";        ///< Float64, 17 digits: time
inline constexpr const char* kRestartCaseHash = "sphheat_case_hash";  ///< UInt64: case_hash
/// Float64, 17 digits: the run's smoothing length h (its default changed between versions, so the
/// case-file hash alone does not fix it). Field files written before it existed lack it.
inline constexpr const char* kRestartH = "sphheat_h";
/// Adaptive runs (time.dt = "auto") only: the controller's state after the step.
inline constexpr const char* kRestartNextDt = "sphheat_next_dt";    ///< Float64, 17 digits: the dt tried next (0: default)
inline constexpr const char* kRestartRejected = "sphheat_rejected"; ///< Int64: steps rejected so far

/// The state of a run at one field output.
struct RestartPoint {
    std::string file;               ///< the field file it was read from
    long step = 0;                  ///< steps taken
    double time = 0.0;              ///< simulated time (exact: written with 17 digits)
    std::uint64_t case_hash = 0;    ///< hash of the case file that wrote it
    bool has_h = false;             ///< h was in the file (sphheat versions that store it)
    double h = 0.0;                 ///< the smoothing length of the run that wrote it (exact)
    bool has_adaptive_state = false; ///< next_dt and rejected were in the file
    double next_dt = 0.0;           ///< adaptive runs: the dt the controller tries next (exact)
    long rejected = 0;              ///< adaptive runs: steps rejected so far
    Eigen::VectorXd temperature;    ///< point data "T", N values (Float64 binary, exact)
};

/// \returns the field files "fields_NNNNNN.vtu" in `dir`, by step, latest first (name, step).
/// \throws std::invalid_argument when `dir` is not a folder, or holds no field file.
std::vector<std::pair<std::string, long>> field_files_latest_first(const std::string& dir);

/// \returns the restart state of the field file `path`.
/// \throws std::invalid_argument naming the file when it cannot be read, lacks the restart field
/// data (written by an sphheat before restarts) or point data "T" of `n_particles` values.
RestartPoint read_restart_point(const std::string& path, long n_particles);

/// \returns `text` (a CSV with '#' comments and a header line) keeping the comments, the header
/// and the first `rows` data rows. \throws std::invalid_argument naming `path` when it has fewer.
std::string keep_csv_rows(const std::string& text, size_t rows, const std::string& path);

/// \returns `text` keeping the comments, the header and the data rows whose first cell (the
/// time) is at most `t`.
std::string keep_csv_rows_until(const std::string& text, double t);

/// \returns the (time, file) pairs of a series.pvd document whose time is at most `t`.
std::vector<std::pair<double, std::string>> read_pvd_until(const std::string& text, double t);

}  // namespace sphheat
