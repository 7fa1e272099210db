#include "sphheat/time/radiation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sphheat/parallel.hpp"

namespace sphheat {

RadiationForcing::RadiationForcing(const ParticleSet& particles, const PositiveLaplacian& stencils, const Eigen::VectorXd& c0,
                                   const Eigen::VectorXd& c1, const Eigen::VectorXd& coefficient, const Eigen::VectorXd& ambient,
                                   const Eigen::VectorXd& inv_rho_c, const std::vector<char>& fixed, const SparseRowMatrix& direct)
    : beta_(stencils.beta), c0_lin_(c0), c1_lin_(c1), coefficient_(coefficient), ambient4_(ambient.array().pow(4).matrix()),
      c0_(c0), c1_(c1) {
    const int n = particles.size();
    const SparseRowMatrix& w = stencils.weights;
    // Mixed moments are listed by particle (PositiveLaplacian::mixed): index each particle's first.
    std::vector<int> mixed_first(static_cast<size_t>(n) + 1, 0);
    for (const MixedMoment& mm : stencils.mixed) ++mixed_first[static_cast<size_t>(mm.particle) + 1];
    for (int i = 0; i < n; ++i) mixed_first[static_cast<size_t>(i) + 1] += mixed_first[static_cast<size_t>(i)];
    for (int i = 0; i < n; ++i) {
        if (fixed[static_cast<size_t>(i)]) continue;
        int rad = -1;
        double amb = 0.0;
        for (int k = particles.patch_begin(i); k < particles.patch_begin(i + 1); ++k) {
            if (coefficient[k] > 0.0) {
                if (rad < 0) rad = k;
                amb = std::max(amb, ambient[k]);
            }
        }
        if (rad < 0) continue;
        Row r{};
        r.particle = i;
        r.diag = -1;
        for (int q = direct.outerIndexPtr()[i]; q < direct.outerIndexPtr()[i + 1]; ++q)
            if (direct.innerIndexPtr()[q] == i) r.diag = q;
        if (r.diag < 0) throw std::logic_error("internal: radiating row without a diagonal entry");
        // The same summation order as assemble_positive_operator, so a relinearisation about the
        // assembly's own data reproduces its diagonal bit for bit.
        double sum = 0.0;
        for (int q = w.outerIndexPtr()[i]; q < w.outerIndexPtr()[i + 1]; ++q) sum += w.valuePtr()[q];
        r.wsum = sum;
        r.scale = inv_rho_c[i];
        r.k_begin = particles.patch_begin(i);
        r.k_end = particles.patch_begin(i + 1);
        r.mixed_begin = static_cast<int>(mixed_.size());
        for (int q = mixed_first[static_cast<size_t>(i)]; q < mixed_first[static_cast<size_t>(i) + 1]; ++q)
            mixed_.push_back(stencils.mixed[static_cast<size_t>(q)]);
        r.mixed_end = static_cast<int>(mixed_.size());
        r.ambient_max = amb;
        r.radiating = rad;
        rows_.push_back(r);
        where_.push_back(describe_particle(particles, i) + " on radiating patch '" +
                         particles.patch_names()[static_cast<size_t>(particles.member_patch()[static_cast<size_t>(rad)])] + "'");
    }
}

void RadiationForcing::update(SemiDiscrete& p, double time, const Eigen::VectorXd& t_star) {
    const int nr = rows();
    // Checked serially first: a throw must not leave an OpenMP region.
    for (int r = 0; r < nr; ++r) {
        const double ti = t_star[rows_[static_cast<size_t>(r)].particle];
        if (ti < 0.0) {
            throw std::runtime_error("temperature " + format_number(ti, 6) + " K of " + where_[static_cast<size_t>(r)] +
                                     " is negative at t = " + format_number(time, 6) +
                                     ": radiation needs absolute temperatures in kelvin (check the initial and boundary "
                                     "data, or reduce dt)");
        }
    }
    double* val = p.direct.valuePtr();
#pragma omp parallel for schedule(static) num_threads(resolve_thread_count(p.threads))
    for (int r = 0; r < nr; ++r) {
        const Row& row = rows_[static_cast<size_t>(r)];
        const double ts = t_star[row.particle];
        const double ts3 = ts * ts * ts;
        double diag = 0.0, rhs = 0.0;
        for (int k = row.k_begin; k < row.k_end; ++k) {
            const double a = coefficient_[k];
            c1_[k] = a > 0.0 ? c1_lin_[k] - 4.0 * a * ts3 : c1_lin_[k];
            c0_[k] = a > 0.0 ? c0_lin_[k] + a * (ambient4_[k] + 3.0 * ts3 * ts) : c0_lin_[k];
            diag += beta_[k] * c1_[k];
            rhs += beta_[k] * c0_[k];
        }
        // Edge and corner terms as Solver::prepare_positive folds them: with c1 = dkappa/dT at T*,
        // the product c1_a kappa_b is the derivative of face a's condition along face b at T*.
        for (int q = row.mixed_begin; q < row.mixed_end; ++q) {
            const MixedMoment& mm = mixed_[static_cast<size_t>(q)];
            diag -= mm.gamma * c1_[mm.a] * c1_[mm.b];
            rhs -= 0.5 * mm.gamma * (c1_[mm.a] * c0_[mm.b] + c1_[mm.b] * c0_[mm.a]);
        }
        val[row.diag] = row.scale * (-row.wsum + diag);
        p.direct_b[row.particle] = row.scale * rhs;
    }
}

Eigen::VectorXd RadiationForcing::stiffest(const Eigen::VectorXd& t) const {
    Eigen::VectorXd out = t;
    for (const Row& r : rows_) out[r.particle] = std::max(out[r.particle], r.ambient_max);
    return out;
}

}  // namespace sphheat
