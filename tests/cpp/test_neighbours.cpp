// Truth: the cell-list search returns exactly the pairs that brute force finds (distance strictly
// below the radius), on random clouds with fixed seeds and on degenerate inputs.
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sphheat/discretisation/neighbours.hpp"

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
