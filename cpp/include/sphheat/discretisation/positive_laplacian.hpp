#pragma once
/// \file positive_laplacian.hpp
/// The Laplacian of the "positive" scheme: at every free particle a one-row stencil
///
///     div(Lambda grad T)_i ~ sum_j w_ij (T_j - T_i) + sum_m beta_m kappa_m,
///
/// with w_ij >= 0 on the kernel neighbours and beta_m >= 0 on the particle's boundary
/// memberships m (each a "ghost" carrying that face's condition n'_m . grad T = kappa_m).
/// The weights are the maximum-entropy solution (closest to a Brookshaw prior in relative entropy)
/// of the moment conditions that make the stencil exact for quadratic fields:
///
///     sum_j w_ij x_ji + sum_m beta_m n'_m = div Lambda        (first moments, 3)
///     1/2 sum_j w_ij x_ji x_ji^T          = Lambda_i          (second moments, 6)
///
/// At an edge or corner the mixed second moments between its face directions are dropped: no
/// non-negative stencil confined to a wedge can reproduce them (see README, "the positive scheme").
/// Non-negative off-diagonal weights and zero row sums make the assembled operator a Metzler
/// matrix whose Gershgorin discs lie in Re <= 0: no eigenvalue can have a positive real part.

#include <cstdint>
#include <utility>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/operators.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// One mixed second moment an edge or corner stencil leaves, and how the face data close it: the
/// row errs by gamma * (t^T H n'_a) on a field with Hessian H, where n'_a is the constraint
/// direction of membership a and t the unit tangent of face a that lies in span(n'_a, n'_b)
/// (b the other face of the wedge, t . n'_b > 0; at right angles t = n'_b). Face a's condition
/// n'_a . grad T = kappa_a = c0_a + c1_a T, differentiated along t, gives
/// t^T H n'_a = d c0_a/dt + (d c1_a/dt) T + (c1_a - curvature) t . grad T, with
/// t . grad T = along_a kappa_a + along_b kappa_b (see fold_face_conditions).
struct MixedMoment {
    int particle;
    int a, b;      ///< membership indices: a the face whose condition is differentiated, b the other face
    double gamma;  ///< the row's coefficient of t^T H n'_a (either sign)
    double along_a = 0.0, along_b = 1.0;  ///< t = along_a n'_a + along_b n'_b
    double curvature = 0.0;               ///< t . d n'_a / dt (1/m), 0 on a plane face
    /// The slope along t of a membership field f on face a: sum over the entries (k, c) of
    /// c (f_k - f_a), in 1/m, over the memberships of face a's patch around the particle (exact
    /// for quadratics of space restricted to the face and, where the rings allow it, for the
    /// face data of a quadratic field whatever normals the members carry; see face_slope).
    std::vector<std::pair<int, double>> slope;
};

/// The stencils of every free particle.
struct PositiveLaplacian {
    /// Mixed moments of edge and corner stencils, by particle then membership pair.
    std::vector<MixedMoment> mixed;
    /// N x N, row i holds w_ij >= 0 on the neighbours of a free particle i (no diagonal entry);
    /// rows of skipped particles are empty.
    SparseRowMatrix weights;
    /// M values, one per boundary membership (ParticleSet order): beta_m >= 0 where the membership
    /// carries a ghost, 0 elsewhere.
    Eigen::VectorXd beta;
    /// N values: max-norm residual of the scaled moment conditions at each particle (0 if skipped).
    Eigen::VectorXd residual;
    /// N values: Newton iterations taken at each particle (in the solve that was kept).
    Eigen::VectorXi iterations;
    /// N values: the smoothing length of each particle's stencil (its support is 2 support_i),
    /// the solver's h unless compact supports are on or the support grew past 2h; 0 if skipped.
    Eigen::VectorXd support;
    /// N values: the route each stencil took (a StencilRoute value), -1 if skipped.
    Eigen::VectorXi route;
    /// \returns how many particles took each route, indexed by StencilRoute value.
    std::vector<int> route_counts() const;
};

/// How a particle's stencil was found. The first two are the regular solve; the others are the
/// fallbacks tried, in this order, only where the regular solve at 2h finds no stencil.
enum class StencilRoute : std::uint8_t {
    compact = 0,      ///< maximum-entropy Newton on a support below 2h (compact supports)
    full_2h = 1,      ///< maximum-entropy Newton on the full 2h
    lp = 2,           ///< the same conditions at 2h, solved by non-negative least squares (a vertex of the feasible set)
    wedge = 3,        ///< at 2h with the mixed moments of every edge/corner face pair relaxed (see the method page)
    grown = 4,        ///< quadratic-exact on a support grown past 2h (at most grow_limit x 2h)
    first_order = 5,  ///< last resort: first moments and the trace of the second moments only (first-order exact)
};
/// Number of StencilRoute values.
constexpr int stencil_route_count = 6;

/// \returns "compact", "full_2h", "lp", "wedge", "grown" or "first_order".
std::string to_string(StencilRoute r);

/// Settings of the per-particle Newton solve.
struct PositiveLaplacianOptions {
    double tolerance = 1e-11;  ///< target max residual of the scaled moment conditions
    double accept = 1e-6;      ///< largest residual accepted when Newton stagnates (slow convergence
                               ///< where the feasible set is thin, at some jittered edges)
    int max_iterations = 200;
    /// Compact supports: each particle's stencil uses the smallest support that admits a
    /// comfortably feasible (Newton converged to `tolerance`) non-negative quadratic-exact stencil,
    /// trying the radii first_radius * (nearest neighbour distance) * growth^k below 2h, then 2h
    /// (the full neighbour list). Off: every stencil uses the full 2h (the earlier behaviour).
    bool compact = false;
    double first_radius = 1.2;  ///< in units of the nearest neighbour's distance: on a lattice only the 6 face neighbours
    double growth = 1.2;        ///< ratio of successive radii (> 1)
    int trial_iterations = 12;  ///< Newton cap below 2h (feasible ones converge in 3-9 steps, measured)
    /// Fallback supports grow from 2h by grow_ratio per try up to grow_limit x 2h (neighbours found
    /// for the failing particles only).
    double grow_ratio = 1.25;
    double grow_limit = 2.0;
};

