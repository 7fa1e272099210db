// Truths of the output path: the factored flux fit equals the fit it replaces to round-off and is
// the same bits for 1 and 2 threads; field files (raw appended VTU) read back exactly, and their
// float32 form equals the double values rounded to float; the background file queue keeps the
// order of its files and reports a failed write.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <thread>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "sphheat/discretisation/stencil_gradient.hpp"
#include "sphheat/io/atomic.hpp"
#include "sphheat/io/file_queue.hpp"
#include "sphheat/io/vtk.hpp"
#include "sphheat/solver.hpp"

using namespace sphheat;

namespace {

// The direct fit, written out as stencil_gradient.hpp states it (moment matrix, its factorisation,
// the condition check and the constraint solve at every call): the reference that the library's
// factored fit is checked against.
constexpr double min_rcond = 1e-8;

double rcond3(const Eigen::Matrix3d& m) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m, Eigen::EigenvaluesOnly);
    const double top = es.eigenvalues().cwiseAbs().maxCoeff();
    return top > 0.0 && std::isfinite(top) ? es.eigenvalues().minCoeff() / top : 0.0;
}

Points reference_stencil_gradient(const StencilContext& ctx, const SparseRowMatrix& weights, const Points& ghost_normal,
                        const Eigen::VectorXd& kappa, const Eigen::VectorXd& t, int threads) {
    const ParticleSet& particles = ctx.particles;
    const int n = particles.size();
    const Eigen::Index m_count = static_cast<Eigen::Index>(particles.member_patch().size());
    if (weights.rows() != n || weights.cols() != n || t.size() != n || ghost_normal.rows() != m_count ||
        kappa.size() != m_count || !weights.isCompressed()) {
        throw std::invalid_argument("reference_stencil_gradient: weights (N x N, compressed), ghost normals (M x 3), kappa (M) and "
                                    "temperatures (N) do not match the particles");
    }
    const Points& x = particles.positions();
    const Eigen::VectorXd& vol = particles.volumes();
    const NeighbourList& nb = ctx.neighbours;
    const int* outer = weights.outerIndexPtr();
    const int* inner = weights.innerIndexPtr();
    const double* val = weights.valuePtr();
    Points out = Points::Zero(n, 3);
    std::vector<int> bad(static_cast<size_t>(n), 0);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads > 0 ? threads : 2)
    for (int i = 0; i < n; ++i) {
        Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
        Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
        const bool stencil = outer[i + 1] > outer[i];
        if (stencil) {
            for (int k = outer[i]; k < outer[i + 1]; ++k) {
                const Eigen::Vector3d r = (x.row(inner[k]) - x.row(i)).transpose();
                m.noalias() += val[k] * r * r.transpose();
                rhs.noalias() += val[k] * (t[inner[k]] - t[i]) * r;
            }
        } else {
            // The paper's plain gradient (eqs. 3-4): kernel weights W_ij V_j over all neighbours.
            for (int p = nb.offsets[static_cast<size_t>(i)]; p < nb.offsets[static_cast<size_t>(i) + 1]; ++p) {
                const int j = nb.indices[static_cast<size_t>(p)];
                const Eigen::Vector3d r = (x.row(j) - x.row(i)).transpose();
                const double w = ctx.kernel.value(r.norm(), ctx.h) * vol[j];
                m.noalias() += w * r * r.transpose();
                rhs.noalias() += w * (t[j] - t[i]) * r;
            }
        }
        // The Cholesky factor's diagonal ratio squared estimates the reciprocal condition (cheaper
        // than an eigen-solve per particle on every output); the eigenvalues decide when it is low.
        const Eigen::LLT<Eigen::Matrix3d> llt(m);
        const Eigen::Vector3d ld = llt.matrixLLT().diagonal();
        const double est = llt.info() == Eigen::Success ? std::pow(ld.minCoeff() / ld.maxCoeff(), 2) : 0.0;
        if (!(est >= 1e3 * min_rcond) && !(rcond3(m) >= min_rcond)) {
            bad[static_cast<size_t>(i)] = 1;
            continue;
        }
        Eigen::Vector3d g = llt.solve(rhs);
        if (stencil) {
            // The face conditions, at most three independent ones.
            Eigen::Matrix3d nmat;
            Eigen::Vector3d kap;
            int c = 0;
            for (int mm = particles.patch_begin(i); mm < particles.patch_begin(i + 1) && c < 3; ++mm) {
                const Eigen::Vector3d nrm = ghost_normal.row(mm).transpose();
                if (nrm.squaredNorm() == 0.0) continue;
                bool parallel = false;
                for (int q = 0; q < c; ++q) parallel = parallel || std::abs(nmat.col(q).dot(nrm)) > 0.9;
                if (parallel) continue;
                nmat.col(c) = nrm;
                kap[c] = kappa[mm];
                ++c;
            }
            if (c > 0) {
                // Fixed-capacity (at most 3 columns) so that no row allocates.
                using Cols = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3>;
                using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
                using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
                const Cols nn = nmat.leftCols(c);
                const Cols minv_n = llt.solve(nn);
                const Small s = nn.transpose() * minv_n;
                const SmallVec lagrange = s.ldlt().solve(SmallVec(kap.head(c) - nn.transpose() * g));
                g += minv_n * lagrange;
            }
        }
        out.row(i) = g.transpose();
    }
    const auto first = std::find(bad.begin(), bad.end(), 1);
    if (first != bad.end()) {
        const int i = static_cast<int>(first - bad.begin());
        throw std::invalid_argument("the flux fit of " + describe_particle(particles, i) +
                                    " is degenerate (its stencil's neighbours are nearly coplanar); increase h");
    }
    return out;
}


