// Truths of the forcing hook (time/forcing.hpp): re-evaluated at a stage time, a problem with
// tables equals, bit for bit, the problem assembled from the scalars the tables take at that
// time (flux and ambient in direct_b, alpha in the diagonal of A, Dirichlet values, the source);
// a change of A moves operator_version and constant tables leave it; nothing varying means no
// forcing at all. Piecewise-linear tables: held outside, linear inside, constant exactly.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sphheat/physics/datum.hpp"
#include "sphheat/solver.hpp"
#include "sphheat/time/forcing.hpp"

using namespace sphheat;

namespace {

Solver cube() { return Solver::box({0, 0, 0}, {1, 1, 1}, 0.25); }

void expect_same(const SemiDiscrete& a, const SemiDiscrete& b) {
    ASSERT_EQ(a.direct.nonZeros(), b.direct.nonZeros());
    for (Eigen::Index k = 0; k < a.direct.nonZeros(); ++k) EXPECT_EQ(a.direct.valuePtr()[k], b.direct.valuePtr()[k]) << k;
    for (int i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a.direct_b[i], b.direct_b[i]) << i;
        EXPECT_EQ(a.fixed_value[i], b.fixed_value[i]) << i;
        EXPECT_EQ(a.source[i], b.source[i]) << i;
    }
}

}  // namespace

TEST(Datum, TablesInterpolateAndHold) {
    const Datum d = Datum::table({{0.0, 1.0}, {1.0, 3.0}, {2.0, 3.0}});
    EXPECT_EQ(d.at(-5.0, 0), 1.0);
    EXPECT_EQ(d.at(0.25, 0), 1.5);
    EXPECT_EQ(d.at(1.5, 0), 3.0);
    EXPECT_EQ(d.at(9.0, 0), 3.0);
    const Datum c = Datum::table({{0.0, 0.1}, {1.0, 0.1}});
    for (double t : {0.0, 0.3, 0.7, 2.0}) EXPECT_EQ(c.at(t, 0), 0.1);
    EXPECT_THROW(Datum::table({{0.0, 1.0}, {0.0, 2.0}}), std::invalid_argument);
    EXPECT_THROW(Datum::table({{0.0, NAN}}), std::invalid_argument);
    EXPECT_THROW(Datum::table({}), std::invalid_argument);
}

TEST(Forcing, NoneWhenNothingVaries) {
    Solver s = cube();
    s.set_convection({"all"}, 2.0, 0.5);
    s.set_flux({"x+"}, Datum::per_particle(Eigen::VectorXd::LinSpaced(25, 0.0, 1.0)));
    EXPECT_FALSE(s.semi_discrete().forcing);
}

TEST(Forcing, StageDataEqualTheScalarsOfThatTime) {
    const double t = 0.25;  // the tables below take 0.5, 1.5, 0.75, 2.0 and 3.0 there, exactly
    Solver a = cube(), b = cube();
    a.set_flux({"x+"}, Datum::table({{0.0, 0.0}, {1.0, 2.0}}));
    a.set_convection({"y-", "z+"}, Datum::table({{0.0, 1.0}, {1.0, 3.0}}), Datum::table({{0.0, 0.0}, {0.5, 1.5}}));
    a.set_temperature({"x-"}, Datum::table({{0.0, 2.0}, {1.0, 2.0}}));
    a.set_source(Datum::table({{0.0, 2.0}, {1.0, 6.0}}));
    b.set_flux({"x+"}, 0.5);
    b.set_convection({"y-", "z+"}, 1.5, 0.75);
    b.set_temperature({"x-"}, 2.0);
    b.set_source(3.0);
    SemiDiscrete p = a.semi_discrete();  // shares the forcing
    ASSERT_TRUE(p.forcing);
    EXPECT_TRUE(p.forcing->changes_operator());
    Eigen::VectorXd temp = Eigen::VectorXd::Zero(a.n_particles());
    const unsigned long v0 = p.operator_version;
    at_stage(p, t, temp);
    EXPECT_GT(p.operator_version, v0);
    expect_same(p, b.semi_discrete());
    // The same time again changes nothing in A.
    const unsigned long v1 = p.operator_version;
    at_stage(p, t, temp);
    EXPECT_EQ(p.operator_version, v1);
    for (int i = 0; i < a.n_particles(); ++i)
        if (p.fixed[static_cast<size_t>(i)]) EXPECT_EQ(temp[i], 2.0);
}

TEST(Forcing, ConstantTablesLeaveTheOperator) {
    Solver a = cube(), b = cube();
    a.set_convection({"all"}, Datum::table({{0.0, 2.0}, {1.0, 2.0}}), Datum::table({{0.0, 0.5}, {3.0, 0.5}}));
    b.set_convection({"all"}, 2.0, 0.5);
    SemiDiscrete p = a.semi_discrete();
    Eigen::VectorXd temp = Eigen::VectorXd::Zero(a.n_particles());
    for (double t : {0.0, 0.4, 5.0}) {
        at_stage(p, t, temp);
        EXPECT_EQ(p.operator_version, 0u);
        expect_same(p, b.semi_discrete());
    }
}

TEST(Forcing, AlphaTableNeedsThePositiveScheme) {
    SolverOptions o;
    o.scheme = Scheme::paper;
    Solver s = Solver::box({0, 0, 0}, {1, 1, 1}, 0.25, 1.5, o);
    s.set_convection({"x+"}, Datum::table({{0.0, 1.0}, {1.0, 2.0}}), 0.0);
    try {
        s.semi_discrete();
        FAIL() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("patch 'x+'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("scheme='positive'"), std::string::npos) << e.what();
    }
}
