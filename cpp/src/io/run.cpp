#include "sphheat/io/run.hpp"
#include "sphheat/io/progress.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include "sphheat/verification/error_measures.hpp"
#include "sphheat/verification/exact.hpp"
#include "sphheat/io/atomic.hpp"
#include "sphheat/io/boundary_table.hpp"
#include "sphheat/io/file_queue.hpp"
#include "sphheat/io/vtk.hpp"
#include "sphheat/parallel.hpp"
#include "sphheat/io/probes.hpp"
#include "sphheat/io/restart.hpp"

namespace sphheat {

namespace {

std::string fmt(double v, int precision = 17) { return format_number(v, precision); }

std::string resolve(const CaseFile& cf, const std::string& file) {
    const std::filesystem::path p(file);
    return p.is_absolute() ? file : (std::filesystem::path(cf.path).parent_path() / p).string();
}

// Rows of a CSV file under a fixed header; `#` lines are comments.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::vector<int> lines;
};

Csv read_csv(const std::string& path, const std::vector<std::string>& expected) {
    std::ifstream in(path);
    if (!in) throw std::invalid_argument(path + ": cannot read the particle file");
    Csv csv;
    std::string line;
    int number = 0;
    auto split = [](const std::string& l) {
        std::vector<std::string> out;
        std::stringstream ss(l);
        std::string cell;
        while (std::getline(ss, cell, ',')) {
            cell.erase(0, cell.find_first_not_of(" \t\r"));
            cell.erase(cell.find_last_not_of(" \t\r") + 1);
            out.push_back(cell);
        }
        return out;
    };
    while (std::getline(in, line)) {
        ++number;
        if (line.empty() || line[0] == '#') continue;
        if (csv.header.empty()) {
            csv.header = split(line);
            if (csv.header != expected) {
                std::string want;
                for (const auto& h : expected) want += (want.empty() ? "" : ",") + h;
                throw std::invalid_argument(path + ":" + std::to_string(number) + ": expected the header " + want);
            }
            continue;
        }
        auto cells = split(line);
        if (cells.size() != expected.size()) {
            throw std::invalid_argument(path + ":" + std::to_string(number) + ": expected " + std::to_string(expected.size()) +
                                        " columns, found " + std::to_string(cells.size()));
        }
        csv.rows.push_back(std::move(cells));
        csv.lines.push_back(number);
    }
    return csv;
}

double to_number(const std::string& cell, const std::string& path, int line) {
    try {
        size_t used = 0;
        const double v = std::stod(cell, &used);
        if (used == cell.size() && std::isfinite(v)) return v;
    } catch (...) {
    }
    throw std::invalid_argument(path + ":" + std::to_string(line) + ": '" + cell + "' is not a finite number");
}

// A CSV file of x,y,z,value rows as one value per particle of the named patches (N values, NaN
// at the other particles), each particle matched to the row nearest its position within 1e-3 h
// (rows printed with 6 significant digits are still found; particles are at least ~0.6 h apart, so
// no row can match two of them).
Eigen::VectorXd values_at_particles(const CaseFile& cf, const std::string& file, const Solver& s,
                                    const std::vector<std::string>& patches, const std::string& key) {
    const std::string path = resolve(cf, file);
    const Csv csv = read_csv(path, {"x", "y", "z", "value"});
    const double tol = 1e-3 * s.h(), cell = s.h();
    std::map<std::array<long, 3>, std::vector<int>> grid;
    std::vector<Eigen::Vector3d> at(csv.rows.size());
    std::vector<double> value(csv.rows.size());
    for (size_t r = 0; r < csv.rows.size(); ++r) {
        for (int d = 0; d < 3; ++d) at[r][d] = to_number(csv.rows[r][static_cast<size_t>(d)], path, csv.lines[r]);
        value[r] = to_number(csv.rows[r][3], path, csv.lines[r]);
        grid[{static_cast<long>(std::floor(at[r][0] / cell)), static_cast<long>(std::floor(at[r][1] / cell)),
              static_cast<long>(std::floor(at[r][2] / cell))}]
            .push_back(static_cast<int>(r));
    }
    Eigen::VectorXd out = Eigen::VectorXd::Constant(s.n_particles(), std::numeric_limits<double>::quiet_NaN());
    std::vector<std::string> names = patches;
    if (std::find(names.begin(), names.end(), "all") != names.end()) names = s.particles().patch_names();
    for (const std::string& name : names) {
        for (int i : s.patch_particles(name)) {
            const Eigen::Vector3d x = s.particles().positions().row(i).transpose();
            int best = -1;
            double dist = tol;
            for (long a = -1; a <= 1; ++a)
                for (long b = -1; b <= 1; ++b)
                    for (long c = -1; c <= 1; ++c) {
                        const auto it = grid.find({static_cast<long>(std::floor(x[0] / cell)) + a, static_cast<long>(std::floor(x[1] / cell)) + b,
                                                   static_cast<long>(std::floor(x[2] / cell)) + c});
                        if (it == grid.end()) continue;
                        for (int r : it->second) {
                            const double d = (at[static_cast<size_t>(r)] - x).norm();
                            if (d <= dist) {
                                dist = d;
                                best = r;
                            }
                        }
                    }
            if (best < 0) {
                throw std::invalid_argument(path + ": no row for " + describe_particle(s.particles(), i) + " on patch '" + name +
                                            "' (boundary." + key + "; rows are matched by position within 1e-3 h = " + fmt(tol, 6) + ")");
            }
            out[i] = value[static_cast<size_t>(best)];
        }
    }
    return out;
}

ParticleSet read_particles(const CaseFile& cf) {
    const std::string ppath = resolve(cf, cf.particles_file);
    Points x;
    Eigen::VectorXd v;
    if (ppath.size() > 4 && ppath.compare(ppath.size() - 4, 4, ".vtu") == 0) {
        const VtuPoints vtu = read_vtu_points(ppath);
        if (vtu_has_memberships(vtu)) {
            // A whole cloud, memberships included (write_cloud_vtu).
            if (!cf.boundary_file.empty())
                throw std::invalid_argument(cf.path + ": geometry.boundary: " + ppath +
                                            " already carries the memberships (patch_k, normal_k); leave geometry.boundary out");
            return read_cloud_vtu(ppath);
        }
        const Eigen::VectorXd* vol = vtu.scalar("volume");
        if (!vol) throw std::invalid_argument(ppath + ": no point data 'volume' (one value per particle, length^3)");
        x = vtu.positions;
        v = *vol;
    } else {
        const Csv p = read_csv(ppath, {"x", "y", "z", "volume"});
        x.resize(static_cast<Eigen::Index>(p.rows.size()), 3);
        v.resize(static_cast<Eigen::Index>(p.rows.size()));
        for (size_t i = 0; i < p.rows.size(); ++i) {
            for (int a = 0; a < 3; ++a) x(static_cast<Eigen::Index>(i), a) = to_number(p.rows[i][static_cast<size_t>(a)], ppath, p.lines[i]);
            v[static_cast<Eigen::Index>(i)] = to_number(p.rows[i][3], ppath, p.lines[i]);
        }
    }
    if (x.rows() == 0) throw std::invalid_argument(ppath + ": no particles");
    const int n = static_cast<int>(x.rows());
    std::vector<std::string> names;
    std::vector<int> member_particle, member_patch;
    std::vector<Eigen::Vector3d> normals;
    if (!cf.boundary_file.empty()) {
        const std::string bpath = resolve(cf, cf.boundary_file);
        const Csv b = read_csv(bpath, {"particle", "patch", "nx", "ny", "nz"});
        for (size_t r = 0; r < b.rows.size(); ++r) {
            const double idx = to_number(b.rows[r][0], bpath, b.lines[r]);
            if (idx != std::floor(idx) || idx < 0 || idx >= n) {
                throw std::invalid_argument(bpath + ":" + std::to_string(b.lines[r]) + ": particle " + b.rows[r][0] +
                                            " is not an index in [0, " + std::to_string(n) + ")");
            }
            auto it = std::find(names.begin(), names.end(), b.rows[r][1]);
            if (it == names.end()) it = names.insert(names.end(), b.rows[r][1]);
            member_particle.push_back(static_cast<int>(idx));
            member_patch.push_back(static_cast<int>(it - names.begin()));
            normals.emplace_back(to_number(b.rows[r][2], bpath, b.lines[r]), to_number(b.rows[r][3], bpath, b.lines[r]),
                                 to_number(b.rows[r][4], bpath, b.lines[r]));
        }
    }
    Points nrm(static_cast<Eigen::Index>(normals.size()), 3);
    for (size_t k = 0; k < normals.size(); ++k) nrm.row(static_cast<Eigen::Index>(k)) = normals[k].transpose();
    return ParticleSet(std::move(x), std::move(v), names, member_particle, member_patch, nrm);
}

Points probe_points(const CaseFile& cf) {
    Points p(static_cast<Eigen::Index>(cf.probes.size()), 3);
    for (size_t k = 0; k < cf.probes.size(); ++k) p.row(static_cast<Eigen::Index>(k)) = cf.probes[k].transpose();
    return p;
}

std::vector<Probe> build_probes(const CaseFile& cf, Solver& s) {
    for (size_t k = 0; k < cf.probes.size(); ++k) {
        if (cf.geometry == "box" && ((cf.probes[k] - cf.lower).minCoeff() < 0 || (cf.upper - cf.probes[k]).minCoeff() < 0)) {
            throw std::invalid_argument(cf.path + ":" + std::to_string(cf.probes_line) + ": output.probes: probe " +
                                        std::to_string(k) + " at " + format_point(cf.probes[k]) + " is outside the box");
        }
    }
    try {
        return make_probes(s.particles(), *make_kernel(s.options().kernel), s.h(), probe_points(cf));
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(cf.path + ":" + std::to_string(cf.probes_line) + ": output.probes: " + e.what());
    }
}

bool explicit_limited(const CaseFile& cf) { return cf.integrator.name == "euler" || cf.integrator.name == "rk2"; }

// The positive scheme's provable limit accepts most case steps for free; only a step above it is
// checked against the power-iteration estimate (which is then computed).
bool within_gershgorin(const CaseFile& cf, Solver& s) {
    if (cf.adaptive) return !explicit_limited(cf);  // euler and rk2 steps are capped at stable_dt()
    return s.options().scheme == Scheme::positive && cf.dt <= s.gershgorin_dt();
}

void check_case_dt(const CaseFile& cf, Solver& s) {
    if (cf.steady || cf.adaptive || !explicit_limited(cf) || within_gershgorin(cf, s)) return;
    if (cf.dt > s.stable_dt()) {
        const bool positive = s.options().scheme == Scheme::positive;
        throw std::invalid_argument(cf.path + ":" + std::to_string(cf.time_line) + ": time.dt = " + fmt(cf.dt, 6) +
                                    " exceeds the forward Euler stability limit " + fmt(s.stable_dt(), 6) +
                                    (positive ? " and the provable limit gershgorin_dt = " + fmt(s.gershgorin_dt(), 6) +
                                                    " (method.support = \"" + cf.support + "\")"
                                              : std::string()) +
                                    " of time.integrator \"" + cf.integrator.name + "\"; lower time.dt" +
                                    (positive ? " to at most " + fmt(s.gershgorin_dt(), 6) : std::string()) +
                                    ", or set time.integrator = \"rkl2\" or \"theta\", which take any dt");
    }
}

bool has_exact(const CaseFile& cf) { return cf.exact != "none"; }

// Both exact solutions are separable, T = f(x) f(y) f(z) (paper_r) or 1 + f(x) + f(y) + f(z)
// (paper_n), with the 1-D slab f of exact.hpp, the very function case_r and case_n evaluate. On a
// lattice the particles share few coordinate values (41 at dx = 0.05 against 68,921 particles), so
// the field is f at the distinct values, indexed: the same bits as case_r / case_n, at a fraction
// of their cost (each output evaluated the series 3N times).
struct SeparableExact {
    std::vector<double> values;  // distinct coordinates, sorted
    std::vector<int> index;      // 3N: position of each particle coordinate in `values`
    bool used = false;

