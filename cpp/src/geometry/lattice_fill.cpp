#include "sphheat/geometry/lattice_fill.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sphheat/geometry/point_grid.hpp"
#include "sphheat/parallel.hpp"

namespace sphheat {

Lattice centred_lattice(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double dx) {
    if (!(dx > 0.0) || !std::isfinite(dx)) {
        std::ostringstream s;
        s << "lattice spacing dx = " << dx << " must be finite and positive";
        throw std::invalid_argument(s.str());
    }
    Lattice l;
    l.step = Eigen::Vector3d::Constant(dx);
    const Eigen::Vector3d centre = 0.5 * (lower + upper);
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
        // Nodes at centre + m dx for |m| <= half + 1: one node beyond the box on each side.
        const double half = std::ceil(0.5 * (upper[a] - lower[a]) / dx) + 1.0;
        total *= 2.0 * half + 1.0;
        if (total > 2e9) {
            std::ostringstream s;
            s << "lattice of spacing dx = " << dx << " over the box " << (upper - lower).transpose()
              << " has more than 2e9 nodes; increase dx";
            throw std::invalid_argument(s.str());
        }
        l.count[a] = static_cast<int>(2.0 * half + 1.0);
        l.origin[a] = centre[a] - half * dx;
    }
    return l;
}

Points fill_interior(const SignedDistance& sdf, const Lattice& lattice, double min_depth, int threads) {
    threads = resolve_thread_count(threads);
    const int nk = lattice.count[2];
    std::vector<std::vector<Eigen::Vector3d>> layers(static_cast<size_t>(nk));
#pragma omp parallel for num_threads(threads) schedule(dynamic)
    for (int k = 0; k < nk; ++k) {
        auto& out = layers[static_cast<size_t>(k)];
        for (int j = 0; j < lattice.count[1]; ++j)
            for (int i = 0; i < lattice.count[0]; ++i) {
                const Eigen::Vector3d p = lattice.node(i, j, k);
                if (sdf(p) <= -min_depth) out.push_back(p);
            }
    }
    size_t n = 0;
    for (const auto& l : layers) n += l.size();
    Points x(static_cast<Eigen::Index>(n), 3);
    Eigen::Index r = 0;
    for (const auto& l : layers)
        for (const auto& p : l) x.row(r++) = p.transpose();
    return x;
}

Eigen::VectorXd boundary_volumes(const SignedDistance& sdf, const Lattice& lattice, const Points& interior,
                                 const Points& boundary, double total_volume, int sub, int threads, double* scale) {
    threads = resolve_thread_count(threads);
    const Eigen::Index nb = boundary.rows();
    if (nb == 0) throw std::invalid_argument("boundary_volumes: there are no boundary particles");
    const double cell = lattice.cell_volume();
    const double rest = total_volume - static_cast<double>(interior.rows()) * cell;
    if (!(rest > 0.0)) {
        std::ostringstream s;
        s << "the " << interior.rows() << " interior particles already carry a volume " << interior.rows() * cell
          << " >= the solid's " << total_volume << ": the solid is too thin for the spacing; reduce dx";
        throw std::invalid_argument(s.str());
    }
    const double h = lattice.step.maxCoeff();
    const PointGrid near(boundary, h);
    const PointGrid inner(interior.rows() ? interior : Points(0, 3), h);
    const double half_diag = 0.5 * lattice.step.norm();
    const Eigen::Vector3d sub_step = lattice.step / sub;
    const double sub_volume = cell / (static_cast<double>(sub) * sub * sub);
    const int nk = lattice.count[2];
    // Each layer lists its (boundary particle, volume) shares; they are summed in layer order,
    // so the result does not depend on the thread count.
    std::vector<std::vector<std::pair<int, double>>> shares(static_cast<size_t>(nk));
#pragma omp parallel for num_threads(threads) schedule(dynamic)
    for (int k = 0; k < nk; ++k) {
        auto& out = shares[static_cast<size_t>(k)];
        std::vector<int> hit;
        for (int j = 0; j < lattice.count[1]; ++j)
            for (int i = 0; i < lattice.count[0]; ++i) {
                const Eigen::Vector3d c = lattice.node(i, j, k);
                const double d = sdf(c);
                if (d > half_diag) continue;  // wholly outside
                hit.clear();
                inner.within(c, 1e-9 * h, hit);
                if (!hit.empty()) continue;  // an interior particle's own cell
                const Eigen::Vector3d corner = c - 0.5 * lattice.step;
                for (int c2 = 0; c2 < sub; ++c2)
                    for (int c1 = 0; c1 < sub; ++c1)
                        for (int c0 = 0; c0 < sub; ++c0) {
                            const Eigen::Vector3d q = corner + Eigen::Vector3d((c0 + 0.5) * sub_step[0], (c1 + 0.5) * sub_step[1],
                                                                               (c2 + 0.5) * sub_step[2]);
                            if (sdf(q) < 0.0) out.emplace_back(near.nearest(q), sub_volume);
                        }
            }
    }
    Eigen::VectorXd v = Eigen::VectorXd::Zero(nb);
    for (const auto& layer : shares)
        for (const auto& [b, vol] : layer) v[b] += vol;
    const double mean = v.sum() / static_cast<double>(nb);
    for (Eigen::Index b = 0; b < nb; ++b)
        if (v[b] < 0.1 * mean) v[b] = 0.1 * mean;
    if (scale) *scale = rest / v.sum();
    return v * (rest / v.sum());
}

namespace {

double cube_volume(const SignedDistance& sdf, const Eigen::Vector3d& centre, double side, double resolution) {
    const double d = sdf(centre);
    const double half_diag = 0.5 * std::sqrt(3.0) * side;
    if (d <= -half_diag) return side * side * side;
    if (d >= half_diag) return 0.0;
    if (side <= resolution) return d < 0.0 ? side * side * side : 0.0;
    double v = 0.0;
    const double q = 0.25 * side;
    for (int c = 0; c < 8; ++c)
        v += cube_volume(sdf, centre + Eigen::Vector3d(c & 1 ? q : -q, c & 2 ? q : -q, c & 4 ? q : -q), 0.5 * side, resolution);
    return v;
}

}  // namespace

double integrate_volume(const SignedDistance& sdf, const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                        double resolution, int threads) {
    threads = resolve_thread_count(threads);
    if (!(resolution > 0.0)) throw std::invalid_argument("integrate_volume: resolution must be positive");
    // Top cells: cubes of side top = resolution * 2^m covering the box, about 16 per axis.
    const double extent = (upper - lower).maxCoeff();
    double top = resolution;
    while (top * 16.0 < extent) top *= 2.0;
    Eigen::Array3i n;
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil((upper[a] - lower[a]) / top)));
    const int total = n.prod();
    std::vector<double> part(static_cast<size_t>(total), 0.0);
#pragma omp parallel for num_threads(threads) schedule(dynamic)
    for (int t = 0; t < total; ++t) {
        const int i = t % n[0], j = (t / n[0]) % n[1], k = t / (n[0] * n[1]);
        const Eigen::Vector3d c = lower + top * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        part[static_cast<size_t>(t)] = cube_volume(sdf, c, top, resolution);
    }
    double v = 0.0;
    for (double p : part) v += p;
    return v;
}

}  // namespace sphheat
