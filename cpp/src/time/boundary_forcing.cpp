#include "sphheat/time/boundary_forcing.hpp"
#include "sphheat/time/step_kernel.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "sphheat/geometry/particles.hpp"

namespace sphheat {

BoundaryForcing::BoundaryForcing(BoundaryModel model) : m_(std::move(model)) {
    face_varies_.assign(m_.conditions.size(), 0);
    for (size_t p = 0; p < m_.conditions.size(); ++p) {
        const BoundaryCondition& bc = m_.conditions[p];
        if (bc.kind == BoundaryKind::temperature) continue;
        face_varies_[p] = bc.varies() ? 1 : 0;
        faces_vary_ = faces_vary_ || bc.varies();
        operator_varies_ = operator_varies_ || bc.operator_varies();
        radiates_ = radiates_ || bc.radiates();
    }
}

Eigen::VectorXd BoundaryForcing::stiffest(double, const Eigen::VectorXd& t) const {
    Eigen::VectorXd out = t;
    if (!radiates_) return out;
    const int n = static_cast<int>(m_.begin.size()) - 1;
    for (int i = 0; i < n; ++i) {
        for (int k = m_.begin[static_cast<size_t>(i)]; k < m_.begin[static_cast<size_t>(i) + 1]; ++k) {
            const BoundaryCondition& bc = m_.conditions[static_cast<size_t>(m_.patch[static_cast<size_t>(k)])];
            if (bc.radiates()) out[i] = std::max(out[i], bc.radiation_ambient);
        }
    }
    return out;
}

void BoundaryForcing::set_positive(const PositiveLaplacian& stencils, const SparseRowMatrix& direct,
                                   const std::vector<char>& fixed) {
    positive_ = true;
    const int n = static_cast<int>(m_.begin.size()) - 1;
    beta_ = stencils.beta;
    mixed_ = stencils.mixed;
    rows_.clear();
    for (int i = 0; i < n; ++i)
        if (!fixed[static_cast<size_t>(i)] && m_.begin[static_cast<size_t>(i) + 1] > m_.begin[static_cast<size_t>(i)]) rows_.push_back(i);
    diag_index_.assign(static_cast<size_t>(n), -1);
    base_ = Eigen::VectorXd::Zero(n);
    const SparseRowMatrix& w = stencils.weights;
    for (int i : rows_) {
        // The row sum in column order, as assemble_positive_operator takes it.
        double sum = 0.0;
        for (int k = w.outerIndexPtr()[i]; k < w.outerIndexPtr()[i + 1]; ++k) sum += w.valuePtr()[k];
        base_[i] = -sum;
        for (int k = direct.outerIndexPtr()[i]; k < direct.outerIndexPtr()[i + 1]; ++k)
            if (direct.innerIndexPtr()[k] == i) diag_index_[static_cast<size_t>(i)] = k;
        if (diag_index_[static_cast<size_t>(i)] < 0) throw std::logic_error("internal: a free row of the positive operator has no diagonal entry");
    }
    const Eigen::Index m = static_cast<Eigen::Index>(m_.patch.size());
    c0_ = Eigen::VectorXd::Zero(m);
    c1_ = Eigen::VectorXd::Zero(m);
    data_c0_ = Eigen::VectorXd::Zero(m);
    data_c1_ = Eigen::VectorXd::Zero(m);
    diag_ = Eigen::VectorXd::Zero(n);
    rhs_ = Eigen::VectorXd::Zero(n);
}

void BoundaryForcing::set_two_pass(const VectorOperator& k, const std::vector<int>& membership,
                                   const std::vector<std::string>& patch_names) {
    for (size_t p = 0; p < m_.conditions.size(); ++p) {
        if (m_.conditions[p].kind != BoundaryKind::temperature && m_.conditions[p].operator_varies()) {
            throw std::invalid_argument("patch '" + patch_names[p] +
                                        "': a convection coefficient alpha that varies in time needs scheme 'positive' (the "
                                        "paper and damped schemes fold alpha into their gradient operator, which would be "
                                        "rebuilt at every stage); use scheme='positive', or a constant or per-particle alpha");
        }
    }
    two_pass_ = true;
    k_ = k;
    type_i_.clear();
    for (size_t i = 0; i < membership.size(); ++i) {
        if (membership[i] < 0) continue;
        type_i_.push_back(static_cast<int>(i));
        type_i_.push_back(membership[i]);
    }
    kappa_c0_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(membership.size()));
}

void BoundaryForcing::set_fixed(const std::vector<int>& particle, const std::vector<int>& membership) {
    fixed_.clear();
    for (size_t j = 0; j < particle.size(); ++j) {
        const int k = membership[j];
        if (!m_.conditions[static_cast<size_t>(m_.patch[static_cast<size_t>(k)])].value.varies_in_time()) continue;
        fixed_.push_back(particle[j]);
        fixed_.push_back(k);
    }
}

