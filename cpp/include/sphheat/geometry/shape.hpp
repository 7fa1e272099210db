#pragma once
/// \file shape.hpp
/// Analytic solids (box, cylinder, sphere) behind one interface: signed distance, outward normal,
/// named patches and a surface sampler. csg.hpp composes them; cloud.hpp turns any of them into
/// a ParticleSet.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/geometry/lattice_fill.hpp"

namespace sphheat {

/// One patch a surface point lies on, with that patch's outward unit normal there.
struct Membership {
    int patch = -1;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

/// What part of the surface a sample lies on.
enum class FeatureKind : std::uint8_t {
    face = 0,    ///< inside one smooth patch
    edge = 1,    ///< on a sharp edge, where two patches meet
    corner = 2,  ///< where three or more patches meet (a fixed particle)
};

/// A boundary particle proposed by a surface sampler.
struct SurfaceSample {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    FeatureKind kind = FeatureKind::face;
    std::vector<Membership> members;  ///< one per patch, in increasing patch id
};

/// A solid with a closed surface split into named patches. All lengths are in the user's unit.
/// Implementations are immutable and safe to query from several threads.
class Shape {
public:
    virtual ~Shape() = default;
    /// \returns the signed distance to the surface (< 0 inside); exact for the primitives, a
    /// lower bound of the distance (1-Lipschitz, correct sign) for CSG combinations.
    virtual double distance(const Eigen::Vector3d& p) const = 0;
    /// \returns the outward unit normal of the surface point nearest to p (the distance's
    /// gradient; at an edge or corner, the normal of one adjacent patch).
    virtual Eigen::Vector3d normal(const Eigen::Vector3d& p) const = 0;
    /// Sets the axis-aligned box [lower, upper] that holds the solid.
    virtual void bounds(Eigen::Vector3d& lower, Eigen::Vector3d& upper) const = 0;
    /// \returns the solid's volume: exact for the primitives; for CSG combinations, an adaptive
    /// integral with cells down to `resolution` (length).
    virtual double volume(double resolution) const = 0;
    /// \returns true when volume() is exact (no quadrature).
    virtual bool volume_is_exact() const { return true; }
    /// \returns the P patch names; patch ids index this list.
    virtual std::vector<std::string> patch_names() const = 0;
    /// Appends the patches that pass within `tol` of p (a surface point), each with its outward
    /// normal at p, in increasing patch id: one on a face, two on an edge, three at a corner.
    virtual void patches_at(const Eigen::Vector3d& p, double tol, std::vector<Membership>& out) const = 0;
    /// \returns boundary particles on the surface at spacing about dx: corners, then edges at
    /// spacing dx along them, then the faces (structured where flat or developable, an even
    /// spiral lattice on a sphere). \throws std::invalid_argument for dx <= 0.
    virtual std::vector<SurfaceSample> sample_surface(double dx) const = 0;
    /// \returns the lattice of interior particles for spacing dx (default: centred_lattice over
    /// the bounds); it must cover the bounds.
    virtual Lattice lattice(double dx) const;
    /// \returns a one-line description, e.g. "box [0, 1] x [0, 1] x [0, 2]".
    virtual std::string describe() const = 0;
};

using ShapePtr = std::shared_ptr<const Shape>;

/// \returns the box [lower, upper] with patches "x-", "x+", "y-", "y+", "z-", "z+" (the order of
/// make_box). Its faces are sampled on make_box's lattice (edge lengths rounded to whole
/// multiples of the spacing, so any dx works). \throws std::invalid_argument unless lower < upper
/// on every axis (naming the axis) and both are finite.
ShapePtr make_box_shape(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper);

/// \returns the solid cylinder of `radius` and `length` whose axis runs through `centre` (its
/// midpoint) along `axis` (normalised here), with patches "side", "bottom" (at centre -
/// length/2 axis, normal -axis) and "top". Rims are sharp edges (type II); the side is sampled
/// on a structured (angle, height) grid, the caps on concentric rings.
/// \throws std::invalid_argument for a non-positive radius or length or a zero axis.
ShapePtr make_cylinder(const Eigen::Vector3d& centre, double radius, double length,
                       const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ());

/// \returns the solid sphere with one patch "surface", sampled by a Fibonacci spiral lattice
/// (about one particle per sqrt(3)/2 dx^2 of area, so that neighbours are about dx apart).
/// \throws std::invalid_argument for a non-positive radius.
ShapePtr make_sphere(const Eigen::Vector3d& centre, double radius);

/// \returns `shape` with its patches renamed: a name found in `names` becomes its value, every
/// other gets `prefix` in front. \throws std::invalid_argument for a key of `names` that is not
/// a patch of the shape (listing the patches) or when the new names are not distinct.
ShapePtr make_renamed(ShapePtr shape, const std::string& prefix, const std::map<std::string, std::string>& names = {});

}  // namespace sphheat
