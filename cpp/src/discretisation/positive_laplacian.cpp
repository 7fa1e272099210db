#include "sphheat/discretisation/positive_laplacian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/parallel.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sphheat {

namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

// Features of an offset r in the scaled units of the solve (s = h): r/s, then the second moments
// r_x^2/2, r_y^2/2, r_z^2/2, r_x r_y, r_x r_z, r_y r_z over s^2, so that sum_j w_j phi_j stacks
// the first moments and the entries of 1/2 sum_j w_j r r^T.
Vec9 features(const Eigen::Vector3d& r, double s) {
    const Eigen::Vector3d u = r / s;
    Vec9 f;
    f << u[0], u[1], u[2], 0.5 * u[0] * u[0], 0.5 * u[1] * u[1], 0.5 * u[2] * u[2], u[0] * u[1], u[0] * u[2], u[1] * u[2];
    return f;
}

// One mixed second-moment direction an edge or corner stencil leaves free: sym(t n'^T), t the
// tangent of face `face` in the plane of its constraint direction n' and that of `other`. Entries
// of one group are one direction, sum share sym(t n'^T): the two faces of a wedge that is nearly a
// right angle share one (see wedge_directions).
struct Dropped {
    Eigen::Vector3d t, n;
    size_t face, other;
    int group;
    double share;
};

int group_count(const std::vector<Dropped>& dropped) {
    int g = 0;
    for (const Dropped& d : dropped) g = std::max(g, d.group + 1);
    return g;
}

// The feature-space images of the dropped groups' directions (features 3..5 are M's diagonal,
// 6..8 twice its off-diagonal entries), so that a moment error E with features in their span is
// E = sum_g gamma_g (sum of the group's share sym(t n^T)).
Eigen::MatrixXd dropped_columns(const std::vector<Dropped>& dropped) {
    Eigen::MatrixXd cols = Eigen::MatrixXd::Zero(6, group_count(dropped));
    for (const Dropped& d : dropped) {
        const Eigen::Matrix3d s = 0.5 * d.share * (d.t * d.n.transpose() + d.n * d.t.transpose());
        cols.col(d.group) += (Eigen::Matrix<double, 6, 1>() << s(0, 0), s(1, 1), s(2, 2), 2.0 * s(0, 1), 2.0 * s(0, 2),
                              2.0 * s(1, 2)).finished();
    }
    return cols;
}

// Rows of the constraint map: identity, except that the second-moment constraints are restricted to
// the complement of the dropped mixed directions (edge and corner wedges).
// Returns the number of active constraints; rows beyond it are zero.
// Dropped mixed directions closer than this (relative singular value) count as one. Wedges near a
// right angle already share one direction (wedge_directions); this catches what is left nearly
// dependent (tessellated CAD's faces a few 1e-7 to 1e-10 off a right angle gave two nearly parallel
// columns and gammas of +-1e8: the corpus's occ_* parts, forcing and sum a_k off by up to 1e3 times
// the area). Used alike by
// constraint_map (what is dropped) and edge_closures (gamma's least-squares solve), so that E
// lies in the span the closure can take.
constexpr double same_direction_tolerance = 1e-4;

int constraint_map(const std::vector<Dropped>& dropped, Mat9& p) {
    p.setIdentity();
    if (dropped.empty()) return 9;
    const Eigen::MatrixXd mixed = dropped_columns(dropped);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(mixed, Eigen::ComputeFullU);
    const double top = svd.singularValues().size() > 0 ? svd.singularValues()[0] : 0.0;
    int rank = 0;
    for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
        if (svd.singularValues()[k] > same_direction_tolerance * top) ++rank;
    const Eigen::MatrixXd keep = svd.matrixU().rightCols(6 - rank);  // 6 x (6 - rank)
    p.bottomRows<6>().setZero();
    p.block(3, 3, 6 - rank, 6) = keep.transpose();
    return 3 + 6 - rank;
}

// Solves hess x = b for the symmetric 9 x 9 Newton matrix, reading only its lower triangle: an
// LDL^T factorisation with symmetric diagonal pivoting (the largest remaining diagonal first, as
// Eigen's LDLT does), at fixed size so that every loop unrolls. Eigen's LDLT on a 9 x 9 matrix
// works on dynamic blocks and took about a third of the compact set-up (perf, issue 9). A pivot
// that is exactly zero (or below the smallest normal double) gives a zero component, as Eigen's
// LDLT solve does.
Vec9 solve_ldlt9(const Mat9& hess, const Vec9& b) {
    // Only the lower triangle a[r][c], r >= c, is kept: the pivot exchange below is the symmetric
    // one restricted to it, and the update writes no mirror entries, so every value is the one the
    // full symmetric form (the earlier code) computed (checked bit for bit on 300,000 random
    // semi-definite matrices with zero rows and pivots).
    double a[9][9];
    for (int c = 0; c < 9; ++c)
        for (int r = c; r < 9; ++r) a[r][c] = hess(r, c);
    int perm[9];
    for (int k = 0; k < 9; ++k) perm[k] = k;
    for (int k = 0; k < 9; ++k) {
        int piv = k;
        double big = std::abs(a[k][k]);
        for (int j = k + 1; j < 9; ++j)
            if (std::abs(a[j][j]) > big) {
                big = std::abs(a[j][j]);
                piv = j;
            }
        if (piv != k) {
            // Rows and columns k and p exchanged, in lower-triangle storage (p > k).
            const int p = piv;
            std::swap(a[k][k], a[p][p]);
            for (int j = 0; j < k; ++j) std::swap(a[k][j], a[p][j]);
            for (int j = k + 1; j < p; ++j) std::swap(a[j][k], a[p][j]);
            for (int j = p + 1; j < 9; ++j) std::swap(a[j][k], a[j][p]);
            std::swap(perm[k], perm[p]);
        }
        const double d = a[k][k];
        if (!(std::abs(d) >= std::numeric_limits<double>::min())) {
            for (int i = k + 1; i < 9; ++i) a[i][k] = 0.0;
            continue;
        }
        const double inv = 1.0 / d;
        double l[9];
        for (int i = k + 1; i < 9; ++i) l[i] = a[i][k] * inv;
        for (int j = k + 1; j < 9; ++j)
            for (int i = j; i < 9; ++i) a[i][j] -= l[i] * a[j][k];
        for (int i = k + 1; i < 9; ++i) a[i][k] = l[i];
    }
    double y[9];
    for (int i = 0; i < 9; ++i) y[i] = b[perm[i]];
    for (int i = 0; i < 9; ++i)
        for (int j = 0; j < i; ++j) y[i] -= a[i][j] * y[j];
    for (int i = 0; i < 9; ++i) {
        const double d = a[i][i];
        y[i] = std::abs(d) >= std::numeric_limits<double>::min() ? y[i] / d : 0.0;
    }
    for (int i = 8; i >= 0; --i)
        for (int j = i + 1; j < 9; ++j) y[i] -= a[j][i] * y[j];
    Vec9 x;
    for (int i = 0; i < 9; ++i) x[perm[i]] = y[i];
    return x;
}

struct Solve {
    double residual = 0.0;
    int iterations = 0;
    double dual = 0.0;     // F at the end
    bool guessed = false;  // started from the scaled prior (below), not from mu = 0
};

