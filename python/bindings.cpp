// pybind11 binding of the sphheat library: the module sphheat_core._core. Thin by design: every
// branch, loop and formula lives in C++; lambdas here only convert arrays and return values.

#include <memory>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "sphheat/geometry/box.hpp"
#include "sphheat/geometry/surface_cloud.hpp"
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

// --- surface clouds ---
py::dict cloud_report_dict(const CloudReport& r) {
    py::dict d;
    py::dict per_patch;
    for (size_t p = 0; p < r.patch_names.size(); ++p) per_patch[py::str(r.patch_names[p])] = r.n_per_patch[p];
    d["n_per_patch"] = per_patch;
    d["n_interior"] = r.n_interior;
    d["n_face"] = r.n_face;
    d["n_edge"] = r.n_edge;
    d["n_corner"] = r.n_corner;
    d["volume"] = r.volume;
    d["exact_volume"] = r.exact_volume;
    d["volume_error"] = r.volume_error;
    d["min_spacing_over_dx"] = r.min_spacing_over_dx;
    d["boundary_volume_scale"] = r.boundary_volume_scale;
    d["n_triangles"] = r.n_triangles;
    d["n_feature_edges"] = r.n_feature_edges;
    d["warnings"] = r.warnings;
    py::dict stages;
    for (const auto& [name, sec] : r.stage_seconds) stages[py::str(name)] = sec;
    d["stage_seconds"] = stages;
    d["text"] = r.to_string();
    return d;
}

// Passes the generator's warnings to Python's warnings module (an error under -W error).
void emit_warnings(const CloudReport& r) {
    for (const auto& w : r.warnings)
        if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
}

SurfaceCloudOptions surface_options(double feature_angle, double scale, double clearance, int threads) {
    SurfaceCloudOptions o;
    o.feature_angle = feature_angle;
    o.scale = scale;
    o.clearance = clearance;
    o.threads = threads;
    return o;
}

constexpr const char* surface_cloud_doc = R"doc(Particle cloud of the solid bounded by a closed triangle surface.

Parameters
----------
path : str
    ``.stl`` (binary or ASCII; each ``solid NAME`` block is a group) or ``.obj`` (``g``/``o`` groups).
dx : float
    Particle spacing, in the file's length unit times ``scale``.
feature_angle : float
    Degrees; an edge whose two triangles' normals differ by more is sharp and splits patches.
scale : float
    Multiplies the file's coordinates (e.g. 1e-3 for a file in mm, to get metres).
clearance : float
    Interior lattice points keep ``clearance * dx`` from the surface.
threads : int
    Threads of the interior fill (0: default); the cloud does not depend on it.

Returns
-------
dict
    ``positions`` (N, 3), ``volumes`` (N,) summing to the enclosed volume, ``patch_names`` (P,),
    ``boundary_particle`` (M,), ``boundary_patch`` (M,), ``boundary_normal`` (M, 3) outward unit
    normals (the general ``Solver`` constructor's arguments), and ``report``: a dict with
    ``n_per_patch``, ``n_interior``, ``n_face``, ``n_edge``, ``n_corner``, ``volume``,
    ``exact_volume``, ``volume_error``, ``min_spacing_over_dx``, ``boundary_volume_scale``,
    ``n_triangles``, ``n_feature_edges``, ``warnings``, ``stage_seconds`` and ``text``.

Raises
------
ValueError
    Unreadable or malformed file (file and line named), an open, non-manifold or inconsistently
    wound surface (count of bad edges and one position), zero volume, dx larger than the part, or
    a part too thin for dx (the two particles named).

Warns
-----
UserWarning
    A surface wound inward is flipped to face outward.
)doc";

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

    m.def("surface_cloud", [](const std::string& path, double dx, double feature_angle, double scale, double clearance, int threads) {
              CloudReport report;
              std::unique_ptr<ParticleSet> set;
              {
                  py::gil_scoped_release release;
                  set = std::make_unique<ParticleSet>(read_surface_cloud(path, dx, surface_options(feature_angle, scale, clearance, threads), &report));
              }
              emit_warnings(report);
              py::dict d;
              d["positions"] = set->positions();
              d["volumes"] = set->volumes();
              d["patch_names"] = set->patch_names();
              d["boundary_particle"] = set->member_particle();
              d["boundary_patch"] = set->member_patch();
              d["boundary_normal"] = set->member_normal();
              d["report"] = cloud_report_dict(report);
              return d;
          },
          py::arg("path"), py::arg("dx"), py::arg("feature_angle") = 30.0, py::arg("scale") = 1.0, py::arg("clearance") = 0.5,
          py::arg("threads") = 0, surface_cloud_doc);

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
        .def_static("from_surface", [](const std::string& path, double dx, double feature_angle, double h_over_dx, double scale,
                                       double clearance, const std::string& kernel, const std::string& type_ii, int threads,
                                       const std::string& scheme, double damping) {
                        SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping};
                        CloudReport report;
                        std::unique_ptr<Solver> s;
                        {
                            py::gil_scoped_release release;
                            s = std::make_unique<Solver>(Solver::from_surface(path, dx, h_over_dx, o,
                                                                              surface_options(feature_angle, scale, clearance, threads), &report));
                        }
                        emit_warnings(report);
                        return std::move(*s);
                    },
                    py::arg("path"), py::arg("dx"), py::arg("feature_angle") = 30.0, py::arg("h_over_dx") = 1.5,
                    py::arg("scale") = 1.0, py::arg("clearance") = 0.5, py::arg("kernel") = "cubic_spline",
                    py::arg("type_ii") = "known", py::arg("threads") = 0, py::arg("scheme") = "positive",
                    py::arg("damping") = 0.005,
                    "Solver on the particle cloud of a closed STL/OBJ surface (see ``surface_cloud`` for the cloud,\n"
                    "its patches and report, and for the errors and warnings); h = h_over_dx dx.\n\n"
                    "Parameters\n----------\npath, dx, feature_angle, scale, clearance\n    As in ``surface_cloud``.\n"
                    "h_over_dx : float\n    Smoothing length over dx.\nkernel, type_ii, threads, scheme, damping\n    As in ``Solver``.\n\n"
                    "Returns\n-------\nSolver\n\nRaises\n------\nValueError\n    As ``surface_cloud``, or the solver's own checks.")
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
        .def("advance", py::overload_cast<double, double>(&Solver::advance), py::arg("t_end"), py::arg("dt"), py::call_guard<py::gil_scoped_release>())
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
