#pragma once
/// \file cloud_report.hpp
/// What a cloud generator reports about the cloud it made: counts per patch and class, the volume
/// check, the smallest spacing, warnings and the time per stage.

#include <string>
#include <utility>
#include <vector>

#include "sphheat/geometry/particles.hpp"

namespace sphheat {

/// Summary of a generated cloud (the text of `sphheat check` and of Python's cloud_report).
struct CloudReport {
    std::vector<std::string> patch_names;  ///< P names, as in the ParticleSet
    std::vector<int> n_per_patch;          ///< P counts of particles on each patch
    int n_interior = 0;     ///< particles on no patch
    int n_face = 0;         ///< particles on one patch (type I under a flux/convection condition)
    int n_edge = 0;         ///< particles on two patches (type II)
    int n_corner = 0;       ///< particles on three or more patches (type II)
    double volume = 0.0;        ///< sum of the particle volumes (length^3)
    double exact_volume = 0.0;  ///< the solid's volume (<= 0: unknown, no volume check)
    bool volume_exact = true;   ///< false when exact_volume is an integral (CSG shapes), not a formula
    double volume_error = 0.0;  ///< |volume - exact_volume| / exact_volume (0 when exact_volume is unknown)
    /// Smallest distance between two particles over dx (over the mean spacing cbrt(V/N) when dx
    /// is unknown, i.e. <= 0).
    double min_spacing_over_dx = 0.0;
    int closest[2] = {-1, -1};  ///< the closest pair
    double dx = 0.0;
    /// Ratio of the boundary particles' volumes to their geometric estimate (the fraction of a
    /// dx-cube around each that lies inside); near 1 when the boundary sampling density is right.
    double boundary_volume_scale = 1.0;
    int n_triangles = 0;      ///< triangles of the surface (0 for analytic shapes)
    int n_feature_edges = 0;  ///< mesh edges between different patches
    int n_zero_area_dropped = 0;  ///< surface triangles dropped for zero area (after welding)
    int n_duplicate_dropped = 0;  ///< surface triangles dropped as repeats
    int n_welded = 0;             ///< surface vertices merged into another within the weld tolerance
    int n_shells = 0;             ///< closed shells of the surface (0 for analytic shapes)
    int n_bodies = 1;             ///< solids made of them
    double overlap_volume = 0.0;  ///< volume shared by overlapping shells (length^3, estimated)
    std::vector<std::string> warnings;                       ///< e.g. a surface flipped outward
    std::vector<std::pair<std::string, double>> stage_seconds;  ///< wall time per stage

    /// \returns the multi-line text printed by `sphheat check`.
    std::string to_string() const;
};

/// Fills the counts (per patch, per class), the volume sum and its error against exact_volume,
/// and the smallest spacing over dx of `particles` into `report` (other fields untouched).
/// \note The smallest spacing is found with a bucket grid of cell dx; pairs farther than dx
/// apart are not examined, so a cloud whose particles are all farther apart reports >= 1.
/// `min_spacing` >= 0 is taken as the smallest spacing already found (length unit).
void summarise_cloud(const ParticleSet& particles, double dx, double exact_volume, CloudReport& report,
                     double min_spacing = -1.0);

/// \returns the report of any cloud against a reference volume (exact_volume <= 0: no volume
/// check) at spacing dx (<= 0: unknown; the spacing is then measured against cbrt(V/N)).
CloudReport report_cloud(const ParticleSet& particles, double dx, double exact_volume, bool volume_exact = true);

/// \returns the smallest distance between two of the N x 3 points, looking only at pairs closer
/// than `radius` (the value `radius` when there are none); `first` and `second` get the pair
/// (untouched when there is none). Parallel over points on `threads` (0: default); the result
/// does not depend on the thread count.
double smallest_spacing(const Points& x, double radius, int* first = nullptr, int* second = nullptr, int threads = 0);

}  // namespace sphheat
