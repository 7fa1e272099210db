// Variants of the forward Euler kernel on raw CSR arrays written by dump.py, timed and checked
// against the serial-order kernel ("same bits"): old (a lambda with by-reference captures, as main),
// acc1 (pointers in locals: the library's kernel now), unr1 (unrolled), pair (two rows interleaved),
// acc2/acc4 (2 or 4 accumulators a row: other bits), sell2/4/8 (SELL-C: rows in chunks of C, padded
// with +0.0 terms: same bits), spmv1 (a plain CSR product), empty (an empty parallel region).
// Env: HUGE=1 (arrays on madvised huge pages), COLLAPSE=1 (MADV_COLLAPSE on A), OFFSET=bytes (y, z offsets).
// Build: g++ -O3 -fopenmp -std=c++17 -o kernels kernels.cpp
// Run:   ./kernels jittered_0.05 THREADS [acc1,sell4,...] [STEPS] [REPEATS]
// Instruction counts: valgrind --tool=cachegrind --cache-sim=no --branch-sim=yes ./kernels TAG 1 KERNEL 10 1, minus the same with 0 steps.
#include <omp.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>
#include <functional>
#include <sys/mman.h>
template <class T> T* huge_copy(const std::vector<T>& v) {
    size_t bytes = (v.size() * sizeof(T) + (2u << 20) - 1) & ~size_t((2u << 20) - 1);
    void* p = nullptr; if (posix_memalign(&p, 2u << 20, bytes)) exit(3);
    if (getenv("HUGE")) madvise(p, bytes, MADV_HUGEPAGE);
    memcpy(p, v.data(), v.size() * sizeof(T)); return (T*)p;
}
#ifndef MADV_COLLAPSE
#define MADV_COLLAPSE 25
#endif
static void collapse(const void* p, size_t bytes) {
    const size_t H = 2u << 20; size_t a = ((size_t)p + H - 1) & ~(H - 1), e = ((size_t)p + bytes) & ~(H - 1);
    if (e > a && madvise((void*)a, e - a, MADV_COLLAPSE) != 0) perror("madvise(MADV_COLLAPSE)");
}
static long anon_huge_kb() {
    FILE* f = fopen("/proc/self/smaps_rollup", "r"); char line[256]; long kb = -1;
    while (f && fgets(line, sizeof line, f)) if (!strncmp(line, "AnonHugePages:", 14)) kb = atol(line + 14);
    if (f) fclose(f); return kb;
}

template <class T> std::vector<T> load(const std::string& f) {
    FILE* fp = fopen(f.c_str(), "rb"); if (!fp) { perror(f.c_str()); exit(1); }
    fseek(fp, 0, SEEK_END); long sz = ftell(fp); fseek(fp, 0, SEEK_SET);
    std::vector<T> v(sz / sizeof(T)); if (fread(v.data(), 1, sz, fp) != (size_t)sz) exit(2); fclose(fp); return v;
}

struct P { int n; const int* outer; const int* inner; const double* v; const double* b; const char* fixed; const double* fv; };

static int split(const int* outer, int n, int k, int nt) {
    if (k <= 0) return 0; if (k >= nt) return n;
    const long total = (long)outer[n] + 2L * n, target = total * k / nt;
    int lo = 0, hi = n;
    while (lo < hi) { int mid = lo + (hi - lo) / 2; if ((long)outer[mid] + 2L * mid >= target) hi = mid; else lo = mid + 1; }
    return lo;
}

// serial order, hoisted
static inline double sum1(const int* __restrict inner, const double* __restrict v, const double* __restrict y, int b, int e) {
    double s = 0.0;
    for (int k = b; k < e; ++k) s += v[k] * y[inner[k]];
    return s;
}
static inline double sum1u(const int* __restrict inner, const double* __restrict v, const double* __restrict y, int b, int e) {
    double s = 0.0;
#pragma GCC unroll 4
    for (int k = b; k < e; ++k) s += v[k] * y[inner[k]];
    return s;
}
// 4 accumulators by k - b mod 4, combined (s0 + s1) + (s2 + s3)
static inline double sum4(const int* __restrict inner, const double* __restrict v, const double* __restrict y, int b, int e) {
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    int k = b;
    for (; k + 4 <= e; k += 4) {
        s0 += v[k] * y[inner[k]]; s1 += v[k + 1] * y[inner[k + 1]];
        s2 += v[k + 2] * y[inner[k + 2]]; s3 += v[k + 3] * y[inner[k + 3]];
    }
    if (k < e) s0 += v[k] * y[inner[k]];
    if (k + 1 < e) s1 += v[k + 1] * y[inner[k + 1]];
    if (k + 2 < e) s2 += v[k + 2] * y[inner[k + 2]];
    return (s0 + s1) + (s2 + s3);
}
static inline double sum2(const int* __restrict inner, const double* __restrict v, const double* __restrict y, int b, int e) {
    double s0 = 0, s1 = 0;
    int k = b;
    for (; k + 2 <= e; k += 2) { s0 += v[k] * y[inner[k]]; s1 += v[k + 1] * y[inner[k + 1]]; }
    if (k < e) s0 += v[k] * y[inner[k]];
    return s0 + s1;
}

