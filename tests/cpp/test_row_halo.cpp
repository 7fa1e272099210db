// Truth: brute force. The halo search of a set of rows (find_row_halo) must give every row exactly
// the neighbours that brute force finds on the whole cloud (distance strictly below the radius),
// in increasing global id, and a halo that is exactly the union of those neighbours minus the rows;
// on random clouds with fixed seeds, a lattice with points exactly at the radius, and bad input.
// The assembled rows must equal the whole-cloud operator's bit for bit.
#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/discretisation/row_halo.hpp"
#include "sphheat/solver.hpp"

using namespace sphheat;

namespace {

Points random_cloud(int n, double extent, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-extent, extent);
    Points x(n, 3);
    for (int i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) x(i, a) = u(rng);
    return x;
}

void expect_halo_matches_brute_force(const Points& x, const std::vector<int>& rows, double r) {
    const NeighbourList all = find_neighbours_brute_force(x, r);
    const RowHalo h = find_row_halo(x, rows, r, 2);
    ASSERT_TRUE(std::is_sorted(h.local_to_global.begin(), h.local_to_global.end()));
    std::set<int> expect(rows.begin(), rows.end());
    for (int i : rows)
        for (int p = all.offsets[static_cast<size_t>(i)]; p < all.offsets[static_cast<size_t>(i) + 1]; ++p)
            expect.insert(all.indices[static_cast<size_t>(p)]);
    ASSERT_EQ(std::vector<int>(expect.begin(), expect.end()), h.local_to_global);
    ASSERT_EQ(h.row_local.size(), rows.size());
    for (size_t k = 0; k < rows.size(); ++k) {
        const int l = h.row_local[k];
        ASSERT_EQ(h.local_to_global[static_cast<size_t>(l)], rows[k]);
        ASSERT_TRUE(h.is_row[static_cast<size_t>(l)]);
        std::vector<int> got;
        for (int p = h.neighbours.offsets[static_cast<size_t>(l)]; p < h.neighbours.offsets[static_cast<size_t>(l) + 1]; ++p)
            got.push_back(h.local_to_global[static_cast<size_t>(h.neighbours.indices[static_cast<size_t>(p)])]);
        const std::vector<int> want(all.indices.begin() + all.offsets[static_cast<size_t>(rows[k])],
                                    all.indices.begin() + all.offsets[static_cast<size_t>(rows[k]) + 1]);
        ASSERT_EQ(got, want) << "row " << rows[k];
    }
    for (size_t l = 0; l < h.local_to_global.size(); ++l)
        if (!h.is_row[l]) ASSERT_EQ(h.neighbours.count(static_cast<int>(l)), 0);
}

}  // namespace

TEST(RowHalo, EqualsBruteForceOnRandomClouds) {
    for (unsigned seed : {1u, 2u}) {
        const Points x = random_cloud(600, 1.0, seed);
        std::vector<int> slab, scattered;
        for (int i = 0; i < 600; ++i)
            if (x(i, 0) < -0.3) slab.push_back(i);
        for (int i = 599; i >= 0; i -= 7) scattered.push_back(i);  // decreasing: any order is allowed
        for (double r : {0.1, 0.3, 5.0}) {
            expect_halo_matches_brute_force(x, slab, r);
            expect_halo_matches_brute_force(x, scattered, r);
            expect_halo_matches_brute_force(x, {17}, r);
        }
    }
}

TEST(RowHalo, PointsExactlyAtTheRadiusAreNotNeighbours) {
    // A lattice of spacing 0.25 searched with radius 0.5: the second neighbours along an axis lie
    // exactly at the radius and must be excluded, as in find_neighbours.
    Points x(125, 3);
    int k = 0;
    for (int a = 0; a < 5; ++a)
        for (int b = 0; b < 5; ++b)
            for (int c = 0; c < 5; ++c, ++k) x.row(k) << 0.25 * a, 0.25 * b, 0.25 * c;
    expect_halo_matches_brute_force(x, {62}, 0.5);
    expect_halo_matches_brute_force(x, {0, 1, 2, 3, 4, 5}, 0.5);
}

