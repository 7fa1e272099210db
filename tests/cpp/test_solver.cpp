// Truths: classification of the box by face conditions; an insulated body keeps a uniform
// temperature (A 1 = 0); Dirichlet values hold; results are bit-identical for 1 and 2 threads;
// bad input is rejected with a message naming the culprit.
#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "sphheat/geometry/box.hpp"
#include "sphheat/solver.hpp"
#include "sphheat/time/adaptive.hpp"

using namespace sphheat;

namespace {

Solver cube(double dx = 0.25, int threads = 2) {
    return Solver::box({-1, -1, -1}, {1, 1, 1}, dx, 1.5, SolverOptions{"cubic_spline", TypeIINeighbours::known, threads});
}

template <class F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "(no std::invalid_argument thrown)";
}

bool has(const std::string& msg, const std::string& part) { return msg.find(part) != std::string::npos; }

}  // namespace

TEST(Classify, BoxWithConvectionEverywhere) {
    Solver s = cube();
    s.set_convection({"all"}, 1.0, 0.0);
    int count[4] = {0, 0, 0, 0};
    for (auto c : s.classification().cls) ++count[static_cast<int>(c)];
    EXPECT_EQ(count[0], 7 * 7 * 7);
    EXPECT_EQ(count[1], 0);
    EXPECT_EQ(count[2], 6 * 7 * 7);
    EXPECT_EQ(count[3], 12 * 7 + 8);
}

TEST(Classify, DirichletWinsWhereItMeetsAFluxFace) {
    Solver s = cube();
    s.set_flux({"all"}, 1.0);
    s.set_temperature({"z-", "x+"}, 2.0);
    int count[4] = {0, 0, 0, 0};
    for (auto c : s.classification().cls) ++count[static_cast<int>(c)];
    EXPECT_EQ(count[1], 2 * 81 - 9);                // two faces sharing one edge of 9
    EXPECT_EQ(count[2], 4 * 49);                    // the other four faces
    EXPECT_EQ(count[3], 12 * 7 + 8 - (7 * 7 + 6));  // 7 edges and 6 corners touch z- or x+
}

TEST(Solver, InsulatedBodyKeepsUniformTemperature) {
    Solver s = cube();
    s.set_temperature_field(Eigen::VectorXd::Constant(s.n_particles(), 3.5));
    s.advance(0.05, 1e-3);
    // Each step adds dt * A 1 ~ dt * eps / h^2 per unit temperature; 50 steps stay far below 1e-10.
    EXPECT_LT((s.temperature().array() - 3.5).abs().maxCoeff(), 1e-10);
    EXPECT_DOUBLE_EQ(s.time(), 0.05);
}

TEST(Solver, DirichletValuesHold) {
    Solver s = cube();
    s.set_temperature({"x-"}, 5.0);
    s.set_convection({"x+"}, 10.0, -1.0);
    s.set_temperature_field(Eigen::VectorXd::Zero(s.n_particles()));
    s.advance(0.02, 1e-3);
    const auto& cls = s.classification().cls;
    for (int i = 0; i < s.n_particles(); ++i)
        if (cls[i] == ParticleClass::dirichlet) ASSERT_EQ(s.temperature()[i], 5.0) << "particle " << i;
}

TEST(Solver, AdvanceLandsOnTEndWithAShortenedLastStep) {
    Solver s = cube();
    s.set_flux({"all"}, 1.0);
    s.advance(0.0105, 1e-3);
    EXPECT_EQ(s.time(), 0.0105);
    EXPECT_EQ(s.steps_taken(), 11);
    s.advance(0.0105, 1e-3);  // already there: nothing to do
    EXPECT_EQ(s.steps_taken(), 11);
}

TEST(Solver, BitIdenticalForOneAndTwoThreads) {
    Solver a = cube(0.2, 1), b = cube(0.2, 2);
    for (Solver* s : {&a, &b}) {
        s->set_convection({"all"}, 1.0, 0.0);
        s->set_flux({"x+"}, 2.0);
        s->set_temperature_field(Eigen::VectorXd::Ones(s->n_particles()));
        s->advance(0.05, 1e-3);
    }
    ASSERT_EQ(a.temperature().size(), b.temperature().size());
    for (int i = 0; i < a.n_particles(); ++i) ASSERT_EQ(a.temperature()[i], b.temperature()[i]) << "particle " << i;
    EXPECT_EQ(a.stable_dt(), b.stable_dt());
}