// Maximum-entropy weights w_k = w0_k exp(phi_k . mu) meeting phi^T w = d, by Newton on the
// convex dual F(mu) = sum_k w_k(mu) - mu . d with backtracking. `w` returns the weights.
// With `unbounded` > 0 the solve also stops once F < -unbounded: the dual of an infeasible moment
// problem is unbounded below, and a trial support need not be followed that far.
Solve newton_from(const std::vector<Vec9>& phi, const std::vector<double>& w0, const Vec9& d, int active,
                  const PositiveLaplacianOptions& o, std::vector<double>& w, double unbounded, bool guess) {
    const size_t k = phi.size();
    Vec9 mu = Vec9::Zero();
    w.assign(k, 0.0);
    auto evaluate = [&](const Vec9& m, std::vector<double>& out) {
        double f = -m.dot(d);
        for (size_t j = 0; j < k; ++j) {
            out[j] = w0[j] * std::exp(std::min(phi[j].dot(m), 700.0));
            f += out[j];
        }
        return f;
    };
    thread_local std::vector<double> trial;  // work space, kept between calls (no allocation per particle)
    trial.resize(k);
    // F(0) = sum_j w0_j: exp(0) = 1 exactly, so the weights at mu = 0 are the prior itself (the
    // bits evaluate(0) gives, without k calls of exp). Where a feature is not finite, phi_j . 0 is
    // NaN and evaluate(0) gives a NaN weight: that row takes evaluate's own formula, and F starts
    // at evaluate's -0 . d (NaN for a non-finite d), so NaN propagates as it did from evaluate(0).
    double f = -mu.dot(d);
    for (size_t j = 0; j < k; ++j) {
        w[j] = phi[j].allFinite() ? w0[j] : w0[j] * std::exp(std::min(phi[j].dot(mu), 700.0));
        f += w[j];
    }
    bool guessed = false;
    if (guess && active == 9) {
        // A start on the line mu = (0, 0, 0, m, m, m, 0, 0, 0), which scales each weight by
        // exp(m q_j), q_j = |r_j|^2 / (2 s^2): m meets the trace of the second-moment conditions,
        // sum_j w0_j q_j exp(m q_j) = d_3 + d_4 + d_5, from the guess log(target / sum w0 q) / q_mean
        // and two scalar Newton steps. The prior's scale is what Newton from mu = 0 spent most of
        // its steps on (5.9 steps a particle for the 7-point stencils, measured, issue 9); on a
        // lattice the start is the solution up to round-off. It is used only where it lowers the
        // dual, so the solve stays the same descent from a better point.
        const double target = d[3] + d[4] + d[5];
        double swq = 0.0, swq2 = 0.0;
        for (size_t j = 0; j < k; ++j) {
            const double q = phi[j][3] + phi[j][4] + phi[j][5];
            swq += w0[j] * q;
            swq2 += w0[j] * q * q;
        }
        if (target > 0.0 && swq > 0.0 && swq2 > 0.0) {
            double m = std::log(target / swq) / (swq2 / swq);
            for (int it = 0; it < 2 && std::isfinite(m); ++it) {
                double h = 0.0, dh = 0.0;
                for (size_t j = 0; j < k; ++j) {
                    const double q = phi[j][3] + phi[j][4] + phi[j][5];
                    const double e = w0[j] * q * std::exp(std::min(m * q, 700.0));
                    h += e;
                    dh += e * q;
                }
                if (!(dh > 0.0)) break;
                m -= (h - target) / dh;
            }
            if (std::isfinite(m)) {
                Vec9 start = Vec9::Zero();
                start.segment<3>(3).setConstant(m);
                const double fs = evaluate(start, trial);
                if (std::isfinite(fs) && fs < f) {
                    mu = start;
                    f = fs;
                    w.swap(trial);
                    guessed = true;
                }
            }
        }
    }
    Solve s;
    s.guessed = guessed;
    bool polished = false;
    for (s.iterations = 0;; ++s.iterations) {
        Vec9 g = -d;
        for (size_t j = 0; j < k; ++j) g.noalias() += w[j] * phi[j];
        s.residual = g.head(active).cwiseAbs().maxCoeff();
        // From the scaled prior, Newton often meets the tolerance at once and would stop there,
        // with the moments off by up to the tolerance, where the solve from mu = 0 overshoots it by
        // its quadratic convergence (measured: largest residual 6.1e-12 against 8.5e-13 at dx = 0.1,
        // h = 1.5 dx, and a steady exact-quadratic test 7x further off). One more step then.
        const bool converged = s.residual <= o.tolerance;
        if ((converged && (!guessed || polished || s.residual <= 1e-3 * o.tolerance)) ||
            s.iterations >= o.max_iterations)
            break;
        if (converged) polished = true;
        // The Hessian only when a step follows (not at the converged point). Only the lower
        // triangle: the factorisation reads no other (half the work of the full outer products).
        // A product with a zero feature adds a signed zero, which leaves every sum as it is (each
        // entry starts at +0), so only the non-zero features are visited: on a lattice a
        // neighbour has 2 of 9 (r_a / s and its square), a ghost 1 to 3. Where a weight is not
        // finite, or so large that w f could overflow (features are O(1)), the full loop runs, to
        // give the NaN that inf * 0 would; so it does for the whole row where any feature is not
        // finite (an inf feature times a zero one is NaN in the full loop).
        Mat9 hess = Mat9::Zero();
        for (size_t j = 0; j < k; ++j) {
            const Vec9& f = phi[j];
            int nz[9], m = 0;
            const bool full = !(std::abs(w[j]) < 1e300) || !f.allFinite();
            for (int c = 0; c < 9; ++c)
                if (full || f[c] != 0.0) nz[m++] = c;
            for (int a = 0; a < m; ++a) {
                const int c = nz[a];
                const double wf = w[j] * f[c];
                for (int b = a; b < m; ++b) hess(nz[b], c) += wf * f[nz[b]];
            }
        }
        for (int a = active; a < 9; ++a) hess(a, a) = 1.0;
        hess.diagonal().array() += 1e-14 * hess.diagonal().head(active).maxCoeff();
        const Vec9 step = -solve_ldlt9(hess, g);
        const double slope = g.dot(step);
        double t = 1.0;
        bool moved = false;
        for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
            const Vec9 m = mu + t * step;
            const double ft = evaluate(m, trial);
            // Armijo on the dual; near the solution its decrease (~ residual^2) drowns in the
            // round-off of F, and a step that lowers the residual without raising F is taken.
            bool accept = ft <= f + 1e-4 * t * slope;
            if (!accept && ft <= f + 1e-13 * std::abs(f)) {
                Vec9 gt = -d;
                for (size_t j = 0; j < k; ++j) gt.noalias() += trial[j] * phi[j];
                accept = gt.head(active).cwiseAbs().maxCoeff() < s.residual;
            }
            if (accept) {
                mu = m;
                f = ft;
                w.swap(trial);
                moved = true;
                break;
            }
        }
        if (!moved) break;  // stagnated: round-off level of the dual
        if (unbounded > 0.0 && f < -unbounded) break;
    }
    s.dual = f;
    return s;
}

// The solve from the scaled prior; where that does not reach the tolerance (a thin feasible set,
// where Newton stagnates) and the dual was not found unbounded, the solve from mu = 0 is run as
// well and the smaller residual is kept, so that the start never leaves a stencil less exact than
// before (a jittered edge particle did: test_per_axis_conductivity_quadratic_exact).
Solve newton(const std::vector<Vec9>& phi, const std::vector<double>& w0, const Vec9& d, int active,
             const PositiveLaplacianOptions& o, std::vector<double>& w, double unbounded = 0.0) {
    Solve s = newton_from(phi, w0, d, active, o, w, unbounded, true);
    if (!s.guessed || s.residual <= o.tolerance || (unbounded > 0.0 && s.dual < -unbounded)) return s;
    thread_local std::vector<double> alt;
    const Solve t = newton_from(phi, w0, d, active, o, alt, unbounded, false);
    // The zero start wins when it is closer, or when the guessed start ended on a NaN (never the
    // other way round).
    if (t.residual < s.residual || (std::isnan(s.residual) && !std::isnan(t.residual))) {
        w.swap(alt);
        return t;
    }
    return s;
}

