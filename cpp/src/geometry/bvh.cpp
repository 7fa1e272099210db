#include "sphheat/geometry/bvh.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "sphheat/geometry/surface_fill.hpp"

namespace sphheat {

TriangleBvh::TriangleBvh(const SurfaceMesh& mesh, std::vector<int> triangles) : mesh_(mesh), order_(std::move(triangles)) {
    if (order_.empty()) {
        order_.resize(static_cast<size_t>(mesh.n_triangles()));
        std::iota(order_.begin(), order_.end(), 0);
    }
    const int nt = mesh.n_triangles();
    tlo_.resize(static_cast<size_t>(nt));
    thi_.resize(static_cast<size_t>(nt));
    centre_.resize(static_cast<size_t>(nt));
    for (int t : order_) {
        Eigen::Vector3d lo = corner(t, 0), hi = lo;
        for (int k = 1; k < 3; ++k) lo = lo.cwiseMin(corner(t, k)), hi = hi.cwiseMax(corner(t, k));
        tlo_[static_cast<size_t>(t)] = lo;
        thi_[static_cast<size_t>(t)] = hi;
        centre_[static_cast<size_t>(t)] = 0.5 * (lo + hi);
    }
    nodes_.reserve(2 * order_.size() / 4 + 2);
    if (!order_.empty()) build(0, static_cast<int>(order_.size()));
}

Eigen::Vector3d TriangleBvh::corner(int t, int k) const { return mesh_.vertices.row(mesh_.triangles(t, k)).transpose(); }

int TriangleBvh::build(int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Eigen::Vector3d lo = tlo_[static_cast<size_t>(order_[static_cast<size_t>(begin)])], hi = thi_[static_cast<size_t>(order_[static_cast<size_t>(begin)])];
    for (int q = begin + 1; q < end; ++q) {
        lo = lo.cwiseMin(tlo_[static_cast<size_t>(order_[static_cast<size_t>(q)])]);
        hi = hi.cwiseMax(thi_[static_cast<size_t>(order_[static_cast<size_t>(q)])]);
    }
    nodes_[static_cast<size_t>(id)].lo = lo;
    nodes_[static_cast<size_t>(id)].hi = hi;
    if (end - begin <= 4) {
        nodes_[static_cast<size_t>(id)].begin = begin;
        nodes_[static_cast<size_t>(id)].end = end;
        return id;
    }
    int axis = 0;
    const Eigen::Vector3d ext = hi - lo;
    if (ext[1] > ext[axis]) axis = 1;
    if (ext[2] > ext[axis]) axis = 2;
    const int mid = (begin + end) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
        const double ca = centre_[static_cast<size_t>(a)][axis], cb = centre_[static_cast<size_t>(b)][axis];
        return ca < cb || (ca == cb && a < b);
    });
    const int l = build(begin, mid);
    const int r = build(mid, end);
    nodes_[static_cast<size_t>(id)].left = l;
    nodes_[static_cast<size_t>(id)].right = r;
    return id;
}

namespace {

bool boxes_overlap(const Eigen::Vector3d& alo, const Eigen::Vector3d& ahi, const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi,
                   double pad) {
    for (int a = 0; a < 3; ++a)
        if (alo[a] > bhi[a] + pad || blo[a] > ahi[a] + pad) return false;
    return true;
}

double box_distance2(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p) {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double d = std::max({lo[a] - p[a], 0.0, p[a] - hi[a]});
        d2 += d * d;
    }
    return d2;
}

