#include "sphheat/geometry/surface_cloud.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "sphheat/geometry/bvh.hpp"
#include "sphheat/geometry/mesh_features.hpp"
#include "sphheat/geometry/surface_fill.hpp"
#include "sphheat/geometry/surface_sampling.hpp"

namespace sphheat {

namespace {

// The triangles `tris` of `mesh` as a mesh of their own (vertices renumbered in order of use).
SurfaceMesh sub_mesh(const SurfaceMesh& mesh, const std::vector<int>& tris) {
    SurfaceMesh m;
    m.source = mesh.source;
    m.group_names = mesh.group_names;
    std::vector<int> map(static_cast<size_t>(mesh.vertices.rows()), -1);
    std::vector<int> used;
    m.triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
    for (size_t q = 0; q < tris.size(); ++q) {
        const int t = tris[q];
        for (int k = 0; k < 3; ++k) {
            int& id = map[static_cast<size_t>(mesh.triangles(t, k))];
            if (id < 0) {
                id = static_cast<int>(used.size());
                used.push_back(mesh.triangles(t, k));
            }
            m.triangles(static_cast<Eigen::Index>(q), k) = id;
        }
        m.group.push_back(mesh.group[static_cast<size_t>(t)]);
        m.source_face.push_back(mesh.source_face.empty() ? t : mesh.source_face[static_cast<size_t>(t)]);
    }
    m.vertices.resize(static_cast<Eigen::Index>(used.size()), 3);
    for (size_t v = 0; v < used.size(); ++v) m.vertices.row(static_cast<Eigen::Index>(v)) = mesh.vertices.row(used[v]);
    return m;
}

// Renumbers the vertices in lexicographic order of their positions (ties in their old order) and
// rotates each triangle (keeping its sense) to start at its lowest vertex id.
void canonical_vertex_order(SurfaceMesh& mesh) {
    const Eigen::Index nv = mesh.vertices.rows();
    std::vector<int> order(static_cast<size_t>(nv));
    for (Eigen::Index v = 0; v < nv; ++v) order[static_cast<size_t>(v)] = static_cast<int>(v);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        for (int k = 0; k < 3; ++k)
            if (mesh.vertices(a, k) != mesh.vertices(b, k)) return mesh.vertices(a, k) < mesh.vertices(b, k);
        return false;
    });
    std::vector<int> rank(static_cast<size_t>(nv));
    Points v(nv, 3);
    for (Eigen::Index k = 0; k < nv; ++k) {
        rank[static_cast<size_t>(order[static_cast<size_t>(k)])] = static_cast<int>(k);
        v.row(k) = mesh.vertices.row(order[static_cast<size_t>(k)]);
    }
    mesh.vertices = std::move(v);
    for (int t = 0; t < mesh.n_triangles(); ++t) {
        int c[3];
        for (int k = 0; k < 3; ++k) c[k] = rank[static_cast<size_t>(mesh.triangles(t, k))];
        const int first = c[0] < c[1] ? (c[0] < c[2] ? 0 : 2) : (c[1] < c[2] ? 1 : 2);
        for (int k = 0; k < 3; ++k) mesh.triangles(t, k) = c[(first + k) % 3];
    }
}

// A lattice node's integer key (origin-relative, in units of the spacing h).
struct NodeKey {
    long i, j, k;
    bool operator==(const NodeKey& o) const { return i == o.i && j == o.j && k == o.k; }
};
struct NodeKeyHash {
    size_t operator()(const NodeKey& n) const {
        return static_cast<size_t>(n.i * 73856093L ^ n.j * 19349663L ^ n.k * 83492791L);
    }
};
NodeKey node_key(const Eigen::Vector3d& p, const Eigen::Vector3d& origin, double h) {
    return {std::lround((p[0] - origin[0]) / h), std::lround((p[1] - origin[1]) / h), std::lround((p[2] - origin[2]) / h)};
}

const Eigen::Vector3d kRay = Eigen::Vector3d(0.5772156649, 0.3183098862, 0.7606389596).normalized();

// The most particles a surface cloud may have: 2e8 take 6.4 GB as positions and volumes
// alone, and a solver several times that; far past it is a wrong dx or scale.
constexpr double kMaxSurfaceParticles = 2e8;

}  // namespace