// Non-negative least squares (Lawson and Hanson's active-set method): w >= 0 minimising
// |P (phi^T w) - P d| over the `active` rows of the constraint map, where the maximum-entropy
// Newton cannot converge (a feasible set so thin that its solution has zero weights, which
// w0 exp(.) never reaches). The answer is a vertex of the feasible set when it is not empty: at
// most `active` non-zero weights, the moment conditions met to round-off (Seibold's minimal
// positive stencils are such vertices, chosen by a linear objective).
std::vector<double> nnls(const std::vector<Vec9>& phi, const Vec9& d, int active) {
    const int k = static_cast<int>(phi.size());
    Eigen::MatrixXd a(active, k);
    for (int j = 0; j < k; ++j) a.col(j) = phi[static_cast<size_t>(j)].head(active);
    const Eigen::VectorXd b = d.head(active);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(k);
    std::vector<char> passive(static_cast<size_t>(k), 0);
    const double tol = 1e-13 * std::max(1.0, a.cwiseAbs().maxCoeff()) * std::max(1.0, b.cwiseAbs().maxCoeff());
    auto solve_passive = [&](Eigen::VectorXd& z) {
        std::vector<int> cols;
        for (int j = 0; j < k; ++j)
            if (passive[static_cast<size_t>(j)]) cols.push_back(j);
        Eigen::MatrixXd ap(active, static_cast<Eigen::Index>(cols.size()));
        for (size_t c = 0; c < cols.size(); ++c) ap.col(static_cast<Eigen::Index>(c)) = a.col(cols[c]);
        const Eigen::VectorXd zp = ap.completeOrthogonalDecomposition().solve(b);
        z.setZero(k);
        for (size_t c = 0; c < cols.size(); ++c) z[cols[c]] = zp[static_cast<Eigen::Index>(c)];
    };
    for (int outer = 0; outer < 3 * k + 30; ++outer) {
        const Eigen::VectorXd g = a.transpose() * (b - a * x);
        int t = -1;
        double best = tol;
        for (int j = 0; j < k; ++j)
            if (!passive[static_cast<size_t>(j)] && g[j] > best) {
                best = g[j];
                t = j;
            }
        if (t < 0) break;
        passive[static_cast<size_t>(t)] = 1;
        Eigen::VectorXd z;
        for (int inner = 0; inner < 3 * k + 30; ++inner) {
            solve_passive(z);
            double alpha = 1.0;
            bool all_positive = true;
            for (int j = 0; j < k; ++j)
                if (passive[static_cast<size_t>(j)] && z[j] <= 0.0) {
                    all_positive = false;
                    alpha = std::min(alpha, x[j] / (x[j] - z[j]));
                }
            if (all_positive) break;
            x += alpha * (z - x);
            for (int j = 0; j < k; ++j)
                if (passive[static_cast<size_t>(j)] && x[j] <= 1e-15 * std::max(1.0, x.cwiseAbs().maxCoeff())) {
                    passive[static_cast<size_t>(j)] = 0;
                    x[j] = 0.0;
                }
        }
        for (int j = 0; j < k; ++j) x[j] = passive[static_cast<size_t>(j)] ? std::max(z[j], 0.0) : 0.0;
    }
    return std::vector<double>(x.data(), x.data() + k);
}

// Max-norm residual of the active rows of phi^T w = d.
double moment_residual(const std::vector<Vec9>& phi, const std::vector<double>& w, const Vec9& d, int active) {
    Vec9 g = -d;
    for (size_t j = 0; j < phi.size(); ++j) g.noalias() += w[j] * phi[j];
    return g.head(active).cwiseAbs().maxCoeff();
}

// The entries [offsets[i], offsets[i+1]) of particle i's neighbour list in an order fixed by the
// geometry alone: by the offset x_j - x_i, lexicographically (z, then y, then x; no two are equal,
// coincident particles being refused). z first because the generators number x fastest: there the
// list (ascending index) is in this order already, and the check below skips the sort. Every sum of a stencil runs in this order, so that the
// stencil of a particle (its support choice, Newton iterates and weights) is the same bits however
// the cloud is numbered; the neighbour list's own order (increasing index) is not.
struct OffsetKey {
    double x, y, z;  // the offset's z, y, x: the keys in the order compared
    int p;
};

void canonical_neighbour_order(const Points& x, const NeighbourList& nb, int i, std::vector<Eigen::Vector3d>& offset,
                               std::vector<OffsetKey>& keys, std::vector<int>& order) {
    const int begin = nb.offsets[static_cast<size_t>(i)], end = nb.offsets[static_cast<size_t>(i) + 1];
    offset.resize(static_cast<size_t>(end - begin));
    keys.resize(static_cast<size_t>(end - begin));
    order.resize(static_cast<size_t>(end - begin));
    for (int p = begin; p < end; ++p) {
        const Eigen::Vector3d r = (x.row(nb.indices[static_cast<size_t>(p)]) - x.row(i)).transpose();
        offset[static_cast<size_t>(p - begin)] = r;
        keys[static_cast<size_t>(p - begin)] = OffsetKey{r[2], r[1], r[0], p};
    }
    const auto less = [](const OffsetKey& a, const OffsetKey& b) {
        return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
    };
    if (!std::is_sorted(keys.begin(), keys.end(), less)) std::sort(keys.begin(), keys.end(), less);
    for (size_t q = 0; q < keys.size(); ++q) order[q] = keys[q].p;
}

