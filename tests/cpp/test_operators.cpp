// Truths checked here, on the cube, on a jittered cube, and on the cube shifted by 1e3 and
// scaled by 1e-3 and 1e3:
//  - the gradient of a linear field is exact at every particle class (interior, Dirichlet,
//    type I, type II), given consistent kappa = n . grad T at type I particles;
//  - at type I particles n . (G T + K kappa) = kappa for any T and kappa (eq. 8 holds exactly);
//  - the type II interpolation reproduces linear fields (first-order consistency, eqs. 14-16);
//  - constants have zero gradient (rows of the plain gradient sum to zero).
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "sphheat/geometry/box.hpp"
#include "sphheat/solver.hpp"

using namespace sphheat;

namespace {

struct Cloud {
    std::string name;
    double scale;
    double shift;
    bool jitter;
};

// The cube [-1,1]^3 at dx = 0.25 mapped by x -> scale x + shift, optionally jittered by up to
// 0.2 dx along the axes on which the particle is free to move (so face particles stay on their
// faces and edge particles on their edges).
ParticleSet make_cloud(const Cloud& c) {
    const ParticleSet box = make_box({-1, -1, -1}, {1, 1, 1}, 0.25);
    Points x = box.positions();
    if (c.jitter) {
        std::mt19937 rng(12345);
        std::uniform_real_distribution<double> u(-0.05, 0.05);
        for (int i = 0; i < x.rows(); ++i)
            for (int a = 0; a < 3; ++a)
                if (std::abs(std::abs(x(i, a)) - 1.0) > 1e-12) x(i, a) += u(rng);
    }
    x = (c.scale * x).array() + c.shift;
    const Eigen::VectorXd v = box.volumes() * (c.scale * c.scale * c.scale);
    return ParticleSet(x, v, box.patch_names(), box.member_particle(), box.member_patch(), box.member_normal());
}

Solver make_solver(const Cloud& c, TypeIINeighbours type_ii) {
    Solver s(make_cloud(c), 1.5 * 0.25 * c.scale, SolverOptions{"cubic_spline", type_ii, 2});
    // Every class appears: Dirichlet on z-, flux on x+ and y-, convection elsewhere.
    s.set_convection({"all"}, 2.0, 0.5);
    s.set_flux({"x+", "y-"}, 1.5);
    s.set_temperature({"z-"}, 0.3);
    return s;
}

const Cloud clouds[] = {{"cube", 1.0, 0.0, false},
                        {"jittered", 1.0, 0.0, true},
                        {"shifted_1e3", 1.0, 1e3, false},
                        {"scaled_1e-3", 1e-3, 0.0, true},
                        {"scaled_1e3", 1e3, 0.0, true}};

Eigen::VectorXd apply(const VectorOperator& op, const Eigen::VectorXd& f, int d) {
    return op.comp[static_cast<size_t>(d)] * f;
}

}  // namespace

class OnEveryCloud : public ::testing::TestWithParam<std::tuple<int, TypeIINeighbours>> {};

TEST_P(OnEveryCloud, LinearFieldGradientIsExactAtEveryClass) {
    const Cloud& c = clouds[std::get<0>(GetParam())];
    Solver s = make_solver(c, std::get<1>(GetParam()));
    const Points& x = s.particles().positions();
    const Eigen::Vector3d b(3.0, -1.0, 0.5);  // per unit of the scaled length
    const Eigen::VectorXd t = (x * b).array() + 2.0;
    const Eigen::VectorXd kappa = s.constraint_normal() * b;  // consistent: n . grad T
    const auto& g = s.boundary_gradient();
    const auto& cls = s.classification().cls;
    int seen[4] = {0, 0, 0, 0};
    // Round-off: differences T_j - T_i carry errors ~ eps max|T|, multiplied by weights ~ 1/h
    // and summed over ~100 neighbours; 1e3 eps max|T| / h bounds that with room.
    const double tol = 1e3 * 2.2e-16 * t.cwiseAbs().maxCoeff() / s.h() + 1e-13 * b.norm();
    for (int d = 0; d < 3; ++d) {
        const Eigen::VectorXd grad = apply(g.g, t, d) + apply(g.k, kappa, d);
        const Eigen::VectorXd plain = apply(s.plain_gradient(), t, d);
        for (int i = 0; i < s.n_particles(); ++i) {
            ASSERT_NEAR(grad[i], b[d], tol) << c.name << ": " << to_string(cls[i]) << " particle " << i << " component " << d;
            ASSERT_NEAR(plain[i], b[d], tol) << c.name << ": plain gradient at particle " << i;
            if (d == 0) ++seen[static_cast<int>(cls[i])];
        }
    }
    for (int k = 0; k < 4; ++k) EXPECT_GT(seen[k], 0) << "class " << k << " missing from the test cloud";
}

