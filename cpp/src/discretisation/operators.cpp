#include "sphheat/discretisation/operators.hpp"
#include "sphheat/geometry/particles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "sphheat/discretisation/cubic_spline.hpp"
#include "sphheat/parallel.hpp"

namespace sphheat {

namespace {

// Moment matrices whose reciprocal condition number falls below this amplify round-off in the
// gradient weights by more than 1e8, i.e. leave fewer than 8 trustworthy digits: the stencil is
// then degenerate (too few or nearly coplanar neighbours), not merely irregular. Regular and
// jittered lattices with h = 1.5 dx sit near 0.1-1.
constexpr double min_rcond = 1e-8;

// One row of a VectorOperator under construction: (column, 3-vector) pairs, unsorted, columns
// may repeat (they are summed).
struct Row {
    std::vector<int> col;
    std::vector<Eigen::Vector3d> val;
    void add(int j, const Eigen::Vector3d& v) {
        col.push_back(j);
        val.push_back(v);
    }
    void add_scaled(const Row& other, double s) {
        for (size_t p = 0; p < other.col.size(); ++p) add(other.col[p], s * other.val[p]);
    }
    // Sorts by column and sums repeats, in a fixed order so the result is deterministic.
    void compress() {
        std::vector<size_t> order(col.size());
        for (size_t p = 0; p < order.size(); ++p) order[p] = p;
        std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return col[a] < col[b]; });
        std::vector<int> c;
        std::vector<Eigen::Vector3d> v;
        for (size_t p : order) {
            if (!c.empty() && c.back() == col[p]) {
                v.back() += val[p];
            } else {
                c.push_back(col[p]);
                v.push_back(val[p]);
            }
        }
        col.swap(c);
        val.swap(v);
    }
};

VectorOperator to_operator(std::vector<Row>& rows, int n_cols) {
    const int n = static_cast<int>(rows.size());
    std::vector<int> outer(static_cast<size_t>(n) + 1, 0);
    for (int i = 0; i < n; ++i) {
        rows[static_cast<size_t>(i)].compress();
        outer[static_cast<size_t>(i) + 1] = outer[static_cast<size_t>(i)] + static_cast<int>(rows[static_cast<size_t>(i)].col.size());
    }
    const int nnz = outer.back();
    std::vector<int> inner(static_cast<size_t>(nnz));
    std::array<std::vector<double>, 3> values;
    for (auto& v : values) v.resize(static_cast<size_t>(nnz));
    for (int i = 0; i < n; ++i) {
        const Row& r = rows[static_cast<size_t>(i)];
        for (size_t p = 0; p < r.col.size(); ++p) {
            const size_t at = static_cast<size_t>(outer[static_cast<size_t>(i)]) + p;
            inner[at] = r.col[p];
            for (int d = 0; d < 3; ++d) values[static_cast<size_t>(d)][at] = r.val[p][d];
        }
    }
    VectorOperator op;
    for (int d = 0; d < 3; ++d) {
        op.comp[static_cast<size_t>(d)] = Eigen::Map<const SparseRowMatrix>(
            n, n_cols, nnz, outer.data(), inner.data(), values[static_cast<size_t>(d)].data());
    }
    return op;
}

std::string fmt(double v) { return format_number(v, 3); }

// Records the failure with the lowest particle index, so the message does not depend on the
// thread schedule.
struct FirstError {
    int index = std::numeric_limits<int>::max();
    std::string message;
    void record(int i, std::string msg) {
#pragma omp critical(sphheat_first_error)
        {
            if (i < index) {
                index = i;
                message = std::move(msg);
            }
        }
    }
    void raise() const {
        if (index != std::numeric_limits<int>::max()) throw std::invalid_argument(message);
    }
};

std::string degenerate(const StencilContext& ctx, int i, const char* what, double rcond, int used) {
    return "the " + std::string(what) + " of " + describe_particle(ctx.particles, i) +
           " is singular or ill-conditioned (reciprocal condition " + fmt(rcond) + ", " + std::to_string(used) +
           " neighbours within 2h = " + fmt(ctx.kernel.support_factor() * ctx.h) +
           "): too few or coplanar neighbours; increase h or check the particle spacing there";
}