// The slope functional of MixedMoment along the tangent t of face a (membership a of particle
// i), over the memberships of a's patch that carry a ghost among i's neighbours (below); where
// those do not determine it (too few, or one-sided: a corner at h = dx), over the neighbours'
// neighbours as well, weighted by the kernel at twice the radius. A linear fit would be exact only
// for linear data, and its one-sided O(h) slope error would spoil the edge rows. Also sets
// mm.curvature = t . dn'_a/dt, the same functional applied to the ghost normals. No slope (an
// empty functional) where even the two-ring does not determine it.
void face_slope(const ParticleSet& particles, const NeighbourList& nb, const StencilContext& ctx, int i, int a,
                const Eigen::Vector3d& t, const Points& ghost_normal, MixedMoment& mm) {
    const Points& x = particles.positions();
    const int patch = particles.member_patch()[static_cast<size_t>(a)];
    const double h = ctx.h;
    // A patch can hold faces that meet at a sharp edge (a crease that separates nothing, a block
    // whose faces join through a fillet elsewhere): members whose constraint direction is more than
    // 80 degrees from n'_a are on another face and are left out (a sharp edge within a patch is a
    // right angle in the parts measured; a bolt hole a few dx across turns its normals by more than
    // 60 degrees within the rings, and a tighter bound left too few members there).
    const Eigen::Vector3d na_face = ghost_normal.row(a).transpose();
    const auto member_on_patch = [&](int j) {
        for (int k = particles.patch_begin(j); k < particles.patch_begin(j + 1); ++k)
            if (particles.member_patch()[static_cast<size_t>(k)] == patch && ghost_normal.row(k).squaredNorm() > 0.0)
                return ghost_normal.row(k).dot(na_face) >= 0.17 ? k : -1;
        return -1;
    };
    std::vector<int> members, points;
    // Two complements of t (unit): the parts of the slope of the ghost normals that the closure's
    // curvature term (t . dn'/dt) t . grad T cannot carry.
    const Eigen::Vector3d na = ghost_normal.row(a).transpose();
    Eigen::Vector3d e1 = t.cross(na);
    if (!(e1.norm() > 1e-8)) e1 = t.unitOrthogonal();
    e1.normalize();
    const Eigen::Vector3d e2 = t.cross(e1).normalized();
    // The rings: 1, the neighbours; k > 1, the members among the neighbours of ring k - 1's members.
    std::vector<std::vector<int>> ring_points;
    {
        std::vector<int> cur;
        for (int q = nb.offsets[static_cast<size_t>(i)]; q < nb.offsets[static_cast<size_t>(i) + 1]; ++q) {
            const int j = nb.indices[static_cast<size_t>(q)];
            if (member_on_patch(j) >= 0) cur.push_back(j);
        }
        ring_points.push_back(cur);
        for (int ring = 2; ring <= 3; ++ring) {
            std::vector<int> seen = cur;
            for (int j : cur)
                for (int p = nb.offsets[static_cast<size_t>(j)]; p < nb.offsets[static_cast<size_t>(j) + 1]; ++p) {
                    const int k = nb.indices[static_cast<size_t>(p)];
                    if (k != i && member_on_patch(k) >= 0) seen.push_back(k);
                }
            std::sort(seen.begin(), seen.end());
            seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
            cur = seen;
            ring_points.push_back(cur);
        }
    }
    // Attempts (ring, exact): the exact conditions (below) on rings 1 to 3, then the conditions
    // exact for a smooth face only on rings 1 and 2.
    constexpr int attempts[5][2] = {{1, 1}, {2, 1}, {3, 1}, {1, 0}, {2, 0}};
    double best = std::numeric_limits<double>::infinity();
    for (const auto& at : attempts) {
        const int ring = at[0];
        const bool exact = at[1] != 0;
        members.clear();
        points.clear();
        for (int j : ring_points[static_cast<size_t>(ring - 1)]) members.push_back(member_on_patch(j)), points.push_back(j);
        if (members.size() < 5) continue;
        // Coefficients c_q of sum_q c_q (f_q - f_a), the least weighted norm sum c_q^2 / w_q among
        // those that meet:
        //   sum c_q r_q = t, sum c_q r_q r_q^T = 0: the slope of the restriction to the face of
        //   every quadratic f of space (on a plane face, the 5 conditions of a quadratic in the
        //   face coordinates), and so of T and of the data of a smooth face;
        //   (exact) sum c_q sym(r_q d_q^T) = 0 and sum c_q d_q . e = 0 for the two complements e
        //   of t, with d_q = n'_q - n'_a: for any normals the members carry (a faceted face: each
        //   its triangle's or an interpolated vertex normal), sum c_q (kappa_q - kappa_a) with
        //   kappa_q = n'_q . grad T(x_q) of a quadratic T is then t^T H n'_a + (t . s(n')) t . grad T,
        //   which the closure takes (MixedMoment). A smooth face (a sphere, a cylinder along a
        //   principal direction) meets these with the first two; a faceted one needs them.
        const double radius = ring;
        const int count = static_cast<int>(members.size());
        constexpr int rows = 17;
        const int used = exact ? rows : 9;
        Eigen::Matrix<double, rows, Eigen::Dynamic> bm = Eigen::Matrix<double, rows, Eigen::Dynamic>::Zero(rows, count);
        Eigen::VectorXd weight(count);
        for (int q = 0; q < count; ++q) {
            const Eigen::Vector3d r = (x.row(points[static_cast<size_t>(q)]) - x.row(i)).transpose();
            const Eigen::Vector3d u = r / h;
            const Eigen::Vector3d dn = ghost_normal.row(members[static_cast<size_t>(q)]).transpose() - na;
            bm.col(q).head<9>() << u[0], u[1], u[2], u[0] * u[0], u[1] * u[1], u[2] * u[2], u[0] * u[1], u[0] * u[2], u[1] * u[2];
            if (exact) {
                const Eigen::Matrix3d sd = 0.5 * (u * dn.transpose() + dn * u.transpose());
                bm.col(q).segment<8>(9) << sd(0, 0), sd(1, 1), sd(2, 2), sd(0, 1), sd(0, 2), sd(1, 2), dn.dot(e1), dn.dot(e2);
            }
            weight[q] = ctx.kernel.value(r.norm() / radius, h);
        }
        Eigen::Matrix<double, rows, 1> target = Eigen::Matrix<double, rows, 1>::Zero();
        target.head<3>() = t;
        const Eigen::Matrix<double, rows, rows> gram = bm * weight.asDiagonal() * bm.transpose();
        Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, rows, rows>> cod;
        cod.setThreshold(1e-10);
        cod.compute(gram);
        const Eigen::VectorXd c = weight.asDiagonal() * (bm.transpose() * cod.solve(target));
        // Conditions met (a plane face needs only 5 of the 9, the rest hold by themselves), and
        // the slope along t determined (two rows of points across the edge at least). The faces
        // of a file in single precision are planes only to its rounding (the members of a
        // chamfer 20 mm long lie up to 5e-6 mm off their plane, measured): where no attempt meets
        // the conditions to 1e-9, the one that comes closest, within 1e-4, is taken; without a
        // slope the closure would miss the data's whole change along the face.
        const double residual = (bm * c - target).cwiseAbs().maxCoeff();
        if (!(residual < best) || cod.rank() < 5) continue;
        best = residual;
        mm.slope.clear();
        double curvature = 0.0;
        for (int q = 0; q < count; ++q) {
            const double cq = c[q] / h;
            if (cq == 0.0) continue;
            mm.slope.emplace_back(members[static_cast<size_t>(q)], cq);
            curvature += cq * (ghost_normal.row(members[static_cast<size_t>(q)]).transpose() - na).dot(t);
        }
        mm.curvature = curvature;
        if (best <= 1e-9) return;
    }
    if (!(best <= 1e-4)) {
        mm.slope.clear();
        mm.curvature = 0.0;
    }
}

// The moment directions left free at the wedges (a, b) of `wedges`: the face conditions
// differentiated along their faces, t_ab^T M n'_a and t_ba^T M n'_b, with t_ab the tangent of face a
// in span(n'_a, n'_b). Where the wedge is nearly a right angle (|n'_a . n'_b| <= near_right_angle:
// faceted or float-rounded faces that meet at 90 degrees) the two are nearly one direction, and two
// would leave free their small difference too, whose coefficient, found from the stencil's moment
// error, would multiply the closures' errors by 1 / |n'_a . n'_b|; there the one direction
// (sym(t_ab n'_a^T) + sym(t_ba n'_b^T)) / 2 is left free, closed half from each face (at right
// angles both are sym(n'_a n'_b^T)). Appends to `dropped`.
constexpr double near_right_angle = 0.1;

void wedge_directions(const std::vector<std::pair<size_t, size_t>>& wedges, const std::vector<Eigen::Vector3d>& normals,
                      const Points& raw_normal, const std::vector<int>& ghost_member, std::vector<Dropped>& dropped) {
    int group = group_count(dropped);
    for (const auto& [a, b] : wedges) {
        const Eigen::Vector3d plane = normals[a].cross(normals[b]);
        const bool one = std::abs(normals[a].dot(normals[b])) <= near_right_angle;
        for (const auto& [f, o] : {std::pair<size_t, size_t>{a, b}, std::pair<size_t, size_t>{b, a}}) {
            Eigen::Vector3d t = plane.cross(raw_normal.row(ghost_member[f]).transpose()).normalized();
            // Towards the other face's constraint direction, so that the two halves of a shared
            // direction add up (t_ab . n'_b > 0; at right angles t_ab = n'_b and t_ba = n'_a).
            if (t.dot(normals[o]) < 0.0) t = -t;
            dropped.push_back(Dropped{t, normals[f], f, o, group, one ? 0.5 : 1.0});
            if (!one) ++group;
        }
        if (one) ++group;
    }
}

