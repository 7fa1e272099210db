#include "sphheat/geometry/mesh_features.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "sphheat/geometry/bvh.hpp"
#include "sphheat/geometry/particles.hpp"

namespace sphheat {

namespace {

constexpr double pi = 3.14159265358979323846;

Eigen::Vector3d vtx(const SurfaceMesh& m, int v) { return m.vertices.row(v).transpose(); }

std::string triangle_at(const SurfaceMesh& m, int t) {
    const int f = m.source_face.empty() ? t : m.source_face[static_cast<size_t>(t)];
    const Eigen::Vector3d c = (vtx(m, m.triangles(t, 0)) + vtx(m, m.triangles(t, 1)) + vtx(m, m.triangles(t, 2))) / 3.0;
    return "triangle " + std::to_string(f) + " (centroid " + format_point(c) + ")";
}

struct BadEdge {
    int a, b;
    std::vector<int> tris;
};

std::string bad_edges(const SurfaceMesh& m, size_t count, const char* what, const std::vector<BadEdge>& examples, const char* advice) {
    std::ostringstream s;
    s << m.source << ": " << count << (count == 1 ? " edge is " : " edges are ") << what << ": ";
    for (size_t q = 0; q < examples.size(); ++q) {
        const BadEdge& e = examples[q];
        s << (q ? "; " : "") << "the edge from " << format_point(vtx(m, e.a)) << " to " << format_point(vtx(m, e.b)) << " (midpoint "
          << format_point(0.5 * (vtx(m, e.a) + vtx(m, e.b))) << ") of ";
        for (size_t k = 0; k < e.tris.size(); ++k) {
            const int f = m.source_face.empty() ? e.tris[k] : m.source_face[static_cast<size_t>(e.tris[k])];
            s << (k ? (k + 1 == e.tris.size() ? " and " : ", ") : (e.tris.size() == 1 ? "triangle " : "triangles ")) << f;
        }
    }
    if (count > examples.size()) s << "; ...";
    s << " (triangles numbered from 0 in the file's order); " << advice;
    return s.str();
}

int find_root(std::vector<int>& up, int x) {
    while (up[static_cast<size_t>(x)] != x) x = up[static_cast<size_t>(x)] = up[static_cast<size_t>(up[static_cast<size_t>(x)])];
    return x;
}
void unite(std::vector<int>& up, int x, int y) {
    x = find_root(up, x), y = find_root(up, y);
    if (x != y) up[static_cast<size_t>(std::max(x, y))] = std::min(x, y);
}

// A ray direction with no zero component and no simple ratio, so that rays from vertices of
// lattice-aligned parts miss edges.
const Eigen::Vector3d kRay = Eigen::Vector3d(0.5772156649, 0.3183098862, 0.7606389596).normalized();

}  // namespace

MeshEdges mesh_edges(const SurfaceMesh& mesh) {
    const int nt = mesh.n_triangles();
    // Half-edges sorted by their undirected key; equal keys are the triangles sharing an edge.
    struct Half {
        std::uint64_t key;
        int tri, side;
        bool forward;  // runs from the smaller vertex id to the larger
    };
    std::vector<Half> half(static_cast<size_t>(3 * nt));
    for (int t = 0; t < nt; ++t) {
        for (int k = 0; k < 3; ++k) {
            const int a = mesh.triangles(t, k), b = mesh.triangles(t, (k + 1) % 3);
            const std::uint64_t lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
            half[static_cast<size_t>(3 * t + k)] = {lo << 32 | hi, t, k, a < b};
        }
    }
    std::sort(half.begin(), half.end(), [](const Half& x, const Half& y) { return x.key < y.key || (x.key == y.key && x.tri < y.tri); });
    MeshEdges e;
    e.triangle_edge.resize(nt, 3);
    size_t open = 0, nonmanifold = 0, flipped = 0;
    std::vector<BadEdge> open_at, nonmanifold_at, flipped_at;
    for (size_t i = 0; i < half.size();) {
        size_t j = i;
        while (j < half.size() && half[j].key == half[i].key) ++j;
        const int a = static_cast<int>(half[i].key >> 32), b = static_cast<int>(half[i].key & 0xffffffffULL);
        auto example = [&](std::vector<BadEdge>& list) {
            if (list.size() >= 3) return;
            BadEdge be{a, b, {}};
            for (size_t q = i; q < j; ++q) be.tris.push_back(half[q].tri);
            list.push_back(be);
        };
        if (j - i == 1) {
            ++open;
            example(open_at);
        } else if (j - i > 2) {
            ++nonmanifold;
            example(nonmanifold_at);
        } else if (half[i].forward == half[i + 1].forward) {
            ++flipped;
            example(flipped_at);
        } else {
            const int id = static_cast<int>(e.vertex.size());
            e.vertex.push_back({a, b});
            e.face.push_back({half[i].tri, half[i + 1].tri});
            e.triangle_edge(half[i].tri, half[i].side) = id;
            e.triangle_edge(half[i + 1].tri, half[i + 1].side) = id;
        }
        i = j;
    }
    if (open) throw std::invalid_argument(bad_edges(mesh, open, "on one triangle only (the surface is open)", open_at,
                                                    "close the surface: a solid needs every edge shared by two triangles"));
    if (nonmanifold)
        throw std::invalid_argument(bad_edges(mesh, nonmanifold, "shared by more than two triangles (non-manifold)", nonmanifold_at,
                                              "separate the touching parts or merge them into one solid"));
    if (flipped)
        throw std::invalid_argument(bad_edges(mesh, flipped, "between triangles wound in opposite senses (inconsistent orientation)",
                                              flipped_at, "re-wind the triangles consistently"));
    return e;
}

MeshEdges check_and_orient(SurfaceMesh& mesh, std::vector<std::string>& warnings, MeshShells* out, bool keep_bodies) {
    MeshEdges e = mesh_edges(mesh);
    const int nt = mesh.n_triangles();
    // Shells: components across the (manifold) edges.
    std::vector<int> up(static_cast<size_t>(nt));
    for (int t = 0; t < nt; ++t) up[static_cast<size_t>(t)] = t;
    for (const auto& f : e.face) unite(up, f[0], f[1]);
    MeshShells sh;
    sh.triangle_shell.assign(static_cast<size_t>(nt), -1);
    std::vector<int> root_shell(static_cast<size_t>(nt), -1), first_tri;
    for (int t = 0; t < nt; ++t) {
        int& s = root_shell[static_cast<size_t>(find_root(up, t))];
        if (s < 0) {
            s = static_cast<int>(first_tri.size());
            first_tri.push_back(t);
        }
        sh.triangle_shell[static_cast<size_t>(t)] = s;
    }
    const int ns = static_cast<int>(first_tri.size());
    std::vector<std::vector<int>> shell_tris(static_cast<size_t>(ns));
    for (int t = 0; t < nt; ++t) shell_tris[static_cast<size_t>(sh.triangle_shell[static_cast<size_t>(t)])].push_back(t);
    // Intersections: pairs of triangles that share no vertex and meet.
    std::vector<int> overlap_up(static_cast<size_t>(ns));
    for (int s = 0; s < ns; ++s) overlap_up[static_cast<size_t>(s)] = s;
    {
        const TriangleBvh all(mesh);
        long self_count = 0;
        int self_a = -1, self_b = -1;
        std::vector<std::uint64_t> pairs;
        all.overlapping_pairs(0.0, [&](int s, int t) {
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    if (mesh.triangles(s, i) == mesh.triangles(t, j)) return;
            if (!triangles_intersect(vtx(mesh, mesh.triangles(s, 0)), vtx(mesh, mesh.triangles(s, 1)), vtx(mesh, mesh.triangles(s, 2)),
                                     vtx(mesh, mesh.triangles(t, 0)), vtx(mesh, mesh.triangles(t, 1)), vtx(mesh, mesh.triangles(t, 2))))
                return;
            const int a = sh.triangle_shell[static_cast<size_t>(s)], b = sh.triangle_shell[static_cast<size_t>(t)];
            if (a == b) {
                if (self_count++ == 0) self_a = s, self_b = t;
            } else {
                pairs.push_back(static_cast<std::uint64_t>(std::min(a, b)) << 32 | static_cast<std::uint64_t>(std::max(a, b)));
            }
        });
        if (self_count) {
            std::ostringstream m;
            m << mesh.source << ": the surface intersects itself: " << triangle_at(mesh, self_a) << " crosses " << triangle_at(mesh, self_b)
              << " of the same shell";
            if (self_count > 1) m << " (" << self_count << " crossing pairs of triangles in all)";
            m << "; repair the mesh so that its triangles meet only at shared edges";
            throw std::invalid_argument(m.str());
        }
        std::sort(pairs.begin(), pairs.end());
        pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
        for (std::uint64_t p : pairs) {
            const int a = static_cast<int>(p >> 32), b = static_cast<int>(p & 0xffffffffULL);
            sh.overlapping.push_back({a, b});
            unite(overlap_up, a, b);
        }
    }
    // Cancelled pairs (opposite triangles on the same vertices, dropped by the reader): inside
    // the remaining solid they were a face shared by two touching solids, merged; outside it
    // they were a zero-thickness sheet (a fin or wall without thickness), which holds no volume
    // and so no particles: warned about, with its area and place.
    if (!mesh.cancelled_faces.empty()) {
        const TriangleBvh all(mesh);
        double sheet_area = 0.0, total_area = 0.0;
        long n_sheet = 0;
        int first_a = -1, first_b = -1;
        Eigen::Vector3d slo = Eigen::Vector3d::Constant(1e300), shi = Eigen::Vector3d::Constant(-1e300);
        for (size_t q = 0; q < mesh.cancelled_faces.size(); ++q) {
            const Eigen::Vector3d& a = mesh.cancelled_corners[3 * q];
            const Eigen::Vector3d& b = mesh.cancelled_corners[3 * q + 1];
            const Eigen::Vector3d& c = mesh.cancelled_corners[3 * q + 2];
            if (all.ray_crossings((a + b + c) / 3.0, kRay) % 2 == 1) continue;  // inside: a shared face
            sheet_area += 0.5 * (b - a).cross(c - a).norm();
            if (n_sheet++ == 0) first_a = mesh.cancelled_faces[q][0], first_b = mesh.cancelled_faces[q][1];
            for (const Eigen::Vector3d* p : {&a, &b, &c}) slo = slo.cwiseMin(*p), shi = shi.cwiseMax(*p);
        }
        if (n_sheet) {
            for (int t = 0; t < nt; ++t)
                total_area += 0.5 * (vtx(mesh, mesh.triangles(t, 1)) - vtx(mesh, mesh.triangles(t, 0)))
                                        .cross(vtx(mesh, mesh.triangles(t, 2)) - vtx(mesh, mesh.triangles(t, 0)))
                                        .norm();
            std::ostringstream m;
            m << mesh.source << ": " << n_sheet << (n_sheet == 1 ? " pair" : " pairs")
              << " of coincident triangles wound in opposite senses (triangles " << first_a << " and " << first_b
              << (n_sheet > 1 ? ", ...) form" : ") forms") << " a zero-thickness sheet outside the solid, between " << format_point(slo) << " and "
              << format_point(shi) << "; dropped: its area " << format_number(2.0 * sheet_area, 4) << " (both sides, "
              << format_number(100.0 * 2.0 * sheet_area / (total_area + 2.0 * sheet_area), 3)
              << " % of the file's surface) is not part of the cloud; give the sheet (a fin or wall) a thickness if it should conduct heat";
            warnings.push_back(m.str());
        }
    }
    // Volumes and boxes per shell.
    std::vector<double> vol(static_cast<size_t>(ns), 0.0);
    std::vector<Eigen::Vector3d> blo(static_cast<size_t>(ns), Eigen::Vector3d::Constant(1e300)),
        bhi(static_cast<size_t>(ns), Eigen::Vector3d::Constant(-1e300));
    for (int t = 0; t < nt; ++t) {
        const int s = sh.triangle_shell[static_cast<size_t>(t)];
        const Eigen::Vector3d a = vtx(mesh, mesh.triangles(t, 0)), b = vtx(mesh, mesh.triangles(t, 1)), c = vtx(mesh, mesh.triangles(t, 2));
        vol[static_cast<size_t>(s)] += a.dot(b.cross(c)) / 6.0;
        for (const Eigen::Vector3d* p : {&a, &b, &c}) {
            blo[static_cast<size_t>(s)] = blo[static_cast<size_t>(s)].cwiseMin(*p);
            bhi[static_cast<size_t>(s)] = bhi[static_cast<size_t>(s)].cwiseMax(*p);
        }
    }
    for (int s = 0; s < ns; ++s) {
        const double box = (bhi[static_cast<size_t>(s)] - blo[static_cast<size_t>(s)]).prod();
        if (!(std::abs(vol[static_cast<size_t>(s)]) > 1e-12 * box)) {
            std::ostringstream m;
            m << mesh.source << ": the surface " << (ns > 1 ? "shell of " + triangle_at(mesh, first_tri[static_cast<size_t>(s)]) + " " : "")
              << "encloses no volume (" << vol[static_cast<size_t>(s)] << " against a bounding box of " << box << ")";
            throw std::invalid_argument(m.str());
        }
    }
    // Nesting: shell s is inside shell q when one of its vertices is (ray parity); pairs that
    // intersect are not nested.
    sh.depth.assign(static_cast<size_t>(ns), 0);
    sh.parent.assign(static_cast<size_t>(ns), -1);
    if (ns > 1) {
        std::vector<std::unique_ptr<TriangleBvh>> tree(static_cast<size_t>(ns));
        std::vector<std::vector<int>> inside(static_cast<size_t>(ns));
        for (int q = 0; q < ns; ++q) {
            for (int s = 0; s < ns; ++s) {
                if (s == q || find_root(overlap_up, s) == find_root(overlap_up, q)) continue;
                bool in_box = true;
                for (int a = 0; a < 3; ++a)
                    in_box = in_box && blo[static_cast<size_t>(s)][a] >= blo[static_cast<size_t>(q)][a] &&
                             bhi[static_cast<size_t>(s)][a] <= bhi[static_cast<size_t>(q)][a];
                if (!in_box) continue;
                if (!tree[static_cast<size_t>(q)]) tree[static_cast<size_t>(q)] = std::make_unique<TriangleBvh>(mesh, shell_tris[static_cast<size_t>(q)]);
                const Eigen::Vector3d p = vtx(mesh, mesh.triangles(first_tri[static_cast<size_t>(s)], 0));
                if (tree[static_cast<size_t>(q)]->ray_crossings(p, kRay) % 2 == 1) inside[static_cast<size_t>(s)].push_back(q);
            }
        }
        for (int s = 0; s < ns; ++s) {
            sh.depth[static_cast<size_t>(s)] = static_cast<int>(inside[static_cast<size_t>(s)].size());
            for (int q : inside[static_cast<size_t>(s)])
                if (sh.parent[static_cast<size_t>(s)] < 0 || std::abs(vol[static_cast<size_t>(q)]) < std::abs(vol[static_cast<size_t>(sh.parent[static_cast<size_t>(s)])]))
                    sh.parent[static_cast<size_t>(s)] = q;
        }
    }
    // Orientation: outward for solids, inward for cavities.
    for (int s = 0; s < ns; ++s) {
        const bool cavity = sh.depth[static_cast<size_t>(s)] % 2 == 1;
        const double v = vol[static_cast<size_t>(s)];
        if ((v > 0.0) != cavity) continue;
        for (int t : shell_tris[static_cast<size_t>(s)]) {
            std::swap(mesh.triangles(t, 1), mesh.triangles(t, 2));
            // Side k ran from corner k to k+1; after the swap sides 0 and 2 exchange their edges.
            std::swap(e.triangle_edge(t, 0), e.triangle_edge(t, 2));
        }
        vol[static_cast<size_t>(s)] = -v;
        std::ostringstream m;
        if (ns == 1) {
            m << mesh.source << ": the triangles are wound inward (enclosed volume " << v << " < 0); flipped them to face outward";
        } else if (!cavity) {
            m << mesh.source << ": the shell of " << triangle_at(mesh, first_tri[static_cast<size_t>(s)]) << " is wound inward (enclosed volume "
              << v << " < 0); flipped it to face outward";
        } else {
            m << mesh.source << ": the shell of " << triangle_at(mesh, first_tri[static_cast<size_t>(s)]) << " is a cavity inside the shell of "
              << triangle_at(mesh, first_tri[static_cast<size_t>(sh.parent[static_cast<size_t>(s)])]) << " but was wound outward (volume " << v
              << " > 0); flipped it to face into the cavity, out of the solid";
        }
        warnings.push_back(m.str());
    }
    // Bodies: each solid shell (even depth) with the shells it overlaps (unless kept apart); a
    // cavity joins its parent's body.
    std::vector<int> body_up(static_cast<size_t>(ns));
    for (int s = 0; s < ns; ++s) body_up[static_cast<size_t>(s)] = s;
    if (!keep_bodies)
        for (const auto& p : sh.overlapping) unite(body_up, p[0], p[1]);
    for (int s = 0; s < ns; ++s)
        if (sh.depth[static_cast<size_t>(s)] % 2 == 1 && sh.parent[static_cast<size_t>(s)] >= 0) unite(body_up, s, sh.parent[static_cast<size_t>(s)]);
    sh.body.assign(static_cast<size_t>(ns), -1);
    std::vector<int> root_body(static_cast<size_t>(ns), -1);
    for (int s = 0; s < ns; ++s) {
        int& b = root_body[static_cast<size_t>(find_root(body_up, s))];
        if (b < 0) b = sh.n_bodies++;
        sh.body[static_cast<size_t>(s)] = b;
    }
    sh.volume = vol;
    if (out) *out = std::move(sh);
    return e;
}

Eigen::Vector3d SurfacePatches::vertex_normal(int v, int p) const {
    for (int k = normal_begin[static_cast<size_t>(v)]; k < normal_begin[static_cast<size_t>(v) + 1]; ++k)
        if (normal_patch[static_cast<size_t>(k)] == p) return normal.row(k).transpose();
    throw std::logic_error("vertex_normal: patch " + std::to_string(p) + " does not touch vertex " + std::to_string(v));
}

SurfacePatches find_patches(const SurfaceMesh& mesh, const MeshEdges& edges, double feature_angle) {
    if (!(feature_angle > 0.0 && feature_angle < 180.0)) {
        std::ostringstream s;
        s << "feature_angle = " << feature_angle << " degrees must lie in (0, 180)";
        throw std::invalid_argument(s.str());
    }
    const int nt = mesh.n_triangles(), nv = static_cast<int>(mesh.vertices.rows());
    const int ne = static_cast<int>(edges.vertex.size());
    const double cos_feature = std::cos(feature_angle * pi / 180.0);
    SurfacePatches sp;
    sp.face_normal.resize(nt, 3);
    sp.face_area.resize(nt);
    for (int t = 0; t < nt; ++t) {
        const Eigen::Vector3d a = vtx(mesh, mesh.triangles(t, 0)), b = vtx(mesh, mesh.triangles(t, 1)), c = vtx(mesh, mesh.triangles(t, 2));
        const Eigen::Vector3d n = (b - a).cross(c - a);
        sp.face_area[t] = 0.5 * n.norm();
        sp.face_normal.row(t) = n.normalized().transpose();
    }
    sp.edge_feature.assign(static_cast<size_t>(ne), 0);
    for (int k = 0; k < ne; ++k) {
        const auto [f0, f1] = edges.face[static_cast<size_t>(k)];
        sp.edge_feature[static_cast<size_t>(k)] = sp.face_normal.row(f0).dot(sp.face_normal.row(f1)) < cos_feature;
    }
    // Regions: flood fill across edges that are neither features nor group boundaries.
    sp.face_patch.assign(static_cast<size_t>(nt), -1);
    std::vector<int> stack, region_group, region_count_in_group(mesh.group_names.size(), 0), region_index;
    for (int seed = 0; seed < nt; ++seed) {
        if (sp.face_patch[static_cast<size_t>(seed)] >= 0) continue;
        const int r = static_cast<int>(region_group.size());
        const int g = mesh.group[static_cast<size_t>(seed)];
        region_group.push_back(g);
        region_index.push_back(++region_count_in_group[static_cast<size_t>(g)]);
        sp.face_patch[static_cast<size_t>(seed)] = r;
        stack.push_back(seed);
        while (!stack.empty()) {
            const int t = stack.back();
            stack.pop_back();
            for (int s = 0; s < 3; ++s) {
                const int k = edges.triangle_edge(t, s);
                if (sp.edge_feature[static_cast<size_t>(k)]) continue;
                const auto [f0, f1] = edges.face[static_cast<size_t>(k)];
                const int u = f0 == t ? f1 : f0;
                if (sp.face_patch[static_cast<size_t>(u)] >= 0 || mesh.group[static_cast<size_t>(u)] != g) continue;
                sp.face_patch[static_cast<size_t>(u)] = r;
                stack.push_back(u);
            }
        }
    }
    const int np = static_cast<int>(region_group.size());
    for (int r = 0; r < np; ++r) {
        const std::string& gname = mesh.group_names[static_cast<size_t>(region_group[static_cast<size_t>(r)])];
        sp.names.push_back(region_count_in_group[static_cast<size_t>(region_group[static_cast<size_t>(r)])] == 1
                               ? gname
                               : gname + "_" + std::to_string(region_index[static_cast<size_t>(r)]));
    }
    sp.patch_group = region_group;
    sp.patch_planar.assign(static_cast<size_t>(np), 1);
    {
        std::vector<int> first(static_cast<size_t>(np), -1);
        for (int t = 0; t < nt; ++t) {
            int& f = first[static_cast<size_t>(sp.face_patch[static_cast<size_t>(t)])];
            if (f < 0) f = t;
            // 1e-9 rad: a patch is planar when its normals agree to round-off of the file's coordinates.
            else if (sp.face_normal.row(t).dot(sp.face_normal.row(f)) < 1.0 - 1e-12) sp.patch_planar[static_cast<size_t>(sp.face_patch[static_cast<size_t>(t)])] = 0;
        }
    }
    sp.edge_boundary.assign(static_cast<size_t>(ne), 0);
    std::vector<int> boundary_degree(static_cast<size_t>(nv), 0);
    std::vector<std::array<int, 2>> boundary_nb(static_cast<size_t>(nv), {-1, -1});
    for (int k = 0; k < ne; ++k) {
        const auto [f0, f1] = edges.face[static_cast<size_t>(k)];
        if (sp.face_patch[static_cast<size_t>(f0)] == sp.face_patch[static_cast<size_t>(f1)]) continue;
        sp.edge_boundary[static_cast<size_t>(k)] = 1;
        const auto [a, b] = edges.vertex[static_cast<size_t>(k)];
        for (int end = 0; end < 2; ++end) {
            const int v = end == 0 ? a : b, w = end == 0 ? b : a;
            int& d = boundary_degree[static_cast<size_t>(v)];
            if (d < 2) boundary_nb[static_cast<size_t>(v)][static_cast<size_t>(d)] = w;
            ++d;
        }
    }
    // Per-patch vertex normals (angle-weighted, the usual choice that does not depend on how a
    // flat region is split into triangles).
    std::vector<std::vector<std::pair<int, Eigen::Vector3d>>> acc(static_cast<size_t>(nv));
    std::vector<double> max_angle_cos(static_cast<size_t>(nv), 1.0);
    std::vector<Eigen::Vector3d> first_normal(static_cast<size_t>(nv), Eigen::Vector3d::Zero());
    for (int t = 0; t < nt; ++t) {
        const int p = sp.face_patch[static_cast<size_t>(t)];
        const Eigen::Vector3d n = sp.face_normal.row(t).transpose();
        for (int k = 0; k < 3; ++k) {
            const int v = mesh.triangles(t, k);
            const Eigen::Vector3d e1 = (vtx(mesh, mesh.triangles(t, (k + 1) % 3)) - vtx(mesh, v)).normalized();
            const Eigen::Vector3d e2 = (vtx(mesh, mesh.triangles(t, (k + 2) % 3)) - vtx(mesh, v)).normalized();
            const double angle = std::acos(std::clamp(e1.dot(e2), -1.0, 1.0));
            auto& list = acc[static_cast<size_t>(v)];
            auto it = std::find_if(list.begin(), list.end(), [&](const auto& q) { return q.first == p; });
            if (it == list.end()) list.emplace_back(p, angle * n);
            else it->second += angle * n;
        }
    }
    sp.normal_begin.assign(static_cast<size_t>(nv) + 1, 0);
    for (int v = 0; v < nv; ++v) {
        auto& list = acc[static_cast<size_t>(v)];
        std::sort(list.begin(), list.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        sp.normal_begin[static_cast<size_t>(v) + 1] = sp.normal_begin[static_cast<size_t>(v)] + static_cast<int>(list.size());
    }
    sp.normal.resize(sp.normal_begin.back(), 3);
    sp.normal_patch.resize(static_cast<size_t>(sp.normal_begin.back()));
    for (int v = 0; v < nv; ++v) {
        int k = sp.normal_begin[static_cast<size_t>(v)];
        for (const auto& [p, n] : acc[static_cast<size_t>(v)]) {
            sp.normal_patch[static_cast<size_t>(k)] = p;
            sp.normal.row(k++) = n.normalized().transpose();
        }
    }
    // Corners.
    std::vector<std::vector<int>> vertex_faces(static_cast<size_t>(nv));
    for (int t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) vertex_faces[static_cast<size_t>(mesh.triangles(t, k))].push_back(t);
    sp.vertex_corner.assign(static_cast<size_t>(nv), 0);
    const double cos_cone = std::cos(std::min(2.0 * feature_angle, 179.0) * pi / 180.0);
    for (int v = 0; v < nv; ++v) {
        const int d = boundary_degree[static_cast<size_t>(v)];
        char corner = 0;
        if (d >= 3 || d == 1) {
            corner = 1;
        } else if (d == 2) {
            const Eigen::Vector3d p = vtx(mesh, v);
            const Eigen::Vector3d in = (p - vtx(mesh, boundary_nb[static_cast<size_t>(v)][0])).normalized();
            const Eigen::Vector3d out = (vtx(mesh, boundary_nb[static_cast<size_t>(v)][1]) - p).normalized();
            corner = in.dot(out) < cos_feature;
        } else {
            const auto& f = vertex_faces[static_cast<size_t>(v)];
            for (size_t i = 0; i < f.size() && !corner; ++i)
                for (size_t j = i + 1; j < f.size() && !corner; ++j)
                    corner = sp.face_normal.row(f[i]).dot(sp.face_normal.row(f[j])) < cos_cone;
        }
        sp.vertex_corner[static_cast<size_t>(v)] = corner;
    }
    return sp;
}

}  // namespace sphheat