/// How each particle's support is chosen (see PositiveLaplacianOptions::compact).
enum class Support : std::uint8_t {
    fixed = 0,    ///< the full 2h everywhere
    compact = 1,  ///< the smallest feasible support per particle, at most 2h
};

/// \returns "fixed" or "compact"; support_from_string is the inverse (throws on other names).
std::string to_string(Support s);
Support support_from_string(const std::string& name);

/// Builds the stencils.
/// \param conductivity N x 3 per-axis conductivities Lambda_i.
/// \param div_conductivity N x 3 estimate of (d lambda_x/dx, d lambda_y/dy, d lambda_z/dz).
/// \param skip N flags: 1 for particles that need no stencil (Dirichlet).
/// \param ghost_normal M x 3: unit constraint direction n'_m of each membership that carries a
/// ghost, a zero row for memberships that do not (those of skipped particles).
/// Where the solve at 2h finds no stencil, the fallbacks of StencilRoute are tried in order.
/// \throws std::invalid_argument naming the particle, its position, its neighbours within
/// grow_limit x 2h and why, when not even a first-order non-negative stencil exists there (its
/// neighbours are coplanar, or do not surround it and no boundary membership closes the stencil).
PositiveLaplacian positive_laplacian(const StencilContext& ctx, const Points& conductivity,
                                     const Points& div_conductivity, const std::vector<char>& skip,
                                     const Points& ghost_normal, int threads = 0,
                                     PositiveLaplacianOptions options = {});

/// The boundary terms of the positive operator's free rows (the ghosts' conditions
/// n'_m . grad T = c0_m + c1_m T folded in): diagonal_i = sum_m beta_m c1_m and
/// rhs_i = sum_m beta_m c0_m plus the mixed moments' closures (fold_face_conditions), over the
/// memberships m and the mixed moments of particle i; zero at skipped particles. N values each.
struct PositiveBoundaryTerms {
    Eigen::VectorXd diagonal;
    Eigen::VectorXd rhs;
};

/// The positive scheme's boundary terms: for each particle i in `rows` (ascending; others are left
/// untouched), diag_i = sum_k beta_k c1_k and rhs_i = sum_k beta_k c0_k over its memberships
/// k in [begin[i], begin[i+1]), then for every mixed moment (edges, corners; MixedMoment) the
/// closure of its t^T H n'_a from face a's data: with s(f) its slope functional and
/// g = c1_a - curvature, diag_i -= gamma (s(c1) + g (along_a c1_a + along_b c1_b)) and
/// rhs_i -= gamma (s(c0) + g (along_a c0_a + along_b c0_b)). A row whose diagonal term would then be
/// positive (a mixed-moment term outweighing its convection, or a growing slope of alpha) gets 0
/// there, so that every row sum stays <= 0 (the Gershgorin argument). The forcing re-evaluates
/// them with it when data vary (time/forcing.hpp). c0, c1: M values of kappa = c0 + c1 T per
/// membership. diag, rhs: N values. slope_c0, slope_c1 (M values, or null for c0, c1): the parts
/// of c0, c1 whose slopes are taken: the data, without radiation's linearisation about T*, whose
/// change along a face is the field's (already in c1_a t . grad T).
void fold_face_conditions(const std::vector<int>& rows, const std::vector<int>& begin, const Eigen::VectorXd& beta,
                          const std::vector<MixedMoment>& mixed, const Eigen::VectorXd& c0, const Eigen::VectorXd& c1,
                          Eigen::VectorXd& diag, Eigen::VectorXd& rhs, const Eigen::VectorXd* slope_c0 = nullptr,
                          const Eigen::VectorXd* slope_c1 = nullptr);

/// \returns the boundary terms of `stencils` (built on `particles` with the same `skip` flags);
/// c0, c1: M values, one per membership.
PositiveBoundaryTerms positive_boundary_terms(const ParticleSet& particles, const PositiveLaplacian& stencils,
                                              const std::vector<char>& skip, const Eigen::VectorXd& c0,
                                              const Eigen::VectorXd& c1);

/// \returns the N x N operator whose free row i is row_scale_i (w_ij on the stencil's neighbours,
/// -sum_j w_ij + extra_diagonal_i on the diagonal), assembled straight into CSR (counts, then one
/// parallel pass over whole rows; bit-identical for any thread count). Rows flagged in `skip` are
/// empty. With w_ij >= 0, extra_diagonal <= 0 and row_scale > 0 the result is a Metzler matrix
/// with row sums <= 0 (see stability.hpp).
/// \param weights the stencils (PositiveLaplacian::weights: compressed, sorted columns, no diagonal).
/// \param extra_diagonal N values added to the diagonal (boundary terms beta c1 and mixed moments).
/// \param row_scale N row factors, e.g. 1 / (rho c).
/// \throws std::invalid_argument when the sizes do not match.
SparseRowMatrix assemble_positive_operator(const SparseRowMatrix& weights, const Eigen::VectorXd& extra_diagonal,
                                           const Eigen::VectorXd& row_scale, const std::vector<char>& skip,
                                           int threads = 0);

}  // namespace sphheat
