// Are the two vCPUs separate cores? A one-chain addsd loop (4-cycle latency: rate x 4 = clock) and a
// 16-chain one (kept in memory by the asm barrier: a load, add and store each, about 1 a cycle, bound by
// the core itself), on 1 and on 2 threads at once, per thread-CPU-second: SMT siblings would slow each other.
// Build: g++ -O2 -fopenmp -o cores cores.cpp; run: ./cores 200000000
#include <omp.h>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <initializer_list>
static double tcpu() { timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
template <int C> static double run(long iters) {
    double a[C]; for (int j = 0; j < C; ++j) a[j] = 1.0 + j * 1e-9;
    const double c = 1e-12;
    double c0 = tcpu();
    for (long i = 0; i < iters; ++i) {
#pragma GCC unroll 16
        for (int j = 0; j < C; ++j) { a[j] = a[j] + c; asm volatile("" : "+x"(a[j])); }
    }
    double c1 = tcpu(); double s = 0; for (int j = 0; j < C; ++j) s += a[j]; if (s == 1.5) printf("x");
    return double(C) * iters / (c1 - c0) * 1e-9;
}
int main(int argc, char** argv) {
    const long iters = atol(argv[1]);
    for (int rep = 0; rep < 2; ++rep)
    for (int nt : {1, 2}) {
        double lat[2] = {0, 0}, thr[2] = {0, 0};
#pragma omp parallel num_threads(nt)
        { lat[omp_get_thread_num()] = run<1>(iters);
#pragma omp barrier
          thr[omp_get_thread_num()] = run<16>(iters / 4); }
        printf("threads %d: 1 chain (4-cycle latency): %.3f %.3f G adds/cpu-s (x4 = GHz); 16 chains (2 ports): %.3f %.3f G adds/cpu-s\n", nt, lat[0], lat[1], thr[0], thr[1]);
    }
}
