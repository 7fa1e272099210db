#pragma once
/// \file operators.hpp
/// The kernel-weighted least-squares gradient (paper eqs. 3-4) and the boundary gradient
/// (eqs. 10-16), precomputed once into sparse matrices.

#include <array>
#include <string>
#include <vector>

#include "sphheat/discretisation/classify.hpp"
#include "sphheat/discretisation/kernel.hpp"
#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/geometry/particles.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// A linear map from one scalar per particle to one 3-vector per particle: component d of the
/// result is comp[d] * f (each N x N, row-major). The three components share one sparsity
/// pattern (explicit zeros are kept), so a kernel can walk them together.
struct VectorOperator {
    std::array<SparseRowMatrix, 3> comp;
    /// \returns the 3N x N matrix whose row 3i + d is row i of comp[d].
    SparseRowMatrix interleaved() const;
    /// \returns true when the three components have one pattern.
    bool shares_pattern() const;
};

/// Which neighbours a type II particle interpolates from (eqs. 14-16).
enum class TypeIINeighbours : std::uint8_t {
    known = 0,  ///< the paper's choice: only neighbours whose gradient is already known (not type II).
    all = 1,    ///< every neighbour; the type II gradients are then coupled and solved together at set-up.
};

/// \returns "known" or "all"; the inverse is type_ii_neighbours_from_string (throws on other names).
std::string to_string(TypeIINeighbours choice);
TypeIINeighbours type_ii_neighbours_from_string(const std::string& name);

/// Geometry common to all operator builders.
struct StencilContext {
    const ParticleSet& particles;
    const NeighbourList& neighbours;
    const Kernel& kernel;
    double h;  ///< smoothing length (length unit of the positions)
};

/// \returns the plain gradient of eqs. 3-4 at every particle:
/// (grad f)_i = sum_j (f_j - f_i) W_ij M_i^{-1} x_ji V_j, with M_i = sum_j W_ij x_ji x_ji^T V_j.
/// Exact for linear f. Parallel over rows; bit-identical for any thread count.
/// \throws std::invalid_argument naming the particle, its position and neighbour count when M_i is
/// singular or ill-conditioned (too few or coplanar neighbours).
VectorOperator plain_gradient(const StencilContext& ctx, int threads = 0);

/// Checks, without building any operator, that every particle's plain-gradient moment matrix M_i
/// (eqs. 3-4) is well conditioned: the geometric test plain_gradient applies.
/// \throws std::invalid_argument as plain_gradient does, naming the first degenerate particle.
void check_plain_stencils(const StencilContext& ctx, int threads = 0);

/// \returns the plain gradient's moment matrix M_i = sum_j W_ij V_j x_ji x_ji^T (eqs. 3-4) over
/// i's neighbours in list order: the one sum plain_gradient, check_plain_stencils and the stencil
/// gradient's fallback rows share. The cubic spline's W inline (no virtual call a pair; the same
/// bits as CubicSplineKernel::value), any other kernel through Kernel::value.
Eigen::Matrix3d plain_moment_matrix(const StencilContext& ctx, int i);

/// \returns row i = (d f_0/dx, d f_1/dy, d f_2/dz) at particle i for an N x 3 field f, by the plain
/// gradient of eqs. 3-4 evaluated matrix-free (no operator is stored); zero, without a stencil,
/// for a uniform f. Used for div Lambda of the positive scheme. Parallel over rows;
/// bit-identical for any thread count.
/// \throws std::invalid_argument as plain_gradient does, for a degenerate stencil.
Points plain_axis_derivatives(const StencilContext& ctx, const Points& f, int threads = 0);
/// As above at the particles flagged in `rows` only (N flags); the other rows are zero and their
/// stencils are not checked (a halo particle's neighbourhood may be incomplete).
Points plain_axis_derivatives(const StencilContext& ctx, const Points& f, const std::vector<char>& rows, int threads = 0);

/// \returns the N x N interpolation weights of eqs. 14-16: row i of a type II particle holds
/// What_ij V_j for the neighbours j it interpolates from (not type II ones for `known`; all
/// neighbours for `all`), so that (P f)_i reproduces f(x_i) for any linear field f. Other rows are
/// empty. \throws std::invalid_argument naming the particle when its 4 x 4 moment matrix is
/// singular or ill-conditioned.
SparseRowMatrix type_ii_interpolation(const StencilContext& ctx, const Classification& classes,
                                      TypeIINeighbours type_ii, int threads = 0);

/// \returns the symmetric pairwise (Brookshaw-type) kernel Laplacian S, N x N:
/// S_ij = lambda_ij V_i V_j 2 F_ij / r_ij for neighbours (F = -dW/dr >= 0), S_ii = -sum_j S_ij,
/// with lambda_ij the harmonic mean of the two particles' conductivities along x_ji. S is
/// symmetric bit for bit and negative semi-definite (a weighted graph Laplacian); V^-1 S T
/// approximates div(lambda grad T) away from walls. Used by the "damped" scheme.
SparseRowMatrix pairwise_laplacian(const StencilContext& ctx, const Points& conductivity, int threads = 0);

/// The boundary gradient: grad T = g * T + k * kappa, where kappa (N, one value per particle, used
/// at type I particles only) is the right-hand side of the constraint n . grad T = kappa.
struct BoundaryGradient {
    VectorOperator g;  ///< N x N per component
    VectorOperator k;  ///< N x N per component; column j nonzero only for type I particles j
};

/// \returns the boundary gradient: plain rows at interior and Dirichlet particles; at type I
/// particles the fit of eqs. 10-13 with the constraint n_i . grad T_i = kappa_i built in, so it
/// holds to round-off (n_i = constraint_normal row i, unit length; k = axis of largest |n_k|);
/// at type II particles the first-order-consistent interpolation of eqs. 14-16 of the gradients
/// of their neighbours, composed with those neighbours' rows.
/// \param constraint_normal N x 3; rows of type I particles are the unit constraint directions.
/// \throws std::invalid_argument naming the particle when a moment matrix is singular or
/// ill-conditioned, or a type II particle has too few usable neighbours.
BoundaryGradient boundary_gradient(const StencilContext& ctx, const Classification& classes,
                                   const Points& constraint_normal, TypeIINeighbours type_ii,
                                   int threads = 0);

}  // namespace sphheat
