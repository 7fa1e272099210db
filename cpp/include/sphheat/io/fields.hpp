#pragma once
/// \file fields.hpp
/// A solver's fields as ParaView files from a program (Python's Solver.write_fields and
/// write_series): one .vtu of the current state, or a .pvd series written as a run advances.

#include <string>
#include <utility>
#include <vector>

namespace sphheat {

class Solver;

/// \returns the .vtu document (vtk.hpp, Float64) of the solver's current state at time(): point
/// data "T" (K or °C, N values), "q" (lambda grad T as Solver::flux(), W/m^2, N x 3), "class" (UInt8,
/// the ParticleClass codes) and, for each patch, a UInt8 field "patch:NAME" (1 on the patch's
/// particles, 0 elsewhere); field data "TimeValue".
std::string solver_fields_document(Solver& s);

/// Writes solver_fields_document(s) to `path` atomically.
/// \throws std::runtime_error naming the path when it cannot be written.
void write_solver_fields(const std::string& path, Solver& s);

/// A .pvd series in a directory: field files fields_NNNNNN.vtu (the step number, as `sphheat run`
/// names them) and series.pvd listing them with their times, rewritten after each file.
class FieldSeries {
public:
    /// \param directory made if missing; \param every write at every this many steps (0: only
    /// the first record and the last step of each advance, as output.every = 0 of a case file).
    /// \throws std::invalid_argument for every < 0; std::runtime_error when the directory cannot be made.
    FieldSeries(std::string directory, long every);
    /// Writes the state as the file of step `step` and rewrites series.pvd.
    /// \throws std::runtime_error when a file cannot be written.
    void write(Solver& s, long step);
    /// \returns true when step `step` is due under `every` (the last step of an advance is due anyway).
    bool due(long step) const { return every_ > 0 && step % every_ == 0; }
    /// \returns the (time, file name) entries written so far.
    const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }
    const std::string& directory() const { return directory_; }
    long every() const { return every_; }

private:
    std::string directory_;
    long every_;
    std::vector<std::pair<double, std::string>> entries_;
    long last_step_ = -1;
};

}  // namespace sphheat
