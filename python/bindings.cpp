// pybind11 binding of the sphheat library: the module sphheat_core._core. Thin by design: every
// branch, loop and formula lives in C++; lambdas here only convert arrays and return values.

#include <cmath>
#include <memory>
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "sphheat/bandwidth.hpp"

#include "sphheat/geometry/box.hpp"
#include "sphheat/geometry/cloud.hpp"
#include "sphheat/geometry/csg.hpp"
#include "sphheat/geometry/patch_select.hpp"
#include "sphheat/geometry/shape.hpp"
#include "sphheat/io/fields.hpp"
#include "sphheat/io/progress.hpp"
#include "sphheat/io/vtk.hpp"
#include "sphheat/geometry/surface_cloud.hpp"
#include "sphheat/verification/error_measures.hpp"
#include "sphheat/verification/exact.hpp"
#include "sphheat/discretisation/kernel.hpp"
#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/parallel.hpp"
#include "sphheat/partition/curve_order.hpp"
#include "sphheat/solver.hpp"

#include "docstrings.hpp"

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

// The name of the one patch a selector picks (geometry/patch_select.hpp), as a list for the setters.
std::vector<std::string> by_place(const Solver& s, const PatchSelector& p) {
    return {s.particles().patch_names()[static_cast<size_t>(select_patch(s.particles(), p))]};
}

std::vector<std::string> one(const std::string& s) { return {s}; }

std::string join(const std::vector<std::string>& names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "patch '" : ", '") + n + "'";
    return s;
}

// A float, an (n,) array or a (k, 2) table (lists of pairs included) as a Datum.
Datum to_datum(const py::object& o, const std::string& what) {
    const ArrayIn a = ArrayIn::ensure(o);
    if (!a) throw py::value_error(what + ": expected a number, an array or a list of (time, value) pairs");
    return datum_from_array(view(a), what);
}

using ShapeHolder = std::shared_ptr<Shape>;
ShapeHolder hold(ShapePtr p) { return std::const_pointer_cast<Shape>(p); }

ParticleClass class_from(const std::string& name) {
    if (name == "type_i") return ParticleClass::type_i;
    if (name == "type_ii") return ParticleClass::type_ii;
    throw std::invalid_argument("unknown particle class '" + name + "'; choose 'type_i' or 'type_ii'");
}

// The cloud report of every generator (geometry/cloud_report.hpp) as a dict.
py::dict report_dict(const CloudReport& r) {
    py::dict d;
    d["dx"] = r.dx;
    py::dict per_patch;
    for (size_t p = 0; p < r.patch_names.size(); ++p) per_patch[py::str(r.patch_names[p])] = r.n_per_patch[p];
    d["n_per_patch"] = per_patch;
    d["n_interior"] = r.n_interior;
    d["n_face"] = r.n_face;
    d["n_edge"] = r.n_edge;
    d["n_corner"] = r.n_corner;
    d["volume"] = r.volume;
    d["exact_volume"] = r.exact_volume;
    d["volume_exact"] = r.volume_exact;
    d["volume_error"] = r.volume_error;
    d["min_spacing_over_dx"] = r.min_spacing_over_dx;
    d["closest"] = py::make_tuple(r.closest[0], r.closest[1]);
    d["boundary_volume_scale"] = r.boundary_volume_scale;
    d["n_triangles"] = r.n_triangles;
    d["n_feature_edges"] = r.n_feature_edges;
    d["n_zero_area_dropped"] = r.n_zero_area_dropped;
    d["n_duplicate_dropped"] = r.n_duplicate_dropped;
    d["n_welded"] = r.n_welded;
    d["n_shells"] = r.n_shells;
    d["n_bodies"] = r.n_bodies;
    d["overlap_volume"] = r.overlap_volume;
    d["warnings"] = r.warnings;
    py::dict stages;
    for (const auto& [name, sec] : r.stage_seconds) stages[py::str(name)] = sec;
    d["stage_seconds"] = stages;
    d["text"] = r.to_string();
    return d;
}

// Passes the generator's warnings to Python's warnings module (an error under -W error).
// Radiation needs kelvin; an ambient below this (a room in °C reads as 0-40 K) is warned about,
// not refused: a cold ambient (space, cryogenics) is legitimate. 0 K and below are refused by
// Solver::set_radiation itself.
constexpr double celsius_suspect_k = 150.0;

void warn_if_celsius(double ambient, const std::string& where) {
    if (!(ambient < celsius_suspect_k)) return;
    const std::string m = "radiation ambient " + format_number(ambient, 6) + " K on " + where + " is below " +
                          format_number(celsius_suspect_k, 6) + " K: radiation uses absolute temperatures in kelvin "
                          "(20 °C is 293.15 K); ignore this for a cold ambient such as space";
    if (PyErr_WarnEx(PyExc_UserWarning, m.c_str(), 1) != 0) throw py::error_already_set();
}

void emit_warnings(const CloudReport& r) {
    for (const auto& w : r.warnings)
        if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
}

