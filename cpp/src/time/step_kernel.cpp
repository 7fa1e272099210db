#include "sphheat/time/step_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sphheat/parallel.hpp"

namespace sphheat {

std::string to_string(Storage s) { return s == Storage::float32 ? "float32" : "float64"; }

Storage storage_from_string(const std::string& name) {
    if (name == "float64") return Storage::float64;
    if (name == "float32") return Storage::float32;
    throw std::invalid_argument("unknown storage '" + name + "'; choose 'float64' (the default) or 'float32'");
}

void store_float_values(SemiDiscrete& p) {
    if (!has_fused_kernel(p)) throw std::invalid_argument("storage 'float32' needs the positive scheme's matrix (scheme 'positive')");
    const int n = p.size();
    p.direct_f.assign(static_cast<size_t>(p.direct.nonZeros()), 0.0f);
    p.direct_row_sum.resize(n);
#pragma omp parallel for schedule(static) num_threads(resolve_thread_count(p.threads))
    for (int i = 0; i < n; ++i) refresh_float_row(p, i);
}

void clear_float_values(SemiDiscrete& p) {
    p.direct_f.clear();
    p.direct_f.shrink_to_fit();
    p.direct_row_sum = Eigen::VectorXd();
}

void refresh_float_row(SemiDiscrete& p, int i) {
    if (p.direct_f.empty()) return;
    const int* outer = p.direct.outerIndexPtr();
    const int* inner = p.direct.innerIndexPtr();
    const double* v = p.direct.valuePtr();
    double s = 0.0;
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
        s += v[k];
        // The diagonal's term a_ii (y_i - y_i) vanishes: its value lives in the row sum only.
        p.direct_f[static_cast<size_t>(k)] = inner[k] == i ? 0.0f : static_cast<float>(v[k]);
    }
    p.direct_row_sum[i] = s;
}

