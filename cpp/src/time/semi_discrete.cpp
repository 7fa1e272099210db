#include "sphheat/time/semi_discrete.hpp"

#include "sphheat/parallel.hpp"

namespace sphheat {

void apply_flux(const SemiDiscrete& p, const Eigen::VectorXd& t, Points& q, bool affine) {
    const int n = p.size();
    const int* outer = p.g.comp[0].outerIndexPtr();
    const int* inner = p.g.comp[0].innerIndexPtr();
    const double* gx = p.g.comp[0].valuePtr();
    const double* gy = p.g.comp[1].valuePtr();
    const double* gz = p.g.comp[2].valuePtr();
    const double* tv = t.data();
    const double a = affine ? 1.0 : 0.0;
#pragma omp parallel for schedule(static) num_threads(resolve_thread_count(p.threads))
    for (int i = 0; i < n; ++i) {
        double sx = 0.0, sy = 0.0, sz = 0.0;
        for (int k = outer[i]; k < outer[i + 1]; ++k) {
            const double tj = tv[inner[k]];
            sx += gx[k] * tj;
            sy += gy[k] * tj;
            sz += gz[k] * tj;
        }
        q(i, 0) = p.lambda(i, 0) * (sx + a * p.g0(i, 0));
        q(i, 1) = p.lambda(i, 1) * (sy + a * p.g0(i, 1));
        q(i, 2) = p.lambda(i, 2) * (sz + a * p.g0(i, 2));
    }
}

void apply_divergence(const SemiDiscrete& p, const Points& q, Eigen::VectorXd& out, bool affine) {
    const int n = p.size();
    const int* outer = p.div.comp[0].outerIndexPtr();
    const int* inner = p.div.comp[0].innerIndexPtr();
    const double* dx = p.div.comp[0].valuePtr();
    const double* dy = p.div.comp[1].valuePtr();
    const double* dz = p.div.comp[2].valuePtr();
    const double* qv = q.data();
    const double a = affine ? 1.0 : 0.0;
#pragma omp parallel for schedule(static) num_threads(resolve_thread_count(p.threads))
    for (int i = 0; i < n; ++i) {
        if (p.fixed[static_cast<size_t>(i)]) {
            out[i] = 0.0;
            continue;
        }
        double s = 0.0;
        for (int k = outer[i]; k < outer[i + 1]; ++k) {
            const double* qj = qv + 3 * static_cast<long>(inner[k]);
            s += dx[k] * qj[0] + dy[k] * qj[1] + dz[k] * qj[2];
        }
        out[i] = (s + a * p.source[i]) * p.inv_rho_c[i];
    }
}

void apply_damping(const SemiDiscrete& p, const Eigen::VectorXd& t, Eigen::VectorXd& tmp, Eigen::VectorXd& out) {
    if (p.damp_s.nonZeros() == 0) return;
    const int n = p.size();
    const int* outer = p.damp_s.outerIndexPtr();
    const int* inner = p.damp_s.innerIndexPtr();
    const double* s = p.damp_s.valuePtr();
    const int threads = resolve_thread_count(p.threads);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int i = 0; i < n; ++i) {
        double acc = 0.0;
        for (int k = outer[i]; k < outer[i + 1]; ++k) acc += s[k] * t[inner[k]];
        tmp[i] = p.damp_inner[i] * acc;
    }
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int i = 0; i < n; ++i) {
        if (p.fixed[static_cast<size_t>(i)]) continue;
        double acc = 0.0;
        for (int k = outer[i]; k < outer[i + 1]; ++k) acc += s[k] * tmp[inner[k]];
        out[i] -= p.damp_outer[i] * acc;
    }
}

void apply_direct(const SemiDiscrete& p, const Eigen::VectorXd& t, Eigen::VectorXd& out, bool affine) {
    const int n = p.size();
    const int* outer = p.direct.outerIndexPtr();
    const int* inner = p.direct.innerIndexPtr();
    const double* v = p.direct.valuePtr();
    const double* tv = t.data();
    const double a = affine ? 1.0 : 0.0;
#pragma omp parallel for schedule(static) num_threads(resolve_thread_count(p.threads))
    for (int i = 0; i < n; ++i) {
        if (p.fixed[static_cast<size_t>(i)]) {
            out[i] = 0.0;
            continue;
        }
        double s = 0.0;
        for (int k = outer[i]; k < outer[i + 1]; ++k) s += v[k] * tv[inner[k]];
        out[i] = s + a * (p.direct_b[i] + p.source[i] * p.inv_rho_c[i]);
    }
}

void apply_rate(const SemiDiscrete& p, const Eigen::VectorXd& t, Points& w_q, Eigen::VectorXd& tmp, Eigen::VectorXd& out,
                bool affine) {
    if (p.direct.rows() > 0) {
        apply_direct(p, t, out, affine);
        return;
    }
    apply_flux(p, t, w_q, affine);
    apply_divergence(p, w_q, out, affine);
    apply_damping(p, t, tmp, out);
}

SparseRowMatrix assemble_matrix(const SemiDiscrete& p) {
    const int n = p.size();
    if (p.direct.rows() > 0) return p.direct;
    Eigen::VectorXd keep(n);
    for (int i = 0; i < n; ++i) keep[i] = p.fixed[static_cast<size_t>(i)] ? 0.0 : p.inv_rho_c[i];
    SparseRowMatrix a(n, n);
    for (int d = 0; d < 3; ++d) {
        const SparseRowMatrix flux = p.lambda.col(d).asDiagonal() * p.g.comp[static_cast<size_t>(d)];
        a += SparseRowMatrix(p.div.comp[static_cast<size_t>(d)] * flux);
    }
    SparseRowMatrix out = keep.asDiagonal() * a;
    if (p.damp_s.nonZeros() > 0) {
        Eigen::VectorXd outer = p.damp_outer;
        for (int i = 0; i < n; ++i)
            if (p.fixed[static_cast<size_t>(i)]) outer[i] = 0.0;
        const SparseRowMatrix inner = p.damp_inner.asDiagonal() * p.damp_s;
        out -= SparseRowMatrix(outer.asDiagonal() * SparseRowMatrix(p.damp_s * inner));
    }
    return out;
}

Eigen::VectorXd assemble_vector(const SemiDiscrete& p) {
    const int n = p.size();
    if (p.direct.rows() > 0) {
        Eigen::VectorXd zero = Eigen::VectorXd::Zero(n), out(n);
        apply_direct(p, zero, out, true);
        return out;
    }
    Points q(n, 3);
    for (int d = 0; d < 3; ++d) q.col(d) = p.lambda.col(d).cwiseProduct(p.g0.col(d));
    Eigen::VectorXd out(n);
    apply_divergence(p, q, out, true);
    return out;
}

}  // namespace sphheat