TEST(RowHalo, FlaggedSearchEqualsTheFullOneOnItsRows) {
    const Points x = random_cloud(500, 1.0, 9);
    std::vector<char> q(500, 0);
    for (int i = 0; i < 500; i += 3) q[static_cast<size_t>(i)] = 1;
    const NeighbourList full = find_neighbours(x, 0.25, 2), part = find_neighbours_of(x, q, 0.25, 1);
    for (int i = 0; i < 500; ++i) {
        if (!q[static_cast<size_t>(i)]) {
            EXPECT_EQ(part.count(i), 0);
            continue;
        }
        const std::vector<int> a(full.indices.begin() + full.offsets[static_cast<size_t>(i)],
                                 full.indices.begin() + full.offsets[static_cast<size_t>(i) + 1]);
        const std::vector<int> b(part.indices.begin() + part.offsets[static_cast<size_t>(i)],
                                 part.indices.begin() + part.offsets[static_cast<size_t>(i) + 1]);
        EXPECT_EQ(a, b);
    }
}

TEST(RowHalo, BadRowsAreRefused) {
    const Points x = random_cloud(20, 1.0, 3);
    EXPECT_THROW(find_row_halo(x, {}, 0.5), std::invalid_argument);
    EXPECT_THROW(find_row_halo(x, {20}, 0.5), std::invalid_argument);
    EXPECT_THROW(find_row_halo(x, {-1}, 0.5), std::invalid_argument);
    EXPECT_THROW(find_row_halo(x, {4, 4}, 0.5), std::invalid_argument);
    EXPECT_THROW(find_row_halo(x, {4}, 0.0), std::invalid_argument);
}

TEST(PositiveRows, SlabsEqualTheWholeOperatorBitForBit) {
    for (Support support : {Support::fixed, Support::compact}) {
        SolverOptions o;
        o.threads = 2;
        o.support = support;
        Solver s = Solver::box(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), 0.25, 1.5, o);
        s.set_convection({"all"}, 1.0, 0.5);
        s.set_flux({"x+"}, 2.0);
        s.set_temperature({"z-"}, 0.3);
        const SemiDiscrete& p = s.semi_discrete();
        const int n = s.n_particles();
        for (int part = 0; part < 3; ++part) {
            std::vector<int> rows;
            for (int i = 0; i < n; ++i) {
                const double x = s.particles().positions()(i, 1);
                if ((part == 0 && x < -0.3) || (part == 1 && x >= -0.3 && x < 0.4) || (part == 2 && x >= 0.4)) rows.push_back(i);
            }
            const PositiveRows r = s.operator_rows(rows);
            ASSERT_EQ(r.a.rows(), static_cast<Eigen::Index>(rows.size()));
            ASSERT_EQ(r.a.cols(), n);
            EXPECT_GT(r.halo, 0);
            EXPECT_LT(r.halo + static_cast<int>(rows.size()), n);  // a slab's halo is not the whole cloud
            for (size_t k = 0; k < rows.size(); ++k) {
                const int i = rows[k];
                const int b0 = p.direct.outerIndexPtr()[i], b1 = p.direct.outerIndexPtr()[i + 1];
                const int l0 = r.a.outerIndexPtr()[k], l1 = r.a.outerIndexPtr()[k + 1];
                ASSERT_EQ(l1 - l0, b1 - b0) << "row " << i;
                for (int q = 0; q < b1 - b0; ++q) {
                    ASSERT_EQ(r.a.innerIndexPtr()[l0 + q], p.direct.innerIndexPtr()[b0 + q]);
                    ASSERT_EQ(r.a.valuePtr()[l0 + q], p.direct.valuePtr()[b0 + q]);  // bit for bit
                }
                ASSERT_EQ(r.b[static_cast<Eigen::Index>(k)], p.direct_b[i]);
            }
        }
    }
}
