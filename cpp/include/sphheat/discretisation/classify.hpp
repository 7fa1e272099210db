#pragma once
/// \file classify.hpp
/// Classification of particles by the boundary treatment they get (paper Fig. 1).

#include <cstdint>
#include <string>
#include <vector>

#include "sphheat/physics/boundary_conditions.hpp"
#include "sphheat/geometry/particles.hpp"

namespace sphheat {

/// How a particle's gradient is formed.
enum class ParticleClass : std::uint8_t {
    interior = 0,   ///< on no patch: plain least-squares gradient (eqs. 3-4).
    dirichlet = 1,  ///< on at least one temperature patch: T imposed, plain gradient.
    type_i = 2,     ///< on exactly one flux/convection patch: condition built into the fit (eqs. 10-13).
    type_ii = 3,    ///< on several flux/convection patches (edge, corner): interpolated (eqs. 14-16).
};

/// \returns "interior", "dirichlet", "type_i" or "type_ii".
std::string to_string(ParticleClass c);

/// Class of every particle and the patch whose condition governs it.
struct Classification {
    std::vector<ParticleClass> cls;  ///< N classes
    /// N membership indices (into ParticleSet::member_patch()): the governing temperature patch of a
    /// Dirichlet particle (the one with the lowest id), the single patch of a type I particle, -1 else.
    std::vector<int> membership;
};

/// Classifies the particles given one condition per patch (`per_patch` has P entries).
/// Where a temperature patch meets a flux or convection patch, the temperature wins.
/// `overrides` (empty, or N entries: -1 none, else type_i or type_ii as an integer) forces the
/// class of non-Dirichlet boundary particles; a forced type I particle is governed by its first
/// membership.
Classification classify(const ParticleSet& particles, const std::vector<BoundaryCondition>& per_patch,
                        const std::vector<std::int8_t>& overrides = {});

}  // namespace sphheat