template <int K>
double rcond_of(const Eigen::Matrix<double, K, K>& m) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, K, K>> es(m, Eigen::EigenvaluesOnly);
    const auto ev = es.eigenvalues();
    const double top = ev.cwiseAbs().maxCoeff();
    if (!(top > 0.0) || !std::isfinite(top)) return 0.0;
    return ev.minCoeff() / top;
}

// M_i^{-1} of the plain gradient (eqs. 3-4), M_i = sum_j W_ij V_j x_ji x_ji^T; records a degenerate
// stencil and returns false.
bool plain_moment_inverse(const StencilContext& ctx, int i, Eigen::Matrix3d& minv, FirstError& err) {
    const auto& nb = ctx.neighbours;
    const Eigen::Matrix3d m = plain_moment_matrix(ctx, i);
    const double rc = rcond_of<3>(m);
    if (!(rc >= min_rcond)) {
        err.record(i, degenerate(ctx, i, "gradient moment matrix M", rc, nb.count(i)));
        return false;
    }
    minv = m.inverse();
    return true;
}

// Plain gradient row (eqs. 3-4): w_j = W_ij V_j M_i^{-1} x_ji; row = sum_j w_j (e_j - e_i).
bool plain_row(const StencilContext& ctx, int i, Row& row, FirstError& err) {
    const Points& x = ctx.particles.positions();
    const Eigen::VectorXd& vol = ctx.particles.volumes();
    const auto& nb = ctx.neighbours;
    Eigen::Matrix3d minv;
    if (!plain_moment_inverse(ctx, i, minv, err)) return false;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
        const int j = nb.indices[static_cast<size_t>(p)];
        const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
        const Eigen::Vector3d w = ctx.kernel.value(r.norm(), ctx.h) * vol[j] * (minv * r);
        row.add(j, w);
        sum += w;
    }
    row.add(i, -sum);
    return true;
}

// Type I row (eqs. 10-13) with constraint n . grad T = kappa. k is the axis of the largest |n_k|,
// (l, m) the other two: grad_k = A grad_l + B grad_m + C, A = -n_l/n_k, B = -n_m/n_k,
// C = kappa/n_k. The free pair is the weighted least-squares fit of T_ji - C x_ji,k against
// s_ji = (A x_ji,k + x_ji,l, B x_ji,k + x_ji,m). Writes the T row and the kappa coefficient.
bool type_i_row(const StencilContext& ctx, int i, const Eigen::Vector3d& n, Row& row, Row& krow,
                FirstError& err) {
    const Points& x = ctx.particles.positions();
    const Eigen::VectorXd& vol = ctx.particles.volumes();
    const auto& nb = ctx.neighbours;
    int k = 0;
    n.cwiseAbs().maxCoeff(&k);
    const int l = (k + 1) % 3 < (k + 2) % 3 ? (k + 1) % 3 : (k + 2) % 3;
    const int m_ax = 3 - k - l;
    const double a = -n[l] / n[k], b = -n[m_ax] / n[k];
    auto s_of = [&](const Eigen::Vector3d& r) { return Eigen::Vector2d(a * r[k] + r[l], b * r[k] + r[m_ax]); };
    Eigen::Matrix2d mb = Eigen::Matrix2d::Zero();
    for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
        const int j = nb.indices[static_cast<size_t>(p)];
        const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
        const Eigen::Vector2d s = s_of(r);
        mb.noalias() += ctx.kernel.value(r.norm(), ctx.h) * vol[j] * s * s.transpose();
    }
    const double rc = rcond_of<2>(mb);
    if (!(rc >= min_rcond)) {
        err.record(i, degenerate(ctx, i, "type I moment matrix Mb", rc, nb.count(i)));
        return false;
    }
    const Eigen::Matrix2d mbinv = mb.inverse();
    auto lift = [&](const Eigen::Vector2d& w) {  // (grad_l, grad_m) -> full gradient, without C
        Eigen::Vector3d g;
        g[l] = w[0];
        g[m_ax] = w[1];
        g[k] = a * w[0] + b * w[1];
        return g;
    };
    Eigen::Vector2d wsum = Eigen::Vector2d::Zero(), kfree = Eigen::Vector2d::Zero();
    for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
        const int j = nb.indices[static_cast<size_t>(p)];
        const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
        const Eigen::Vector2d w = ctx.kernel.value(r.norm(), ctx.h) * vol[j] * (mbinv * s_of(r));
        row.add(j, lift(w));
        wsum += w;
        kfree -= r[k] * w;  // from -C x_ji,k, per unit kappa times n_k
    }
    row.add(i, -lift(wsum));
    Eigen::Vector3d kc = lift(kfree / n[k]);
    kc[k] += 1.0 / n[k];
    krow.add(i, kc);
    return true;
}

