#include "sphheat/geometry/cloud_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <unordered_map>

namespace sphheat {

double smallest_spacing(const Points& x, double radius, int* first, int* second) {
    const Eigen::Index n = x.rows();
    double best = radius;
    if (n < 2) return best;
    const Eigen::Vector3d lo = x.colwise().minCoeff().transpose();
    auto key = [&](long i, long j, long k) { return (i * 2097152L + j) * 2097152L + k; };
    std::unordered_map<long, std::vector<int>> grid;
    grid.reserve(static_cast<size_t>(n));
    std::vector<std::array<long, 3>> cell(static_cast<size_t>(n));
    for (Eigen::Index p = 0; p < n; ++p) {
        for (int a = 0; a < 3; ++a) cell[static_cast<size_t>(p)][static_cast<size_t>(a)] = static_cast<long>(std::floor((x(p, a) - lo[a]) / radius));
        const auto& c = cell[static_cast<size_t>(p)];
        grid[key(c[0], c[1], c[2])].push_back(static_cast<int>(p));
    }
    for (Eigen::Index p = 0; p < n; ++p) {
        const auto& c = cell[static_cast<size_t>(p)];
        for (long di = -1; di <= 1; ++di)
            for (long dj = -1; dj <= 1; ++dj)
                for (long dk = -1; dk <= 1; ++dk) {
                    const auto it = grid.find(key(c[0] + di, c[1] + dj, c[2] + dk));
                    if (it == grid.end()) continue;
                    for (int q : it->second) {
                        if (q <= p) continue;
                        const double d = (x.row(p) - x.row(q)).norm();
                        if (d < best) {
                            best = d;
                            if (first) *first = static_cast<int>(p);
                            if (second) *second = q;
                        }
                    }
                }
    }
    return best;
}

void summarise_cloud(const ParticleSet& particles, double dx, double exact_volume, CloudReport& r) {
    r.patch_names = particles.patch_names();
    r.n_per_patch.assign(r.patch_names.size(), 0);
    r.n_interior = r.n_face = r.n_edge = r.n_corner = 0;
    for (int p : particles.member_patch()) ++r.n_per_patch[static_cast<size_t>(p)];
    for (int i = 0; i < particles.size(); ++i) {
        const int c = particles.patch_count(i);
        (c == 0 ? r.n_interior : c == 1 ? r.n_face : c == 2 ? r.n_edge : r.n_corner) += 1;
    }
    r.dx = dx;
    r.volume = particles.volumes().sum();
    r.exact_volume = exact_volume;
    r.volume_error = std::abs(r.volume - exact_volume) / exact_volume;
    r.min_spacing_over_dx = smallest_spacing(particles.positions(), dx) / dx;
}

std::string CloudReport::to_string() const {
    std::ostringstream s;
    char buf[160];
    const int n = n_interior + n_face + n_edge + n_corner;
    s << "cloud: " << n << " particles (interior " << n_interior << ", face " << n_face << ", edge " << n_edge << ", corner "
      << n_corner << ")";
    if (n_triangles > 0) s << " from " << n_triangles << " triangles, " << n_feature_edges << " feature edges";
    s << "\n";
    std::snprintf(buf, sizeof buf, "volume %.10g against %.10g exact: relative error %.3g; boundary volume scale %.4g\n", volume,
                  exact_volume, volume_error, boundary_volume_scale);
    s << buf;
    std::snprintf(buf, sizeof buf, "smallest spacing %.4g dx (dx = %.6g)\n", min_spacing_over_dx, dx);
    s << buf;
    s << patch_names.size() << " patches:";
    for (size_t p = 0; p < patch_names.size(); ++p) s << (p ? ", " : " ") << patch_names[p] << " " << n_per_patch[p];
    for (const auto& w : warnings) s << "\nwarning: " << w;
    return s.str();
}

}  // namespace sphheat