SurfaceCloudOptions surface_options(double feature_angle, double scale, double clearance, int threads, double weld_tolerance = 1e-7,
                                    const std::string& bodies = "union") {
    SurfaceCloudOptions o;
    o.weld_tolerance = weld_tolerance;
    o.bodies = bodies;
    o.feature_angle = feature_angle;
    o.scale = scale;
    o.clearance = clearance;
    o.threads = threads;
    return o;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = doc::module;
    m.attr("__version__") = SPHHEAT_VERSION;
    m.attr("STEFAN_BOLTZMANN") = stefan_boltzmann;

    py::enum_<ParticleClass>(m, "ParticleClass", doc::particle_class)
        .value("interior", ParticleClass::interior)
        .value("dirichlet", ParticleClass::dirichlet)
        .value("type_i", ParticleClass::type_i)
        .value("type_ii", ParticleClass::type_ii);

    m.def("default_thread_count", &default_thread_count, doc::default_thread_count);
    m.def("have_openmp", &have_openmp, doc::have_openmp);
    m.def("triad_bandwidth", &triad_bandwidth, py::arg("n") = 1L << 24, py::arg("repeats") = 10, py::arg("threads") = 0,
          py::call_guard<py::gil_scoped_release>(), doc::triad_bandwidth);
    m.def("kernel_value", [](const std::string& name, double d, double h) { return make_kernel(name)->value(d, h); },
          py::arg("name"), py::arg("d"), py::arg("h"), doc::kernel_value);
    m.def("kernel_derivative", [](const std::string& name, double d, double h) { return make_kernel(name)->derivative(d, h); },
          py::arg("name"), py::arg("d"), py::arg("h"), doc::kernel_derivative);
    m.def("find_neighbours", [](const Points& x, double radius, int threads) { return neighbour_tuple(find_neighbours(x, radius, threads)); },
          py::arg("positions"), py::arg("radius"), py::arg("threads") = 0,
          doc::find_neighbours);
    m.def("morton_order", &morton_order, py::arg("positions"), py::arg("cell"), doc::morton_order);
    m.def("find_neighbours_brute_force", [](const Points& x, double radius) { return neighbour_tuple(find_neighbours_brute_force(x, radius)); },
          py::arg("positions"), py::arg("radius"), doc::find_neighbours_brute_force);
    m.def("error_measures", [](const Eigen::VectorXd& computed, const Eigen::VectorXd& exact) {
              const ErrorMeasures e = error_measures(computed, exact);
              return py::make_tuple(e.re1, e.re2, e.re2_at);
          }, py::arg("computed"), py::arg("exact"), doc::error_measures);

    m.def("surface_cloud", [](const std::string& path, double dx, double feature_angle, double scale, double clearance, int threads,
                              double weld_tolerance, const std::string& bodies) {
              CloudReport report;
              std::unique_ptr<ParticleSet> set;
              {
                  py::gil_scoped_release release;
                  set = std::make_unique<ParticleSet>(
                      read_surface_cloud(path, dx, surface_options(feature_angle, scale, clearance, threads, weld_tolerance, bodies), &report));
              }
              emit_warnings(report);
              py::dict d;
              d["positions"] = set->positions();
              d["volumes"] = set->volumes();
              d["patch_names"] = set->patch_names();
              d["boundary_particle"] = set->member_particle();
              d["boundary_patch"] = set->member_patch();
              d["boundary_normal"] = set->member_normal();
              d["body_ids"] = set->body_ids();
              d["body_names"] = set->body_names();
              d["report"] = report_dict(report);
              return d;
          },
          py::arg("path"), py::arg("dx"), py::arg("feature_angle") = 30.0, py::arg("scale") = 1.0, py::arg("clearance") = 0.5,
          py::arg("threads") = 0, py::kw_only(), py::arg("weld_tolerance") = 1e-7, py::arg("bodies") = "union", doc::surface_cloud);
    m.def("surface_patches", [](const std::string& path, double feature_angle, double scale) {
              std::vector<std::string> warnings;
              std::vector<PatchSummary> patches;
              {
                  py::gil_scoped_release release;
                  patches = surface_patches(path, feature_angle, scale, &warnings);
              }
              CloudReport r;
              r.warnings = warnings;
              emit_warnings(r);
              py::list out;
              for (const PatchSummary& p : patches) {
                  py::dict d;
                  d["name"] = p.name;
                  d["area"] = p.area;
                  d["centroid"] = p.centroid;
                  d["normal"] = p.normal;
                  d["triangles"] = p.count;
                  out.append(d);
              }
              return out;
          },
          py::arg("path"), py::arg("feature_angle") = 30.0, py::arg("scale") = 1.0, doc::surface_patches);
    py::class_<PatchSelector>(m, "PatchSelector", doc::patch_selector)
        .def_property_readonly("kind", [](const PatchSelector& p) { return p.kind == PatchSelector::Kind::near ? "near" : "normal"; },
                               "``\"near\"`` or ``\"normal\"``.")
        .def_readonly("value", &PatchSelector::value, "The point (near) or the unit direction (normal), (3,).")
        .def_readonly("tolerance", &PatchSelector::tolerance, "Degrees (normal only).")
        .def("__repr__", [](const PatchSelector& p) { return "<sphheat patch " + p.describe() + ">"; });
    m.def("near", &PatchSelector::near, py::arg("point"), doc::near);
    m.def("normal", &PatchSelector::normal, py::arg("direction"), py::arg("tolerance") = 5.0, doc::normal);

    py::module_ ex = m.def_submodule("exact", doc::exact_module);
    ex.def("convection_roots", &exact::convection_roots, py::arg("biot"), py::arg("count"), doc::convection_roots);
    ex.def("convection_slab", py::vectorize(&exact::convection_slab), py::arg("x"), py::arg("t"), py::arg("biot") = 1.0, doc::convection_slab);
    ex.def("flux_slab", py::vectorize(&exact::flux_slab), py::arg("x"), py::arg("t"), doc::flux_slab);
    ex.def("case_r", &exact::case_r, py::arg("positions"), py::arg("t"), py::arg("biot") = 1.0,
           py::call_guard<py::gil_scoped_release>(), doc::case_r);
    ex.def("case_n", &exact::case_n, py::arg("positions"), py::arg("t"), py::call_guard<py::gil_scoped_release>(), doc::case_n);

    py::module_ sm = m.def_submodule("shapes", "Analytic solids (Box, Cylinder, Sphere) and their combinations (|, -, &).");
    py::class_<Shape, ShapeHolder>(sm, "Shape",
                                   "A solid with named boundary patches: signed distance, outward normals, surface sampler.\n"
                                   "Combine with a | b (union), a - b (difference), a & b (intersection).")
        .def("distance", [](const Shape& sh, const Points& x) {
                 Eigen::VectorXd d(x.rows());
                 for (Eigen::Index i = 0; i < x.rows(); ++i) d[i] = sh.distance(x.row(i).transpose());
                 return d;
             }, py::arg("points"),
             "Signed distance to the surface.\n\nParameters\n----------\npoints : (N, 3) array, length\n\n"
             "Returns\n-------\n(N,) array: < 0 inside, > 0 outside (exact for primitives, a lower bound of the distance for CSG).")
        .def("normal", [](const Shape& sh, const Points& x) {
                 Points n(x.rows(), 3);
                 for (Eigen::Index i = 0; i < x.rows(); ++i) n.row(i) = sh.normal(x.row(i).transpose()).transpose();
                 return n;
             }, py::arg("points"),
             "Outward unit normal of the nearest surface point.\n\nParameters\n----------\npoints : (N, 3) array, length\n\n"
             "Returns\n-------\n(N, 3) array of unit vectors.")
        .def("volume", [](const Shape& sh, double resolution) { return sh.volume(resolution); }, py::arg("resolution") = 1e-3,
             "Volume of the solid (length^3): exact for primitives, an adaptive integral down to cells of side `resolution` for CSG.")
        .def_property_readonly("volume_is_exact", &Shape::volume_is_exact)
        .def_property_readonly("patch_names", &Shape::patch_names, "Names of the patches, in id order.")
        .def_property_readonly("bounds", [](const Shape& sh) {
            Eigen::Vector3d lo, hi;
            sh.bounds(lo, hi);
            return py::make_tuple(lo, hi);
        }, "(lower (3,), upper (3,)): an axis-aligned box holding the solid.")
        .def("__repr__", [](const Shape& sh) { return "<sphheat shape: " + sh.describe() + ">"; })
        .def("renamed", [](const ShapeHolder& sh, const std::string& prefix, const std::map<std::string, std::string>& names) {
                 return hold(make_renamed(sh, prefix, names));
             }, py::arg("prefix") = "", py::arg("names") = std::map<std::string, std::string>{},
             "The same solid with renamed patches.\n\nParameters\n----------\nprefix : str\n    put in front of every name not in `names`.\n"
             "names : dict of str to str\n    new names of some patches.\n\nReturns\n-------\nShape\n\n"
             "Raises\n------\nValueError\n    for a name that is not a patch, or names that collide.")
        .def("__or__", [](const ShapeHolder& a, const ShapeHolder& b) { return hold(make_csg(CsgOp::unite, a, b)); })
        .def("__sub__", [](const ShapeHolder& a, const ShapeHolder& b) { return hold(make_csg(CsgOp::subtract, a, b)); })
        .def("__and__", [](const ShapeHolder& a, const ShapeHolder& b) { return hold(make_csg(CsgOp::intersect, a, b)); })
        .def("cloud", [](const Shape& sh, double dx, double interior_depth, double min_spacing, int threads) {
                 CloudOptions o;
                 o.interior_depth = interior_depth;
                 o.min_spacing = min_spacing;
                 o.threads = threads;
                 std::unique_ptr<ShapeCloud> c;
                 {
                     py::gil_scoped_release release;
                     c = std::make_unique<ShapeCloud>(make_cloud(sh, dx, o));
                 }
                 const ParticleSet& p = c->particles;
                 py::dict d;
                 d["positions"] = p.positions();
                 d["volumes"] = p.volumes();
                 d["boundary_particle"] = p.member_particle();
                 d["boundary_patch"] = p.member_patch();
                 d["boundary_normal"] = p.member_normal();
                 d["patch_names"] = p.patch_names();
                 d["feature"] = py::array_t<std::uint8_t>(static_cast<py::ssize_t>(c->feature.size()), c->feature.data());
                 d["report"] = report_dict(c->report);
                 return d;
             }, py::arg("dx"), py::arg("interior_depth") = 0.5, py::arg("min_spacing") = 0.4, py::arg("threads") = 0,
             "The particle cloud of the solid at spacing dx.\n\nParameters\n----------\ndx : float\n    particle spacing (length).\n"
             "interior_depth : float\n    lattice nodes closer to the surface than this times dx are left out.\n"
             "min_spacing : float\n    two particles closer than this times dx are an error (a sliver).\nthreads : int\n\n"
             "Returns\n-------\ndict with positions (N, 3), volumes (N,), boundary_particle, boundary_patch (M,), "
             "boundary_normal (M, 3), patch_names, feature (N,: 0 face, 1 edge, 2 corner, 255 interior) and report (dict: counts, "
             "n_per_patch, n_interior, n_face, n_edge, n_corner, volume (particles), exact_volume, volume_exact, volume_error, min_spacing_over_dx, closest pair, text).\n\n"
             "Raises\n------\nValueError\n    when dx exceeds the part, no lattice node is inside, or the part is a sliver.");
    sm.def("Box", [](const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) { return hold(make_box_shape(lower, upper)); },
           py::arg("lower"), py::arg("upper"),
           "Box [lower, upper] with patches x-, x+, y-, y+, z-, z+.\n\nParameters\n----------\nlower, upper : (3,) arrays, length\n\n"
           "Returns\n-------\nShape\n\nRaises\n------\nValueError\n    unless lower < upper on every axis.");
    sm.def("Cylinder", [](const Eigen::Vector3d& centre, double radius, double length, const Eigen::Vector3d& axis) {
               return hold(make_cylinder(centre, radius, length, axis));
           }, py::arg("center"), py::arg("radius"), py::arg("length"), py::arg("axis") = Eigen::Vector3d(0, 0, 1),
           "Solid cylinder with patches side, bottom (at center - length/2 axis), top.\n\nParameters\n----------\n"
           "center : (3,) array\n    midpoint of the axis (length).\nradius, length : float (length)\naxis : (3,) array\n    direction (normalised).\n\n"
           "Returns\n-------\nShape\n\nRaises\n------\nValueError\n    for a non-positive radius or length or a zero axis.");
    sm.def("Sphere", [](const Eigen::Vector3d& centre, double radius) { return hold(make_sphere(centre, radius)); },
           py::arg("center"), py::arg("radius"),
           "Solid sphere with one patch, surface.\n\nParameters\n----------\ncenter : (3,) array (length)\nradius : float (length)\n\n"
           "Returns\n-------\nShape\n\nRaises\n------\nValueError\n    for a non-positive radius.");

    py::class_<FieldSeries, std::shared_ptr<FieldSeries>>(m, "FieldSeries", doc::field_series)
        .def_property_readonly("directory", &FieldSeries::directory, "The directory of the series (str).")
        .def_property_readonly("every", &FieldSeries::every, "Steps between field files (int; 0: first and last only).")
        .def_property_readonly("files", [](const FieldSeries& f) {
            py::list l;
            for (const auto& [t, name] : f.entries()) l.append(py::make_tuple(t, name));
            return l;
        }, "The (time, file name) pairs written so far, as series.pvd lists them (list of tuple).");
    py::class_<Solver>(m, "Solver", py::dynamic_attr(), doc::solver)
        .def(py::init([](const Points& positions, const Eigen::VectorXd& volumes, double h,
                         const std::vector<int>& boundary_particle, const std::vector<int>& boundary_patch,
                         const Points& boundary_normal, const std::vector<std::string>& patch_names,
                         const std::string& kernel, const std::string& type_ii, int threads, const std::string& scheme,
                         double damping, const std::string& support, const std::string& storage, const std::string& order) {
                 SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping,
                                 support_from_string(support), storage_from_string(storage)};
                        o.order = particle_ordering_from_string(order);
                 py::gil_scoped_release release;
                 return Solver(ParticleSet(positions, volumes, patch_names, boundary_particle, boundary_patch, boundary_normal), h, o);
             }),
             py::arg("positions"), py::arg("volumes"), py::arg("h"), py::arg("boundary_particle"),
             py::arg("boundary_patch"), py::arg("boundary_normal"), py::arg("patch_names"),
             py::arg("kernel") = "cubic_spline", py::arg("type_ii") = "known", py::arg("threads") = 0,
             py::arg("scheme") = "positive", py::arg("damping") = 0.005, py::arg("support") = "compact",
             py::arg("storage") = "float64", py::arg("order") = "given", doc::solver_init)
        .def_static("box", [](const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double dx, std::optional<double> h_over_dx,
                              const std::string& kernel, const std::string& type_ii, int threads, const std::string& volumes,
                              const std::string& scheme, double damping, const std::string& support,
                              const std::string& storage, const std::string& order) {
                        SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping,
                                        support_from_string(support), storage_from_string(storage)};
                        o.order = particle_ordering_from_string(order);
                        const BoxVolumes v = box_volumes_from_string(volumes);
                        py::gil_scoped_release release;
                        return Solver::box(lower, upper, dx, h_over_dx, o, v);
                    },
                    py::arg("lower"), py::arg("upper"), py::arg("dx"), py::arg("h_over_dx") = py::none(),
                    py::arg("kernel") = "cubic_spline", py::arg("type_ii") = "known", py::arg("threads") = 0,
                    py::arg("volumes") = "uniform", py::arg("scheme") = "positive", py::arg("damping") = 0.005,
                    py::arg("support") = "compact", py::arg("storage") = "float64", py::arg("order") = "given", doc::box)
        .def_static("from_shape", [](const ShapeHolder& shape, double dx, std::optional<double> h_over_dx, const std::string& kernel,
                                     const std::string& type_ii, int threads, const std::string& scheme, double damping,
                                     double interior_depth, const std::string& support, const std::string& order) {
                        SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping,
                                        support_from_string(support)};
                        o.order = particle_ordering_from_string(order);
                        CloudOptions c;
                        c.interior_depth = interior_depth;
                        py::gil_scoped_release release;
                        return Solver::from_shape(*shape, dx, h_over_dx, o, c);
                    },
                    py::arg("shape"), py::arg("dx"), py::arg("h_over_dx") = py::none(), py::arg("kernel") = "cubic_spline",
                    py::arg("type_ii") = "known", py::arg("threads") = 0, py::arg("scheme") = "positive", py::arg("damping") = 0.005,
                    py::arg("interior_depth") = 0.5, py::arg("support") = "compact", py::arg("order") = "given",
                    "Solver on the particle cloud of a shape (see Shape.cloud).\n\nParameters\n----------\nshape : sphheat_core.shapes.Shape\n"
                    "dx : float\n    particle spacing (length).\nh_over_dx : float, optional\n    smoothing length over dx; default (None) 1.0 for the positive scheme on compact supports, else 1.5 (as in ``Solver.box``).\n"
                    "interior_depth : float\n    interior particles keep at least this times dx from the surface.\n"
                    "support, order : str\n    As in ``Solver`` (defaults ``\"compact\"``, ``\"given\"``).\n\n"
                    "Returns\n-------\nSolver\n\nRaises\n------\nValueError\n    as Shape.cloud, or for a bad option.")
        .def_static("sphere", [](const Eigen::Vector3d& centre, double radius, double dx, std::optional<double> h_over_dx, const std::string& kernel,
                                 const std::string& type_ii, int threads, const std::string& scheme, double damping,
                                 const std::string& support, const std::string& order) {
                        SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping,
                                        support_from_string(support)};
                        o.order = particle_ordering_from_string(order);
                        py::gil_scoped_release release;
                        return Solver::sphere(centre, radius, dx, h_over_dx, o);
                    },
                    py::arg("center"), py::arg("radius"), py::arg("dx"), py::arg("h_over_dx") = py::none(), py::arg("kernel") = "cubic_spline",
                    py::arg("type_ii") = "known", py::arg("threads") = 0, py::arg("scheme") = "positive", py::arg("damping") = 0.005,
                    py::arg("support") = "compact", py::arg("order") = "given",
                    "Solver on a sphere (patch 'surface').\n\nParameters\n----------\ncenter : (3,) array (length)\n"
                    "radius, dx : float (length)\nh_over_dx : float, optional\n    As in ``Solver.box`` (default 1.0 compact, 1.5 fixed).\n"
                    "support, order : str\n    As in ``Solver`` (defaults ``\"compact\"``, ``\"given\"``).\n\nReturns\n-------\nSolver\n\n"
                    "Raises\n------\nValueError\n    for a non-positive radius, dx larger than the sphere, or a bad option.")
        .def_static("cylinder", [](const Eigen::Vector3d& centre, double radius, double length, double dx, const Eigen::Vector3d& axis,
                                   std::optional<double> h_over_dx, const std::string& kernel, const std::string& type_ii, int threads,
                                   const std::string& scheme, double damping, const std::string& support, const std::string& order) {
                        SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping,
                                        support_from_string(support)};
                        o.order = particle_ordering_from_string(order);
                        py::gil_scoped_release release;
                        return Solver::cylinder(centre, radius, length, dx, axis, h_over_dx, o);
                    },
                    py::arg("center"), py::arg("radius"), py::arg("length"), py::arg("dx"), py::arg("axis") = Eigen::Vector3d(0, 0, 1),
                    py::arg("h_over_dx") = py::none(), py::arg("kernel") = "cubic_spline", py::arg("type_ii") = "known", py::arg("threads") = 0,
                    py::arg("scheme") = "positive", py::arg("damping") = 0.005, py::arg("support") = "compact", py::arg("order") = "given",
                    "Solver on a cylinder (patches 'side', 'bottom', 'top'; rims are type II).\n\nParameters\n----------\n"
                    "center : (3,) array\n    midpoint of the axis (length).\nradius, length, dx : float (length)\naxis : (3,) array\n"
                    "h_over_dx : float, optional\n    As in ``Solver.box`` (default 1.0 compact, 1.5 fixed).\nsupport, order : str\n    As in ``Solver`` (defaults ``\"compact\"``, ``\"given\"``).\n\n"
                    "Returns\n-------\nSolver\n\nRaises\n------\nValueError\n    for bad dimensions, dx larger than the part, or a bad option.")
        .def("override_class", [](Solver& s, const std::vector<int>& particles, const std::string& cls) {
                 s.override_class(particles, class_from(cls));
             }, py::arg("particles"), py::arg("cls"),
             "Forces the class of boundary particles (paper and damped schemes).\n\nParameters\n----------\nparticles : list of int\n"
             "cls : {'type_i', 'type_ii'}\n\nRaises\n------\nValueError\n    for another class, a bad index, an interior particle, or the "
             "positive scheme (which has no type I / type II choice).")
        .def("clear_class_overrides", &Solver::clear_class_overrides, "Removes every class override.")
        .def("write_cloud", [](Solver& s, const std::string& path) {
                 // The boundary areas (positive scheme) go with the memberships as area_k.
                 const Eigen::VectorXd* areas = s.options().scheme == Scheme::positive ? &s.boundary_areas() : nullptr;
                 write_cloud_vtu(path, s.particles(), areas);
             }, py::arg("path"),
             "Writes the cloud (positions, volumes, every membership with its patch and normal, and under the positive scheme its "
             "area in the heat balance as area_k, see boundary_areas) to one .vtu file, which a case file "
             "reads back whole with geometry.type = 'particles'.\n\nParameters\n----------\npath : str\n\n"
             "Raises\n------\nValueError\n    when the file cannot be written, or the areas cannot be found (a cloud that is not one "
             "connected body).")
        .def("cloud_report", [](const Solver& s, double dx, double volume) {
                 const CloudReport* surface = s.surface_report();
                 if (!surface) return report_dict(report_cloud(s.particles(), dx, volume));
                 // A solver read from a surface: the reading's report, recounted on the cloud
                 // (dx and volume default to the reading's).
                 CloudReport r = *surface;
                 summarise_cloud(s.particles(), dx > 0.0 ? dx : surface->dx, volume > 0.0 ? volume : surface->exact_volume, r);
                 return report_dict(r);
             }, py::arg("dx") = 0.0, py::arg("volume") = 0.0,
             "Counts per feature kind and patch, the volume check against `volume` (if > 0) and the smallest spacing (over dx if "
             "dx > 0). On a solver made by ``from_surface`` the surface's own fields (``n_triangles``, ``n_shells``, the dropped "
             "triangles, ``overlap_volume``, ``warnings``, ``stage_seconds``) are those of the reading, and dx and volume default "
             "to the reading's spacing and enclosed volume (less the overlap).\n\nParameters\n----------\ndx : float (length)\n"
             "volume : float (length^3)\n\nReturns\n-------\ndict (see Shape.cloud)")
        .def_static("from_surface", [](const std::string& path, double dx, double feature_angle, std::optional<double> h_over_dx, double scale,
                                       double clearance, const std::string& kernel, const std::string& type_ii, int threads,
                                       const std::string& scheme, double damping, const std::string& support, const std::string& order,
                                       double weld_tolerance, const std::string& bodies) {
                        SolverOptions o{kernel, type_ii_neighbours_from_string(type_ii), threads, scheme_from_string(scheme), damping,
                                        support_from_string(support)};
                        o.order = particle_ordering_from_string(order);
                        CloudReport report;
                        std::unique_ptr<Solver> s;
                        {
                            py::gil_scoped_release release;
                            s = std::make_unique<Solver>(Solver::from_surface(path, dx, h_over_dx, o,
                                                                              surface_options(feature_angle, scale, clearance, threads,
                                                                                              weld_tolerance, bodies),
                                                                              &report));
                        }
                        emit_warnings(report);
                        return std::move(*s);
                    },
                    py::arg("path"), py::arg("dx"), py::arg("feature_angle") = 30.0, py::arg("h_over_dx") = py::none(),
                    py::arg("scale") = 1.0, py::arg("clearance") = 0.5, py::arg("kernel") = "cubic_spline",
                    py::arg("type_ii") = "known", py::arg("threads") = 0, py::arg("scheme") = "positive",
                    py::arg("damping") = 0.005, py::arg("support") = "compact", py::arg("order") = "given", py::kw_only(),
                    py::arg("weld_tolerance") = 1e-7, py::arg("bodies") = "union",
                    "Solver on the particle cloud of a closed STL/OBJ surface (see ``surface_cloud`` for the cloud,\n"
                    "its patches and report, and for the errors and warnings); h = h_over_dx dx.\n\n"
                    "Parameters\n----------\npath, dx, feature_angle, scale, clearance, weld_tolerance, bodies\n    As in ``surface_cloud``.\n"
                    "h_over_dx : float, optional\n    Smoothing length over dx; as in ``Solver.box`` (default 1.0 compact, 1.5 fixed).\nkernel, type_ii, threads, scheme, damping, support, order\n    As in ``Solver``.\n\n"
                    "Returns\n-------\nSolver\n\nRaises\n------\nValueError\n    As ``surface_cloud``, or the solver's own checks.")
        .def("set_material", [](Solver& s, const ArrayIn& rho, const ArrayIn& c, const ArrayIn& conductivity) {
                 const int n = s.n_particles();
                 s.set_material(Material{broadcast_scalar(view(rho), n, "rho", true), broadcast_scalar(view(c), n, "c", true),
                                         broadcast_conductivity(view(conductivity), n)});
             }, py::arg("rho"), py::arg("c"), py::arg("conductivity"), doc::set_material)
        .def("set_source", [](Solver& s, const py::object& q) { s.set_source(to_datum(q, "source Q")); }, py::arg("q"), doc::set_source)
        .def("set_temperature", [](Solver& s, const std::vector<std::string>& p, const py::object& v) {
                 s.set_temperature(p, to_datum(v, "temperature value on " + join(p)));
             }, py::arg("patches"), py::arg("value"), doc::set_temperature)
        .def("set_temperature", [](Solver& s, const std::string& p, const py::object& v) {
                 s.set_temperature(one(p), to_datum(v, "temperature value on " + join(one(p))));
             }, py::arg("patches"), py::arg("value"), doc::one_patch)
        .def("set_flux", [](Solver& s, const std::vector<std::string>& p, const py::object& q) {
                 s.set_flux(p, to_datum(q, "flux q on " + join(p)));
             }, py::arg("patches"), py::arg("q"), doc::set_flux)
        .def("set_flux", [](Solver& s, const std::string& p, const py::object& q) { s.set_flux(one(p), to_datum(q, "flux q on " + join(one(p)))); },
             py::arg("patches"), py::arg("q"), doc::one_patch)
        .def("set_convection", [](Solver& s, const std::vector<std::string>& p, const py::object& a, const py::object& t) {
                 s.set_convection(p, to_datum(a, "convection alpha on " + join(p)), to_datum(t, "convection ambient on " + join(p)));
             }, py::arg("patches"), py::arg("alpha"), py::arg("ambient"), doc::set_convection)
        .def("set_convection", [](Solver& s, const std::string& p, const py::object& a, const py::object& t) {
                 s.set_convection(one(p), to_datum(a, "convection alpha on " + join(one(p))), to_datum(t, "convection ambient on " + join(one(p))));
             }, py::arg("patches"), py::arg("alpha"), py::arg("ambient"), doc::one_patch)
        .def("patch_particles", [](const Solver& s, const std::string& name) {
                 const std::vector<int> v = s.patch_particles(name);
                 return Eigen::VectorXi(Eigen::Map<const Eigen::VectorXi>(v.data(), static_cast<Eigen::Index>(v.size())));
             }, py::arg("name"), doc::patch_particles)
        .def("set_radiation", [](Solver& s, const std::vector<std::string>& p, double e, double t) {
                 s.set_radiation(p, e, t);
                 warn_if_celsius(t, join(p));
             }, py::arg("patches"), py::arg("emissivity"), py::arg("ambient"), doc::set_radiation)
        .def("set_radiation", [](Solver& s, const std::string& p, double e, double t) {
                 s.set_radiation(one(p), e, t);
                 warn_if_celsius(t, join(one(p)));
             }, py::arg("patches"), py::arg("emissivity"), py::arg("ambient"), doc::one_patch)
        .def("set_temperature", [](Solver& s, const PatchSelector& p, const py::object& v) {
                 const std::vector<std::string> n = by_place(s, p);
                 s.set_temperature(n, to_datum(v, "temperature value on " + join(n)));
             }, py::arg("patches"), py::arg("value"), doc::by_place)
        .def("set_flux", [](Solver& s, const PatchSelector& p, const py::object& q) {
                 const std::vector<std::string> n = by_place(s, p);
                 s.set_flux(n, to_datum(q, "flux q on " + join(n)));
             }, py::arg("patches"), py::arg("q"), doc::by_place)
        .def("set_convection", [](Solver& s, const PatchSelector& p, const py::object& a, const py::object& t) {
                 const std::vector<std::string> n = by_place(s, p);
                 s.set_convection(n, to_datum(a, "convection alpha on " + join(n)), to_datum(t, "convection ambient on " + join(n)));
             }, py::arg("patches"), py::arg("alpha"), py::arg("ambient"), doc::by_place)
        .def("set_radiation", [](Solver& s, const PatchSelector& p, double e, double t) {
                 const std::vector<std::string> n = by_place(s, p);
                 s.set_radiation(n, e, t);
                 warn_if_celsius(t, join(n));
             },
             py::arg("patches"), py::arg("emissivity"), py::arg("ambient"), doc::by_place)
        .def("patch_particles", [](const Solver& s, const PatchSelector& p) {
                 const std::vector<int> v = s.patch_particles(by_place(s, p).front());
                 return Eigen::VectorXi(Eigen::Map<const Eigen::VectorXi>(v.data(), static_cast<Eigen::Index>(v.size())));
             }, py::arg("name"), doc::by_place)
        .def("patch_name", [](const Solver& s, const PatchSelector& p) { return by_place(s, p).front(); }, py::arg("selector"),
             doc::patch_name)
        .def_property("temperature", &Solver::temperature,
                      [](Solver& s, const ArrayIn& t) { s.set_temperature_field(broadcast_scalar(view(t), s.n_particles(), "temperature", false)); },
                      doc::temperature)
        .def_property("time", &Solver::time, &Solver::set_time, doc::time)
        .def("advance", [](const py::object& self, double t_end, const py::object& dt, const std::string& integrator, double theta,
                           const std::string& linear_solver, double tol, int max_iterations, double rtol, double atol,
                           double dt_initial, double dt_max, double nonlinear_tol, int max_nonlinear_iterations, bool progress,
                           const py::object& after_step) -> py::object {
                 Solver& s = self.cast<Solver&>();
                 const IntegratorOptions o{integrator, theta, linear_solver, tol, max_iterations, nonlinear_tol,
                                           max_nonlinear_iterations};
                 const bool given = !dt.is_none();
                 if (given && py::isinstance<py::str>(dt) && dt.cast<std::string>() != "auto")
                     throw py::value_error("dt must be a number, 'auto' or None");
                 if (!after_step.is_none() && !PyCallable_Check(after_step.ptr()))
                     throw py::value_error("after_step must be a callable f(steps, t) -> bool, or None");
                 const bool explicit_limited = make_integrator(o)->is_explicit_limited();  // also checks the options
                 const bool adaptive = given ? py::isinstance<py::str>(dt) : !explicit_limited;
                 const double step = given && !adaptive ? dt.cast<double>() : 0.0;
                 // A series armed by write_series (kept in the Python object's attributes).
                 FieldSeries* series = nullptr;
                 if (py::hasattr(self, "_field_series") && !self.attr("_field_series").is_none())
                     series = self.attr("_field_series").cast<FieldSeries*>();
                 AdaptiveReport r;
                 std::vector<double> steps;  // adaptive: each accepted step's length, in order
                 {
                     py::gil_scoped_release release;
                     const long first = s.steps_taken();
                     const double origin = s.time();
                     // The progress line: a step count where the steps are known ahead, else the share of the span.
                     bool counted = false;
                     long total = 0;
                     if (progress && !adaptive) {
                         const double d = given ? step : (s.limits_vary() ? 0.0 : s.explicit_dt());
                         counted = d > 0.0;
                         if (counted) total = static_cast<long>(std::ceil((t_end - origin) / d - 1e-9));
                     }
                     Progress bar(!progress, total, 0);
                     double t_last = origin;
                     auto hook = [&](long k, double t) {
                         if (adaptive) steps.push_back(s.adaptive_report().last_dt);
                         if (progress) {
                             if (counted) bar.update(k - first, t, t - t_last);
                             else bar.update_adaptive(k - first, t, t - t_last, adaptive ? s.adaptive_report().rejected : 0, origin, t_end);
                         }
                         t_last = t;
                         if (series && series->due(k)) series->write(s, k);
                         if (after_step.is_none()) return true;
                         py::gil_scoped_acquire acquire;
                         const py::object go = after_step(k, t);
                         if (PyErr_CheckSignals() != 0) throw py::error_already_set();
                         return go.is_none() || py::cast<bool>(go);  // None (no return statement) goes on
                     };
                     if (adaptive) r = s.advance_adaptive(t_end, o, AdaptiveOptions{rtol, atol, dt_initial, dt_max}, hook);
                     else if (given) s.advance(t_end, step, o, hook);
                     else s.advance_auto(s.time(), 0, t_end, o, hook);
                     if (series) series->write(s, s.steps_taken());  // the last step (once)
                 }
                 if (!adaptive) return py::none();
                 py::dict d;
                 d["accepted"] = r.accepted;
                 d["rejected"] = r.rejected;
                 d["last_dt"] = r.last_dt;
                 d["next_dt"] = r.next_dt;
                 d["steps"] = py::array_t<double>(static_cast<py::ssize_t>(steps.size()), steps.data());
                 return std::move(d);
             },
             py::arg("t_end"), py::arg("dt") = py::none(), py::arg("integrator") = "euler", py::arg("theta") = 1.0,
             py::arg("linear_solver") = "auto", py::arg("tol") = 1e-12, py::arg("max_iterations") = 1000,
             py::arg("rtol") = 1e-3, py::arg("atol") = 1e-6, py::arg("dt_initial") = 0.0,
             py::arg("dt_max") = 0.0, py::arg("nonlinear_tol") = 1e-9, py::arg("max_nonlinear_iterations") = 50,
             py::arg("progress") = false, py::arg("after_step") = py::none(),
             doc::advance)
        .def("write_fields", [](Solver& s, const std::string& path) { write_solver_fields(path, s); }, py::arg("path"),
             py::call_guard<py::gil_scoped_release>(), doc::write_fields)
        .def("write_series", [](const py::object& self, const py::object& directory, long every) -> py::object {
                 if (directory.is_none()) {
                     self.attr("_field_series") = py::none();
                     return py::none();
                 }
                 Solver& s = self.cast<Solver&>();
                 auto series = std::make_shared<FieldSeries>(py::str(directory).cast<std::string>(), every);
                 {
                     py::gil_scoped_release release;
                     series->write(s, s.steps_taken());
                 }
                 py::object o = py::cast(series);
                 self.attr("_field_series") = o;
                 return o;
             }, py::arg("directory"), py::arg("every") = 0, doc::write_series)
        .def("solve_steady", [](Solver& s, double tol, std::optional<double> reference, const std::string& linear_solver,
                                int max_iterations, double nonlinear_tol, int max_nonlinear_iterations) {
                 SteadyOptions o;
                 o.nonlinear_tol = nonlinear_tol;
                 o.max_nonlinear_iterations = max_nonlinear_iterations;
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
                 d["linear_solver"] = r.linear_solver;
                 d["rate_residual"] = r.rate_residual;
                 d["level_fixed"] = r.level_fixed;
                 d["drift_ratio"] = r.drift_ratio;
                 d["nonlinear_iterations"] = r.nonlinear_iterations;
                 if (r.balance_unavailable.empty()) {
                     if (!std::isnan(r.net_heat_input)) d["net_heat_input"] = r.net_heat_input;
                     if (!std::isnan(r.heat_balance)) d["heat_balance"] = r.heat_balance;
                 } else {
                     const std::string w = "solve_steady: no net_heat_input or heat_balance in the report: " + r.balance_unavailable;
                     if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
                 }
                 return d;
             },
             py::arg("tol") = 1e-12, py::arg("reference") = py::none(), py::arg("linear_solver") = "auto",
             py::arg("max_iterations") = 5000, py::arg("nonlinear_tol") = 1e-9, py::arg("max_nonlinear_iterations") = 100,
             doc::solve_steady)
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
            d["nonlinear_iterations"] = st.nonlinear_iterations;
            d["max_nonlinear_iterations"] = st.max_nonlinear_iterations;
            return d;
        }, doc::integrator_stats)
        .def("step", &Solver::step, py::arg("dt"), py::call_guard<py::gil_scoped_release>(), doc::step)
        .def("stable_dt", &Solver::stable_dt, py::call_guard<py::gil_scoped_release>(), doc::stable_dt)
        .def("gershgorin_dt", &Solver::gershgorin_dt, py::call_guard<py::gil_scoped_release>(), doc::gershgorin_dt)
        .def_property_readonly("steps_taken", &Solver::steps_taken, doc::steps_taken)
        .def_property_readonly("n_particles", &Solver::n_particles, doc::n_particles)
        .def_property_readonly("h", &Solver::h, doc::h)
        .def_property_readonly("threads", [](const Solver& s) { return s.options().threads; }, doc::threads)
        .def_property_readonly("type_ii", [](const Solver& s) { return to_string(s.options().type_ii); }, doc::type_ii)
        .def_property_readonly("scheme", [](const Solver& s) { return to_string(s.options().scheme); }, doc::scheme)
        .def_property_readonly("damping", [](const Solver& s) { return s.options().damping; }, doc::damping)
        .def_property_readonly("support", [](const Solver& s) { return to_string(s.options().support); }, doc::support)
        .def_property_readonly("storage", [](const Solver& s) { return to_string(s.options().storage); }, doc::storage)
        .def_property_readonly("order", [](const Solver& s) { return to_string(s.options().order); }, doc::order)
        .def_property_readonly("positions", [](const Solver& s) { return s.particles().positions(); }, doc::positions)
        .def_property_readonly("volumes", [](const Solver& s) { return s.particles().volumes(); }, doc::volumes)
        .def_property_readonly("patch_names", [](const Solver& s) { return s.particles().patch_names(); }, doc::patch_names)
        .def_property_readonly("body_ids", [](const Solver& s) {
                                   const std::vector<int> b = s.particles().body_ids();
                                   return Eigen::Map<const Eigen::VectorXi>(b.data(), static_cast<Eigen::Index>(b.size())).eval();
                               }, doc::body_ids)
        .def_property_readonly("body_names", [](const Solver& s) { return s.particles().body_names(); }, doc::body_names)
        .def_property_readonly("rho", [](const Solver& s) { return s.material().rho; }, doc::rho)
        .def_property_readonly("c", [](const Solver& s) { return s.material().c; }, doc::c)
        .def_property_readonly("conductivity", [](const Solver& s) { return s.material().conductivity; }, doc::conductivity)
        .def_property_readonly("source", &Solver::source, doc::source)
        .def_property_readonly("boundary_membership", [](const Solver& s) {
            return py::make_tuple(s.particles().member_particle(), s.particles().member_patch(), s.particles().member_normal());
        }, doc::boundary_membership)
        .def_property_readonly("particle_class", [](Solver& s) {
            const auto& cls = s.classification().cls;
            py::array_t<std::uint8_t> out(static_cast<py::ssize_t>(cls.size()));
            for (size_t i = 0; i < cls.size(); ++i) out.mutable_at(static_cast<py::ssize_t>(i)) = static_cast<std::uint8_t>(cls[i]);
            return out;
        }, doc::particle_class_property)
        .def_property_readonly("neighbour_counts", [](const Solver& s) {
            const auto& nb = s.neighbours();
            py::array_t<int> out(nb.size());
            for (int i = 0; i < nb.size(); ++i) out.mutable_at(i) = nb.count(i);
            return out;
        }, doc::neighbour_counts)
        .def("neighbours", [](const Solver& s) { return neighbour_tuple(s.neighbours()); }, doc::neighbours)
        .def("plain_gradient_operator", [](const Solver& s) { return s.plain_gradient().interleaved(); },
             doc::plain_gradient_operator)
        .def("gradient_operator", [](Solver& s) {
            const BoundaryGradient& g = s.boundary_gradient();
            return py::make_tuple(g.g.interleaved(), g.k.interleaved());
        }, doc::gradient_operator)
        .def("type_ii_interpolation", &Solver::type_ii_interpolation,
             doc::type_ii_interpolation)
        .def("kappa", &Solver::kappa, doc::kappa)
        .def("constraint_normal", &Solver::constraint_normal, doc::constraint_normal)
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
        }, doc::semi_discrete_operator)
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
            d["support"] = p.support;
            d["route"] = p.route;
            const std::vector<int> counts = p.route_counts();
            py::dict rc;
            for (int r = 0; r < stencil_route_count; ++r) rc[py::str(to_string(static_cast<StencilRoute>(r)))] = counts[static_cast<size_t>(r)];
            d["route_counts"] = rc;
            // The edge and corner closures (MixedMoment), one entry per dropped direction.
            const size_t nm = p.mixed.size();
            Eigen::VectorXi mp(static_cast<Eigen::Index>(nm)), ma(static_cast<Eigen::Index>(nm)), mb(static_cast<Eigen::Index>(nm)),
                ms(static_cast<Eigen::Index>(nm) + 1);
            Eigen::VectorXd mg(static_cast<Eigen::Index>(nm)), maa(static_cast<Eigen::Index>(nm)), mab(static_cast<Eigen::Index>(nm)),
                mc(static_cast<Eigen::Index>(nm));
            std::vector<int> sk;
            std::vector<double> sc;
            ms[0] = 0;
            for (size_t q = 0; q < nm; ++q) {
                const MixedMoment& mm = p.mixed[q];
                const Eigen::Index e = static_cast<Eigen::Index>(q);
                mp[e] = mm.particle;
                ma[e] = mm.a;
                mb[e] = mm.b;
                mg[e] = mm.gamma;
                maa[e] = mm.along_a;
                mab[e] = mm.along_b;
                mc[e] = mm.curvature;
                for (const auto& [k, c] : mm.slope) sk.push_back(k), sc.push_back(c);
                ms[e + 1] = static_cast<int>(sk.size());
            }
            py::dict mx;
            mx["particle"] = mp;
            mx["a"] = ma;
            mx["b"] = mb;
            mx["gamma"] = mg;
            mx["along_a"] = maa;
            mx["along_b"] = mab;
            mx["curvature"] = mc;
            mx["slope_begin"] = ms;
            mx["slope_member"] = Eigen::Map<const Eigen::VectorXi>(sk.data(), static_cast<Eigen::Index>(sk.size())).eval();
            mx["slope_coefficient"] = Eigen::Map<const Eigen::VectorXd>(sc.data(), static_cast<Eigen::Index>(sc.size())).eval();
            d["mixed"] = mx;
            const int first_order = counts[static_cast<size_t>(StencilRoute::first_order)];
            if (first_order > 0) {
                const std::string w = std::to_string(first_order) + " particle(s) have only a first-order exact stencil "
                                      "(route 'first_order': no non-negative quadratic-exact stencil within 4h); see "
                                      "positive_stencils()['route']";
                if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
            }
            return d;
        },
           doc::positive_stencils)
        .def("operator_rows", [](Solver& s, const std::vector<int>& rows) {
            PositiveRows r;
            {
                py::gil_scoped_release release;
                r = s.operator_rows(rows);
            }
            py::dict d;
            d["a"] = r.a;
            d["b"] = r.b;
            d["weights"] = r.weights;
            d["halo"] = r.halo;
            return d;
        }, py::arg("rows"), doc::operator_rows)
        .def("flux", &Solver::flux, doc::flux)
        .def("heat_content", &Solver::heat_content, doc::heat_content)
        .def_property_readonly("conserved_volumes", [](Solver& s) {
            py::gil_scoped_release release;
            return Eigen::VectorXd(s.conserved_volumes());
        }, doc::conserved_volumes)
        .def_property_readonly("boundary_areas", [](Solver& s) {
            py::gil_scoped_release release;
            return Eigen::VectorXd(s.boundary_areas());
        }, doc::boundary_areas)
        .def("boundary_heat_rate", [](Solver& s, const std::vector<std::string>& patches) {
            Solver::HeatRate r;
            {
                py::gil_scoped_release release;
                r = s.boundary_heat_rate(patches);
            }
            py::dict d;
            d["patches"] = r.patches;
            d["rate"] = r.rate;
            d["total"] = r.total;
            return d;
        }, py::arg("patches"), doc::boundary_heat_rate)
        .def("boundary_heat_rate", [](Solver& s, const std::string& patch) {
            Solver::HeatRate r;
            {
                py::gil_scoped_release release;
                r = s.boundary_heat_rate({patch});
            }
            py::dict d;
            d["patches"] = r.patches;
            d["rate"] = r.rate;
            d["total"] = r.total;
            return d;
        }, py::arg("patches"), doc::boundary_heat_rate);
}
