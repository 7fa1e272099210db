#include "sphheat/time/linear_solve.hpp"
#include "sphheat/geometry/particles.hpp"

#include <cmath>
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
};

bool is_linear_solver(const std::string& method) {
    return method == "bicgstab" || method == "bicgstab_ilut" || method == "direct";
}

LinearSolver::LinearSolver(std::string method, double tol, int max_iterations)
    : impl_(std::make_unique<Impl>()), method_(std::move(method)), tol_(tol), max_iterations_(max_iterations) {
    if (!is_linear_solver(method_))
        throw std::invalid_argument("unknown linear solver '" + method_ + "'; choose 'bicgstab' (the default), 'bicgstab_ilut' or 'direct'");
}

LinearSolver::~LinearSolver() = default;
LinearSolver::LinearSolver(LinearSolver&&) noexcept = default;
LinearSolver& LinearSolver::operator=(LinearSolver&&) noexcept = default;

void LinearSolver::factorise(const SparseRowMatrix& k, const std::string& what) {
    impl_->k = k;
    impl_->k.makeCompressed();
    if (method_ == "direct") {
        const Impl::ColMatrix c = impl_->k;
        impl_->lu.compute(c);
        if (impl_->lu.info() != Eigen::Success)
            throw std::runtime_error(what + ": sparse LU factorisation failed (" + impl_->lu.lastErrorMessage() + ")");
    } else if (method_ == "bicgstab_ilut") {
        impl_->bicgstab_ilut.preconditioner().setDroptol(ilut_droptol);
        impl_->bicgstab_ilut.preconditioner().setFillfactor(ilut_fill);
        impl_->bicgstab_ilut.setTolerance(tol_);
        impl_->bicgstab_ilut.setMaxIterations(max_iterations_);
        impl_->bicgstab_ilut.compute(impl_->k);
        if (impl_->bicgstab_ilut.info() != Eigen::Success)
            throw std::runtime_error(what + ": incomplete LU factorisation failed (zero pivot?)");
    } else {
        impl_->bicgstab.setTolerance(tol_);
        impl_->bicgstab.setMaxIterations(max_iterations_);
        impl_->bicgstab.compute(impl_->k);
        if (impl_->bicgstab.info() != Eigen::Success)
            throw std::runtime_error(what + ": diagonal preconditioner failed (zero diagonal entry?)");
    }
}

SolveReport LinearSolver::solve(const Eigen::VectorXd& r, Eigen::VectorXd& x, const std::string& what) const {
    SolveReport rep;
    const double rn = r.norm();
    if (rn == 0.0) {
        x.setZero();
        return rep;
    }
    if (method_ == "direct") {
        x = impl_->lu.solve(r);
        rep.iterations = 1;
        rep.residual = (impl_->k * x - r).norm() / rn;
        if (impl_->lu.info() != Eigen::Success || !(rep.residual <= tol_))
            throw std::runtime_error(what + ": sparse LU solve reached relative residual " + fmt(rep.residual) +
                                     " > tol " + fmt(tol_));
        return rep;
    }
    bool ok = false;
    if (method_ == "bicgstab_ilut") {
        x = impl_->bicgstab_ilut.solveWithGuess(r, x);
        rep.iterations = static_cast<int>(impl_->bicgstab_ilut.iterations());
        ok = impl_->bicgstab_ilut.info() == Eigen::Success;
    } else {
        x = impl_->bicgstab.solveWithGuess(r, x);
        rep.iterations = static_cast<int>(impl_->bicgstab.iterations());
        ok = impl_->bicgstab.info() == Eigen::Success;
    }
    // Measured, not Eigen's estimate: BiCGSTAB's recursive residual can drift from the true one.
    rep.residual = (impl_->k * x - r).norm() / rn;
    if (!ok || !(rep.residual <= tol_) || !x.allFinite()) {
        throw std::runtime_error(what + ": BiCGSTAB did not converge: relative residual " + fmt(rep.residual) + " after " +
                                 std::to_string(rep.iterations) + " iterations (tol " + fmt(tol_) + ", max_iterations " +
                                 std::to_string(max_iterations_) + "); raise max_iterations or tol, or use linear_solver 'direct'");
    }
    return rep;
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
    if (method_ == "direct") {
        x = impl_->lu.transpose().solve(r);
        rep.iterations = 1;
        ok = impl_->lu.info() == Eigen::Success;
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
                                 (method_ == "direct" ? std::string("); the factorisation is too ill-conditioned for it")
                                                      : std::string("); raise max_iterations or use linear_solver 'direct'")));
    }
    return rep;
}

}  // namespace sphheat