// Exact arithmetic on expansions (sums of non-overlapping doubles, Shewchuk 1997), for the
// orientation signs: a floating-point determinant within its error bound of zero is evaluated
// exactly, so a nearly collinear or coplanar configuration (coordinates written with 4 decimals)
// gets its true sign. Needs IEEE double rounding (no FMA contraction: -ffp-contract=off).
void two_sum(double a, double b, double& x, double& y) {
    x = a + b;
    const double bv = x - a, av = x - bv;
    y = (a - av) + (b - bv);
}
void split(double a, double& hi, double& lo) {
    const double c = 134217729.0 * a;  // 2^27 + 1
    hi = c - (c - a);
    lo = a - hi;
}
void two_product(double a, double b, double& x, double& y) {
    x = a * b;
    double ah, al, bh, bl;
    split(a, ah, al);
    split(b, bh, bl);
    y = al * bl - (((x - ah * bh) - al * bh) - ah * bl);
}
// e += b exactly (Grow-Expansion with zero elimination): e stays non-overlapping, in increasing
// magnitude, so its sign is that of its last component.
void grow(std::vector<double>& e, double b) {
    double q = b;
    size_t k = 0;
    for (size_t i = 0; i < e.size(); ++i) {
        double h;
        two_sum(q, e[i], q, h);
        if (h != 0.0) e[k++] = h;
    }
    e.resize(k);
    if (q != 0.0) e.push_back(q);
}
// e += sign * a * b * c exactly.
void grow_product(std::vector<double>& e, double sign, double a, double b, double c) {
    double x, y, p, q;
    two_product(sign * a, b, x, y);
    two_product(x, c, p, q);
    grow(e, q);
    grow(e, p);
    two_product(y, c, p, q);
    grow(e, q);
    grow(e, p);
}
int expansion_sign(const std::vector<double>& e) { return e.empty() ? 0 : (e.back() > 0) - (e.back() < 0); }

constexpr double kEps = 1.1102230246251565e-16;  // 2^-53
constexpr double kOrient3dBound = (7.0 + 56.0 * kEps) * kEps;
constexpr double kOrient2dBound = (3.0 + 16.0 * kEps) * kEps;

// Sign of det(b - a, c - a, d - a): which side of plane abc point d lies on (exact).
int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    // Shewchuk's orient3d filter on det(a - d, b - d, c - d) = -det(b - a, c - a, d - a).
    const double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    const double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    const double adz = a[2] - d[2], bdz = b[2] - d[2], cdz = c[2] - d[2];
    const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy, cdxady = cdx * ady, adxcdy = adx * cdy, adxbdy = adx * bdy, bdxady = bdx * ady;
    const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * std::abs(adz) + (std::abs(cdxady) + std::abs(adxcdy)) * std::abs(bdz) +
                             (std::abs(adxbdy) + std::abs(bdxady)) * std::abs(cdz);
    if (det > kOrient3dBound * permanent) return -1;
    if (-det > kOrient3dBound * permanent) return 1;
    // Exact: det(u, v, w) with u = b - a, v = c - a, w = d - a, each difference a two-term expansion.
    double u[3][2], v[3][2], w[3][2];
    for (int k = 0; k < 3; ++k) {
        two_sum(b[k], -a[k], u[k][0], u[k][1]);
        two_sum(c[k], -a[k], v[k][0], v[k][1]);
        two_sum(d[k], -a[k], w[k][0], w[k][1]);
    }
    static const int perm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    std::vector<double> e;
    e.reserve(64);
    for (int s = 0; s < 6; ++s)
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 2; ++k)
                    grow_product(e, s < 3 ? 1.0 : -1.0, u[perm[s][0]][i], v[perm[s][1]][j], w[perm[s][2]][k]);
    return expansion_sign(e);
}

// Sign of (b - a) x (c - a) (exact).
int orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const double left = (a[0] - c[0]) * (b[1] - c[1]), right = (a[1] - c[1]) * (b[0] - c[0]);
    const double det = left - right;
    const double bound = kOrient2dBound * (std::abs(left) + std::abs(right));
    if (det > bound) return 1;
    if (-det > bound) return -1;
    // Exact: (b - a) x (c - a).
    double u[2][2], v[2][2];
    for (int k = 0; k < 2; ++k) {
        two_sum(b[k], -a[k], u[k][0], u[k][1]);
        two_sum(c[k], -a[k], v[k][0], v[k][1]);
    }
    std::vector<double> e;
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
            double x, y;
            two_product(u[0][i], v[1][j], x, y);
            grow(e, y);
            grow(e, x);
            two_product(-u[1][i], v[0][j], x, y);
            grow(e, y);
            grow(e, x);
        }
    return expansion_sign(e);
}

