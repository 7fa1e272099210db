#include "sphheat/geometry/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

namespace sphheat {

std::string format_number(double v, int precision) {
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

std::string format_point(const Eigen::Vector3d& p) {
    std::ostringstream s;
    s.precision(10);
    s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    return s.str();
}

ParticleSet::ParticleSet(Points positions, Eigen::VectorXd volumes,
                         std::vector<std::string> patch_names,
                         const std::vector<int>& member_particle,
                         const std::vector<int>& member_patch, const Points& member_normal)
    : positions_(std::move(positions)),
      volumes_(std::move(volumes)),
      patch_names_(std::move(patch_names)) {
    const int n = size();
    if (n == 0) throw std::invalid_argument("the particle set is empty");
    if (volumes_.size() != n) {
        throw std::invalid_argument("volumes has " + std::to_string(volumes_.size()) +
                                    " entries but there are " + std::to_string(n) + " particles");
    }
    for (int i = 0; i < n; ++i) {
        if (!positions_.row(i).allFinite()) {
            throw std::invalid_argument("non-finite position for particle " + std::to_string(i) +
                                        ": " + format_point(positions_.row(i).transpose()));
        }
        if (!std::isfinite(volumes_[i]) || volumes_[i] <= 0.0) {
            std::ostringstream s;
            s << "volume " << volumes_[i] << " of " << describe_particle(*this, i)
              << " must be finite and positive";
            throw std::invalid_argument(s.str());
        }
    }
    std::set<std::string> seen;
    for (const auto& name : patch_names_) {
        if (name.empty()) throw std::invalid_argument("a patch name is empty");
        if (!seen.insert(name).second) throw std::invalid_argument("patch name '" + name + "' is given twice");
        if (name == "all") throw std::invalid_argument("'all' is reserved and cannot name a patch");
    }
    const size_t m = member_particle.size();
    if (member_patch.size() != m || static_cast<size_t>(member_normal.rows()) != m) {
        throw std::invalid_argument("boundary memberships: " + std::to_string(m) + " particle indices, " +
                                    std::to_string(member_patch.size()) + " patch ids and " +
                                    std::to_string(member_normal.rows()) + " normals; the three must match");
    }
    const int n_patches = static_cast<int>(patch_names_.size());
    for (size_t k = 0; k < m; ++k) {
        const int i = member_particle[k];
        if (i < 0 || i >= n) {
            throw std::invalid_argument("boundary membership " + std::to_string(k) + " names particle " +
                                        std::to_string(i) + ", outside [0, " + std::to_string(n) + ")");
        }
        if (member_patch[k] < 0 || member_patch[k] >= n_patches) {
            throw std::invalid_argument("boundary membership " + std::to_string(k) + " of " +
                                        describe_particle(*this, i) + " names patch " +
                                        std::to_string(member_patch[k]) + ", outside [0, " +
                                        std::to_string(n_patches) + ")");
        }
        const Eigen::Vector3d nrm = member_normal.row(static_cast<Eigen::Index>(k)).transpose();
        // A normal is a direction: anything shorter than this is no direction at all, whatever
        // the length unit, since normals are dimensionless.
        if (!nrm.allFinite() || nrm.norm() < 1e-12) {
            throw std::invalid_argument("zero or non-finite normal " + format_point(nrm) + " for " +
                                        describe_particle(*this, i) + " on patch '" +
                                        patch_names_[static_cast<size_t>(member_patch[k])] + "'");
        }
    }
    // Group by particle (stable, then by patch id) into CSR form.
    std::vector<size_t> order(m);
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        if (member_particle[a] != member_particle[b]) return member_particle[a] < member_particle[b];
        return member_patch[a] < member_patch[b];
    });
    offsets_.assign(static_cast<size_t>(n) + 1, 0);
    member_patch_.resize(m);
    member_normal_.resize(static_cast<Eigen::Index>(m), 3);
    for (size_t r = 0; r < m; ++r) {
        const size_t k = order[r];
        if (r > 0 && member_particle[k] == member_particle[order[r - 1]] &&
            member_patch[k] == member_patch[order[r - 1]]) {
            throw std::invalid_argument(describe_particle(*this, member_particle[k]) + " is put on patch '" +
                                        patch_names_[static_cast<size_t>(member_patch[k])] + "' twice");
        }
        member_patch_[r] = member_patch[k];
        const Eigen::Vector3d nrm = member_normal.row(static_cast<Eigen::Index>(k)).transpose();
        member_normal_.row(static_cast<Eigen::Index>(r)) = nrm.normalized().transpose();
        ++offsets_[static_cast<size_t>(member_particle[k]) + 1];
    }
    std::partial_sum(offsets_.begin(), offsets_.end(), offsets_.begin());
}

