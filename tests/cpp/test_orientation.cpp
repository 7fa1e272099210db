// The check of user-given normals (discretisation/normal_orientation.hpp) and the choice of a patch
// by place (geometry/patch_select.hpp), on clouds whose truth is known: the CSG cube with an
// octant cut out (concave edges and a concave corner, outward by construction), the same with one
// normal or one patch negated by hand, and the box lattice, whose faces are known exactly.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "sphheat/discretisation/normal_orientation.hpp"
#include "sphheat/geometry/box.hpp"
#include "sphheat/geometry/cloud.hpp"
#include "sphheat/geometry/csg.hpp"
#include "sphheat/geometry/patch_select.hpp"
#include "sphheat/solver.hpp"

using namespace sphheat;

namespace {

ParticleSet octant_cut(double dx) {
    const ShapePtr cube = make_box_shape(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
    const ShapePtr cut = make_renamed(make_box_shape(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2)), "cut.");
    return make_cloud(*make_csg(CsgOp::subtract, cube, cut), dx).particles;
}

// The cloud with the normals of memberships `flip` (or of every membership of patch `patch`) negated.
ParticleSet negated(const ParticleSet& c, const std::vector<int>& flip, int patch = -1) {
    Points n = c.member_normal();
    for (int k : flip) n.row(k) *= -1.0;
    for (Eigen::Index k = 0; k < n.rows(); ++k)
        if (c.member_patch()[static_cast<size_t>(k)] == patch) n.row(k) *= -1.0;
    return ParticleSet(c.positions(), c.volumes(), c.patch_names(), c.member_particle(), c.member_patch(), n);
}

std::string message(const ParticleSet& c, double h) {
    try {
        check_outward_normals(c, find_neighbours(c.positions(), 2.0 * h, 1), 1);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Orientation, GeneratedCloudsAreMarkedAndPassTheUserCheck) {
    const ParticleSet c = octant_cut(0.1);
    EXPECT_TRUE(c.normals_oriented());
    EXPECT_TRUE(make_box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), 0.25).normals_oriented());
    const ParticleSet user = negated(c, {});
    EXPECT_FALSE(user.normals_oriented());
    EXPECT_EQ(message(user, 0.1), "");
    EXPECT_EQ(message(user, 0.15), "");
    EXPECT_TRUE(c.subset({0, 1, 2}).normals_oriented());
}

TEST(Orientation, OneFlippedNormalIsNamed) {
    const ParticleSet c = octant_cut(0.1);
    // A face particle of the concave face x = 0 of the cut (one membership).
    const int patch = c.patch_id("cut.x-");
    int k = -1, i = -1;
    for (int p = 0; p < c.size() && k < 0; ++p)
        if (c.patch_count(p) == 1 && c.member_patch()[static_cast<size_t>(c.patch_begin(p))] == patch && c.positions()(p, 1) > 0.3 &&
            c.positions()(p, 2) > 0.3)
            k = c.patch_begin(p), i = p;
    ASSERT_GE(k, 0);
    const std::string m = message(negated(c, {k}), 0.1);
    EXPECT_NE(m.find("of " + describe_particle(c, i) + " on patch 'cut.x-' points into the solid"), std::string::npos) << m;
    // The Solver refuses it too; the generator's own cloud builds.
    EXPECT_THROW(Solver(negated(c, {k}), 0.1), std::invalid_argument);
    EXPECT_NO_THROW(Solver(c, 0.1));
}

TEST(Orientation, AFlippedPatchIsNamed) {
    const ParticleSet c = octant_cut(0.1);
    const std::string m = message(negated(c, {}, c.patch_id("cut.z-")), 0.1);
    EXPECT_NE(m.find("on patch 'cut.z-' points into the solid, as do the normals at"), std::string::npos) << m;
}

TEST(PatchSelect, NearAndNormalOnTheBox) {
    const ParticleSet b = make_box(Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 1, 0.5), 0.1);
    EXPECT_EQ(b.patch_names()[static_cast<size_t>(select_patch(b, PatchSelector::near(Eigen::Vector3d(1, 0.5, 0.6))))], "z+");
    EXPECT_EQ(b.patch_names()[static_cast<size_t>(select_patch(b, PatchSelector::near(Eigen::Vector3d(2, 0.5, 0.49))))], "x+");
    EXPECT_EQ(b.patch_names()[static_cast<size_t>(select_patch(b, PatchSelector::normal(Eigen::Vector3d(0, -1, 0))))], "y-");
    EXPECT_THROW(select_patch(b, PatchSelector::near(Eigen::Vector3d(2, 1, 0.25))), std::invalid_argument);  // on an edge
    EXPECT_THROW(select_patch(b, PatchSelector::normal(Eigen::Vector3d(1, 1, 0), 50.0)), std::invalid_argument);
    EXPECT_THROW(select_patch(b, PatchSelector::normal(Eigen::Vector3d(1, 1, 0))), std::invalid_argument);  // none within 5
    // cloud_patches: the box faces' particle means are the face centres, exactly the lattice's.
    const std::vector<PatchSummary> s = cloud_patches(b);
    EXPECT_NEAR(s[static_cast<size_t>(b.patch_id("z-"))].centroid.z(), 0.0, 0.0);
    EXPECT_NEAR((s[static_cast<size_t>(b.patch_id("x+"))].normal - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-15);
}
