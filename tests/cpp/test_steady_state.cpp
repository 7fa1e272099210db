// conserved_heat_capacities: the left null vector of a singular, non-symmetric rate matrix; and
// LinearSolver: the backward error it stops on, its "auto" chain.
// Truth: on a chain with rates i -> i+1 (a, c) and back (b, d), z^T A = 0 is detailed balance,
// z_1 a = z_2 b and z_2 c = z_3 d, so z is proportional to (b / a, 1, c / d).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphheat/time/linear_solve.hpp"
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
    for (const char* method : {"direct", "bicgstab", "bicgstab_ilut"}) {
        sphheat::SteadyOptions o;
        o.linear_solver = method;
        o.pinned = 2;
        const Eigen::VectorXd z = sphheat::conserved_heat_capacities(m, cap, o);
        // Round-off of a 4 x 4 solve. Measured max abs(A^T z): direct 8.9e-16, bicgstab 6.4e-15,
        // bicgstab_ilut 6.2e-15; abs(sum z - 10) <= 1.8e-15. Bounds 3e-14 and 1e-14: about 5x
        // (round-off figures, not 1.5x).
        EXPECT_NEAR(z.sum(), 10.0, 1e-14) << method;
        EXPECT_GT(z.minCoeff(), 0.0) << method;  // Perron-Frobenius
        EXPECT_LT((m.transpose() * z).cwiseAbs().maxCoeff(), 3e-14) << method;
    }
}

TEST(ConservedHeatCapacities, RefusesBadInputsByName) {
    const auto m = from_dense({{-1.0, 1.0}, {2.0, -2.0}});
    sphheat::SteadyOptions o;
    o.linear_solver = "direct";
    auto message = [&](const Eigen::VectorXd& cap, int pinned) {
        o.pinned = pinned;
        try {
            sphheat::conserved_heat_capacities(m, cap, o);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message(Eigen::VectorXd::Ones(3), 0).find("heat_capacity has 3 values"), std::string::npos);
    EXPECT_NE(message(Eigen::VectorXd::Ones(2), 2).find("pinned particle 2 is not one of the 2"), std::string::npos);
    EXPECT_NE(message(Eigen::VectorXd::Ones(2), -1).find("pinned particle -1"), std::string::npos);
    EXPECT_NE(message(Eigen::Vector2d(0.0, 1.0), 0).find("heat_capacity[0]"), std::string::npos);
    const sphheat::SparseRowMatrix rect(2, 3);
    EXPECT_THROW(sphheat::conserved_heat_capacities(rect, Eigen::VectorXd::Ones(2), o), std::invalid_argument);
}

TEST(ConservedHeatCapacities, SeparateBodiesEachConserveAndOneWayExchangeIsAClearError) {
    sphheat::SteadyOptions o;
    o.linear_solver = "direct";
    // Two separate pairs (two bodies): each conserves its own heat, z per pair scaled to its own
    // capacity. Pair (0, 1): -z_0 + 2 z_1 = 0 and z_0 + z_1 = 2, so z = (4/3, 2/3); pair (2, 3) is
    // symmetric, z = (1, 1).
    const auto two = from_dense({{-1.0, 1.0, 0.0, 0.0}, {2.0, -2.0, 0.0, 0.0}, {0.0, 0.0, -1.0, 1.0}, {0.0, 0.0, 1.0, -1.0}});
    const Eigen::VectorXd z = sphheat::conserved_heat_capacities(two, Eigen::VectorXd::Ones(4), o);
    EXPECT_NEAR(z[0], 4.0 / 3.0, 1e-14);
    EXPECT_NEAR(z[1], 2.0 / 3.0, 1e-14);
    EXPECT_NEAR(z[2], 1.0, 1e-14);
    EXPECT_NEAR(z[3], 1.0, 1e-14);
    // One-way exchange: 0 gains from 1 but never gives back, so the graph is connected but not
    // strongly; column 0 of z^T A = 0 reads -z_0 = 0, so z is zero at particle 0: not positive.
    const auto one_way = from_dense({{-1.0, 1.0, 0.0}, {0.0, -1.0, 1.0}, {0.0, 1.0, -1.0}});
    o.pinned = 1;
    try {
        sphheat::conserved_heat_capacities(one_way, Eigen::VectorXd::Ones(3), o);
        ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("not one connected body"), std::string::npos) << e.what();
    }
}

