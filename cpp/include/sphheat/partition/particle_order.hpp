#pragma once
/// \file particle_order.hpp
/// The order a solver works in, against the user's: a permutation of the particles (and of their
/// boundary memberships) with gathers into the internal order and scatters back, for per-particle
/// vectors, N x 3 arrays, per-membership data, particle ids, sparse matrices and neighbour lists.
/// The identity order (the default) maps every input to itself without a copy of the logic: a
/// solver maps at each entry and exit point unconditionally.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/geometry/particles.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// How a solver orders its particles internally (SolverOptions::order).
enum class ParticleOrdering : std::uint8_t {
    given = 0,   ///< the user's order, unchanged
    morton = 1,  ///< along a Morton curve over the neighbour search's cells of side 2h (curve_order.hpp)
};

/// \returns "given" or "morton"; particle_ordering_from_string is the inverse (throws on other names).
std::string to_string(ParticleOrdering o);
ParticleOrdering particle_ordering_from_string(const std::string& name);

/// A permutation of N particles: internal particle k is the user's particle user(k). Memberships
/// (ParticleSet's M (particle, patch) entries) follow their particles, keeping their order within
/// a particle. Default-constructed: the identity, for any N.
class ParticleOrder {
public:
    ParticleOrder() = default;
    /// \param perm N distinct ids in [0, N): internal particle k is the user's particle perm[k].
    /// \param user the user's cloud (for the memberships).
    /// \throws std::invalid_argument for a size mismatch or an entry that is not a permutation.
    ParticleOrder(std::vector<int> perm, const ParticleSet& user);

    /// \returns true for the identity (nothing is permuted).
    bool identity() const { return perm_.empty(); }
    /// \returns the user's id of internal particle k, and the internal id of the user's particle u.
    int user(int k) const { return perm_.empty() ? k : perm_[static_cast<size_t>(k)]; }
    int internal(int u) const { return perm_.empty() ? u : inverse_[static_cast<size_t>(u)]; }
    /// \returns the user's index of internal membership k.
    int user_member(int k) const { return member_.empty() ? k : member_[static_cast<size_t>(k)]; }

    /// \returns `cloud` in the internal order (ParticleSet::subset: messages keep the user's ids).
    ParticleSet to_internal(const ParticleSet& cloud) const;

    /// Per-particle data (N entries, or N rows): gathered into the internal order, scattered back.
    template <class Derived>
    typename Derived::PlainObject to_internal(const Eigen::DenseBase<Derived>& user) const {
        return permute_rows(user, false);
    }
    template <class Derived>
    typename Derived::PlainObject to_user(const Eigen::DenseBase<Derived>& internal) const {
        return permute_rows(internal, true);
    }
    template <class T>
    std::vector<T> to_user(const std::vector<T>& internal) const {
        if (identity()) return internal;
        std::vector<T> out(internal.size());
        for (size_t k = 0; k < internal.size(); ++k) out[static_cast<size_t>(user(static_cast<int>(k)))] = internal[k];
        return out;
    }
    /// Per-membership data (M entries, or M rows), scattered back into the user's membership order.
    template <class Derived>
    typename Derived::PlainObject members_to_user(const Eigen::DenseBase<Derived>& internal) const {
        typename Derived::PlainObject out = internal;
        if (member_.empty()) return out;
        for (Eigen::Index k = 0; k < internal.rows(); ++k) out.row(user_member(static_cast<int>(k))) = internal.row(k);
        return out;
    }
    template <class T>
    std::vector<T> members_to_internal(const std::vector<T>& user) const {
        if (member_.empty()) return user;
        std::vector<T> out(user.size());
        for (size_t k = 0; k < user.size(); ++k) out[k] = user[static_cast<size_t>(user_member(static_cast<int>(k)))];
        return out;
    }
    /// Particle ids (each in [0, N); the caller checks the range): user ids to internal ones and back.
    std::vector<int> ids_to_internal(const std::vector<int>& user_ids) const;
    std::vector<int> ids_to_user(const std::vector<int>& internal_ids) const;

    /// \returns P a P^T for an internal-order matrix a: rows (when `rows`) and columns (when `cols`)
    /// renumbered into the user's ids, each row's columns ascending (compressed).
    SparseRowMatrix to_user(const SparseRowMatrix& a, bool rows = true, bool cols = true) const;
    /// \returns the neighbour list in the user's ids (each list ascending, as find_neighbours gives).
    NeighbourList to_user(const NeighbourList& nb) const;

private:
    template <class Derived>
    typename Derived::PlainObject permute_rows(const Eigen::DenseBase<Derived>& in, bool back) const {
        typename Derived::PlainObject out = in;
        if (identity()) return out;
        for (Eigen::Index k = 0; k < in.rows(); ++k) {
            const Eigen::Index u = perm_[static_cast<size_t>(k)];
            if (back) out.row(u) = in.row(k);
            else out.row(k) = in.row(u);
        }
        return out;
    }
    std::vector<int> perm_;     // N: user id of each internal particle (empty: identity)
    std::vector<int> inverse_;  // N: internal id of each user particle
    std::vector<int> member_;   // M: user membership of each internal membership (empty: identity)
};

/// \returns the order `ordering` for `cloud` with the neighbour search's radius `radius` (2h): the
/// identity for "given" (and for fewer than 2 particles), the Morton order over cells of side
/// `radius` for "morton".
ParticleOrder make_particle_order(ParticleOrdering ordering, const ParticleSet& cloud, double radius);

}  // namespace sphheat
