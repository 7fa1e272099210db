// sphheat: runs case files and the paper's benchmark cases from the command line.
//
//   sphheat run CASE.toml [--out DIR | --resume DIR] [--threads N] [--quiet]
//   sphheat check CASE.toml [--threads N] [--write-cloud CLOUD.vtu]
//   sphheat keys [--markdown]
//   sphheat paper R|N [--dx 0.05] [--dt 0.001] [--t-end 0.2] [--h-over-dx 1.0 compact, 1.5 fixed]
//                     [--type-ii known|all] [--volumes uniform|trapezoid] [--threads N]
//
// Prints Re1 and Re2 (paper eq. 17) against the exact solution and the temperatures at the
// probe points A (0,0,0), B (0.5,0.5,0.5), C (1,1,1) at t = 0.001, 0.01, 0.05, 0.1, 0.2.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "sphheat/io/case_file.hpp"
#include "sphheat/verification/error_measures.hpp"
#include "sphheat/verification/exact.hpp"
#include "sphheat/io/run.hpp"
#include "sphheat/io/vtk.hpp"
#include "sphheat/solver.hpp"

namespace {

std::atomic<int> stop_signal{0};

extern "C" void on_signal(int sig) { stop_signal.store(sig); }

void usage(std::FILE* out) {
    std::fputs(
        "usage: sphheat run CASE.toml [--out DIR | --resume DIR] [--threads N] [--quiet]\n"
        "       sphheat check CASE.toml [--threads N] [--write-cloud CLOUD.vtu]\n"
        "       sphheat paper R|N [--dx DX] [--dt DT] [--t-end T] [--h-over-dx H]\n"
        "                         [--type-ii known|all] [--volumes uniform|trapezoid] [--threads N]\n"
        "                         [--scheme positive|paper|damped] [--damping BETA] [--support compact|fixed]\n"
        "       sphheat keys [--markdown]\n"
        "       sphheat --help | --version\n\n"
        "run: solves the case, writing fields (.vtu, series.pvd), probes.csv, errors.csv and\n"
        "run.json into DIR (default: out); SIGINT/SIGTERM stop it cleanly after the current step.\n"
        "--resume DIR continues the run in DIR from its last complete field output, with the same\n"
        "case file (checked by its hash), ending as the uninterrupted run would, bit for bit.\n"
        "check: parses and validates the case, prints particle counts per class, neighbour\n"
        "statistics and the explicit stability limit, and runs nothing. --write-cloud FILE first\n"
        "writes the cloud (volumes, body and patch ids, normals) as .vtu, before any neighbour or\n"
        "stencil is made, so it is written even when the solver then refuses the cloud.\n"
        "paper: runs the paper's cube [-1,1]^3 (rho = c = lambda = 1, T0 = 1): case R, convection\n"
        "alpha = 1, Ta = 0 on all faces; case N, flux q = 1 into all faces. Defaults are the\n"
        "paper's: dx 0.05, dt 0.001, t_end 0.2, type II neighbours 'known',\n"
        "uniform particle volumes dx^3; without --dt, the positive scheme steps at\n"
        "min(0.001, gershgorin_dt) (compact supports, the default, need about dx^2/6).\n"
        "--h-over-dx defaults to 1.0 with compact supports (h only caps their growth, at 2h) and\n"
        "to 1.5, the paper's, with --support fixed or the paper and damped schemes.\n"
        "keys: lists every case-file key the parser accepts (key, type, unit, default, meaning),\n"
        "tab-separated, or as a Markdown table with --markdown.\n",
        out);
}

double parse_number(const char* flag, const char* text) {
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end == text || *end != '\0' || !std::isfinite(v)) throw std::invalid_argument(std::string(flag) + ": '" + text + "' is not a number");
    return v;
}

int nearest(const sphheat::Points& x, const Eigen::Vector3d& p) {
    int best = 0;
    (x.rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&best);
    return best;
}