namespace {

// The 1-D Dirichlet Laplacian of n points (2 on the diagonal, -1 beside), scaled by `scale`.
sphheat::SparseRowMatrix laplacian_1d(int n, double scale) {
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i) {
        t.emplace_back(i, i, 2.0 * scale);
        if (i > 0) t.emplace_back(i, i - 1, -scale);
        if (i + 1 < n) t.emplace_back(i, i + 1, -scale);
    }
    sphheat::SparseRowMatrix a(n, n);
    a.setFromTriplets(t.begin(), t.end());
    return a;
}

}  // namespace

TEST(LinearSolver, BackwardErrorIsTheNormwiseDefinition) {
    // K = [[2, 1], [1, 3]], x = (1, 1), r = (3 + 1e-3, 4): |K x - r|_inf = 1e-3, |K|_inf = 4,
    // |x|_inf = 1, |r|_inf = 4, so 1e-3 / (4 + 4).
    const auto k = from_dense({{2.0, 1.0}, {1.0, 3.0}});
    const Eigen::Vector2d x(1.0, 1.0), r(3.001, 4.0);
    EXPECT_NEAR(sphheat::backward_error(k, 4.0, x, r), 1e-3 / 8.0, 1e-15);
    EXPECT_EQ(sphheat::backward_error(k, 4.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()), 0.0);
    EXPECT_TRUE(std::isinf(sphheat::backward_error(k, 4.0, Eigen::Vector2d(NAN, 0.0), r)));
}

TEST(LinearSolver, EverySolverReachesTheBackwardErrorOnAWideScaledSystem) {
    // Rows scaled by 1e6 (as K's conduction rows against its identity rows at fixed particles):
    // the backward error is scale-aware, so each solver reaches 1e-12. Truth: x = 1.
    const int n = 200;
    const sphheat::SparseRowMatrix k = laplacian_1d(n, 1e6);
    const Eigen::VectorXd x_true = Eigen::VectorXd::Ones(n);
    const Eigen::VectorXd r = k * x_true;
    for (const char* method : {"auto", "bicgstab", "bicgstab_ilut", "direct"}) {
        sphheat::LinearSolver s(method, 1e-12, 5000);
        s.factorise(k, "test");
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        const sphheat::SolveReport rep = s.solve(r, x, "test");
        EXPECT_LE(rep.residual, 1e-12) << method;
        EXPECT_EQ(rep.method, std::string(method) == "auto" ? "bicgstab" : method) << method;
        // Forward error within cond(K) (~1.6e4 for n = 200) times the backward error.
        EXPECT_LT((x - x_true).cwiseAbs().maxCoeff(), 1e-6) << method;
    }
}

TEST(LinearSolver, AutoGoesDownItsChainAndAChosenSolverDoesNot) {
    // One BiCGSTAB iteration cannot solve a 200-point Laplacian: "auto" moves on (ILUT at one
    // iteration neither) to the sparse LU, which reaches 1e-14; "bicgstab" alone fails, naming
    // the backward error; later solves with the same K start where the chain succeeded.
    const int n = 200;
    const sphheat::SparseRowMatrix k = laplacian_1d(n, 1.0);
    const Eigen::VectorXd r = k * Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
    sphheat::LinearSolver chain("auto", 1e-14, 1);
    chain.factorise(k, "test");
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    sphheat::SolveReport rep = chain.solve(r, x, "test");
    EXPECT_EQ(rep.method, "direct");
    EXPECT_LE(rep.residual, 1e-14);
    x.setZero();
    rep = chain.solve(r, x, "test");
    EXPECT_EQ(rep.method, "direct");
    EXPECT_EQ(rep.iterations, 1);  // no BiCGSTAB iteration spent again
    sphheat::LinearSolver alone("bicgstab", 1e-14, 1);
    alone.factorise(k, "test");
    x.setZero();
    try {
        alone.solve(r, x, "the test system");
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("the test system: BiCGSTAB did not converge: backward error"), std::string::npos) << e.what();
    }
    EXPECT_THROW(sphheat::LinearSolver("cg", 1e-12, 10), std::invalid_argument);
}
