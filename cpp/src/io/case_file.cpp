#include "sphheat/io/case_file.hpp"

#include <cctype>
#include <cmath>
#include <functional>
#include <map>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "sphheat/geometry/csg.hpp"
#include "sphheat/time/linear_solve.hpp"

namespace sphheat {

const std::vector<CaseKey>& case_file_keys() {
    // Keep in step with parse_case_file below: TableReader::get refuses any key not listed here.
    static const std::vector<CaseKey> keys = {
        {"geometry.type", "\"box\", \"particles\", \"surface\", \"sphere\", \"cylinder\" or \"shape\"", "-", "\"box\"",
         "box lattice, a cloud read from files, a closed STL/OBJ surface, an analytic shape or a CSG combination of them"},
        {"geometry.lower", "[x, y, z]", "m", "[-1, -1, -1]", "lower corner of the box (box)"},
        {"geometry.upper", "[x, y, z]", "m", "[1, 1, 1]", "upper corner of the box (box)"},
        {"geometry.dx", "number", "m", "required (box)", "lattice spacing; every edge a whole multiple of it"},
        {"geometry.volumes", "\"uniform\" or \"trapezoid\"", "-", "\"uniform\"",
         "box particle volumes: dx^3 each, or halved per face so that they sum to the box"},
        {"geometry.particles", "path", "-", "required (particles)",
         "CSV with header `x,y,z,volume` (m, m^3), or a `.vtu` with point data `volume`; relative to the case file"},
        {"geometry.boundary", "path", "-", "none",
         "CSV with header `particle,patch,nx,ny,nz`: one row per (particle, patch) membership, outward normal"},
        {"geometry.file", "path", "-", "required (surface)", "`.stl` (binary or ASCII), `.obj`, `.ply` or `.off`, relative to the case file"},
        {"geometry.weld_tolerance", "number", "-", "1e-7", "surface: vertices closer than this times the bounding-box diagonal are merged"},
        {"geometry.bodies", "string", "-", "\"union\"",
         "surface: \"union\" unites shells that intersect or touch into one body, \"keep\" keeps each a body of its own"},
        {"geometry.feature_angle", "number", "degrees", "30",
         "surface: an edge whose two triangles' normals differ by more is sharp; in (0, 180)"},
        {"geometry.scale", "number", "-", "1", "surface: multiplies the file's coordinates (1e-3 for a file in mm, to get m)"},
        {"geometry.center", "[x, y, z]", "m", "[0, 0, 0]", "centre (sphere; cylinder: midpoint of the axis)"},
        {"geometry.radius", "number", "m", "required (sphere, cylinder)", "radius"},
        {"geometry.length", "number", "m", "required (cylinder)", "length along the axis"},
        {"geometry.axis", "[x, y, z]", "-", "[0, 0, 1]", "cylinder axis (normalised)"},
        {"geometry.interior_depth", "number", "dx", "0.5",
         "interior particles keep this times dx from the surface (sphere, cylinder, shape)"},
        {"geometry.csg", "string", "-", "required (shape)",
         "expression over part names: `|` or `+` union, `-` difference, `&` intersection (binds tighter), parentheses"},
        {"geometry.parts.NAME.kind", "\"box\", \"cylinder\" or \"sphere\"", "-", "required (shape)",
         "one primitive of the CSG expression, with that primitive's keys below"},
        {"geometry.parts.NAME.lower", "[x, y, z]", "m", "[-1, -1, -1]", "lower corner (box part)"},
        {"geometry.parts.NAME.upper", "[x, y, z]", "m", "[1, 1, 1]", "upper corner (box part)"},
        {"geometry.parts.NAME.center", "[x, y, z]", "m", "[0, 0, 0]", "centre (sphere and cylinder parts)"},
        {"geometry.parts.NAME.radius", "number", "m", "required (sphere, cylinder part)", "radius"},
        {"geometry.parts.NAME.length", "number", "m", "required (cylinder part)", "length along the axis"},
        {"geometry.parts.NAME.axis", "[x, y, z]", "-", "[0, 0, 1]", "cylinder part axis (normalised)"},
        {"geometry.parts.NAME.prefix", "string", "-", "\"NAME.\"", "put in front of the part's patch names"},
        {"geometry.parts.NAME.names", "table of strings", "-", "none", "new names of some of the part's patches, `old = \"new\"`"},
        {"method.h", "number", "m", "h_over_dx * dx (box, shapes, surfaces); required (particles)", "smoothing length"},
        {"method.h_over_dx", "number", "-", "1.0 (compact), 1.5 (fixed)",
         "h in units of dx (box, shapes, surfaces); 1.5 also for the paper and damped schemes (default_h_over_dx)"},
        {"method.type_ii", "\"known\" or \"all\"", "-", "\"known\"", "neighbours of type II (edge and corner) particles"},
        {"method.scheme", "\"positive\", \"paper\" or \"damped\"", "-", "\"positive\"", "the discretisation"},
        {"method.damping", "number", "-", "0.005", "beta of the damped scheme"},
        {"method.support", "\"compact\" or \"fixed\"", "-", "\"compact\"",
         "positive scheme: each stencil on the smallest feasible support within 2h, or on the full 2h"},
        {"method.order", "\"given\" or \"morton\"", "-", "\"given\"",
         "the order the solver works in (\"morton\": along a space-filling curve, for locality); outputs keep the cloud's order"},
        {"material.rho", "number", "kg/m^3", "1", "density"},
        {"material.c", "number", "J/(kg K)", "1", "specific heat"},
        {"material.conductivity", "number or [kx, ky, kz]", "W/(m K)", "1", "conductivity, isotropic or per axis"},
        {"initial.temperature", "number", "K", "0", "initial temperature"},
        {"source.Q", "number or [[t, Q], ...]", "W/m^3", "0",
         "volumetric heat source: a constant or a piecewise-linear table in time (held constant outside it)"},
        {"boundary.patches", "string, { ... } or [strings and { ... }]", "-", "required",
         "patch names, or \"all\" (box: x-, x+, y-, y+, z-, z+), or patches by place (the three keys below); later entries override earlier ones"},
        {"boundary.patches.near", "[x, y, z]", "m", "none",
         "`patches = { near = [x, y, z] }`: the patch nearest the point (coordinates after `scale`); a point equally near several is an error"},
        {"boundary.patches.normal", "[x, y, z]", "-", "none",
         "`patches = { normal = [0, 0, -1] }`: the patch whose mean outward normal is within `tolerance` of this direction"},
        {"boundary.patches.tolerance", "number", "degrees", "5", "with `normal`: the largest angle, in (0, 180); several matches are an error"},
        {"boundary.kind", "\"temperature\", \"flux\", \"convection\" or \"radiation\"", "-", "required",
         "condition kind; patches without an entry are insulated"},
        {"boundary.value", "number, [[t, v], ...] or \"file.csv\"", "K", "required (temperature)",
         "imposed temperature (a table in time, or a CSV file of x,y,z,value rows: see below)"},
        {"boundary.q", "number, [[t, q], ...] or \"file.csv\"", "W/m^2", "required (flux)", "flux into the body, `lambda dT/dn = q`"},
        {"boundary.alpha", "number, [[t, alpha], ...] or \"file.csv\"", "W/(m^2 K)", "required (convection)",
         "heat transfer coefficient, `lambda dT/dn = alpha (ambient - T)`"},
        {"boundary.ambient", "number, [[t, Ta], ...] or \"file.csv\"", "K", "required (convection, radiation)",
         "ambient temperature (of the radiation too where `emissivity` is given: then a number > 0)"},
        {"boundary.emissivity", "number", "-", "required (radiation); none (convection)",
         "emissivity in (0, 1]: adds `eps sigma (ambient^4 - T^4)` to `lambda dT/dn` (kelvin; positive scheme)"},
        {"time.t_end", "number", "s", "required", "end time"},
        {"time.dt", "number or \"auto\"", "s", "the provable step (euler, rk2); \"auto\" (rkl2, theta)",
         "time step, checked against the stability limit for euler and rk2; \"auto\": adaptive steps (step doubling, `time.rtol`, `time.atol`); "
         "omitted: euler and rk2 step at `gershgorin_dt` (positive scheme) or `stable_dt` (paper, damped), re-evaluated where tables or radiation change the operator, rkl2 and theta take \"auto\""},
        {"time.rtol", "number", "-", "1e-3", "dt = \"auto\": relative tolerance of the local error estimate at each particle"},
        {"time.atol", "number", "K", "1e-6", "dt = \"auto\": absolute tolerance of the local error estimate"},
        {"time.dt_initial", "number", "s", "t_end / 100", "dt = \"auto\": first trial step"},
        {"time.dt_max", "number", "s", "none", "dt = \"auto\": largest step (euler and rk2 are also held to the stability limit)"},
        {"time.integrator", "\"euler\", \"rk2\", \"rkl2\" or \"theta\"", "-", "\"euler\"", "the time integrator"},
        {"time.theta", "number", "-", "1", "theta of the `theta` integrator, in [0.5, 1] (1 backward Euler, 0.5 Crank-Nicolson)"},
        {"time.linear_solver", "\"auto\", \"bicgstab\", \"bicgstab_ilut\" or \"direct\"", "-", "\"auto\"",
         "sparse solver of the `theta` integrator (Jacobi- or ILUT-preconditioned BiCGSTAB, or sparse LU with refinement; \"auto\": the three in that order until one reaches `tol`)"},
        {"time.tol", "number", "-", "1e-12", "normwise backward error every linear solve must reach, in (0, 1): max abs(K x - r) / (norm_inf(K) max abs(x) + max abs(r))"},
        {"time.max_iterations", "whole number", "-", "1000", "BiCGSTAB iterations per solve"},
        {"time.steady", "true or false", "-", "false", "solve the steady state instead of stepping (same as a `[steady]` table)"},
        {"steady.tol", "number", "-", "1e-12", "normwise backward error of the steady solve, as `time.tol`"},
        {"steady.linear_solver", "\"auto\", \"bicgstab\", \"bicgstab_ilut\" or \"direct\"", "-", "\"auto\"", "as `time.linear_solver`"},
        {"steady.max_iterations", "whole number", "-", "5000", "BiCGSTAB iterations of the steady solve"},
        {"steady.reference", "number", "K", "none",
         "heat-weighted mean temperature for an all-flux problem with zero net input (its level is otherwise free)"},
        {"output.every", "whole number", "steps", "0",
         "write fields (and errors) every this many steps; step 0 and the last step always"},
        {"output.times", "[numbers]", "s", "[]", "also write at the first step at or after each of these times"},
        {"output.probes", "[[x, y, z], ...]", "m", "[]", "probe points; each must lie in the domain"},
        {"output.exact", "\"none\", \"paper_r\" or \"paper_n\"", "-", "\"none\"",
         "exact solution to compare with (the paper's cube cases)"},
        {"output.fields", "true or false", "-", "true", "write `.vtu` and `.pvd` files"},
        {"output.precision", "\"float64\" or \"float32\"", "-", "\"float64\"",
         "floating-point arrays of the `.vtu` files; float32 halves them, T stays float64 (a restart reads it)"},
        {"output.heat_rates", "true or false", "-", "true",
         "heat rates and areas in `boundaries.csv` and the heat balance in `run.json` (positive scheme; solves the conserved "
         "volumes once at set-up, a sparse LU: false skips it and writes the patch temperatures only)"},
    };
    return keys;
}

namespace {

// True when the parser's key list holds `key` (a "table.key"), or, for a (sub-)table name, some key of it.
bool listed(const std::string& raw, bool table) {
    // The parts of a CSG shape are named by the user: geometry.parts.NAME.KEY.
    std::string key = raw;
    const std::string parts = "geometry.parts.";
    if (key.compare(0, parts.size(), parts) == 0 && key.size() > parts.size()) {
        const size_t dot = key.find('.', parts.size());
        key = parts + "NAME" + (dot == std::string::npos ? std::string() : key.substr(dot));
    }
    for (const CaseKey& k : case_file_keys()) {
        const std::string name = k.key;
        // A sub-table (e.g. geometry.parts) is listed through its keys.
        if (name.compare(0, key.size() + 1, key + ".") == 0 || (!table && name == key)) return true;
    }
    return false;
}

}  // namespace

namespace {

// Reads one TOML table, remembering which keys were used, so that unknown keys can be reported
// with their line.
class TableReader {
public:
    TableReader(const std::string& path, const toml::table& t, std::string name)
        : path_(path), t_(t), name_(std::move(name)) {}

