#include "sphheat/time/linear_solve.hpp"
#include "sphheat/geometry/particles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseLU>

namespace sphheat {

namespace {

std::string fmt(double v) { return format_number(v, 3); }

// ILUT drop tolerance and fill factor of "bicgstab_ilut". The systems here (implicit steps,
// steady state) are diagonally dominant M-matrices for the positive scheme. Measured on case R,
// dx = 0.1, backward Euler at dt = 0.5 (one thread): droptol 1e-4 / fill 4 took 7 iterations but
// 3.0 s to build; 1e-2 / 1 took 19 iterations and 0.5 s in all; 1e-1 / 1 24 iterations and
// 0.33 s. Eigen's defaults (1e-16, 10) approach a full LU. The plain diagonal (Jacobi)
// preconditioner of "bicgstab" took 18 (dt = 10 stable_dt) and 23 (100 stable_dt) iterations on
// the same systems, with no set-up: the default, since ILUT's factorisation then never pays
// (at dx = 0.05 it cost ~30 s against ~2.5 s per solve).
constexpr double ilut_droptol = 1e-2;
constexpr int ilut_fill = 1;

}  // namespace

struct LinearSolver::Impl {
    using ColMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
    Eigen::BiCGSTAB<SparseRowMatrix, Eigen::DiagonalPreconditioner<double>> bicgstab;
    Eigen::BiCGSTAB<SparseRowMatrix, Eigen::IncompleteLUT<double, int>> bicgstab_ilut;
    Eigen::SparseLU<ColMatrix, Eigen::COLAMDOrdering<int>> lu;
    SparseRowMatrix k;  // the matrix (the BiCGSTAB solver keeps a reference to it)
    double k_norm = 0.0;  // |K|_inf, the largest absolute row sum
    // Which set-ups exist: a solver of the "auto" chain is set up when the chain first reaches it.
    bool have_jacobi = false, have_ilut = false, have_lu = false;
    std::string what;  // the factorisation's label, for a set-up made later
    // "auto": the first stage of the chain that later solves start from (a stage that failed
    // once is not tried again on this matrix: for theta that is every step).
    int first_stage = 0;
};

namespace {

// Stages of the "auto" chain, cheap to robust.
const char* const chain[] = {"bicgstab", "bicgstab_ilut", "direct"};
constexpr int chain_length = 3;

// BiCGSTAB is run in rounds of this many iterations, each restarted from the best iterate, so that
// the true backward error is measured between rounds and a stagnating solve stops early.
constexpr int round_iterations = 200;
// Rounds in a row that do not halve the best backward error: the solve has stagnated.
constexpr int stalled_rounds = 3;
// Refinement steps after a direct solve (each one a solve with the factors and a product by K);
// it stops early once the backward error stops halving.
constexpr int max_refinements = 10;

int stage_of(const std::string& method) {
    for (int s = 0; s < chain_length; ++s)
        if (method == chain[s]) return s;
    return -1;
}

}  // namespace

bool is_linear_solver(const std::string& method) { return method == "auto" || stage_of(method) >= 0; }

double backward_error(const SparseRowMatrix& k, double k_norm, const Eigen::VectorXd& x, const Eigen::VectorXd& r) {
    const double den = k_norm * x.cwiseAbs().maxCoeff() + r.cwiseAbs().maxCoeff();
    if (!x.allFinite()) return std::numeric_limits<double>::infinity();
    if (den == 0.0) return 0.0;
    return (k * x - r).cwiseAbs().maxCoeff() / den;
}

LinearSolver::LinearSolver(std::string method, double tol, int max_iterations)
    : impl_(std::make_unique<Impl>()), method_(std::move(method)), tol_(tol), max_iterations_(max_iterations) {
    if (!is_linear_solver(method_))
        throw std::invalid_argument("unknown linear solver '" + method_ +
                                    "'; choose 'auto' (the default), 'bicgstab', 'bicgstab_ilut' or 'direct'");
}

LinearSolver::~LinearSolver() = default;
LinearSolver::LinearSolver(LinearSolver&&) noexcept = default;
LinearSolver& LinearSolver::operator=(LinearSolver&&) noexcept = default;

void LinearSolver::set_up(int stage) const {
    Impl& m = *impl_;
    if (stage == 2 && !m.have_lu) {
        const Impl::ColMatrix c = m.k;
        m.lu.compute(c);
        if (m.lu.info() != Eigen::Success)
            throw std::runtime_error(m.what + ": sparse LU factorisation failed (" + m.lu.lastErrorMessage() + ")");
        m.have_lu = true;
    } else if (stage == 1 && !m.have_ilut) {
        m.bicgstab_ilut.preconditioner().setDroptol(ilut_droptol);
        m.bicgstab_ilut.preconditioner().setFillfactor(ilut_fill);
        m.bicgstab_ilut.compute(m.k);
        if (m.bicgstab_ilut.info() != Eigen::Success)
            throw std::runtime_error(m.what + ": incomplete LU factorisation failed (zero pivot?)");
        m.have_ilut = true;
    } else if (stage == 0 && !m.have_jacobi) {
        m.bicgstab.compute(m.k);
        if (m.bicgstab.info() != Eigen::Success)
            throw std::runtime_error(m.what + ": diagonal preconditioner failed (zero diagonal entry?)");
        m.have_jacobi = true;
    }
}

void LinearSolver::factorise(const SparseRowMatrix& k, const std::string& what) {
    Impl& m = *impl_;
    m.k = k;
    m.k.makeCompressed();
    m.k_norm = 0.0;
    for (Eigen::Index i = 0; i < m.k.outerSize(); ++i) {
        double row = 0.0;
        for (SparseRowMatrix::InnerIterator it(m.k, i); it; ++it) row += std::abs(it.value());
        m.k_norm = std::max(m.k_norm, row);
    }
    m.have_jacobi = m.have_ilut = m.have_lu = false;
    m.what = what;
    m.first_stage = 0;
    // A chosen solver is set up now (its failure is the caller's error); "auto" sets up its first
    // stage now and the others when the chain reaches them.
    if (method_ != "auto") {
        set_up(stage_of(method_));
        return;
    }
    try {
        set_up(0);
    } catch (const std::runtime_error&) {
        m.first_stage = 1;  // no usable diagonal: the chain starts at ILUT
    }
}

SolveReport LinearSolver::solve_stage(int stage, const Eigen::VectorXd& r, Eigen::VectorXd& x) const {
    Impl& m = *impl_;
    SolveReport rep;
    rep.method = chain[stage];
    if (stage == 2) {
        x = m.lu.solve(r);
        rep.iterations = 1;
        rep.residual = backward_error(m.k, m.k_norm, x, r);
        // Iterative refinement: x += K^-1 (r - K x), with the same factors, while the backward
        // error is above tol and still halves.
        for (int it = 0; it < max_refinements && rep.residual > tol_ && m.lu.info() == Eigen::Success; ++it) {
            const Eigen::VectorXd next = x + m.lu.solve(r - m.k * x);
            const double w = backward_error(m.k, m.k_norm, next, r);
            if (!(w < rep.residual)) break;
            const bool halved = w <= 0.5 * rep.residual;
            x = next;
            rep.residual = w;
            ++rep.refinements;
            if (!halved) break;
        }
        if (m.lu.info() != Eigen::Success) rep.residual = std::numeric_limits<double>::infinity();
        return rep;
    }
    // BiCGSTAB in rounds from the best iterate; Eigen's own test, |r - K x|_2 <= etol |r|_2, is set
    // so that meeting it implies the backward error (|.|_inf <= |.|_2) at the current |x|_inf.
    const double rn2 = r.norm();
    const double rninf = r.cwiseAbs().maxCoeff();
    Eigen::VectorXd best = x;
    double best_w = backward_error(m.k, m.k_norm, x, r);
    int stalls = 0;
    for (int used = 0; used < max_iterations_ && best_w > tol_ && stalls < stalled_rounds;) {
        const int budget = std::min(round_iterations, max_iterations_ - used);
        const double etol = std::min(0.5, tol_ * (m.k_norm * best.cwiseAbs().maxCoeff() + rninf) / rn2);
        Eigen::VectorXd next;
        int iterations = 0;
        if (stage == 1) {
            m.bicgstab_ilut.setTolerance(etol);
            m.bicgstab_ilut.setMaxIterations(budget);
            next = m.bicgstab_ilut.solveWithGuess(r, best);
            iterations = static_cast<int>(m.bicgstab_ilut.iterations());
        } else {
            m.bicgstab.setTolerance(etol);
            m.bicgstab.setMaxIterations(budget);
            next = m.bicgstab.solveWithGuess(r, best);
            iterations = static_cast<int>(m.bicgstab.iterations());
        }
        used += std::max(iterations, 1);
        rep.iterations = used;
        // Measured, not Eigen's estimate: BiCGSTAB's recursive residual can drift from the true one.
        const double w = backward_error(m.k, m.k_norm, next, r);
        stalls = w <= 0.5 * best_w ? 0 : stalls + 1;
        if (w < best_w) {
            best_w = w;
            best.swap(next);
        }
        if (iterations == 0) break;  // Eigen took no step (breakdown at the start)
    }
    x = best;
    rep.residual = best_w;
    return rep;
}

SolveReport LinearSolver::solve(const Eigen::VectorXd& r, Eigen::VectorXd& x, const std::string& what) const {
    Impl& m = *impl_;
    if (r.cwiseAbs().maxCoeff() == 0.0) {
        x.setZero();
        SolveReport rep;
        rep.method = method_ == "auto" ? chain[m.first_stage] : method_;
        return rep;
    }
    if (x.size() != r.size() || !x.allFinite()) x = Eigen::VectorXd::Zero(r.size());
    if (method_ != "auto") {
        const int stage = stage_of(method_);
        SolveReport rep = solve_stage(stage, r, x);
        if (rep.residual <= tol_) return rep;
        if (stage == 2)
            throw std::runtime_error(what + ": sparse LU solve reached backward error " + fmt(rep.residual) + " after " +
                                     std::to_string(rep.refinements) + " refinement steps (tol " + fmt(tol_) +
                                     "; backward error |K x - r| / (|K| |x| + |r|), infinity norms); the matrix is too "
                                     "ill-conditioned for this tol, raise tol");
        throw std::runtime_error(what + ": BiCGSTAB" + std::string(stage == 1 ? " (ILUT)" : "") +
                                 " did not converge: backward error " + fmt(rep.residual) + " after " +
                                 std::to_string(rep.iterations) + " iterations (tol " + fmt(tol_) + ", max_iterations " +
                                 std::to_string(max_iterations_) + "); raise max_iterations, or use linear_solver 'auto' "
                                 "or 'direct'");
    }
    // "auto": each stage starts from the best iterate so far.
    const Eigen::VectorXd start = x;
    std::string tried;
    SolveReport total;
    for (int stage = m.first_stage; stage < chain_length; ++stage) {
        try {
            set_up(stage);
        } catch (const std::runtime_error& e) {
            tried += std::string(tried.empty() ? "" : "; ") + e.what();
            m.first_stage = stage + 1;
            continue;
        }
        Eigen::VectorXd y = stage == 2 ? start : x;
        SolveReport rep = solve_stage(stage, r, y);
        total.iterations += rep.iterations;
        if (rep.residual <= tol_) {
            x = y;
            rep.iterations = total.iterations;
            return rep;
        }
        if (y.allFinite() && rep.residual < backward_error(m.k, m.k_norm, x, r)) x = y;
        tried += std::string(tried.empty() ? "" : "; ") + chain[stage] + " reached " + fmt(rep.residual) +
                 (stage == 2 ? " after " + std::to_string(rep.refinements) + " refinement steps"
                             : " in " + std::to_string(rep.iterations) + " iterations");
        m.first_stage = stage + 1;
    }
    m.first_stage = 0;  // the next solve tries the chain again
    throw std::runtime_error(what + ": no linear solver reached backward error tol " + fmt(tol_) +
                             " (|K x - r| / (|K| |x| + |r|), infinity norms): " + tried +
                             "; the matrix is too ill-conditioned for this tol, raise tol");
}

SolveReport LinearSolver::solve_transposed(const Eigen::VectorXd& r, Eigen::VectorXd& x, const std::string& what,
                                           double tol) const {
    SolveReport rep;
    const double rn = r.norm();
    if (rn == 0.0) {
        x.setZero();
        return rep;
    }
    const SparseRowMatrix kt = impl_->k.transpose();
    bool ok = true;
    // "auto" takes the robust end of its chain: K's LU (made now if no solve needed it yet).
    if (method_ == "direct" || method_ == "auto") {
        set_up(2);
        x = impl_->lu.transpose().solve(r);
        rep.iterations = 1;
        ok = impl_->lu.info() == Eigen::Success;
        // Iterative refinement, as for the solves with K, while the relative residual halves.
        double res = (kt * x - r).norm() / rn;
        for (int it = 0; ok && it < max_refinements && res > tol; ++it) {
            const Eigen::VectorXd next = x + impl_->lu.transpose().solve(r - kt * x);
            const double w = (kt * next - r).norm() / rn;
            if (!(w < res)) break;
            const bool halved = w <= 0.5 * res;
            x = next;
            res = w;
            if (!halved) break;
        }
    } else if (method_ == "bicgstab_ilut") {
        Eigen::BiCGSTAB<SparseRowMatrix, Eigen::IncompleteLUT<double, int>> s;
        s.preconditioner().setDroptol(ilut_droptol);
        s.preconditioner().setFillfactor(ilut_fill);
        s.setTolerance(tol);
        s.setMaxIterations(max_iterations_);
        s.compute(kt);
        ok = s.info() == Eigen::Success;
        if (ok) {
            x = s.solveWithGuess(r, x);
            rep.iterations = static_cast<int>(s.iterations());
            ok = s.info() == Eigen::Success;
        }
    } else {
        Eigen::BiCGSTAB<SparseRowMatrix, Eigen::DiagonalPreconditioner<double>> s;
        s.setTolerance(tol);
        s.setMaxIterations(max_iterations_);
        s.compute(kt);
        x = s.solveWithGuess(r, x);
        rep.iterations = static_cast<int>(s.iterations());
        ok = s.info() == Eigen::Success;
    }
    rep.residual = (kt * x - r).norm() / rn;
    if (!ok || !(rep.residual <= tol) || !x.allFinite()) {
        throw std::runtime_error(what + ": the transposed solve reached relative residual " + fmt(rep.residual) + " after " +
                                 std::to_string(rep.iterations) + " iterations (it needs " + fmt(tol) + ", whatever the "
                                 "solver's tol; max_iterations " + std::to_string(max_iterations_) +
                                 (method_ == "direct" || method_ == "auto" ? std::string("); the factorisation is too ill-conditioned for it")
                                                      : std::string("); raise max_iterations or use linear_solver 'direct'")));
    }
    return rep;
}

}  // namespace sphheat
