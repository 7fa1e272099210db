#pragma once
/// \file radiation.hpp
/// Radiation boundaries on the positive scheme, as a forcing (forcing.hpp):
/// lambda dT/dn = eps sigma (Ta^4 - T^4), in the unit-normal form n' . grad T = kappa with
/// kappa_rad = k_m (Ta^4 - T^4), k_m = eps sigma / |Lambda n| for membership m. About the
/// temperature T* of the membership's particle it is linearised as kappa = c0 + c1 T,
///
///     c1 = c1_lin - 4 k_m T*^3  (<= 0),   c0 = c0_lin + k_m (Ta^4 + 3 T*^4),
///
/// (c0_lin, c1_lin the flux or convection part of the same patch), exact at T = T*. Since c1 stays
/// <= 0 the diagonal of A only grows more negative: A stays a Metzler matrix with row sums <= 0.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/positive_laplacian.hpp"
#include "sphheat/geometry/particles.hpp"
#include "sphheat/time/forcing.hpp"
#include "sphheat/time/semi_discrete.hpp"

namespace sphheat {

/// The radiating rows of the positive scheme's A, relinearised on every update. Only the
/// diagonal entries and direct_b of particles with a radiating membership change: O(boundary)
/// per update, parallel over those rows, each row written by one thread (thread-count independent).
class RadiationForcing : public Forcing {
public:
    /// \param particles the cloud (memberships; positions and patch names are copied for messages).
    /// \param stencils the positive scheme's stencils (weights, beta, mixed moments).
    /// \param c0, c1 M values: the linear part (flux, convection) of each membership's kappa.
    /// \param coefficient M values: eps sigma / |Lambda n| of each radiating membership, 0 elsewhere.
    /// \param ambient M values: the radiation ambient temperature (K) of each radiating membership.
    /// \param inv_rho_c N values 1 / (rho c); \param fixed N flags (Dirichlet particles are skipped).
    /// \param direct the assembled A (assemble_positive_operator): its diagonal positions are kept.
    RadiationForcing(const ParticleSet& particles, const PositiveLaplacian& stencils, const Eigen::VectorXd& c0,
                     const Eigen::VectorXd& c1, const Eigen::VectorXd& coefficient, const Eigen::VectorXd& ambient,
                     const Eigen::VectorXd& inv_rho_c, const std::vector<char>& fixed, const SparseRowMatrix& direct);

    /// Linearises every radiating membership about the temperature of its particle in `t_star`.
    /// \throws std::runtime_error when a radiating particle's temperature is negative, naming the
    /// particle, its position, patch, temperature and `time`.
    void update(SemiDiscrete& p, double time, const Eigen::VectorXd& t_star) override;
    bool nonlinear() const override { return true; }
    /// \returns t with each radiating particle's entry raised to the largest radiation ambient of
    /// its patches: T^3 is then no smaller than anywhere between the body and its surroundings.
    Eigen::VectorXd stiffest(const Eigen::VectorXd& t) const override;
    /// \returns the number of particles with a radiating membership.
    int rows() const { return static_cast<int>(rows_.size()); }

private:
    struct Row {
        int particle;
        int diag;        // position of the diagonal entry in direct's value array
        double wsum;     // sum_j w_ij, summed as assemble_positive_operator sums it
        double scale;    // 1 / (rho c)
        int k_begin, k_end;          // memberships of the particle
        int mixed_begin, mixed_end;  // into mixed_
        double ambient_max;          // largest radiation ambient of its memberships
        int radiating;               // one radiating membership (for messages)
    };
    std::vector<Row> rows_;
    std::vector<MixedMoment> mixed_;
    Eigen::VectorXd beta_, c0_lin_, c1_lin_, coefficient_, ambient4_;
    Eigen::VectorXd c0_, c1_;  // M values: the current linearisation (work space, one writer per row)
    std::vector<std::string> where_;  // per row: "particle i at (x, y, z) on patch 'p'"
};

}  // namespace sphheat
