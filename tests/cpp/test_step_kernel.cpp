// Truths of the fused step kernels (time/step_kernel.hpp). Against the two-pass form they replace
// (apply_rate into a vector, then the update loop, as stepping.cpp and explicit_integrators.cpp
// did before): the same bits for forward Euler, the first stage of Heun / RKL2, Heun's second
// stage and an RKL2 stage, with Dirichlet, flux and convection rows and a source; the same bits
// for 1, 2 and 3 threads (rows split by non-zeros); the same first non-finite row. The float32
// copy: the diagonal lives in the double row sums, a forcing that changes a diagonal refreshes
// it, and a float32 step stays within a bound of the float64 step set from the rounding.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sphheat/physics/datum.hpp"
#include "sphheat/solver.hpp"
#include "sphheat/time/forcing.hpp"
#include "sphheat/time/step_kernel.hpp"

using namespace sphheat;

namespace {

Solver cube(Support support, Storage storage = Storage::float64, bool table = false) {
    SolverOptions o;
    o.support = support;
    o.storage = storage;
    Solver s = Solver::box({0, 0, 0}, {1, 1, 1}, 0.125, 1.5, o);
    s.set_temperature({"x-"}, 0.25);
    s.set_flux({"z-"}, 0.5);
    if (table) s.set_convection({"y+", "z+"}, Datum::table({{0.0, 1.0}, {1.0, 3.0}}), 0.1);
    else s.set_convection({"y+", "z+"}, 2.0, 0.1);
    s.set_source(Eigen::VectorXd::LinSpaced(s.n_particles(), -1.0, 2.0));
    return s;
}

// A smooth field with some structure, different at every particle.
Eigen::VectorXd field(const Solver& s, double phase = 0.0) {
    const Points& x = s.particles().positions();
    Eigen::VectorXd t(x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i)
        t[i] = 1.0 + 0.3 * std::sin(3.0 * x(i, 0) + phase) * std::cos(2.0 * x(i, 1)) + 0.2 * x(i, 2) * x(i, 2);
    return t;
}

Eigen::VectorXd rate(const SemiDiscrete& p, const Eigen::VectorXd& y) {
    Points q(p.size(), 3);
    Eigen::VectorXd tmp(p.size()), out(p.size());
    apply_rate(p, y, q, tmp, out, true);
    return out;
}

void expect_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    ASSERT_EQ(a.size(), b.size());
    int differ = 0;
    for (Eigen::Index i = 0; i < a.size(); ++i) differ += !(a[i] == b[i] && std::signbit(a[i]) == std::signbit(b[i]));
    EXPECT_EQ(differ, 0);
}

}  // namespace

TEST(StepKernel, StorageNames) {
    EXPECT_EQ(to_string(storage_from_string("float32")), "float32");
    EXPECT_EQ(to_string(storage_from_string("float64")), "float64");
    EXPECT_THROW(storage_from_string("half"), std::invalid_argument);
    SolverOptions o;
    o.scheme = Scheme::paper;
    o.storage = Storage::float32;
    EXPECT_THROW(Solver::box({0, 0, 0}, {1, 1, 1}, 0.25, 1.5, o), std::invalid_argument);
}

TEST(StepKernel, SameBitsAsTheTwoPassForm) {
    for (Support support : {Support::fixed, Support::compact}) {
        Solver s = cube(support);
        const SemiDiscrete& p = s.semi_discrete();
        ASSERT_TRUE(has_fused_kernel(p));
        ASSERT_TRUE(p.direct_f.empty());
        const int n = p.size();
        const double dt = 0.5 * s.gershgorin_dt();
        const Eigen::VectorXd y = field(s), y2 = field(s, 0.7), y0 = field(s, 1.3);
        const Eigen::VectorXd r = rate(p, y);
        // Euler
        Eigen::VectorXd ref(n), out(n);
        for (int i = 0; i < n; ++i) ref[i] = p.fixed[static_cast<size_t>(i)] ? p.fixed_value[i] : y[i] + dt * r[i];
        EXPECT_EQ(fused_euler(p, y, out, dt), -1);
        expect_bits(out, ref);
        // First stage: k = f(y), z = y + c k
        const double c = 0.37 * dt;
        Eigen::VectorXd k(n), z(n), zref(n);
        for (int i = 0; i < n; ++i) zref[i] = y[i] + c * r[i];
        fused_rate_update(p, y, k, c, z);
        expect_bits(k, r);
        expect_bits(z, zref);
        // Heun's second stage, from k1 = f(y0), at y
        const Eigen::VectorXd k1 = rate(p, y0);
        Eigen::VectorXd t = y0, tref(n);
        for (int i = 0; i < n; ++i)
            tref[i] = p.fixed[static_cast<size_t>(i)] ? p.fixed_value[i] : y0[i] + 0.5 * dt * (k1[i] + r[i]);
        fused_heun_finish(p, y, k1, dt, t);
        expect_bits(t, tref);
        // An RKL2 stage (coefficients of stage 3 of s = 5)
        const double mu = 1.4, nu = -0.45, mut = 0.17, gat = -0.05;
        Eigen::VectorXd w = y2, wref(n);
        for (int i = 0; i < n; ++i)
            wref[i] = mu * y[i] + nu * y2[i] + (1.0 - mu - nu) * y0[i] + mut * dt * r[i] + gat * dt * k1[i];
        fused_rkl2_stage(p, y, w, y0, k1, mu, nu, mut, gat, dt);
        expect_bits(w, wref);
    }
}