Solver cube(int threads, double dx = 0.25) {
    return Solver::box({-1, -1, -1}, {1, 1, 1}, dx, 1.5, SolverOptions{"cubic_spline", TypeIINeighbours::known, threads});
}

Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd v(n);
    for (Eigen::Index i = 0; i < n; ++i) v[i] = u(g);
    return v;
}

// Ghost normals as the solver makes them for an isotropic conductivity: the outward normal of
// every membership of a particle with a stencil (zero rows elsewhere).
Points ghost_normals(Solver& s) {
    const ParticleSet& p = s.particles();
    const SparseRowMatrix& w = s.positive_stencils().weights;
    Points g = Points::Zero(static_cast<Eigen::Index>(p.member_patch().size()), 3);
    for (int i = 0; i < p.size(); ++i) {
        if (w.outerIndexPtr()[i + 1] == w.outerIndexPtr()[i]) continue;
        for (int m = p.patch_begin(i); m < p.patch_begin(i + 1); ++m) g.row(m) = p.member_normal().row(m).normalized();
    }
    return g;
}

struct FitCase {
    const char* name;
    bool dirichlet;  // a temperature face: its particles have no stencil (the plain-gradient rows)
};

class FactoredFlux : public ::testing::TestWithParam<FitCase> {};

}  // namespace

TEST_P(FactoredFlux, EqualsTheFitItReplacesToRoundOff) {
    Solver s = cube(2);
    s.set_convection({"all"}, 1.0, 0.0);
    if (GetParam().dirichlet) s.set_temperature({"x-"}, 2.0);
    const auto kernel = make_kernel(s.options().kernel);
    const StencilContext ctx{s.particles(), s.neighbours(), *kernel, s.h()};
    const SparseRowMatrix& w = s.positive_stencils().weights;
    const Points ghost = ghost_normals(s);
    const Eigen::VectorXd t = random_vector(s.n_particles(), 1);
    const Eigen::VectorXd kappa = random_vector(ghost.rows(), 2);
    const Points reference = reference_stencil_gradient(ctx, w, ghost, kappa, t, 2);
    const StencilGradientFit fit = factor_stencil_gradient(ctx, w, ghost, 2);
    const Points q = apply_stencil_gradient(fit, ctx, w, kappa, t, 2);
    // Round-off only: the largest difference measured is 7.5e-16 (convection) and 2.6e-16
    // (Dirichlet) of the largest component (dx = 0.25, random T and kappa in [-1, 1]); bound
    // 1.2e-15 of it, 1.6x the larger.
    const double scale = reference.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.1);
    EXPECT_LT((q - reference).cwiseAbs().maxCoeff(), 1.2e-15 * scale);
    int plain = 0;
    for (auto f : fit.plain) plain += f;
    if (GetParam().dirichlet) EXPECT_GT(plain, 0);
    else EXPECT_EQ(plain, 0);
    // The same bits for 1 and 2 threads, factors and gradient.
    const StencilGradientFit fit1 = factor_stencil_gradient(ctx, w, ghost, 1);
    const Points q1 = apply_stencil_gradient(fit1, ctx, w, kappa, t, 1);
    EXPECT_TRUE((q1.array() == q.array()).all());
}

