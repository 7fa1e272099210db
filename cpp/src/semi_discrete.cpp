#include "sphheat/semi_discrete.hpp"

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

SparseRowMatrix assemble_matrix(const SemiDiscrete& p) {
    const int n = p.size();
    Eigen::VectorXd keep(n);
    for (int i = 0; i < n; ++i) keep[i] = p.fixed[static_cast<size_t>(i)] ? 0.0 : p.inv_rho_c[i];
    SparseRowMatrix a(n, n);
    for (int d = 0; d < 3; ++d) {
        const SparseRowMatrix flux = p.lambda.col(d).asDiagonal() * p.g.comp[static_cast<size_t>(d)];
        a += SparseRowMatrix(p.div.comp[static_cast<size_t>(d)] * flux);
    }
    return keep.asDiagonal() * a;
}

Eigen::VectorXd assemble_vector(const SemiDiscrete& p) {
    const int n = p.size();
    Points q(n, 3);
    for (int d = 0; d < 3; ++d) q.col(d) = p.lambda.col(d).cwiseProduct(p.g0.col(d));
    Eigen::VectorXd out(n);
    apply_divergence(p, q, out, true);
    return out;
}

}  // namespace sphheat