// Weights c_j = What_ij V_j of the first-order-consistent interpolation (eqs. 14-16) from the
// neighbours accepted by `use`. Coordinates are scaled by h so that the 4 x 4 moment matrix is
// dimensionless (the weights themselves do not change with that scaling).
template <class Use>
bool interpolation_weights(const StencilContext& ctx, int i, Use&& use, std::vector<int>& js,
                           std::vector<double>& cs, FirstError& err) {
    const Points& x = ctx.particles.positions();
    const Eigen::VectorXd& vol = ctx.particles.volumes();
    const auto& nb = ctx.neighbours;
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    js.clear();
    cs.clear();
    for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
        const int j = nb.indices[static_cast<size_t>(p)];
        if (!use(j)) continue;
        const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
        Eigen::Vector4d q;
        q << 1.0, r / ctx.h;
        m.noalias() += ctx.kernel.value(r.norm(), ctx.h) * vol[j] * q * q.transpose();
        js.push_back(j);
    }
    const double rc = rcond_of<4>(m);
    if (!(rc >= min_rcond)) {
        err.record(i, degenerate(ctx, i, "type II interpolation moment matrix", rc, static_cast<int>(js.size())) +
                          " (counting only the neighbours it interpolates from)");
        return false;
    }
    const Eigen::Vector4d first = m.inverse().row(0).transpose();
    for (int j : js) {
        const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
        Eigen::Vector4d q;
        q << 1.0, r / ctx.h;
        cs.push_back(ctx.kernel.value(r.norm(), ctx.h) * vol[j] * first.dot(q));
    }
    return true;
}

}  // namespace

SparseRowMatrix VectorOperator::interleaved() const {
    const int n = static_cast<int>(comp[0].rows());
    std::vector<Eigen::Triplet<double, int>> t;
    t.reserve(static_cast<size_t>(3 * comp[0].nonZeros()));
    for (int d = 0; d < 3; ++d) {
        for (int i = 0; i < n; ++i) {
            for (SparseRowMatrix::InnerIterator it(comp[static_cast<size_t>(d)], i); it; ++it)
                t.emplace_back(3 * i + d, static_cast<int>(it.col()), it.value());
        }
    }
    SparseRowMatrix out(3 * n, comp[0].cols());
    out.setFromTriplets(t.begin(), t.end());
    return out;
}

bool VectorOperator::shares_pattern() const {
    for (int d = 1; d < 3; ++d) {
        const auto& a = comp[0];
        const auto& b = comp[static_cast<size_t>(d)];
        if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
        if (!a.isCompressed() || !b.isCompressed()) return false;
        if (!std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.rows() + 1, b.outerIndexPtr())) return false;
        if (!std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr())) return false;
    }
    return true;
}

std::string to_string(TypeIINeighbours choice) { return choice == TypeIINeighbours::known ? "known" : "all"; }

TypeIINeighbours type_ii_neighbours_from_string(const std::string& name) {
    if (name == "known") return TypeIINeighbours::known;
    if (name == "all") return TypeIINeighbours::all;
    throw std::invalid_argument("unknown type II neighbour choice '" + name + "'; choose 'known' (the paper's) or 'all'");
}

VectorOperator plain_gradient(const StencilContext& ctx, int threads) {
    threads = resolve_thread_count(threads);
    const int n = ctx.particles.size();
    std::vector<Row> rows(static_cast<size_t>(n));
    FirstError err;
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (int i = 0; i < n; ++i) plain_row(ctx, i, rows[static_cast<size_t>(i)], err);
    err.raise();
    return to_operator(rows, n);
}

