#pragma once
/// \file case_file.hpp
/// The TOML case file of the `sphheat` command: what to solve, how, and what to write.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/physics/boundary_conditions.hpp"
#include "sphheat/geometry/box.hpp"
#include "sphheat/geometry/shape.hpp"
#include "sphheat/discretisation/operators.hpp"
#include "sphheat/geometry/patch_select.hpp"
#include "sphheat/time/adaptive.hpp"
#include "sphheat/time/integrator.hpp"
#include "sphheat/time/steady_state.hpp"

namespace sphheat {

/// One [[boundary]] entry: a condition on a list of patches.
struct BoundarySpec {
    std::vector<std::string> patches;
    /// Patches chosen by place (`{ near = [x, y, z] }`, `{ normal = [x, y, z], tolerance = 5 }`),
    /// each naming one patch once the cloud is built (select_patch).
    std::vector<PatchSelector> places;
    BoundaryCondition bc;
    /// CSV files of x,y,z,value rows (paths resolved against the case file; empty: none) whose
    /// values replace bc.value (value or q), bc.alpha, bc.ambient, matched to the patch particles
    /// by position (run.hpp).
    std::string value_file, alpha_file, ambient_file;
    int line = 0;  ///< line of the entry in the case file, for messages
};

/// A parsed case file. Every key is listed, with its unit, by case_file_keys().
struct CaseFile {
    std::string path;  ///< the file it came from
    std::string text;  ///< its contents, as read
    // [geometry]
    std::string geometry = "box";  ///< "box", "particles", "surface", "sphere", "cylinder" or "shape"
    Eigen::Vector3d lower = Eigen::Vector3d::Constant(-1), upper = Eigen::Vector3d::Constant(1);
    double dx = 0.0;
    BoxVolumes volumes = BoxVolumes::uniform;
    std::string particles_file;  ///< CSV x,y,z,volume (geometry = "particles"), relative to the case file
    std::string boundary_file;   ///< CSV particle,patch,nx,ny,nz (geometry = "particles")
    ShapePtr shape;              ///< geometry = "sphere", "cylinder" or "shape" (a CSG expression of parts)
    double interior_depth = 0.5; ///< geometry.interior_depth (shapes): interior particles keep this times dx from the surface
    std::string surface_file;    ///< .stl/.obj (geometry = "surface"), relative to the case file
    double feature_angle = 30.0; ///< degrees (geometry = "surface")
    double surface_scale = 1.0;  ///< multiplies the surface file's coordinates (geometry = "surface")
    double weld_tolerance = 1e-7;  ///< vertex weld distance over the bounding-box diagonal (geometry = "surface")
    std::string bodies = "union";  ///< "union" or "keep": overlapping shells (geometry = "surface")
    // [method]
    double h = 0.0;          ///< smoothing length, or 0 to use h_over_dx * dx
    std::optional<double> h_over_dx;  ///< empty: default_h_over_dx(scheme, support) (solver.hpp)
    TypeIINeighbours type_ii = TypeIINeighbours::known;
    std::string scheme = "positive";  ///< "positive", "paper" or "damped"
    double damping = 0.005;        ///< beta of the damped scheme
    std::string support = "compact";  ///< positive scheme: "compact" or "fixed" (see SolverOptions::support)
    std::string order = "given";   ///< the solver's internal particle order: "given" or "morton"
    // [material], [initial], [source]
    double rho = 1.0, c = 1.0;
    Eigen::Vector3d conductivity = Eigen::Vector3d::Ones();
    double initial_temperature = 0.0;
    Datum source = 0.0;  ///< source.Q: a constant or a table in time
    std::vector<BoundarySpec> boundaries;
    // [time]
    double t_end = 0.0, dt = 0.0;  ///< dt is 0 for adaptive steps
    bool adaptive = false;         ///< time.dt = "auto" (or omitted, with rkl2 or theta)
    bool dt_default = false;       ///< time.dt omitted: euler and rk2 take Solver::explicit_dt() (run.cpp sets dt)
    AdaptiveOptions adaptive_options;  ///< time.rtol, time.atol, time.dt_initial, time.dt_max
    IntegratorOptions integrator;  ///< time.integrator, time.theta, time.linear_solver, time.tol, time.max_iterations
    int time_line = 0;             ///< line of the [time] table, for messages
    // [steady] (or time.steady = true): solve A T = -b instead of stepping
    bool steady = false;
    SteadyOptions steady_options;  ///< steady.tol, steady.reference, steady.linear_solver, steady.max_iterations
    // [output]
    long every = 0;                      ///< write fields every this many steps (0: never)
    std::vector<double> times;           ///< and at these times (the first step at or after each)
    std::vector<Eigen::Vector3d> probes; ///< probe points
    std::string exact = "none";          ///< "none", "paper_r" or "paper_n"
    bool fields = true;                  ///< write .vtu/.pvd
    std::string precision = "float64";  ///< .vtu floating-point arrays: "float64" or "float32" (T stays float64)
    bool heat_rates = true;              ///< boundaries.csv rates and areas, run.json heat balance (conserved volumes)
    int probes_line = 0;                 ///< line of output.probes, for messages
    int exact_line = 0;
};

/// One key that parse_case_file accepts: the parser's own key list, printed by `sphheat keys`
/// and checked against the manual's case-file table (docs/guide/case-file.md).
struct CaseKey {
    const char* key;      ///< "table.key"; the keys of a [[boundary]] entry are "boundary.KEY"
    const char* type;     ///< TOML type, or the accepted strings
    const char* unit;     ///< SI unit, or "-"
    const char* fallback; ///< default value, or "required" (with the condition in brackets)
    const char* meaning;  ///< one line for the manual
};

/// \returns every key parse_case_file accepts, in the manual's order. The parser refuses to read
/// a key that is not in this list (std::logic_error), so the list cannot fall behind the parser.
const std::vector<CaseKey>& case_file_keys();

/// \returns the case in `path`.
/// \throws std::invalid_argument with "FILE:LINE: message" for a TOML syntax error, an unknown
/// key, a wrong type, a missing required key or an out-of-range value (the key named).
CaseFile parse_case_file(const std::string& path);

}  // namespace sphheat