TEST(Solver, StableDtIsTwoOverTheSpectralRadius) {
    Solver s = cube();
    s.set_convection({"all"}, 1.0, 0.0);
    const double dt = s.stable_dt();
    // A step a little past the limit is refused; a step below it is taken.
    EXPECT_TRUE(has(error_of([&] { s.advance(1.0, 1.01 * dt); }), "exceeds the forward Euler stability limit"));
    EXPECT_NO_THROW(s.step(0.99 * dt));
}

// The default smoothing length: h = dx under the positive scheme's compact supports, the paper's
// 1.5 dx under fixed supports and the paper and damped schemes; a given h_over_dx always wins.
TEST(Solver, DefaultSmoothingLengthFollowsTheSupport) {
    EXPECT_EQ(default_h_over_dx(Scheme::positive, Support::compact), 1.0);
    EXPECT_EQ(default_h_over_dx(Scheme::positive, Support::fixed), 1.5);
    EXPECT_EQ(default_h_over_dx(Scheme::paper, Support::compact), 1.5);
    EXPECT_EQ(default_h_over_dx(Scheme::damped, Support::compact), 1.5);
    SolverOptions compact, fixed, paper;
    compact.threads = fixed.threads = paper.threads = 1;
    fixed.support = Support::fixed;
    paper.scheme = Scheme::paper;
    const double dx = 0.25;
    EXPECT_DOUBLE_EQ(Solver::box({-1, -1, -1}, {1, 1, 1}, dx).h(), 1.0 * dx);
    EXPECT_DOUBLE_EQ(Solver::box({-1, -1, -1}, {1, 1, 1}, dx, std::nullopt, fixed).h(), 1.5 * dx);
    EXPECT_DOUBLE_EQ(Solver::box({-1, -1, -1}, {1, 1, 1}, dx, std::nullopt, paper).h(), 1.5 * dx);
    EXPECT_DOUBLE_EQ(Solver::box({-1, -1, -1}, {1, 1, 1}, dx, 1.25, compact).h(), 1.25 * dx);
    EXPECT_DOUBLE_EQ(Solver::box({-1, -1, -1}, {1, 1, 1}, dx, 1.25, fixed).h(), 1.25 * dx);
    EXPECT_DOUBLE_EQ(Solver::sphere({0, 0, 0}, 1.0, dx).h(), 1.0 * dx);
    EXPECT_DOUBLE_EQ(Solver::sphere({0, 0, 0}, 1.0, dx, std::nullopt, fixed).h(), 1.5 * dx);
    EXPECT_DOUBLE_EQ(Solver::cylinder({0, 0, 0}, 1.0, 2.0, dx).h(), 1.0 * dx);
    EXPECT_DOUBLE_EQ(Solver::cylinder({0, 0, 0}, 1.0, 2.0, dx, Eigen::Vector3d::UnitZ(), std::nullopt, fixed).h(), 1.5 * dx);
    EXPECT_DOUBLE_EQ(Solver::cylinder({0, 0, 0}, 1.0, 2.0, dx, Eigen::Vector3d::UnitZ(), 2.0, fixed).h(), 2.0 * dx);
    EXPECT_TRUE(has(error_of([] { Solver::box({-1, -1, -1}, {1, 1, 1}, 0.25, NAN); }), "h_over_dx = nan"));
    EXPECT_TRUE(has(error_of([] { Solver::sphere({0, 0, 0}, 1.0, 0.25, -1.0); }), "h_over_dx = -1"));
}

