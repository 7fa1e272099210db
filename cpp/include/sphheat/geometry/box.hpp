#pragma once
/// \file box.hpp
/// Generator of an axis-aligned box lattice with particles on its faces.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "sphheat/geometry/particles.hpp"

namespace sphheat {

/// How the box generator assigns particle volumes.
enum class BoxVolumes : std::uint8_t { uniform = 0, trapezoid = 1 };

/// \returns a uniform lattice filling [lower, upper] with spacing dx, particles on the faces,
/// x varying fastest. The six faces are patches "x-", "x+", "y-", "y+", "z-", "z+" (in this
/// order, outward unit normals); edge particles lie on two patches, corners on three.
/// Volumes: `uniform` gives every particle dx^3 (equal masses, the paper's lattice);
/// `trapezoid` halves it once per face a particle lies on, so the volumes add up to the box's.
/// \throws std::invalid_argument when dx <= 0, upper <= lower on an axis, or an edge length is
/// not a whole multiple of dx (to 1e-9 relative).
ParticleSet make_box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double dx,
                     BoxVolumes volumes = BoxVolumes::uniform);

/// \returns "uniform" or "trapezoid"; box_volumes_from_string is the inverse (throws on others).
std::string to_string(BoxVolumes v);
BoxVolumes box_volumes_from_string(const std::string& name);

}  // namespace sphheat
