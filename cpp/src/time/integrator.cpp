#include "sphheat/time/integrator.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sphheat/time/explicit_integrators.hpp"
#include "sphheat/time/linear_solve.hpp"
#include "sphheat/time/theta_method.hpp"

namespace sphheat {

std::unique_ptr<Integrator> make_integrator(const IntegratorOptions& o) {
    if (!(o.tol > 0.0 && o.tol < 1.0)) {
        std::ostringstream s;
        s << "integrator tol = " << o.tol << " must be in (0, 1)";
        throw std::invalid_argument(s.str());
    }
    if (!(o.nonlinear_tol > 0.0 && o.nonlinear_tol < 1.0)) {
        std::ostringstream s;
        s << "integrator nonlinear_tol = " << o.nonlinear_tol << " must be in (0, 1)";
        throw std::invalid_argument(s.str());
    }
    if (o.max_nonlinear_iterations < 1)
        throw std::invalid_argument("integrator max_nonlinear_iterations = " + std::to_string(o.max_nonlinear_iterations) + " must be >= 1");
    if (o.max_iterations < 1) throw std::invalid_argument("integrator max_iterations = " + std::to_string(o.max_iterations) + " must be >= 1");
    if (o.name == "euler") return std::make_unique<EulerIntegrator>(o);
    if (o.name == "rk2") return std::make_unique<Rk2Integrator>(o);
    if (o.name == "rkl2") return std::make_unique<Rkl2Integrator>(o);
    if (o.name == "theta") return std::make_unique<ThetaIntegrator>(o);
    throw std::invalid_argument("unknown integrator '" + o.name +
                                "'; choose 'euler' (the default), 'rk2', 'rkl2' (super-time-stepping) or 'theta' (implicit)");
}

}  // namespace sphheat
