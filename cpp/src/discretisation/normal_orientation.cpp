#include "sphheat/discretisation/normal_orientation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphheat {

namespace {

// cos 45 degrees: the half-angle of the double cone about a normal in which witnesses count.
constexpr double cone = 0.70710678118654752;

// The normal of patch p at particle j, or a zero vector where j is not on p.
Eigen::Vector3d normal_on(const ParticleSet& particles, int j, int p) {
    for (int k = particles.patch_begin(j); k < particles.patch_begin(j + 1); ++k)
        if (particles.member_patch()[static_cast<size_t>(k)] == p) return particles.member_normal().row(k).transpose();
    return Eigen::Vector3d::Zero();
}

std::string describe_membership(const ParticleSet& particles, int i, int k) {
    const Eigen::Vector3d n = particles.member_normal().row(k).transpose();
    return "the normal " + format_point(n) + " of " + describe_particle(particles, i) + " on patch '" +
           particles.patch_names()[static_cast<size_t>(particles.member_patch()[static_cast<size_t>(k)])] + "'";
}

}  // namespace

void check_outward_normals(const ParticleSet& particles, const NeighbourList& nb, int threads) {
    const Points& x = particles.positions();
    const int n = particles.size();
    const size_t m = particles.member_patch().size();
    // Per membership: 1 where the side test fails; 1 where the patch's neighbours disagree.
    std::vector<char> outer(m, 0), disagree(m, 0);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (int i = 0; i < n; ++i) {
        if (particles.patch_count(i) == 0) continue;
        const int b = nb.offsets[static_cast<size_t>(i)], e = nb.offsets[static_cast<size_t>(i) + 1];
        // The neighbours that witness solid: interior particles, and boundary particles that have
        // i on the inner side of each of their normals (or in its plane, to round-off). Those that face i (across a hole, a gap
        // or a concave edge) bound solid on their far side and say nothing of i's side.
        std::vector<char> witness(static_cast<size_t>(e - b), 1);
        for (int q = b; q < e; ++q) {
            const int j = nb.indices[static_cast<size_t>(q)];
            const Eigen::Vector3d back = (x.row(i) - x.row(j)).transpose();
            for (int mm = particles.patch_begin(j); mm < particles.patch_begin(j + 1); ++mm)
                if (particles.member_normal().row(mm).dot(back.transpose()) > 1e-9 * back.norm()) witness[static_cast<size_t>(q - b)] = 0;
        }
        for (int k = particles.patch_begin(i); k < particles.patch_begin(i + 1); ++k) {
            const Eigen::Vector3d nrm = particles.member_normal().row(k).transpose();
            const int p = particles.member_patch()[static_cast<size_t>(k)];
            // Witnesses count only up to the nearest particle that faces i in each cone: beyond a
            // surface that faces i lies a gap, and the solid across it is not i's.
            double ahead = std::numeric_limits<double>::infinity(), behind = ahead;
            for (int q = b; q < e; ++q) {
                const int j = nb.indices[static_cast<size_t>(q)];
                if (witness[static_cast<size_t>(q - b)] || particles.patch_count(j) == 0) continue;
                const Eigen::Vector3d d = (x.row(j) - x.row(i)).transpose();
                const double r = d.norm(), along = nrm.dot(d);
                if (along >= cone * r) ahead = std::min(ahead, r);
                if (-along >= cone * r) behind = std::min(behind, r);
            }
            double side = 0.0;
            int agree = 0, against = 0;
            for (int q = b; q < e; ++q) {
                const int j = nb.indices[static_cast<size_t>(q)];
                if (witness[static_cast<size_t>(q - b)]) {
                    const Eigen::Vector3d d = (x.row(j) - x.row(i)).transpose();
                    const double r = d.norm(), along = nrm.dot(d);
                    // Only what lies ahead of or behind the face (within 45 degrees of its normal
                    // line): solid beside a small feature, below a raised stroke or a lip, is
                    // on both sides of the normal's plane and says nothing of its direction.
                    if ((along >= cone * r && r < ahead) || (-along >= cone * r && r < behind)) side += along / (r * r * r);
                }
                const double c = nrm.dot(normal_on(particles, j, p));
                agree += c > 0.0;
                against += c < 0.0;
            }
            outer[static_cast<size_t>(k)] = side > 0.0;
            disagree[static_cast<size_t>(k)] = against >= agree;
        }
    }
    // A patch given inward normals: its normals agree with each other, so only the side tells.
    const size_t n_patches = particles.patch_names().size();
    std::vector<long> members(n_patches, 0), wrong(n_patches, 0);
    std::vector<int> first(n_patches, -1), first_member(n_patches, -1);
    for (int i = 0; i < n; ++i)
        for (int k = particles.patch_begin(i); k < particles.patch_begin(i + 1); ++k) {
            const size_t p = static_cast<size_t>(particles.member_patch()[static_cast<size_t>(k)]);
            ++members[p];
            if (!outer[static_cast<size_t>(k)]) continue;
            ++wrong[p];
            if (first[p] < 0) {
                first[p] = i;
                first_member[p] = k;
            }
        }
    // Every such patch is named, the largest share first: one flipped patch facing another
    // across a gap turns the other's witnesses too, and only their list names both.
    std::vector<size_t> flipped;
    for (size_t p = 0; p < n_patches; ++p)
        if (2 * wrong[p] > members[p]) flipped.push_back(p);
    std::stable_sort(flipped.begin(), flipped.end(), [&](size_t a, size_t b) {
        return static_cast<double>(wrong[a]) / static_cast<double>(members[a]) > static_cast<double>(wrong[b]) / static_cast<double>(members[b]);
    });
    if (!flipped.empty()) {
        const size_t p = flipped.front();
        std::string others;
        for (size_t q = 1; q < flipped.size(); ++q)
            others += (q == 1 ? "; so do those of patch '" : ", '") + particles.patch_names()[flipped[q]] + "' (" +
                      std::to_string(wrong[flipped[q]]) + " of " + std::to_string(members[flipped[q]]) + ")";
        throw std::invalid_argument(describe_membership(particles, first[p], first_member[p]) +
                                    " points into the solid, as do the normals at " + std::to_string(wrong[p]) + " of the patch's " +
                                    std::to_string(members[p]) + " particles" + others +
                                    ": the particles inside the solid lie on their outer side; normals must point outward");
    }
    // A single flipped normal: inside particles on its outer side, and the patch's other normals opposite.
    for (int i = 0; i < n; ++i)
        for (int k = particles.patch_begin(i); k < particles.patch_begin(i + 1); ++k) {
            if (!outer[static_cast<size_t>(k)] || !disagree[static_cast<size_t>(k)]) continue;
            throw std::invalid_argument(describe_membership(particles, i, k) +
                                        " points into the solid: the particles inside the solid lie on its outer side and its "
                                        "neighbours on that patch have the opposite normal; normals must point outward");
        }
}

}  // namespace sphheat