bool segment_hits_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c) {
    const int sp = orient3d(a, b, c, p), sq = orient3d(a, b, c, q);
    if (sp == sq) return false;  // both on one side, or both in the plane (the other sides' tests' case)
    const int s0 = orient3d(p, q, a, b), s1 = orient3d(p, q, b, c), s2 = orient3d(p, q, c, a);
    return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

// r on the closed segment pq, given that the three are collinear.
bool on_segment_2d(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return std::min(p[0], q[0]) <= r[0] && r[0] <= std::max(p[0], q[0]) && std::min(p[1], q[1]) <= r[1] && r[1] <= std::max(p[1], q[1]);
}

// The closed segments pq and ab share a point.
bool segments_meet_2d(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const int d1 = orient2d(p, q, a), d2 = orient2d(p, q, b), d3 = orient2d(a, b, p), d4 = orient2d(a, b, q);
    if (d1 * d2 < 0 && d3 * d4 < 0) return true;
    return (d1 == 0 && on_segment_2d(p, q, a)) || (d2 == 0 && on_segment_2d(p, q, b)) || (d3 == 0 && on_segment_2d(a, b, p)) ||
           (d4 == 0 && on_segment_2d(a, b, q));
}

// p in the closed triangle abc (of non-zero area).
bool point_in_triangle_2d(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const int w0 = orient2d(a, b, p), w1 = orient2d(b, c, p), w2 = orient2d(c, a, p);
    return (w0 >= 0 && w1 >= 0 && w2 >= 0) || (w0 <= 0 && w1 <= 0 && w2 <= 0);
}

}  // namespace

bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& a2, const Eigen::Vector3d& b0,
                         const Eigen::Vector3d& b1, const Eigen::Vector3d& b2) {
    const int s0 = orient3d(a0, a1, a2, b0), s1 = orient3d(a0, a1, a2, b1), s2 = orient3d(a0, a1, a2, b2);
    if ((s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0)) return false;
    const int t0 = orient3d(b0, b1, b2, a0), t1 = orient3d(b0, b1, b2, a1), t2 = orient3d(b0, b1, b2, a2);
    if ((t0 > 0 && t1 > 0 && t2 > 0) || (t0 < 0 && t1 < 0 && t2 < 0)) return false;
    if (s0 == 0 && s1 == 0 && s2 == 0) {
        // Exactly coplanar: project on the plane's dominant axes (exact: coordinates are only
        // selected), then closed side-side contacts and containment, all with exact signs.
        const Eigen::Vector3d n = (a1 - a0).cross(a2 - a0);
        int drop = 0;
        if (std::abs(n[1]) > std::abs(n[drop])) drop = 1;
        if (std::abs(n[2]) > std::abs(n[drop])) drop = 2;
        const int u = (drop + 1) % 3, v = (drop + 2) % 3;
        const Eigen::Vector2d A[3] = {{a0[u], a0[v]}, {a1[u], a1[v]}, {a2[u], a2[v]}};
        const Eigen::Vector2d B[3] = {{b0[u], b0[v]}, {b1[u], b1[v]}, {b2[u], b2[v]}};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                if (segments_meet_2d(A[i], A[(i + 1) % 3], B[j], B[(j + 1) % 3])) return true;
        return point_in_triangle_2d(A[0], B[0], B[1], B[2]) || point_in_triangle_2d(B[0], A[0], A[1], A[2]);
    }
    // Not coplanar: the intersection is a segment whose ends lie on sides of the triangles.
    const Eigen::Vector3d* A[3] = {&a0, &a1, &a2};
    const Eigen::Vector3d* B[3] = {&b0, &b1, &b2};
    for (int i = 0; i < 3; ++i) {
        if (segment_hits_triangle(*A[i], *A[(i + 1) % 3], b0, b1, b2)) return true;
        if (segment_hits_triangle(*B[i], *B[(i + 1) % 3], a0, a1, a2)) return true;
    }
    return false;
}

