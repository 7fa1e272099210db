// Drives sphheat::fused_euler (the library's kernel, compiled from cpp/src/time/step_kernel.cpp of any
// revision) on a matrix written by dump.py, for cachegrind instruction counts and CPU times of builds.
// Build: g++ -O3 -fopenmp -std=c++17 -DNDEBUG -Icpp/include -I/usr/include/eigen3 -o drive drive.cpp cpp/src/time/step_kernel.cpp cpp/src/parallel.cpp
// Run:   ./drive lattice_0.05 THREADS STEPS [REPEATS] [f32]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>
#include <algorithm>
#include "sphheat/time/semi_discrete.hpp"
#include "sphheat/time/step_kernel.hpp"
using namespace sphheat;
template <class T> std::vector<T> load(const std::string& f) {
    FILE* fp = fopen(f.c_str(), "rb"); fseek(fp, 0, SEEK_END); long sz = ftell(fp); fseek(fp, 0, SEEK_SET);
    std::vector<T> v(sz / sizeof(T)); if (fread(v.data(), 1, sz, fp) != (size_t)sz) exit(2); fclose(fp); return v;
}
int main(int argc, char** argv) {
    std::string tag = argv[1]; int nt = atoi(argv[2]); int steps = atoi(argv[3]); int reps = argc > 4 ? atoi(argv[4]) : 1;
    bool f32 = argc > 5 && std::string(argv[5]) == "f32";
    auto outer = load<int>(tag + ".indptr"); auto inner = load<int>(tag + ".indices"); auto val = load<double>(tag + ".data"); auto b = load<double>(tag + ".b");
    const int n = (int)b.size();
    SemiDiscrete p;
    p.direct = Eigen::Map<const SparseRowMatrix>(n, n, outer[n], outer.data(), inner.data(), val.data());
    p.direct_b = Eigen::Map<const Eigen::VectorXd>(b.data(), n);
    p.source = Eigen::VectorXd::Zero(n); p.inv_rho_c = Eigen::VectorXd::Ones(n);
    p.fixed.assign(n, 0); p.fixed_value = Eigen::VectorXd::Zero(n); p.threads = nt;
    if (f32) store_float_values(p);
    Eigen::VectorXd y(n), z(n);
    for (int i = 0; i < n; ++i) y[i] = 1.0 + 0.3 * std::sin(0.001 * i);
    std::vector<double> w, c;
    for (int r = 0; r < reps; ++r) {
        auto t0 = std::chrono::steady_clock::now(); std::clock_t c0 = std::clock();
        for (int s = 0; s < steps; ++s) { fused_euler(p, y, z, 1e-5); y.swap(z); }
        w.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps);
        c.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC / steps);
    }
    std::sort(w.begin(), w.end()); std::sort(c.begin(), c.end());
    if (steps) printf("%s thr %d%s: step %.3f ms cpu %.3f ms (checksum %.17g)\n", tag.c_str(), nt, f32 ? " f32" : "", 1e3 * w[reps / 2], 1e3 * c[reps / 2], y.sum());
}