    mutable exact::CaseR case_r;  // the roots, kept between outputs

    SeparableExact(const CaseFile& cf, const Points& x) {
        if (!has_exact(cf)) return;
        values.assign(x.data(), x.data() + x.size());
        std::sort(values.begin(), values.end());
        values.erase(std::unique(values.begin(), values.end()), values.end());
        // Worth it only when coordinates repeat (a lattice); a jittered cloud takes case_r / case_n.
        used = values.size() * 8 <= static_cast<size_t>(x.size());
        if (!used) return;
        index.resize(static_cast<size_t>(x.size()));
        for (Eigen::Index k = 0; k < x.size(); ++k)
            index[static_cast<size_t>(k)] =
                static_cast<int>(std::lower_bound(values.begin(), values.end(), x.data()[k]) - values.begin());
    }

    Eigen::VectorXd operator()(const CaseFile& cf, const Points& x, double t) const {
        if (!used) return cf.exact == "paper_r" ? case_r(x, t) : exact::case_n(x, t);
        const bool r = cf.exact == "paper_r";
        if (r && t == 0.0) return Eigen::VectorXd::Ones(x.rows());
        std::vector<double> f(values.size());
        if (r) f = case_r.slab(values, t);
        else
            for (size_t k = 0; k < values.size(); ++k) f[k] = exact::flux_slab(values[k], t);
        Eigen::VectorXd out(x.rows());
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
            const double a = f[static_cast<size_t>(index[static_cast<size_t>(3 * i)])];
            const double b = f[static_cast<size_t>(index[static_cast<size_t>(3 * i + 1)])];
            const double c = f[static_cast<size_t>(index[static_cast<size_t>(3 * i + 2)])];
            out[i] = r ? a * b * c : 1.0 + a + b + c;
        }
        return out;
    }
};

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (char ch : s) {
        switch (ch) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (static_cast<unsigned char>(ch) < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", ch);
                    out += buf;
                } else {
                    out += ch;
                }
        }
    }
    return out + "\"";
}