TEST(Errors, BadParametersAreNamed) {
    EXPECT_TRUE(has(error_of([] { Solver::box({-1, -1, -1}, {1, 1, 1}, 0.3); }), "not a whole multiple of dx"));
    EXPECT_TRUE(has(error_of([] { Solver::box({-1, -1, -1}, {1, 1, 1}, -0.25); }), "dx = -0.25"));
    EXPECT_TRUE(has(error_of([] { Solver::box({-1, -1, -1}, {1, 1, 1}, 0.25, 0.0); }), "h_over_dx"));
    Solver s = cube();
    EXPECT_TRUE(has(error_of([&] { s.set_flux({"top"}, 1.0); }), "unknown patch 'top'"));
    EXPECT_TRUE(has(error_of([&] { s.set_convection({"x+"}, -1.0, 0.0); }), "alpha = -1"));
    EXPECT_TRUE(has(error_of([&] { s.set_flux({"x+"}, NAN); }), "non-finite"));
    EXPECT_TRUE(has(error_of([&] { s.advance(1.0, 0.0); }), "dt = 0"));
    EXPECT_TRUE(has(error_of([&] { s.advance(1.0, -1e-3); }), "dt = -0.001"));
    EXPECT_TRUE(has(error_of([&] { s.advance(-1.0, 1e-3); }), "t_end = -1"));
    Eigen::VectorXd t = Eigen::VectorXd::Zero(s.n_particles());
    t[17] = INFINITY;
    EXPECT_TRUE(has(error_of([&] { s.set_temperature_field(t); }), "particle 17"));
}

TEST(Errors, BadParticlesAreNamed) {
    const ParticleSet box = make_box({-1, -1, -1}, {1, 1, 1}, 0.25);
    Points x = box.positions();
    x(42, 1) = NAN;
    EXPECT_TRUE(has(error_of([&] {
                        ParticleSet(x, box.volumes(), box.patch_names(), box.member_particle(), box.member_patch(),
                                    box.member_normal());
                    }),
                    "particle 42"));
    x = box.positions();
    x.row(100) = x.row(101);
    EXPECT_TRUE(has(error_of([&] {
                        Solver(ParticleSet(x, box.volumes(), box.patch_names(), box.member_particle(), box.member_patch(),
                                           box.member_normal()),
                               0.375);
                    }),
                    "particles 100 and 101 coincide"));
    Points nrm = box.member_normal();
    nrm.row(5).setZero();
    const std::string msg = error_of([&] {
        ParticleSet(box.positions(), box.volumes(), box.patch_names(), box.member_particle(), box.member_patch(), nrm);
    });
    EXPECT_TRUE(has(msg, "zero or non-finite normal")) << msg;
    Eigen::VectorXd v = box.volumes();
    v[3] = 0.0;
    EXPECT_TRUE(has(error_of([&] {
                        ParticleSet(box.positions(), v, box.patch_names(), box.member_particle(), box.member_patch(),
                                    box.member_normal());
                    }),
                    "particle 3"));
    EXPECT_TRUE(has(error_of([&] { Solver(make_box({-1, -1, -1}, {1, 1, 1}, 0.25), 0.0); }), "h = 0"));
    // A lone particle far from the rest has no neighbours.
    x = box.positions();
    x.row(0) << 50, 50, 50;
    EXPECT_TRUE(has(error_of([&] {
                        Solver(ParticleSet(x, box.volumes(), box.patch_names(), box.member_particle(), box.member_patch(),
                                           box.member_normal()),
                               0.375);
                    }),
                    "particle 0 at (50, 50, 50) has no neighbour"));
}

// The ladder of adaptive theta steps: rungs 2^(k/4), exact under repetition and doubling, and the
// largest rung not above the input (against a brute-force search over k).
TEST(AdaptiveLadder, RungsAreExactAndTheLargestNotAbove) {
    for (double x : {1e-7, 3.3e-4, 0.001, 0.0625, 0.07, 0.99999999, 1.0, 1.5, 7.0, 1234.5}) {
        const double r = ladder_dt(x);
        double best = 0.0;
        for (int k = -120; k <= 60; ++k) {
            const double c = std::exp2(k / 4.0);
            if (c <= x * (1 + 1e-15)) best = std::max(best, c);
        }
        EXPECT_LE(r, x) << x;
        EXPECT_NEAR(r, best, 1e-14 * best) << x;
        EXPECT_EQ(ladder_dt(r), r) << x;
        EXPECT_EQ(ladder_dt(2.0 * r), 2.0 * r) << x;
        EXPECT_NEAR(std::remainder(4.0 * std::log2(r), 1.0), 0.0, 1e-12) << x;
    }
}

