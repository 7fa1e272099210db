#include "sphheat/geometry/surface_fill.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sphheat/parallel.hpp"

namespace sphheat {

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
    // Closest point by Voronoi regions (Ericson, Real-Time Collision Detection, 5.1.5).
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return ap.norm();
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return bp.norm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return cp.norm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
    const double denom = 1.0 / (va + vb + vc);
    return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

namespace {

// Buckets in CSR form: items of bucket b are idx[start[b] .. start[b+1]).
struct Buckets {
    std::vector<long> start;
    std::vector<int> idx;
};

template <class ForEachCell>
Buckets bucket(long n_buckets, int n_items, ForEachCell for_each_cell) {
    Buckets b;
    b.start.assign(static_cast<size_t>(n_buckets) + 1, 0);
    for (int t = 0; t < n_items; ++t) for_each_cell(t, [&](long cell) { ++b.start[static_cast<size_t>(cell) + 1]; });
    for (long c = 0; c < n_buckets; ++c) b.start[static_cast<size_t>(c) + 1] += b.start[static_cast<size_t>(c)];
    b.idx.resize(static_cast<size_t>(b.start.back()));
    std::vector<long> fill(b.start.begin(), b.start.end() - 1);
    for (int t = 0; t < n_items; ++t) for_each_cell(t, [&](long cell) { b.idx[static_cast<size_t>(fill[static_cast<size_t>(cell)]++)] = t; });
    return b;
}

}  // namespace

Points fill_surface_interior(const SurfaceMesh& mesh, double dx, double clearance, int threads, const Eigen::Vector3d* origin,
                             const Eigen::Vector3d* box_lo, const Eigen::Vector3d* box_hi) {
    if (!(dx > 0.0) || !std::isfinite(dx)) throw std::invalid_argument("lattice spacing dx must be finite and positive");
    if (!(clearance >= 0.0)) throw std::invalid_argument("clearance must be >= 0");
    Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose();
    Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff().transpose();
    if (box_lo) lo = lo.cwiseMax(*box_lo);
    if (box_hi) hi = hi.cwiseMin(*box_hi);
    if (origin) {
        // The first node of the origin's lattice at or above lo on each axis.
        for (int a = 0; a < 3; ++a) lo[a] = (*origin)[a] + std::ceil((lo[a] - (*origin)[a]) / dx - 1e-9) * dx;
    }
    if ((hi - lo).minCoeff() < 0.0) return Points(0, 3);
    long n[3];
    for (int a = 0; a < 3; ++a) n[a] = static_cast<long>(std::floor((hi[a] - lo[a]) / dx * (1.0 + 1e-12))) + 1;
    if (static_cast<double>(n[0]) * static_cast<double>(n[1]) * static_cast<double>(n[2]) > 2e9) {
        std::ostringstream s;
        s << "interior lattice of " << n[0] << " x " << n[1] << " x " << n[2] << " points at dx = " << dx << " is too large";
        throw std::invalid_argument(s.str());
    }
    const int nt = mesh.n_triangles();
    auto corner = [&](int t, int k) -> Eigen::Vector3d { return mesh.vertices.row(mesh.triangles(t, k)).transpose(); };
    // Lines are moved off the lattice by irrational multiples of 1e-7 dx so that a line through an
    // edge or vertex of the surface (common for parts aligned with the lattice) misses it; the
    // points themselves stay on the lattice and are tested with clearance >> 1e-7 dx.
    const double ox = 0.5772156649015329e-7 * dx, oy = 0.3183098861837907e-7 * dx;
    auto col_range = [&](double mn, double mx, double off, double origin, long count, long& i0, long& i1) {
        i0 = std::max(0L, static_cast<long>(std::ceil((mn - origin - off) / dx)));
        i1 = std::min(count - 1, static_cast<long>(std::floor((mx - origin - off) / dx)));
    };
    const Buckets columns = bucket(n[0] * n[1], nt, [&](int t, auto&& add) {
        double mnx = 1e300, mxx = -1e300, mny = 1e300, mxy = -1e300;
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d p = corner(t, k);
            mnx = std::min(mnx, p[0]), mxx = std::max(mxx, p[0]), mny = std::min(mny, p[1]), mxy = std::max(mxy, p[1]);
        }
        long i0, i1, j0, j1;
        col_range(mnx, mxx, ox, lo[0], n[0], i0, i1);
        col_range(mny, mxy, oy, lo[1], n[1], j0, j1);
        for (long i = i0; i <= i1; ++i)
            for (long j = j0; j <= j1; ++j) add(i * n[1] + j);
    });
    // Narrow band: cells of size dx; a triangle goes into every cell whose box, grown by
    // clearance, it may touch (bounding box test, then the plane's distance to the cell centre).
    const double cell = dx;
    long m[3];
    for (int a = 0; a < 3; ++a) m[a] = static_cast<long>(std::floor((hi[a] - lo[a]) / cell)) + 1;
    const double half_diag = 0.5 * std::sqrt(3.0) * cell;
    const Buckets band = bucket(m[0] * m[1] * m[2], nt, [&](int t, auto&& add) {
        Eigen::Vector3d mn = corner(t, 0), mx = corner(t, 0);
        for (int k = 1; k < 3; ++k) mn = mn.cwiseMin(corner(t, k)), mx = mx.cwiseMax(corner(t, k));
        const Eigen::Vector3d nrm = (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0)).normalized();
        long c0[3], c1[3];
        for (int a = 0; a < 3; ++a) {
            c0[a] = std::max(0L, static_cast<long>(std::floor((mn[a] - clearance - lo[a]) / cell)));
            c1[a] = std::min(m[a] - 1, static_cast<long>(std::floor((mx[a] + clearance - lo[a]) / cell)));
        }
        for (long i = c0[0]; i <= c1[0]; ++i)
            for (long j = c0[1]; j <= c1[1]; ++j)
                for (long k = c0[2]; k <= c1[2]; ++k) {
                    const Eigen::Vector3d centre = lo + cell * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
                    if (std::abs(nrm.dot(centre - corner(t, 0))) <= clearance + half_diag) add((i * m[1] + j) * m[2] + k);
                }
    });
    const long n_lines = n[0] * n[1];
    std::vector<std::vector<double>> line_z(static_cast<size_t>(n_lines));
    const int nthreads = resolve_thread_count(threads);
    (void)nthreads;
