// Set-up of case R stage by stage: the lattice cube [-1, 1]^3, compact supports, h = dx, each
// stage of what the Solver does called on its own (box generation, the neighbour search over 2h,
// the plain-stencil check, the stencils with their supports and Newton solves, the CSR assembly,
// the Gershgorin limit), then the calls a user makes (Solver::box, set_material, set_convection,
// the temperature, gershgorin_dt()), with wall and CPU seconds (CPU: the process's, all threads),
// medians of REPEATS. Stages called alone repeat what the Solver does inside its calls, so the
// stage rows do not add up to the Solver rows exactly.
//
// Build against the library of a CMake build, then run with THREADS, REPEATS and dx:
//
//     cmake -S . -B build/ctest -DCMAKE_BUILD_TYPE=Release && cmake --build build/ctest -j 2 --target sphheat
//     g++ -O3 -fopenmp -std=c++17 -I cpp/include -I /usr/include/eigen3 examples/setup_stages.cpp build/ctest/cpp/libsphheat.a -o build/setup_stages
//     build/setup_stages 1 5 0.05 && build/setup_stages 2 5 0.05
//
// (python examples/setup_timing.py --stages runs it when given the binary with --stages-binary.)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/discretisation/operators.hpp"
#include "sphheat/discretisation/positive_laplacian.hpp"
#include "sphheat/geometry/box.hpp"
#include "sphheat/solver.hpp"
#include "sphheat/time/stability.hpp"

using namespace sphheat;

namespace {

double cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double wall_seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::vector<std::string> order;
std::map<std::string, std::vector<std::pair<double, double>>> times;

template <class F>
auto timed(const std::string& name, F&& f) {
    if (!times.count(name)) order.push_back(name);
    const double w0 = wall_seconds(), c0 = cpu_seconds();
    auto r = f();
    times[name].emplace_back(wall_seconds() - w0, cpu_seconds() - c0);
    return r;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
    const double dx = argc > 3 ? std::atof(argv[3]) : 0.05;
    const double h = dx;
    const Eigen::Vector3d lower(-1, -1, -1), upper(1, 1, 1);
    int n = 0;
    double limit = 0.0;
    for (int r = 0; r < repeats; ++r) {
        const ParticleSet ps = timed("box generation", [&] { return make_box(lower, upper, dx, BoxVolumes::uniform); });
        const NeighbourList nb = timed("neighbour search (2h)", [&] { return find_neighbours(ps.positions(), 2.0 * h, threads); });
        const CubicSplineKernel kernel;
        const StencilContext ctx{ps, nb, kernel, h};
        timed("plain-stencil check", [&] {
            check_plain_stencils(ctx, threads);
            return 0;
        });
        n = ps.size();
        const Points lambda = Points::Ones(n, 3), div_lambda = Points::Zero(n, 3);
        const std::vector<char> fixed(static_cast<size_t>(n), 0);
        PositiveLaplacianOptions po;
        po.compact = true;
        const PositiveLaplacian pl = timed("stencils (supports + Newton)", [&] {
            return positive_laplacian(ctx, lambda, div_lambda, fixed, ps.member_normal(), threads, po);
        });
        const Eigen::VectorXd diag = Eigen::VectorXd::Zero(n), scale = Eigen::VectorXd::Ones(n);
        const SparseRowMatrix a = timed("CSR assembly", [&] { return assemble_positive_operator(pl.weights, diag, scale, fixed, threads); });
        timed("Gershgorin", [&] { return gershgorin_dt(a, fixed); });

        SolverOptions o;
        o.threads = threads;
        o.support = Support::compact;
        const double w0 = wall_seconds(), c0 = cpu_seconds();
        Solver s = timed("Solver::box (construction)", [&] { return Solver::box(lower, upper, dx, 1.0, o); });
        timed("set_material, set_convection, temperature", [&] {
            s.set_material(Material::unit(s.n_particles()));
            s.set_convection({"all"}, Datum(1.0), Datum(0.0));
            s.set_temperature_field(Eigen::VectorXd::Ones(s.n_particles()));
            return 0;
        });
        limit = timed("gershgorin_dt() (prepares A)", [&] { return s.gershgorin_dt(); });
        if (r == 0) order.push_back("total of the Solver calls");
        times["total of the Solver calls"].emplace_back(wall_seconds() - w0, cpu_seconds() - c0);
    }
    std::printf("case R set-up, lattice cube, dx = %g (%d particles), compact, h = dx, %d thread(s), medians of %d; "
                "gershgorin_dt %.17g\n",
                dx, n, threads, repeats, limit);
    std::printf("%-44s %8s %8s\n", "stage", "wall s", "cpu s");
    for (const std::string& name : order) {
        std::vector<double> w, c;
        for (const auto& [wall, cpu] : times[name]) {
            w.push_back(wall);
            c.push_back(cpu);
        }
        std::printf("%-44s %8.4f %8.4f\n", name.c_str(), median(w), median(c));
    }
}
