#include "sphheat/geometry/surface_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace sphheat {

namespace {

constexpr double pi = 3.14159265358979323846;

// Dense bucket grid of accepted particles for the spacing test (cell >= the test radius).
class AcceptGrid {
public:
    AcceptGrid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell) : lo_(lo) {
        cell_ = cell;
        // Cap the cell count (coarser cells stay correct, only slower).
        for (;;) {
            for (int a = 0; a < 3; ++a) n_[a] = static_cast<long>(std::floor((hi[a] - lo[a]) / cell_)) + 1;
            if (static_cast<double>(n_[0]) * n_[1] * n_[2] <= 3e7) break;
            cell_ *= 1.5;
        }
        head_.assign(static_cast<size_t>(n_[0] * n_[1] * n_[2]), -1);
    }
    void add(const Eigen::Vector3d& p, const Eigen::Vector3d& n, bool free_normal) {
        const long c = cell_of(p);
        pos_.push_back(p);
        nrm_.push_back(n);
        free_.push_back(free_normal);
        next_.push_back(head_[static_cast<size_t>(c)]);
        head_[static_cast<size_t>(c)] = static_cast<int>(pos_.size()) - 1;
    }
    // True when no particle lies closer than r, ignoring face particles on a facing wall.
    bool clear(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double r) const {
        long c[3];
        for (int a = 0; a < 3; ++a) c[a] = index(p, a);
        const double r2 = r * r;
        for (long i = std::max(0L, c[0] - 1); i <= std::min(n_[0] - 1, c[0] + 1); ++i)
            for (long j = std::max(0L, c[1] - 1); j <= std::min(n_[1] - 1, c[1] + 1); ++j)
                for (long k = std::max(0L, c[2] - 1); k <= std::min(n_[2] - 1, c[2] + 1); ++k)
                    for (int q = head_[static_cast<size_t>((i * n_[1] + j) * n_[2] + k)]; q >= 0; q = next_[static_cast<size_t>(q)]) {
                        if ((pos_[static_cast<size_t>(q)] - p).squaredNorm() >= r2) continue;
                        // -0.5: normals more than 120 degrees apart belong to opposite walls.
                        if (!free_[static_cast<size_t>(q)] && nrm_[static_cast<size_t>(q)].dot(n) < -0.5) continue;
                        return false;
                    }
        return true;
    }

private:
    long index(const Eigen::Vector3d& p, int a) const {
        return std::clamp(static_cast<long>(std::floor((p[a] - lo_[a]) / cell_)), 0L, n_[a] - 1);
    }
    long cell_of(const Eigen::Vector3d& p) const { return (index(p, 0) * n_[1] + index(p, 1)) * n_[2] + index(p, 2); }
    Eigen::Vector3d lo_;
    double cell_;
    long n_[3];
    std::vector<int> head_, next_;
    std::vector<Eigen::Vector3d> pos_, nrm_;
    std::vector<char> free_;
};

// Interior dihedral angle (radians) at mesh edge k: pi for a flat edge, < pi convex, > pi concave.
double interior_dihedral(const SurfaceMesh& mesh, const MeshEdges& edges, const SurfacePatches& sp, int k) {
    const auto [f0, f1] = edges.face[static_cast<size_t>(k)];
    const Eigen::Vector3d n0 = sp.face_normal.row(f0).transpose(), n1 = sp.face_normal.row(f1).transpose();
    const double theta = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0));
    const auto [a, b] = edges.vertex[static_cast<size_t>(k)];
    int c = -1;
    for (int s = 0; s < 3; ++s) {
        const int v = mesh.triangles(f1, s);
        if (v != a && v != b) c = v;
    }
    const Eigen::Vector3d pa = mesh.vertices.row(a).transpose(), pc = mesh.vertices.row(c).transpose();
    return n0.dot(pc - pa) <= 0.0 ? pi - theta : pi + theta;
}

}  // namespace

