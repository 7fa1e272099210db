// Truth: the cell-list search returns exactly the pairs that brute force finds (distance strictly
// below the radius), on random clouds with fixed seeds and on degenerate inputs.
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/geometry/box.hpp"

using sphheat::find_neighbours;
using sphheat::find_neighbours_brute_force;
using sphheat::Points;

namespace {

Points random_cloud(int n, double extent, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-extent, extent);
    Points x(n, 3);
    for (int i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) x(i, a) = u(rng);
    return x;
}

void expect_same(const sphheat::NeighbourList& a, const sphheat::NeighbourList& b) {
    ASSERT_EQ(a.offsets, b.offsets);
    ASSERT_EQ(a.indices, b.indices);
}

}  // namespace

TEST(Neighbours, EqualsBruteForceOnRandomClouds) {
    for (unsigned seed : {1u, 2u, 3u}) {
        const Points x = random_cloud(700, 1.0, seed);
        for (double r : {0.05, 0.2, 0.6, 5.0}) expect_same(find_neighbours(x, r, 2), find_neighbours_brute_force(x, r));
    }
}

TEST(Neighbours, EqualsBruteForceOnASparseWideCloud) {
    // Far-apart clusters make the grid coarsen; the result must not change.
    Points x = random_cloud(300, 1.0, 7);
    x.topRows(100).array() += 1e6;
    expect_same(find_neighbours(x, 0.3, 2), find_neighbours_brute_force(x, 0.3));
}

TEST(Neighbours, CoincidentPointsAreNeighbours) {
    Points x(3, 3);
    x << 0, 0, 0, 0, 0, 0, 1, 1, 1;
    const auto nb = find_neighbours(x, 0.5);
    ASSERT_EQ(nb.count(0), 1);
    EXPECT_EQ(nb.indices[0], 1);
    EXPECT_EQ(nb.count(2), 0);
    expect_same(nb, find_neighbours_brute_force(x, 0.5));
}

TEST(Neighbours, PointExactlyAtTheRadiusIsExcluded) {
    Points x(3, 3);
    x << 0, 0, 0, 1.0, 0, 0, 0, 0.75, 0;  // distances 1 (= radius, exactly representable) and 0.75
    const auto nb = find_neighbours(x, 1.0);
    ASSERT_EQ(nb.count(0), 1);
    EXPECT_EQ(nb.indices[0], 2);
    expect_same(nb, find_neighbours_brute_force(x, 1.0));
}

TEST(Neighbours, SinglePointAndBadRadius) {
    Points x = Points::Zero(1, 3);
    EXPECT_EQ(find_neighbours(x, 1.0).count(0), 0);
    EXPECT_THROW(find_neighbours(x, 0.0), std::invalid_argument);
    EXPECT_THROW(find_neighbours(x, -1.0), std::invalid_argument);
    EXPECT_THROW(find_neighbours(x, std::nan("")), std::invalid_argument);
}

TEST(Neighbours, IndependentOfThreadCount) {
    const Points x = random_cloud(2000, 1.0, 11);
    expect_same(find_neighbours(x, 0.15, 1), find_neighbours(x, 0.15, 2));
}

// A lattice has pairs at exactly the search radius (2h = 2 dx, 3 dx): whether each is in depends on
// the rounding of its squared distance, which the cell search must take as brute force does. The
// candidates are gathered per cell, so 1, 2 and 3 threads (other cell schedules) must agree too.
TEST(Neighbours, EqualsBruteForceOnLatticesAtTheRadius) {
    for (const double dx : {0.1, 0.125, 0.25}) {
        const sphheat::ParticleSet box =
            sphheat::make_box(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), dx, sphheat::BoxVolumes::uniform);
        for (const double radius : {2.0 * dx, 3.0 * dx, 4.0 * dx}) {
            const auto oracle = find_neighbours_brute_force(box.positions(), radius);
            for (const int threads : {1, 2, 3}) expect_same(find_neighbours(box.positions(), radius, threads), oracle);
        }
    }
}

// Degenerate grids: a flat lattice (one layer, dims[2] = 1) and a 1-D line (dims[1] = dims[2] = 1),
// radii a whole number of spacings, so that many pairs lie at exactly the radius.
TEST(Neighbours, EqualsBruteForceOnFlatLatticesAndLinesAtTheRadius) {
    for (const double dx : {0.1, 0.125}) {
        const int m = 17;
        Points flat(m * m, 3), line(4 * m, 3);
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < m; ++j) flat.row(i * m + j) << -1.0 + i * dx, 0.5 + j * dx, 0.25;
        for (int i = 0; i < 4 * m; ++i) line.row(i) << 0.25 + i * dx, -0.7, 2.0;
        for (const Points* x : {&flat, &line}) {
            for (const double radius : {1.0 * dx, 2.0 * dx, 3.0 * dx}) {
                const auto oracle = find_neighbours_brute_force(*x, radius);
                if (dx == 0.125) {
                    // Binary spacings: the distance to the k-th neighbour along a row is exactly
                    // k dx, so pairs at the radius exist and are excluded (strict <).
                    int at_radius = 0;
                    for (Eigen::Index i = 0; i < x->rows(); ++i)
                        for (Eigen::Index j = 0; j < x->rows(); ++j)
                            at_radius += (x->row(j) - x->row(i)).squaredNorm() == radius * radius;
                    ASSERT_GT(at_radius, 0);
                }
                for (const int threads : {1, 2, 3}) {
                    SCOPED_TRACE((x == &flat ? "flat, dx " : "line, dx ") + std::to_string(dx) + ", radius " +
                                 std::to_string(radius) + ", " + std::to_string(threads) + " threads");
                    expect_same(find_neighbours(*x, radius, threads), oracle);
                }
            }
        }
    }
}

// Only the flagged particles get lists, the same as brute force gives them; the others none.
TEST(Neighbours, QueryListsEqualBruteForce) {
    const Points x = random_cloud(1500, 1.0, 5);
    // Every third particle (nearly every cell has a queried member), then only the particles of
    // one corner (most cells have none and are skipped before their candidates are gathered).
    std::vector<char> every_third(static_cast<size_t>(x.rows()), 0), corner(static_cast<size_t>(x.rows()), 0);
    for (size_t i = 0; i < every_third.size(); i += 3) every_third[i] = 1;
    int in_corner = 0;
    for (Eigen::Index i = 0; i < x.rows(); ++i) in_corner += corner[static_cast<size_t>(i)] = (x.row(i).array() < -0.6).all();
    ASSERT_GT(in_corner, 0);
    const auto oracle = find_neighbours_brute_force(x, 0.2);
    for (const std::vector<char>* flags : {&every_third, &corner}) {
        for (const int threads : {1, 2}) {
            const std::vector<char>& query = *flags;
            const auto nb = sphheat::find_neighbours_of(x, query, 0.2, threads);
            for (int i = 0; i < static_cast<int>(x.rows()); ++i) {
                if (!query[static_cast<size_t>(i)]) {
                    EXPECT_EQ(nb.count(i), 0) << "particle " << i;
                    continue;
                }
                const std::vector<int> got(nb.indices.begin() + nb.offsets[static_cast<size_t>(i)],
                                           nb.indices.begin() + nb.offsets[static_cast<size_t>(i) + 1]);
                const std::vector<int> want(oracle.indices.begin() + oracle.offsets[static_cast<size_t>(i)],
                                            oracle.indices.begin() + oracle.offsets[static_cast<size_t>(i) + 1]);
                ASSERT_EQ(got, want) << "particle " << i << ", " << threads << " threads";
            }
        }
    }
}
