#include "sphheat/geometry/mesh_features.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include "sphheat/geometry/particles.hpp"

namespace sphheat {

namespace {

constexpr double pi = 3.14159265358979323846;

Eigen::Vector3d vtx(const SurfaceMesh& m, int v) { return m.vertices.row(v).transpose(); }

std::string bad_edges(const SurfaceMesh& m, size_t count, const char* what, int a, int b, const char* advice) {
    std::ostringstream s;
    s << m.source << ": " << count << (count == 1 ? " edge is " : " edges are ") << what << ", e.g. the edge from "
      << format_point(vtx(m, a)) << " to " << format_point(vtx(m, b)) << " (midpoint " << format_point(0.5 * (vtx(m, a) + vtx(m, b)))
      << "); " << advice;
    return s.str();
}

}  // namespace

MeshEdges check_and_orient(SurfaceMesh& mesh, std::vector<std::string>& warnings) {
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
    std::array<int, 2> open_at{}, nonmanifold_at{}, flipped_at{};
    for (size_t i = 0; i < half.size();) {
        size_t j = i;
        while (j < half.size() && half[j].key == half[i].key) ++j;
        const int a = static_cast<int>(half[i].key >> 32), b = static_cast<int>(half[i].key & 0xffffffffULL);
        if (j - i == 1) {
            if (open++ == 0) open_at = {a, b};
        } else if (j - i > 2) {
            if (nonmanifold++ == 0) nonmanifold_at = {a, b};
        } else if (half[i].forward == half[i + 1].forward) {
            if (flipped++ == 0) flipped_at = {a, b};
        } else {
            const int id = static_cast<int>(e.vertex.size());
            e.vertex.push_back({a, b});
            e.face.push_back({half[i].tri, half[i + 1].tri});
            e.triangle_edge(half[i].tri, half[i].side) = id;
            e.triangle_edge(half[i + 1].tri, half[i + 1].side) = id;
        }
        i = j;
    }
    if (open) throw std::invalid_argument(bad_edges(mesh, open, "on one triangle only (the surface is open)", open_at[0], open_at[1],
                                                    "close the surface: a solid needs every edge shared by two triangles"));
    if (nonmanifold)
        throw std::invalid_argument(bad_edges(mesh, nonmanifold, "shared by more than two triangles (non-manifold)", nonmanifold_at[0],
                                              nonmanifold_at[1], "separate the touching parts or merge them into one solid"));
    if (flipped)
        throw std::invalid_argument(bad_edges(mesh, flipped, "between triangles wound in opposite senses (inconsistent orientation)",
                                              flipped_at[0], flipped_at[1], "re-wind the triangles consistently"));
    const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose(), hi = mesh.vertices.colwise().maxCoeff().transpose();
    const double box = (hi - lo).prod();
    const double v = signed_volume(mesh);
    if (!(std::abs(v) > 1e-12 * box)) {
        std::ostringstream s;
        s << mesh.source << ": the surface encloses no volume (" << v << " against a bounding box of " << box << ")";
        throw std::invalid_argument(s.str());
    }
    if (v < 0.0) {
        for (int t = 0; t < nt; ++t) std::swap(mesh.triangles(t, 1), mesh.triangles(t, 2));
        // Side k ran from corner k to k+1; after the swap sides 0 and 2 exchange their edges.
        for (int t = 0; t < nt; ++t) std::swap(e.triangle_edge(t, 0), e.triangle_edge(t, 2));
        std::ostringstream s;
        s << mesh.source << ": the triangles are wound inward (enclosed volume " << v << " < 0); flipped them to face outward";
        warnings.push_back(s.str());
    }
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
