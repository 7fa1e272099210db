#include "sphheat/time/forcing.hpp"

namespace sphheat {

void at_stage(SemiDiscrete& p, double time, Eigen::VectorXd& t) {
    if (!p.forcing) return;
    p.forcing->apply(p, time, t);
    for (int i = 0; i < p.size(); ++i)
        if (p.fixed[static_cast<size_t>(i)]) t[i] = p.fixed_value[i];
}

}  // namespace sphheat