Eigen::Matrix3d plain_moment_matrix(const StencilContext& ctx, int i) {
    const Points& x = ctx.particles.positions();
    const Eigen::VectorXd& vol = ctx.particles.volumes();
    const auto& nb = ctx.neighbours;
    // The cubic spline (the only kernel so far) inline: one virtual call a pair was a third of
    // check_plain_stencils (perf, issue 9). Same arithmetic, same matrices.
    const bool cubic = dynamic_cast<const CubicSplineKernel*>(&ctx.kernel) != nullptr;
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
        const int j = nb.indices[static_cast<size_t>(p)];
        const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
        const double d = r.norm();
        m.noalias() += (cubic ? cubic_spline_value(d, ctx.h) : ctx.kernel.value(d, ctx.h)) * vol[j] * r * r.transpose();
    }
    return m;
}

void check_plain_stencils(const StencilContext& ctx, int threads) {
    threads = resolve_thread_count(threads);
    const int n = ctx.particles.size();
    const auto& nb = ctx.neighbours;
    FirstError err;
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (int i = 0; i < n; ++i) {
        const Eigen::Matrix3d m = plain_moment_matrix(ctx, i);
        // The Cholesky diagonal settles the well-conditioned majority cheaply (its squared ratio
        // estimates the reciprocal condition); the eigenvalues decide the rest.
        const Eigen::LLT<Eigen::Matrix3d> llt(m);
        const Eigen::Vector3d d = llt.matrixLLT().diagonal();
        if (llt.info() == Eigen::Success && std::pow(d.minCoeff() / d.maxCoeff(), 2) >= 1e3 * min_rcond) continue;
        const double rc = rcond_of<3>(m);
        if (!(rc >= min_rcond)) err.record(i, degenerate(ctx, i, "gradient moment matrix M", rc, nb.count(i)));
    }
    err.raise();
}

namespace {

// plain_axis_derivatives at every particle, or (with `only`) at the flagged ones.
Points axis_derivatives(const StencilContext& ctx, const Points& f, int threads, const std::vector<char>* only) {
    threads = resolve_thread_count(threads);
    const int n = ctx.particles.size();
    if (f.rows() != n) throw std::invalid_argument("plain_axis_derivatives: the field needs one row per particle");
    if (only && only->size() != static_cast<size_t>(n))
        throw std::invalid_argument("plain_axis_derivatives: the row flags need one entry per particle");
    Points out = Points::Zero(n, 3);
    // A uniform field has zero derivatives, exactly: no stencil is needed.
    bool uniform = true;
    for (int i = 1; i < n && uniform; ++i) uniform = f.row(i) == f.row(0);
    if (uniform) return out;
    const Points& x = ctx.particles.positions();
    const Eigen::VectorXd& vol = ctx.particles.volumes();
    const auto& nb = ctx.neighbours;
    FirstError err;
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (int i = 0; i < n; ++i) {
        if (only && !(*only)[static_cast<size_t>(i)]) continue;
        Eigen::Matrix3d minv;
        if (!plain_moment_inverse(ctx, i, minv, err)) continue;
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
            const int j = nb.indices[static_cast<size_t>(p)];
            const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
            const Eigen::Vector3d w = ctx.kernel.value(r.norm(), ctx.h) * vol[j] * (minv * r);
            for (int a = 0; a < 3; ++a) g[a] += w[a] * (f(j, a) - f(i, a));
        }
        out.row(i) = g.transpose();
    }
    err.raise();
    return out;
}

}  // namespace

Points plain_axis_derivatives(const StencilContext& ctx, const Points& f, int threads) {
    return axis_derivatives(ctx, f, threads, nullptr);
}

Points plain_axis_derivatives(const StencilContext& ctx, const Points& f, const std::vector<char>& rows, int threads) {
    return axis_derivatives(ctx, f, threads, &rows);
}