template <int W>
static int euler_acc(const P& p, const double* __restrict y, double* __restrict o, double dt, int nt) {
    int first = p.n;
#pragma omp parallel num_threads(nt) reduction(min : first)
    {
        const int id = omp_get_thread_num(), T = omp_get_num_threads();
        const int lo = split(p.outer, p.n, id, T), hi = split(p.outer, p.n, id + 1, T);
        const int* __restrict outer = p.outer; const int* __restrict inner = p.inner; const double* __restrict v = p.v;
        const double* __restrict b = p.b; const char* __restrict fixed = p.fixed; const double* __restrict fv = p.fv;
        bool bad = false;
        for (int i = lo; i < hi; ++i) {
            double s = W == 0 ? sum1u(inner, v, y, outer[i], outer[i + 1]) : W == 1 ? sum1(inner, v, y, outer[i], outer[i + 1]) : W == 2 ? sum2(inner, v, y, outer[i], outer[i + 1]) : sum4(inner, v, y, outer[i], outer[i + 1]);
            const double val = fixed[i] ? fv[i] : y[i] + dt * (s + b[i]);
            o[i] = val;
            bad |= !std::isfinite(val);
        }
        if (bad) for (int i = lo; i < hi; ++i) if (!std::isfinite(o[i])) { first = i; break; }
    }
    return first < p.n ? first : -1;
}

// two rows interleaved, each in the serial order
static int euler_pair(const P& p, const double* __restrict y, double* __restrict o, double dt, int nt) {
    int first = p.n;
#pragma omp parallel num_threads(nt) reduction(min : first)
    {
        const int id = omp_get_thread_num(), T = omp_get_num_threads();
        const int lo = split(p.outer, p.n, id, T), hi = split(p.outer, p.n, id + 1, T);
        const int* __restrict outer = p.outer; const int* __restrict inner = p.inner; const double* __restrict v = p.v;
        const double* __restrict b = p.b; const char* __restrict fixed = p.fixed; const double* __restrict fv = p.fv;
        bool bad = false;
        int i = lo;
        for (; i + 2 <= hi; i += 2) {
            int ka = outer[i], kb = outer[i + 1];
            const int ea = kb, eb = outer[i + 2];
            double sa = 0, sb = 0;
            const int m = std::min(ea - ka, eb - kb);
            for (int j = 0; j < m; ++j) { sa += v[ka + j] * y[inner[ka + j]]; sb += v[kb + j] * y[inner[kb + j]]; }
            for (int k = ka + m; k < ea; ++k) sa += v[k] * y[inner[k]];
            for (int k = kb + m; k < eb; ++k) sb += v[k] * y[inner[k]];
            const double va = fixed[i] ? fv[i] : y[i] + dt * (sa + b[i]);
            const double vb = fixed[i + 1] ? fv[i + 1] : y[i + 1] + dt * (sb + b[i + 1]);
            o[i] = va; o[i + 1] = vb;
            bad |= !std::isfinite(va) | !std::isfinite(vb);
        }
        for (; i < hi; ++i) {
            double s = sum1(inner, v, y, outer[i], outer[i + 1]);
            const double val = fixed[i] ? fv[i] : y[i] + dt * (s + b[i]);
            o[i] = val; bad |= !std::isfinite(val);
        }
        if (bad) for (int k = lo; k < hi; ++k) if (!std::isfinite(o[k])) { first = k; break; }
    }
    return first < p.n ? first : -1;
}