    [[noreturn]] void fail(const toml::node* at, const std::string& key, const std::string& msg) const {
        const int line = at ? static_cast<int>(at->source().begin.line) : static_cast<int>(t_.source().begin.line);
        throw std::invalid_argument(path_ + ":" + std::to_string(line) + ": " + qualified(key) + ": " + msg);
    }
    std::string qualified(const std::string& key) const { return name_.empty() || key.empty() ? key.empty() ? name_ : key : name_ + "." + key; }
    const std::string& path() const { return path_; }
    int line_of(const std::string& key) const {
        const toml::node* n = t_.get(key);
        return n ? static_cast<int>(n->source().begin.line) : static_cast<int>(t_.source().begin.line);
    }

    const toml::node* get(const std::string& key) {
        if (!listed(name_.empty() ? key : qualified(key), name_.empty()))
            throw std::logic_error("case-file parser reads '" + qualified(key) + "', which case_file_keys() does not list");
        used_.insert(key);
        return t_.get(key);
    }
    bool has(const std::string& key) const { return t_.contains(key); }

    double number(const std::string& key, double fallback, bool required = false) {
        const toml::node* n = get(key);
        if (!n) {
            if (required) fail(nullptr, key, "required key is missing");
            return fallback;
        }
        if (!n->is_number()) fail(n, key, std::string("expected a number, found ") + type_name(*n));
        const double v = n->value<double>().value();
        if (!std::isfinite(v)) fail(n, key, "must be finite");
        return v;
    }
    // A number, a table [[t0, v0], [t1, v1], ...] or a string naming a CSV file of x,y,z,value
    // rows (returned in `file`, relative to the case file, matched to particles later).
    Datum datum(const std::string& key, bool required, std::string& file, bool non_negative = false) {
        const toml::node* n = get(key);
        file.clear();
        if (!n) {
            if (required) fail(nullptr, key, "required key is missing");
            return Datum(0.0);
        }
        if (n->is_number()) {
            const double v = n->value<double>().value();
            if (!std::isfinite(v)) fail(n, key, "must be finite");
            if (non_negative && v < 0.0) fail(n, key, "must be >= 0");
            return Datum(v);
        }
        if (n->is_string()) {
            file = n->value<std::string>().value();
            if (file.empty()) fail(n, key, "expected a CSV file name, found an empty string");
            return Datum(0.0);
        }
        const toml::array* a = n->as_array();
        if (!a || a->empty())
            fail(n, key, std::string("expected a number, a table [[t0, v0], [t1, v1], ...] or a CSV file name, found ") + type_name(*n));
        std::vector<std::pair<double, double>> pts;
        for (const auto& e : *a) {
            const toml::array* row = e.as_array();
            if (!row || row->size() != 2 || !row->get(0)->is_number() || !row->get(1)->is_number())
                fail(&e, key, "each table row must be [t, value] (two numbers)");
            pts.emplace_back(row->get(0)->value<double>().value(), row->get(1)->value<double>().value());
            if (non_negative && pts.back().second < 0.0) fail(&e, key, "table values must be >= 0");
        }
        try {
            return Datum::table(pts, qualified(key));
        } catch (const std::invalid_argument& err) {
            fail(n, key, err.what());
        }
    }
    double positive(const std::string& key, double fallback, bool required = false) {
        const double v = number(key, fallback, required);
        if (has(key) && !(v > 0.0)) fail(get(key), key, "must be > 0, is " + fmt(v));
        return v;
    }
    std::string string(const std::string& key, const std::string& fallback, bool required = false) {
        const toml::node* n = get(key);
        if (!n) {
            if (required) fail(nullptr, key, "required key is missing");
            return fallback;
        }
        if (!n->is_string()) fail(n, key, std::string("expected a string, found ") + type_name(*n));
        return n->value<std::string>().value();
    }
    bool boolean(const std::string& key, bool fallback) {
        const toml::node* n = get(key);
        if (!n) return fallback;
        if (!n->is_boolean()) fail(n, key, std::string("expected true or false, found ") + type_name(*n));
        return n->value<bool>().value();
    }
    Eigen::Vector3d vec3(const toml::node* n, const std::string& key) const {
        const toml::array* a = n->as_array();
        if (!a || a->size() != 3) fail(n, key, "expected an array of 3 numbers");
        Eigen::Vector3d v;
        for (size_t k = 0; k < 3; ++k) {
            const toml::node& e = *a->get(k);
            if (!e.is_number()) fail(&e, key, "expected an array of 3 numbers");
            v[static_cast<Eigen::Index>(k)] = e.value<double>().value();
        }
        if (!v.allFinite()) fail(n, key, "must be finite");
        return v;
    }
    Eigen::Vector3d vec3(const std::string& key, const Eigen::Vector3d& fallback) {
        const toml::node* n = get(key);
        return n ? vec3(n, key) : fallback;
    }
    std::vector<std::string> strings(const std::string& key) {
        const toml::node* n = get(key);
        if (!n) fail(nullptr, key, "required key is missing");
        if (n->is_string()) return {n->value<std::string>().value()};
        const toml::array* a = n->as_array();
        if (!a || a->empty()) fail(n, key, "expected a string or a non-empty array of strings");
        std::vector<std::string> out;
        for (const auto& e : *a) {
            if (!e.is_string()) fail(&e, key, "expected a string or a non-empty array of strings");
            out.push_back(e.value<std::string>().value());
        }
        return out;
    }
    // Reports the first key of this table that no accessor asked for.
    void finish() const {
        for (const auto& [k, v] : t_) {
            if (!used_.count(std::string(k.str()))) {
                throw std::invalid_argument(path_ + ":" + std::to_string(k.source().begin.line) + ": unknown key '" +
                                            qualified(std::string(k.str())) + "'");
            }
        }
    }
    static std::string fmt(double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    }
    static const char* type_name(const toml::node& n) {
        if (n.is_string()) return "a string";
        if (n.is_boolean()) return "a boolean";
        if (n.is_array()) return "an array";
        if (n.is_table()) return "a table";
        if (n.is_number()) return "a number";
        return "a date or time";
    }

private:
    const std::string& path_;
    const toml::table& t_;
    std::string name_;
    std::set<std::string> used_;
};

// One `{ near = [...] }` or `{ normal = [...], tolerance = T }` table of boundary.patches.
PatchSelector read_place(const std::string& path, const toml::node& n) {
    TableReader t(path, *n.as_table(), "boundary.patches");
    const bool near = t.has("near"), normal = t.has("normal");
    if (near == normal) t.fail(&n, "", "give one of `near = [x, y, z]` or `normal = [x, y, z]`");
    PatchSelector s;
    try {
        if (near) {
            if (t.has("tolerance")) t.fail(t.get("tolerance"), "tolerance", "goes with `normal`, not with `near`");
            s = PatchSelector::near(t.vec3(t.get("near"), "near"));
        } else {
            const toml::node* dir = t.get("normal");
            s = PatchSelector::normal(t.vec3(dir, "normal"), t.number("tolerance", 5.0));
        }
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        if (msg.rfind(path, 0) == 0) throw;
        t.fail(&n, near ? "near" : "normal", msg);
    }
    t.finish();
    return s;
}

// boundary.patches: a name, a place table, or an array of names and place tables.
void read_patches(TableReader& r, BoundarySpec& spec) {
    const toml::node* n = r.get("patches");
    const std::string expected = "expected a patch name, a table { near = [x, y, z] } or { normal = [x, y, z] }, or a non-empty array of them";
    if (!n) r.fail(nullptr, "patches", "required key is missing");
    if (n->is_string()) {
        spec.patches.push_back(n->value<std::string>().value());
        return;
    }
    if (n->is_table()) {
        spec.places.push_back(read_place(r.path(), *n));
        return;
    }
    const toml::array* a = n->as_array();
    if (!a || a->empty()) r.fail(n, "patches", expected);
    for (const auto& e : *a) {
        if (e.is_string()) spec.patches.push_back(e.value<std::string>().value());
        else if (e.is_table()) spec.places.push_back(read_place(r.path(), e));
        else r.fail(&e, "patches", expected);
    }
}

const toml::table& subtable(TableReader& root, const std::string& path, const std::string& name, bool required) {
    static const toml::table empty;
    const toml::node* n = root.get(name);
    if (!n) {
        if (required) throw std::invalid_argument(path + ":1: required table [" + name + "] is missing");
        return empty;
    }
    if (!n->is_table()) root.fail(n, name, "expected a table [" + name + "]");
    return *n->as_table();
}

// One primitive of [geometry.parts.NAME] (or the [geometry] table itself for sphere/cylinder).
// Radiation keys of a [[boundary]] entry: the emissivity in (0, 1], and an ambient temperature in
// kelvin above 0 (the entry's `ambient`).
double radiation_emissivity(TableReader& r) {
    const double eps = r.number("emissivity", 0.0, true);
    if (!(eps > 0.0 && eps <= 1.0)) r.fail(r.get("emissivity"), "emissivity", "must be in (0, 1], is " + TableReader::fmt(eps));
    return eps;
}

double radiation_ambient(TableReader& r, double ambient) {
    if (!(ambient > 0.0))
        r.fail(r.get("ambient"), "ambient", "must be > 0 K where the patch radiates (absolute temperature), is " + TableReader::fmt(ambient));
    return ambient;
}

ShapePtr read_primitive(const std::string& path, TableReader& t, const std::string& kind) {
    try {
        if (kind == "box") return make_box_shape(t.vec3("lower", Eigen::Vector3d::Constant(-1)), t.vec3("upper", Eigen::Vector3d::Ones()));
        if (kind == "sphere") return make_sphere(t.vec3("center", Eigen::Vector3d::Zero()), t.positive("radius", 0.0, true));
        if (kind == "cylinder")
            return make_cylinder(t.vec3("center", Eigen::Vector3d::Zero()), t.positive("radius", 0.0, true), t.positive("length", 0.0, true),
                                 t.vec3("axis", Eigen::Vector3d::UnitZ()));
    } catch (const std::invalid_argument& e) {
        if (std::string(e.what()).rfind(path, 0) == 0) throw;
        t.fail(nullptr, kind, e.what());
    }
    t.fail(t.get("kind"), "kind", "expected \"box\", \"cylinder\" or \"sphere\", found \"" + kind + "\"");
}

// A CSG expression over part names: expr := term (('|' | '-') term)*, term := factor ('&'
// factor)*, factor := NAME | '(' expr ')'.
class CsgParser {
public:
    CsgParser(const std::string& text, const std::map<std::string, ShapePtr>& parts, std::function<void(const std::string&)> fail)
        : s_(text), parts_(parts), fail_(std::move(fail)) {}
    ShapePtr parse() {
        ShapePtr r = expr();
        skip();
        if (at_ < s_.size()) fail_("unexpected '" + s_.substr(at_, 1) + "' at column " + std::to_string(at_ + 1));
        return r;
    }

private:
    void skip() {
        while (at_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[at_]))) ++at_;
    }
    ShapePtr expr() {
        ShapePtr a = term();
        for (skip(); at_ < s_.size() && (s_[at_] == '|' || s_[at_] == '-' || s_[at_] == '+'); skip()) {
            const char op = s_[at_++];
            ShapePtr b = term();
            a = combine(op == '-' ? CsgOp::subtract : CsgOp::unite, a, b);
        }
        return a;
    }
    ShapePtr term() {
        ShapePtr a = factor();
        for (skip(); at_ < s_.size() && s_[at_] == '&'; skip()) {
            ++at_;
            a = combine(CsgOp::intersect, a, factor());
        }
        return a;
    }
    ShapePtr factor() {
        skip();
        if (at_ < s_.size() && s_[at_] == '(') {
            ++at_;
            ShapePtr r = expr();
            skip();
            if (at_ >= s_.size() || s_[at_] != ')') fail_("missing ')'");
            ++at_;
            return r;
        }
        const size_t start = at_;
        while (at_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[at_])) || s_[at_] == '_')) ++at_;
        const std::string name = s_.substr(start, at_ - start);
        if (name.empty()) fail_("expected a part name at column " + std::to_string(start + 1));
        const auto it = parts_.find(name);
        if (it == parts_.end()) {
            std::string known;
            for (const auto& [k, v] : parts_) known += (known.empty() ? "" : ", ") + k;
            fail_("no part '" + name + "' in [geometry.parts] (parts: " + known + ")");
        }
        return it->second;
    }
    ShapePtr combine(CsgOp op, ShapePtr a, ShapePtr b) {
        try {
            return make_csg(op, std::move(a), std::move(b));
        } catch (const std::invalid_argument& e) {
            fail_(e.what());
        }
        return nullptr;
    }
    const std::string& s_;
    const std::map<std::string, ShapePtr>& parts_;
    std::function<void(const std::string&)> fail_;
    size_t at_ = 0;
};

}  // namespace