std::string integrator_json(const CaseFile& cf, const IntegratorStats& st) {
    std::ostringstream j;
    j << "{\"name\": " << json_string(cf.integrator.name) << ", \"theta\": " << fmt(cf.integrator.theta)
      << ", \"linear_solver\": " << json_string(cf.integrator.linear_solver) << ", \"tol\": " << fmt(cf.integrator.tol)
      << ", \"rate_evaluations\": " << st.rate_evaluations << ", \"stages\": " << st.stages
      << ", \"linear_solves\": " << st.linear_solves << ", \"linear_iterations\": " << st.linear_iterations
      << ", \"max_linear_iterations\": " << st.max_linear_iterations << ", \"factorisations\": " << st.factorisations << "}";
    return j.str();
}


}  // namespace


namespace {

SolverOptions solver_options(const CaseFile& cf, int threads) {
    SolverOptions o;
    o.type_ii = cf.type_ii;
    o.threads = threads;
    o.scheme = scheme_from_string(cf.scheme);
    o.damping = cf.damping;
    o.support = support_from_string(cf.support);
    o.order = particle_ordering_from_string(cf.order);
    return o;
}

}  // namespace

CaseCloud build_cloud(const CaseFile& cf, int threads, CloudReport* cloud) {
    const SolverOptions o = solver_options(cf, threads);
    const double h = cf.h > 0.0 || cf.geometry == "particles" ? cf.h : resolve_h_over_dx(cf.h_over_dx, o) * cf.dx;
    try {
        if (cf.geometry == "box") {
            ParticleSet p = make_box(cf.lower, cf.upper, cf.dx, cf.volumes);
            if (cloud) *cloud = report_cloud(p, cf.dx, (cf.upper - cf.lower).prod());
            return {std::move(p), h};
        }
        if (cf.shape) {
            CloudOptions co;
            co.interior_depth = cf.interior_depth;
            co.threads = threads;
            ShapeCloud c = make_cloud(*cf.shape, cf.dx, co);
            if (cloud) *cloud = c.report;
            return {std::move(c.particles), h};
        }
        if (cf.geometry == "surface") {
            SurfaceCloudOptions so;
            so.feature_angle = cf.feature_angle;
            so.scale = cf.surface_scale;
            so.weld_tolerance = cf.weld_tolerance;
            so.bodies = cf.bodies;
            so.threads = o.threads;
            CloudReport local;
            CloudReport& rep = cloud ? *cloud : local;
            ParticleSet p = read_surface_cloud(resolve(cf, cf.surface_file), cf.dx, so, &rep);
            for (const auto& w : rep.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
            return {std::move(p), h};
        }
        ParticleSet p = read_particles(cf);
        if (cloud) *cloud = report_cloud(p, 0.0, 0.0);
        return {std::move(p), h};
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        // Messages from the particle files already name their file and line.
        throw std::invalid_argument(msg.rfind(cf.path, 0) == 0 || msg.find(".csv:") != std::string::npos
                                        ? msg
                                        : cf.path + ": geometry: " + msg);
    }
}

std::vector<std::string> boundary_patches(const CaseFile& cf, const BoundarySpec& b, const ParticleSet& particles) {
    std::vector<std::string> names = b.patches;
    if (cf.geometry == "surface") names = expand_patch_groups(particles.patch_names(), names);
    for (const PatchSelector& place : b.places)
        names.push_back(particles.patch_names()[static_cast<size_t>(select_patch(particles, place))]);
    return names;
}

Solver build_solver(const CaseFile& cf, int threads, CloudReport* cloud) { return build_solver(cf, build_cloud(cf, threads, cloud), threads); }

Solver build_solver(const CaseFile& cf, CaseCloud c, int threads) {
    std::unique_ptr<Solver> s;
    try {
        s = std::make_unique<Solver>(std::move(c.particles), c.h, solver_options(cf, threads));
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        throw std::invalid_argument(msg.rfind(cf.path, 0) == 0 ? msg : cf.path + ": geometry: " + msg);
    }
    auto located = [&](int line, const std::string& what) { return cf.path + ":" + std::to_string(line) + ": " + what; };
    s->set_material(Material{Eigen::VectorXd::Constant(s->n_particles(), cf.rho),
                             Eigen::VectorXd::Constant(s->n_particles(), cf.c),
                             cf.conductivity.transpose().replicate(s->n_particles(), 1)});
    for (const auto& b : cf.boundaries) {
        try {
            const std::vector<std::string> names = boundary_patches(cf, b, s->particles());
            BoundaryCondition bc = b.bc;
            if (!b.value_file.empty())
                bc.value = Datum::per_particle(values_at_particles(cf, b.value_file, *s, names, bc.kind == BoundaryKind::flux ? "q" : "value"));
            if (!b.alpha_file.empty()) bc.alpha = Datum::per_particle(values_at_particles(cf, b.alpha_file, *s, names, "alpha"));
            if (!b.ambient_file.empty()) bc.ambient = Datum::per_particle(values_at_particles(cf, b.ambient_file, *s, names, "ambient"));
            s->set_boundary(names, bc);
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(located(b.line, std::string("boundary: ") + e.what()));
        }
    }
    s->set_source(cf.source);
    s->set_temperature_field(Eigen::VectorXd::Constant(s->n_particles(), cf.initial_temperature));
    return std::move(*s);
}


// Largest residual of the positive scheme's moment solves (0 for the other schemes).
static double stencil_residual(Solver& s) {
    const Eigen::VectorXd& r = s.positive_stencils().residual;
    return r.size() > 0 ? r.maxCoeff() : 0.0;
}

static std::string stencil_report(Solver& s) {
    if (s.options().scheme != Scheme::positive) return "";
    return ": non-negative stencils, largest moment residual " + fmt(stencil_residual(s), 3);
}

std::string check_report(const CaseFile& cf, Solver& s, const CloudReport* cloud) {
    const std::vector<Probe> probes = build_probes(cf, s);
    int count[4] = {0, 0, 0, 0};
    for (auto c : s.classification().cls) ++count[static_cast<int>(c)];
    const auto& nb = s.neighbours();
    int lo = nb.count(0), hi = lo;
    double mean = 0.0;
    for (int i = 0; i < nb.size(); ++i) {
        lo = std::min(lo, nb.count(i));
        hi = std::max(hi, nb.count(i));
        mean += nb.count(i);
    }
    mean /= nb.size();
    const double stable = s.stable_dt();
    std::ostringstream r;
    r << cf.path << ": " << s.n_particles() << " particles (interior " << count[0] << ", dirichlet " << count[1] << ", type_i "
      << count[2] << ", type_ii " << count[3] << "), h = " << fmt(s.h(), 6) << "\n"
      << "neighbours within 2h: min " << lo << ", mean " << fmt(mean, 4) << ", max " << hi << "\n"
      << "explicit stability limit dt <= " << fmt(stable, 4);
    if (cf.steady) {
        r << " (steady state: solves A T = -b, no time steps)\n";
    } else if (cf.adaptive) {
        r << " (case dt = auto: adaptive steps to t_end = " << fmt(cf.t_end, 6) << " with integrator " << cf.integrator.name
          << ", rtol " << fmt(cf.adaptive_options.rtol, 3) << ", atol " << fmt(cf.adaptive_options.atol, 3)
          << (explicit_limited(cf) ? ", each step at most the limit" : "") << ")\n";
    } else if (cf.dt_default) {
        r << " (case dt omitted: " << cf.integrator.name << " steps at the provable limit "
          << (s.options().scheme == Scheme::positive ? "gershgorin_dt = " : "stable_dt = ") << fmt(s.explicit_dt(), 4)
          << (s.limits_vary() ? ", re-evaluated as tables or radiation change the operator" : "") << ", to t_end = " << fmt(cf.t_end, 6)
          << ")\n";
    } else {
        r << " (case dt = " << fmt(cf.dt, 6) << ": "
          << (cf.dt <= stable ? "ok" : explicit_limited(cf) ? "TOO LARGE" : "above, taken by " + cf.integrator.name) << "); "
          << static_cast<long>(std::ceil(cf.t_end / cf.dt - 1e-9)) << " steps to t_end = " << fmt(cf.t_end, 6)
          << " with integrator " << cf.integrator.name << "\n";
    }
    r
      << "scheme " << to_string(s.options().scheme) << stencil_report(s) << "\n"
      << probes.size() << " probes";
    if (cloud) r << "\n" << cloud->to_string();
    check_case_dt(cf, s);
    return r.str();
}

namespace {

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::invalid_argument(path + ": cannot be read, and the restart needs it");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

int run_case(const CaseFile& case_file, const RunOptions& opt) {
    CaseFile cf = case_file;  // time.dt may be filled in below
    using clock = std::chrono::steady_clock;
    const bool resuming = !opt.resume_dir.empty();
    const std::string out_dir = resuming ? opt.resume_dir : opt.out_dir;
    if (resuming) {
        if (cf.steady) throw std::invalid_argument(cf.path + ": --resume: a steady case takes no time steps, so there is nothing to resume");
        field_files_latest_first(out_dir);  // a missing folder or one without fields: said before any set-up
    }
    prepare_output_dir(out_dir);
    const auto t_setup = clock::now();
    Solver s = build_solver(cf, opt.threads);
    const std::vector<Probe> probes = build_probes(cf, s);
    s.set_up();  // builds the operators now, so they count as set-up
    // Per-patch heat rates and areas (boundaries.csv) and the run's heat balance (run.json); the
    // conserved volumes they need are solved here, as set-up.
    const BoundaryTable boundary_table(s, cf.heat_rates);
    HeatBalance balance(boundary_table, cf.source, cf.integrator.name, cf.integrator.theta);
    // time.dt omitted with euler or rk2: the provable step (Solver::explicit_dt), one for the run
    // when the operator is constant, else re-evaluated as it changes (Solver::advance_auto).
    const bool varying_steps = cf.dt_default && !cf.adaptive && !cf.steady && s.limits_vary();
    if (cf.dt_default && !cf.adaptive && !cf.steady && !varying_steps) cf.dt = s.explicit_dt();
    const bool open_ended = cf.adaptive || varying_steps;  // no step count known ahead
    const double setup_s = std::chrono::duration<double>(clock::now() - t_setup).count();
    check_case_dt(cf, s);
    const Points& x = s.particles().positions();
    const std::filesystem::path out(out_dir);
    const std::uint64_t hash = case_hash(cf.text);
    const double origin = s.time();  // the step sequence starts here, resumed or not
    // An output time within this of a step's end is written at that step. Adaptive steps have no
    // fixed dt, so the allowance is a share of the span (the same in a resumed run).
    const double time_slack = open_ended ? 1e-12 * std::max(1.0, cf.t_end - origin) : 1e-9 * cf.dt;
    std::vector<std::uint8_t> cls;
    for (auto c : s.classification().cls) cls.push_back(static_cast<std::uint8_t>(c));

    std::vector<std::pair<double, std::string>> series;
    std::string probes_csv, errors_csv, boundaries_csv = boundary_table.header();
    long rejected_before = 0;    // adaptive steps rejected before the step resumed from
    double resume_next_dt = 0.0; // and the dt the controller was to try next (0: its default)
    {
        std::ostringstream h;
        h << "# sphheat probes: T at each probe point; _nearest = value at the nearest particle,\n"
             "# _interp = first-order-consistent interpolation (paper eqs. 14-16) at the point";
        if (has_exact(cf)) h << ", _exact = exact solution";
        h << "\n";
        for (size_t k = 0; k < probes.size(); ++k)
            h << "# p" << k << " at " << format_point(probes[k].point) << ", nearest particle " << probes[k].nearest << " at "
              << format_point(x.row(probes[k].nearest).transpose()) << "\n";
        h << "t";
        for (size_t k = 0; k < probes.size(); ++k) {
            h << ",p" << k << "_nearest,p" << k << "_interp";
            if (has_exact(cf)) h << ",p" << k << "_exact";
        }
        probes_csv = h.str() + "\n";
        errors_csv = "# sphheat errors against the exact solution '" + cf.exact + "' (paper eq. 17)\nt,Re1,Re2,Re2_particle\n";
    }
    const Points pts = probe_points(cf);
    const SeparableExact exact_field(cf, x);
    exact::CaseR probe_exact;  // the roots, kept between steps
    // The particles do not move: their points and cells are encoded once.
    const VtuGeometry geometry =
        cf.fields ? vtu_geometry(x, cf.precision == "float32" ? VtuPrecision::float32 : VtuPrecision::float64) : VtuGeometry();
    // Every output file goes through one writer thread, in order (file_queue.hpp): the steps go
    // on while a field file is encoded, written and fsync-ed. Declared after what its jobs read.
    FileQueue files;
    auto record_probes = [&](double t) {
        std::ostringstream r;
        r.precision(17);
        r << t;
        Eigen::VectorXd ex;
        if (has_exact(cf) && !probes.empty()) ex = cf.exact == "paper_r" ? probe_exact(pts, t) : exact::case_n(pts, t);
        for (size_t k = 0; k < probes.size(); ++k) {
            r << "," << s.temperature()[probes[k].nearest] << "," << probes[k].interpolate(s.temperature());
            if (has_exact(cf)) r << "," << ex[static_cast<Eigen::Index>(k)];
        }
        probes_csv += r.str() + "\n";
    };
    auto record_fields = [&](long step, double t) {
        Eigen::VectorXd ex, err;
        if (has_exact(cf)) {
            ex = exact_field(cf, x, t);
            err = s.temperature() - ex;
            const ErrorMeasures e = error_measures(s.temperature(), ex);
            errors_csv += fmt(t) + "," + fmt(e.re1) + "," + fmt(e.re2) + "," + std::to_string(e.re2_at) + "\n";
            files.write((out / "errors.csv").string(), errors_csv);
        }
        // At the same outputs as the fields (step 0, output.every, output.times, the last step).
        boundaries_csv += boundary_table.rows(s, t);
        files.write((out / "boundaries.csv").string(), boundaries_csv);
        if (!cf.fields) return;
        // The job owns copies of the fields; the writer thread encodes the document.
        struct Fields {
            Eigen::VectorXd temperature, exact, error;
            Points q;
        };
        auto data = std::make_shared<Fields>(Fields{s.temperature(), std::move(ex), std::move(err), s.flux()});
        // The adaptive controller's state after this step (the dt it tries next, the rejections so
        // far), read now: the writer thread runs later.
        const bool adaptive = cf.adaptive;
        const double next_dt = adaptive ? s.adaptive_report().next_dt : 0.0;
        const long rejected = adaptive ? rejected_before + s.adaptive_report().rejected : 0;
        char name[64];
        std::snprintf(name, sizeof name, "fields_%06ld.vtu", step);
        files.write((out / name).string(), std::function<std::string()>([&cf, &cls, &geometry, hash, h = s.h(), data, step, t, adaptive, next_dt, rejected] {
                        VtuFields f;
                        f.scalars.emplace_back("T", &data->temperature);
                        f.keep_double.push_back("T");  // a restart reads it back exactly
                        if (has_exact(cf)) {
                            f.scalars.emplace_back("T_exact", &data->exact);
                            f.scalars.emplace_back("error", &data->error);
                        }
                        f.vectors.emplace_back("q", &data->q);
                        f.labels.emplace_back("class", cls);
                        // What a restart needs (restart.hpp); the case's dt and integrator give the rest.
                        f.field_values.emplace_back(kRestartStep, "Int64", std::to_string(step));
                        f.field_values.emplace_back(kRestartTime, "Float64", fmt(t));
                        f.field_values.emplace_back(kRestartCaseHash, "UInt64", std::to_string(hash));
                        f.field_values.emplace_back(kRestartH, "Float64", fmt(h));
                        if (adaptive) {
                            f.field_values.emplace_back(kRestartNextDt, "Float64", fmt(next_dt));
                            f.field_values.emplace_back(kRestartRejected, "Int64", std::to_string(rejected));
                        }
                        return vtu_document(geometry, f, t);
                    }));
        series.emplace_back(t, name);
        files.write((out / "series.pvd").string(), pvd_document(series));
    };
    std::string resumed_from;  // the field file a resumed run started from
    auto adaptive_json = [&]() {
        const AdaptiveReport& a = s.adaptive_report();
        std::ostringstream j;
        j << "{\"rtol\": " << fmt(cf.adaptive_options.rtol) << ", \"atol\": " << fmt(cf.adaptive_options.atol)
          << ", \"accepted\": " << s.steps_taken() << ", \"rejected\": " << rejected_before + a.rejected
          << ", \"last_dt\": " << fmt(a.last_dt) << ", \"next_dt\": " << fmt(a.next_dt) << "}";
        return j.str();
    };
    auto write_run_json = [&](const std::string& status, double stepping_s, const std::string& heat_balance) {
        int count[4] = {0, 0, 0, 0};
        for (auto c : s.classification().cls) ++count[static_cast<int>(c)];
        std::ostringstream j;
        j << "{\n  \"sphheat_version\": " << json_string(SPHHEAT_VERSION) << ",\n  \"status\": " << json_string(status)
          << ",\n  \"case_file\": " << json_string(cf.path) << ",\n  \"case_hash\": " << json_string(case_hash_hex(hash))
          << (resumed_from.empty() ? std::string() : ",\n  \"resumed_from\": " + json_string(resumed_from))
          << ",\n  \"case\": " << json_string(cf.text)
          << ",\n  \"particles\": {\"total\": " << s.n_particles() << ", \"interior\": " << count[0] << ", \"dirichlet\": "
          << count[1] << ", \"type_i\": " << count[2] << ", \"type_ii\": " << count[3] << "},\n  \"h\": " << fmt(s.h())
          << ",\n  \"scheme\": " << json_string(to_string(s.options().scheme))
          << ",\n  \"order\": " << json_string(to_string(s.options().order))
          << ",\n  \"stencil_residual_max\": " << fmt(stencil_residual(s))
          << ",\n  \"threads\": " << s.options().threads << ",\n  \"dt\": " << (cf.adaptive ? std::string("\"auto\"") : varying_steps ? std::string("\"provable\"") : fmt(cf.dt))
          << (cf.adaptive ? ",\n  \"adaptive\": " + adaptive_json() : std::string())
          << (s.options().scheme == Scheme::positive ? ",\n  \"gershgorin_dt\": " + fmt(s.gershgorin_dt()) : std::string())
          // The power-iteration estimate only where the run needed it (a step above gershgorin_dt).
          << (within_gershgorin(cf, s) ? std::string() : ",\n  \"stable_dt\": " + fmt(s.stable_dt())) << ",\n  \"t_end\": " << fmt(cf.t_end) << ",\n  \"time\": " << fmt(s.time())
          << ",\n  \"integrator\": " << integrator_json(cf, s.integrator_stats())
          << ",\n  \"steps\": " << s.steps_taken() << ",\n  \"wall_time_s\": {\"setup\": " << fmt(setup_s, 6)
          << ", \"stepping\": " << fmt(stepping_s, 6) << "}"
          << ",\n  \"heat_balance\": " << heat_balance << "\n}\n";
        write_file_atomically((out / "run.json").string(), j.str());
    };

    if (cf.steady) {
        const auto t0 = clock::now();
        const SteadyReport rep = s.solve_steady(cf.steady_options);
        const double solve_s = std::chrono::duration<double>(clock::now() - t0).count();
        record_fields(0, s.time());
        record_probes(s.time());
        files.write((out / "probes.csv").string(), probes_csv);
        files.drain();
        write_run_json("steady", solve_s, HeatBalance::steady_json(boundary_table, s, rep, cf.source));
        if (!opt.quiet) {
            std::printf("steady state: %d iterations, relative residual %.3g, max |A T + b| = %.3g K/s; set-up %.2f s, "
                        "solve %.2f s; outputs in %s\n",
                        rep.iterations, rep.residual, rep.rate_residual, setup_s, solve_s, out_dir.c_str());
        }
        return 0;
    }
    // Stepping time starts here: the initial output (and the flux fit's one-off factors it makes)
    // counts with the outputs of the steps, not in neither.
    const auto t_step = clock::now();
    std::vector<double> times = cf.times;
    std::sort(times.begin(), times.end());
    size_t next_time = 0;
    if (resuming) {
        // The latest field file whose state is readable and whose step probes.csv reaches (a run
        // killed hard between the two writes falls back to the field output before).
        const std::string probes_path = (out / "probes.csv").string();
        std::string passed;
        bool found = false;
        for (const auto& [file, step] : field_files_latest_first(out_dir)) {
            RestartPoint rp;
            try {
                rp = read_restart_point(file, s.n_particles());
            } catch (const std::invalid_argument& e) {
                passed += std::string("\n  ") + e.what();
                continue;
            }
            if (rp.case_hash != hash) {
                throw std::invalid_argument(cf.path + ": --resume " + out_dir + ": the case file changed: " + file +
                                            " was written by a case file with hash " + case_hash_hex(rp.case_hash) + ", " + cf.path +
                                            " has hash " + case_hash_hex(hash) +
                                            " (FNV-1a 64 of its bytes); restore that case file, or start a fresh run without --resume");
            }
            // The same case file gives another h when the default h_over_dx changed between versions.
            if (!rp.has_h)
                throw std::invalid_argument(cf.path + ": --resume " + out_dir + ": " + file + " does not store the smoothing length (field data " +
                                            kRestartH + "; written by an sphheat before it did), so the run's h = " + fmt(s.h()) +
                                            " cannot be checked against it; start a fresh run without --resume");
            if (rp.h != s.h())
                throw std::invalid_argument(cf.path + ": --resume " + out_dir + ": " + file + " was written with smoothing length h = " +
                                            fmt(rp.h) + ", this run has h = " + fmt(s.h()) +
                                            " (the default h_over_dx changed between versions); resume with the sphheat that started the run, "
                                            "or start a fresh run without --resume");
            try {
                probes_csv = keep_csv_rows(read_text(probes_path), static_cast<size_t>(rp.step) + 1, probes_path);
            } catch (const std::invalid_argument& e) {
                passed += "\n  " + file + ": " + e.what();
                continue;
            }
            const std::string last = probes_csv.substr(probes_csv.rfind('\n', probes_csv.size() - 2) + 1);
            if (last.substr(0, last.find(',')) != fmt(rp.time))
                throw std::invalid_argument(probes_path + ": the row of step " + std::to_string(rp.step) + " has t = " +
                                            last.substr(0, last.find(',')) + ", the field file " + file + " t = " + fmt(rp.time));
            if (has_exact(cf)) errors_csv = keep_csv_rows_until(read_text((out / "errors.csv").string()), rp.time);
            // A run begun before boundaries.csv existed goes on with its rows from here.
            if (std::filesystem::exists(out / "boundaries.csv"))
                boundaries_csv = keep_csv_rows_until(read_text((out / "boundaries.csv").string()), rp.time);
            series = read_pvd_until(read_text((out / "series.pvd").string()), rp.time);
            if (cf.adaptive) {
                if (!rp.has_adaptive_state)
                    throw std::invalid_argument(file + ": no adaptive-step state (field data " + std::string(kRestartNextDt) + ", " +
                                                kRestartRejected + ") for the case's time.dt = \"auto\"");
                rejected_before = rp.rejected;
                resume_next_dt = rp.next_dt;
            }
            s.set_temperature_field(rp.temperature);
            s.set_time(rp.time);
            s.set_steps_taken(rp.step);
            resumed_from = file;
            found = true;
            break;
        }
        if (!found)
            throw std::invalid_argument("--resume " + out_dir + ": no complete field output to continue from:" + passed);
        // Field files of later steps (a run killed hard) would be written again, or linger.
        for (const auto& [file, step] : field_files_latest_first(out_dir))
            if (step > s.steps_taken()) std::filesystem::remove(file);
        write_file_atomically((out / "probes.csv").string(), probes_csv);
        if (has_exact(cf)) write_file_atomically((out / "errors.csv").string(), errors_csv);
        write_file_atomically((out / "boundaries.csv").string(), boundaries_csv);
        if (cf.fields) write_file_atomically((out / "series.pvd").string(), pvd_document(series));
        // As the step loop below consumes output times, to the step resumed from.
        while (next_time < times.size() && times[next_time] <= s.time() + time_slack) ++next_time;
        if (!opt.quiet) std::printf("resuming from %s: step %ld, t = %.17g\n", resumed_from.c_str(), s.steps_taken(), s.time());
    } else {
        while (next_time < times.size() && times[next_time] <= s.time() + 1e-12 * std::max(1.0, cf.t_end)) ++next_time;
        record_fields(0, s.time());
        record_probes(s.time());
        files.write((out / "probes.csv").string(), probes_csv);
    }

    balance.start(s);  // from the state the steps start at (resumed or not)
    const long total = open_ended ? 0 : static_cast<long>(std::ceil((cf.t_end - origin) / cf.dt - 1e-9));
    Progress progress(opt.quiet, total, s.steps_taken());
    int stopped_by = 0;
    double t_last = s.time();
    auto after_step = [&](long step, double t) {
        files.check();  // a failed output (a full disk) stops the run at the next step
        balance.after_step(s);
        bool due = (cf.every > 0 && step % cf.every == 0) || (open_ended ? t >= cf.t_end : step == total);
        while (next_time < times.size() && times[next_time] <= t + time_slack) {
            due = true;
            ++next_time;
        }
        record_probes(t);
        const bool stop = opt.stop && opt.stop->load() != 0;
        if (due) record_fields(step, t);
        // Rewritten whole at each record and on a stop, not every step: it grows with the run.
        if (due || stop) files.write((out / "probes.csv").string(), probes_csv);
        if (open_ended)
            progress.update_adaptive(step, t, t - t_last, cf.adaptive ? rejected_before + s.adaptive_report().rejected : 0, origin,
                                     cf.t_end);
        else
            progress.update(step, t, t - t_last);
        t_last = t;
        if (stop) {
            stopped_by = opt.stop->load();
            return false;
        }
        return true;
    };
    bool done = false;
    if (cf.adaptive) {
        AdaptiveOptions ao = cf.adaptive_options;
        ao.origin = origin;
        if (resume_next_dt > 0.0) ao.dt_initial = resume_next_dt;
        s.advance_adaptive(cf.t_end, cf.integrator, ao, after_step);
        done = s.time() >= cf.t_end;
    } else if (varying_steps) {
        done = s.advance_auto(origin, s.steps_taken(), cf.t_end, cf.integrator, after_step);
    } else {
        done = s.advance_from(origin, s.steps_taken(), cf.t_end, cf.dt, cf.integrator, after_step);
    }
    // The stepping time includes the last outputs reaching the disk. On the stop path a failed
    // output is reported but does not replace the exit code 128 + signal (a caller that sent the
    // signal learns that the run stopped, and stderr says which file is missing).
    if (done) {
        files.drain();
    } else {
        try {
            files.drain();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "sphheat: error: while stopping (signal %d): %s\n", stopped_by, e.what());
        }
    }
    const double stepping_s = std::chrono::duration<double>(clock::now() - t_step).count();
    write_run_json(done ? "completed" : "interrupted", stepping_s, balance.json(s));
    if (!done) {
        if (!opt.quiet) std::printf("\nstopped by signal %d after step %ld (t = %g); outputs are complete up to there\n", stopped_by,
                                    s.steps_taken(), s.time());
        return 128 + stopped_by;
    }
    if (!opt.quiet) {
        const std::string adaptive =
            cf.adaptive ? " accepted (" + std::to_string(rejected_before + s.adaptive_report().rejected) + " rejected, last dt " +
                              fmt(s.adaptive_report().last_dt, 3) + ")"
                        : std::string();
        std::printf("done: %ld steps%s to t = %g; set-up %.2f s, stepping %.2f s; outputs in %s\n", s.steps_taken(), adaptive.c_str(),
                    s.time(), setup_s, stepping_s, out_dir.c_str());
    }
    return 0;
}

}  // namespace sphheat
