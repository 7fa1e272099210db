#include "sphheat/time/forcing.hpp"

namespace sphheat {

void at_stage(SemiDiscrete& p, double time, Eigen::VectorXd& t) {
    if (!p.forcing) return;
    p.forcing->apply(p, time, t);
    for (int i = 0; i < p.size(); ++i)
        if (p.fixed[static_cast<size_t>(i)]) t[i] = p.fixed_value[i];
}

void fold_face_conditions(const std::vector<int>& rows, const std::vector<int>& begin, const Eigen::VectorXd& beta,
                          const std::vector<MixedMoment>& mixed, const Eigen::VectorXd& c0, const Eigen::VectorXd& c1,
                          Eigen::VectorXd& diag, Eigen::VectorXd& rhs) {
    // The order of the sums is that of the first assembly, so a re-evaluation with unchanged data
    // reproduces it bit for bit.
    for (int i : rows) {
        double d = 0.0, r = 0.0;
        for (int k = begin[static_cast<size_t>(i)]; k < begin[static_cast<size_t>(i) + 1]; ++k) {
            d += beta[k] * c1[k];
            r += beta[k] * c0[k];
        }
        diag[i] = d;
        rhs[i] = r;
    }
    // Edge and corner rows: the mixed derivative n'_a^T H n'_b their stencil cannot reproduce is
    // given by the two face conditions, differentiated along the faces:
    // n'_b . grad(n'_a . grad T) = c1_a kappa_b (and symmetrically); the average is used.
    // With c1 <= 0 and gamma >= 0 the diagonal only grows more negative.
    for (const MixedMoment& mm : mixed) {
        const int i = mm.particle;
        diag[i] -= mm.gamma * c1[mm.a] * c1[mm.b];
        rhs[i] -= 0.5 * mm.gamma * (c1[mm.a] * c0[mm.b] + c1[mm.b] * c0[mm.a]);
    }
}

}  // namespace sphheat