TEST_P(OnEveryCloud, TypeIConditionHoldsExactlyForAnyFieldAndKappa) {
    const Cloud& c = clouds[std::get<0>(GetParam())];
    Solver s = make_solver(c, std::get<1>(GetParam()));
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> u(-1, 1);
    Eigen::VectorXd t(s.n_particles()), kappa(s.n_particles());
    for (int i = 0; i < s.n_particles(); ++i) {
        t[i] = u(rng);
        kappa[i] = u(rng) / c.scale;
    }
    const auto& g = s.boundary_gradient();
    Points grad(s.n_particles(), 3);
    for (int d = 0; d < 3; ++d) grad.col(d) = apply(g.g, t, d) + apply(g.k, kappa, d);
    const Points& n = s.constraint_normal();
    int checked = 0;
    for (int i = 0; i < s.n_particles(); ++i) {
        if (s.classification().cls[i] != ParticleClass::type_i) continue;
        // Round-off of the fitted components (size |grad| ~ |T|/h) in the constraint.
        const double tol = 1e-12 * (grad.row(i).norm() + std::abs(kappa[i]));
        ASSERT_NEAR(n.row(i).dot(grad.row(i)), kappa[i], tol) << c.name << ": type I particle " << i;
        ++checked;
    }
    EXPECT_EQ(checked, 6 * 7 * 7 - 49);  // five faces of 7 x 7 type I particles; z- is Dirichlet
}

TEST_P(OnEveryCloud, TypeIIInterpolationReproducesLinearFields) {
    const Cloud& c = clouds[std::get<0>(GetParam())];
    Solver s = make_solver(c, std::get<1>(GetParam()));
    const SparseRowMatrix p = s.type_ii_interpolation();
    const Points& x = s.particles().positions();
    const Eigen::VectorXd f = (x * Eigen::Vector3d(-2.0, 0.7, 1.3)).array() + 4.0;
    const Eigen::VectorXd pf = p * f;
    int checked = 0;
    for (int i = 0; i < s.n_particles(); ++i) {
        if (s.classification().cls[i] != ParticleClass::type_ii) continue;
        // Round-off in a weighted sum of O(max|f|) values with O(1) weights.
        ASSERT_NEAR(pf[i], f[i], 1e-11 * f.cwiseAbs().maxCoeff()) << c.name << ": type II particle " << i;
        ++checked;
    }
    EXPECT_EQ(checked, 8 * 7 + 4);  // edges and corners not on the Dirichlet face z-
}

TEST_P(OnEveryCloud, ConstantsHaveZeroGradient) {
    const Cloud& c = clouds[std::get<0>(GetParam())];
    Solver s = make_solver(c, std::get<1>(GetParam()));
    const Eigen::VectorXd one = Eigen::VectorXd::Ones(s.n_particles());
    for (int d = 0; d < 3; ++d) {
        // Row sums of weights ~ 1/h each, cancelling to round-off.
        EXPECT_LT(apply(s.plain_gradient(), one, d).cwiseAbs().maxCoeff(), 1e-11 / s.h());
        EXPECT_LT(apply(s.boundary_gradient().g, one, d).cwiseAbs().maxCoeff(), 1e-11 / s.h());
    }
}

INSTANTIATE_TEST_SUITE_P(Clouds, OnEveryCloud,
                         ::testing::Combine(::testing::Range(0, 5),
                                            ::testing::Values(TypeIINeighbours::known, TypeIINeighbours::all)),
                         [](const auto& info) {
                             return clouds[std::get<0>(info.param)].name.substr(0, 8) + "_" +
                                    std::to_string(std::get<0>(info.param)) + "_" + to_string(std::get<1>(info.param));
                         });

TEST(Operators, SharedPatternAcrossComponents) {
    Solver s = make_solver(clouds[1], TypeIINeighbours::known);
    EXPECT_TRUE(s.plain_gradient().shares_pattern());
    EXPECT_TRUE(s.boundary_gradient().g.shares_pattern());
    EXPECT_TRUE(s.semi_discrete().g.shares_pattern());
}

TEST(Operators, KappaEntersOnlyThroughTypeIColumns) {
    Solver s = make_solver(clouds[1], TypeIINeighbours::known);
    const auto& k = s.boundary_gradient().k.comp[0];
    for (int i = 0; i < k.outerSize(); ++i)
        for (SparseRowMatrix::InnerIterator it(k, i); it; ++it)
            ASSERT_EQ(s.classification().cls[static_cast<size_t>(it.col())], ParticleClass::type_i);
}

TEST(Operators, CoplanarCloudNamesTheParticle) {
    // A flat lattice: every moment matrix is singular (no z extent).
    const int m = 6;
    Points x(m * m, 3);
    for (int i = 0; i < m * m; ++i) x.row(i) << (i % m) * 0.1, (i / m) * 0.1, 0.0;
    try {
        Solver s(ParticleSet(x, Eigen::VectorXd::Constant(m * m, 1e-3), {}, {}, {}, Points(0, 3)), 0.15);
        FAIL() << "a coplanar cloud was accepted";
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("particle 0 at (0, 0, 0)"), std::string::npos) << msg;
        EXPECT_NE(msg.find("neighbours"), std::string::npos) << msg;
        EXPECT_NE(msg.find("coplanar"), std::string::npos) << msg;
    }
}