void TriangleBvh::overlapping_pairs(double pad, const std::function<void(int, int)>& visit) const {
    if (nodes_.empty()) return;
    std::vector<std::pair<int, int>> stack{{0, 0}};
    while (!stack.empty()) {
        const auto [x, y] = stack.back();
        stack.pop_back();
        const Node& a = nodes_[static_cast<size_t>(x)];
        const Node& b = nodes_[static_cast<size_t>(y)];
        if (x != y && !boxes_overlap(a.lo, a.hi, b.lo, b.hi, pad)) continue;
        const bool leaf_a = a.left < 0, leaf_b = b.left < 0;
        if (leaf_a && leaf_b) {
            for (int i = a.begin; i < a.end; ++i)
                for (int j = (x == y ? i + 1 : b.begin); j < b.end; ++j) {
                    const int s = order_[static_cast<size_t>(i)], t = order_[static_cast<size_t>(j)];
                    if (!boxes_overlap(tlo_[static_cast<size_t>(s)], thi_[static_cast<size_t>(s)], tlo_[static_cast<size_t>(t)],
                                       thi_[static_cast<size_t>(t)], pad))
                        continue;
                    visit(std::min(s, t), std::max(s, t));
                }
        } else if (x == y) {
            stack.push_back({a.left, a.left});
            stack.push_back({a.right, a.right});
            stack.push_back({a.left, a.right});
        } else if (leaf_b || (!leaf_a && (a.hi - a.lo).squaredNorm() >= (b.hi - b.lo).squaredNorm())) {
            stack.push_back({a.left, y});
            stack.push_back({a.right, y});
        } else {
            stack.push_back({x, b.left});
            stack.push_back({x, b.right});
        }
    }
}

int TriangleBvh::ray_crossings(const Eigen::Vector3d& p, const Eigen::Vector3d& d) const {
    if (nodes_.empty()) return 0;
    int count = 0;
    std::vector<int> stack{0};
    const Eigen::Vector3d inv(1.0 / d[0], 1.0 / d[1], 1.0 / d[2]);
    while (!stack.empty()) {
        const Node& n = nodes_[static_cast<size_t>(stack.back())];
        stack.pop_back();
        // Slab test.
        double t0 = 0.0, t1 = 1e300;
        bool hit = true;
        for (int a = 0; a < 3 && hit; ++a) {
            double lo = (n.lo[a] - p[a]) * inv[a], hi = (n.hi[a] - p[a]) * inv[a];
            if (lo > hi) std::swap(lo, hi);
            t0 = std::max(t0, lo);
            t1 = std::min(t1, hi);
            hit = t0 <= t1;
        }
        if (!hit) continue;
        if (n.left >= 0) {
            stack.push_back(n.left);
            stack.push_back(n.right);
            continue;
        }
        for (int q = n.begin; q < n.end; ++q) {
            const int t = order_[static_cast<size_t>(q)];
            // Moller-Trumbore.
            const Eigen::Vector3d a = corner(t, 0), e1 = corner(t, 1) - a, e2 = corner(t, 2) - a;
            const Eigen::Vector3d h = d.cross(e2);
            const double det = e1.dot(h);
            if (det == 0.0) continue;
            const double f = 1.0 / det;
            const Eigen::Vector3d s = p - a;
            const double u = f * s.dot(h);
            if (u < 0.0 || u > 1.0) continue;
            const Eigen::Vector3d qv = s.cross(e1);
            const double v = f * d.dot(qv);
            if (v < 0.0 || u + v > 1.0) continue;
            if (f * e2.dot(qv) > 0.0) ++count;
        }
    }
    return count;
}

bool TriangleBvh::any_within(const Eigen::Vector3d& p, double r) const {
    if (nodes_.empty()) return false;
    const double r2 = r * r;
    std::vector<int> stack{0};
    while (!stack.empty()) {
        const Node& n = nodes_[static_cast<size_t>(stack.back())];
        stack.pop_back();
        if (box_distance2(n.lo, n.hi, p) >= r2) continue;
        if (n.left >= 0) {
            stack.push_back(n.left);
            stack.push_back(n.right);
            continue;
        }
        for (int q = n.begin; q < n.end; ++q) {
            const int t = order_[static_cast<size_t>(q)];
            if (point_triangle_distance(p, corner(t, 0), corner(t, 1), corner(t, 2)) < r) return true;
        }
    }
    return false;
}

double TriangleBvh::distance(const Eigen::Vector3d& p) const {
    double best = 1e300;
    if (nodes_.empty()) return best;
    std::vector<int> stack{0};
    while (!stack.empty()) {
        const Node& n = nodes_[static_cast<size_t>(stack.back())];
        stack.pop_back();
        if (box_distance2(n.lo, n.hi, p) >= best * best) continue;
        if (n.left >= 0) {
            stack.push_back(n.left);
            stack.push_back(n.right);
            continue;
        }
        for (int q = n.begin; q < n.end; ++q) {
            const int t = order_[static_cast<size_t>(q)];
            best = std::min(best, point_triangle_distance(p, corner(t, 0), corner(t, 1), corner(t, 2)));
        }
    }
    return best;
}

}  // namespace sphheat
