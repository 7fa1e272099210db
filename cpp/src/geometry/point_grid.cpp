#include "sphheat/geometry/point_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sphheat {

PointGrid::PointGrid(const Points& points, double cell) : points_(points), cell_(cell) {
    if (!(cell_ > 0.0) || !std::isfinite(cell_)) throw std::invalid_argument("PointGrid: cell size must be finite and positive");
    const int n = static_cast<int>(points_.rows());
    lower_ = n ? Eigen::Vector3d(points_.colwise().minCoeff().transpose()) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d upper = n ? Eigen::Vector3d(points_.colwise().maxCoeff().transpose()) : Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) {
        const double cells = std::floor((upper[a] - lower_[a]) / cell_) + 1.0;
        // A far-flung point would make the grid huge: cap each axis; queries stay correct since
        // the buckets only clamp, they never drop a point.
        dims_[a] = static_cast<int>(std::min(cells, 1024.0));
    }
    std::vector<long> bucket(static_cast<size_t>(n));
    start_.assign(static_cast<size_t>(dims_.prod()) + 1, 0);
    for (int i = 0; i < n; ++i) {
        const Eigen::Array3i c = cell_of(points_.row(i).transpose());
        bucket[static_cast<size_t>(i)] = key(c[0], c[1], c[2]);
        ++start_[static_cast<size_t>(bucket[static_cast<size_t>(i)]) + 1];
    }
    for (size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
    index_.resize(static_cast<size_t>(n));
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int i = 0; i < n; ++i) index_[static_cast<size_t>(fill[static_cast<size_t>(bucket[static_cast<size_t>(i)])]++)] = i;
}

Eigen::Array3i PointGrid::cell_of(const Eigen::Vector3d& p) const {
    Eigen::Array3i c;
    for (int a = 0; a < 3; ++a) {
        const double f = std::floor((p[a] - lower_[a]) / cell_);
        c[a] = static_cast<int>(std::clamp(f, 0.0, static_cast<double>(dims_[a] - 1)));
    }
    return c;
}

int PointGrid::nearest(const Eigen::Vector3d& p) const {
    if (points_.rows() == 0) return -1;
    const Eigen::Array3i c = cell_of(p);
    int best = -1;
    double best_d2 = std::numeric_limits<double>::infinity();
    const int max_ring = dims_.maxCoeff();
    for (int ring = 0; ring <= max_ring; ++ring) {
        // Every point in ring r+1 or beyond is at least r * cell away (clamping only moves
        // outside points inward, so this bound still holds for them along the clamped axes).
        if (best >= 0 && (ring - 1) * cell_ > 0.0 && std::pow((ring - 1) * cell_, 2) > best_d2) break;
        for (int k = c[2] - ring; k <= c[2] + ring; ++k) {
            if (k < 0 || k >= dims_[2]) continue;
            for (int j = c[1] - ring; j <= c[1] + ring; ++j) {
                if (j < 0 || j >= dims_[1]) continue;
                for (int i = c[0] - ring; i <= c[0] + ring; ++i) {
                    if (i < 0 || i >= dims_[0]) continue;
                    if (std::max({std::abs(i - c[0]), std::abs(j - c[1]), std::abs(k - c[2])}) != ring) continue;
                    const long b = key(i, j, k);
                    for (int q = start_[static_cast<size_t>(b)]; q < start_[static_cast<size_t>(b) + 1]; ++q) {
                        const int idx = index_[static_cast<size_t>(q)];
                        const double d2 = (points_.row(idx).transpose() - p).squaredNorm();
                        if (d2 < best_d2 || (d2 == best_d2 && idx < best)) {
                            best_d2 = d2;
                            best = idx;
                        }
                    }
                }
            }
        }
    }
    return best;
}

void PointGrid::within(const Eigen::Vector3d& p, double radius, std::vector<int>& out) const {
    if (points_.rows() == 0) return;
    const int reach = static_cast<int>(std::ceil(radius / cell_));
    const Eigen::Array3i c = cell_of(p);
    const double r2 = radius * radius;
    for (int k = std::max(0, c[2] - reach); k <= std::min(dims_[2] - 1, c[2] + reach); ++k)
        for (int j = std::max(0, c[1] - reach); j <= std::min(dims_[1] - 1, c[1] + reach); ++j)
            for (int i = std::max(0, c[0] - reach); i <= std::min(dims_[0] - 1, c[0] + reach); ++i) {
                const long b = key(i, j, k);
                for (int q = start_[static_cast<size_t>(b)]; q < start_[static_cast<size_t>(b) + 1]; ++q) {
                    const int idx = index_[static_cast<size_t>(q)];
                    if ((points_.row(idx).transpose() - p).squaredNorm() < r2) out.push_back(idx);
                }
            }
}

}  // namespace sphheat