// The edge closures of particle i's stencil `row` (neighbour id, weight): E = M - Lambda,
// M = 1/2 sum_j w_ij x_ji x_ji^T, is what the dropped constraints left, E = sum_r gamma_r
// sym(t_r n'_r^T) over the dropped directions (E lies in their span to the solve's tolerance):
// the least-squares, minimum-norm gamma, in the feature coordinates of constraint_map, so that a
// direction found twice (right angles) takes half from each face. Appends one MixedMoment per
// direction whose gamma is not zero to round-off, with its face slope.
void edge_closures(const StencilContext& ctx, const Points& ghost_normal, int i, const Eigen::Vector3d& lam, double scale,
                   const std::vector<std::pair<int, double>>& row, const std::vector<Dropped>& dropped,
                   const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& ghost_member,
                   std::vector<MixedMoment>& out) {
    if (dropped.empty()) return;
    const Points& x = ctx.particles.positions();
    Eigen::Matrix3d e = -lam.asDiagonal().toDenseMatrix();
    for (const auto& [j, v] : row) {
        const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
        e.noalias() += 0.5 * v * r * r.transpose();
    }
    const Eigen::MatrixXd cols = dropped_columns(dropped);
    Eigen::Matrix<double, 6, 1> ev;
    ev << e(0, 0), e(1, 1), e(2, 2), 2.0 * e(0, 1), 2.0 * e(0, 2), 2.0 * e(1, 2);
    // The rank decision of constraint_map (singular values above same_direction_tolerance of the
    // largest): a direction it found dependent on the others takes no coefficient of its own.
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
    cod.setThreshold(same_direction_tolerance);
    cod.compute(cols);
    const Eigen::VectorXd gam = cod.solve(ev);
    for (const Dropped& d : dropped) {
        const double gamma = d.share * gam[d.group];
        // A moment met to round-off (a lattice's right-angle edge) needs no closure.
        if (!(std::abs(gamma) > 1e-13 * scale)) continue;
        const size_t f = d.face, o = d.other;
        MixedMoment mm{i, ghost_member[f], ghost_member[o], gamma};
        const Eigen::Vector3d& t = d.t;
        // t = along_a n'_a + along_b n'_b (t lies in their span by construction).
        Eigen::Matrix<double, 3, 2> basis;
        basis << normals[f], normals[o];
        const Eigen::Vector2d along = basis.colPivHouseholderQr().solve(t);
        mm.along_a = along[0];
        mm.along_b = along[1];
        face_slope(ctx.particles, ctx.neighbours, ctx, i, ghost_member[f], t, ghost_normal, mm);
        out.push_back(std::move(mm));
    }
}

// What the fallbacks of one particle read (see rescue_particle).
struct RescueContext {
    const StencilContext& ctx;
    const NeighbourList& far;  // neighbours within far_radius of the particles to rescue
    const Points& conductivity;
    const Points& div_conductivity;
    const Points& ghost_normal;
    const PositiveLaplacianOptions& options;
    double full_radius, far_radius;
};

// How the mixed second moments of an edge or corner are treated in one fallback attempt.
enum class Mixed : std::uint8_t {
    usual,  // as in the regular solve: dropped on convex wedges only
    drop,   // dropped on every wedge of faces that are not nearly parallel (closed as on convex ones)
    trace,  // first order: only the first moments and the trace of the second moments
};

// The fallbacks for a particle whose regular solve at 2h failed, in order (the first that meets
// the conditions to `accept` is kept): the same conditions by non-negative least squares ("lp");
// at 2h with every face pair's mixed moments dropped and closed from the face data ("wedge"); supports grown
// past 2h by grow_ratio up to grow_limit x 2h ("grown", mixed moments relaxed where there are face
// pairs); first-order conditions on the largest support ("first_order"). Each attempt runs the
// maximum-entropy Newton, then NNLS where Newton does not reach 1e-9 (the smaller residual is kept).
// Writes the particle's entries of `out` (residual, iterations, support, route, beta), its row
// (`row`: columns ascending, weights below 1e-14 of the largest left out) and its mixed moments.
// \returns "" on success, else the error message naming the particle and why it has no stencil.
std::string rescue_particle(const RescueContext& rc, int i, PositiveLaplacian& out, std::vector<std::pair<int, double>>& row,
                            std::vector<MixedMoment>& mixed) {
    const StencilContext& ctx = rc.ctx;
    const ParticleSet& particles = ctx.particles;
    const Points& x = particles.positions();
    const Eigen::VectorXd& vol = particles.volumes();
    const NeighbourList& far = rc.far;
    std::vector<Eigen::Vector3d> offset;
    std::vector<OffsetKey> keys;
    std::vector<int> canonical;
    canonical_neighbour_order(x, far, i, offset, keys, canonical);
    const int begin = far.offsets[static_cast<size_t>(i)];
    std::vector<int> ghost_member;
    for (int m = particles.patch_begin(i); m < particles.patch_begin(i + 1); ++m)
        if (rc.ghost_normal.row(m).squaredNorm() > 0.0) ghost_member.push_back(m);
    std::sort(ghost_member.begin(), ghost_member.end(), [&](int a, int b) {
        const auto ra = rc.ghost_normal.row(a), rb = rc.ghost_normal.row(b);
        return std::lexicographical_compare(ra.data(), ra.data() + 3, rb.data(), rb.data() + 3);
    });
    std::vector<Eigen::Vector3d> normals;
    for (int m : ghost_member) normals.push_back(rc.ghost_normal.row(m).transpose());
    std::vector<std::pair<size_t, size_t>> pairs;  // face pairs that are not nearly parallel
    for (size_t a = 0; a < normals.size(); ++a)
        for (size_t b = a + 1; b < normals.size(); ++b)
            if (std::abs(normals[a].dot(normals[b])) <= 0.9) pairs.emplace_back(a, b);

    struct Attempt {
        double radius;
        Mixed rule;
        StencilRoute route;
    };
    std::vector<Attempt> attempts{{rc.full_radius, Mixed::usual, StencilRoute::lp}};
    if (!pairs.empty()) attempts.push_back({rc.full_radius, Mixed::drop, StencilRoute::wedge});
    for (double r = rc.full_radius * rc.options.grow_ratio; r <= rc.far_radius * (1.0 + 1e-12); r *= rc.options.grow_ratio) {
        const double rr = std::min(r, rc.far_radius);
        attempts.push_back({rr, Mixed::usual, StencilRoute::grown});
        if (!pairs.empty()) attempts.push_back({rr, Mixed::drop, StencilRoute::grown});
    }
    attempts.push_back({rc.far_radius, Mixed::trace, StencilRoute::first_order});

    const Eigen::Vector3d lam = rc.conductivity.row(i).transpose();
    const double scale = lam.mean();
    std::vector<Vec9> phi;
    std::vector<double> w0, w;
    std::vector<int> sel;
    double best_residual = std::numeric_limits<double>::infinity();
    for (const Attempt& at : attempts) {
        const bool full = at.radius == rc.full_radius;
        const double hs = full ? ctx.h : at.radius / ctx.kernel.support_factor();
        const double s = hs;
        sel.clear();
        phi.clear();
        w0.clear();
        for (int p : canonical) {
            const Eigen::Vector3d& r = offset[static_cast<size_t>(p - begin)];
            const double d = r.norm();
            if (!(d < at.radius)) continue;
            sel.push_back(far.indices[static_cast<size_t>(p)]);
            phi.push_back(features(r, s));
            w0.push_back(std::max(vol[sel.back()] * 2.0 * -ctx.kernel.derivative(d, hs) / d * s * s, 1e-300));
        }
        const size_t count = sel.size();
        for (const Eigen::Vector3d& nrm : normals) {
            Vec9 f = Vec9::Zero();
            f.head<3>() = nrm;
            phi.push_back(f);
            w0.push_back(1.0);
        }
        Vec9 d;
        d << rc.div_conductivity.row(i).transpose() * (s / scale), lam / scale, 0.0, 0.0, 0.0;
        // The pairs whose mixed moment the stencil does not meet (the edge correction's gamma).
        std::vector<std::pair<size_t, size_t>> relaxed;
        std::vector<Dropped> dropped;
        Mat9 proj = Mat9::Identity();
        int active = 9;
        if (at.rule == Mixed::usual) {
            for (const auto& [a, b] : pairs) {
                bool convex = true;
                for (size_t q = 0; q < count && convex; ++q) {
                    const Eigen::Vector3d r = (x.row(sel[q]) - x.row(i)).transpose();
                    convex = r.dot(normals[a]) <= 1e-6 * s && r.dot(normals[b]) <= 1e-6 * s;
                }
                if (convex) relaxed.emplace_back(a, b);
            }
        } else if (at.rule == Mixed::drop) {
            relaxed = pairs;
        }
        if (at.rule == Mixed::trace) {
            proj.setZero();
            proj.topLeftCorner<3, 3>().setIdentity();
            proj.block<1, 3>(3, 3).setConstant(1.0);
            active = 4;
        } else {
            wedge_directions(relaxed, normals, particles.member_normal(), ghost_member, dropped);
            active = constraint_map(dropped, proj);
        }
        if (active < 9)
            for (auto& f : phi) f = proj * f;
        const Vec9 dp = active < 9 ? Vec9(proj * d) : d;
        Solve result;
        result.residual = std::numeric_limits<double>::infinity();
        // The regular solve at 2h already ran Newton on the usual conditions.
        if (!(full && at.rule == Mixed::usual)) result = newton(phi, w0, dp, active, rc.options, w);
        bool finite = std::isfinite(result.residual);
        for (double v : w) finite = finite && std::isfinite(v);
        if (!finite) result.residual = std::numeric_limits<double>::infinity();
        StencilRoute route = at.route;
        if (!(result.residual <= 1e-9)) {
            std::vector<double> v = nnls(phi, dp, active);
            const double r = moment_residual(phi, v, dp, active);
            if (r < result.residual) {
                w.swap(v);
                result.residual = r;
                result.iterations = 0;
            }
        }
        best_residual = std::min(best_residual, result.residual);
        if (!(result.residual <= rc.options.accept)) continue;
        if (at.rule == Mixed::trace) {
            // The first-order conditions hold too for weights on neighbours in one plane only (a
            // particle whose neighbours all lie on one side, without the boundary membership that
            // would close its stencil): no diffusion across that plane. Such a stencil is refused:
            // its second moments must conduct in every direction (M not singular: lambda_min(M) >=
            // 1e-6 lambda_min(Lambda); an in-plane stencil has 0 there, up to round-off).
            Eigen::Matrix3d mom = Eigen::Matrix3d::Zero();
            for (size_t q = 0; q < count; ++q) {
                const Eigen::Vector3d r = (x.row(sel[q]) - x.row(i)).transpose();
                mom.noalias() += 0.5 * (w[q] * scale / (s * s)) * r * r.transpose();
            }
            const double low = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(mom, Eigen::EigenvaluesOnly).eigenvalues()[0];
            if (!(low >= 1e-6 * lam.minCoeff())) continue;
        }

        out.residual[i] = result.residual;
        out.iterations[i] = result.iterations;
        out.support[i] = hs;
        out.route[i] = static_cast<int>(route);
        row.clear();
        double top = 0.0;
        for (size_t q = 0; q < count; ++q) top = std::max(top, w[q] * scale / (s * s));
        for (size_t q = 0; q < count; ++q) {
            const double v = w[q] * scale / (s * s);
            if (v > 1e-14 * top) row.emplace_back(sel[q], v);
        }
        std::sort(row.begin(), row.end());
        for (size_t g = 0; g < ghost_member.size(); ++g) out.beta[ghost_member[g]] = w[count + g] * scale / s;
        // The edge closures of the dropped directions, as in the regular solve.
        edge_closures(ctx, rc.ghost_normal, i, lam, scale, row, dropped, normals, ghost_member, mixed);
        return "";
    }
    // Not even a first-order stencil: say why, from the neighbours within far_radius.
    const int k = far.count(i);
    Eigen::MatrixXd r(std::max(k, 1), 3);
    r.setZero();
    for (int p = 0; p < k; ++p) r.row(p) = offset[static_cast<size_t>(p)].transpose();
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(r).singularValues();
    int rank = 0;
    for (int a = 0; a < 3; ++a) rank += sv[a] > 1e-6 * std::max(sv[0], std::numeric_limits<double>::min());
    std::ostringstream msg;
    msg << describe_particle(particles, i) << " has no non-negative Laplacian stencil, not even a first-order one: ";
    if (rank < 3)
        msg << "its " << k << " neighbours within " << rc.far_radius << " (" << rc.options.grow_limit << " x 2h) "
            << (rank == 0 ? "are none" : rank == 1 ? "lie on one line" : "lie in one plane")
            << " (fewer than 3 non-coplanar neighbours)";
    else
        msg << "its " << k << " neighbours within " << rc.far_radius << " (" << rc.options.grow_limit << " x 2h) "
            << "do not surround it and its " << normals.size() << " boundary membership(s) do not close the stencil "
            << "(moment residual " << best_residual << "; is the particle outside the surface, or on a sliver thinner "
            << "than the spacing?)";
    msg << "; increase h or refine the cloud there";
    return msg.str();
}

}  // namespace