CaseFile parse_case_file(const std::string& path) {
    CaseFile cf;
    cf.path = path;
    {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw std::invalid_argument(path + ": cannot read the case file");
        std::ostringstream s;
        s << in.rdbuf();
        cf.text = s.str();
    }
    toml::table top;
    try {
        top = toml::parse(cf.text, path);
    } catch (const toml::parse_error& e) {
        throw std::invalid_argument(path + ":" + std::to_string(e.source().begin.line) + ": TOML syntax error: " +
                                    std::string(e.description()));
    }
    TableReader root(path, top, "");

    {
        TableReader g(path, subtable(root, path, "geometry", true), "geometry");
        cf.geometry = g.string("type", "box");
        if (cf.geometry == "box") {
            cf.lower = g.vec3("lower", cf.lower);
            cf.upper = g.vec3("upper", cf.upper);
            cf.dx = g.positive("dx", 0.0, true);
            const std::string v = g.string("volumes", "uniform");
            if (v != "uniform" && v != "trapezoid") g.fail(g.get("volumes"), "volumes", "expected \"uniform\" or \"trapezoid\", found \"" + v + "\"");
            cf.volumes = box_volumes_from_string(v);
        } else if (cf.geometry == "particles") {
            cf.particles_file = g.string("particles", "", true);
            cf.boundary_file = g.string("boundary", "");
        } else if (cf.geometry == "sphere" || cf.geometry == "cylinder") {
            cf.dx = g.positive("dx", 0.0, true);
            cf.interior_depth = g.positive("interior_depth", 0.5);
            cf.shape = read_primitive(path, g, cf.geometry);
        } else if (cf.geometry == "shape") {
            cf.dx = g.positive("dx", 0.0, true);
            cf.interior_depth = g.positive("interior_depth", 0.5);
            const toml::node* parts = g.get("parts");
            if (!parts || !parts->is_table()) g.fail(parts, "parts", "expected [geometry.parts.NAME] tables, one per primitive");
            std::map<std::string, ShapePtr> named;
            for (const auto& [key, node] : *parts->as_table()) {
                const std::string name(key.str());
                if (!node.is_table()) g.fail(&node, "parts." + name, "expected a table [geometry.parts." + name + "]");
                TableReader t(path, *node.as_table(), "geometry.parts." + name);
                const std::string kind = t.string("kind", "", true);
                ShapePtr shape = read_primitive(path, t, kind);
                // Patches are called NAME.PATCH unless the part says otherwise.
                const std::string prefix = t.string("prefix", name + ".");
                std::map<std::string, std::string> rename;
                if (const toml::node* n = t.get("names")) {
                    if (!n->is_table()) t.fail(n, "names", "expected a table of old = \"new\" patch names");
                    for (const auto& [k, v] : *n->as_table()) {
                        if (!v.is_string()) t.fail(&v, "names", "expected a table of old = \"new\" patch names");
                        rename[std::string(k.str())] = v.value<std::string>().value();
                    }
                }
                try {
                    shape = make_renamed(shape, prefix, rename);
                } catch (const std::invalid_argument& e) {
                    t.fail(t.get("names"), "names", e.what());
                }
                t.finish();
                named[name] = shape;
            }
            const std::string expr = g.string("csg", "", true);
            const toml::node* at = g.get("csg");
            cf.shape = CsgParser(expr, named, [&](const std::string& msg) { g.fail(at, "csg", msg); }).parse();
        } else if (cf.geometry == "surface") {
            cf.surface_file = g.string("file", "", true);
            cf.dx = g.positive("dx", 0.0, true);
            cf.feature_angle = g.positive("feature_angle", 30.0);
            if (cf.feature_angle >= 180.0) g.fail(g.get("feature_angle"), "feature_angle", "must be below 180 degrees");
            cf.surface_scale = g.positive("scale", 1.0);
            cf.weld_tolerance = g.number("weld_tolerance", 1e-7);
            if (!(cf.weld_tolerance >= 0.0)) g.fail(g.get("weld_tolerance"), "weld_tolerance", "must be >= 0");
            cf.bodies = g.string("bodies", "union");
            if (cf.bodies != "union" && cf.bodies != "keep")
                g.fail(g.get("bodies"), "bodies", "expected \"union\" or \"keep\", found \"" + cf.bodies + "\"");
        } else {
            g.fail(g.get("type"), "type",
                   "expected \"box\", \"particles\", \"surface\", \"sphere\", \"cylinder\" or \"shape\", found \"" + cf.geometry + "\"");
        }
        g.finish();
    }
    {
        TableReader m(path, subtable(root, path, "method", false), "method");
        cf.h = m.positive("h", 0.0);
        if (m.has("h_over_dx")) cf.h_over_dx = m.positive("h_over_dx", 0.0);
        if (cf.geometry == "particles" && cf.h == 0.0) m.fail(nullptr, "h", "required for geometry type \"particles\"");
        const std::string t = m.string("type_ii", "known");
        if (t != "known" && t != "all") m.fail(m.get("type_ii"), "type_ii", "expected \"known\" or \"all\", found \"" + t + "\"");
        cf.type_ii = type_ii_neighbours_from_string(t);
        cf.scheme = m.string("scheme", "positive");
        if (cf.scheme != "positive" && cf.scheme != "paper" && cf.scheme != "damped")
            m.fail(m.get("scheme"), "scheme",
                   "expected \"positive\", \"paper\" or \"damped\", found \"" + cf.scheme + "\"");
        cf.damping = m.number("damping", 0.005);
        if (cf.damping < 0.0) m.fail(m.get("damping"), "damping", "must be >= 0");
        cf.support = m.string("support", "compact");
        if (cf.support != "compact" && cf.support != "fixed")
            m.fail(m.get("support"), "support", "expected \"compact\" or \"fixed\", found \"" + cf.support + "\"");
        cf.order = m.string("order", "given");
        if (cf.order != "given" && cf.order != "morton")
            m.fail(m.get("order"), "order", "expected \"given\" or \"morton\", found \"" + cf.order + "\"");
        m.finish();
    }
    {
        TableReader m(path, subtable(root, path, "material", false), "material");
        cf.rho = m.positive("rho", 1.0);
        cf.c = m.positive("c", 1.0);
        const toml::node* k = m.get("conductivity");
        if (k && k->is_number()) {
            cf.conductivity.setConstant(m.positive("conductivity", 1.0));
        } else if (k) {
            cf.conductivity = m.vec3(k, "conductivity");
            if ((cf.conductivity.array() <= 0.0).any()) m.fail(k, "conductivity", "every component must be > 0");
        }
        m.finish();
    }
    {
        TableReader m(path, subtable(root, path, "initial", false), "initial");
        cf.initial_temperature = m.number("temperature", 0.0);
        m.finish();
    }
    {
        TableReader m(path, subtable(root, path, "source", false), "source");
        std::string file;
        const toml::node* q = m.has("Q") ? m.get("Q") : nullptr;
        cf.source = m.datum("Q", false, file);
        if (!file.empty()) m.fail(q, "Q", "a CSV file is not supported for the source; give a number or a table [[t, Q], ...]");
        m.finish();
    }
    if (const toml::node* b = root.get("boundary")) {
        const toml::array* arr = b->as_array();
        if (!arr) root.fail(b, "boundary", "expected [[boundary]] entries");
        for (const auto& e : *arr) {
            if (!e.is_table()) root.fail(&e, "boundary", "expected [[boundary]] entries");
            TableReader r(path, *e.as_table(), "boundary");
            BoundarySpec spec;
            spec.line = static_cast<int>(e.source().begin.line);
            read_patches(r, spec);
            const std::string kind = r.string("kind", "", true);
            const auto with_dir = [](const std::string& f) { return f; };  // resolved by run.cpp
            std::string f0, f1;
            if (kind == "temperature") {
                spec.bc = BoundaryCondition::temperature(r.datum("value", true, f0));
                spec.value_file = with_dir(f0);
            } else if (kind == "flux") {
                spec.bc = BoundaryCondition::flux(r.datum("q", true, f0));
                spec.value_file = with_dir(f0);
            } else if (kind == "convection") {
                const Datum alpha = r.datum("alpha", true, f0, true);
                spec.bc = BoundaryCondition::convection(alpha, r.datum("ambient", true, f1));
                spec.alpha_file = with_dir(f0);
                spec.ambient_file = with_dir(f1);
                if (r.has("emissivity")) {
                    const Datum& ambient = spec.bc.ambient;
                    if (ambient.kind() != Datum::Kind::constant)
                        r.fail(r.get("ambient"), "ambient", "must be a number where the patch radiates (emissivity given)");
                    spec.bc = spec.bc.with_radiation(radiation_emissivity(r), radiation_ambient(r, ambient.constant()));
                }
            } else if (kind == "radiation") {
                const double eps = radiation_emissivity(r);
                spec.bc = BoundaryCondition::radiation(eps, radiation_ambient(r, r.number("ambient", 0.0, true)));
            } else {
                r.fail(r.get("kind"), "kind",
                       "expected \"temperature\", \"flux\", \"convection\" or \"radiation\", found \"" + kind + "\"");
            }
            r.finish();
            cf.boundaries.push_back(spec);
        }
    }
    {
        cf.steady = root.has("steady");
        {
            TableReader st(path, subtable(root, path, "steady", false), "steady");
            SteadyOptions& so = cf.steady_options;
            so.tol = st.number("tol", so.tol);
            if (!(so.tol > 0.0 && so.tol < 1.0)) st.fail(st.get("tol"), "tol", "must be in (0, 1)");
            so.linear_solver = st.string("linear_solver", so.linear_solver);
            if (!is_linear_solver(so.linear_solver))
                st.fail(st.get("linear_solver"), "linear_solver", "expected \"auto\", \"bicgstab\", \"bicgstab_ilut\" or \"direct\", found \"" + so.linear_solver + "\"");
            const double it = st.number("max_iterations", so.max_iterations);
            if (it < 1 || it != std::floor(it) || it > 1e9) st.fail(st.get("max_iterations"), "max_iterations", "expected a whole number >= 1");
            so.max_iterations = static_cast<int>(it);
            so.has_reference = st.has("reference");
            so.reference = st.number("reference", 0.0);
            st.finish();
        }
        const bool time_required = !cf.steady && !(root.has("time") && top["time"]["steady"].value_or(false));
        const toml::table& tt = subtable(root, path, "time", !cf.steady);
        cf.time_line = static_cast<int>(tt.source().begin.line);
        TableReader t(path, tt, "time");
        cf.steady = t.boolean("steady", false) || cf.steady;
        cf.t_end = t.positive("t_end", 0.0, time_required);
        if (const toml::node* n = t.has("dt") ? t.get("dt") : nullptr; n && n->is_string()) {
            if (n->value<std::string>().value() != "auto")
                t.fail(n, "dt", "expected a number or \"auto\", found \"" + n->value<std::string>().value() + "\"");
            cf.adaptive = true;
        } else {
            cf.dt = t.positive("dt", 0.0, false);
            cf.dt_default = !t.has("dt");
        }
        // Without time.dt, rkl2 and theta take "auto" (euler and rk2 take the provable step, run.cpp).
        IntegratorOptions& io = cf.integrator;
        io.name = t.string("integrator", io.name);
        if (io.name != "euler" && io.name != "rk2" && io.name != "rkl2" && io.name != "theta")
            t.fail(t.get("integrator"), "integrator",
                   "expected \"euler\", \"rk2\", \"rkl2\" or \"theta\", found \"" + io.name + "\"");
        if (cf.dt_default && (io.name == "rkl2" || io.name == "theta")) cf.adaptive = true;
        AdaptiveOptions& ao = cf.adaptive_options;
        for (const char* key : {"rtol", "atol", "dt_initial", "dt_max"}) {
            if (t.has(key) && !cf.adaptive)
                t.fail(t.get(key), key, "applies only to adaptive steps: set time.dt = \"auto\" (or omit time.dt with rkl2 or theta) or remove it");
        }
        ao.rtol = t.number("rtol", ao.rtol);
        if (!(ao.rtol >= 0.0)) t.fail(t.get("rtol"), "rtol", "must be >= 0");
        ao.atol = t.number("atol", ao.atol);
        if (!(ao.atol >= 0.0)) t.fail(t.get("atol"), "atol", "must be >= 0");
        if (!(ao.rtol > 0.0 || ao.atol > 0.0)) t.fail(t.get("rtol"), "rtol", "rtol and atol must not both be 0");
        ao.dt_initial = t.positive("dt_initial", 0.0);
        ao.dt_max = t.positive("dt_max", 0.0);
        io.theta = t.number("theta", io.theta);
        if (!(io.theta >= 0.5 && io.theta <= 1.0)) t.fail(t.get("theta"), "theta", "must be in [0.5, 1] (1 backward Euler, 0.5 Crank-Nicolson)");
        io.linear_solver = t.string("linear_solver", io.linear_solver);
        if (!is_linear_solver(io.linear_solver))
            t.fail(t.get("linear_solver"), "linear_solver", "expected \"auto\", \"bicgstab\", \"bicgstab_ilut\" or \"direct\", found \"" + io.linear_solver + "\"");
        io.tol = t.number("tol", io.tol);
        if (!(io.tol > 0.0 && io.tol < 1.0)) t.fail(t.get("tol"), "tol", "must be in (0, 1)");
        const double it = t.number("max_iterations", io.max_iterations);
        if (it < 1 || it != std::floor(it) || it > 1e9) t.fail(t.get("max_iterations"), "max_iterations", "expected a whole number >= 1");
        io.max_iterations = static_cast<int>(it);
        t.finish();
    }
    {
        TableReader o(path, subtable(root, path, "output", false), "output");
        const double every = o.number("every", 0.0);
        if (every < 0.0 || every != std::floor(every)) o.fail(o.get("every"), "every", "expected a whole number of steps >= 0");
        cf.every = static_cast<long>(every);
        if (const toml::node* n = o.get("times")) {
            const toml::array* a = n->as_array();
            if (!a) o.fail(n, "times", "expected an array of numbers");
            for (const auto& e : *a) {
                if (!e.is_number()) o.fail(&e, "times", "expected an array of numbers");
                const double v = e.value<double>().value();
                if (!(v >= 0.0) || !std::isfinite(v)) o.fail(&e, "times", "times must be finite and >= 0");
                cf.times.push_back(v);
            }
        }
        if (const toml::node* n = o.get("probes")) {
            cf.probes_line = static_cast<int>(n->source().begin.line);
            const toml::array* a = n->as_array();
            if (!a) o.fail(n, "probes", "expected an array of [x, y, z] points");
            for (const auto& e : *a) cf.probes.push_back(o.vec3(&e, "probes"));
        }
        cf.exact = o.string("exact", "none");
        cf.exact_line = o.line_of("exact");
        if (cf.exact != "none" && cf.exact != "paper_r" && cf.exact != "paper_n")
            o.fail(o.get("exact"), "exact", "expected \"none\", \"paper_r\" or \"paper_n\", found \"" + cf.exact + "\"");
        cf.fields = o.boolean("fields", true);
        cf.precision = o.string("precision", "float64");
        cf.heat_rates = o.boolean("heat_rates", true);
        if (cf.precision != "float64" && cf.precision != "float32")
            o.fail(o.get("precision"), "precision", "expected \"float64\" or \"float32\", found \"" + cf.precision + "\"");
        o.finish();
    }
    root.finish();
    return cf;
}

}  // namespace sphheat