std::vector<std::string> expand_patch_groups(const std::vector<std::string>& patches, const std::vector<std::string>& names) {
    std::vector<std::string> out;
    for (const auto& n : names) {
        if (n == "all" || std::find(patches.begin(), patches.end(), n) != patches.end()) {
            out.push_back(n);
            continue;
        }
        const size_t before = out.size();
        for (const auto& p : patches) {
            // A surface of several bodies names its patches "bodyK.GROUP" or "bodyK.GROUP_J".
            size_t at = 0;
            if (p.compare(0, 4, "body") == 0 && n.compare(0, 4, "body") != 0) {
                const size_t dot = p.find('.');
                if (dot != std::string::npos && dot > 4 && p.find_first_not_of("0123456789", 4) == dot) at = dot + 1;
            }
            if ((p.compare(at, std::string::npos, n) == 0 && at > 0) || (p.size() > n.size() && p.compare(0, n.size() + 1, n + ".") == 0)) {
                out.push_back(p);
                continue;
            }
            if (p.size() > at + n.size() + 1 && p.compare(at, n.size(), n) == 0 && p[at + n.size()] == '_' &&
                p.find_first_not_of("0123456789", at + n.size() + 1) == std::string::npos)
                out.push_back(p);
        }
        if (out.size() == before) out.push_back(n);  // unknown: set_boundary names it
    }
    return out;
}

int ParticleSet::patch_id(const std::string& name) const {
    for (size_t p = 0; p < patch_names_.size(); ++p) {
        if (patch_names_[p] == name) return static_cast<int>(p);
    }
    std::string known;
    for (const auto& p : patch_names_) known += (known.empty() ? "" : ", ") + p;
    throw std::invalid_argument("unknown patch '" + name + "'; the patches are: " +
                                (known.empty() ? std::string("(none)") : known) + " (or 'all')");
}

std::vector<int> ParticleSet::member_particle() const {
    std::vector<int> out(member_patch_.size());
    for (int i = 0; i < size(); ++i) {
        for (int k = patch_begin(i); k < patch_begin(i + 1); ++k) out[static_cast<size_t>(k)] = i;
    }
    return out;
}

void ParticleSet::set_bodies(std::vector<int> ids, std::vector<std::string> names) {
    if (static_cast<int>(ids.size()) != size())
        throw std::invalid_argument("set_bodies: " + std::to_string(ids.size()) + " body ids for " + std::to_string(size()) + " particles");
    for (size_t b = 0; b < names.size(); ++b) {
        if (names[b].empty()) throw std::invalid_argument("set_bodies: body " + std::to_string(b) + " has an empty name");
        for (size_t c = 0; c < b; ++c)
            if (names[c] == names[b]) throw std::invalid_argument("set_bodies: the body name '" + names[b] + "' is repeated");
    }
    for (size_t i = 0; i < ids.size(); ++i)
        if (ids[i] < 0 || ids[i] >= static_cast<int>(names.size()))
            throw std::invalid_argument("set_bodies: particle " + std::to_string(i) + " has body " + std::to_string(ids[i]) + ", outside [0, " +
                                        std::to_string(names.size()) + ")");
    body_ = std::move(ids);
    body_names_ = std::move(names);
}

std::vector<int> ParticleSet::body_ids() const { return body_.empty() ? std::vector<int>(static_cast<size_t>(size()), 0) : body_; }

std::vector<std::string> ParticleSet::body_names() const { return body_names_.empty() ? std::vector<std::string>{"body1"} : body_names_; }

ParticleSet ParticleSet::subset(const std::vector<int>& ids) const {
    const int n = size();
    if (ids.empty()) throw std::invalid_argument("subset: the list of particles is empty");
    std::vector<char> seen(static_cast<size_t>(n), 0);
    size_t m = 0;
    for (size_t q = 0; q < ids.size(); ++q) {
        const int i = ids[q];
        if (i < 0 || i >= n) {
            throw std::invalid_argument("subset: entry " + std::to_string(q) + " names particle " + std::to_string(i) +
                                        ", outside [0, " + std::to_string(n) + ")");
        }
        if (seen[static_cast<size_t>(i)]) throw std::invalid_argument("subset: particle " + std::to_string(i) + " is listed twice");
        seen[static_cast<size_t>(i)] = 1;
        m += static_cast<size_t>(patch_count(i));
    }
    ParticleSet out;
    const Eigen::Index k = static_cast<Eigen::Index>(ids.size());
    out.positions_.resize(k, 3);
    out.volumes_.resize(k);
    out.patch_names_ = patch_names_;
    out.offsets_.assign(ids.size() + 1, 0);
    out.member_patch_.resize(m);
    out.member_normal_.resize(static_cast<Eigen::Index>(m), 3);
    out.source_.resize(ids.size());
    out.body_names_ = body_names_;
    if (!body_.empty()) {
        out.body_.resize(ids.size());
        for (size_t q = 0; q < ids.size(); ++q) out.body_[q] = body_[static_cast<size_t>(ids[q])];
    }
    out.normals_oriented_ = normals_oriented_;
    int at = 0;
    for (size_t q = 0; q < ids.size(); ++q) {
        const int i = ids[q];
        out.positions_.row(static_cast<Eigen::Index>(q)) = positions_.row(i);
        out.volumes_[static_cast<Eigen::Index>(q)] = volumes_[i];
        out.source_[q] = source_index(i);
        for (int p = patch_begin(i); p < patch_begin(i + 1); ++p, ++at) {
            out.member_patch_[static_cast<size_t>(at)] = member_patch_[static_cast<size_t>(p)];
            out.member_normal_.row(at) = member_normal_.row(p);
        }
        out.offsets_[q + 1] = at;
    }
    return out;
}

std::string describe_particle(const ParticleSet& particles, int i) {
    return "particle " + std::to_string(particles.source_index(i)) + " at " +
           format_point(particles.positions().row(i).transpose());
}

}  // namespace sphheat
