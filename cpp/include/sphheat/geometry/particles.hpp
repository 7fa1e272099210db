#pragma once
/// \file particles.hpp
/// The particle data model: positions, volumes and the boundary patches each particle lies on.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/types.hpp"

namespace sphheat {

/// A cloud of N particles and the boundary patches they lie on.
///
/// A boundary particle belongs to one patch (a smooth face) or to several (an edge or a corner,
/// where the patches meet); each membership carries the outward unit normal of that patch at the
/// particle. Patches are data, not geometry: the box generator is one producer of them, a user's
/// own arrays another.
class ParticleSet {
public:
    /// Builds and validates the set.
    /// \param positions N x 3 particle positions (any length unit, finite).
    /// \param volumes N particle volumes V_i = m_i / rho_i (length^3, finite, > 0).
    /// \param patch_names P distinct, non-empty names of the boundary patches.
    /// \param member_particle M particle indices, one per (particle, patch) membership.
    /// \param member_patch M patch ids in [0, P).
    /// \param member_normal M x 3 outward normals (normalised here; a zero normal is an error).
    /// \throws std::invalid_argument naming the first offending particle, membership or patch.
    ParticleSet(Points positions, Eigen::VectorXd volumes, std::vector<std::string> patch_names,
                const std::vector<int>& member_particle, const std::vector<int>& member_patch,
                const Points& member_normal);

    /// \returns N, the number of particles.
    int size() const { return static_cast<int>(positions_.rows()); }
    /// \returns the N x 3 positions.
    const Points& positions() const { return positions_; }
    /// \returns the N volumes.
    const Eigen::VectorXd& volumes() const { return volumes_; }
    /// \returns the P patch names.
    const std::vector<std::string>& patch_names() const { return patch_names_; }
    /// \returns the id of the patch called `name`; throws std::invalid_argument listing the names.
    int patch_id(const std::string& name) const;

    /// Memberships of particle i are entries [patch_begin(i), patch_begin(i+1)) of
    /// member_patch() and member_normal(), in increasing patch id.
    int patch_begin(int i) const { return offsets_[static_cast<size_t>(i)]; }
    /// \returns the number of patches particle i lies on (0 for an interior particle).
    int patch_count(int i) const { return offsets_[static_cast<size_t>(i) + 1] - offsets_[static_cast<size_t>(i)]; }
    /// \returns the patch id of each membership, grouped by particle.
    const std::vector<int>& member_patch() const { return member_patch_; }
    /// \returns the unit outward normal of each membership (M x 3), grouped by particle.
    const Points& member_normal() const { return member_normal_; }
    /// \returns the particle index of each membership, grouped by particle.
    std::vector<int> member_particle() const;

    /// \returns the particles `ids` of this set (distinct, in [0, N)) as a set of their own, in
    /// that order, with their memberships and normals copied bit for bit and the same patch names.
    /// Its particles keep their index here for error messages (source_index, describe_particle).
    /// \throws std::invalid_argument for an empty list, an id out of range or a repeated id.
    ParticleSet subset(const std::vector<int>& ids) const;
    /// \returns the index of particle i in the set it was taken from by subset (i itself for a set
    /// not taken from another).
    int source_index(int i) const { return source_.empty() ? i : source_[static_cast<size_t>(i)]; }

    /// Sets the body of each particle: N ids in [0, B) and B distinct names (a surface file with
    /// several solids gives several bodies).
    /// \throws std::invalid_argument for a wrong count, an id out of range or an empty or repeated name.
    void set_bodies(std::vector<int> ids, std::vector<std::string> names);
    /// \returns the N body ids (all 0 when no bodies were set).
    std::vector<int> body_ids() const;
    /// \returns the B body names ({"body1"} when no bodies were set).
    std::vector<std::string> body_names() const;
    /// Marks the normals as outward by construction, as the generators do that orient them so
    /// (make_box, make_cloud: analytic shapes; make_surface_cloud: each shell by its signed
    /// volume); the Solver then skips its check of user-given normals. Kept by subset().
    void mark_normals_oriented() { normals_oriented_ = true; }
    /// \returns true when a generator marked the normals outward by construction.
    bool normals_oriented() const { return normals_oriented_; }

private:
    ParticleSet() = default;
    Points positions_;
    Eigen::VectorXd volumes_;
    std::vector<std::string> patch_names_;
    std::vector<int> offsets_;       // N + 1
    std::vector<int> member_patch_;  // M, sorted by particle then patch
    Points member_normal_;           // M x 3, unit length
    std::vector<int> source_;        // N indices in the parent set (subset), or empty
    std::vector<int> body_;          // N body ids, or empty (one body)
    std::vector<std::string> body_names_;
    bool normals_oriented_ = false;  // set by the generators (mark_normals_oriented)
};

/// Expands group names: a name that is no patch but the group of patches NAME_1, NAME_2, ... (or, on
/// a surface of several bodies, bodyK.NAME and bodyK.NAME_J) stands for them all, as surface files'
/// patches are named; "all" and patch names stay; a name that matches nothing is kept (the caller's
/// patch lookup then names it).
std::vector<std::string> expand_patch_groups(const std::vector<std::string>& patches, const std::vector<std::string>& names);

/// \returns v with `precision` significant digits (the form every error message uses for a number).
std::string format_number(double v, int precision = 6);

/// \returns "(x, y, z)" with 10 significant digits.
std::string format_point(const Eigen::Vector3d& p);

/// \returns "particle i at (x, y, z)" (i = source_index), the form every error message uses to name a particle.
std::string describe_particle(const ParticleSet& particles, int i);

}  // namespace sphheat
