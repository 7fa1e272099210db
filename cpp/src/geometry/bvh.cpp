#include "sphheat/geometry/bvh.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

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

// Sign of the determinant of (b - a, c - a, d - a): which side of plane abc point d lies on.
int orient(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    const double v = (b - a).cross(c - a).dot(d - a);
    return (v > 0) - (v < 0);
}

bool segment_hits_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c) {
    const int sp = orient(a, b, c, p), sq = orient(a, b, c, q);
    if (sp == sq) return false;  // both on one side, or both in the plane (the coplanar test's case)
    const int s0 = orient(p, q, a, b), s1 = orient(p, q, b, c), s2 = orient(p, q, c, a);
    return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool segments_cross_2d(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double d1 = cross2(q - p, a - p), d2 = cross2(q - p, b - p), d3 = cross2(b - a, p - a), d4 = cross2(b - a, q - a);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
    return false;
}

bool point_in_triangle_2d(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const double w0 = cross2(b - a, p - a), w1 = cross2(c - b, p - b), w2 = cross2(a - c, p - c);
    return (w0 >= 0 && w1 >= 0 && w2 >= 0) || (w0 <= 0 && w1 <= 0 && w2 <= 0);
}

}  // namespace

bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& a2, const Eigen::Vector3d& b0,
                         const Eigen::Vector3d& b1, const Eigen::Vector3d& b2) {
    const int s0 = orient(a0, a1, a2, b0), s1 = orient(a0, a1, a2, b1), s2 = orient(a0, a1, a2, b2);
    if ((s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0)) return false;
    const int t0 = orient(b0, b1, b2, a0), t1 = orient(b0, b1, b2, a1), t2 = orient(b0, b1, b2, a2);
    if ((t0 > 0 && t1 > 0 && t2 > 0) || (t0 < 0 && t1 < 0 && t2 < 0)) return false;
    if (s0 == 0 && s1 == 0 && s2 == 0) {
        // Coplanar: project on the plane's dominant axes.
        const Eigen::Vector3d n = (a1 - a0).cross(a2 - a0);
        int drop = 0;
        if (std::abs(n[1]) > std::abs(n[drop])) drop = 1;
        if (std::abs(n[2]) > std::abs(n[drop])) drop = 2;
        const int u = (drop + 1) % 3, v = (drop + 2) % 3;
        const Eigen::Vector2d A[3] = {{a0[u], a0[v]}, {a1[u], a1[v]}, {a2[u], a2[v]}};
        const Eigen::Vector2d B[3] = {{b0[u], b0[v]}, {b1[u], b1[v]}, {b2[u], b2[v]}};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                if (segments_cross_2d(A[i], A[(i + 1) % 3], B[j], B[(j + 1) % 3])) return true;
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
