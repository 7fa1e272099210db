#pragma once
/// \file positive_rows.hpp
/// The positive scheme's rows for any subset of the particles, built from those particles and a
/// halo of their neighbours only: no global neighbour list, no global operator. A process of a
/// distributed run can assemble the rows it owns with it; the rows equal those of the whole-cloud
/// assembly (positive_laplacian, positive_boundary_terms, assemble_positive_operator) bit for bit.

#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/kernel.hpp"
#include "sphheat/discretisation/positive_laplacian.hpp"
#include "sphheat/geometry/particles.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// The per-particle arrays the rows are built from (N particles, M boundary memberships): those of
/// the whole cloud, of which only the rows' and their halo's entries are read.
struct PositiveRowInputs {
    const ParticleSet& particles;       ///< positions, volumes, memberships and their normals
    const Kernel& kernel;
    double h;                           ///< smoothing length; the support is kernel.support_factor() h
    const Points& conductivity;         ///< N x 3 per-axis conductivities
    const Eigen::VectorXd& inv_rho_c;   ///< N values of 1 / (rho c)
    const std::vector<char>& fixed;     ///< N flags: 1 at Dirichlet particles (their rows are empty)
    const Points& ghost_normal;         ///< M x 3 unit constraint directions n'_m (zero row: no ghost)
    const Eigen::VectorXd& ghost_c0;    ///< M values: kappa_m = c0_m + c1_m T
    const Eigen::VectorXd& ghost_c1;    ///< M values
};

/// The rows of one subset, with global column ids.
struct PositiveRows {
    std::vector<int> rows;    ///< R global particle ids, in the order given
    SparseRowMatrix weights;  ///< R x N: row k holds the stencil weights w_ij of particle rows[k]
    SparseRowMatrix a;        ///< R x N: row k is row rows[k] of the operator A (1/s)
    Eigen::VectorXd b;        ///< R values: the boundary-data terms of those rows (K/s; no source)
    int halo = 0;             ///< the number of halo particles read besides the rows
};

/// \returns the rows `rows` (R distinct ids in [0, N), any order) of the positive scheme's stencil
/// weights, operator A and boundary vector b, from the rows and the particles within the support of
/// a row (find_row_halo). Parallel over the rows; bit-identical for any thread count and equal, bit
/// for bit, to the same rows of the whole-cloud assembly with the same inputs and options.
/// \throws std::invalid_argument for bad rows (see find_row_halo), inputs of the wrong size, or a
/// row without a non-negative stencil (naming the particle by its global id, as the whole-cloud
/// assembly does).
PositiveRows assemble_positive_rows(const PositiveRowInputs& in, const std::vector<int>& rows, int threads = 0,
                                    const PositiveLaplacianOptions& options = {});

}  // namespace sphheat
