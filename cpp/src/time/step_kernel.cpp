#include "sphheat/time/step_kernel.hpp"

#include <algorithm>
#include <cmath>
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
// float copy (differences against y_i, accumulated in double).
struct DoubleRows {
    const int* outer;
    const int* inner;
    const double* v;
    double rate_sum(int i, const double* y) const {
        double s = 0.0;
        for (int k = outer[i]; k < outer[i + 1]; ++k) s += v[k] * y[inner[k]];
        return s;
    }
};

struct FloatRows {
    const int* outer;
    const int* inner;
    const float* v;
    const double* row_sum;
    double rate_sum(int i, const double* y) const {
        const double yi = y[i];
        double s = row_sum[i] * yi;
        for (int k = outer[i]; k < outer[i + 1]; ++k) s += static_cast<double>(v[k]) * (y[inner[k]] - yi);
        return s;
    }
};

// Runs body(rows, i) over every row, rows split by weight between the threads of one parallel
// region; body returns a row index to report (or n), reduced by min (exact on integers).
template <class Body>
int for_rows(const SemiDiscrete& p, Body&& body) {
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
        if (use_float) {
            for (int i = lo; i < hi; ++i) first = std::min(first, body(fr, i));
        } else {
            for (int i = lo; i < hi; ++i) first = std::min(first, body(dr, i));
        }
    }
    return first;
}

// The rate of a free row i from its matrix sum: (A y)_i + b_i + Q_i / (rho c)_i, summed as
// apply_rate does. Fixed rows are the kernels' own business.
struct FreeRate {
    const double* db;
    const double* q;
    const double* irc;
    explicit FreeRate(const SemiDiscrete& p) : db(p.direct_b.data()), q(p.source.data()), irc(p.inv_rho_c.data()) {}
    template <class Rows>
    double operator()(const Rows& rows, int i, const double* y) const {
        return rows.rate_sum(i, y) + (db[i] + q[i] * irc[i]);
    }
};

}  // namespace

int fused_euler(const SemiDiscrete& p, const Eigen::VectorXd& y, Eigen::VectorXd& out, double dt) {
    const int n = p.size();
    const double* yv = y.data();
    const char* fixed = p.fixed.data();
    const double* fv = p.fixed_value.data();
    const FreeRate rate(p);
    double* o = out.data();
    const int bad = for_rows(p, [&](const auto& rows, int i) {
        double v;
        if (fixed[i]) {
            v = fv[i];
        } else {
            const double r = rate(rows, i, yv);
            v = yv[i] + dt * r;
        }
        o[i] = v;
        return std::isfinite(v) ? n : i;
    });
    return bad < n ? bad : -1;
}

void fused_rate_update(const SemiDiscrete& p, const Eigen::VectorXd& y, Eigen::VectorXd& k, double c, Eigen::VectorXd& z) {
    const int n = p.size();
    const double* yv = y.data();
    const char* fixed = p.fixed.data();
    const FreeRate rate(p);
    double* kv = k.data();
    double* zv = z.data();
    for_rows(p, [&](const auto& rows, int i) {
        const double r = fixed[i] ? 0.0 : rate(rows, i, yv);
        kv[i] = r;
        zv[i] = yv[i] + c * r;
        return n;
    });
}

void fused_heun_finish(const SemiDiscrete& p, const Eigen::VectorXd& y, const Eigen::VectorXd& k1, double dt,
                       Eigen::VectorXd& t) {
    const int n = p.size();
    const double* yv = y.data();
    const double* k1v = k1.data();
    const char* fixed = p.fixed.data();
    const double* fv = p.fixed_value.data();
    const FreeRate rate(p);
    double* tv = t.data();
    for_rows(p, [&](const auto& rows, int i) {
        if (fixed[i]) {
            tv[i] = fv[i];
        } else {
            const double k2 = rate(rows, i, yv);
            tv[i] = tv[i] + 0.5 * dt * (k1v[i] + k2);
        }
        return n;
    });
}

void fused_rkl2_stage(const SemiDiscrete& p, const Eigen::VectorXd& y1, Eigen::VectorXd& y2, const Eigen::VectorXd& y0,
                      const Eigen::VectorXd& f0, double mu, double nu, double mut, double gat, double dt) {
    const int n = p.size();
    const double* y1v = y1.data();
    const double* y0v = y0.data();
    const double* f0v = f0.data();
    const char* fixed = p.fixed.data();
    const FreeRate rate(p);
    double* y2v = y2.data();
    for_rows(p, [&](const auto& rows, int i) {
        const double f = fixed[i] ? 0.0 : rate(rows, i, y1v);
        // The expression of the two-pass stage, term for term.
        y2v[i] = mu * y1v[i] + nu * y2v[i] + (1.0 - mu - nu) * y0v[i] + mut * dt * f + gat * dt * f0v[i];
        return n;
    });
}

}  // namespace sphheat