SurfaceSamples sample_surface(const SurfaceMesh& mesh, const MeshEdges& edges, const SurfacePatches& sp, double dx) {
    const int nv = static_cast<int>(mesh.vertices.rows()), nt = mesh.n_triangles();
    const int ne = static_cast<int>(edges.vertex.size());
    auto vtx = [&](int v) -> Eigen::Vector3d { return mesh.vertices.row(v).transpose(); };
    SurfaceSamples out;
    out.begin.push_back(0);
    const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose(), hi = mesh.vertices.colwise().maxCoeff().transpose();
    const double r_flat = 0.7 * dx, r_curved = 0.8 * dx;
    AcceptGrid grid(lo, hi, r_curved);
    auto push = [&](const Eigen::Vector3d& p, double fraction, const std::vector<std::pair<int, Eigen::Vector3d>>& members) {
        out.position.push_back(p);
        out.inside_fraction.push_back(fraction);
        for (const auto& [patch, n] : members) {
            out.patch.push_back(patch);
            out.normal.push_back(n);
        }
        out.begin.push_back(static_cast<int>(out.patch.size()));
    };

    // Incident edges and faces per vertex.
    std::vector<std::vector<int>> vertex_edges(static_cast<size_t>(nv)), boundary_edges(static_cast<size_t>(nv));
    for (int k = 0; k < ne; ++k)
        for (int v : edges.vertex[static_cast<size_t>(k)]) {
            vertex_edges[static_cast<size_t>(v)].push_back(k);
            if (sp.edge_boundary[static_cast<size_t>(k)]) boundary_edges[static_cast<size_t>(v)].push_back(k);
        }
    std::vector<double> dihedral(static_cast<size_t>(ne));
    for (int k = 0; k < ne; ++k) dihedral[static_cast<size_t>(k)] = interior_dihedral(mesh, edges, sp, k);

    // 1. Corners: solid angle of the polyhedral cone = sum of interior dihedrals - (k - 2) pi.
    for (int v = 0; v < nv; ++v) {
        if (!sp.vertex_corner[static_cast<size_t>(v)]) continue;
        double omega = 0.0;
        const auto& ve = vertex_edges[static_cast<size_t>(v)];
        for (int k : ve) omega += dihedral[static_cast<size_t>(k)];
        omega -= (static_cast<double>(ve.size()) - 2.0) * pi;
        std::vector<std::pair<int, Eigen::Vector3d>> members;
        for (int q = sp.normal_begin[static_cast<size_t>(v)]; q < sp.normal_begin[static_cast<size_t>(v) + 1]; ++q)
            members.emplace_back(sp.normal_patch[static_cast<size_t>(q)], sp.normal.row(q).transpose());
        push(vtx(v), std::clamp(omega / (4.0 * pi), 0.01, 0.99), members);
        grid.add(vtx(v), Eigen::Vector3d::Zero(), true);
        ++out.n_corner;
    }

    // 2. Chains of patch-boundary edges, from corner to corner, then closed loops.
    std::vector<char> used(static_cast<size_t>(ne), 0);
    auto walk = [&](int start, int first_edge) {
        std::vector<int> vs{start}, es;
        int v = start, k = first_edge;
        for (;;) {
            used[static_cast<size_t>(k)] = 1;
            es.push_back(k);
            const auto [a, b] = edges.vertex[static_cast<size_t>(k)];
            v = a == v ? b : a;
            vs.push_back(v);
            if (v == start || sp.vertex_corner[static_cast<size_t>(v)]) break;
            int next = -1;
            for (int q : boundary_edges[static_cast<size_t>(v)])
                if (!used[static_cast<size_t>(q)]) next = q;
            if (next < 0) break;
            k = next;
        }
        const bool closed = vs.back() == start && !sp.vertex_corner[static_cast<size_t>(start)];
        std::vector<double> s{0.0};
        for (size_t q = 0; q + 1 < vs.size(); ++q) s.push_back(s.back() + (vtx(vs[q + 1]) - vtx(vs[q])).norm());
        const double length = s.back();
        const int steps = std::max(closed ? 3 : 1, static_cast<int>(std::lround(length / dx)));
        size_t seg = 0;
        for (int q = closed ? 0 : 1; q < steps; ++q) {
            const double target = length * q / steps;
            while (seg + 2 < s.size() && s[seg + 1] < target) ++seg;
            const double w = s[seg + 1] > s[seg] ? std::clamp((target - s[seg]) / (s[seg + 1] - s[seg]), 0.0, 1.0) : 0.0;
            const int va = vs[seg], vb = vs[seg + 1], k = es[seg];
            const Eigen::Vector3d p = (1.0 - w) * vtx(va) + w * vtx(vb);
            std::vector<std::pair<int, Eigen::Vector3d>> members;
            // The normal of the triangle the edge bounds, not an interpolated one: an edge particle
            // lies on the triangles' planes, and with their normals every neighbour on a convex
            // part lies on the inner side of both faces, as the positive scheme's edge stencils
            // need (a smooth normal on a faceted rim puts neighbours on the same facet outside).
            for (int f : edges.face[static_cast<size_t>(k)])
                members.emplace_back(sp.face_patch[static_cast<size_t>(f)], sp.face_normal.row(f).transpose());
            if (members[0].first > members[1].first) std::swap(members[0], members[1]);
            push(p, dihedral[static_cast<size_t>(k)] / (2.0 * pi), members);
            grid.add(p, Eigen::Vector3d::Zero(), true);
            ++out.n_edge;
        }
    };
    for (int v = 0; v < nv; ++v) {
        if (!sp.vertex_corner[static_cast<size_t>(v)]) continue;
        for (int k : boundary_edges[static_cast<size_t>(v)])
            if (!used[static_cast<size_t>(k)]) walk(v, k);
    }
    for (int k = 0; k < ne; ++k)
        if (sp.edge_boundary[static_cast<size_t>(k)] && !used[static_cast<size_t>(k)]) walk(edges.vertex[static_cast<size_t>(k)][0], k);

    // 3. Faces, patch by patch.
    const int np = static_cast<int>(sp.names.size());
    std::vector<std::vector<int>> patch_faces(static_cast<size_t>(np));
    for (int t = 0; t < nt; ++t) patch_faces[static_cast<size_t>(sp.face_patch[static_cast<size_t>(t)])].push_back(t);
    struct Candidate {
        Eigen::Vector3d p, n;
    };
    for (int p = 0; p < np; ++p) {
        const auto& faces = patch_faces[static_cast<size_t>(p)];
        std::vector<Candidate> cand;
        double radius;
        if (sp.patch_planar[static_cast<size_t>(p)]) {
            radius = r_flat;
            const Eigen::Vector3d n = sp.face_normal.row(faces[0]).transpose();
            // Origin: a corner of the patch, axis along a patch-boundary edge there, so that a
            // face of a box gets the box lattice; else the first triangle's first corner and side.
            int origin = -1;
            Eigen::Vector3d u = Eigen::Vector3d::Zero();
            for (int t : faces) {
                for (int s = 0; s < 3 && origin < 0; ++s) {
                    const int v = mesh.triangles(t, s);
                    if (!sp.vertex_corner[static_cast<size_t>(v)]) continue;
                    for (int k : boundary_edges[static_cast<size_t>(v)]) {
                        const auto [f0, f1] = edges.face[static_cast<size_t>(k)];
                        if (sp.face_patch[static_cast<size_t>(f0)] != p && sp.face_patch[static_cast<size_t>(f1)] != p) continue;
                        const auto [a, b] = edges.vertex[static_cast<size_t>(k)];
                        origin = v;
                        u = (vtx(a == v ? b : a) - vtx(v)).normalized();
                        break;
                    }
                }
                if (origin >= 0) break;
            }
            if (origin < 0) {
                origin = mesh.triangles(faces[0], 0);
                u = (vtx(mesh.triangles(faces[0], 1)) - vtx(origin)).normalized();
            }
            u = (u - u.dot(n) * n).normalized();
            const Eigen::Vector3d w = n.cross(u), o = vtx(origin);
            for (int t : faces) {
                Eigen::Vector2d q[3];
                for (int s = 0; s < 3; ++s) {
                    const Eigen::Vector3d d = vtx(mesh.triangles(t, s)) - o;
                    q[s] = Eigen::Vector2d(d.dot(u), d.dot(w)) / dx;
                }
                const double area2 = (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x();
                const long i0 = static_cast<long>(std::ceil(std::min({q[0].x(), q[1].x(), q[2].x()}) - 1e-9));
                const long i1 = static_cast<long>(std::floor(std::max({q[0].x(), q[1].x(), q[2].x()}) + 1e-9));
                const long j0 = static_cast<long>(std::ceil(std::min({q[0].y(), q[1].y(), q[2].y()}) - 1e-9));
                const long j1 = static_cast<long>(std::floor(std::max({q[0].y(), q[1].y(), q[2].y()}) + 1e-9));
                for (long i = i0; i <= i1; ++i)
                    for (long j = j0; j <= j1; ++j) {
                        const Eigen::Vector2d x(static_cast<double>(i), static_cast<double>(j));
                        bool inside = true;
                        for (int s = 0; s < 3 && inside; ++s) {
                            const Eigen::Vector2d e = q[(s + 1) % 3] - q[s], r = x - q[s];
                            // 1e-9 (in units of dx): lattice points on a triangle side count; the
                            // duplicate from the neighbouring triangle fails the spacing test.
                            inside = (e.x() * r.y() - e.y() * r.x()) * (area2 > 0.0 ? 1.0 : -1.0) >= -1e-9 * e.norm();
                        }
                        if (inside) cand.push_back({o + (i * dx) * u + (j * dx) * w, n});
                    }
            }
        } else {
            radius = r_curved;
            std::mt19937_64 rng(0x5eed0000ULL + static_cast<unsigned long long>(p));
            std::uniform_real_distribution<double> uni(0.0, 1.0);
            for (int t : faces) {
                const int ia = mesh.triangles(t, 0), ib = mesh.triangles(t, 1), ic = mesh.triangles(t, 2);
                const Eigen::Vector3d a = vtx(ia), b = vtx(ib), c = vtx(ic);
                const Eigen::Vector3d na = sp.vertex_normal(ia, p), nb = sp.vertex_normal(ib, p), nc = sp.vertex_normal(ic, p);
                // 12 candidates per dx^2: dense enough for the sequential acceptance to come
                // close to its jamming limit.
                const long count = static_cast<long>(std::ceil(12.0 * sp.face_area[t] / (dx * dx)));
                for (long q = 0; q < count; ++q) {
                    double r1 = uni(rng), r2 = uni(rng);
                    if (r1 + r2 > 1.0) r1 = 1.0 - r1, r2 = 1.0 - r2;
                    const double r0 = 1.0 - r1 - r2;
                    cand.push_back({r0 * a + r1 * b + r2 * c, (r0 * na + r1 * nb + r2 * nc).normalized()});
                }
            }
            std::shuffle(cand.begin(), cand.end(), rng);
        }
        for (const Candidate& c : cand) {
            if (!grid.clear(c.p, c.n, radius)) continue;
            grid.add(c.p, c.n, false);
            push(c.p, 0.5, {{p, c.n}});
            ++out.n_face;
        }
    }
    return out;
}

}  // namespace sphheat