#pragma omp parallel num_threads(nthreads)
    {
        std::vector<double> z;
#pragma omp for schedule(dynamic, 64)
        for (long line = 0; line < n_lines; ++line) {
            const long i = line / n[1], j = line % n[1];
            const double px = lo[0] + i * dx + ox, py = lo[1] + j * dx + oy;
            z.clear();
            for (long q = columns.start[static_cast<size_t>(line)]; q < columns.start[static_cast<size_t>(line) + 1]; ++q) {
                const int t = columns.idx[static_cast<size_t>(q)];
                const Eigen::Vector3d a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
                // Signed areas of the xy projection; the line crosses when all three agree in sign.
                const double w0 = (b[0] - px) * (c[1] - py) - (c[0] - px) * (b[1] - py);
                const double w1 = (c[0] - px) * (a[1] - py) - (a[0] - px) * (c[1] - py);
                const double w2 = (a[0] - px) * (b[1] - py) - (b[0] - px) * (a[1] - py);
                const bool pos = w0 > 0 && w1 > 0 && w2 > 0, neg = w0 < 0 && w1 < 0 && w2 < 0;
                if (!pos && !neg) continue;
                const double s = w0 + w1 + w2;
                z.push_back((w0 * a[2] + w1 * b[2] + w2 * c[2]) / s);
            }
            std::sort(z.begin(), z.end());
            std::vector<double>& out = line_z[static_cast<size_t>(line)];
            // An odd count means the line grazed the surface; such a line gets no points.
            if (z.size() % 2 != 0) continue;
            for (size_t q = 0; q + 1 < z.size(); q += 2) {
                const long k0 = std::max(0L, static_cast<long>(std::ceil((z[q] + clearance - lo[2]) / dx)));
                const long k1 = std::min(n[2] - 1, static_cast<long>(std::floor((z[q + 1] - clearance - lo[2]) / dx)));
                for (long k = k0; k <= k1; ++k) {
                    const Eigen::Vector3d p(lo[0] + i * dx, lo[1] + j * dx, lo[2] + k * dx);
                    if (p[2] - z[q] < clearance || z[q + 1] - p[2] < clearance) continue;
                    long ci[3];
                    for (int a = 0; a < 3; ++a) ci[a] = std::clamp(static_cast<long>(std::floor((p[a] - lo[a]) / cell)), 0L, m[a] - 1);
                    const long cid = (ci[0] * m[1] + ci[1]) * m[2] + ci[2];
                    bool keep = true;
                    if (clearance > 0.0)
                    for (long r = band.start[static_cast<size_t>(cid)]; r < band.start[static_cast<size_t>(cid) + 1] && keep; ++r) {
                        const int t = band.idx[static_cast<size_t>(r)];
                        keep = point_triangle_distance(p, corner(t, 0), corner(t, 1), corner(t, 2)) >= clearance;
                    }
                    if (keep) out.push_back(p[2]);
                }
            }
        }
    }
    long total = 0;
    for (const auto& v : line_z) total += static_cast<long>(v.size());
    Points pts(total, 3);
    long r = 0;
    for (long line = 0; line < n_lines; ++line) {
        const long i = line / n[1], j = line % n[1];
        for (double zz : line_z[static_cast<size_t>(line)]) pts.row(r++) << lo[0] + i * dx, lo[1] + j * dx, zz;
    }
    return pts;
}

}  // namespace sphheat