TEST(StepKernel, ThreadCountsGiveTheSameBits) {
    for (Storage storage : {Storage::float64, Storage::float32}) {
        Solver s = cube(Support::compact, storage);
        SemiDiscrete p = s.semi_discrete();
        const Eigen::VectorXd y = field(s);
        const double dt = s.gershgorin_dt();
        Eigen::VectorXd first, first_z, out(p.size()), k(p.size()), z(p.size());
        for (int threads : {1, 2, 3}) {
            p.threads = threads;
            fused_euler(p, y, out, dt);
            fused_rate_update(p, y, k, dt, z);
            if (threads == 1) {
                first = out;
                first_z = z;
            } else {
                expect_bits(out, first);
                expect_bits(z, first_z);
            }
        }
    }
}

TEST(StepKernel, ReportsTheFirstNonFiniteRow) {
    // float64 and float32 storage, 1 to 3 threads (with 2 or 3 threads one thread finds the row
    // and the others report none: the min reduction must pick it).
    for (Storage storage : {Storage::float64, Storage::float32}) {
        Solver s = cube(Support::fixed, storage);
        const SemiDiscrete& p = s.semi_discrete();
        ASSERT_EQ(p.direct_f.empty(), storage == Storage::float64);
        Eigen::VectorXd y = field(s);
        const int bad = p.size() / 2 + 3;
        y[bad] = std::nan("");
        // The rows a NaN at `bad` reaches: free rows whose pattern holds `bad` (0 * NaN is NaN in
        // both storages: the float path's row sum times y_i and its diagonal term 0 * (y_i - y_i)).
        const int* outer = p.direct.outerIndexPtr();
        const int* inner = p.direct.innerIndexPtr();
        int expected = -1;
        for (int i = 0; i < p.size() && expected < 0; ++i) {
            if (p.fixed[static_cast<size_t>(i)]) continue;
            if (i == bad) expected = i;
            for (int k = outer[i]; k < outer[i + 1]; ++k)
                if (inner[k] == bad) expected = i;
        }
        // The same row from the two-pass rate.
        const Eigen::VectorXd r = rate(p, y);
        int from_rate = -1;
        for (int i = 0; i < p.size() && from_rate < 0; ++i)
            if (!p.fixed[static_cast<size_t>(i)] && !std::isfinite(y[i] + r[i])) from_rate = i;
        ASSERT_EQ(expected, from_rate);
        ASSERT_GE(expected, 0);
        ASSERT_LT(expected, bad);  // a neighbour before the NaN itself
        Eigen::VectorXd out(p.size());
        for (int threads : {1, 2, 3}) {
            SemiDiscrete q = p;
            q.threads = threads;
            EXPECT_EQ(fused_euler(q, y, out, 1e-3), expected) << to_string(storage) << ", " << threads << " threads";
        }
    }
}

