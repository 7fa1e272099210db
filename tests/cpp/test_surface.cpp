// Surface clouds: the point-triangle distance against a brute-force oracle, the interior fill and
// the whole cloud of a 12-triangle cube against the lattice they must reproduce, and the errors of
// bad surfaces.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

#include "sphheat/geometry/bvh.hpp"
#include "sphheat/geometry/mesh_features.hpp"
#include "sphheat/geometry/surface_cloud.hpp"
#include "sphheat/geometry/surface_fill.hpp"

using namespace sphheat;

namespace {

// The 12 outward triangles of [lo, hi]^3 as a corner list (36 x 3).
Points cube_corners(double lo, double hi) {
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    Points c(36, 3);
    int r = 0;
    for (const auto& q : quads)
        for (int t = 1; t <= 2; ++t)
            for (int v : {q[0], q[t], q[t + 1]}) c.row(r++) << ((v & 1) ? hi : lo), ((v & 2) ? hi : lo), ((v & 4) ? hi : lo);
    return c;
}

SurfaceMesh cube_mesh(double lo, double hi, int drop = 0) {
    Points c = cube_corners(lo, hi);
    Points kept = c.bottomRows(36 - 3 * drop);
    return make_surface_mesh(kept, std::vector<int>(static_cast<size_t>(12 - drop), 0), {"cube"}, "cube");
}

}  // namespace

TEST(Surface, PointTriangleDistanceMatchesBruteForce) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 200; ++trial) {
        const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
        const Eigen::Vector3d p(2 * u(rng), 2 * u(rng), 2 * u(rng));
        const double d = point_triangle_distance(p, a, b, c);
        double best = 1e300;
        const int n = 300;
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j) {
                const Eigen::Vector3d q = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
                best = std::min(best, (p - q).norm());
            }
        // The oracle samples the triangle on a grid of step 1/300 of its sides, so it may
        // exceed the true distance by at most about one grid step (sides <= 3.5).
        EXPECT_LE(d, best + 1e-12);
        EXPECT_GE(d, best - 3.5 * 2.0 / n);
    }
}

TEST(Surface, CubeInteriorFillIsTheStrictlyInteriorLattice) {
    const SurfaceMesh m = cube_mesh(-1.0, 1.0);
    const Points x = fill_surface_interior(m, 0.1, 0.05, 2);
    ASSERT_EQ(x.rows(), 19 * 19 * 19);
    EXPECT_LE(x.cwiseAbs().maxCoeff(), 0.9 + 1e-12);
    EXPECT_TRUE((fill_surface_interior(m, 0.1, 0.05, 1) - x).cwiseAbs().maxCoeff() == 0.0);
}

TEST(Surface, CubeCloudHasTheBoxLatticeAndVolume) {
    CloudReport r;
    const ParticleSet p = make_surface_cloud(cube_mesh(0.0, 1.0), 0.125, {}, &r);
    EXPECT_EQ(p.size(), 9 * 9 * 9);
    EXPECT_NEAR(p.volumes().sum(), 1.0, 1e-13);
    EXPECT_EQ(r.n_corner, 8);
    EXPECT_EQ(r.n_edge, 12 * 7);
    EXPECT_EQ(r.n_face, 6 * 49);
    EXPECT_EQ(r.n_interior, 7 * 7 * 7);
    EXPECT_EQ(p.patch_names().size(), 6u);
    EXPECT_NEAR(r.min_spacing_over_dx, 1.0, 1e-12);
}

TEST(Surface, OpenAndInwardSurfaces) {
    SurfaceMesh open = cube_mesh(0.0, 1.0, 1);
    std::vector<std::string> warnings;
    EXPECT_THROW(check_and_orient(open, warnings), std::invalid_argument);
    SurfaceMesh inward = cube_mesh(0.0, 1.0);
    for (int t = 0; t < inward.n_triangles(); ++t) std::swap(inward.triangles(t, 1), inward.triangles(t, 2));
    check_and_orient(inward, warnings);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NEAR(signed_volume(inward), 1.0, 1e-14);
}

