#include "sphheat/discretisation/stencil_gradient.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "sphheat/parallel.hpp"

namespace sphheat {

namespace {

// As in operators.cpp: below this reciprocal condition the fit keeps fewer than 8 digits.
constexpr double min_rcond = 1e-8;

double rcond3(const Eigen::Matrix3d& m) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m, Eigen::EigenvaluesOnly);
    const double top = es.eigenvalues().cwiseAbs().maxCoeff();
    return top > 0.0 && std::isfinite(top) ? es.eigenvalues().minCoeff() / top : 0.0;
}

}  // namespace

}  // namespace sphheat

namespace sphheat {

StencilGradientFit factor_stencil_gradient(const StencilContext& ctx, const SparseRowMatrix& weights, const Points& ghost_normal,
                                           int threads) {
    const ParticleSet& particles = ctx.particles;
    const int n = particles.size();
    const Eigen::Index m_count = static_cast<Eigen::Index>(particles.member_patch().size());
    if (weights.rows() != n || weights.cols() != n || ghost_normal.rows() != m_count || !weights.isCompressed())
        throw std::invalid_argument("factor_stencil_gradient: weights (N x N, compressed) and ghost normals (M x 3) do not "
                                    "match the particles");
    const Points& x = particles.positions();
    const int* outer = weights.outerIndexPtr();
    const int* inner = weights.innerIndexPtr();
    const double* val = weights.valuePtr();
    StencilGradientFit fit;
    fit.p.assign(static_cast<size_t>(n), Eigen::Matrix3d::Zero());
    fit.c.assign(static_cast<size_t>(n), Eigen::Matrix3d::Zero());
    fit.member.assign(static_cast<size_t>(n), {-1, -1, -1});
    fit.plain.assign(static_cast<size_t>(n), 0);
    std::vector<int> bad(static_cast<size_t>(n), 0);
#pragma omp parallel for schedule(dynamic, 256) num_threads(resolve_thread_count(threads))
    for (int i = 0; i < n; ++i) {
        Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
        const bool stencil = outer[i + 1] > outer[i];
        if (stencil) {
            for (int k = outer[i]; k < outer[i + 1]; ++k) {
                const Eigen::Vector3d r = (x.row(inner[k]) - x.row(i)).transpose();
                m.noalias() += val[k] * r * r.transpose();
            }
        } else {
            m = plain_moment_matrix(ctx, i);
            fit.plain[static_cast<size_t>(i)] = 1;
        }
        // The acceptance test of stencil_gradient, unchanged.
        const Eigen::LLT<Eigen::Matrix3d> llt(m);
        const Eigen::Vector3d ld = llt.matrixLLT().diagonal();
        const double est = llt.info() == Eigen::Success ? std::pow(ld.minCoeff() / ld.maxCoeff(), 2) : 0.0;
        if (!(est >= 1e3 * min_rcond) && !(rcond3(m) >= min_rcond)) {
            bad[static_cast<size_t>(i)] = 1;
            continue;
        }
        const Eigen::Matrix3d minv = llt.solve(Eigen::Matrix3d::Identity());
        Eigen::Matrix3d p = minv;
        if (stencil) {
            Eigen::Matrix3d nmat;
            int c = 0;
            auto& member = fit.member[static_cast<size_t>(i)];
            for (int mm = particles.patch_begin(i); mm < particles.patch_begin(i + 1) && c < 3; ++mm) {
                const Eigen::Vector3d nrm = ghost_normal.row(mm).transpose();
                if (nrm.squaredNorm() == 0.0) continue;
                bool parallel = false;
                for (int q = 0; q < c; ++q) parallel = parallel || std::abs(nmat.col(q).dot(nrm)) > 0.9;
                if (parallel) continue;
                nmat.col(c) = nrm;
                member[static_cast<size_t>(c)] = mm;
                ++c;
            }
            if (c > 0) {
                using Cols = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3>;
                using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
                const Cols nn = nmat.leftCols(c);
                const Cols minv_n = minv * nn;
                const Small s = nn.transpose() * minv_n;
                // Z = M^-1 N S^-1, as a 3 x c block: solve S Z^T = (M^-1 N)^T (S symmetric).
                const Cols z = s.ldlt().solve(Small(minv_n.transpose())).transpose();
                p -= z * minv_n.transpose();  // M^-1 - Z N^T M^-1 (M^-1 symmetric)
                fit.c[static_cast<size_t>(i)].leftCols(c) = z;
            }
        }
        fit.p[static_cast<size_t>(i)] = p;
    }
    const auto first = std::find(bad.begin(), bad.end(), 1);
    if (first != bad.end()) {
        const int i = static_cast<int>(first - bad.begin());
        throw std::invalid_argument("the flux fit of " + describe_particle(particles, i) +
                                    " is degenerate (its stencil's neighbours are nearly coplanar); increase h");
    }
    return fit;
}

Points apply_stencil_gradient(const StencilGradientFit& fit, const StencilContext& ctx, const SparseRowMatrix& weights,
                              const Eigen::VectorXd& kappa, const Eigen::VectorXd& t, int threads) {
    const ParticleSet& particles = ctx.particles;
    const int n = particles.size();
    const Eigen::Index m_count = static_cast<Eigen::Index>(particles.member_patch().size());
    if (static_cast<int>(fit.p.size()) != n || weights.rows() != n || t.size() != n || kappa.size() != m_count ||
        !weights.isCompressed())
        throw std::invalid_argument("apply_stencil_gradient: the factors, weights (N x N, compressed), kappa (M) and "
                                    "temperatures (N) do not match the particles");
    const Points& x = particles.positions();
    const Eigen::VectorXd& vol = particles.volumes();
    const NeighbourList& nb = ctx.neighbours;
    const int* outer = weights.outerIndexPtr();
    const int* inner = weights.innerIndexPtr();
    const double* val = weights.valuePtr();
    Points out(n, 3);
#pragma omp parallel for schedule(static, 1024) num_threads(resolve_thread_count(threads))
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d xi = x.row(i).transpose();
        const double ti = t[i];
        double r0 = 0.0, r1 = 0.0, r2 = 0.0;
        if (!fit.plain[static_cast<size_t>(i)]) {
            for (int k = outer[i]; k < outer[i + 1]; ++k) {
                const int j = inner[k];
                const double w = val[k] * (t[j] - ti);
                r0 += w * (x(j, 0) - xi[0]);
                r1 += w * (x(j, 1) - xi[1]);
                r2 += w * (x(j, 2) - xi[2]);
            }
        } else {
            for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
                const int j = nb.indices[static_cast<size_t>(p)];
                const Eigen::Vector3d r = x.row(j).transpose() - xi;
                const double w = ctx.kernel.value(r.norm(), ctx.h) * vol[j] * (t[j] - ti);
                r0 += w * r[0];
                r1 += w * r[1];
                r2 += w * r[2];
            }
        }
        Eigen::Vector3d g = fit.p[static_cast<size_t>(i)] * Eigen::Vector3d(r0, r1, r2);
        const auto& member = fit.member[static_cast<size_t>(i)];
        for (int c = 0; c < 3 && member[static_cast<size_t>(c)] >= 0; ++c)
            g += fit.c[static_cast<size_t>(i)].col(c) * kappa[member[static_cast<size_t>(c)]];
        out.row(i) = g.transpose();
    }
    return out;
}

}  // namespace sphheat
