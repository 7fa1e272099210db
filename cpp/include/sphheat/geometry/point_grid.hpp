#pragma once
/// \file point_grid.hpp
/// A uniform bucket grid over a fixed point set: nearest-point and within-radius queries in O(1)
/// per query for clouds of roughly even spacing (the geometry stage's own small spatial index).

#include <vector>

#include <Eigen/Core>

#include "sphheat/types.hpp"

namespace sphheat {

/// Buckets of side `cell` over the N x 3 points given on construction (copied). Queries are
/// const and thread-safe.
class PointGrid {
public:
    /// \param points N x 3 positions (finite). \param cell bucket side (> 0, length).
    PointGrid(const Points& points, double cell);
    /// \returns the index of the point nearest to `p` (ties: the lowest index), or -1 for an
    /// empty set.
    int nearest(const Eigen::Vector3d& p) const;
    /// Appends to `out` the indices of the points closer than `radius` to `p`.
    void within(const Eigen::Vector3d& p, double radius, std::vector<int>& out) const;
    /// \returns the points.
    const Points& points() const { return points_; }

private:
    long key(long i, long j, long k) const { return i + dims_[0] * (j + dims_[1] * k); }
    Eigen::Array3i cell_of(const Eigen::Vector3d& p) const;
    Points points_;
    double cell_;
    Eigen::Vector3d lower_;
    Eigen::Array3i dims_;
    std::vector<int> start_;  // CSR over buckets
    std::vector<int> index_;
};

}  // namespace sphheat