// The theta integrator keeps four factorisations: alternating between four dts factorises each
// once; a fifth evicts the least recently used; results equal a fresh integrator's bit for bit.
TEST(ThetaCache, FourFactorisationsKeptLeastRecentlyUsedDropped) {
    Solver s = cube(0.25, 1);
    s.set_convection({"all"}, 1.0, 0.0);
    SemiDiscrete p = s.semi_discrete();  // a copy: integrators may rewrite varying data (none here)
    IntegratorOptions o;
    o.name = "theta";
    o.linear_solver = "direct";
    auto cached = make_integrator(o);
    Eigen::VectorXd t = Eigen::VectorXd::Ones(p.size());
    const double dts[] = {0.1, 0.05, 0.2, 0.025};
    for (int round = 0; round < 3; ++round)
        for (double dt : dts) {
            Eigen::VectorXd a = t, b = t;
            cached->step(p, 0.0, a, dt);
            auto fresh = make_integrator(o);
            fresh->step(p, 0.0, b, dt);
            ASSERT_TRUE(a == b) << "dt " << dt;
        }
    EXPECT_EQ(cached->stats().factorisations, 4);
    Eigen::VectorXd a = t;
    cached->step(p, 0.0, a, 0.3);   // evicts 0.1, the least recently used
    cached->step(p, 0.0, a, 0.025); // still cached
    EXPECT_EQ(cached->stats().factorisations, 5);
    cached->step(p, 0.0, a, 0.1);
    EXPECT_EQ(cached->stats().factorisations, 6);
}

// Radiation's linearisation about T*: kappa = c0 + c1 T equals eps sigma s (Ta^4 - T^4) at T = T*
// (to round-off) and c1 is its derivative there; added to a convection condition it adds to it.
TEST(Radiation, LinearisationIsExactAtTheExpansionPoint) {
    const double s = 0.05, eps = 0.8, ta = 300.0;
    for (double t : {0.0, 250.0, 300.0, 1000.0, 2500.0}) {
        const FaceCoefficients f = face_coefficients(BoundaryCondition::radiation(eps, ta), 0.0, 0, s, t);
        const double exact = eps * stefan_boltzmann * s * (std::pow(ta, 4) - std::pow(t, 4));
        EXPECT_NEAR(f.c0 + f.c1 * t, exact, 1e-13 * (std::abs(exact) + eps * stefan_boltzmann * s * std::pow(ta, 4)));
        EXPECT_DOUBLE_EQ(f.c1, -4.0 * eps * stefan_boltzmann * s * t * t * t);
        EXPECT_LE(f.c1, 0.0);
        const FaceCoefficients g =
            face_coefficients(BoundaryCondition::convection(15.0, 350.0).with_radiation(eps, ta), 0.0, 0, s, t);
        EXPECT_NEAR(g.c0 + g.c1 * t, exact + 15.0 * s * (350.0 - t), 1e-12 * (std::abs(exact) + 15.0 * s * 350.0 + 1.0));
    }
}

TEST(Radiation, BadInputIsNamed) {
    Solver s = cube();
    EXPECT_NE(error_of([&] { s.set_radiation({"x+"}, 1.5, 300.0); }).find("emissivity = 1.5 on patch 'x+'"), std::string::npos);
    EXPECT_NE(error_of([&] { s.set_radiation({"x+"}, 0.5, 0.0); }).find("patch 'x+'"), std::string::npos);
    Solver paper = Solver::box({-1, -1, -1}, {1, 1, 1}, 0.5, 1.5, SolverOptions{"cubic_spline", TypeIINeighbours::known, 1, Scheme::paper});
    EXPECT_NE(error_of([&] { paper.set_radiation({"x+"}, 0.5, 300.0); }).find("needs scheme 'positive'"), std::string::npos);
}
