// pybind11 binding of the sphheat library: the module sphheat_core._core. Thin by design: every
// branch, loop and formula lives in C++; lambdas here only convert arrays and return values.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "sphheat/geometry/box.hpp"
#include "sphheat/verification/error_measures.hpp"
#include "sphheat/verification/exact.hpp"
#include "sphheat/discretisation/kernel.hpp"
#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/parallel.hpp"
#include "sphheat/solver.hpp"

namespace py = pybind11;
using namespace sphheat;
using ArrayIn = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace {

ArrayView view(const ArrayIn& a) {
    ArrayView v;
    v.data = a.data();
    for (py::ssize_t d = 0; d < a.ndim(); ++d) v.shape.push_back(static_cast<long>(a.shape(d)));
    return v;
}

py::tuple neighbour_tuple(const NeighbourList& nb) {
    return py::make_tuple(py::array_t<int>(static_cast<py::ssize_t>(nb.offsets.size()), nb.offsets.data()),
                          py::array_t<int>(static_cast<py::ssize_t>(nb.indices.size()), nb.indices.data()));
}

std::vector<std::string> one(const std::string& s) { return {s}; }

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "sphheat: meshless symmetric particle method for transient heat conduction (C++ core)";
    m.attr("__version__") = SPHHEAT_VERSION;

    py::enum_<ParticleClass>(m, "ParticleClass", "How a particle's gradient is formed.")
        .value("interior", ParticleClass::interior)
        .value("dirichlet", ParticleClass::dirichlet)
        .value("type_i", ParticleClass::type_i)
        .value("type_ii", ParticleClass::type_ii);

    m.def("default_thread_count", &default_thread_count, "OMP_NUM_THREADS when set, else 2.");
    m.def("have_openmp", &have_openmp);
    m.def("kernel_value", [](const std::string& name, double d, double h) { return make_kernel(name)->value(d, h); },
          py::arg("name"), py::arg("d"), py::arg("h"), "W(d, h) of the named kernel.");
    m.def("kernel_derivative", [](const std::string& name, double d, double h) { return make_kernel(name)->derivative(d, h); },
          py::arg("name"), py::arg("d"), py::arg("h"), "dW/dd of the named kernel.");
    m.def("find_neighbours", [](const Points& x, double radius, int threads) { return neighbour_tuple(find_neighbours(x, radius, threads)); },
          py::arg("positions"), py::arg("radius"), py::arg("threads") = 0,
          "Cell-list neighbour search: (offsets (N+1,), indices) of all pairs closer than radius.");
    m.def("find_neighbours_brute_force", [](const Points& x, double radius) { return neighbour_tuple(find_neighbours_brute_force(x, radius)); },
          py::arg("positions"), py::arg("radius"));
    m.def("error_measures", [](const Eigen::VectorXd& computed, const Eigen::VectorXd& exact) {
              const ErrorMeasures e = error_measures(computed, exact);
              return py::make_tuple(e.re1, e.re2, e.re2_at);
          }, py::arg("computed"), py::arg("exact"), "(Re1, Re2, index of Re2) of paper eq. 17.");

    py::module_ ex = m.def_submodule("exact", "Exact solutions of the paper's cube [-1,1]^3, rho = c = lambda = 1, T0 = 1.");
    ex.def("convection_roots", &exact::convection_roots, py::arg("biot"), py::arg("count"));
    ex.def("convection_slab", py::vectorize(&exact::convection_slab), py::arg("x"), py::arg("t"), py::arg("biot") = 1.0);
    ex.def("flux_slab", py::vectorize(&exact::flux_slab), py::arg("x"), py::arg("t"));
    ex.def("case_r", &exact::case_r, py::arg("positions"), py::arg("t"), py::arg("biot") = 1.0,
           py::call_guard<py::gil_scoped_release>());
    ex.def("case_n", &exact::case_n, py::arg("positions"), py::arg("t"), py::call_guard<py::gil_scoped_release>());

    py::class_<Solver>(m, "Solver", "Transient heat conduction on a particle cloud (see README for units and signs).")
        .def(py::init([](const Points& positions, const Eigen::VectorXd& volumes, double h,
                         const std::vector<int>& boundary_particle, const std::vector<int>& boundary_patch,
                         const Points& boundary_normal, const std::vector<std::string>& patch_names,
                         const std::string& kernel, const std::string& type_ii, int threads, const std::string& scheme,
                         double damping) {
                 SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping};
                 py::gil_scoped_release release;
                 return Solver(ParticleSet(positions, volumes, patch_names, boundary_particle, boundary_patch, boundary_normal), h, o);
             }),
             py::arg("positions"), py::arg("volumes"), py::arg("h"), py::arg("boundary_particle"),
             py::arg("boundary_patch"), py::arg("boundary_normal"), py::arg("patch_names"),
             py::arg("kernel") = "cubic_spline", py::arg("type_ii") = "known", py::arg("threads") = 0,
             py::arg("scheme") = "positive", py::arg("damping") = 0.005)
        .def_static("box", [](const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double dx, double h_over_dx,
                              const std::string& kernel, const std::string& type_ii, int threads, const std::string& volumes,
                              const std::string& scheme, double damping) {
                        SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping};
                        const BoxVolumes v = box_volumes_from_string(volumes);
                        py::gil_scoped_release release;
                        return Solver::box(lower, upper, dx, h_over_dx, o, v);
                    },
                    py::arg("lower"), py::arg("upper"), py::arg("dx"), py::arg("h_over_dx") = 1.5,
                    py::arg("kernel") = "cubic_spline", py::arg("type_ii") = "known", py::arg("threads") = 0,
                    py::arg("volumes") = "uniform", py::arg("scheme") = "positive", py::arg("damping") = 0.005,
                    "Box lattice [lower, upper] with spacing dx and patches x-, x+, y-, y+, z-, z+; h = h_over_dx dx.\n"
                    "volumes: 'uniform' (dx^3 each, the paper's) or 'trapezoid' (halved per face, summing to the box volume).")
        .def("set_material", [](Solver& s, const ArrayIn& rho, const ArrayIn& c, const ArrayIn& conductivity) {
                 const int n = s.n_particles();
                 s.set_material(Material{broadcast_scalar(view(rho), n, "rho", true), broadcast_scalar(view(c), n, "c", true),
                                         broadcast_conductivity(view(conductivity), n)});
             }, py::arg("rho"), py::arg("c"), py::arg("conductivity"))
        .def("set_source", [](Solver& s, const ArrayIn& q) { s.set_source(broadcast_scalar(view(q), s.n_particles(), "source", false)); },
             py::arg("q"))
        .def("set_temperature", &Solver::set_temperature, py::arg("patches"), py::arg("value"))
        .def("set_temperature", [](Solver& s, const std::string& p, double v) { s.set_temperature(one(p), v); },
             py::arg("patches"), py::arg("value"))
        .def("set_flux", &Solver::set_flux, py::arg("patches"), py::arg("q"))
        .def("set_flux", [](Solver& s, const std::string& p, double q) { s.set_flux(one(p), q); }, py::arg("patches"), py::arg("q"))
        .def("set_convection", &Solver::set_convection, py::arg("patches"), py::arg("alpha"), py::arg("ambient"))
        .def("set_convection", [](Solver& s, const std::string& p, double a, double t) { s.set_convection(one(p), a, t); },
             py::arg("patches"), py::arg("alpha"), py::arg("ambient"))
        .def_property("temperature", &Solver::temperature,
                      [](Solver& s, const ArrayIn& t) { s.set_temperature_field(broadcast_scalar(view(t), s.n_particles(), "temperature", false)); })
        .def_property("time", &Solver::time, &Solver::set_time)
        .def("advance", [](Solver& s, double t_end, const py::object& dt, const std::string& integrator, double theta,
                           const std::string& linear_solver, double tol, int max_iterations, double rtol, double atol,
                           double dt_initial) -> py::object {
                 const IntegratorOptions o{integrator, theta, linear_solver, tol, max_iterations};
                 if (py::isinstance<py::str>(dt)) {
                     if (dt.cast<std::string>() != "auto") throw py::value_error("dt must be a number or 'auto'");
                     AdaptiveReport r;
                     {
                         py::gil_scoped_release release;
                         r = s.advance_adaptive(t_end, o, AdaptiveOptions{rtol, atol, dt_initial, 0.0});
                     }
                     py::dict d;
                     d["accepted"] = r.accepted;
                     d["rejected"] = r.rejected;
                     d["last_dt"] = r.last_dt;
                     d["next_dt"] = r.next_dt;
                     return std::move(d);
                 }
                 const double step = dt.cast<double>();
                 py::gil_scoped_release release;
                 s.advance(t_end, step, o);
                 return py::none();
             },
             py::arg("t_end"), py::arg("dt"), py::arg("integrator") = "euler", py::arg("theta") = 1.0,
             py::arg("linear_solver") = "bicgstab", py::arg("tol") = 1e-10, py::arg("max_iterations") = 1000,
             py::arg("rtol") = 1e-3, py::arg("atol") = 1e-6, py::arg("dt_initial") = 0.0,
             R"doc(Advance the temperatures from `time` to `t_end` in steps of `dt`.

Parameters
----------
t_end : float
    End time (s), not before `time`. The last step is shortened to land on it.
dt : float or "auto"
    Step length (s), > 0. For 'euler' and 'rk2' at most `stable_dt()`. "auto": steps chosen by
    step doubling so that the local error estimate stays within atol + rtol |T| at every particle
    (explicit integrators capped at `stable_dt()`).
integrator : str
    'euler' (forward Euler, the default), 'rk2' (Heun, second order), 'rkl2' (Runge-Kutta-Legendre
    super-time-stepping, second order, any dt: s stages with dt rho <= (s^2 + s - 2) / 2, rho the
    Gershgorin bound of A) or 'theta' (implicit, any dt).
theta : float
    For 'theta': 1 backward Euler (first order, keeps the maximum principle for the positive
    scheme), 0.5 Crank-Nicolson (second order); in [0.5, 1].
linear_solver : str
    For 'theta': 'bicgstab' (BiCGSTAB, diagonal preconditioner), 'bicgstab_ilut' (BiCGSTAB with
    incomplete LU) or 'direct' (sparse LU), set up once per operator and dt and reused.
tol : float
    Relative residual every linear solve must reach, in (0, 1).
max_iterations : int
    BiCGSTAB iterations allowed per solve.
rtol, atol : float
    For dt="auto": relative and absolute (K) local error tolerances.
dt_initial : float
    For dt="auto": first trial step (s); 0 takes (t_end - time) / 100.

Returns
-------
None, or for dt="auto" a dict: accepted and rejected step counts, last_dt (the last accepted
step) and next_dt (the next trial step).

Raises
------
ValueError
    dt <= 0; an explicit dt above `stable_dt()` (the message names the limit and the integrators
    that take that dt); unknown integrator or linear solver; theta outside [0.5, 1]; t_end before
    `time`.
RuntimeError
    A temperature became non-finite, a linear solve did not reach `tol` (iterations and residual
    named), or an adaptive step fell below 1e-12 of the span. See `integrator_stats`.)doc")
        .def("solve_steady", [](Solver& s, double tol, std::optional<double> reference, const std::string& linear_solver,
                                int max_iterations) {
                 SteadyOptions o;
                 o.tol = tol;
                 o.linear_solver = linear_solver;
                 o.max_iterations = max_iterations;
                 o.has_reference = reference.has_value();
                 o.reference = reference.value_or(0.0);
                 SteadyReport r;
                 {
                     py::gil_scoped_release release;
                     r = s.solve_steady(o);
                 }
                 py::dict d;
                 d["iterations"] = r.iterations;
                 d["residual"] = r.residual;
                 d["rate_residual"] = r.rate_residual;
                 d["level_fixed"] = r.level_fixed;
                 return d;
             },
             py::arg("tol") = 1e-10, py::arg("reference") = py::none(), py::arg("linear_solver") = "bicgstab",
             py::arg("max_iterations") = 5000,
             R"doc(Set `temperature` to the steady state, A T = -b (`time` is unchanged).

Parameters
----------
tol : float
    Relative residual the sparse solve must reach, in (0, 1).
reference : float, optional
    Only when every boundary is a prescribed flux with zero net input (the level is then free):
    the heat-weighted mean temperature sum(V rho c T) / sum(V rho c) of the answer, in K.
linear_solver : str
    'bicgstab' (BiCGSTAB, diagonal preconditioner, starting from the current temperatures),
    'bicgstab_ilut' (BiCGSTAB with incomplete LU) or 'direct' (sparse LU).
max_iterations : int
    BiCGSTAB iterations allowed.

Returns
-------
dict
    iterations, residual (relative, of the linear solve), rate_residual (max |A T + b| in K/s at
    the answer, over all particles) and level_fixed (True when `reference` set the level).

Raises
------
ValueError
    No steady state exists (all boundaries flux, net heat input; the message names it in W), the
    level is undetermined (all flux, zero net input, no `reference`), or `reference` is given
    where the boundaries fix the level.
RuntimeError
    The solve did not reach `tol`.)doc")
        .def_property_readonly("integrator_stats", [](const Solver& s) {
            const IntegratorStats st = s.integrator_stats();
            py::dict d;
            d["steps"] = st.steps;
            d["rate_evaluations"] = st.rate_evaluations;
            d["stages"] = st.stages;
            d["linear_solves"] = st.linear_solves;
            d["linear_iterations"] = st.linear_iterations;
            d["max_linear_iterations"] = st.max_linear_iterations;
            d["max_linear_residual"] = st.max_linear_residual;
            d["factorisations"] = st.factorisations;
            return d;
        }, "Counters of the integrator of the last `advance` (dict): steps, rate_evaluations (products A T), stages\n"
           "(of the last step), linear_solves, linear_iterations (summed), max_linear_iterations, max_linear_residual,\n"
           "factorisations. Kept while the same integrator options are used; zeros before any advance.")
        .def("step", &Solver::step, py::arg("dt"), py::call_guard<py::gil_scoped_release>())
        .def("stable_dt", &Solver::stable_dt, py::call_guard<py::gil_scoped_release>())
        .def_property_readonly("steps_taken", &Solver::steps_taken)
        .def_property_readonly("n_particles", &Solver::n_particles)
        .def_property_readonly("h", &Solver::h)
        .def_property_readonly("threads", [](const Solver& s) { return s.options().threads; })
        .def_property_readonly("type_ii", [](const Solver& s) { return to_string(s.options().type_ii); })
        .def_property_readonly("scheme", [](const Solver& s) { return to_string(s.options().scheme); })
        .def_property_readonly("damping", [](const Solver& s) { return s.options().damping; })
        .def_property_readonly("positions", [](const Solver& s) { return s.particles().positions(); })
        .def_property_readonly("volumes", [](const Solver& s) { return s.particles().volumes(); })
        .def_property_readonly("patch_names", [](const Solver& s) { return s.particles().patch_names(); })
        .def_property_readonly("rho", [](const Solver& s) { return s.material().rho; })
        .def_property_readonly("c", [](const Solver& s) { return s.material().c; })
        .def_property_readonly("conductivity", [](const Solver& s) { return s.material().conductivity; })
        .def_property_readonly("source", &Solver::source)
        .def_property_readonly("boundary_membership", [](const Solver& s) {
            return py::make_tuple(s.particles().member_particle(), s.particles().member_patch(), s.particles().member_normal());
        }, "(particle (M,), patch id (M,), outward unit normal (M, 3)) of every boundary membership.")
        .def_property_readonly("particle_class", [](Solver& s) {
            const auto& cls = s.classification().cls;
            py::array_t<std::uint8_t> out(static_cast<py::ssize_t>(cls.size()));
            for (size_t i = 0; i < cls.size(); ++i) out.mutable_at(static_cast<py::ssize_t>(i)) = static_cast<std::uint8_t>(cls[i]);
            return out;
        }, "Class of each particle as uint8 codes of ParticleClass (0 interior, 1 dirichlet, 2 type_i, 3 type_ii).")
        .def_property_readonly("neighbour_counts", [](const Solver& s) {
            const auto& nb = s.neighbours();
            py::array_t<int> out(nb.size());
            for (int i = 0; i < nb.size(); ++i) out.mutable_at(i) = nb.count(i);
            return out;
        })
        .def("neighbours", [](const Solver& s) { return neighbour_tuple(s.neighbours()); })
        .def("plain_gradient_operator", [](const Solver& s) { return s.plain_gradient().interleaved(); },
             "The plain gradient (eqs. 3-4) as a 3N x N CSR matrix, row 3i+d = component d at particle i.")
        .def("gradient_operator", [](Solver& s) {
            const BoundaryGradient& g = s.boundary_gradient();
            return py::make_tuple(g.g.interleaved(), g.k.interleaved());
        }, "(G, K), 3N x N CSR: grad T = G T + K kappa, row 3i+d = component d at particle i.")
        .def("type_ii_interpolation", &Solver::type_ii_interpolation,
             "N x N CSR of the type II interpolation weights What_ij V_j (eqs. 14-16); other rows empty.")
        .def("kappa", &Solver::kappa, "kappa (N,) at the current temperatures: n . grad T = kappa at type I particles.")
        .def("constraint_normal", &Solver::constraint_normal)
        .def("semi_discrete_operator", [](Solver& s) {
            SparseRowMatrix a;
            Eigen::VectorXd b;
            {
                py::gil_scoped_release release;
                const SemiDiscrete& p = s.semi_discrete();
                a = assemble_matrix(p);
                b = assemble_vector(p);
            }
            return py::make_tuple(a, b);
        }, "(A, b): dT/dt = A T + b, A as N x N CSR (rows of Dirichlet particles are zero).")
        .def("positive_stencils", [](Solver& s) {
            const PositiveLaplacian* pp = nullptr;
            {
                py::gil_scoped_release release;
                pp = &s.positive_stencils();
            }
            const PositiveLaplacian& p = *pp;
            py::dict d;
            d["weights"] = p.weights;
            d["beta"] = p.beta;
            d["residual"] = p.residual;
            d["iterations"] = p.iterations;
            return d;
        },
           "The positive scheme's stencils: dict of weights (N x N CSR, w_ij >= 0), beta (M, per membership), "
           "residual and iterations (N) of the per-particle moment solve. Empty for other schemes.")
        .def("flux", &Solver::flux, "lambda grad T (N, 3) at the current temperatures.")
        .def("heat_content", &Solver::heat_content, "sum_i V_i rho_i c_i T_i.");
}