TEST(StepKernel, RefusesOutputsThatShareStorage) {
    Solver s = cube(Support::fixed);
    SemiDiscrete p = s.semi_discrete();
    Eigen::VectorXd y = field(s), k(p.size()), z(p.size()), t = field(s, 0.5);
    EXPECT_THROW(fused_euler(p, y, y, 1e-3), std::invalid_argument);
    EXPECT_THROW(fused_euler(p, y, p.fixed_value, 1e-3), std::invalid_argument);
    EXPECT_THROW(fused_rate_update(p, y, y, 1e-3, z), std::invalid_argument);
    EXPECT_THROW(fused_rate_update(p, y, k, 1e-3, y), std::invalid_argument);
    EXPECT_THROW(fused_rate_update(p, y, k, 1e-3, k), std::invalid_argument);
    EXPECT_THROW(fused_heun_finish(p, y, k, 1e-3, y), std::invalid_argument);
    EXPECT_THROW(fused_heun_finish(p, y, k, 1e-3, k), std::invalid_argument);
    EXPECT_THROW(fused_rkl2_stage(p, y, y, t, k, 1, 0, 0, 0, 1e-3), std::invalid_argument);
    EXPECT_THROW(fused_rkl2_stage(p, y, t, t, k, 1, 0, 0, 0, 1e-3), std::invalid_argument);
    EXPECT_THROW(fused_rkl2_stage(p, y, k, t, k, 1, 0, 0, 0, 1e-3), std::invalid_argument);
    try {
        fused_heun_finish(p, y, k, 1e-3, k);
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("'t' shares storage with 'k1'"), std::string::npos) << e.what();
    }
    // Read-only inputs may share storage.
    EXPECT_NO_THROW(fused_heun_finish(p, y, y, 1e-3, t));
    EXPECT_NO_THROW(fused_rkl2_stage(p, y, t, y, y, 1, 0, 0, 0, 1e-3));
}

TEST(StepKernel, FloatCopyKeepsTheDiagonalInDouble) {
    Solver s = cube(Support::fixed, Storage::float32, true);
    SemiDiscrete p = s.semi_discrete();
    ASSERT_TRUE(p.forcing);
    auto check = [](const SemiDiscrete& q) {
        const int* outer = q.direct.outerIndexPtr();
        const int* inner = q.direct.innerIndexPtr();
        const double* v = q.direct.valuePtr();
        ASSERT_EQ(q.direct_f.size(), static_cast<size_t>(q.direct.nonZeros()));
        int wrong = 0;
        for (int i = 0; i < q.size(); ++i) {
            double sum = 0.0;
            for (int k = outer[i]; k < outer[i + 1]; ++k) {
                sum += v[k];
                wrong += q.direct_f[static_cast<size_t>(k)] != (inner[k] == i ? 0.0f : static_cast<float>(v[k]));
            }
            wrong += sum != q.direct_row_sum[i];
        }
        EXPECT_EQ(wrong, 0);
    };
    check(p);
    // The alpha table changes A's diagonal at a later stage time: the copy follows.
    const unsigned long before = p.operator_version;
    Eigen::VectorXd t = field(s);
    at_stage(p, 0.5, t);
    EXPECT_GT(p.operator_version, before);
    check(p);
}

TEST(StepKernel, FloatStepStaysNearTheDoubleStep) {
    for (Support support : {Support::fixed, Support::compact}) {
        Solver s64 = cube(support), s32 = cube(support, Storage::float32);
        const SemiDiscrete& p64 = s64.semi_discrete();
        const SemiDiscrete& p32 = s32.semi_discrete();
        const Eigen::VectorXd y = field(s64);
        const double dt = s64.gershgorin_dt();
        Eigen::VectorXd a(p64.size()), b(p64.size());
        fused_euler(p64, y, a, dt);
        fused_euler(p32, y, b, dt);
        // Each off-diagonal a_ij is rounded by at most 2^-24 relative, so a row's step moves by
        // at most dt 2^-24 sum_j abs(a_ij (y_j - y_i)) (plus double round-off).
        const int* outer = p64.direct.outerIndexPtr();
        const int* inner = p64.direct.innerIndexPtr();
        const double* v = p64.direct.valuePtr();
        double worst = 0.0, largest = 0.0;
        for (int i = 0; i < p64.size(); ++i) {
            double diff = 0.0, size = std::abs(y[i]);
            for (int k = outer[i]; k < outer[i + 1]; ++k) {
                diff += std::abs(v[k] * (y[inner[k]] - y[i]));
                size += dt * std::abs(v[k] * y[inner[k]]);
            }
            // The double sums themselves differ in their round-off (at most about 30 eps of the
            // terms' sizes for these rows of at most 125 terms).
            const double bound = dt * std::ldexp(diff, -24) + 30.0 * std::ldexp(size, -52);
            worst = std::max(worst, std::abs(a[i] - b[i]) / bound);
            largest = std::max(largest, std::abs(a[i] - b[i]));
        }
        EXPECT_LE(worst, 1.0);
        EXPECT_GT(largest, 0.0);  // the float copy is really used
    }
}
