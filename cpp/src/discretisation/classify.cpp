#include "sphheat/discretisation/classify.hpp"

#include <stdexcept>

namespace sphheat {

std::string to_string(ParticleClass c) {
    switch (c) {
        case ParticleClass::interior: return "interior";
        case ParticleClass::dirichlet: return "dirichlet";
        case ParticleClass::type_i: return "type_i";
        case ParticleClass::type_ii: return "type_ii";
    }
    return "unknown";
}

Classification classify(const ParticleSet& particles, const std::vector<BoundaryCondition>& per_patch,
                        const std::vector<std::int8_t>& overrides) {
    if (per_patch.size() != particles.patch_names().size()) {
        throw std::invalid_argument("classify: " + std::to_string(per_patch.size()) + " conditions for " +
                                    std::to_string(particles.patch_names().size()) + " patches");
    }
    const int n = particles.size();
    Classification out;
    out.cls.assign(static_cast<size_t>(n), ParticleClass::interior);
    out.membership.assign(static_cast<size_t>(n), -1);
    for (int i = 0; i < n; ++i) {
        const int begin = particles.patch_begin(i), end = particles.patch_begin(i + 1);
        if (begin == end) continue;
        int dirichlet = -1;
        for (int k = begin; k < end && dirichlet < 0; ++k) {
            if (per_patch[static_cast<size_t>(particles.member_patch()[static_cast<size_t>(k)])].kind ==
                BoundaryKind::temperature)
                dirichlet = k;
        }
        if (dirichlet >= 0) {
            out.cls[static_cast<size_t>(i)] = ParticleClass::dirichlet;
            out.membership[static_cast<size_t>(i)] = dirichlet;
        } else if (!overrides.empty() && overrides[static_cast<size_t>(i)] >= 0) {
            out.cls[static_cast<size_t>(i)] = static_cast<ParticleClass>(overrides[static_cast<size_t>(i)]);
            out.membership[static_cast<size_t>(i)] = out.cls[static_cast<size_t>(i)] == ParticleClass::type_i ? begin : -1;
        } else if (end - begin == 1) {
            out.cls[static_cast<size_t>(i)] = ParticleClass::type_i;
            out.membership[static_cast<size_t>(i)] = begin;
        } else {
            out.cls[static_cast<size_t>(i)] = ParticleClass::type_ii;
        }
    }
    return out;
}

}  // namespace sphheat