namespace {

// Corners of several cubes [lo_k, hi_k]^3, one after the other; `flip` winds cube k inward.
SurfaceMesh cubes_mesh(const std::vector<std::array<double, 2>>& cubes, const std::vector<bool>& flip = {}) {
    Points all(static_cast<Eigen::Index>(36 * cubes.size()), 3);
    for (size_t k = 0; k < cubes.size(); ++k) {
        Points c = cube_corners(cubes[k][0], cubes[k][1]);
        if (k < flip.size() && flip[k])
            for (int t = 0; t < 12; ++t) c.row(3 * t + 1).swap(c.row(3 * t + 2));
        all.middleRows(static_cast<Eigen::Index>(36 * k), 36) = c;
    }
    return make_surface_mesh(all, std::vector<int>(12 * cubes.size(), 0), {"surface"}, "cubes");
}

}  // namespace

TEST(Surface, WeldMergesWithinTheToleranceOnly) {
    // Each corner of a unit cube moved by a different offset; 8 vertices survive when the offsets
    // are below the tolerance (1e-7 of the diagonal sqrt(3)), 36 distinct points when above.
    for (const double offset : {1e-12, 1e-3}) {
        Points c = cube_corners(0.0, 1.0);
        for (Eigen::Index r = 0; r < c.rows(); ++r) c(r, 0) += offset * static_cast<double>(r % 3);
        const SurfaceMesh m = make_surface_mesh(c, std::vector<int>(12, 0), {"cube"}, "cube");
        if (offset < 1e-7) {
            EXPECT_EQ(m.vertices.rows(), 8);
            EXPECT_EQ(m.n_triangles(), 12);
            EXPECT_GT(m.n_welded, 0);
        } else {
            EXPECT_GT(m.vertices.rows(), 8);
            std::vector<std::string> w;
            EXPECT_THROW(check_and_orient(const_cast<SurfaceMesh&>(m), w), std::invalid_argument);
        }
    }
}

TEST(Surface, RepeatedAndZeroAreaTrianglesAreCounted) {
    Points c = cube_corners(0.0, 1.0);
    Points more(36 + 6, 3);
    more.topRows(36) = c;
    more.middleRows(36, 3) = c.topRows(3);                            // a repeat, same sense
    more.row(39) = c.row(0), more.row(40) = c.row(0), more.row(41) = c.row(1);  // zero area
    const SurfaceMesh m = make_surface_mesh(more, std::vector<int>(14, 0), {"cube"}, "cube");
    EXPECT_EQ(m.n_triangles(), 12);
    EXPECT_EQ(m.n_duplicate_dropped, 1);
    EXPECT_EQ(m.n_zero_area_dropped, 1);
}

TEST(Surface, TriangleIntersectionCases) {
    const Eigen::Vector3d a0(0, 0, 0), a1(1, 0, 0), a2(0, 1, 0);
    // Pierces the first triangle.
    EXPECT_TRUE(triangles_intersect(a0, a1, a2, {0.2, 0.2, -1}, {0.2, 0.2, 1}, {0.3, 0.25, 1}));
    // Above it, no contact.
    EXPECT_FALSE(triangles_intersect(a0, a1, a2, {0.2, 0.2, 0.1}, {0.2, 0.3, 1}, {0.3, 0.25, 1}));
    // Beside it in its plane, and overlapping in its plane.
    EXPECT_FALSE(triangles_intersect(a0, a1, a2, {1, 1, 0}, {2, 1, 0}, {1, 2, 0}));
    EXPECT_TRUE(triangles_intersect(a0, a1, a2, {0.1, 0.1, 0}, {2, 0.1, 0}, {0.1, 2, 0}));
    // Crossing like two links of a chain: neither's vertices on the other, sides pierce.
    EXPECT_TRUE(triangles_intersect(a0, a1, a2, {0.25, -0.5, -0.5}, {0.25, 0.5, 0.5}, {0.25, -0.5, 0.5}));
}