SparseRowMatrix pairwise_laplacian(const StencilContext& ctx, const Points& conductivity, int threads) {
    threads = resolve_thread_count(threads);
    const int n = ctx.particles.size();
    const Points& x = ctx.particles.positions();
    const Eigen::VectorXd& vol = ctx.particles.volumes();
    const auto& nb = ctx.neighbours;
    std::vector<int> outer(static_cast<size_t>(n) + 1, 0);
    for (int i = 0; i < n; ++i) outer[static_cast<size_t>(i) + 1] = outer[static_cast<size_t>(i)] + nb.count(i) + 1;
    std::vector<int> inner(static_cast<size_t>(outer.back()));
    std::vector<double> values(inner.size());
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int i = 0; i < n; ++i) {
        // Neighbours are sorted: the diagonal goes in its sorted place.
        int at = outer[static_cast<size_t>(i)], diag = -1;
        double sum = 0.0;
        for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
            const int j = nb.indices[static_cast<size_t>(p)];
            if (diag < 0 && j > i) diag = at++;
            const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
            const double d = r.norm();
            const Eigen::Vector3d e2 = (r / d).cwiseAbs2();
            const double li = conductivity.row(i).dot(e2.transpose()), lj = conductivity.row(j).dot(e2.transpose());
            const double lij = 2.0 * li * lj / (li + lj);
            const double s = lij * vol[i] * vol[j] * 2.0 * (-ctx.kernel.derivative(d, ctx.h)) / d;
            inner[static_cast<size_t>(at)] = j;
            values[static_cast<size_t>(at)] = s;
            ++at;
            sum += s;
        }
        if (diag < 0) diag = at;
        inner[static_cast<size_t>(diag)] = i;
        values[static_cast<size_t>(diag)] = -sum;
    }
    return Eigen::Map<const SparseRowMatrix>(n, n, outer.back(), outer.data(), inner.data(), values.data());
}

SparseRowMatrix type_ii_interpolation(const StencilContext& ctx, const Classification& classes,
                                      TypeIINeighbours type_ii, int threads) {
    threads = resolve_thread_count(threads);
    const int n = ctx.particles.size();
    std::vector<int> ids;
    for (int i = 0; i < n; ++i)
        if (classes.cls[static_cast<size_t>(i)] == ParticleClass::type_ii) ids.push_back(i);
    const int s = static_cast<int>(ids.size());
    std::vector<std::vector<int>> cols(static_cast<size_t>(s));
    std::vector<std::vector<double>> vals(static_cast<size_t>(s));
    FirstError err;
    const bool all = type_ii == TypeIINeighbours::all;
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (int a = 0; a < s; ++a) {
        interpolation_weights(
            ctx, ids[static_cast<size_t>(a)],
            [&](int j) { return all || classes.cls[static_cast<size_t>(j)] != ParticleClass::type_ii; },
            cols[static_cast<size_t>(a)], vals[static_cast<size_t>(a)], err);
    }
    err.raise();
    std::vector<Eigen::Triplet<double, int>> t;
    for (int a = 0; a < s; ++a)
        for (size_t p = 0; p < cols[static_cast<size_t>(a)].size(); ++p)
            t.emplace_back(ids[static_cast<size_t>(a)], cols[static_cast<size_t>(a)][p], vals[static_cast<size_t>(a)][p]);
    SparseRowMatrix out(n, n);
    out.setFromTriplets(t.begin(), t.end());
    return out;
}

