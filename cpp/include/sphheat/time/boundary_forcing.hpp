#pragma once
/// \file boundary_forcing.hpp
/// The Forcing of boundary conditions and sources whose data vary in time (physics/datum.hpp):
/// each stage it evaluates every varying patch condition per membership (face_coefficients) and
/// folds the result into the rate. A temperature-dependent condition plugs in by extending
/// face_coefficients and BoundaryCondition::varies / operator_varies: nothing here changes.

#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/operators.hpp"
#include "sphheat/physics/boundary_conditions.hpp"
#include "sphheat/time/forcing.hpp"

namespace sphheat {

/// Where each boundary membership's data come from (M memberships grouped by particle).
struct BoundaryModel {
    std::vector<BoundaryCondition> conditions;  ///< P patch conditions
    std::vector<int> begin;                     ///< N + 1: memberships of particle i are [begin[i], begin[i+1])
    std::vector<int> patch;                     ///< M patch ids
    std::vector<int> index;                     ///< M positions of the particle in its patch's per-particle order
    Eigen::VectorXd scale;                      ///< M values 1 / |Lambda n|
    /// For the messages of radiating patches (may be empty without radiation): the patch names
    /// and the N x 3 particle positions.
    std::vector<std::string> patch_names;
    Points positions;
    /// N particle numbers for messages (the cloud's, when the solver works in another order;
    /// empty: the index itself).
    std::vector<int> ids;
};

/// Re-evaluates boundary and source data at each stage time. Set up by the Solver after it
/// assembled the problem with the data at some time; apply() then rewrites only what varies.
class BoundaryForcing : public Forcing {
public:
    explicit BoundaryForcing(BoundaryModel model);
    /// Positive scheme: the stencils and the assembled operator (its diagonal entries are found
    /// and rewritten in place as inv_rho_c_i (-sum_j w_ij + diag_i), as assemble_positive_operator
    /// computes them). `fixed`: N flags.
    void set_positive(const PositiveLaplacian& stencils, const SparseRowMatrix& direct, const std::vector<char>& fixed);
    /// Two-pass schemes: g0 = k kappa_c0, kappa_c0 from membership[i] of each type I particle
    /// (-1 elsewhere). \throws std::invalid_argument when a condition's c1 varies (naming the patch).
    void set_two_pass(const VectorOperator& k, const std::vector<int>& membership, const std::vector<std::string>& patch_names);
    /// Dirichlet particles: particle i takes conditions[patch[k]].value of membership k.
    void set_fixed(const std::vector<int>& particle, const std::vector<int>& membership);
    /// A source Q(t) that is a table (uniform in space).
    void set_source(const Datum& q);

    /// \throws std::runtime_error when a radiating particle's temperature in `t` is negative,
    /// naming the particle, its position, the patch, the temperature and `time`.
    void apply(SemiDiscrete& p, double time, const Eigen::VectorXd& t) override;
    bool changes_operator() const override { return operator_varies_; }
    /// True when a patch radiates.
    bool nonlinear() const override { return radiates_; }
    /// t with each particle that has a radiating membership raised to the largest radiation
    /// ambient of its patches.
    Eigen::VectorXd stiffest(double time, const Eigen::VectorXd& t) const override;

private:
    BoundaryModel m_;
    std::vector<char> face_varies_;  // P flags
    bool faces_vary_ = false, operator_varies_ = false, radiates_ = false;
    // positive scheme
    bool positive_ = false;
    std::vector<int> rows_;          // free particles with a membership, ascending
    Eigen::VectorXd beta_;
    std::vector<MixedMoment> mixed_;
    std::vector<int> diag_index_;    // N: position of the diagonal entry in direct's values (-1: none)
    Eigen::VectorXd base_;           // N: -sum_j w_ij
    Eigen::VectorXd c0_, c1_, diag_, rhs_, data_c0_, data_c1_;  // data_: without radiation
    // two-pass schemes
    bool two_pass_ = false;
    VectorOperator k_;
    std::vector<int> type_i_;        // (particle, membership) pairs flattened
    Eigen::VectorXd kappa_c0_;
    // Dirichlet and source
    std::vector<int> fixed_;         // (particle, membership) pairs flattened, of varying patches
    bool source_varies_ = false;
    Datum source_;
};

}  // namespace sphheat