namespace {

// The first row of thread `k` of `nt`: rows are weighed by their non-zeros plus two (a row also
// streams about as many bytes of vectors as two non-zeros of A), so each thread streams about the
// same bytes. Monotone in k, with split(0) = 0 and split(nt) = n, so the ranges tile [0, n).
int split(const int* outer, int n, int k, int nt) {
    if (k <= 0) return 0;
    if (k >= nt) return n;
    const long total = static_cast<long>(outer[n]) + 2L * n;
    const long target = total * k / nt;
    int lo = 0, hi = n;  // first i in [0, n] with outer[i] + 2 i >= target
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if (static_cast<long>(outer[mid]) + 2L * mid >= target) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

// The rate of row i, (A y + b)_i, read in double (the arithmetic of apply_direct) or from the
// float copy (differences against y_i, accumulated in double). Each row is one serial chain of
// additions in the order of its non-zeros: that order is what makes the fused kernels equal
// apply_direct (and SciPy's CSR product) bit for bit, and the results independent of the thread
// count. The kernels copy these structs into locals of the row loop, so that the compiler keeps
// the pointers in registers instead of reloading them after every store (they did when a lambda
// reached them through references).
struct DoubleRows {
    const int* __restrict outer;
    const int* __restrict inner;
    const double* __restrict v;
    double rate_sum(int i, const double* __restrict y) const {
        const int e = outer[i + 1];
        double s = 0.0;
        for (int k = outer[i]; k < e; ++k) s += v[k] * y[inner[k]];
        return s;
    }
};

struct FloatRows {
    const int* __restrict outer;
    const int* __restrict inner;
    const float* __restrict v;
    const double* __restrict row_sum;
    double rate_sum(int i, const double* __restrict y) const {
        const double yi = y[i];
        const int e = outer[i + 1];
        double s = row_sum[i] * yi;
        for (int k = outer[i]; k < e; ++k) s += static_cast<double>(v[k]) * (y[inner[k]] - yi);
        return s;
    }
};

// Runs rows(r, lo, hi) once per thread of one parallel region, on the thread's range [lo, hi) of
// rows (split by weight), with r the DoubleRows or FloatRows of p; `rows` returns a row index to
// report (or n), reduced by min (exact on integers).
template <class Range>
int for_row_ranges(const SemiDiscrete& p, const Range& rows) {
    const int n = p.size();
    const int* outer = p.direct.outerIndexPtr();
    const int threads = resolve_thread_count(p.threads);
    const bool use_float = !p.direct_f.empty();
    const DoubleRows dr{outer, p.direct.innerIndexPtr(), p.direct.valuePtr()};
    const FloatRows fr{outer, p.direct.innerIndexPtr(), p.direct_f.data(), p.direct_row_sum.data()};
    int first = n;
#pragma omp parallel num_threads(threads) reduction(min : first)
    {
        int nt = 1, id = 0;
#ifdef _OPENMP
        nt = omp_get_num_threads();
        id = omp_get_thread_num();
#endif
        const int lo = split(outer, n, id, nt), hi = split(outer, n, id + 1, nt);
        first = use_float ? rows(fr, lo, hi) : rows(dr, lo, hi);
    }
    return first;
}

// The rate of a free row i from its matrix sum: (A y)_i + b_i + Q_i / (rho c)_i, summed as
// apply_rate does. Fixed rows are the kernels' own business.
struct FreeRate {
    const double* __restrict db;
    const double* __restrict q;
    const double* __restrict irc;
    explicit FreeRate(const SemiDiscrete& p) : db(p.direct_b.data()), q(p.source.data()), irc(p.inv_rho_c.data()) {}
    template <class Rows>
    double operator()(const Rows& rows, int i, const double* __restrict y) const {
        return rows.rate_sum(i, y) + (db[i] + q[i] * irc[i]);
    }
};

// The arguments of each kernel, copied by value into its row loop.
struct EulerArgs {
    const double* y;
    const char* fixed;
    const double* fv;
    double* out;
    double dt;
    int n;
};

template <class Rows>
int euler_rows(const Rows rows, const FreeRate rate, const EulerArgs a, int lo, int hi) {
    const double* __restrict y = a.y;
    const char* __restrict fixed = a.fixed;
    const double* __restrict fv = a.fv;
    double* __restrict o = a.out;
    const double dt = a.dt;
    // One flag for the range, not a min per row: the first non-finite row is looked up only when
    // there is one.
    bool finite = true;
    for (int i = lo; i < hi; ++i) {
        const double v = fixed[i] ? fv[i] : y[i] + dt * rate(rows, i, y);
        o[i] = v;
        finite &= std::isfinite(v);
    }
    if (finite) return a.n;
    for (int i = lo; i < hi; ++i)
        if (!std::isfinite(o[i])) return i;
    return a.n;
}

struct RateUpdateArgs {
    const double* y;
    const char* fixed;
    double* k;
    double* z;
    double c;
    int n;
};

template <class Rows>
int rate_update_rows(const Rows rows, const FreeRate rate, const RateUpdateArgs a, int lo, int hi) {
    const double* __restrict y = a.y;
    const char* __restrict fixed = a.fixed;
    double* __restrict kv = a.k;
    double* __restrict zv = a.z;
    const double c = a.c;
    for (int i = lo; i < hi; ++i) {
        const double r = fixed[i] ? 0.0 : rate(rows, i, y);
        kv[i] = r;
        zv[i] = y[i] + c * r;
    }
    return a.n;
}

struct HeunArgs {
    const double* y;
    const double* k1;
    const char* fixed;
    const double* fv;
    double* t;
    double dt;
    int n;
};

template <class Rows>
int heun_rows(const Rows rows, const FreeRate rate, const HeunArgs a, int lo, int hi) {
    const double* __restrict y = a.y;
    const double* __restrict k1 = a.k1;
    const char* __restrict fixed = a.fixed;
    const double* __restrict fv = a.fv;
    double* __restrict tv = a.t;
    const double dt = a.dt;
    for (int i = lo; i < hi; ++i) {
        if (fixed[i]) {
            tv[i] = fv[i];
        } else {
            const double k2 = rate(rows, i, y);
            tv[i] = tv[i] + 0.5 * dt * (k1[i] + k2);
        }
    }
    return a.n;
}

struct Rkl2Args {
    const double* y1;
    const double* y0;
    const double* f0;
    const char* fixed;
    double* y2;
    double mu, nu, mut, gat, dt;
    int n;
};

template <class Rows>
int rkl2_rows(const Rows rows, const FreeRate rate, const Rkl2Args a, int lo, int hi) {
    const double* __restrict y1 = a.y1;
    const double* __restrict y0 = a.y0;
    const double* __restrict f0 = a.f0;
    const char* __restrict fixed = a.fixed;
    double* __restrict y2 = a.y2;
    const double mu = a.mu, nu = a.nu, mut = a.mut, gat = a.gat, dt = a.dt;
    for (int i = lo; i < hi; ++i) {
        const double f = fixed[i] ? 0.0 : rate(rows, i, y1);
        // The expression of the two-pass stage, term for term.
        y2[i] = mu * y1[i] + nu * y2[i] + (1.0 - mu - nu) * y0[i] + mut * dt * f + gat * dt * f0[i];
    }
    return a.n;
}

// The aliasing contract of step_kernel.hpp, checked once per call: `out` (named `name`) must not
// share storage with `inputs` (named in `inputs_names`, in order) nor with p's arrays.
void require_own_storage(const char* kernel, const SemiDiscrete& p, const double* out, const char* name,
                         std::initializer_list<const double*> inputs, std::initializer_list<const char*> input_names) {
    if (out == nullptr) return;  // nothing to write (n = 0)
    auto fail = [&](const char* other) {
        throw std::invalid_argument(std::string(kernel) + ": output '" + name + "' shares storage with '" + other +
                                    "'; the fused kernels need outputs of their own (step_kernel.hpp)");
    };
    auto in = inputs.begin();
    for (const char* other : input_names) {
        if (*in == out) fail(other);
        ++in;
    }
    const std::pair<const double*, const char*> own[] = {
        {p.direct.valuePtr(), "p.direct"}, {p.direct_row_sum.data(), "p.direct_row_sum"},
        {p.direct_b.data(), "p.direct_b"}, {p.source.data(), "p.source"},
        {p.inv_rho_c.data(), "p.inv_rho_c"}, {p.fixed_value.data(), "p.fixed_value"}};
    for (const auto& [ptr, other] : own)
        if (ptr == out) fail(other);
    // direct_f is float: compare addresses as bytes.
    if (!p.direct_f.empty() && static_cast<const void*>(p.direct_f.data()) == static_cast<const void*>(out))
        fail("p.direct_f");
}

}  // namespace

int fused_euler(const SemiDiscrete& p, const Eigen::VectorXd& y, Eigen::VectorXd& out, double dt) {
    require_own_storage("fused_euler", p, out.data(), "out", {y.data()}, {"y"});
    const FreeRate rate(p);
    const EulerArgs a{y.data(), p.fixed.data(), p.fixed_value.data(), out.data(), dt, p.size()};
    const int bad = for_row_ranges(p, [rate, a](const auto rows, int lo, int hi) { return euler_rows(rows, rate, a, lo, hi); });
    return bad < p.size() ? bad : -1;
}

void fused_rate_update(const SemiDiscrete& p, const Eigen::VectorXd& y, Eigen::VectorXd& k, double c, Eigen::VectorXd& z) {
    require_own_storage("fused_rate_update", p, k.data(), "k", {y.data(), z.data()}, {"y", "z"});
    require_own_storage("fused_rate_update", p, z.data(), "z", {y.data()}, {"y"});
    const FreeRate rate(p);
    const RateUpdateArgs a{y.data(), p.fixed.data(), k.data(), z.data(), c, p.size()};
    for_row_ranges(p, [rate, a](const auto rows, int lo, int hi) { return rate_update_rows(rows, rate, a, lo, hi); });
}

void fused_heun_finish(const SemiDiscrete& p, const Eigen::VectorXd& y, const Eigen::VectorXd& k1, double dt,
                       Eigen::VectorXd& t) {
    require_own_storage("fused_heun_finish", p, t.data(), "t", {y.data(), k1.data()}, {"y", "k1"});
    const FreeRate rate(p);
    const HeunArgs a{y.data(), k1.data(), p.fixed.data(), p.fixed_value.data(), t.data(), dt, p.size()};
    for_row_ranges(p, [rate, a](const auto rows, int lo, int hi) { return heun_rows(rows, rate, a, lo, hi); });
}

void fused_rkl2_stage(const SemiDiscrete& p, const Eigen::VectorXd& y1, Eigen::VectorXd& y2, const Eigen::VectorXd& y0,
                      const Eigen::VectorXd& f0, double mu, double nu, double mut, double gat, double dt) {
    require_own_storage("fused_rkl2_stage", p, y2.data(), "y2", {y1.data(), y0.data(), f0.data()}, {"y1", "y0", "f0"});
    const FreeRate rate(p);
    const Rkl2Args a{y1.data(), y0.data(), f0.data(), p.fixed.data(), y2.data(), mu, nu, mut, gat, dt, p.size()};
    for_row_ranges(p, [rate, a](const auto rows, int lo, int hi) { return rkl2_rows(rows, rate, a, lo, hi); });
}

}  // namespace sphheat