PositiveLaplacian positive_laplacian(const StencilContext& ctx, const Points& conductivity,
                                     const Points& div_conductivity, const std::vector<char>& skip,
                                     const Points& ghost_normal, int threads, PositiveLaplacianOptions options) {
    const ParticleSet& particles = ctx.particles;
    const NeighbourList& nb = ctx.neighbours;
    const int n = particles.size();
    const Points& x = particles.positions();
    const Eigen::VectorXd& vol = particles.volumes();
    if (!(options.first_radius > 0.0) || !(options.growth > 1.0) || options.trial_iterations < 1)
        throw std::invalid_argument("positive_laplacian: compact supports need first_radius > 0, growth > 1 and "
                                    "trial_iterations >= 1");

    PositiveLaplacian out;
    out.beta = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(particles.member_patch().size()));
    out.residual = Eigen::VectorXd::Zero(n);
    out.iterations = Eigen::VectorXi::Zero(n);
    out.support = Eigen::VectorXd::Zero(n);
    std::vector<double> values(nb.indices.size(), 0.0);
    out.route = Eigen::VectorXi::Constant(n, -1);
    std::vector<std::vector<int>> failed(static_cast<size_t>(resolve_thread_count(threads)));
    std::vector<std::vector<MixedMoment>> mixed(static_cast<size_t>(n));

    const double full_radius = ctx.kernel.support_factor() * ctx.h;