// SELL-C: chunks of C rows, padded to the chunk's longest row with (value 0, column = the row),
// stored column-major in the chunk; each row's sum is its serial chain plus +0.0 terms.
struct Sell { int C; std::vector<int> cptr, col; std::vector<double> val; };
static Sell make_sell(const P& p, int C) {
    Sell s; s.C = C; const int nc = (p.n + C - 1) / C; s.cptr.assign(nc + 1, 0);
    for (int c = 0; c < nc; ++c) { int L = 0; for (int r = 0; r < C; ++r) { int i = c * C + r; if (i < p.n) L = std::max(L, p.outer[i + 1] - p.outer[i]); } s.cptr[c + 1] = s.cptr[c] + L * C; }
    s.col.resize(s.cptr[nc]); s.val.resize(s.cptr[nc]);
    for (int c = 0; c < nc; ++c) { const int L = (s.cptr[c + 1] - s.cptr[c]) / C;
        for (int r = 0; r < C; ++r) { int i = c * C + r; int ii = std::min(i, p.n - 1);
            for (int j = 0; j < L; ++j) { const int k = p.outer[ii] + j; const bool in = i < p.n && k < p.outer[ii + 1];
                s.col[s.cptr[c] + j * C + r] = in ? p.inner[k] : ii; s.val[s.cptr[c] + j * C + r] = in ? p.v[k] : 0.0; } } }
    return s;
}
static Sell g_sell;
template <int C>
static int euler_sell(const P& p, const double* __restrict y, double* __restrict o, double dt, int nt) {
    int first = p.n; const Sell& S = g_sell; const int nc = (p.n + C - 1) / C;
#pragma omp parallel num_threads(nt) reduction(min : first)
    {
        const int id = omp_get_thread_num(), T = omp_get_num_threads();
        // split chunks by padded nnz
        const long tot = S.cptr[nc]; int lo = 0, hi = nc;
        { long t0 = tot * id / T, t1 = tot * (id + 1) / T; lo = int(std::lower_bound(S.cptr.begin(), S.cptr.end(), t0) - S.cptr.begin()); hi = int(std::lower_bound(S.cptr.begin(), S.cptr.end(), t1) - S.cptr.begin()); if (id == T - 1) hi = nc; if (id == 0) lo = 0; }
        const int* __restrict cp = S.cptr.data(); const int* __restrict col = S.col.data(); const double* __restrict val = S.val.data();
        const double* __restrict b = p.b; const char* __restrict fixed = p.fixed; const double* __restrict fv = p.fv;
        bool finite = true;
        for (int c = lo; c < hi; ++c) {
            double s[C]; for (int r = 0; r < C; ++r) s[r] = 0.0;
            const int e = cp[c + 1];
            for (int k = cp[c]; k < e; k += C) {
#pragma GCC unroll 8
                for (int r = 0; r < C; ++r) s[r] += val[k + r] * y[col[k + r]];
            }
            const int i0 = c * C;
            if (i0 + C <= p.n) {
                for (int r = 0; r < C; ++r) { const int i = i0 + r; const double v = fixed[i] ? fv[i] : y[i] + dt * (s[r] + b[i]); o[i] = v; finite &= std::isfinite(v); }
            } else {
                for (int r = 0; i0 + r < p.n; ++r) { const int i = i0 + r; const double v = fixed[i] ? fv[i] : y[i] + dt * (s[r] + b[i]); o[i] = v; finite &= std::isfinite(v); }
            }
        }
        if (!finite) for (int i = lo * C; i < std::min(p.n, hi * C); ++i) if (!std::isfinite(o[i])) { first = i; break; }
    }
    return first < p.n ? first : -1;
}
// The old way: lambda with by-reference capture and min per row (as step_kernel.cpp)
template <class Body> static int for_rows(const P& p, int nt, Body&& body) {
    int first = p.n;
#pragma omp parallel num_threads(nt) reduction(min : first)
    {
        const int id = omp_get_thread_num(), T = omp_get_num_threads();
        const int lo = split(p.outer, p.n, id, T), hi = split(p.outer, p.n, id + 1, T);
        for (int i = lo; i < hi; ++i) first = std::min(first, body(i));
    }
    return first;
}
static int euler_old(const P& p, const double* y, double* o, double dt, int nt) {
    const int n = p.n;
    const int bad = for_rows(p, nt, [&](int i) {
        double v;
        if (p.fixed[i]) v = p.fv[i];
        else { double s = 0.0; for (int k = p.outer[i]; k < p.outer[i + 1]; ++k) s += p.v[k] * y[p.inner[k]]; v = y[i] + dt * (s + p.b[i]); }
        o[i] = v;
        return std::isfinite(v) ? n : i;
    });
    return bad < n ? bad : -1;
}
static int empty_region(const P& p, const double*, double*, double, int nt) {
    int first = p.n;
#pragma omp parallel num_threads(nt) reduction(min : first)
    { first = std::min(first, omp_get_thread_num() + p.n); }
    return -1;
}
// plain spmv like scipy (serial, no threads)
static int spmv(const P& p, const double* __restrict y, double* __restrict o, double, int) {
    for (int i = 0; i < p.n; ++i) { double s = 0; for (int k = p.outer[i]; k < p.outer[i + 1]; ++k) s += p.v[k] * y[p.inner[k]]; o[i] = s; }
    return -1;
}

