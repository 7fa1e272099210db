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

Points stencil_gradient(const StencilContext& ctx, const SparseRowMatrix& weights, const Points& ghost_normal,
                        const Eigen::VectorXd& kappa, const Eigen::VectorXd& t, int threads) {
    const ParticleSet& particles = ctx.particles;
    const int n = particles.size();
    const Eigen::Index m_count = static_cast<Eigen::Index>(particles.member_patch().size());
    if (weights.rows() != n || weights.cols() != n || t.size() != n || ghost_normal.rows() != m_count ||
        kappa.size() != m_count || !weights.isCompressed()) {
        throw std::invalid_argument("stencil_gradient: weights (N x N, compressed), ghost normals (M x 3), kappa (M) and "
                                    "temperatures (N) do not match the particles");
    }
    const Points& x = particles.positions();
    const Eigen::VectorXd& vol = particles.volumes();
    const NeighbourList& nb = ctx.neighbours;
    const int* outer = weights.outerIndexPtr();
    const int* inner = weights.innerIndexPtr();
    const double* val = weights.valuePtr();
    Points out = Points::Zero(n, 3);
    std::vector<int> bad(static_cast<size_t>(n), 0);
#pragma omp parallel for schedule(dynamic, 256) num_threads(resolve_thread_count(threads))
    for (int i = 0; i < n; ++i) {
        Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
        Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
        const bool stencil = outer[i + 1] > outer[i];
        if (stencil) {
            for (int k = outer[i]; k < outer[i + 1]; ++k) {
                const Eigen::Vector3d r = (x.row(inner[k]) - x.row(i)).transpose();
                m.noalias() += val[k] * r * r.transpose();
                rhs.noalias() += val[k] * (t[inner[k]] - t[i]) * r;
            }
        } else {
            // The paper's plain gradient (eqs. 3-4): kernel weights W_ij V_j over all neighbours.
            for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
                const int j = nb.indices[static_cast<size_t>(p)];
                const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
                const double w = ctx.kernel.value(r.norm(), ctx.h) * vol[j];
                m.noalias() += w * r * r.transpose();
                rhs.noalias() += w * (t[j] - t[i]) * r;
            }
        }
        // The Cholesky factor's diagonal ratio squared estimates the reciprocal condition (cheaper
        // than an eigen-solve per particle on every output); the eigenvalues decide when it is low.
        const Eigen::LLT<Eigen::Matrix3d> llt(m);
        const Eigen::Vector3d ld = llt.matrixLLT().diagonal();
        const double est = llt.info() == Eigen::Success ? std::pow(ld.minCoeff() / ld.maxCoeff(), 2) : 0.0;
        if (!(est >= 1e3 * min_rcond) && !(rcond3(m) >= min_rcond)) {
            bad[static_cast<size_t>(i)] = 1;
            continue;
        }
        Eigen::Vector3d g = llt.solve(rhs);
        if (stencil) {
            // The face conditions, at most three independent ones.
            Eigen::Matrix3d nmat;
            Eigen::Vector3d kap;
            int c = 0;
            for (int mm = particles.patch_begin(i); mm < particles.patch_begin(i + 1) && c < 3; ++mm) {
                const Eigen::Vector3d nrm = ghost_normal.row(mm).transpose();
                if (nrm.squaredNorm() == 0.0) continue;
                bool parallel = false;
                for (int q = 0; q < c; ++q) parallel = parallel || std::abs(nmat.col(q).dot(nrm)) > 0.9;
                if (parallel) continue;
                nmat.col(c) = nrm;
                kap[c] = kappa[mm];
                ++c;
            }
            if (c > 0) {
                // Fixed-capacity (at most 3 columns) so that no row allocates.
                using Cols = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3>;
                using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
                using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
                const Cols nn = nmat.leftCols(c);
                const Cols minv_n = llt.solve(nn);
                const Small s = nn.transpose() * minv_n;
                const SmallVec lagrange = s.ldlt().solve(SmallVec(kap.head(c) - nn.transpose() * g));
                g += minv_n * lagrange;
            }
        }
        out.row(i) = g.transpose();
    }
    const auto first = std::find(bad.begin(), bad.end(), 1);
    if (first != bad.end()) {
        const int i = static_cast<int>(first - bad.begin());
        throw std::invalid_argument("the flux fit of " + describe_particle(particles, i) +
                                    " is degenerate (its stencil's neighbours are nearly coplanar); increase h");
    }
    return out;
}

}  // namespace sphheat
