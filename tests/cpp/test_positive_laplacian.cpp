// Truths of the positive scheme's stencils: non-negative weights and ghosts; the assembled
// operator has non-negative off-diagonal entries and non-positive row sums (Gershgorin discs in
// Re <= 0); the Laplacian of a quadratic with its exact face fluxes is exact at every particle;
// a particle with neighbours on one side only and no boundary membership is rejected by name.
#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "sphheat/geometry/box.hpp"
#include "sphheat/discretisation/positive_laplacian.hpp"
#include "sphheat/time/semi_discrete.hpp"
#include "sphheat/solver.hpp"

using namespace sphheat;

namespace {

Solver cube() {
    SolverOptions o;
    o.scheme = Scheme::positive;
    return Solver::box({-1, -1, -1}, {1, 1, 1}, 0.25, 1.5, o);
}

}  // namespace

TEST(PositiveLaplacian, WeightsAreNonNegativeAndRowsMetzler) {
    Solver s = cube();
    s.set_convection({"all"}, 2.0, 0.5);
    s.set_flux({"x+"}, 1.5);
    s.set_temperature({"z-"}, 0.3);
    const PositiveLaplacian& p = s.positive_stencils();
    for (Eigen::Index k = 0; k < p.weights.nonZeros(); ++k) EXPECT_GE(p.weights.valuePtr()[k], 0.0);
    EXPECT_GE(p.beta.minCoeff(), 0.0);
    EXPECT_LT(p.residual.maxCoeff(), 1e-6);
    const SparseRowMatrix a = assemble_matrix(s.semi_discrete());
    for (int i = 0; i < a.rows(); ++i) {
        double sum = 0.0, diag = 0.0;
        for (SparseRowMatrix::InnerIterator it(a, i); it; ++it) {
            sum += it.value();
            if (it.col() == i) diag = it.value();
            else EXPECT_GE(it.value(), 0.0);
        }
        EXPECT_LE(sum, 1e-12 * std::abs(diag) + 1e-300) << "row " << i;
    }
}

TEST(PositiveLaplacian, QuadraticFieldIsExactAtEveryParticle) {
    // T = |x|^2 / 2: Laplacian 3 and n . grad T = 1 on every face of [-1, 1]^3.
    Solver s = cube();
    s.set_flux({"all"}, 1.0);
    const SemiDiscrete& p = s.semi_discrete();
    const Points& x = s.particles().positions();
    const Eigen::VectorXd t = 0.5 * x.rowwise().squaredNorm();
    const Eigen::VectorXd rate = assemble_matrix(p) * t + assemble_vector(p);
    for (int i = 0; i < rate.size(); ++i) EXPECT_NEAR(rate[i], 3.0, 1e-8) << "particle " << i;
}

TEST(PositiveLaplacian, OneSidedInteriorParticleIsRejectedByName) {
    // A lattice whose x+ face particles lose their boundary membership: their stencils lie on one
    // side, and no non-negative weights can cancel the first moment.
    const ParticleSet box = make_box({-1, -1, -1}, {1, 1, 1}, 0.25);
    std::vector<int> particle, patch;
    std::vector<Eigen::Vector3d> normals;
    const std::vector<int> mp = box.member_particle();
    for (size_t m = 0; m < mp.size(); ++m) {
        if (box.member_patch()[m] == 1) continue;  // drop "x+"
        particle.push_back(mp[m]);
        patch.push_back(box.member_patch()[m]);
        normals.push_back(box.member_normal().row(static_cast<Eigen::Index>(m)).transpose());
    }
    Points nrm(static_cast<Eigen::Index>(normals.size()), 3);
    for (size_t k = 0; k < normals.size(); ++k) nrm.row(static_cast<Eigen::Index>(k)) = normals[k].transpose();
    ParticleSet cut(box.positions(), box.volumes(), box.patch_names(), particle, patch, nrm);
    SolverOptions o;
    o.scheme = Scheme::positive;
    Solver s(std::move(cut), 0.375, o);
    try {
        s.semi_discrete();
        FAIL() << "no error";
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("has no non-negative Laplacian stencil"), std::string::npos) << msg;
        EXPECT_NE(msg.find("particle "), std::string::npos) << msg;
    }
}
