#pragma once
/// \file patch_select.hpp
/// Finding patches by place: a summary of each patch (area, centroid, mean normal) of a surface
/// file or a cloud, and the choice of one patch by a point near it or by its normal.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/geometry/particles.hpp"

namespace sphheat {

/// One patch chosen by place instead of by name.
struct PatchSelector {
    enum class Kind : std::uint8_t {
        near,    ///< the patch whose surface is nearest `value` (a point)
        normal,  ///< the patch whose mean outward normal is within `tolerance` degrees of `value`
    };
    Kind kind = Kind::near;
    Eigen::Vector3d value = Eigen::Vector3d::Zero();  ///< the point (length) or the direction (any length > 0)
    double tolerance = 5.0;                           ///< degrees, in (0, 180) (normal only)

    /// \returns the selector of the patch nearest `point` (coordinates of the cloud, after any scale).
    static PatchSelector near(const Eigen::Vector3d& point);
    /// \returns the selector of the patch whose mean normal is within `tolerance` degrees of `direction`.
    /// \throws std::invalid_argument for a zero or non-finite direction or a tolerance outside (0, 180).
    static PatchSelector normal(const Eigen::Vector3d& direction, double tolerance = 5.0);
    /// \returns "near (x, y, z)" or "normal (x, y, z) within T degrees", as messages and reprs name it.
    std::string describe() const;
};

/// What a patch is, for finding it: its name, area, centroid and mean outward normal.
struct PatchSummary {
    std::string name;
    double area = 0.0;          ///< length^2 (surface files); 0 for a cloud, whose particles carry no area
    Eigen::Vector3d centroid;   ///< area-weighted (surface) or the mean of its particles (cloud)
    Eigen::Vector3d normal;     ///< unit: the area-weighted (surface) or plain (cloud) mean of its normals
    long count = 0;             ///< triangles (surface) or particles (cloud)
};

/// \returns the patches of the closed surface in `path`, as make_surface_cloud finds them
/// (read_surface with `scale`, check_and_orient, find_patches with `feature_angle` in degrees),
/// without making particles; a flipped surface's warning is appended to `warnings` when given.
/// \throws std::invalid_argument for a bad file or surface (as read_surface_cloud).
std::vector<PatchSummary> surface_patches(const std::string& path, double feature_angle = 30.0, double scale = 1.0,
                                          std::vector<std::string>* warnings = nullptr);

/// \returns the patches of a cloud (P entries, in patch id order): centroid and mean normal of
/// its memberships.
std::vector<PatchSummary> cloud_patches(const ParticleSet& particles);

/// \returns the id of the one patch of `particles` that `selector` picks. near: the patch of the
/// boundary particle nearest the point; where that particle lies on several patches (an edge),
/// the patch whose tangent plane there is nearest the point. normal: the patch whose mean normal
/// (cloud_patches) lies within the tolerance.
/// \throws std::invalid_argument when no patch or several match (listing them with their
/// centroids and normals), or for a cloud without boundary particles.
int select_patch(const ParticleSet& particles, const PatchSelector& selector);

}  // namespace sphheat