ParticleSet make_surface_cloud(SurfaceMesh mesh, double dx, const SurfaceCloudOptions& options, CloudReport* report) {
    using clock = std::chrono::steady_clock;
    CloudReport local;
    CloudReport& r = report ? *report : local;
    r.stage_seconds.clear();
    auto t0 = clock::now();
    auto lap = [&](const char* stage) {
        const auto t1 = clock::now();
        r.stage_seconds.emplace_back(stage, std::chrono::duration<double>(t1 - t0).count());
        t0 = t1;
    };
    if (!(dx > 0.0) || !std::isfinite(dx)) {
        std::ostringstream s;
        s << mesh.source << ": dx = " << dx << " must be finite and positive";
        throw std::invalid_argument(s.str());
    }
    if (options.bodies != "union" && options.bodies != "keep")
        throw std::invalid_argument(mesh.source + ": bodies = \"" + options.bodies + "\"; expected \"union\" or \"keep\"");
    for (const auto& w : mesh.warnings) r.warnings.push_back(w);
    const bool keep = options.bodies == "keep";
    MeshShells shells;
    check_and_orient(mesh, r.warnings, &shells, keep);
    // The sampling follows vertex ids and each triangle's first corner; once oriented, both are
    // made independent of the file's winding and vertex order, so that the same surface written
    // either way gives the same cloud.
    canonical_vertex_order(mesh);
    const MeshEdges edges = mesh_edges(mesh);
    // The shells' volumes again, on the canonical corners (bit for bit the same either winding).
    std::fill(shells.volume.begin(), shells.volume.end(), 0.0);
    for (int t = 0; t < mesh.n_triangles(); ++t) {
        const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)).transpose(), b = mesh.vertices.row(mesh.triangles(t, 1)).transpose(),
                              c = mesh.vertices.row(mesh.triangles(t, 2)).transpose();
        shells.volume[static_cast<size_t>(shells.triangle_shell[static_cast<size_t>(t)])] += a.dot(b.cross(c)) / 6.0;
    }
    const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose(), hi = mesh.vertices.colwise().maxCoeff().transpose();
    const Eigen::Vector3d extent = hi - lo;
    if (extent.minCoeff() < dx) {
        std::ostringstream s;
        s << mesh.source << ": dx = " << dx << " is larger than the part (bounding box " << extent[0] << " x " << extent[1] << " x "
          << extent[2] << "); use dx below " << extent.minCoeff() << ", better a tenth of it";
        throw std::invalid_argument(s.str());
    }
    {
        // The particle count, estimated before any is made: volume / dx^3 inside, area / dx^2 on
        // the surface. Far more than memory holds is refused here, with the likely cause.
        double area = 0.0;
        for (int t = 0; t < mesh.n_triangles(); ++t) {
            const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)).transpose();
            area += 0.5 * (mesh.vertices.row(mesh.triangles(t, 1)).transpose() - a).cross(mesh.vertices.row(mesh.triangles(t, 2)).transpose() - a).norm();
        }
        const double volume = std::abs(signed_volume(mesh));
        const double estimate = volume / (dx * dx * dx) + area / (dx * dx);
        if (estimate > kMaxSurfaceParticles) {
            std::ostringstream s;
            s << mesh.source << ": at dx = " << dx << " the part (bounding box " << format_number(extent[0], 4) << " x "
              << format_number(extent[1], 4) << " x " << format_number(extent[2], 4) << ", volume " << format_number(volume, 4)
              << ") would need about " << format_number(estimate, 3) << " particles (volume / dx^3 + area / dx^2), more than the "
              << format_number(kMaxSurfaceParticles, 3) << " a cloud may have; use dx above "
              << format_number(dx * std::cbrt(estimate / kMaxSurfaceParticles), 3);
            // A part of metres across read at a millimetre-like dx: most likely a file in mm.
            if (options.scale == 1.0 && extent.maxCoeff() >= 1.0 && dx < 0.1)
                s << ", or, if the file is in millimetres (the part is " << format_number(extent.maxCoeff(), 4)
                  << " units across, read as metres), read it with scale = 1e-3";
            throw std::invalid_argument(s.str());
        }
    }
    const int ns = static_cast<int>(shells.volume.size()), nbody = shells.n_bodies;
    const double clearance = options.clearance * dx;
    std::vector<std::vector<int>> shell_tris(static_cast<size_t>(ns));
    for (int t = 0; t < mesh.n_triangles(); ++t) shell_tris[static_cast<size_t>(shells.triangle_shell[static_cast<size_t>(t)])].push_back(t);
    auto is_solid = [&](int s) { return shells.depth[static_cast<size_t>(s)] % 2 == 0; };
    // The other solid shells each solid shell overlaps (directly).
    std::vector<std::vector<int>> partners(static_cast<size_t>(ns));
    for (const auto& p : shells.overlapping)
        if (is_solid(p[0]) && is_solid(p[1])) {
            partners[static_cast<size_t>(p[0])].push_back(p[1]);
            partners[static_cast<size_t>(p[1])].push_back(p[0]);
        }
    std::vector<std::unique_ptr<TriangleBvh>> tree(static_cast<size_t>(ns));
    auto tree_of = [&](int s) -> const TriangleBvh& {
        if (!tree[static_cast<size_t>(s)]) tree[static_cast<size_t>(s)] = std::make_unique<TriangleBvh>(mesh, shell_tris[static_cast<size_t>(s)]);
        return *tree[static_cast<size_t>(s)];
    };
    // True when p is inside solid shell q or closer to it than the clearance.
    auto covered_by = [&](const Eigen::Vector3d& p, int q) {
        const TriangleBvh& t = tree_of(q);
        return t.any_within(p, clearance) || t.ray_crossings(p, kRay) % 2 == 1;
    };
    std::vector<double> body_volume(static_cast<size_t>(nbody), 0.0);
    for (int s = 0; s < ns; ++s) body_volume[static_cast<size_t>(shells.body[static_cast<size_t>(s)])] += shells.volume[static_cast<size_t>(s)];
    const double mesh_volume = signed_volume(mesh);
    // Overlap volume: nodes of a lattice of spacing h = dx / 4 (coarser when the boxes' common
    // part would need more than 2e7 nodes) inside two or more solid shells; each node inside k
    // shells counts (k - 1) h^3, taken off the bodies of all but the lowest of those shells.
    double overlap = 0.0, overlap_h = 0.0;
    if (!shells.overlapping.empty()) {
        std::vector<Eigen::Vector3d> slo(static_cast<size_t>(ns), Eigen::Vector3d::Constant(1e300)),
            shi(static_cast<size_t>(ns), Eigen::Vector3d::Constant(-1e300));
        for (int t = 0; t < mesh.n_triangles(); ++t) {
            const int sh_id = shells.triangle_shell[static_cast<size_t>(t)];
            for (int k = 0; k < 3; ++k) {
                slo[static_cast<size_t>(sh_id)] = slo[static_cast<size_t>(sh_id)].cwiseMin(mesh.vertices.row(mesh.triangles(t, k)).transpose());
                shi[static_cast<size_t>(sh_id)] = shi[static_cast<size_t>(sh_id)].cwiseMax(mesh.vertices.row(mesh.triangles(t, k)).transpose());
            }
        }
        // Each overlapping shell is filled once, over its box clipped to its partners' boxes.
        std::vector<Eigen::Vector3d> flo(static_cast<size_t>(ns)), fhi(static_cast<size_t>(ns));
        double nodes = 0.0;
        for (int sh_id = 0; sh_id < ns; ++sh_id) {
            if (partners[static_cast<size_t>(sh_id)].empty()) continue;
            Eigen::Vector3d plo = Eigen::Vector3d::Constant(1e300), phi = Eigen::Vector3d::Constant(-1e300);
            for (int q : partners[static_cast<size_t>(sh_id)]) plo = plo.cwiseMin(slo[static_cast<size_t>(q)]), phi = phi.cwiseMax(shi[static_cast<size_t>(q)]);
            flo[static_cast<size_t>(sh_id)] = slo[static_cast<size_t>(sh_id)].cwiseMax(plo);
            fhi[static_cast<size_t>(sh_id)] = shi[static_cast<size_t>(sh_id)].cwiseMin(phi);
            nodes += (fhi[static_cast<size_t>(sh_id)] - flo[static_cast<size_t>(sh_id)]).cwiseMax(0.0).prod();
        }
        // One dense count per node of the overlapping shells' box, the shells filled in id order:
        // a node already taken by a shell of lower id counts h^3 of overlap, taken off the body
        // of the later shell (the same body when united).
        Eigen::Vector3d ulo = Eigen::Vector3d::Constant(1e300), uhi = Eigen::Vector3d::Constant(-1e300);
        for (int sh_id = 0; sh_id < ns; ++sh_id)
            if (!partners[static_cast<size_t>(sh_id)].empty())
                ulo = ulo.cwiseMin(flo[static_cast<size_t>(sh_id)]), uhi = uhi.cwiseMax(fhi[static_cast<size_t>(sh_id)]);
        double h = dx / 4.0;
        const double box_nodes = (uhi - ulo).cwiseMax(0.0).prod() / (h * h * h);
        if (box_nodes > 2e7) h *= std::cbrt(box_nodes / 2e7);
        (void)nodes;
        overlap_h = h;
        const double h3 = h * h * h;
        // Cell centres (the midpoint rule), not cell corners: faces on lattice planes then count exactly.
        const Eigen::Vector3d centres = lo + Eigen::Vector3d::Constant(0.5 * h);
        long n0[3], nn[3];
        for (int ax = 0; ax < 3; ++ax) {
            n0[ax] = static_cast<long>(std::floor((ulo[ax] - centres[ax]) / h)) - 1;
            nn[ax] = static_cast<long>(std::ceil((uhi[ax] - centres[ax]) / h)) + 2 - n0[ax];
        }
        std::vector<unsigned char> taken(uhi.minCoeff() > -1e299 ? static_cast<size_t>(nn[0] * nn[1] * nn[2]) : 0, 0);
        for (int sh_id = 0; sh_id < ns; ++sh_id) {
            if (partners[static_cast<size_t>(sh_id)].empty()) continue;
            // The shell with the cavities inside it.
            std::vector<int> tris = shell_tris[static_cast<size_t>(sh_id)];
            for (int c = 0; c < ns; ++c)
                if (!is_solid(c) && shells.parent[static_cast<size_t>(c)] == sh_id)
                    tris.insert(tris.end(), shell_tris[static_cast<size_t>(c)].begin(), shell_tris[static_cast<size_t>(c)].end());
            const Points pts = fill_surface_interior(sub_mesh(mesh, tris), h, 0.0, options.threads, &centres, &flo[static_cast<size_t>(sh_id)],
                                                     &fhi[static_cast<size_t>(sh_id)]);
            for (Eigen::Index q = 0; q < pts.rows(); ++q) {
                const NodeKey k = node_key(pts.row(q).transpose(), centres, h);
                const long i = k.i - n0[0], j = k.j - n0[1], l = k.k - n0[2];
                if (i < 0 || j < 0 || l < 0 || i >= nn[0] || j >= nn[1] || l >= nn[2]) continue;
                unsigned char& t = taken[static_cast<size_t>((i * nn[1] + j) * nn[2] + l)];
                if (t) {
                    body_volume[static_cast<size_t>(shells.body[static_cast<size_t>(sh_id)])] -= h3;
                    overlap += h3;
                }
                t = 1;
            }
        }
        auto first_of = [&](int sh_id) {
            const int t = shell_tris[static_cast<size_t>(sh_id)][0];
            return std::to_string(mesh.source_face[static_cast<size_t>(t)]);
        };
        std::ostringstream m;
        const size_t np = shells.overlapping.size();
        m << mesh.source << ": " << np << (np == 1 ? " pair" : " pairs") << " of shells intersect or touch (";
        for (size_t q = 0; q < std::min<size_t>(np, 5); ++q)
            m << (q ? "; " : "") << "the shells of triangles " << first_of(shells.overlapping[q][0]) << " and " << first_of(shells.overlapping[q][1]);
        if (np > 5) m << "; ...";
        m << "); " << (keep ? "kept as separate bodies, each overlap given to the body of lower id" : "united them into one body");
        m << "; overlap volume " << format_number(overlap, 4) << " (cells of a lattice of spacing " << format_number(overlap_h, 4)
          << " whose centres lie inside two shells; uncertain by up to about half a cell layer over the overlap's surface)";
        r.warnings.push_back(m.str());
    }
    lap("check");

    // Patches and boundary particles, shell by shell (one shell: the mesh itself).
    std::vector<std::string> names;
    std::vector<int> shell_patch_begin;
    std::vector<Eigen::Vector3d> bpos;
    std::vector<double> bfrac;
    std::vector<int> bbody, bbegin{0}, bpatch;
    std::vector<Eigen::Vector3d> bnormal;
    int n_feature_edges = 0;
    std::vector<std::map<std::string, int>> group_count(static_cast<size_t>(nbody));
    std::vector<std::vector<std::pair<int, std::string>>> pending(static_cast<size_t>(nbody));  // (global patch, group name)
    double t_features = 0.0, t_surface = 0.0;
    for (int s = 0; s < ns; ++s) {
        const auto ts = clock::now();
        SurfaceMesh one;
        MeshEdges one_edges;
        if (ns > 1) {
            one = sub_mesh(mesh, shell_tris[static_cast<size_t>(s)]);
            one_edges = mesh_edges(one);
        }
        const SurfaceMesh& m = ns > 1 ? one : mesh;
        const MeshEdges& e = ns > 1 ? one_edges : edges;
        const SurfacePatches patches = find_patches(m, e, options.feature_angle);
        for (char b : patches.edge_boundary) n_feature_edges += b;
        const int body = shells.body[static_cast<size_t>(s)];
        const int base = static_cast<int>(names.size());
        for (size_t p = 0; p < patches.names.size(); ++p) {
            const std::string& g = m.group_names[static_cast<size_t>(patches.patch_group[p])];
            ++group_count[static_cast<size_t>(body)][g];
            pending[static_cast<size_t>(body)].emplace_back(base + static_cast<int>(p), g);
            names.push_back(patches.names[p]);
        }
        const auto tf = clock::now();
        t_features += std::chrono::duration<double>(tf - ts).count();
        const SurfaceSamples samples = sample_surface(m, e, patches, dx);
        // Samples of an overlapping shell: kept where they are outside every other solid shell it
        // overlaps by the clearance (with "keep", only shells of lower id take them away).
        const auto& others = partners[static_cast<size_t>(s)];
        for (size_t i = 0; i < samples.position.size(); ++i) {
            const Eigen::Vector3d& p = samples.position[i];
            bool drop = false;
            for (int q : others)
                if ((!keep || q < s) && covered_by(p, q)) drop = true;
            if (drop) continue;
            bpos.push_back(p);
            bfrac.push_back(samples.inside_fraction[i]);
            bbody.push_back(body);
            for (int k = samples.begin[i]; k < samples.begin[i + 1]; ++k) {
                bpatch.push_back(base + samples.patch[static_cast<size_t>(k)]);
                bnormal.push_back(samples.normal[static_cast<size_t>(k)]);
            }
            bbegin.push_back(static_cast<int>(bpatch.size()));
        }
        t_surface += std::chrono::duration<double>(clock::now() - tf).count();
    }
    // Patch names per body, numbered as one surface's: "GROUP" alone, else "GROUP_1", "GROUP_2", ...
    if (ns > 1) {
        for (int b = 0; b < nbody; ++b) {
            std::map<std::string, int> index;
            for (const auto& [p, g] : pending[static_cast<size_t>(b)]) {
                const int count = group_count[static_cast<size_t>(b)][g];
                const std::string name = count == 1 ? g : g + "_" + std::to_string(++index[g]);
                names[static_cast<size_t>(p)] = nbody > 1 ? "body" + std::to_string(b + 1) + "." + name : name;
            }
        }
    }
    r.stage_seconds.emplace_back("features", t_features);
    r.stage_seconds.emplace_back("surface", t_surface);
    t0 = clock::now();

    // Interior lattice: one fill per solid shell with its cavities (the whole mesh when there are
    // no overlaps, as ray parity handles disjoint and nested shells at once), on one lattice.
    std::vector<Eigen::Vector3d> ipos;
    std::vector<int> ibody;
    if (shells.overlapping.empty() || ns == 1) {
        const Points interior = fill_surface_interior(mesh, dx, clearance, options.threads);
        ipos.reserve(static_cast<size_t>(interior.rows()));
        std::vector<std::unique_ptr<TriangleBvh>> dummy;
        for (Eigen::Index q = 0; q < interior.rows(); ++q) ipos.push_back(interior.row(q).transpose());
        ibody.assign(ipos.size(), 0);
        if (nbody > 1) {
            // The body of each point: the innermost solid shell around it.
            for (size_t q = 0; q < ipos.size(); ++q) {
                int best = -1;
                for (int s = 0; s < ns; ++s) {
                    if (!is_solid(s)) continue;
                    if (best >= 0 && shells.depth[static_cast<size_t>(s)] <= shells.depth[static_cast<size_t>(best)]) continue;
                    if (tree_of(s).ray_crossings(ipos[q], kRay) % 2 == 1) best = s;
                }
                ibody[q] = best >= 0 ? shells.body[static_cast<size_t>(best)] : 0;
            }
        }
    } else {
        std::unordered_set<NodeKey, NodeKeyHash> taken;
        for (int s = 0; s < ns; ++s) {
            if (!is_solid(s)) continue;
            std::vector<int> tris = shell_tris[static_cast<size_t>(s)];
            for (int c = 0; c < ns; ++c)
                if (!is_solid(c) && shells.parent[static_cast<size_t>(c)] == s)
                    tris.insert(tris.end(), shell_tris[static_cast<size_t>(c)].begin(), shell_tris[static_cast<size_t>(c)].end());
            const Points pts = fill_surface_interior(sub_mesh(mesh, tris), dx, clearance, options.threads, &lo);
            for (Eigen::Index q = 0; q < pts.rows(); ++q) {
                const Eigen::Vector3d p = pts.row(q).transpose();
                const NodeKey k = node_key(p, lo, dx);
                if (taken.count(k)) continue;
                if (keep) {
                    bool drop = false;
                    for (int o : partners[static_cast<size_t>(s)])
                        if (o < s && covered_by(p, o)) drop = true;
                    if (drop) continue;
                }
                taken.insert(k);
                ipos.push_back(lo + dx * Eigen::Vector3d(static_cast<double>(k.i), static_cast<double>(k.j), static_cast<double>(k.k)));
                ibody.push_back(shells.body[static_cast<size_t>(s)]);
            }
        }
    }
    lap("interior");

    const long nb = static_cast<long>(bpos.size()), ni = static_cast<long>(ipos.size());
    const double dx3 = dx * dx * dx;
    // Boundary volumes per body: the body's volume less its interior particles', shared in
    // proportion to the inside fractions.
    std::vector<double> weight(static_cast<size_t>(nbody), 0.0), rest = body_volume;
    std::vector<long> nb_body(static_cast<size_t>(nbody), 0), ni_body(static_cast<size_t>(nbody), 0);
    for (long i = 0; i < nb; ++i) {
        weight[static_cast<size_t>(bbody[static_cast<size_t>(i)])] += bfrac[static_cast<size_t>(i)] * dx3;
        ++nb_body[static_cast<size_t>(bbody[static_cast<size_t>(i)])];
    }
    for (long i = 0; i < ni; ++i) {
        rest[static_cast<size_t>(ibody[static_cast<size_t>(i)])] -= dx3;
        ++ni_body[static_cast<size_t>(ibody[static_cast<size_t>(i)])];
    }
    std::vector<double> scale(static_cast<size_t>(nbody));
    for (int b = 0; b < nbody; ++b) {
        if (!(rest[static_cast<size_t>(b)] > 0.0) || nb_body[static_cast<size_t>(b)] == 0) {
            std::ostringstream s;
            s << mesh.source << ": at dx = " << dx << " the part" << (nbody > 1 ? " body" + std::to_string(b + 1) : std::string()) << " (volume "
              << body_volume[static_cast<size_t>(b)] << ") cannot hold its " << ni_body[static_cast<size_t>(b)] << " interior lattice particles and "
              << nb_body[static_cast<size_t>(b)] << " boundary particles; use a smaller dx";
            throw std::invalid_argument(s.str());
        }
        scale[static_cast<size_t>(b)] = rest[static_cast<size_t>(b)] / weight[static_cast<size_t>(b)];
        // Far from 1: the boundary sampling density is off (dx too coarse for the part).
        if (scale[static_cast<size_t>(b)] < 0.5 || scale[static_cast<size_t>(b)] > 2.0) {
            std::ostringstream s;
            s << mesh.source << ": the boundary particles' volumes" << (nbody > 1 ? " of body" + std::to_string(b + 1) : std::string())
              << " had to be scaled by " << scale[static_cast<size_t>(b)] << " to make up the enclosed volume " << body_volume[static_cast<size_t>(b)]
              << " (expected near 1): dx is too coarse for the part";
            r.warnings.push_back(s.str());
        }
    }
    Points x(nb + ni, 3);
    Eigen::VectorXd v(nb + ni);
    std::vector<int> mp, mpatch, body(static_cast<size_t>(nb + ni));
    Points mn(static_cast<Eigen::Index>(bpatch.size()), 3);
    for (long i = 0; i < nb; ++i) {
        x.row(i) = bpos[static_cast<size_t>(i)].transpose();
        const int b = bbody[static_cast<size_t>(i)];
        v[i] = scale[static_cast<size_t>(b)] * bfrac[static_cast<size_t>(i)] * dx3;
        body[static_cast<size_t>(i)] = b;
        for (int k = bbegin[static_cast<size_t>(i)]; k < bbegin[static_cast<size_t>(i) + 1]; ++k) {
            mp.push_back(static_cast<int>(i));
            mpatch.push_back(bpatch[static_cast<size_t>(k)]);
            mn.row(k) = bnormal[static_cast<size_t>(k)].transpose();
        }
    }
    for (long i = 0; i < ni; ++i) {
        x.row(nb + i) = ipos[static_cast<size_t>(i)].transpose();
        body[static_cast<size_t>(nb + i)] = ibody[static_cast<size_t>(i)];
    }
    v.tail(ni).setConstant(dx3);
    // 0.3 dx: sampling keeps 0.7 dx between particles on one wall and 0.5 dx between the surface
    // and the lattice, so only walls closer than this to each other come this close.
    int a = -1, b = -1;
    const double closest = smallest_spacing(x, dx, &a, &b, options.threads);
    if (closest < 0.3 * dx) {
        std::ostringstream s;
        if (body[static_cast<size_t>(a)] != body[static_cast<size_t>(b)]) {
            s << mesh.source << ": body" << body[static_cast<size_t>(a)] + 1 << " and body" << body[static_cast<size_t>(b)] + 1
              << " come within " << closest / dx << " dx of each other near " << format_point(x.row(a).transpose()) << " (particles " << a
              << " and " << b << "); separate bodies need a gap of at least 0.3 dx between their particles: use a smaller dx"
              << (keep ? "" : ", or let touching shells be united (bodies = \"union\")");
        } else {
            s << mesh.source << ": the part is too thin for dx = " << dx << " near " << format_point(x.row(a).transpose())
              << ": particles " << a << " and " << b << " (at " << format_point(x.row(b).transpose()) << ") are only " << closest / dx
              << " dx apart across it; use dx below about 3x the thickness there";
        }
        throw std::invalid_argument(s.str());
    }
    lap("spacing");
    ParticleSet set(std::move(x), std::move(v), names, mp, mpatch, mn);
    std::vector<std::string> body_names;
    for (int k = 0; k < nbody; ++k) body_names.push_back("body" + std::to_string(k + 1));
    set.set_bodies(std::move(body), std::move(body_names));
    set.mark_normals_oriented();  // check_and_orient wound each shell outward by its signed volume
    lap("assemble");
    r.n_triangles = mesh.n_triangles();
    r.n_feature_edges = n_feature_edges;
    double wsum = 0.0, vb = 0.0;
    for (int k = 0; k < nbody; ++k) wsum += weight[static_cast<size_t>(k)], vb += scale[static_cast<size_t>(k)] * weight[static_cast<size_t>(k)];
    r.boundary_volume_scale = vb / wsum;
    r.n_zero_area_dropped = mesh.n_zero_area_dropped;
    r.n_duplicate_dropped = mesh.n_duplicate_dropped;
    r.n_welded = mesh.n_welded;
    r.n_shells = ns;
    r.n_bodies = nbody;
    r.overlap_volume = overlap;
    summarise_cloud(set, dx, mesh_volume - overlap, r, closest);
    r.closest[0] = a;
    r.closest[1] = b;
    lap("report");
    return set;
}

ParticleSet read_surface_cloud(const std::string& path, double dx, const SurfaceCloudOptions& options, CloudReport* report) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    SurfaceMesh mesh = read_surface(path, options.scale, options.weld_tolerance);
    const double read_s = std::chrono::duration<double>(clock::now() - t0).count();
    ParticleSet set = make_surface_cloud(std::move(mesh), dx, options, report);
    if (report) report->stage_seconds.insert(report->stage_seconds.begin(), {"read", read_s});
    return set;
}

}  // namespace sphheat