TEST(Surface, TriangleIntersectionIsExactNearDegenerateCases) {
    // Two triangles of a part in mm written with 4 decimals, read at scale 1e-3: a vertex of
    // the second lies (to round-off) in the first's plane, on the line of one of its sides but
    // outside that side. In exact rational arithmetic they neither cross nor touch; the
    // floating-point signs called them crossing.
    const double s = 1e-3;
    const Eigen::Vector3d a0(12.6908 * s, 0.5967 * s, 7.1825 * s), a1(13.3264 * s, 0.9306 * s, 7.5164 * s), a2(12.373 * s, 1.4142 * s, 8.0 * s);
    const Eigen::Vector3d b0(14.2797 * s, 1.4142 * s, 8.0 * s), b1(13.8131 * s, 2.1912 * s, 8.0 * s), b2(13.3264 * s, 1.4142 * s, 8.0 * s);
    EXPECT_FALSE(triangles_intersect(a0, a1, a2, b0, b1, b2));
    EXPECT_FALSE(triangles_intersect(b0, b1, b2, a0, a1, a2));
    // Coplanar, touching only where a vertex of one (not its first) lies on a side of the other.
    const Eigen::Vector3d c0(0, 0, 0), c1(1, 0, 0), c2(0, 1, 0);
    EXPECT_TRUE(triangles_intersect(c0, c1, c2, {1, -1, 0}, {0.5, 0, 0}, {0, -1, 0}));
    EXPECT_TRUE(triangles_intersect({1, -1, 0}, {0.5, 0, 0}, {0, -1, 0}, c0, c1, c2));
    // Coplanar, sides overlapping along a segment (collinear), no vertex inside the other.
    EXPECT_TRUE(triangles_intersect(c0, c1, c2, {2, 0, 0}, {0.5, 0, 0}, {1, -1, 0}));
    // Coplanar, the same line but apart along it.
    EXPECT_FALSE(triangles_intersect(c0, c1, c2, {3, 0, 0}, {1.5, 0, 0}, {2, -1, 0}));
    // Tilted plane with coordinates that are not binary fractions: a vertex exactly on the
    // other's side (a midpoint by construction) touches; nudged off by one ulp outward, not.
    const Eigen::Vector3d d0(0.1, 0.2, 0.3), d1(0.7, 0.2, 0.3), d2(0.1, 0.9, 0.3);
    const Eigen::Vector3d mid(0.4, 0.2, 0.3);  // on side d0-d1 (same y and z)
    EXPECT_TRUE(triangles_intersect(d0, d1, d2, {0.4, -0.5, 0.3}, mid, {0.9, -0.5, 0.3}));
    const Eigen::Vector3d off(0.4, std::nextafter(0.2, 0.0), 0.3);
    EXPECT_FALSE(triangles_intersect(d0, d1, d2, {0.4, -0.5, 0.3}, off, {0.9, -0.5, 0.3}));
}

