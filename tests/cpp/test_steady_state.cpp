// conserved_heat_capacities: the left null vector of a singular, non-symmetric rate matrix.
// Truth: on a chain with rates i -> i+1 (a, c) and back (b, d), z^T A = 0 is detailed balance,
// z_1 a = z_2 b and z_2 c = z_3 d, so z is proportional to (b / a, 1, c / d).
#include <gtest/gtest.h>

#include <vector>

#include "sphheat/time/steady_state.hpp"

namespace {

sphheat::SparseRowMatrix from_dense(const std::vector<std::vector<double>>& m) {
    const int n = static_cast<int>(m.size());
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            if (m[i][j] != 0.0) t.emplace_back(i, j, m[i][j]);
    sphheat::SparseRowMatrix a(n, n);
    a.setFromTriplets(t.begin(), t.end());
    return a;
}

}  // namespace

TEST(ConservedHeatCapacities, ChainIsDetailedBalance) {
    const double a = 1.0, b = 2.0, c = 3.0, d = 4.0;
    const auto m = from_dense({{-a, a, 0.0}, {b, -b - c, c}, {0.0, d, -d}});
    const Eigen::VectorXd cap = Eigen::VectorXd::Ones(3);
    for (const char* method : {"direct", "bicgstab"}) {
        sphheat::SteadyOptions o;
        o.linear_solver = method;
        const Eigen::VectorXd z = sphheat::conserved_heat_capacities(m, cap, o);
        // (2, 1, 0.75) scaled to sum 3: (1.6, 0.8, 0.6); round-off of a 3 x 3 solve.
        EXPECT_NEAR(z[0], 1.6, 1e-12) << method;
        EXPECT_NEAR(z[1], 0.8, 1e-12) << method;
        EXPECT_NEAR(z[2], 0.6, 1e-12) << method;
    }
}

TEST(ConservedHeatCapacities, LeftNullVectorOfAGeneralMatrix) {
    // Non-negative off-diagonal, zero row sums, strongly connected, no detailed balance (the
    // cycle 0 -> 1 -> 2 -> 3 -> 0 is weighted differently each way).
    const auto m = from_dense({{-3.0, 2.0, 0.5, 0.5},
                               {0.25, -1.25, 1.0, 0.0},
                               {1.0, 0.0, -4.0, 3.0},
                               {2.0, 0.5, 0.5, -3.0}});
    Eigen::VectorXd cap(4);
    cap << 1.0, 2.0, 3.0, 4.0;
    sphheat::SteadyOptions o;
    o.linear_solver = "direct";
    o.pinned = 2;
    const Eigen::VectorXd z = sphheat::conserved_heat_capacities(m, cap, o);
    EXPECT_NEAR(z.sum(), 10.0, 1e-12);
    EXPECT_GT(z.minCoeff(), 0.0);  // Perron-Frobenius
    EXPECT_LT((m.transpose() * z).cwiseAbs().maxCoeff(), 1e-12);
}