INSTANTIATE_TEST_SUITE_P(Cases, FactoredFlux, ::testing::Values(FitCase{"convection", false}, FitCase{"dirichlet", true}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(FactoredFlux, SolverFluxIsExactForALinearField) {
    // T = 1 + x + 2y - z on a cube with the matching fluxes on every face: the fit is exact for
    // linear fields that meet the face conditions, so flux() (lambda grad T, lambda = 1) is g.
    Solver s = cube(2);
    const Eigen::Vector3d g(1.0, 2.0, -1.0);
    // lambda dT/dn = q on a face with outward normal n: q = n . g.
    s.set_flux({"x-"}, -g[0]);
    s.set_flux({"x+"}, g[0]);
    s.set_flux({"y-"}, -g[1]);
    s.set_flux({"y+"}, g[1]);
    s.set_flux({"z-"}, -g[2]);
    s.set_flux({"z+"}, g[2]);
    const Points& x = s.particles().positions();
    s.set_temperature_field((1.0 + (x * g).array()).matrix());
    const Points q = s.flux();
    const Points again = s.flux();  // second call: the cached factors
    EXPECT_TRUE((again.array() == q.array()).all());
    double worst = 0.0;
    for (int i = 0; i < s.n_particles(); ++i) worst = std::max(worst, (q.row(i).transpose() - g).cwiseAbs().maxCoeff());
    // Measured 1.33e-15 (round-off of the fit at dx = 0.25, gradient components of 1-2); bound
    // 2e-15, 1.5x.
    EXPECT_LT(worst, 2e-15);
}

namespace {

std::string temp_dir() {
    const auto d = std::filesystem::temp_directory_path() /
                   ("sphheat_test_output_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d.string();
}

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST(FieldFile, RawAppendedReadsBackExactly) {
    const std::string dir = temp_dir();
    Points x(5, 3);
    x << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.1, 0.2, 0.3;
    // Values whose bytes include '\n', '_' and '<' so that a reader that parses text would fail.
    Eigen::VectorXd t(5), e(5);
    t << 1.0 / 3.0, 10.0, -2.5e-300, 95.0 / 7.0, std::ldexp(1.0, 60);
    e << 0x0A, 0x5F, 0x3C, -0.0, 1e300;
    Points q = Points::Random(5, 3);
    VtuFields f;
    f.scalars.emplace_back("T", &t);
    f.scalars.emplace_back("error", &e);
    f.vectors.emplace_back("q", &q);
    f.labels.emplace_back("class", std::vector<std::uint8_t>{0, 1, 2, 3, 10});
    f.field_values.emplace_back("sphheat_step", "Int64", "7");
    const std::string doc = vtu_document(x, f, 0.125);
    EXPECT_NE(doc.find("<AppendedData encoding=\"raw\">"), std::string::npos);
    EXPECT_NE(doc.find("header_type=\"UInt64\""), std::string::npos);
    EXPECT_EQ(doc.find("format=\"binary\""), std::string::npos);
    const std::string path = dir + "/f.vtu";
    write_file_atomically(path, doc);
    const VtuPoints r = read_vtu_points(path);
    EXPECT_TRUE((r.positions.array() == x.array()).all());
    ASSERT_NE(r.scalar("T"), nullptr);
    EXPECT_TRUE((r.scalar("T")->array() == t.array()).all());
    EXPECT_TRUE((r.scalar("error")->array() == e.array()).all());
    ASSERT_NE(r.vector("q"), nullptr);
    EXPECT_TRUE((r.vector("q")->array() == q.array()).all());
    ASSERT_NE(r.scalar("class"), nullptr);
    EXPECT_EQ((*r.scalar("class"))[4], 10.0);
    ASSERT_NE(r.field_value("sphheat_step"), nullptr);
    EXPECT_EQ(r.field_value("sphheat_step")->at(0), "7");
    std::filesystem::remove_all(dir);
}

TEST(FieldFile, Float32IsTheDoubleRoundedAndKeepsTDouble) {
    const std::string dir = temp_dir();
    const Points x = Points::Random(50, 3);
    const Eigen::VectorXd t = Eigen::VectorXd::Random(50), ex = Eigen::VectorXd::Random(50);
    const Points q = Points::Random(50, 3);
    VtuFields f;
    f.scalars.emplace_back("T", &t);
    f.scalars.emplace_back("T_exact", &ex);
    f.vectors.emplace_back("q", &q);
    f.keep_double.push_back("T");
    const VtuGeometry g64 = vtu_geometry(x), g32 = vtu_geometry(x, VtuPrecision::float32);
    const std::string d64 = vtu_document(g64, f, 0.5), d32 = vtu_document(g32, f, 0.5);
    EXPECT_LT(d32.size(), d64.size());
    EXPECT_NE(d32.find("type=\"Float64\" Name=\"T\""), std::string::npos);
    EXPECT_NE(d32.find("type=\"Float32\" Name=\"T_exact\""), std::string::npos);
    write_file_atomically(dir + "/a.vtu", d32);
    const VtuPoints r = read_vtu_points(dir + "/a.vtu");
    EXPECT_TRUE((r.scalar("T")->array() == t.array()).all());
    for (int i = 0; i < 50; ++i) {
        EXPECT_EQ((*r.scalar("T_exact"))[i], static_cast<double>(static_cast<float>(ex[i])));
        // Float precision: within half an ulp of float, 2^-24 relative.
        EXPECT_LE(std::abs((*r.scalar("T_exact"))[i] - ex[i]), std::ldexp(std::abs(ex[i]), -24));
        for (int d = 0; d < 3; ++d) {
            EXPECT_EQ((*r.vector("q"))(i, d), static_cast<double>(static_cast<float>(q(i, d))));
            EXPECT_EQ(r.positions(i, d), static_cast<double>(static_cast<float>(x(i, d))));
        }
    }
    std::filesystem::remove_all(dir);
}

TEST(FileQueue, WritesInOrderAndReportsAFailure) {
    const std::string dir = temp_dir();
    {
        FileQueue q(2);
        for (int k = 0; k < 20; ++k) q.write(dir + "/log", std::string("line ") + std::to_string(k));
        q.write(dir + "/made", std::function<std::string()>([] { return std::string("made on the writer thread"); }));
        q.drain();
        EXPECT_EQ(slurp(dir + "/log"), "line 19");  // the last of the queue landed last
        EXPECT_EQ(slurp(dir + "/made"), "made on the writer thread");
        try {
            // The failure surfaces on the next write (if it has happened by then) or on drain.
            q.write(dir + "/no/such/folder/file", std::string("x"));
            q.write(dir + "/after", std::string("dropped"));
            q.drain();
            ADD_FAILURE() << "no error from a write into a missing folder";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("no/such/folder"), std::string::npos) << e.what();
        }
        EXPECT_FALSE(std::filesystem::exists(dir + "/after"));  // what followed the failure is not written
        q.write(dir + "/later", std::string("ok"));  // the queue goes on after a reported failure
        q.drain();
        EXPECT_EQ(slurp(dir + "/later"), "ok");
        // check() reports a failure without waiting for more work: poll until the writer has
        // taken the job (it fails on the writer thread), as a run does after every step.
        q.write(dir + "/no/such/folder/again", std::string("x"));
        bool reported = false;
        for (int k = 0; k < 200000 && !reported; ++k) {
            try {
                q.check();
                std::this_thread::yield();
            } catch (const std::runtime_error& e) {
                reported = std::string(e.what()).find("no/such/folder/again") != std::string::npos;
            }
        }
        EXPECT_TRUE(reported);
        EXPECT_NO_THROW(q.check());  // reported once
        q.drain();
    }
    std::filesystem::remove_all(dir);
}