void BoundaryForcing::set_source(const Datum& q) {
    source_ = q;
    source_varies_ = q.varies_in_time();
}

void BoundaryForcing::apply(SemiDiscrete& p, double time, const Eigen::VectorXd& t) {
    for (size_t j = 0; j < fixed_.size(); j += 2) {
        const size_t k = static_cast<size_t>(fixed_[j + 1]);
        p.fixed_value[fixed_[j]] = m_.conditions[static_cast<size_t>(m_.patch[k])].value.at(time, m_.index[k]);
    }
    if (source_varies_) p.source.setConstant(source_.at(time, 0));
    if (!faces_vary_) return;
    if (radiates_) {
        // Radiation needs absolute temperatures: T^4 of a negative T would still cool the body.
        for (int i : rows_) {
            if (!(t[i] < 0.0)) continue;
            for (int k = m_.begin[static_cast<size_t>(i)]; k < m_.begin[static_cast<size_t>(i) + 1]; ++k) {
                const int patch = m_.patch[static_cast<size_t>(k)];
                if (!m_.conditions[static_cast<size_t>(patch)].radiates()) continue;
                std::ostringstream s;
                s << "temperature " << format_number(t[i], 6) << " K of particle "
                  << (m_.ids.empty() ? i : m_.ids[static_cast<size_t>(i)]);
                if (m_.positions.rows() > i) s << " at " << format_point(m_.positions.row(i).transpose());
                s << " on radiating patch '"
                  << (static_cast<size_t>(patch) < m_.patch_names.size() ? m_.patch_names[static_cast<size_t>(patch)] : std::to_string(patch))
                  << "' is negative at t = " << format_number(time, 6)
                  << ": radiation needs absolute temperatures in kelvin (check the initial and boundary data, or reduce dt)";
                throw std::runtime_error(s.str());
            }
        }
    }
    if (positive_) {
        // Every membership is evaluated (constant ones too: the fold sums over all of a row's
        // memberships); O(M) per stage.
        for (int i : rows_) {
            for (int k = m_.begin[static_cast<size_t>(i)]; k < m_.begin[static_cast<size_t>(i) + 1]; ++k) {
                const FaceCoefficients f =
                    face_coefficients(m_.conditions[static_cast<size_t>(m_.patch[static_cast<size_t>(k)])], time,
                                      m_.index[static_cast<size_t>(k)], m_.scale[k], t[i]);
                c0_[k] = f.c0;
                c1_[k] = f.c1;
                if (!radiates_) continue;
                // The data part alone, for the slopes along the faces (fold_face_conditions):
                // without radiation's linearisation about T* (face_coefficients' terms).
                data_c0_[k] = f.c0;
                data_c1_[k] = f.c1;
                const BoundaryCondition& bc = m_.conditions[static_cast<size_t>(m_.patch[static_cast<size_t>(k)])];
                if (!bc.radiates() || bc.kind == BoundaryKind::temperature) continue;
                const double e = bc.emissivity * stefan_boltzmann * m_.scale[k];
                const double t3 = t[i] * t[i] * t[i], ta2 = bc.radiation_ambient * bc.radiation_ambient;
                data_c1_[k] += 4.0 * e * t3;
                data_c0_[k] -= e * (ta2 * ta2 + 3.0 * t3 * t[i]);
            }
        }
        fold_face_conditions(rows_, m_.begin, beta_, mixed_, c0_, c1_, diag_, rhs_, radiates_ ? &data_c0_ : nullptr,
                             radiates_ ? &data_c1_ : nullptr);
        double* val = p.direct.valuePtr();
        bool changed = false;
        for (int i : rows_) {
            p.direct_b[i] = p.inv_rho_c[i] * rhs_[i];
            if (!operator_varies_) continue;
            const double v = p.inv_rho_c[i] * (base_[i] + diag_[i]);
            double& a = val[diag_index_[static_cast<size_t>(i)]];
            if (a != v) {
                a = v;
                refresh_float_row(p, i);  // the float32 step's copy (a no-op without one)
                changed = true;
            }
        }
        if (changed) ++p.operator_version;
    }
    if (two_pass_) {
        for (size_t j = 0; j < type_i_.size(); j += 2) {
            const int i = type_i_[j];
            const size_t k = static_cast<size_t>(type_i_[j + 1]);
            kappa_c0_[i] = face_coefficients(m_.conditions[static_cast<size_t>(m_.patch[k])], time, m_.index[k],
                                             m_.scale[static_cast<Eigen::Index>(k)], t[i])
                               .c0;
        }
        for (int d = 0; d < 3; ++d) p.g0.col(d) = k_.comp[static_cast<size_t>(d)] * kappa_c0_;
    }
}

}  // namespace sphheat