BoundaryGradient boundary_gradient(const StencilContext& ctx, const Classification& classes,
                                   const Points& constraint_normal, TypeIINeighbours type_ii, int threads) {
    threads = resolve_thread_count(threads);
    const int n = ctx.particles.size();
    if (static_cast<int>(classes.cls.size()) != n || constraint_normal.rows() != n) {
        throw std::invalid_argument("boundary_gradient: classes and constraint normals must have one entry per particle");
    }
    std::vector<Row> rows(static_cast<size_t>(n)), krows(static_cast<size_t>(n));
    FirstError err;
    auto cls = [&](int j) { return classes.cls[static_cast<size_t>(j)]; };
    // Pass 1: every particle whose gradient does not depend on other gradients.
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (int i = 0; i < n; ++i) {
        if (cls(i) == ParticleClass::type_i) {
            type_i_row(ctx, i, constraint_normal.row(i).transpose(), rows[static_cast<size_t>(i)],
                       krows[static_cast<size_t>(i)], err);
        } else if (cls(i) != ParticleClass::type_ii) {
            plain_row(ctx, i, rows[static_cast<size_t>(i)], err);
        }
    }
    err.raise();

    // Pass 2: type II particles interpolate the gradients of their neighbours, g_i = sum_j P_ij g_j.
    const SparseRowMatrix interp = type_ii_interpolation(ctx, classes, type_ii, threads);
    std::vector<int> type_ii_ids;
    for (int i = 0; i < n; ++i)
        if (cls(i) == ParticleClass::type_ii) type_ii_ids.push_back(i);
    const int s = static_cast<int>(type_ii_ids.size());
    if (type_ii == TypeIINeighbours::known) {
        // Every j in row i is known: compose directly.
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
        for (int a = 0; a < s; ++a) {
            const int i = type_ii_ids[static_cast<size_t>(a)];
            for (SparseRowMatrix::InnerIterator it(interp, i); it; ++it) {
                rows[static_cast<size_t>(i)].add_scaled(rows[static_cast<size_t>(it.col())], it.value());
                krows[static_cast<size_t>(i)].add_scaled(krows[static_cast<size_t>(it.col())], it.value());
            }
        }
    } else if (s > 0) {
        // g_a = sum_known P_aj g_j + sum_b P_ab g_b over type II a, b: (I - P_II) g_II = R, solved
        // once here with a dense LU of size (number of type II particles).
        std::vector<int> slot(static_cast<size_t>(n), -1);
        for (int a = 0; a < s; ++a) slot[static_cast<size_t>(type_ii_ids[static_cast<size_t>(a)])] = a;
        Eigen::MatrixXd system = Eigen::MatrixXd::Identity(s, s);
        std::vector<Row> rhs(static_cast<size_t>(s)), krhs(static_cast<size_t>(s));
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
        for (int a = 0; a < s; ++a) {
            const int i = type_ii_ids[static_cast<size_t>(a)];
            for (SparseRowMatrix::InnerIterator it(interp, i); it; ++it) {
                const int j = static_cast<int>(it.col());
                if (cls(j) == ParticleClass::type_ii) {
                    system(a, slot[static_cast<size_t>(j)]) -= it.value();
                } else {
                    rhs[static_cast<size_t>(a)].add_scaled(rows[static_cast<size_t>(j)], it.value());
                    krhs[static_cast<size_t>(a)].add_scaled(krows[static_cast<size_t>(j)], it.value());
                }
            }
        }
        const Eigen::PartialPivLU<Eigen::MatrixXd> lu(system);
        const Eigen::MatrixXd inv = lu.inverse();
        const double rc = 1.0 / (system.cwiseAbs().rowwise().sum().maxCoeff() * inv.cwiseAbs().rowwise().sum().maxCoeff());
        if (!(rc >= min_rcond)) {
            throw std::invalid_argument("the coupled type II interpolation system (" + std::to_string(s) +
                                        " particles) is singular or ill-conditioned (reciprocal condition " + fmt(rc) +
                                        "); use type II neighbours 'known'");
        }
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
        for (int a = 0; a < s; ++a) {
            const int i = type_ii_ids[static_cast<size_t>(a)];
            // The inverse decays quickly along an edge; terms below 1e-2 of round-off relative to
            // the row's largest weight change no digit of the result and are skipped to keep rows short.
            const double cut = std::numeric_limits<double>::epsilon() * inv.row(a).cwiseAbs().maxCoeff() * 1e-2;
            for (int b = 0; b < s; ++b) {
                const double w = inv(a, b);
                if (std::abs(w) <= cut) continue;
                rows[static_cast<size_t>(i)].add_scaled(rhs[static_cast<size_t>(b)], w);
                krows[static_cast<size_t>(i)].add_scaled(krhs[static_cast<size_t>(b)], w);
            }
        }
    }
    BoundaryGradient out;
    out.g = to_operator(rows, n);
    out.k = to_operator(krows, n);
    return out;
}

}  // namespace sphheat
