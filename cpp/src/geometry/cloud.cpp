#include "sphheat/geometry/cloud.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sphheat/geometry/point_grid.hpp"

namespace sphheat {

namespace {

std::string num(double v, int precision = 6) { return format_number(v, precision); }

}  // namespace

double volume_resolution(const Shape& shape, double dx) {
    Eigen::Vector3d lower, upper;
    shape.bounds(lower, upper);
    // dx/32 gave relative errors near 3e-5 on the plate with a hole and the pipe at dx = 0.05;
    // the floor of extent/2048 keeps the integral's cost bounded for fine clouds (the cut cells
    // grow as area / resolution^2) at a similar relative error.
    return std::max(dx / 32.0, (upper - lower).maxCoeff() / 2048.0);
}

ShapeCloud make_cloud(const Shape& shape, double dx, const CloudOptions& options) {
    if (!(dx > 0.0) || !std::isfinite(dx)) throw std::invalid_argument("particle spacing dx = " + num(dx) + " must be finite and positive");
    if (!(options.interior_depth > 0.0)) throw std::invalid_argument("interior_depth must be > 0");
    Eigen::Vector3d lower, upper;
    shape.bounds(lower, upper);
    const double extent = (upper - lower).minCoeff();
    if (!(extent > 0.0)) throw std::invalid_argument("the " + shape.describe() + " is empty");
    if (dx > extent) {
        throw std::invalid_argument("dx = " + num(dx) + " is larger than the part: the " + shape.describe() +
                                    " is only " + num(extent) + " across its thinnest axis; reduce dx");
    }
    const std::vector<SurfaceSample> samples = shape.sample_surface(dx);
    const SignedDistance sdf = [&shape](const Eigen::Vector3d& p) { return shape.distance(p); };
    const Lattice lattice = shape.lattice(dx);
    const Points interior = fill_interior(sdf, lattice, options.interior_depth * dx, options.threads);
    if (interior.rows() == 0) {
        throw std::invalid_argument("no lattice node of spacing dx = " + num(dx) + " lies inside the " + shape.describe() +
                                    " deeper than " + num(options.interior_depth) + " dx: the part is too thin; reduce dx");
    }
    const Eigen::Index nb = static_cast<Eigen::Index>(samples.size()), ni = interior.rows();
    Points x(nb + ni, 3);
    for (Eigen::Index k = 0; k < nb; ++k) x.row(k) = samples[static_cast<size_t>(k)].x.transpose();
    x.bottomRows(ni) = interior;
    const double volume = shape.volume(volume_resolution(shape, dx));
    double scale = 1.0;
    const Eigen::VectorXd vb = boundary_volumes(sdf, lattice, interior, x.topRows(nb), volume, 4, options.threads, &scale);
    Eigen::VectorXd v(nb + ni);
    v.head(nb) = vb;
    v.tail(ni).setConstant(lattice.cell_volume());
    // Keep only patches with particles, in their order.
    const std::vector<std::string> all = shape.patch_names();
    std::vector<int> remap(all.size(), -1);
    for (const auto& s : samples)
        for (const auto& m : s.members) remap[static_cast<size_t>(m.patch)] = 0;
    std::vector<std::string> names;
    for (size_t p = 0; p < all.size(); ++p)
        if (remap[p] == 0) {
            remap[p] = static_cast<int>(names.size());
            names.push_back(all[p]);
        }
    std::vector<int> mp, mpatch;
    std::vector<Eigen::Vector3d> nrm;
    std::vector<std::uint8_t> feature(static_cast<size_t>(nb + ni), 255);
    for (Eigen::Index k = 0; k < nb; ++k) {
        const SurfaceSample& s = samples[static_cast<size_t>(k)];
        feature[static_cast<size_t>(k)] = static_cast<std::uint8_t>(s.kind);
        for (const auto& m : s.members) {
            mp.push_back(static_cast<int>(k));
            mpatch.push_back(remap[static_cast<size_t>(m.patch)]);
            nrm.push_back(m.normal);
        }
    }
    Points normals(static_cast<Eigen::Index>(nrm.size()), 3);
    for (size_t k = 0; k < nrm.size(); ++k) normals.row(static_cast<Eigen::Index>(k)) = nrm[k].transpose();
    ShapeCloud c{ParticleSet(std::move(x), std::move(v), names, mp, mpatch, normals), CloudReport{}, std::move(feature)};
    c.particles.mark_normals_oriented();  // the shapes' own outward normals
    c.report = report_cloud(c.particles, dx, volume, shape.volume_is_exact());
    c.report.boundary_volume_scale = scale;
    if (c.report.min_spacing_over_dx < options.min_spacing) {
        const int i = c.report.closest[0], j = c.report.closest[1];
        throw std::invalid_argument("the " + shape.describe() + " is too thin for dx = " + num(dx) + " somewhere: " +
                                    describe_particle(c.particles, i) + " and " + describe_particle(c.particles, j) +
                                    " are only " + num(c.report.min_spacing_over_dx, 3) + " dx apart (a sliver thinner than the spacing, "
                                    "or features closer than dx); reduce dx or thicken the part");
    }
    return c;
}

}  // namespace sphheat