#pragma omp parallel num_threads(resolve_thread_count(threads))
    {
        std::vector<Vec9> phi;
        std::vector<double> w0, w, dist, radii;
        std::vector<Eigen::Vector3d> normals;
        std::vector<int> ghost_member, sel, canonical;
        std::vector<Eigen::Vector3d> offset;
        std::vector<OffsetKey> keys;
#pragma omp for schedule(dynamic, 64)
        for (int i = 0; i < n; ++i) {
            if (skip[static_cast<size_t>(i)]) continue;
            const int begin = nb.offsets[static_cast<size_t>(i)], end = nb.offsets[static_cast<size_t>(i) + 1];
            canonical_neighbour_order(x, nb, i, offset, keys, canonical);
            dist.clear();
            double nearest = std::numeric_limits<double>::infinity();
            for (int p = begin; p < end; ++p) {
                const double d = offset[static_cast<size_t>(p - begin)].norm();
                dist.push_back(d);
                nearest = std::min(nearest, d);
            }
            ghost_member.clear();
            for (int m = particles.patch_begin(i); m < particles.patch_begin(i + 1); ++m)
                if (ghost_normal.row(m).squaredNorm() > 0.0) ghost_member.push_back(m);
            // Ghosts in an order fixed by their normals, not by patch numbering, so that the same
            // cloud gives the same bits however its patches are named or numbered.
            std::sort(ghost_member.begin(), ghost_member.end(), [&](int a, int b) {
                const auto ra = ghost_normal.row(a), rb = ghost_normal.row(b);
                return std::lexicographical_compare(ra.data(), ra.data() + 3, rb.data(), rb.data() + 3);
            });
            // Supports to try: the full 2h only, or (compact) radii growing geometrically from
            // first_radius times the nearest neighbour's distance, the full 2h last.
            radii.clear();
            if (options.compact) {
                for (double r = options.first_radius * nearest; r < full_radius; r *= options.growth) radii.push_back(r);
            }
            radii.push_back(full_radius);
            const Eigen::Vector3d lam = conductivity.row(i).transpose();
            const double scale = lam.mean();
            for (size_t c = 0; c < radii.size(); ++c) {
                const bool last = c + 1 == radii.size();
                const double hs = last ? ctx.h : radii[c] / ctx.kernel.support_factor();  // this stencil's h
                const double s = hs;  // length scale of the solve
                sel.clear();
                phi.clear();
                w0.clear();
                normals.clear();
                for (int p : canonical) {
                    const double d = dist[static_cast<size_t>(p - begin)];
                    if (!last && !(d < radii[c])) continue;
                    const int j = nb.indices[static_cast<size_t>(p)];
                    const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
                    sel.push_back(p);
                    phi.push_back(features(r, s));
                    // Brookshaw prior 2 V_j F(r) / r, scaled by s^2 to be dimensionless.
                    w0.push_back(std::max(vol[j] * 2.0 * -ctx.kernel.derivative(d, hs) / d * s * s, 1e-300));
                }
                // Six points are the fewest a quadratic-exact 3-D stencil can have (the 7-point one).
                if (!last && sel.size() + ghost_member.size() < 6) continue;
                for (int m : ghost_member) {
                    const Eigen::Vector3d nrm = ghost_normal.row(m).transpose();
                    Vec9 f = Vec9::Zero();
                    f.head<3>() = nrm;
                    phi.push_back(f);
                    w0.push_back(1.0);
                    normals.push_back(nrm);
                }
                Vec9 d;
                d << div_conductivity.row(i).transpose() * (s / scale), lam / scale, 0.0, 0.0, 0.0;
                // A mixed moment n'_a^T M n'_b is dropped only where no non-negative stencil can meet
                // it: a convex wedge (no neighbour outside either face) between faces that are not
                // nearly parallel (a seam between two patches of one face keeps every constraint).
                // At such a wedge the moments left free are those the two face conditions give,
                // differentiated along their faces: t_ab^T M n'_a and t_ba^T M n'_b, with t_ab the
                // tangent of face a in span(n'_a, n'_b) (one direction when the faces meet at right
                // angles, where t_ab = n'_b and t_ba = n'_a).
                std::vector<std::pair<size_t, size_t>> wedges;
                for (size_t a = 0; a < normals.size(); ++a) {
                    for (size_t b = a + 1; b < normals.size(); ++b) {
                        if (std::abs(normals[a].dot(normals[b])) > 0.9) continue;
                        bool convex = true;
                        for (size_t q = 0; q < sel.size() && convex; ++q) {
                            const int j = nb.indices[static_cast<size_t>(sel[q])];
                            const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
                            convex = r.dot(normals[a]) <= 1e-6 * s && r.dot(normals[b]) <= 1e-6 * s;
                        }
                        if (convex) wedges.emplace_back(a, b);
                    }
                }
                std::vector<Dropped> dropped;
                wedge_directions(wedges, normals, particles.member_normal(), ghost_member, dropped);
                Mat9 proj;
                const int active = constraint_map(dropped, proj);
                // Without dropped pairs the map is the identity: the features stay as they are.
                if (!dropped.empty())
                    for (auto& f : phi) f = proj * f;
                const Vec9 dp = dropped.empty() ? d : Vec9(proj * d);
                PositiveLaplacianOptions o = options;
                if (!last) o.max_iterations = options.trial_iterations;
                // F starts at sum_j w0_j = O(10) and ends near it when the problem is well posed
                // (weights and multipliers O(1) in the scaled units); -1e4 is far below any
                // comfortably feasible optimum.
                const Solve result = newton(phi, w0, dp, active, o, w, last ? 0.0 : 1e4);
                bool finite = std::isfinite(result.residual);
                for (double v : w) finite = finite && std::isfinite(v);
                // A smaller support is taken only when its problem is comfortably feasible (Newton
                // converged to the tolerance); a thin feasible set grows to the next support.
                const bool ok = finite && result.residual <= (last ? options.accept : options.tolerance);
                if (!ok && !last) continue;
                out.residual[i] = finite ? result.residual : std::numeric_limits<double>::infinity();
                out.iterations[i] = result.iterations;
                if (!ok) {
                    // No stencil at 2h: the fallbacks below (rescue_particle) take it.
                    failed[static_cast<size_t>(thread_index())].push_back(i);
                    break;
                }
                out.route[i] = static_cast<int>(last ? StencilRoute::full_2h : StencilRoute::compact);
                out.support[i] = hs;
                const size_t count = sel.size();
                for (size_t q = 0; q < count; ++q) values[static_cast<size_t>(sel[q])] = w[q] * scale / (s * s);
                for (size_t g = 0; g < ghost_member.size(); ++g) out.beta[ghost_member[g]] = w[count + g] * scale / s;
                if (dropped.empty()) break;
                std::vector<std::pair<int, double>> row;
                row.reserve(count);
                for (size_t q = 0; q < count; ++q)
                    row.emplace_back(nb.indices[static_cast<size_t>(sel[q])], values[static_cast<size_t>(sel[q])]);
                edge_closures(ctx, ghost_normal, i, lam, scale, row, dropped, normals, ghost_member,
                              mixed[static_cast<size_t>(i)]);
                break;
            }
        }
    }
    // The particles without a stencil at 2h, in increasing index, each rescued on its own (the same
    // bits for any thread count and in the row-wise assembly, whose halo covers grow_limit x 2h).
    std::vector<int> pending;
    for (const auto& list : failed) pending.insert(pending.end(), list.begin(), list.end());
    std::sort(pending.begin(), pending.end());
    std::vector<int> slot_of(static_cast<size_t>(n), -1);
    std::vector<std::vector<std::pair<int, double>>> rescued(pending.size());
    if (!pending.empty()) {
        const double far_radius = options.grow_limit * full_radius;
        std::vector<char> query(static_cast<size_t>(n), 0);
        for (size_t q = 0; q < pending.size(); ++q) {
            query[static_cast<size_t>(pending[q])] = 1;
            slot_of[static_cast<size_t>(pending[q])] = static_cast<int>(q);
        }
        const NeighbourList far = find_neighbours_of(x, query, far_radius, threads);
        const RescueContext rc{ctx, far, conductivity, div_conductivity, ghost_normal, options, full_radius, far_radius};
        std::vector<std::string> why(pending.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(resolve_thread_count(threads))
        for (size_t q = 0; q < pending.size(); ++q)
            why[q] = rescue_particle(rc, pending[q], out, rescued[q], mixed[static_cast<size_t>(pending[q])]);
        for (size_t q = 0; q < pending.size(); ++q)
            if (!why[q].empty()) throw std::invalid_argument(why[q]);
    }
    for (const auto& list : mixed) out.mixed.insert(out.mixed.end(), list.begin(), list.end());
    // Straight into CSR: weights driven to underflow (directions a wedge stencil must not use) are
    // dropped, relative to the row's largest; counts first, then each thread fills whole rows.
    const int nt = resolve_thread_count(threads);
    std::vector<double> row_max(static_cast<size_t>(n), 0.0);
    SparseRowMatrix& wm = out.weights;
    wm.resize(n, n);
    int* outer = wm.outerIndexPtr();
    outer[0] = 0;
#pragma omp parallel for schedule(static) num_threads(nt)
    for (int i = 0; i < n; ++i) {
        double top = 0.0;
        int kept = 0;
        if (slot_of[static_cast<size_t>(i)] >= 0) {
            // A rescued row: its own list (sorted by column, already cut at 1e-14 of its largest).
            top = 1.0;
            kept = static_cast<int>(rescued[static_cast<size_t>(slot_of[static_cast<size_t>(i)])].size());
            row_max[static_cast<size_t>(i)] = top;
            outer[i + 1] = kept;
            continue;
        }
        for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p)
            top = std::max(top, values[static_cast<size_t>(p)]);
        for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p)
            kept += values[static_cast<size_t>(p)] > 1e-14 * top;
        row_max[static_cast<size_t>(i)] = top;
        outer[i + 1] = kept;
    }
    for (int i = 0; i < n; ++i) outer[i + 1] += outer[i];
    wm.resizeNonZeros(outer[n]);
    int* inner = wm.innerIndexPtr();
    double* val = wm.valuePtr();