TEST(Surface, NestedCubeIsACavityAndDisjointCubesAreBodies) {
    std::vector<std::string> w;
    // Outer [0, 3], inner [1, 2] written outward: the inner one is a cavity and gets flipped.
    SurfaceMesh nested = cubes_mesh({{0.0, 3.0}, {1.0, 2.0}});
    MeshShells s;
    check_and_orient(nested, w, &s);
    ASSERT_EQ(s.volume.size(), 2u);
    EXPECT_EQ(s.depth[0], 0);
    EXPECT_EQ(s.depth[1], 1);
    EXPECT_EQ(s.parent[1], 0);
    EXPECT_EQ(s.n_bodies, 1);
    EXPECT_NEAR(signed_volume(nested), 27.0 - 1.0, 1e-12);  // exact: 3^3 - 1^3
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("cavity"), std::string::npos);
    // Two cubes apart, one wound inward: two bodies, the second flipped.
    w.clear();
    SurfaceMesh apart = cubes_mesh({{0.0, 1.0}, {2.0, 3.0}}, {false, true});
    check_and_orient(apart, w, &s);
    EXPECT_EQ(s.n_bodies, 2);
    EXPECT_TRUE(s.overlapping.empty());
    EXPECT_NEAR(signed_volume(apart), 2.0, 1e-12);
    ASSERT_EQ(w.size(), 1u);
    // Two overlapping cubes: one body, recorded as overlapping; two with "keep".
    SurfaceMesh over = cubes_mesh({{0.0, 1.0}, {0.5, 1.5}});
    check_and_orient(over, w, &s);
    EXPECT_EQ(s.n_bodies, 1);
    ASSERT_EQ(s.overlapping.size(), 1u);
    SurfaceMesh over_keep = cubes_mesh({{0.0, 1.0}, {0.5, 1.5}});
    check_and_orient(over_keep, w, &s, true);
    EXPECT_EQ(s.n_bodies, 2);
}

TEST(Surface, SelfIntersectingShellIsRefused) {
    // A cube whose top face is pushed through its bottom: vertex 7 of the cube (1, 1, 1) moved to
    // (0.9, 0.9, -0.5), below the bottom face z = 0. The surface is still closed and manifold.
    Points c = cube_corners(0.0, 1.0);
    for (Eigen::Index r = 0; r < c.rows(); ++r)
        if (c(r, 0) == 1.0 && c(r, 1) == 1.0 && c(r, 2) == 1.0) c.row(r) << 0.9, 0.9, -0.5;
    SurfaceMesh m = make_surface_mesh(c, std::vector<int>(12, 0), {"cube"}, "dented");
    std::vector<std::string> w;
    try {
        check_and_orient(m, w);
        FAIL() << "expected the self-intersection error";
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("intersects itself"), std::string::npos) << msg;
        EXPECT_NE(msg.find("triangle "), std::string::npos) << msg;
    }
}

TEST(Surface, BvhPairsMatchBruteForce) {
    // Pairs of overlapping triangle boxes from the tree against all pairs, on 3 cubes.
    const SurfaceMesh m = cubes_mesh({{0.0, 1.0}, {0.5, 1.5}, {3.0, 4.0}});
    const TriangleBvh tree(m);
    std::set<std::pair<int, int>> got, want;
    tree.overlapping_pairs(0.0, [&](int s, int t) { got.insert({s, t}); });
    for (int s = 0; s < m.n_triangles(); ++s)
        for (int t = s + 1; t < m.n_triangles(); ++t) {
            Eigen::Vector3d slo = m.vertices.row(m.triangles(s, 0)).transpose(), shi = slo, tlo = m.vertices.row(m.triangles(t, 0)).transpose(), thi = tlo;
            for (int k = 1; k < 3; ++k) {
                slo = slo.cwiseMin(m.vertices.row(m.triangles(s, k)).transpose()), shi = shi.cwiseMax(m.vertices.row(m.triangles(s, k)).transpose());
                tlo = tlo.cwiseMin(m.vertices.row(m.triangles(t, k)).transpose()), thi = thi.cwiseMax(m.vertices.row(m.triangles(t, k)).transpose());
            }
            if ((slo.array() <= thi.array()).all() && (tlo.array() <= shi.array()).all()) want.insert({s, t});
        }
    EXPECT_EQ(got, want);
    // Ray parity: inside the first cube, outside all.
    EXPECT_EQ(tree.ray_crossings({0.25, 0.25, 0.25}, Eigen::Vector3d(0.5772, 0.3183, 0.7606).normalized()) % 2, 1);
    EXPECT_EQ(tree.ray_crossings({2.5, 2.5, 2.5}, Eigen::Vector3d(0.5772, 0.3183, 0.7606).normalized()) % 2, 0);
}