int run_paper(int argc, char** argv) {
    if (argc < 3) throw std::invalid_argument("paper: name the case, R or N");
    const std::string which = argv[2];
    if (which != "R" && which != "N") throw std::invalid_argument("paper: unknown case '" + which + "'; choose R or N");
    double dx = 0.05, dt = 1e-3, t_end = 0.2;
    std::optional<double> h_over_dx;  // empty: sphheat::default_h_over_dx(scheme, support)
    bool dt_given = false;
    sphheat::SolverOptions options;
    sphheat::BoxVolumes volumes = sphheat::BoxVolumes::uniform;
    for (int a = 3; a < argc; ++a) {
        const std::string flag = argv[a];
        if (a + 1 >= argc) throw std::invalid_argument(flag + ": missing value");
        const char* value = argv[++a];
        if (flag == "--dx") dx = parse_number("--dx", value);
        else if (flag == "--dt") dt = parse_number("--dt", value), dt_given = true;
        else if (flag == "--support") options.support = sphheat::support_from_string(value);
        else if (flag == "--t-end") t_end = parse_number("--t-end", value);
        else if (flag == "--h-over-dx") h_over_dx = parse_number("--h-over-dx", value);
        else if (flag == "--type-ii") options.type_ii = sphheat::type_ii_neighbours_from_string(value);
        else if (flag == "--scheme") options.scheme = sphheat::scheme_from_string(value);
        else if (flag == "--damping") options.damping = parse_number("--damping", value);
        else if (flag == "--volumes") volumes = sphheat::box_volumes_from_string(value);
        else if (flag == "--threads") options.threads = static_cast<int>(parse_number("--threads", value));
        else throw std::invalid_argument("unknown option '" + flag + "'");
    }
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    sphheat::Solver s = sphheat::Solver::box({-1, -1, -1}, {1, 1, 1}, dx, h_over_dx, options, volumes);
    if (which == "R") s.set_convection({"all"}, 1.0, 0.0);
    else s.set_flux({"all"}, 1.0);
    s.set_temperature_field(Eigen::VectorXd::Ones(s.n_particles()));
    s.stable_dt();  // builds the operators, so the set-up time includes them
    if (!dt_given && options.scheme == sphheat::Scheme::positive) dt = std::min(dt, s.gershgorin_dt());
    const double setup = std::chrono::duration<double>(clock::now() - t0).count();
    const sphheat::Points& x = s.particles().positions();
    const int probes[3] = {nearest(x, {0, 0, 0}), nearest(x, {0.5, 0.5, 0.5}), nearest(x, {1, 1, 1})};
    std::printf("case %s: %d particles, dx = %g, h = %g, dt = %g (stable limit %.4g), scheme '%s', type II neighbours '%s', "
                "%d threads\n",
                which.c_str(), s.n_particles(), dx, s.h(), dt, s.stable_dt(), sphheat::to_string(options.scheme).c_str(),
                sphheat::to_string(options.type_ii).c_str(), s.options().threads);
    std::printf("%8s %10s %10s %12s %12s %12s %12s %12s %12s\n", "t", "Re1 %", "Re2 %", "T_A", "exact_A", "T_B", "exact_B",
                "T_C", "exact_C");
    double stepping = 0.0;
    for (double t : {0.001, 0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0}) {
        if (t > t_end * (1 + 1e-12)) break;
        const auto ts = clock::now();
        s.advance(t, dt);
        stepping += std::chrono::duration<double>(clock::now() - ts).count();
        const Eigen::VectorXd ex = which == "R" ? sphheat::exact::case_r(x, t) : sphheat::exact::case_n(x, t);
        const sphheat::ErrorMeasures e = sphheat::error_measures(s.temperature(), ex);
        std::printf("%8.3f %10.4f %10.4f", t, 100 * e.re1, 100 * e.re2);
        for (int p : probes) std::printf(" %12.6f %12.6f", s.temperature()[p], ex[p]);
        std::printf("\n");
    }
    std::printf("set-up %.2f s, stepping %.2f s for %ld steps (%.1f ms per step)\n", setup, stepping, s.steps_taken(),
                1e3 * stepping / static_cast<double>(s.steps_taken()));
    return 0;
}