#pragma omp parallel for schedule(static) num_threads(nt)
    for (int i = 0; i < n; ++i) {
        int at = outer[i];
        if (slot_of[static_cast<size_t>(i)] >= 0) {
            for (const auto& [j, v] : rescued[static_cast<size_t>(slot_of[static_cast<size_t>(i)])]) {
                inner[at] = j;
                val[at] = v;
                ++at;
            }
            continue;
        }
        const double cut = 1e-14 * row_max[static_cast<size_t>(i)];
        for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
            const double v = values[static_cast<size_t>(p)];
            if (!(v > cut)) continue;
            inner[at] = nb.indices[static_cast<size_t>(p)];
            val[at] = v;
            ++at;
        }
    }
    return out;
}

}  // namespace sphheat

namespace sphheat {

std::string to_string(Support s) { return s == Support::compact ? "compact" : "fixed"; }

std::string to_string(StencilRoute r) {
    switch (r) {
        case StencilRoute::compact: return "compact";
        case StencilRoute::full_2h: return "full_2h";
        case StencilRoute::lp: return "lp";
        case StencilRoute::wedge: return "wedge";
        case StencilRoute::grown: return "grown";
        case StencilRoute::first_order: return "first_order";
    }
    return "unknown";
}

std::vector<int> PositiveLaplacian::route_counts() const {
    std::vector<int> c(static_cast<size_t>(stencil_route_count), 0);
    for (Eigen::Index i = 0; i < route.size(); ++i)
        if (route[i] >= 0 && route[i] < stencil_route_count) ++c[static_cast<size_t>(route[i])];
    return c;
}

Support support_from_string(const std::string& name) {
    if (name == "compact") return Support::compact;
    if (name == "fixed") return Support::fixed;
    throw std::invalid_argument("unknown support '" + name + "'; choose 'compact' (the smallest feasible stencil per "
                                "particle) or 'fixed' (the full 2h)");
}

void fold_face_conditions(const std::vector<int>& rows, const std::vector<int>& begin, const Eigen::VectorXd& beta,
                          const std::vector<MixedMoment>& mixed, const Eigen::VectorXd& c0, const Eigen::VectorXd& c1,
                          Eigen::VectorXd& diag, Eigen::VectorXd& rhs, const Eigen::VectorXd* slope_c0,
                          const Eigen::VectorXd* slope_c1) {
    // The order of the sums is that of the first assembly, so a re-evaluation with unchanged data
    // reproduces it bit for bit.
    for (int i : rows) {
        double d = 0.0, r = 0.0;
        for (int k = begin[static_cast<size_t>(i)]; k < begin[static_cast<size_t>(i) + 1]; ++k) {
            d += beta[k] * c1[k];
            r += beta[k] * c0[k];
        }
        diag[i] = d;
        rhs[i] = r;
    }
    // Edge and corner rows: each mixed moment t^T H n'_a their stencil cannot reproduce is given
    // by face a's condition differentiated along its tangent t (MixedMoment): the slopes of c0 and
    // c1 along the face, and (c1_a - curvature) times t . grad T, which the two faces' conditions
    // give. A row that this would leave with a positive diagonal term gets 0 there instead, so the
    // Gershgorin discs stay in Re <= 0.
    const auto slope = [](const MixedMoment& mm, const Eigen::VectorXd& f) {
        double s = 0.0;
        for (const auto& [k, c] : mm.slope) s += c * (f[k] - f[mm.a]);
        return s;
    };
    for (size_t q = 0; q < mixed.size();) {
        const int i = mixed[q].particle;
        for (; q < mixed.size() && mixed[q].particle == i; ++q) {
            const MixedMoment& mm = mixed[q];
            const double g = c1[mm.a] - mm.curvature;
            diag[i] -= mm.gamma * (slope(mm, slope_c1 ? *slope_c1 : c1) + g * (mm.along_a * c1[mm.a] + mm.along_b * c1[mm.b]));
            rhs[i] -= mm.gamma * (slope(mm, slope_c0 ? *slope_c0 : c0) + g * (mm.along_a * c0[mm.a] + mm.along_b * c0[mm.b]));
        }
        if (diag[i] > 0.0) diag[i] = 0.0;
    }
}

PositiveBoundaryTerms positive_boundary_terms(const ParticleSet& particles, const PositiveLaplacian& stencils,
                                              const std::vector<char>& skip, const Eigen::VectorXd& c0,
                                              const Eigen::VectorXd& c1) {
    const int n = particles.size();
    PositiveBoundaryTerms t{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
    std::vector<int> rows, begin(static_cast<size_t>(n) + 1);
    for (int i = 0; i <= n; ++i) begin[static_cast<size_t>(i)] = particles.patch_begin(i);
    for (int i = 0; i < n; ++i)
        if (!skip[static_cast<size_t>(i)] && particles.patch_count(i) > 0) rows.push_back(i);
    fold_face_conditions(rows, begin, stencils.beta, stencils.mixed, c0, c1, t.diagonal, t.rhs);
    return t;
}

SparseRowMatrix assemble_positive_operator(const SparseRowMatrix& weights, const Eigen::VectorXd& extra_diagonal,
                                           const Eigen::VectorXd& row_scale, const std::vector<char>& skip, int threads) {
    const int n = static_cast<int>(weights.rows());
    if (weights.cols() != n || extra_diagonal.size() != n || row_scale.size() != n || static_cast<int>(skip.size()) != n ||
        !weights.isCompressed()) {
        throw std::invalid_argument("assemble_positive_operator: weights must be a compressed N x N matrix with N "
                                    "diagonal terms, row scales and skip flags");
    }
    const int nt = resolve_thread_count(threads);
    const int* w_outer = weights.outerIndexPtr();
    const int* w_inner = weights.innerIndexPtr();
    const double* w_val = weights.valuePtr();
    SparseRowMatrix a(n, n);
    int* outer = a.outerIndexPtr();
    outer[0] = 0;
    // Counts: the stencil's neighbours plus the diagonal; rows of skipped particles stay empty.
    for (int i = 0; i < n; ++i) outer[i + 1] = outer[i] + (skip[static_cast<size_t>(i)] ? 0 : w_outer[i + 1] - w_outer[i] + 1);
    a.resizeNonZeros(outer[n]);
    int* inner = a.innerIndexPtr();
    double* val = a.valuePtr();
#pragma omp parallel for schedule(static) num_threads(nt)
    for (int i = 0; i < n; ++i) {
        if (skip[static_cast<size_t>(i)]) continue;
        const double scale = row_scale[i];
        // The row sum in column order, as a sparse product with a vector of ones would take it.
        double sum = 0.0;
        for (int k = w_outer[i]; k < w_outer[i + 1]; ++k) sum += w_val[k];
        int at = outer[i], diag = -1;
        for (int k = w_outer[i]; k < w_outer[i + 1]; ++k) {
            // Neighbour columns are sorted and exclude i: the diagonal goes in its sorted place.
            if (diag < 0 && w_inner[k] > i) diag = at++;
            inner[at] = w_inner[k];
            val[at] = scale * w_val[k];
            ++at;
        }
        if (diag < 0) diag = at;
        inner[diag] = i;
        val[diag] = scale * (-sum + extra_diagonal[i]);
    }
    return a;
}

}  // namespace sphheat
