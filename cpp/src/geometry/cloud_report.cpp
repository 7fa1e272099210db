#include "sphheat/geometry/cloud_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "sphheat/parallel.hpp"

namespace sphheat {

double smallest_spacing(const Points& x, double radius, int* first, int* second, int threads) {
    const Eigen::Index n = x.rows();
    double best = radius;
    if (n < 2) return best;
    const Eigen::Vector3d lo = x.colwise().minCoeff().transpose(), hi = x.colwise().maxCoeff().transpose();
    // Dense cell list (counting sort); cells grow past `radius` only to keep at most 8e6 of them.
    double cell = radius;
    long m[3];
    for (;;) {
        for (int a = 0; a < 3; ++a) m[a] = static_cast<long>(std::floor((hi[a] - lo[a]) / cell)) + 1;
        if (static_cast<double>(m[0]) * m[1] * m[2] <= 8e6) break;
        cell *= 1.25;
    }
    auto index = [&](Eigen::Index p, int a) {
        return std::clamp(static_cast<long>(std::floor((x(p, a) - lo[a]) / cell)), 0L, m[a] - 1);
    };
    std::vector<long> key(static_cast<size_t>(n));
    std::vector<int> start(static_cast<size_t>(m[0] * m[1] * m[2]) + 1, 0), order(static_cast<size_t>(n));
    for (Eigen::Index p = 0; p < n; ++p) {
        key[static_cast<size_t>(p)] = (index(p, 0) * m[1] + index(p, 1)) * m[2] + index(p, 2);
        ++start[static_cast<size_t>(key[static_cast<size_t>(p)]) + 1];
    }
    for (size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    {
        std::vector<int> fill(start.begin(), start.end() - 1);
        for (Eigen::Index p = 0; p < n; ++p) order[static_cast<size_t>(fill[static_cast<size_t>(key[static_cast<size_t>(p)])]++)] = static_cast<int>(p);
    }
    // Each particle's nearest later neighbour, in parallel; the minimum is then taken serially,
    // so the pair found does not depend on the thread count.
    std::vector<double> near(static_cast<size_t>(n), radius);
    std::vector<int> with(static_cast<size_t>(n), -1);
    const int nthreads = resolve_thread_count(threads);
    (void)nthreads;
#pragma omp parallel for schedule(dynamic, 4096) num_threads(nthreads)
    for (Eigen::Index p = 0; p < n; ++p) {
        const long ci = index(p, 0), cj = index(p, 1), ck = index(p, 2);
        for (long i = std::max(0L, ci - 1); i <= std::min(m[0] - 1, ci + 1); ++i)
            for (long j = std::max(0L, cj - 1); j <= std::min(m[1] - 1, cj + 1); ++j)
                for (long k = std::max(0L, ck - 1); k <= std::min(m[2] - 1, ck + 1); ++k) {
                    const long c = (i * m[1] + j) * m[2] + k;
                    for (int r = start[static_cast<size_t>(c)]; r < start[static_cast<size_t>(c) + 1]; ++r) {
                        const int q = order[static_cast<size_t>(r)];
                        if (q <= p) continue;
                        const double d = (x.row(p) - x.row(q)).norm();
                        if (d < near[static_cast<size_t>(p)] || (d == near[static_cast<size_t>(p)] && q < with[static_cast<size_t>(p)])) {
                            near[static_cast<size_t>(p)] = d;
                            with[static_cast<size_t>(p)] = q;
                        }
                    }
                }
    }
    for (Eigen::Index p = 0; p < n; ++p) {
        if (with[static_cast<size_t>(p)] >= 0 && near[static_cast<size_t>(p)] < best) {
            best = near[static_cast<size_t>(p)];
            if (first) *first = static_cast<int>(p);
            if (second) *second = with[static_cast<size_t>(p)];
        }
    }
    return best;
}

void summarise_cloud(const ParticleSet& particles, double dx, double exact_volume, CloudReport& r, double min_spacing) {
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
    r.volume_error = exact_volume > 0.0 ? std::abs(r.volume - exact_volume) / exact_volume : 0.0;
    // Without a spacing, measure against the spacing a cloud of this many particles has on average.
    const double scale = dx > 0.0 ? dx : std::cbrt(r.volume / std::max(1, particles.size()));
    const double d = min_spacing >= 0.0 ? min_spacing : smallest_spacing(particles.positions(), scale, &r.closest[0], &r.closest[1]);
    r.min_spacing_over_dx = d / scale;
}

CloudReport report_cloud(const ParticleSet& particles, double dx, double exact_volume, bool volume_exact) {
    CloudReport r;
    r.volume_exact = volume_exact;
    summarise_cloud(particles, dx, exact_volume, r);
    return r;
}

std::string CloudReport::to_string() const {
    std::ostringstream s;
    char buf[200];
    const int n = n_interior + n_face + n_edge + n_corner;
    s << "cloud: " << n << " particles (interior " << n_interior << ", face " << n_face << ", edge " << n_edge << ", corner "
      << n_corner << ")";
    if (n_triangles > 0) s << " from " << n_triangles << " triangles, " << n_feature_edges << " feature edges";
    s << "\n";
    if (n_triangles > 0) {
        s << "surface: " << n_shells << (n_shells == 1 ? " shell, " : " shells, ") << n_bodies << (n_bodies == 1 ? " body" : " bodies")
          << "; " << n_welded << " vertices welded, " << n_zero_area_dropped << " zero-area and " << n_duplicate_dropped
          << " repeated triangles dropped";
        if (overlap_volume > 0.0) s << "; overlap volume " << format_number(overlap_volume, 4);
        s << "\n";
    }
    if (exact_volume > 0.0) {
        std::snprintf(buf, sizeof buf, "volume %.10g against %.10g (%s), relative error %.3g; boundary volume scale %.4g\n", volume,
                      exact_volume, volume_exact ? "exact" : "integrated", volume_error, boundary_volume_scale);
    } else {
        std::snprintf(buf, sizeof buf, "volume %.10g (no reference volume)\n", volume);
    }
    s << buf;
    if (dx > 0.0) std::snprintf(buf, sizeof buf, "smallest spacing %.4g dx (dx = %.6g)", min_spacing_over_dx, dx);
    else std::snprintf(buf, sizeof buf, "smallest spacing %.4g of the mean spacing cbrt(V/N)", min_spacing_over_dx);
    s << buf;
    if (closest[0] >= 0) s << ", particles " << closest[0] << " and " << closest[1];
    s << "\n" << patch_names.size() << " patches:";
    for (size_t p = 0; p < patch_names.size(); ++p) s << (p ? ", " : " ") << patch_names[p] << " " << n_per_patch[p];
    for (const auto& w : warnings) s << "\nwarning: " << w;
    return s.str();
}

}  // namespace sphheat
