#pragma once
/// \file bvh.hpp
/// A bounding-volume hierarchy of triangle boxes: overlapping triangle pairs (self-intersection
/// and shell overlap), ray-parity inside tests and "is any triangle within r" queries.

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "sphheat/geometry/surface_mesh.hpp"

namespace sphheat {

/// A BVH over a subset of a mesh's triangles (median split on the longest axis, 4 triangles a leaf).
class TriangleBvh {
public:
    /// Builds the tree over `triangles` (ids into mesh; all when empty). The mesh must outlive the tree.
    explicit TriangleBvh(const SurfaceMesh& mesh, std::vector<int> triangles = {});

    /// Calls visit(s, t) once for each pair of distinct triangles s < t whose boxes, grown by
    /// `pad`, overlap (serial, in a fixed order).
    void overlapping_pairs(double pad, const std::function<void(int, int)>& visit) const;

    /// \returns the number of triangles crossed by the ray p + s d, s > 0 (odd: p is inside the
    /// closed shell the tree holds, when the ray meets no edge).
    int ray_crossings(const Eigen::Vector3d& p, const Eigen::Vector3d& d) const;

    /// \returns true when some triangle of the tree lies closer than r to p.
    bool any_within(const Eigen::Vector3d& p, double r) const;

    /// \returns the smallest distance from p to the tree's triangles.
    double distance(const Eigen::Vector3d& p) const;

private:
    struct Node {
        Eigen::Vector3d lo, hi;
        int left = -1, right = -1;  // children (internal) or -1
        int begin = 0, end = 0;     // range of order_ (leaf)
    };
    int build(int begin, int end);
    Eigen::Vector3d corner(int t, int k) const;
    const SurfaceMesh& mesh_;
    std::vector<int> order_;
    std::vector<Eigen::Vector3d> tlo_, thi_, centre_;  // per entry of order_ (by triangle position)
    std::vector<Node> nodes_;
};

/// \returns true when triangles (a0, a1, a2) and (b0, b1, b2) share a point (touching counts),
/// by segment-triangle tests of each side against the other triangle (orientation signs of
/// 3x3 determinants) and, for coplanar pairs, 2-D side contacts and containment. The signs are
/// exact (a floating-point filter, then expansion arithmetic near zero), so collinear and
/// coplanar configurations, touching included, are decided exactly for the given doubles.
bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& a2,
                         const Eigen::Vector3d& b0, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2);

}  // namespace sphheat
