#include "sphheat/partition/particle_order.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "sphheat/partition/curve_order.hpp"

namespace sphheat {

std::string to_string(ParticleOrdering o) { return o == ParticleOrdering::morton ? "morton" : "given"; }

ParticleOrdering particle_ordering_from_string(const std::string& name) {
    if (name == "given") return ParticleOrdering::given;
    if (name == "morton") return ParticleOrdering::morton;
    throw std::invalid_argument("unknown particle order '" + name + "'; choose 'given' (the cloud's own order) or 'morton' "
                                "(along a Morton curve inside the solver; inputs and outputs stay in the cloud's order)");
}

ParticleOrder::ParticleOrder(std::vector<int> perm, const ParticleSet& user) : perm_(std::move(perm)) {
    const int n = user.size();
    if (static_cast<int>(perm_.size()) != n)
        throw std::invalid_argument("particle order: " + std::to_string(perm_.size()) + " ids for " + std::to_string(n) + " particles");
    inverse_.assign(static_cast<size_t>(n), -1);
    bool moved = false;
    for (int k = 0; k < n; ++k) {
        const int u = perm_[static_cast<size_t>(k)];
        if (u < 0 || u >= n || inverse_[static_cast<size_t>(u)] >= 0)
            throw std::invalid_argument("particle order: entry " + std::to_string(k) + " = " + std::to_string(u) +
                                        " is out of range or repeated; give a permutation of [0, N)");
        inverse_[static_cast<size_t>(u)] = k;
        moved = moved || u != k;
    }
    if (!moved) {
        perm_.clear();
        inverse_.clear();
        return;
    }
    member_.resize(user.member_patch().size());
    int at = 0;
    for (int k = 0; k < n; ++k) {
        const int u = perm_[static_cast<size_t>(k)];
        for (int m = user.patch_begin(u); m < user.patch_begin(u + 1); ++m) member_[static_cast<size_t>(at++)] = m;
    }
}

ParticleSet ParticleOrder::to_internal(const ParticleSet& cloud) const {
    if (identity()) return cloud;
    return cloud.subset(perm_);
}

std::vector<int> ParticleOrder::ids_to_internal(const std::vector<int>& user_ids) const {
    std::vector<int> out(user_ids.size());
    for (size_t q = 0; q < user_ids.size(); ++q) out[q] = internal(user_ids[q]);
    return out;
}

std::vector<int> ParticleOrder::ids_to_user(const std::vector<int>& internal_ids) const {
    std::vector<int> out(internal_ids.size());
    for (size_t q = 0; q < internal_ids.size(); ++q) out[q] = user(internal_ids[q]);
    return out;
}

SparseRowMatrix ParticleOrder::to_user(const SparseRowMatrix& a, bool rows, bool cols) const {
    if (identity() || (!rows && !cols)) return a;
    const Eigen::Index r = a.rows();
    SparseRowMatrix out(a.rows(), a.cols());
    if (!a.isCompressed()) {
        SparseRowMatrix c = a;
        c.makeCompressed();
        return to_user(c, rows, cols);
    }
    const int* outer = a.outerIndexPtr();
    const int* inner = a.innerIndexPtr();
    const double* val = a.valuePtr();
    int* o = out.outerIndexPtr();
    o[0] = 0;
    // Row u of the result is row internal(u) of a (or row u itself when only columns move).
    auto source_row = [&](Eigen::Index u) { return rows ? internal(static_cast<int>(u)) : static_cast<int>(u); };
    for (Eigen::Index u = 0; u < r; ++u) {
        const int k = source_row(u);
        o[u + 1] = o[u] + (outer[k + 1] - outer[k]);
    }
    out.resizeNonZeros(o[r]);
    int* oi = out.innerIndexPtr();
    double* ov = out.valuePtr();
    std::vector<std::pair<int, double>> row;
    for (Eigen::Index u = 0; u < r; ++u) {
        const int k = source_row(u);
        row.clear();
        for (int p = outer[k]; p < outer[k + 1]; ++p) row.emplace_back(cols ? user(inner[p]) : inner[p], val[p]);
        std::sort(row.begin(), row.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        for (size_t q = 0; q < row.size(); ++q) {
            oi[o[u] + static_cast<int>(q)] = row[q].first;
            ov[o[u] + static_cast<int>(q)] = row[q].second;
        }
    }
    return out;
}

NeighbourList ParticleOrder::to_user(const NeighbourList& nb) const {
    if (identity()) return nb;
    const int n = nb.size();
    NeighbourList out;
    out.offsets.assign(static_cast<size_t>(n) + 1, 0);
    for (int u = 0; u < n; ++u) out.offsets[static_cast<size_t>(u) + 1] = out.offsets[static_cast<size_t>(u)] + nb.count(internal(u));
    out.indices.resize(nb.indices.size());
    for (int u = 0; u < n; ++u) {
        const int k = internal(u);
        auto dst = out.indices.begin() + out.offsets[static_cast<size_t>(u)];
        for (int p = nb.offsets[static_cast<size_t>(k)]; p < nb.offsets[static_cast<size_t>(k) + 1]; ++p)
            *dst++ = user(nb.indices[static_cast<size_t>(p)]);
        std::sort(out.indices.begin() + out.offsets[static_cast<size_t>(u)], out.indices.begin() + out.offsets[static_cast<size_t>(u) + 1]);
    }
    return out;
}

ParticleOrder make_particle_order(ParticleOrdering ordering, const ParticleSet& cloud, double radius) {
    if (ordering == ParticleOrdering::given || cloud.size() < 2) return ParticleOrder();
    return ParticleOrder(morton_order(cloud.positions(), radius), cloud);
}

}  // namespace sphheat