int main(int argc, char** argv) {
    std::string tag = argv[1]; int nt = atoi(argv[2]); std::string which = argc > 3 ? argv[3] : "all";
    int steps = argc > 4 ? atoi(argv[4]) : 200, reps = argc > 5 ? atoi(argv[5]) : 7;
    auto outer = load<int>(tag + ".indptr"); auto inner = load<int>(tag + ".indices"); auto val = load<double>(tag + ".data"); auto b = load<double>(tag + ".b");
    const int n = (int)b.size();
    std::vector<char> fixed(n, 0); std::vector<double> fv(n, 0.0);
    P p{n, outer.data(), inner.data(), val.data(), b.data(), fixed.data(), fv.data()};
    const bool aligned = getenv("ALIGN") || getenv("HUGE");
    if (getenv("COLLAPSE")) { collapse(inner.data(), inner.size() * 4); collapse(val.data(), val.size() * 8); collapse(outer.data(), outer.size() * 4); }
    if (aligned) p = P{n, huge_copy(outer), huge_copy(inner), huge_copy(val), huge_copy(b), fixed.data(), fv.data()};
    double dt = 1e-4;
    std::vector<std::pair<std::string, std::function<int(const P&, const double*, double*, double, int)>>> ks = {
        {"old", euler_old}, {"acc1", euler_acc<1>}, {"unr1", euler_acc<0>}, {"pair", euler_pair}, {"acc2", euler_acc<2>}, {"acc4", euler_acc<4>}, {"spmv1", spmv}, {"empty", empty_region}, {"sell4", euler_sell<4>}, {"sell8", euler_sell<8>}, {"sell2", euler_sell<2>}};
    std::vector<double> ref;
    int C = which.find("sell8") != std::string::npos ? 8 : which.find("sell2") != std::string::npos ? 2 : 4;
    g_sell = make_sell(p, C);
    printf("sell%d padded nnz %d of %d (%.1f%%)\n", C, g_sell.cptr.back(), p.outer[n], 100.0 * (g_sell.cptr.back() - p.outer[n]) / p.outer[n]);
    for (auto& [name, f] : ks) {
        if (which != "all" && which.find(name) == std::string::npos) continue;
        std::vector<double> yv(n, 1.0), zv(n, 0.0);
        double* y = yv.data(); double* z = zv.data();
        if (aligned) { y = huge_copy(yv); z = huge_copy(zv); }
        if (getenv("OFFSET")) {  // y and z at a chosen distance mod 4096 bytes
            const long off = atol(getenv("OFFSET"));
            char* base = (char*)aligned_alloc(4096, (size_t)n * 16 + 8192 * 2);
            y = (double*)base; z = (double*)(base + ((((size_t)n * 8 + 4095) / 4096) * 4096) + 4096 + off);
            memcpy(y, yv.data(), n * 8); memcpy(z, zv.data(), n * 8);
        }
        if (which.find("addr") != std::string::npos) printf("y %% 4096 = %ld, z %% 4096 = %ld\n", (long)((size_t)y % 4096), (long)((size_t)z % 4096));
        for (int i = 0; i < n; ++i) y[i] = 1.0 + 0.3 * std::sin(0.001 * i);
        std::vector<double> y0(y, y + n);
        // correctness: one step
        f(p, y0.data(), z, dt, nt);
        if (name == "old") ref.assign(z, z + n);
        double maxd = 0; bool same = true;
        if (!ref.empty() && name != "spmv1") for (int i = 0; i < n; ++i) { maxd = std::max(maxd, std::abs(z[i] - ref[i])); same &= z[i] == ref[i]; }
        std::vector<double> w, c;
        for (int r = 0; r < reps; ++r) {
            auto t0 = std::chrono::steady_clock::now(); std::clock_t c0 = std::clock();
            for (int s = 0; s < steps; ++s) { f(p, y, z, dt, nt); std::swap(y, z); }
            w.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps);
            c.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC / steps);
        }
        std::sort(w.begin(), w.end()); std::sort(c.begin(), c.end());
        const double bytes = 12.0 * p.outer[n] + 4.0 * (n + 1) + 24.0 * n;
        printf("%-10s %-7s thr %d  step %.3f ms (min %.3f) cpu %.3f ms  %.1f GB/s  same bits %d maxdiff %.2g hugeKB %ld\n", tag.c_str(), name.c_str(), nt,
               1e3 * w[reps / 2], 1e3 * w[0], 1e3 * c[reps / 2], bytes / w[reps / 2] * 1e-9, (int)same, maxd, anon_huge_kb());
    }
}
