// Surface clouds: the point-triangle distance against a brute-force oracle, the interior fill and
// the whole cloud of a 12-triangle cube against the lattice they must reproduce, and the errors of
// bad surfaces.

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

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
