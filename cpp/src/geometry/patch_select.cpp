#include "sphheat/geometry/patch_select.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sphheat/geometry/mesh_features.hpp"
#include "sphheat/geometry/surface_mesh.hpp"

namespace sphheat {

namespace {

constexpr double pi = 3.14159265358979323846;

std::string listing(const std::vector<PatchSummary>& patches, const std::vector<int>& ids) {
    std::string out;
    for (int p : ids) {
        const PatchSummary& s = patches[static_cast<size_t>(p)];
        out += (out.empty() ? "" : "; ") + std::string("'") + s.name + "' (centroid " + format_point(s.centroid) + ", normal " +
               format_point(s.normal) + ")";
    }
    return out;
}

}  // namespace

PatchSelector PatchSelector::near(const Eigen::Vector3d& point) {
    if (!point.allFinite()) throw std::invalid_argument("near: the point " + format_point(point) + " must be finite");
    PatchSelector s;
    s.kind = Kind::near;
    s.value = point;
    return s;
}

PatchSelector PatchSelector::normal(const Eigen::Vector3d& direction, double tolerance) {
    if (!direction.allFinite() || direction.norm() == 0.0)
        throw std::invalid_argument("normal: the direction " + format_point(direction) + " must be finite and non-zero");
    if (!(tolerance > 0.0 && tolerance < 180.0))
        throw std::invalid_argument("normal: tolerance = " + format_number(tolerance) + " degrees must be in (0, 180)");
    PatchSelector s;
    s.kind = Kind::normal;
    s.value = direction.normalized();
    s.tolerance = tolerance;
    return s;
}

std::string PatchSelector::describe() const {
    if (kind == Kind::near) return "near " + format_point(value);
    return "normal " + format_point(value) + " within " + format_number(tolerance) + " degrees";
}

std::vector<PatchSummary> surface_patches(const std::string& path, double feature_angle, double scale,
                                          std::vector<std::string>* warnings) {
    SurfaceMesh mesh = read_surface(path, scale);
    std::vector<std::string> local;
    const MeshEdges edges = check_and_orient(mesh, warnings ? *warnings : local);
    const SurfacePatches sp = find_patches(mesh, edges, feature_angle);
    std::vector<PatchSummary> out(sp.names.size());
    std::vector<Eigen::Vector3d> moment(sp.names.size(), Eigen::Vector3d::Zero()), normal(sp.names.size(), Eigen::Vector3d::Zero());
    for (int f = 0; f < mesh.n_triangles(); ++f) {
        const size_t p = static_cast<size_t>(sp.face_patch[static_cast<size_t>(f)]);
        const double a = sp.face_area[f];
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int k = 0; k < 3; ++k) c += mesh.vertices.row(mesh.triangles(f, k)).transpose() / 3.0;
        out[p].area += a;
        out[p].count += 1;
        moment[p] += a * c;
        normal[p] += a * sp.face_normal.row(f).transpose();
    }
    for (size_t p = 0; p < out.size(); ++p) {
        out[p].name = sp.names[p];
        out[p].centroid = out[p].area > 0.0 ? Eigen::Vector3d(moment[p] / out[p].area) : Eigen::Vector3d(Eigen::Vector3d::Zero());
        // A closed patch (a sphere) has a zero mean normal: reported as zero.
        const double len = normal[p].norm();
        out[p].normal = len > 1e-12 * out[p].area ? Eigen::Vector3d(normal[p] / len) : Eigen::Vector3d(Eigen::Vector3d::Zero());
    }
    return out;
}

std::vector<PatchSummary> cloud_patches(const ParticleSet& particles) {
    const size_t np = particles.patch_names().size();
    std::vector<PatchSummary> out(np);
    std::vector<Eigen::Vector3d> sum(np, Eigen::Vector3d::Zero()), nsum(np, Eigen::Vector3d::Zero());
    for (int i = 0; i < particles.size(); ++i)
        for (int k = particles.patch_begin(i); k < particles.patch_begin(i + 1); ++k) {
            const size_t p = static_cast<size_t>(particles.member_patch()[static_cast<size_t>(k)]);
            sum[p] += particles.positions().row(i).transpose();
            nsum[p] += particles.member_normal().row(k).transpose();
            out[p].count += 1;
        }
    for (size_t p = 0; p < np; ++p) {
        out[p].name = particles.patch_names()[p];
        out[p].centroid = out[p].count > 0 ? Eigen::Vector3d(sum[p] / static_cast<double>(out[p].count)) : Eigen::Vector3d(Eigen::Vector3d::Zero());
        const double len = nsum[p].norm();
        out[p].normal = len > 1e-12 * static_cast<double>(out[p].count) ? Eigen::Vector3d(nsum[p] / len) : Eigen::Vector3d(Eigen::Vector3d::Zero());
    }
    return out;
}

int select_patch(const ParticleSet& particles, const PatchSelector& selector) {
    const std::vector<PatchSummary> patches = cloud_patches(particles);
    const std::string what = "patches = { " + selector.describe() + " }";
    std::vector<int> match;
    if (selector.kind == PatchSelector::Kind::normal) {
        const double cos_tol = std::cos(selector.tolerance * pi / 180.0);
        for (size_t p = 0; p < patches.size(); ++p)
            if (patches[p].count > 0 && patches[p].normal.dot(selector.value) >= cos_tol) match.push_back(static_cast<int>(p));
        if (match.empty()) {
            std::vector<int> all;
            for (size_t p = 0; p < patches.size(); ++p)
                if (patches[p].count > 0) all.push_back(static_cast<int>(p));
            throw std::invalid_argument(what + ": no patch has its mean normal within " + format_number(selector.tolerance) +
                                        " degrees; the patches are: " + listing(patches, all));
        }
    } else {
        const Points& x = particles.positions();
        // The nearest boundary particle(s); several memberships there (an edge) are told apart by
        // the distance of the point from each patch's tangent plane.
        double best = std::numeric_limits<double>::infinity();
        for (int i = 0; i < particles.size(); ++i)
            if (particles.patch_count(i) > 0) best = std::min(best, (x.row(i).transpose() - selector.value).norm());
        if (!std::isfinite(best)) throw std::invalid_argument(what + ": the cloud has no boundary particles");
        const double extent = (x.colwise().maxCoeff() - x.colwise().minCoeff()).norm();
        const double tie = 1e-9 * std::max(extent, best);
        std::vector<std::pair<double, int>> candidates;  // (plane distance, patch)
        for (int i = 0; i < particles.size(); ++i) {
            if (particles.patch_count(i) == 0) continue;
            const Eigen::Vector3d d = selector.value - x.row(i).transpose();
            if (d.norm() > best + tie) continue;
            for (int k = particles.patch_begin(i); k < particles.patch_begin(i + 1); ++k)
                candidates.emplace_back(std::abs(Eigen::Vector3d(particles.member_normal().row(k).transpose()).dot(d)), particles.member_patch()[static_cast<size_t>(k)]);
        }
        double plane = std::numeric_limits<double>::infinity();
        for (const auto& c : candidates) plane = std::min(plane, c.first);
        for (const auto& c : candidates)
            if (c.first <= plane + tie && std::find(match.begin(), match.end(), c.second) == match.end()) match.push_back(c.second);
        std::sort(match.begin(), match.end());
    }
    if (match.size() > 1)
        throw std::invalid_argument(what + " matches " + std::to_string(match.size()) + " patches: " + listing(patches, match) +
                                    "; give a point nearer one of them, a narrower tolerance, or the patch's name");
    return match.front();
}

}  // namespace sphheat
