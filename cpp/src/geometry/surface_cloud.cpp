#include "sphheat/geometry/surface_cloud.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sphheat/geometry/mesh_features.hpp"
#include "sphheat/geometry/surface_fill.hpp"
#include "sphheat/geometry/surface_sampling.hpp"

namespace sphheat {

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
    const MeshEdges edges = check_and_orient(mesh, r.warnings);
    const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose(), hi = mesh.vertices.colwise().maxCoeff().transpose();
    const Eigen::Vector3d extent = hi - lo;
    if (extent.minCoeff() < dx) {
        std::ostringstream s;
        s << mesh.source << ": dx = " << dx << " is larger than the part (bounding box " << extent[0] << " x " << extent[1] << " x "
          << extent[2] << "); use dx below " << extent.minCoeff() << ", better a tenth of it";
        throw std::invalid_argument(s.str());
    }
    const double volume = signed_volume(mesh);
    lap("check");
    const SurfacePatches patches = find_patches(mesh, edges, options.feature_angle);
    lap("features");
    const SurfaceSamples samples = sample_surface(mesh, edges, patches, dx);
    lap("surface");
    const Points interior = fill_surface_interior(mesh, dx, options.clearance * dx, options.threads);
    lap("interior");

    const long nb = static_cast<long>(samples.position.size()), ni = interior.rows();
    const double dx3 = dx * dx * dx;
    const double rest = volume - static_cast<double>(ni) * dx3;
    double weight = 0.0;
    for (double f : samples.inside_fraction) weight += f * dx3;
    if (!(rest > 0.0) || nb == 0) {
        std::ostringstream s;
        s << mesh.source << ": at dx = " << dx << " the part (volume " << volume << ") cannot hold its " << ni
          << " interior lattice particles and " << nb << " boundary particles; use a smaller dx";
        throw std::invalid_argument(s.str());
    }
    const double scale = rest / weight;
    // The enclosed (signed) volume and the ray-parity inside test agree for one closed shell;
    // shells that overlap, or a cavity wound outward, pass the per-edge checks but make them
    // disagree, which shows here as boundary volumes far from their geometric estimate.
    if (scale < 0.5 || scale > 2.0) {
        std::ostringstream s;
        s << mesh.source << ": the boundary particles' volumes had to be scaled by " << scale
          << " to make up the enclosed volume " << volume << " (expected near 1): the surface may hold overlapping "
          << "shells or a cavity wound outward, or dx is too coarse for the part";
        r.warnings.push_back(s.str());
    }
    Points x(nb + ni, 3);
    Eigen::VectorXd v(nb + ni);
    std::vector<int> mp, mpatch;
    Points mn(static_cast<Eigen::Index>(samples.patch.size()), 3);
    for (long i = 0; i < nb; ++i) {
        x.row(i) = samples.position[static_cast<size_t>(i)].transpose();
        v[i] = scale * samples.inside_fraction[static_cast<size_t>(i)] * dx3;
        for (int k = samples.begin[static_cast<size_t>(i)]; k < samples.begin[static_cast<size_t>(i) + 1]; ++k) {
            mp.push_back(static_cast<int>(i));
            mpatch.push_back(samples.patch[static_cast<size_t>(k)]);
            mn.row(k) = samples.normal[static_cast<size_t>(k)].transpose();
        }
    }
    x.bottomRows(ni) = interior;
    v.tail(ni).setConstant(dx3);
    // 0.3 dx: sampling keeps 0.7 dx between particles on one wall and 0.5 dx between the surface
    // and the lattice, so only walls closer than this to each other come this close.
    int a = -1, b = -1;
    const double closest = smallest_spacing(x, dx, &a, &b, options.threads);
    if (closest < 0.3 * dx) {
        std::ostringstream s;
        s << mesh.source << ": the part is too thin for dx = " << dx << " near " << format_point(x.row(a).transpose())
          << ": particles " << a << " and " << b << " (at " << format_point(x.row(b).transpose()) << ") are only " << closest / dx
          << " dx apart across it; use dx below about 3x the thickness there";
        throw std::invalid_argument(s.str());
    }
    lap("spacing");
    ParticleSet set(std::move(x), std::move(v), patches.names, mp, mpatch, mn);
    set.mark_normals_oriented();  // check_and_orient wound each shell outward by its signed volume
    lap("assemble");
    r.n_triangles = mesh.n_triangles();
    r.n_feature_edges = 0;
    for (char e : patches.edge_boundary) r.n_feature_edges += e;
    r.boundary_volume_scale = scale;
    summarise_cloud(set, dx, volume, r, closest);
    r.closest[0] = a;
    r.closest[1] = b;
    lap("report");
    return set;
}

ParticleSet read_surface_cloud(const std::string& path, double dx, const SurfaceCloudOptions& options, CloudReport* report) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    SurfaceMesh mesh = read_surface(path, options.scale);
    const double read_s = std::chrono::duration<double>(clock::now() - t0).count();
    ParticleSet set = make_surface_cloud(std::move(mesh), dx, options, report);
    if (report) report->stage_seconds.insert(report->stage_seconds.begin(), {"read", read_s});
    return set;
}

}  // namespace sphheat