int print_keys(int argc, char** argv) {
    const bool markdown = argc == 3 && std::string(argv[2]) == "--markdown";
    if (argc > 3 || (argc == 3 && !markdown)) throw std::invalid_argument("keys: the only option is --markdown");
    if (markdown) std::printf("| key | type | unit | default | meaning |\n| --- | --- | --- | --- | --- |\n");
    for (const sphheat::CaseKey& k : sphheat::case_file_keys()) {
        if (markdown) std::printf("| `%s` | %s | %s | %s | %s |\n", k.key, k.type, k.unit, k.fallback, k.meaning);
        else std::printf("%s\t%s\t%s\t%s\t%s\n", k.key, k.type, k.unit, k.fallback, k.meaning);
    }
    return 0;
}

int run_command(int argc, char** argv, bool check) {
    if (argc < 3) throw std::invalid_argument(std::string(argv[1]) + ": name the case file");
    sphheat::RunOptions opt;
    bool out_given = false;
    std::string cloud_file;
    for (int a = 3; a < argc; ++a) {
        const std::string flag = argv[a];
        if (flag == "--quiet" && !check) {
            opt.quiet = true;
            continue;
        }
        if (a + 1 >= argc) throw std::invalid_argument(flag + ": missing value");
        const char* value = argv[++a];
        if (flag == "--out" && !check) {
            opt.out_dir = value;
            out_given = true;
        } else if (flag == "--resume" && !check) opt.resume_dir = value;
        else if (flag == "--write-cloud" && check) cloud_file = value;
        else if (flag == "--threads") opt.threads = static_cast<int>(parse_number("--threads", value));
        else throw std::invalid_argument("unknown option '" + flag + "'");
    }
    if (out_given && !opt.resume_dir.empty() && opt.out_dir != opt.resume_dir)
        throw std::invalid_argument("--resume " + opt.resume_dir + " writes into that folder; leave out --out " + opt.out_dir);
    const sphheat::CaseFile cf = sphheat::parse_case_file(argv[2]);
    if (check) {
        sphheat::CloudReport cloud;
        sphheat::CaseCloud c = sphheat::build_cloud(cf, opt.threads, &cloud);
        if (!cloud_file.empty()) {
            // Written before the solver is made, so that a cloud the solver refuses can be looked at.
            sphheat::write_cloud_vtu(cloud_file, c.particles);
            std::printf("wrote the cloud to %s: %d particles, %zu patches (point data volume, body, patch_k, normal_k)\n",
                        cloud_file.c_str(), c.particles.size(), c.particles.patch_names().size());
            std::fflush(stdout);
        }
        sphheat::Solver s = sphheat::build_solver(cf, std::move(c), opt.threads);
        std::printf("%s\n", sphheat::check_report(cf, s, &cloud).c_str());
        return 0;
    }
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    opt.stop = &stop_signal;
    return sphheat::run_case(cf, opt);
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc < 2) {
            usage(stderr);
            return 2;
        }
        const std::string cmd = argv[1];
        if (cmd == "--help" || cmd == "-h") {
            usage(stdout);
            return 0;
        }
        if (cmd == "--version") {
            std::printf("sphheat %s\n", SPHHEAT_VERSION);
            return 0;
        }
        if (cmd == "paper") return run_paper(argc, argv);
        if (cmd == "keys") return print_keys(argc, argv);
        if (cmd == "run") return run_command(argc, argv, false);
        if (cmd == "check") return run_command(argc, argv, true);
        throw std::invalid_argument("unknown command '" + cmd + "' (try --help)");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphheat: error: %s\n", e.what());
        return 1;
    }
}
