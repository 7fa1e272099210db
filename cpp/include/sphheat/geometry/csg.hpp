#pragma once
/// \file csg.hpp
/// Union, difference and intersection of shapes (constructive solid geometry).
///
/// The result keeps the operands' patches: ids of `a` first, then those of `b` (rename operands
/// with make_renamed when their names collide). Its surface samples are the operands' samples
/// that lie on the result's surface, plus the curves where the two surfaces cross, traced and
/// sampled at spacing dx as sharp edges (each point on one patch of each operand, with both
/// normals), with corners where such a curve meets an operand's own edge. Operand samples closer
/// than 0.6 dx to a curve sample are dropped. Faces of the two operands that lie in one plane
/// (coplanar, touching) are not supported and raise an error at sampling: let one operand reach
/// past the other.

#include "sphheat/geometry/shape.hpp"

namespace sphheat {

/// The three operations.
enum class CsgOp : std::uint8_t { unite = 0, subtract = 1, intersect = 2 };

/// \returns a ∪ b, a \ b or a ∩ b. Patches of b in a difference get normals pointing out of the
/// result (into b). \throws std::invalid_argument when a patch name occurs in both operands
/// (naming it; rename one operand).
ShapePtr make_csg(CsgOp op, ShapePtr a, ShapePtr b);

}  // namespace sphheat
