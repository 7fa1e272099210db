#include "sphheat/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/SVD>

#include "sphheat/geometry/box.hpp"
#include "sphheat/discretisation/normal_orientation.hpp"
#include "sphheat/discretisation/stencil_gradient.hpp"
#include "sphheat/parallel.hpp"
#include "sphheat/time/boundary_forcing.hpp"
#include "sphheat/time/forcing.hpp"
#include "sphheat/time/stability.hpp"

namespace sphheat {

namespace {

std::string fmt(double v) { return format_number(v, 6); }

// Two particles closer than this fraction of h are the same particle given twice: the kernel
// cannot tell them apart and they would double that point's weight.
constexpr double coincidence = 1e-8;

}  // namespace

std::string to_string(Scheme s) {
    switch (s) {
        case Scheme::paper: return "paper";
        case Scheme::damped: return "damped";
        case Scheme::positive: return "positive";
    }
    return "unknown";
}

Scheme scheme_from_string(const std::string& name) {
    if (name == "paper") return Scheme::paper;
    if (name == "damped") return Scheme::damped;
    if (name == "positive") return Scheme::positive;
    throw std::invalid_argument("unknown scheme '" + name + "'; choose 'positive' (the default), 'paper' or 'damped'");
}

Solver::Solver(ParticleSet particles, double h, SolverOptions options)
    : particles_(std::move(particles)), h_(h), options_(std::move(options)) {
    if (!(h_ > 0.0) || !std::isfinite(h_)) throw std::invalid_argument("smoothing length h = " + fmt(h_) + " must be finite and positive");
    options_.threads = resolve_thread_count(options_.threads);
    if (!(options_.damping >= 0.0) || !std::isfinite(options_.damping))
        throw std::invalid_argument("damping = " + fmt(options_.damping) + " must be finite and >= 0");
    if (options_.storage == Storage::float32 && options_.scheme != Scheme::positive)
        throw std::invalid_argument("storage 'float32' needs scheme 'positive' (the " + to_string(options_.scheme) +
                                    " scheme steps with its operators in double)");
    kernel_ = make_kernel(options_.kernel);
    // The internal order (identity for "given"): the cloud is kept as given for particles(), and
    // the solver works on its permuted copy, whose particles keep their cloud index for messages.
    order_ = make_particle_order(options_.order, particles_, kernel_->support_factor() * h_);
    if (!order_.identity()) {
        user_particles_ = std::make_shared<const ParticleSet>(std::move(particles_));
        particles_ = order_.to_internal(*user_particles_);
    }
    const int n = particles_.size();
    neighbours_ = find_neighbours(particles_.positions(), kernel_->support_factor() * h_, options_.threads);
    const Points& x = particles_.positions();
    // The checks below name the first particle that fails (in the solver's order); they are found
    // in parallel (1.8e6 pairs at dx = 0.05), then that particle's message is made as before.
    // One predicate for the parallel search and the message: the distance itself (a squared test
    // against (c h)^2 with a margin would miss coincident pairs once (c h)^2 underflows to 0, for
    // h below about 1e-146; the sqrt costs about 2 ms for the 1.8e6 pairs, estimated, not measured).
    const double close = coincidence * h_;
    auto coincide = [&x, close](int i, int j) { return j > i && (x.row(j) - x.row(i)).norm() < close; };
    int first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad) num_threads(options_.threads)
    for (int i = 0; i < n; ++i) {
        bool bad = neighbours_.count(i) == 0;
        for (int p = neighbours_.offsets[static_cast<size_t>(i)]; p < neighbours_.offsets[static_cast<size_t>(i) + 1] && !bad; ++p) {
            const int j = neighbours_.indices[static_cast<size_t>(p)];
            bad = coincide(i, j);
        }
        if (bad && i < first_bad) first_bad = i;
    }
    for (int i = first_bad; i < n; ++i) {
        if (neighbours_.count(i) == 0) {
            throw std::invalid_argument(describe_particle(particles_, i) + " has no neighbour within 2h = " +
                                        fmt(kernel_->support_factor() * h_) + "; increase h or check the particle spacing");
        }
        for (int p = neighbours_.offsets[static_cast<size_t>(i)]; p < neighbours_.offsets[static_cast<size_t>(i) + 1]; ++p) {
            const int j = neighbours_.indices[static_cast<size_t>(p)];
            if (coincide(i, j)) {
                throw std::invalid_argument("particles " + std::to_string(particles_.source_index(i)) + " and " +
                                            std::to_string(particles_.source_index(j)) +
                                            " coincide at " + format_point(x.row(i).transpose()) +
                                            " (closer than 1e-8 h): remove the duplicate");
            }
        }
    }
    // Generated clouds are oriented by construction; user-given normals are checked.
    if (!particles_.normals_oriented()) check_outward_normals(particles_, neighbours_, options_.threads);
    // The paper's schemes step with the plain gradient (their divergence; it also meets a degenerate
    // stencil here) and keep their one copy in problem_.div; the positive scheme builds it only when
    // asked for, after checking its stencils here.
    if (options_.scheme != Scheme::positive) {
        problem_.div = sphheat::plain_gradient(StencilContext{particles_, neighbours_, *kernel_, h_}, options_.threads);
    } else {
        check_plain_stencils(StencilContext{particles_, neighbours_, *kernel_, h_}, options_.threads);
    }
    material_ = Material::unit(n);
    if (!order_.identity()) view_.material = material_;
    source_ = Eigen::VectorXd::Zero(n);
    bcs_.assign(particles_.patch_names().size(), BoundaryCondition::flux(0.0));
    temperature_ = Eigen::VectorXd::Zero(n);
    // Memberships are grouped by ascending particle, so counting per patch over the cloud's
    // memberships gives each particle's position in patch_particles() (the order of per-patch data).
    const ParticleSet& cloud = this->particles();
    std::vector<int> count(cloud.patch_names().size(), 0), index(cloud.member_patch().size());
    for (size_t k = 0; k < index.size(); ++k) index[k] = count[static_cast<size_t>(cloud.member_patch()[k])]++;
    member_index_ = order_.members_to_internal(index);
}

std::vector<int> Solver::patch_particles(const std::string& name) const {
    const ParticleSet& cloud = particles();
    const int id = cloud.patch_id(name);
    std::vector<int> out;
    for (int i = 0; i < n_particles(); ++i)
        for (int k = cloud.patch_begin(i); k < cloud.patch_begin(i + 1); ++k)
            if (cloud.member_patch()[static_cast<size_t>(k)] == id) out.push_back(i);
    return out;
}

double default_h_over_dx(Scheme scheme, Support support) {
    return scheme == Scheme::positive && support == Support::compact ? 1.0 : 1.5;
}

double resolve_h_over_dx(std::optional<double> h_over_dx, const SolverOptions& options) {
    if (!h_over_dx) return default_h_over_dx(options.scheme, options.support);
    if (!(*h_over_dx > 0.0) || !std::isfinite(*h_over_dx))
        throw std::invalid_argument("h_over_dx = " + fmt(*h_over_dx) + " must be finite and positive");
    return *h_over_dx;
}

Solver Solver::box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double dx, std::optional<double> h_over_dx,
                   SolverOptions options, BoxVolumes volumes) {
    const double h = resolve_h_over_dx(h_over_dx, options) * dx;
    return Solver(make_box(lower, upper, dx, volumes), h, std::move(options));
}

Solver Solver::from_surface(const std::string& path, double dx, std::optional<double> h_over_dx, SolverOptions options,
                            const SurfaceCloudOptions& surface, CloudReport* report) {
    const double h_ratio = resolve_h_over_dx(h_over_dx, options);
    SurfaceCloudOptions o = surface;
    if (o.threads == 0) o.threads = options.threads;
    CloudReport local;
    CloudReport& r = report ? *report : local;
    Solver s(read_surface_cloud(path, dx, o, &r), h_ratio * dx, std::move(options));
    s.surface_report_ = std::make_shared<const CloudReport>(r);
    return s;
}


Solver Solver::from_shape(const Shape& shape, double dx, std::optional<double> h_over_dx, SolverOptions options,
                          const CloudOptions& cloud) {
    const double h_ratio = resolve_h_over_dx(h_over_dx, options);
    CloudOptions c = cloud;
    if (c.threads == 0) c.threads = options.threads;
    return Solver(make_cloud(shape, dx, c).particles, h_ratio * dx, std::move(options));
}

Solver Solver::sphere(const Eigen::Vector3d& centre, double radius, double dx, std::optional<double> h_over_dx,
                      SolverOptions options) {
    return from_shape(*make_sphere(centre, radius), dx, h_over_dx, std::move(options));
}

Solver Solver::cylinder(const Eigen::Vector3d& centre, double radius, double length, double dx, const Eigen::Vector3d& axis,
                        std::optional<double> h_over_dx, SolverOptions options) {
    return from_shape(*make_cylinder(centre, radius, length, axis), dx, h_over_dx, std::move(options));
}

void Solver::override_class(const std::vector<int>& particles, ParticleClass cls) {
    if (options_.scheme == Scheme::positive)
        throw std::invalid_argument("override_class: the positive scheme gives every boundary membership its own ghost "
                                    "condition, so it has no type I / type II choice to override; the override applies "
                                    "to scheme 'paper' and 'damped'");
    if (cls != ParticleClass::type_i && cls != ParticleClass::type_ii)
        throw std::invalid_argument("override_class: only type_i or type_ii can be forced, not " + to_string(cls));
    for (int i : particles) {
        if (i < 0 || i >= n_particles())
            throw std::invalid_argument("override_class: particle " + std::to_string(i) + " is outside [0, " + std::to_string(n_particles()) + ")");
        if (this->particles().patch_count(i) == 0)
            throw std::invalid_argument("override_class: " + describe_particle(this->particles(), i) + " lies on no patch (interior)");
    }
    if (class_override_.empty()) class_override_.assign(static_cast<size_t>(n_particles()), -1);
    for (int i : order_.ids_to_internal(particles)) class_override_[static_cast<size_t>(i)] = static_cast<std::int8_t>(cls);
    invalidate();
}

void Solver::clear_class_overrides() {
    class_override_.clear();
    invalidate();
}


void Solver::invalidate() {
    ready_ = false;
    conserved_volumes_ = Eigen::VectorXd();
    if (integrator_) integrator_->reset();
}

const VectorOperator& Solver::internal_plain_gradient() const {
    if (options_.scheme != Scheme::positive) return problem_.div;  // built on construction, stepped with
    if (!plain_ready_) {
        plain_ = sphheat::plain_gradient(StencilContext{particles_, neighbours_, *kernel_, h_}, options_.threads);
        plain_ready_ = true;
    }
    return plain_;
}

const VectorOperator& Solver::plain_gradient() const {
    const VectorOperator& g = internal_plain_gradient();
    if (order_.identity()) return g;
    if (view_.plain.comp[0].rows() == 0) view_.plain = to_user(g);
    return view_.plain;
}

void Solver::build_boundary_gradient() {
    gradient_ = sphheat::boundary_gradient(StencilContext{particles_, neighbours_, *kernel_, h_}, classes_,
                                           constraint_normal_, options_.type_ii, options_.threads);
    gradient_ready_ = true;
}

void Solver::set_material(Material material) {
    const int n = n_particles();
    if (material.rho.size() != n || material.c.size() != n || material.conductivity.rows() != n) {
        throw std::invalid_argument("material: rho, c and conductivity need one entry per particle (" + std::to_string(n) + ")");
    }
    for (int i = 0; i < n; ++i) {
        const bool ok = std::isfinite(material.rho[i]) && material.rho[i] > 0.0 && std::isfinite(material.c[i]) &&
                        material.c[i] > 0.0 && material.conductivity.row(i).allFinite() &&
                        (material.conductivity.row(i).array() > 0.0).all();
        if (!ok) throw std::invalid_argument("material of " + describe_particle(particles(), i) + " must be finite and positive");
    }
    if (!order_.identity()) {
        view_.material = material;
        material.rho = order_.to_internal(material.rho);
        material.c = order_.to_internal(material.c);
        material.conductivity = order_.to_internal(material.conductivity);
    }
    material_ = std::move(material);
    invalidate();
}

void Solver::set_source(Eigen::VectorXd q) {
    if (q.size() != n_particles()) throw std::invalid_argument("source needs one value per particle (" + std::to_string(n_particles()) + ")");
    for (int i = 0; i < q.size(); ++i)
        if (!std::isfinite(q[i])) throw std::invalid_argument("source of " + describe_particle(particles(), i) + " is not finite");
    const bool was_table = source_data_.varies_in_time();
    source_ = order_.to_internal(q);
    source_data_ = Datum();
    // The source enters only the constant part of the rate: no operator needs rebuilding (unless
    // a table's forcing must go).
    if (was_table) invalidate();
    else if (ready_) problem_.source = source_;
}

void Solver::set_source(const Datum& q) {
    check_datum(q, "source Q");
    if (q.kind() == Datum::Kind::per_particle) {
        if (q.size() != n_particles())
            throw std::invalid_argument("source Q has " + std::to_string(q.size()) + " values for " + std::to_string(n_particles()) +
                                        " particles");
        set_source(q.values());
        return;
    }
    if (q.kind() == Datum::Kind::constant) {
        set_source(Eigen::VectorXd::Constant(n_particles(), q.constant()));
        return;
    }
    source_ = Eigen::VectorXd::Constant(n_particles(), q.at(time_, 0));
    source_data_ = q;
    invalidate();
}

std::vector<int> Solver::select(const std::vector<std::string>& patches) const {
    if (patches.empty()) throw std::invalid_argument("no patch named: give a patch name, a list of names, or 'all'");
    std::vector<int> ids;
    // Group names as case files give them: NAME selects NAME_1, NAME_2, ... when NAME is no patch.
    for (const auto& name : expand_patch_groups(particles_.patch_names(), patches)) {
        if (name == "all") {
            for (int p = 0; p < static_cast<int>(particles_.patch_names().size()); ++p) ids.push_back(p);
        } else {
            ids.push_back(particles_.patch_id(name));
        }
    }
    return ids;
}

namespace {

void require_positive_for_radiation(Scheme scheme, const std::string& where) {
    if (scheme == Scheme::positive) return;
    throw std::invalid_argument("radiation on " + where + " needs scheme 'positive': the " + to_string(scheme) +
                                " scheme folds the boundary conditions into its gradient operators, which a "
                                "temperature-dependent condition would rebuild at every stage; use scheme='positive'");
}

}  // namespace

Datum Solver::resolve(const Datum& d, int patch, const std::string& what) const {
    if (d.kind() != Datum::Kind::per_particle) return d;
    const std::string& name = particles_.patch_names()[static_cast<size_t>(patch)];
    const std::vector<int> members = patch_particles(name);
    const Eigen::Index m = static_cast<Eigen::Index>(members.size());
    if (d.size() == m) return d;
    if (d.size() == n_particles()) {
        Eigen::VectorXd v(m);
        for (Eigen::Index r = 0; r < m; ++r) v[r] = d.values()[members[static_cast<size_t>(r)]];
        return Datum::per_particle(std::move(v));
    }
    throw std::invalid_argument(what + " on patch '" + name + "' has " + std::to_string(d.size()) + " values; give " +
                                std::to_string(m) + " (one per particle of the patch, in the order of patch_particles('" + name +
                                "')) or " + std::to_string(n_particles()) + " (one per particle)");
}

void Solver::set_boundary(const std::vector<std::string>& patches, const BoundaryCondition& bc) {
    const std::vector<int> ids = select(patches);
    if (ids.size() > 1) {
        // One value per particle of a patch is only defined for one patch: patches of equal size
        // (opposite faces of a box) would each read the array in their own order.
        for (const Datum* d : {&bc.value, &bc.alpha, &bc.ambient})
            if (d->kind() == Datum::Kind::per_particle && d->size() != n_particles())
                throw std::invalid_argument("per-particle " + to_string(bc.kind) + " data for " + std::to_string(ids.size()) +
                                            " patches have " + std::to_string(d->size()) + " values: with several patches give " +
                                            std::to_string(n_particles()) + " (one per particle), or set each patch alone in "
                                            "the order of its patch_particles()");
    }
    std::vector<BoundaryCondition> resolved;
    for (int p : ids) {
        BoundaryCondition b = bc;
        const std::string where = "patch '" + particles_.patch_names()[static_cast<size_t>(p)] + "'";
        // Per-particle data are first cut to the patch (N values: the patch's own entries), then
        // checked, so that entry numbers in messages follow patch_particles().
        const std::string kind = to_string(b.kind);
        b.value = resolve(b.value, p, kind + (b.kind == BoundaryKind::flux ? " q" : " value"));
        b.alpha = resolve(b.alpha, p, "convection alpha");
        b.ambient = resolve(b.ambient, p, "convection ambient");
        validate(b, where);
        if (b.radiates() || b.kind == BoundaryKind::radiation) require_positive_for_radiation(options_.scheme, where);
        resolved.push_back(std::move(b));
    }
    for (size_t j = 0; j < ids.size(); ++j) bcs_[static_cast<size_t>(ids[j])] = std::move(resolved[j]);
    invalidate();
}

void Solver::set_temperature(const std::vector<std::string>& patches, const Datum& value) {
    set_boundary(patches, BoundaryCondition::temperature(value));
}
void Solver::set_flux(const std::vector<std::string>& patches, const Datum& q) { set_boundary(patches, BoundaryCondition::flux(q)); }
void Solver::set_convection(const std::vector<std::string>& patches, const Datum& alpha, const Datum& ambient) {
    set_boundary(patches, BoundaryCondition::convection(alpha, ambient));
}

void Solver::set_radiation(const std::vector<std::string>& patches, double emissivity, double ambient) {
    const std::vector<int> ids = select(patches);
    std::vector<BoundaryCondition> next;
    for (int p : ids) {
        const std::string where = "patch '" + particles_.patch_names()[static_cast<size_t>(p)] + "'";
        // Emissivity 0 would silently mean "no radiation": here it is out of range, as validate says.
        const BoundaryCondition bc = bcs_[static_cast<size_t>(p)].with_radiation(emissivity, ambient);
        validate(emissivity == 0.0 ? BoundaryCondition::radiation(emissivity, ambient) : bc, where);
        validate(bc, where);
        require_positive_for_radiation(options_.scheme, where);
        next.push_back(bc);
    }
    for (size_t q = 0; q < ids.size(); ++q) bcs_[static_cast<size_t>(ids[q])] = next[q];
    invalidate();
}

void Solver::set_temperature_field(Eigen::VectorXd t) {
    if (t.size() != n_particles()) {
        throw std::invalid_argument("temperature has " + std::to_string(t.size()) + " values for " +
                                    std::to_string(n_particles()) + " particles");
    }
    for (int i = 0; i < t.size(); ++i)
        if (!std::isfinite(t[i])) throw std::invalid_argument("temperature of " + describe_particle(particles(), i) + " is not finite");
    temperature_ = order_.to_internal(t);
    temperature_changed();
}

void Solver::set_time(double t) {
    if (!std::isfinite(t)) throw std::invalid_argument("time must be finite");
    time_ = t;
}

Solver::FaceCondition Solver::face_condition(int i, int k) const {
    // lambda dT/dn generalises to n . Lambda grad T = (Lambda n) . grad T for a per-axis
    // conductivity; dividing by |Lambda n| gives the unit-normal form n' . grad T = kappa.
    const Eigen::Vector3d a = material_.conductivity.row(i).transpose().cwiseProduct(particles_.member_normal().row(k).transpose());
    const double scale = 1.0 / a.norm();
    const BoundaryCondition& bc = bcs_[static_cast<size_t>(particles_.member_patch()[static_cast<size_t>(k)])];
    // Radiation is linearised about the current temperature; below 0 K (refused when stepping,
    // by the forcing) about 0, so that the assembled A keeps c1 <= 0.
    const FaceCoefficients c =
        face_coefficients(bc, time_, member_index_[static_cast<size_t>(k)], scale, std::max(temperature_[i], 0.0));
    return FaceCondition{a * scale, c.c0, c.c1};
}

void Solver::prepare() {
    if (ready_) return;
    const int n = n_particles();
    classes_ = classify(particles_, bcs_, class_override_);
    constraint_normal_ = Points::Zero(n, 3);
    kappa_c0_ = Eigen::VectorXd::Zero(n);
    kappa_c1_ = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
        if (classes_.cls[static_cast<size_t>(i)] != ParticleClass::type_i) continue;
        const FaceCondition f = face_condition(i, classes_.membership[static_cast<size_t>(i)]);
        constraint_normal_.row(i) = f.normal.transpose();
        kappa_c0_[i] = f.c0;
        kappa_c1_[i] = f.c1;
    }
    SemiDiscrete& p = problem_;
    gradient_ready_ = false;
    gradient_ = BoundaryGradient();
    if (options_.scheme != Scheme::positive) {
        // The two-pass schemes step with the boundary gradient, kappa folded in.
        build_boundary_gradient();
        p.g0.resize(n, 3);
        for (int d = 0; d < 3; ++d) {
            const SparseRowMatrix& k = gradient_.k.comp[static_cast<size_t>(d)];
            p.g.comp[static_cast<size_t>(d)] = gradient_.g.comp[static_cast<size_t>(d)] + k * kappa_c1_.asDiagonal();
            p.g.comp[static_cast<size_t>(d)].makeCompressed();
            p.g0.col(d) = k * kappa_c0_;
        }
        if (!p.g.shares_pattern()) throw std::logic_error("internal: gradient components lost their shared pattern");
        // p.div is the plain gradient, built once on construction (plain_gradient() returns it).
    } else {
        p.g = VectorOperator();
        p.g0 = Points();
        p.div = VectorOperator();
    }
    p.lambda = material_.conductivity;
    p.inv_rho_c = (material_.rho.cwiseProduct(material_.c)).cwiseInverse();
    p.source = source_;
    p.fixed.assign(static_cast<size_t>(n), 0);
    p.fixed_value = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
        if (classes_.cls[static_cast<size_t>(i)] != ParticleClass::dirichlet) continue;
        const int k = classes_.membership[static_cast<size_t>(i)];
        p.fixed[static_cast<size_t>(i)] = 1;
        p.fixed_value[i] = bcs_[static_cast<size_t>(particles_.member_patch()[static_cast<size_t>(k)])].value.at(
            time_, member_index_[static_cast<size_t>(k)]);
    }
    p.damp_s = SparseRowMatrix();
    if (options_.scheme == Scheme::damped && options_.damping > 0.0) {
        p.damp_s = pairwise_laplacian(StencilContext{particles_, neighbours_, *kernel_, h_}, material_.conductivity,
                                      options_.threads);
        const Eigen::VectorXd& vol = particles_.volumes();
        p.damp_inner = (vol.cwiseProduct(material_.conductivity.rowwise().mean())).cwiseInverse();
        p.damp_outer = (options_.damping * h_ * h_) * (vol.cwiseProduct(p.inv_rho_c.cwiseInverse())).cwiseInverse();
    }
    p.threads = options_.threads;
    // Power iterations (stable_dt, rkl2's stage count) start from the cloud-order vector.
    if (!order_.identity() && p.power_start.size() != n) p.power_start = order_.to_internal(power_iteration_start(n));
    prepare_positive();
    build_forcing();
    // The explicit step's float32 copy of A (step_kernel.hpp); the forcing keeps it in step.
    if (options_.storage == Storage::float32) store_float_values(p);
    else clear_float_values(p);
    stable_dt_ = -1.0;
    limits_at_ = Eigen::VectorXd();
    limits_version_ = ~0ul;
    gershgorin_dt_ = options_.scheme == Scheme::positive ? sphheat::gershgorin_dt(p.direct, p.fixed) : -1.0;
    ready_ = true;
}

void Solver::prepare_positive() {
    SemiDiscrete& p = problem_;
    p.direct = SparseRowMatrix();
    p.direct_b = Eigen::VectorXd();
    positive_ = PositiveLaplacian();
    flux_fit_.reset();
    if (options_.scheme != Scheme::positive) return;
    const int n = n_particles();
    const Eigen::Index m = static_cast<Eigen::Index>(particles_.member_patch().size());
    // Every membership of a free particle carries a ghost with its face's condition
    // n' . grad T = kappa = c0 + c1 T (an unset patch is insulated: c0 = c1 = 0).
    ghost_normal_ = Points::Zero(m, 3);
    ghost_c0_ = Eigen::VectorXd::Zero(m);
    ghost_c1_ = Eigen::VectorXd::Zero(m);
    Points& ghost = ghost_normal_;
    Eigen::VectorXd& c0 = ghost_c0_;
    Eigen::VectorXd& c1 = ghost_c1_;
    for (int i = 0; i < n; ++i) {
        if (p.fixed[static_cast<size_t>(i)]) continue;
        for (int k = particles_.patch_begin(i); k < particles_.patch_begin(i + 1); ++k) {
            const FaceCondition f = face_condition(i, k);
            ghost.row(k) = f.normal.transpose();
            c0[k] = f.c0;
            c1[k] = f.c1;
        }
    }
    const StencilContext ctx{particles_, neighbours_, *kernel_, h_};
    const Points div_lambda = plain_axis_derivatives(ctx, material_.conductivity, options_.threads);
    PositiveLaplacianOptions po;
    po.compact = options_.support == Support::compact;
    try {
        positive_ = positive_laplacian(ctx, material_.conductivity, div_lambda, p.fixed, ghost, options_.threads, po);
    } catch (const std::invalid_argument& e) {
        if (!po.compact) throw;
        // Compact supports grow at most to 2h, and the constructors' default h is only dx
        // (default_h_over_dx). The Solver does not know whether h was chosen or defaulted, so the
        // hint is phrased to be true either way.
        throw std::invalid_argument(std::string(e.what()) + " (compact supports grow at most to 2h = " +
                                    fmt(kernel_->support_factor() * h_) + " at h = " + fmt(h_) +
                                    "; a strongly irregular cloud may need a larger h, e.g. h_over_dx = 1.5; "
                                    "when h_over_dx is not given it is 1.0 under compact supports)");
    }
    // The diagonal is -sum_j w_ij (taken in the assembly) plus the boundary terms (one routine,
    // shared with the forcing that re-evaluates them when the data vary).
    PositiveBoundaryTerms terms = positive_boundary_terms(particles_, positive_, p.fixed, c0, c1);
    Eigen::VectorXd& diag = terms.diagonal;
    Eigen::VectorXd& rhs = terms.rhs;
    p.direct = assemble_positive_operator(positive_.weights, diag, p.inv_rho_c, p.fixed, options_.threads);
    p.direct_b = p.inv_rho_c.cwiseProduct(rhs);
}

PositiveRows Solver::operator_rows(const std::vector<int>& rows) {
    if (options_.scheme != Scheme::positive) {
        throw std::invalid_argument("operator_rows: the " + to_string(options_.scheme) +
                                    " scheme has no row-wise assembly; it needs scheme 'positive'");
    }
    prepare();
    if (problem_.forcing) {
        throw std::invalid_argument("operator_rows: boundary data that vary in time are not assembled row-wise yet; "
                                    "use data constant in time");
    }
    const PositiveRowInputs in{particles_, *kernel_, h_, material_.conductivity, problem_.inv_rho_c, problem_.fixed,
                               ghost_normal_, ghost_c0_, ghost_c1_};
    PositiveLaplacianOptions po;
    po.compact = options_.support == Support::compact;
    // Ids out of range pass unmapped, for assemble_positive_rows to name them; a repeated id is
    // named here, in the cloud's numbering.
    if (!order_.identity()) {
        std::vector<char> seen(static_cast<size_t>(n_particles()), 0);
        for (int i : rows) {
            if (i < 0 || i >= n_particles()) continue;
            if (seen[static_cast<size_t>(i)]) throw std::invalid_argument("particle " + std::to_string(i) + " is listed twice among the rows");
            seen[static_cast<size_t>(i)] = 1;
        }
    }
    std::vector<int> internal = rows;
    for (int& i : internal)
        if (i >= 0 && i < n_particles()) i = order_.internal(i);
    PositiveRows r = assemble_positive_rows(in, internal, options_.threads, po);
    r.rows = rows;
    r.weights = order_.to_user(r.weights, false, true);
    r.a = order_.to_user(r.a, false, true);
    return r;
}

void Solver::linearise_for_limits() {
    if (!nonlinear(problem_)) return;
    Eigen::VectorXd at = problem_.forcing->stiffest(time_, temperature_);
    at_stage(problem_, time_, at);
    if (limits_at_.size() == at.size() && limits_at_ == at && problem_.operator_version == limits_version_) return;
    limits_at_ = std::move(at);
    limits_version_ = problem_.operator_version;
    gershgorin_dt_ = sphheat::gershgorin_dt(problem_.direct, problem_.fixed);
    stable_dt_ = -1.0;
}

void Solver::build_forcing() {
    SemiDiscrete& p = problem_;
    p.forcing.reset();
    p.operator_version = 0;
    bool varies = source_data_.varies_in_time();
    for (const BoundaryCondition& bc : bcs_) varies = varies || bc.varies();
    if (!varies) return;  // the constant-data path: nothing is re-evaluated
    const int n = n_particles();
    BoundaryModel m;
    m.conditions = bcs_;
    m.begin.resize(static_cast<size_t>(n) + 1);
    for (int i = 0; i <= n; ++i) m.begin[static_cast<size_t>(i)] = particles_.patch_begin(i);
    m.patch = particles_.member_patch();
    m.index = member_index_;
    m.scale = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.patch.size()));
    for (int i = 0; i < n; ++i) {
        for (int k = particles_.patch_begin(i); k < particles_.patch_begin(i + 1); ++k) {
            const Eigen::Vector3d a =
                material_.conductivity.row(i).transpose().cwiseProduct(particles_.member_normal().row(k).transpose());
            m.scale[k] = 1.0 / a.norm();
        }
    }
    for (const BoundaryCondition& bc : bcs_) {
        if (!bc.radiates()) continue;
        m.patch_names = particles_.patch_names();
        m.positions = particles_.positions();
        if (!order_.identity())
            for (int i = 0; i < n; ++i) m.ids.push_back(order_.user(i));
        break;
    }
    auto f = std::make_shared<BoundaryForcing>(std::move(m));
    if (options_.scheme == Scheme::positive) {
        f->set_positive(positive_, p.direct, p.fixed);
    } else {
        std::vector<int> type_i(static_cast<size_t>(n), -1);
        for (int i = 0; i < n; ++i)
            if (classes_.cls[static_cast<size_t>(i)] == ParticleClass::type_i) type_i[static_cast<size_t>(i)] = classes_.membership[static_cast<size_t>(i)];
        f->set_two_pass(gradient_.k, type_i, particles_.patch_names());
    }
    std::vector<int> fixed, membership;
    for (int i = 0; i < n; ++i) {
        if (!p.fixed[static_cast<size_t>(i)]) continue;
        fixed.push_back(i);
        membership.push_back(classes_.membership[static_cast<size_t>(i)]);
    }
    f->set_fixed(fixed, membership);
    f->set_source(source_data_);
    p.forcing = std::move(f);
}

void Solver::refresh_data() {
    if (problem_.forcing) at_stage(problem_, time_, temperature_);
}

const PositiveLaplacian& Solver::positive_stencils() {
    prepare();
    if (order_.identity()) return positive_;
    PositiveLaplacian& v = view_.positive;
    v.weights = order_.to_user(positive_.weights);
    v.beta = order_.members_to_user(positive_.beta);
    v.residual = order_.to_user(positive_.residual);
    v.iterations = order_.to_user(positive_.iterations);
    v.support = order_.to_user(positive_.support);
    v.route = order_.to_user(positive_.route);
    // Mixed moments by particle (the cloud's ids), then in their order within the particle.
    v.mixed = positive_.mixed;
    for (MixedMoment& mm : v.mixed) {
        mm.particle = order_.user(mm.particle);
        mm.a = order_.user_member(mm.a);
        mm.b = order_.user_member(mm.b);
        for (auto& entry : mm.slope) entry.first = order_.user_member(entry.first);
    }
    std::stable_sort(v.mixed.begin(), v.mixed.end(), [](const MixedMoment& a, const MixedMoment& b) { return a.particle < b.particle; });
    return v;
}

void Solver::impose_dirichlet() {
    for (int i = 0; i < n_particles(); ++i)
        if (problem_.fixed[static_cast<size_t>(i)]) temperature_[i] = problem_.fixed_value[i];
    temperature_changed();
}

void Solver::refresh_limits() {
    if (!problem_.forcing) return;
    if (nonlinear(problem_)) {
        linearise_for_limits();
        return;
    }
    // Tables in time: A at time() (the data advance would step with).
    refresh_data();
    if (problem_.operator_version == limits_version_) return;
    limits_version_ = problem_.operator_version;
    if (options_.scheme == Scheme::positive) gershgorin_dt_ = sphheat::gershgorin_dt(problem_.direct, problem_.fixed);
    stable_dt_ = -1.0;
}

double Solver::stable_dt() {
    prepare();
    refresh_limits();
    if (stable_dt_ < 0.0) {
        // Power iteration approaches rho(A) from below (measured 0.6-1.9 % low against dense
        // eigenvalues at dx = 0.25 and 0.1), so the limit is taken 5 % inside 2 / estimate.
        // The start vector is laid out in the cloud's order, so that the estimate does not depend on
        // the internal order beyond round-off.
        const double rho = 1.05 * spectral_radius_estimate(problem_, 60);
        stable_dt_ = rho > 0.0 ? 2.0 / rho : std::numeric_limits<double>::infinity();
        // The 5 % margin can put the estimate below the provable limit (seen with compact
        // supports, where the estimate nears the Gershgorin bound): never report less than it.
        if (options_.scheme == Scheme::positive) stable_dt_ = std::max(stable_dt_, gershgorin_dt_);
    }
    return stable_dt_;
}

double Solver::gershgorin_dt() {
    if (options_.scheme != Scheme::positive) {
        throw std::invalid_argument("gershgorin_dt: the " + to_string(options_.scheme) +
                                    " scheme's operator is not a Metzler matrix, so no Gershgorin limit holds; use stable_dt()");
    }
    prepare();
    refresh_limits();
    return gershgorin_dt_;
}

double Solver::explicit_dt() { return options_.scheme == Scheme::positive ? gershgorin_dt() : stable_dt(); }

bool Solver::limits_vary() {
    prepare();
    return problem_.forcing != nullptr;
}

bool Solver::advance_auto(double origin, long done, double t_end, const IntegratorOptions& options,
                          const std::function<bool(long, double)>& after_step) {
    if (!std::isfinite(t_end) || t_end < time_) {
        throw std::invalid_argument("t_end = " + fmt(t_end) + " must be finite and not before the current time " + fmt(time_));
    }
    Integrator& integrator = integrator_for(options);
    if (!integrator.is_explicit_limited()) {
        advance_adaptive(t_end, options, AdaptiveOptions{}, after_step);
        return time_ >= t_end;
    }
    prepare();
    if (!limits_vary()) return advance_from(origin, done, t_end, explicit_dt(), options, after_step);
    refresh_data();
    impose_dirichlet();
    while (time_ < t_end) {
        // The bound of A at this step's start (re-evaluated only when A moved, refresh_limits).
        const double dt = explicit_dt();
        refresh_data();  // the radiation limits leave A linearised about max(T, ambient)
        const double tk = t_end - time_ <= dt * (1.0 + 1e-9) ? t_end : time_ + dt;
        const int bad = integrator.step(problem_, time_, temperature_, tk - time_);
        ++steps_;
        temperature_changed();
        time_ = tk;
        if (bad >= 0) {
            throw std::runtime_error("temperature of " + describe_particle(particles_, bad) + " became non-finite at step " +
                                     std::to_string(steps_) + " (t = " + fmt(time_) + ")");
        }
        if (after_step && !after_step(steps_, time_)) return time_ >= t_end;
    }
    return true;
}

void Solver::check_dt(double dt, const Integrator& integrator) {
    if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("time step dt = " + fmt(dt) + " must be finite and positive");
    if (!integrator.is_explicit_limited()) return;
    // Inside the provable limit no estimate is needed (and the power iteration is not run).
    if (options_.scheme == Scheme::positive && dt <= gershgorin_dt()) return;
    const double limit = stable_dt();
    if (dt > limit) {
        // The positive scheme's provable limit is named too: it is the step to take (compact
        // supports, the default, give about dx^2/6 on a lattice).
        const std::string provable = options_.scheme == Scheme::positive
                                         ? " and the provable limit gershgorin_dt() = " + fmt(gershgorin_dt_) + " (" +
                                               to_string(options_.support) + " supports)"
                                         : std::string();
        throw std::invalid_argument("time step dt = " + fmt(dt) + " exceeds the forward Euler stability limit " + fmt(limit) +
                                    " (2 / spectral radius of the operator, estimated by power iteration)" + provable +
                                    " of integrator '" + integrator.options().name + "'; use dt <= " +
                                    fmt(options_.scheme == Scheme::positive ? gershgorin_dt_ : limit) +
                                    ", or integrator 'rkl2' (super-time-stepping) or 'theta' (implicit), which take any dt");
    }
}

Integrator& Solver::integrator_for(const IntegratorOptions& options) {
    if (!integrator_ || integrator_->options() != options) integrator_ = make_integrator(options);
    return *integrator_;
}

AdaptiveReport Solver::advance_adaptive(double t_end, const IntegratorOptions& options, const AdaptiveOptions& adaptive,
                                       const std::function<bool(long, double)>& after_step) {
    if (!std::isfinite(t_end) || t_end < time_) {
        throw std::invalid_argument("t_end = " + fmt(t_end) + " must be finite and not before the current time " + fmt(time_));
    }
    Integrator& integrator = integrator_for(options);
    prepare();
    refresh_data();
    impose_dirichlet();
    AdaptiveOptions o = adaptive;
    if (integrator.is_explicit_limited()) o.dt_max = o.dt_max > 0.0 ? std::min(o.dt_max, stable_dt()) : stable_dt();
    o.ladder = o.ladder || integrator.reuses_factorisations();
    adaptive_ = AdaptiveReport{};
    adaptive_ = sphheat::advance_adaptive(integrator, problem_, time_, temperature_, t_end, o, [&](double, const AdaptiveReport& r) {
        ++steps_;
        temperature_changed();
        adaptive_ = r;
        return after_step ? after_step(steps_, time_) : true;
    });
    return adaptive_;
}

SteadyReport Solver::solve_steady(const SteadyOptions& options) {
    prepare();
    // The data at time(); radiation is linearised by the steady iteration itself (from
    // max(T, ambient), so a start below 0 K is no error there).
    if (!nonlinear(problem_)) refresh_data();
    impose_dirichlet();
    const Eigen::VectorXd capacity =
        particles_.volumes().cwiseProduct(material_.rho).cwiseProduct(material_.c);
    Eigen::VectorXd t = temperature_;
    // An all-flux problem drops the equation of the cloud's particle 0, whatever the internal order.
    SteadyOptions o = options;
    o.pinned = order_.internal(0);
    o.pinned_label = 0;
    SteadyReport r = sphheat::solve_steady(problem_, capacity, o, t, time_);
    for (int i = 0; i < t.size(); ++i)
        if (!std::isfinite(t[i])) throw std::runtime_error("steady temperature of " + describe_particle(particles_, i) + " is not finite");
    temperature_ = std::move(t);
    temperature_changed();
    if (options_.scheme == Scheme::positive) {
        // The balance is a report: a cloud whose conserved volumes cannot be found still has its
        // steady state, and says why the balance is missing.
        try {
            steady_balance(r);
        } catch (const std::exception& e) {
            r.net_heat_input = r.heat_balance = std::numeric_limits<double>::quiet_NaN();
            r.balance_unavailable = e.what();
        }
    }
    return r;
}

IntegratorStats Solver::integrator_stats() const { return integrator_ ? integrator_->stats() : IntegratorStats{}; }

void Solver::step(double dt) { advance(time_ + dt, dt); }

void Solver::advance(double t_end, double dt, const IntegratorOptions& integrator) { advance(t_end, dt, integrator, nullptr); }

bool Solver::advance(double t_end, double dt, const std::function<bool(long, double)>& after_step) {
    return advance(t_end, dt, IntegratorOptions{}, after_step);
}

bool Solver::advance(double t_end, double dt, const IntegratorOptions& options,
                     const std::function<bool(long, double)>& after_step) {
    return advance_from(time_, 0, t_end, dt, options, after_step);
}

void Solver::set_steps_taken(long steps) {
    if (steps < 0) throw std::invalid_argument("steps_taken = " + std::to_string(steps) + " must not be negative");
    steps_ = steps;
}

bool Solver::advance_from(double origin, long done, double t_end, double dt, const IntegratorOptions& options,
                          const std::function<bool(long, double)>& after_step) {
    if (done < 0) throw std::invalid_argument("advance_from: done = " + std::to_string(done) + " must not be negative");
    if (!std::isfinite(origin)) throw std::invalid_argument("advance_from: origin must be finite");
    if (!std::isfinite(t_end) || t_end < time_) {
        throw std::invalid_argument("t_end = " + fmt(t_end) + " must be finite and not before the current time " + fmt(time_));
    }
    Integrator& integrator = integrator_for(options);
    check_dt(dt, integrator);
    prepare();
    refresh_data();
    impose_dirichlet();
    const double t0 = origin;
    // The 1e-9 keeps round-off in (t_end - t0)/dt from adding a sliver of a step.
    const long n = static_cast<long>(std::ceil((t_end - t0) / dt - 1e-9));
    double t_prev = time_;
    if (done < n) integrator.begin(problem_, (n == 1 ? t_end : t0 + dt) - t0);
    for (long k = done + 1; k <= n; ++k) {
        const double tk = k == n ? t_end : t0 + static_cast<double>(k) * dt;
        const int bad = integrator.step(problem_, t_prev, temperature_, tk - t_prev);
        ++steps_;
        temperature_changed();
        time_ = tk;
        t_prev = tk;
        if (bad >= 0) {
            throw std::runtime_error("temperature of " + describe_particle(particles_, bad) + " became non-finite at step " +
                                     std::to_string(steps_) + " (t = " + fmt(time_) + ")");
        }
        if (after_step && !after_step(steps_, time_)) return k == n;
    }
    return true;
}

const Classification& Solver::classification() {
    prepare();
    if (order_.identity()) return classes_;
    std::vector<int> membership = classes_.membership;
    for (int& k : membership)
        if (k >= 0) k = order_.user_member(k);
    view_.classes = Classification{order_.to_user(classes_.cls), order_.to_user(membership)};
    return view_.classes;
}

const BoundaryGradient& Solver::boundary_gradient() {
    prepare();
    if (!gradient_ready_) build_boundary_gradient();
    if (order_.identity()) return gradient_;
    view_.gradient = BoundaryGradient{to_user(gradient_.g), to_user(gradient_.k)};
    return view_.gradient;
}

const Points& Solver::constraint_normal() {
    prepare();
    if (order_.identity()) return constraint_normal_;
    view_.constraint_normal = order_.to_user(constraint_normal_);
    return view_.constraint_normal;
}

const SemiDiscrete& Solver::semi_discrete() {
    prepare();
    refresh_data();
    if (order_.identity()) return problem_;
    // A copy in the cloud's order: every per-particle array gathered back, every matrix P A P^T;
    // the forcing (internal order) stays behind, its data having been taken at time() above.
    const SemiDiscrete& p = problem_;
    SemiDiscrete& v = view_.problem;
    v.g = to_user(p.g);
    v.g0 = p.g0.rows() > 0 ? Points(order_.to_user(p.g0)) : p.g0;
    v.div = to_user(p.div);
    v.lambda = order_.to_user(p.lambda);
    v.inv_rho_c = order_.to_user(p.inv_rho_c);
    v.source = order_.to_user(p.source);
    v.damp_s = order_.to_user(p.damp_s);
    v.damp_inner = p.damp_inner.size() > 0 ? Eigen::VectorXd(order_.to_user(p.damp_inner)) : p.damp_inner;
    v.damp_outer = p.damp_outer.size() > 0 ? Eigen::VectorXd(order_.to_user(p.damp_outer)) : p.damp_outer;
    v.direct = order_.to_user(p.direct);
    v.direct_b = p.direct_b.size() > 0 ? Eigen::VectorXd(order_.to_user(p.direct_b)) : p.direct_b;
    v.fixed = order_.to_user(p.fixed);
    v.fixed_value = order_.to_user(p.fixed_value);
    v.threads = p.threads;
    v.forcing.reset();
    v.operator_version = p.operator_version;
    return v;
}

VectorOperator Solver::to_user(const VectorOperator& op) const {
    VectorOperator out;
    for (size_t d = 0; d < 3; ++d) out.comp[d] = order_.to_user(op.comp[d]);
    return out;
}

SparseRowMatrix Solver::type_ii_interpolation() {
    prepare();
    return order_.to_user(sphheat::type_ii_interpolation(StencilContext{particles_, neighbours_, *kernel_, h_}, classes_,
                                                         options_.type_ii, options_.threads));
}

const Material& Solver::material() const { return order_.identity() ? material_ : view_.material; }

namespace {
// Python hands out views of these caches: refill them in place, never move a new buffer in.
void fill_in_place(Eigen::VectorXd& dst, const Eigen::VectorXd& src) {
    if (dst.size() != src.size()) dst.resize(src.size());
    dst = src;
}
}  // namespace

const Eigen::VectorXd& Solver::source() const {
    if (order_.identity()) return source_;
    fill_in_place(view_.source, order_.to_user(source_));
    return view_.source;
}

const Eigen::VectorXd& Solver::temperature() const {
    if (order_.identity()) return temperature_;
    if (view_.temperature_at != temperature_version_) {
        fill_in_place(view_.temperature, order_.to_user(temperature_));
        view_.temperature_at = temperature_version_;
    }
    return view_.temperature;
}

const NeighbourList& Solver::neighbours() const {
    if (order_.identity()) return neighbours_;
    if (view_.neighbours.offsets.empty()) view_.neighbours = order_.to_user(neighbours_);
    return view_.neighbours;
}

Eigen::VectorXd Solver::kappa() {
    prepare();
    if (!problem_.forcing) return order_.to_user(Eigen::VectorXd(kappa_c0_ + kappa_c1_.cwiseProduct(temperature_)));
    // Data that vary: the conditions at time().
    Eigen::VectorXd kap = Eigen::VectorXd::Zero(n_particles());
    for (int i = 0; i < n_particles(); ++i) {
        if (classes_.cls[static_cast<size_t>(i)] != ParticleClass::type_i) continue;
        const FaceCondition f = face_condition(i, classes_.membership[static_cast<size_t>(i)]);
        kap[i] = f.c0 + f.c1 * temperature_[i];
    }
    return order_.to_user(kap);
}

Points Solver::flux() {
    prepare();
    Points q(n_particles(), 3);
    if (options_.scheme != Scheme::positive) {
        refresh_data();  // g0 at time(), not at the last stage an integrator evaluated
        apply_flux(problem_, temperature_, q, true);
        return order_.to_user(q);
    }
    // The ghosts' kappa at the current temperatures (and at time() when the data vary), then the
    // fit over each stencil.
    Eigen::VectorXd kap(ghost_c0_.size());
    const auto& owner = particles_.member_particle();
    for (Eigen::Index k = 0; k < kap.size(); ++k) {
        const int i = owner[static_cast<size_t>(k)];
        if (problem_.forcing && !problem_.fixed[static_cast<size_t>(i)]) {
            const FaceCondition f = face_condition(i, static_cast<int>(k));
            kap[k] = f.c0 + f.c1 * temperature_[i];
        } else {
            kap[k] = ghost_c0_[k] + ghost_c1_[k] * temperature_[i];
        }
    }
    // Factored once (what does not depend on T), then one pass over the stencils an output.
    const StencilContext ctx{particles_, neighbours_, *kernel_, h_};
    if (!flux_fit_)
        flux_fit_ = std::make_shared<const StencilGradientFit>(factor_stencil_gradient(ctx, positive_.weights, ghost_normal_, options_.threads));
    q = apply_stencil_gradient(*flux_fit_, ctx, positive_.weights, kap, temperature_, options_.threads);
    for (int d = 0; d < 3; ++d) q.col(d) = q.col(d).cwiseProduct(material_.conductivity.col(d));
    return order_.to_user(q);
}

double Solver::heat_content() const {
    // Summed in the cloud's order, so that the total does not depend on the internal order.
    double s = 0.0;
    for (int u = 0; u < n_particles(); ++u) {
        const int i = order_.internal(u);
        s += particles_.volumes()[i] * material_.rho[i] * material_.c[i] * temperature_[i];
    }
    return s;
}

}  // namespace sphheat

namespace sphheat {

void Solver::build_areas() {
    if (conserved_volumes_.size() == n_particles()) return;
    if (options_.scheme != Scheme::positive)
        throw std::invalid_argument("conserved volumes and boundary areas need scheme 'positive' (the " +
                                    to_string(options_.scheme) + " scheme has no per-membership boundary weights)");
    prepare();
    const int n = n_particles();
    const Eigen::Index m = static_cast<Eigen::Index>(particles_.member_patch().size());
    // Every particle's stencil, the fixed ones too: for a free particle the same weights and
    // ghosts as the scheme's own (a stencil does not depend on the other particles' classes).
    full_ghost_normal_ = Points::Zero(m, 3);
    for (int i = 0; i < n; ++i) {
        for (int k = particles_.patch_begin(i); k < particles_.patch_begin(i + 1); ++k) {
            const Eigen::Vector3d a =
                material_.conductivity.row(i).transpose().cwiseProduct(particles_.member_normal().row(k).transpose());
            full_ghost_normal_.row(k) = (a * (1.0 / a.norm())).transpose();  // as face_condition
        }
    }
    const std::vector<char> none(static_cast<size_t>(n), 0);
    bool any_fixed = false;
    for (char f : problem_.fixed) any_fixed = any_fixed || f;
    const StencilContext ctx{particles_, neighbours_, *kernel_, h_};
    if (any_fixed) {
        const Points div_lambda = plain_axis_derivatives(ctx, material_.conductivity, options_.threads);
        PositiveLaplacianOptions po;
        po.compact = options_.support == Support::compact;
        full_ = positive_laplacian(ctx, material_.conductivity, div_lambda, none, full_ghost_normal_, options_.threads, po);
    } else {
        full_ = positive_;
    }
    // Scaled to a unit largest diagonal: the pinned row of the null-vector solve is e_p^T, and
    // rows of k / dx^2 ~ 1e8 beside it leave z^T L far from round-off (measured 3e-5 relative on
    // the heat sink in SI units).
    SparseRowMatrix lap = assemble_positive_operator(full_.weights, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n),
                                                     none, options_.threads);
    double top = 0.0;
    for (int i = 0; i < n; ++i) top = std::max(top, std::abs(lap.coeff(i, i)));
    if (top > 0.0) lap *= 1.0 / top;
    SteadyOptions so;
    so.linear_solver = "direct";
    conserved_volumes_ = conserved_heat_capacities(lap, particles_.volumes(), so);
    areas_ = Eigen::VectorXd::Zero(m);
    for (int i = 0; i < n; ++i) {
        for (int k = particles_.patch_begin(i); k < particles_.patch_begin(i + 1); ++k) {
            const Eigen::Vector3d a =
                material_.conductivity.row(i).transpose().cwiseProduct(particles_.member_normal().row(k).transpose());
            areas_[k] = conserved_volumes_[i] * full_.beta[k] / a.norm();
        }
    }
    // The edge and corner closures of the free rows bring in flux data too (fold_face_conditions
    // with c1 = 0): their part of d(heat in)/dq_k, so that a flux brings in exactly sum q_k a_k
    // when the faces it meets carry no convection.
    const auto scale = [&](int i, int k) {
        return 1.0 / material_.conductivity.row(i).transpose().cwiseProduct(particles_.member_normal().row(k).transpose()).norm();
    };
    const std::vector<int> owner = particles_.member_particle();
    for (const MixedMoment& mm : positive_.mixed) {
        const int i = mm.particle;
        const double f = -conserved_volumes_[i] * mm.gamma;
        double sum = 0.0;
        for (const auto& [k, c] : mm.slope) {
            areas_[k] += f * c * scale(owner[static_cast<size_t>(k)], k);
            sum += c;
        }
        areas_[mm.a] += f * (-sum - mm.curvature * mm.along_a) * scale(i, mm.a);
        areas_[mm.b] += f * (-mm.curvature * mm.along_b) * scale(i, mm.b);
    }
    user_volumes_ = order_.to_user(conserved_volumes_);
    user_areas_ = order_.members_to_user(areas_);
}

void Solver::steady_balance(SteadyReport& r) {
    build_areas();
    if (nonlinear(problem_)) at_stage(problem_, time_, temperature_);
    const Eigen::VectorXd& y = conserved_volumes_;
    const Eigen::VectorXd rate = assemble_matrix(problem_) * temperature_ + assemble_vector(problem_);
    double balance = 0.0, sources = 0.0;
    for (int u = 0; u < n_particles(); ++u) {
        const int i = order_.internal(u);
        if (problem_.fixed[static_cast<size_t>(i)]) continue;
        balance += y[i] * material_.rho[i] * material_.c[i] * rate[i];
    }
    for (int u = 0; u < n_particles(); ++u) {
        const int i = order_.internal(u);
        sources += y[i] * source_[i];
    }
    r.heat_balance = balance;
    r.net_heat_input = boundary_heat_rate({"all"}).total + sources;
}

const Eigen::VectorXd& Solver::conserved_volumes() {
    build_areas();
    return user_volumes_;
}

const Eigen::VectorXd& Solver::boundary_areas() {
    build_areas();
    return user_areas_;
}

Solver::HeatRate Solver::boundary_heat_rate(const std::vector<std::string>& names) {
    build_areas();
    const std::vector<std::string>& all = particles_.patch_names();
    const std::vector<int> ids = select(names);
    const int n = n_particles();
    const auto& patch = particles_.member_patch();
    const Eigen::Index m = static_cast<Eigen::Index>(patch.size());
    // c0, c1 of every membership of a free particle at the current time and temperatures (radiation
    // linearised about them, so c0 + c1 T is its kappa).
    // The slopes along the faces are of the data alone (dc0, dc1: without radiation), as the
    // forcing folds them.
    Eigen::VectorXd c0 = Eigen::VectorXd::Zero(m), c1 = Eigen::VectorXd::Zero(m);
    Eigen::VectorXd dc0 = Eigen::VectorXd::Zero(m), dc1 = Eigen::VectorXd::Zero(m);
    for (int i = 0; i < n; ++i) {
        if (problem_.fixed[static_cast<size_t>(i)]) continue;
        for (int k = particles_.patch_begin(i); k < particles_.patch_begin(i + 1); ++k) {
            const FaceCondition f = face_condition(i, k);
            c0[k] = dc0[k] = f.c0;
            c1[k] = dc1[k] = f.c1;
            const BoundaryCondition& bc = bcs_[static_cast<size_t>(patch[static_cast<size_t>(k)])];
            if (!bc.radiates() || bc.kind == BoundaryKind::temperature) continue;
            const Eigen::Vector3d a =
                material_.conductivity.row(i).transpose().cwiseProduct(particles_.member_normal().row(k).transpose());
            const double e = bc.emissivity * stefan_boltzmann / a.norm();
            const double ts = std::max(temperature_[i], 0.0), t3 = ts * ts * ts, ta2 = bc.radiation_ambient * bc.radiation_ambient;
            dc1[k] += 4.0 * e * t3;
            dc0[k] -= e * (ta2 * ta2 + 3.0 * t3 * ts);
        }
    }
    const Eigen::VectorXd& y = conserved_volumes_;
    const Eigen::VectorXd& t = temperature_;
    std::vector<double> by_patch(all.size(), 0.0);
    for (int i = 0; i < n; ++i) {
        if (problem_.fixed[static_cast<size_t>(i)]) continue;
        for (int k = particles_.patch_begin(i); k < particles_.patch_begin(i + 1); ++k)
            by_patch[static_cast<size_t>(patch[static_cast<size_t>(k)])] += y[i] * positive_.beta[k] * (c0[k] + c1[k] * t[i]);
    }
    // The edge and corner closures (fold_face_conditions), each to the face it differentiates.
    for (const MixedMoment& mm : positive_.mixed) {
        const int i = mm.particle;
        double s0 = 0.0, s1 = 0.0;
        for (const auto& [k, c] : mm.slope) {
            s0 += c * (dc0[k] - dc0[mm.a]);
            s1 += c * (dc1[k] - dc1[mm.a]);
        }
        const double g = c1[mm.a] - mm.curvature;
        const double ka = c0[mm.a] + c1[mm.a] * t[i], kb = c0[mm.b] + c1[mm.b] * t[i];
        by_patch[static_cast<size_t>(patch[static_cast<size_t>(mm.a)])] -=
            y[i] * mm.gamma * (s0 + s1 * t[i] + g * (mm.along_a * ka + mm.along_b * kb));
    }
    // Fixed particles: what their full stencil would need, their temperature held at its
    // (possibly changing) value: the reaction, shared among their prescribed-temperature
    // memberships by beta (their other memberships carry their own data).
    const SparseRowMatrix& w = full_.weights;
    for (int i = 0; i < n; ++i) {
        if (!problem_.fixed[static_cast<size_t>(i)]) continue;
        const double rho_c = material_.rho[i] * material_.c[i];
        const int kd = classes_.membership[static_cast<size_t>(i)];
        const Datum& value = bcs_[static_cast<size_t>(patch[static_cast<size_t>(kd)])].value;
        const Eigen::Index at = member_index_[static_cast<size_t>(kd)];
        const double eps = 1e-6 * std::max(1.0, std::abs(time_));
        const double rate = value.varies_in_time() ? (value.at(time_ + eps, at) - value.at(time_ - eps, at)) / (2.0 * eps) : 0.0;
        double r = rho_c * rate - source_[i];
        for (SparseRowMatrix::InnerIterator it(w, i); it; ++it) r -= it.value() * (t[it.col()] - t[i]);
        double share = 0.0;
        for (int k = particles_.patch_begin(i); k < particles_.patch_begin(i + 1); ++k) {
            const BoundaryCondition& bc = bcs_[static_cast<size_t>(patch[static_cast<size_t>(k)])];
            if (bc.kind == BoundaryKind::temperature) {
                share += full_.beta[k];
                continue;
            }
            const Eigen::Vector3d a =
                material_.conductivity.row(i).transpose().cwiseProduct(particles_.member_normal().row(k).transpose());
            const FaceCoefficients fc = face_coefficients(bc, time_, member_index_[static_cast<size_t>(k)], 1.0 / a.norm(),
                                                          std::max(t[i], 0.0));
            const double known = full_.beta[k] * (fc.c0 + fc.c1 * t[i]);
            by_patch[static_cast<size_t>(patch[static_cast<size_t>(k)])] += y[i] * known;
            r -= known;
        }
        for (int k = particles_.patch_begin(i); k < particles_.patch_begin(i + 1); ++k) {
            const BoundaryCondition& bc = bcs_[static_cast<size_t>(patch[static_cast<size_t>(k)])];
            if (bc.kind != BoundaryKind::temperature) continue;
            by_patch[static_cast<size_t>(patch[static_cast<size_t>(k)])] += y[i] * r * (share > 0.0 ? full_.beta[k] / share : 0.0);
        }
    }
    HeatRate out;
    for (int p : ids) out.patches.push_back(all[static_cast<size_t>(p)]);
    out.rate.resize(static_cast<Eigen::Index>(ids.size()));
    for (size_t q = 0; q < ids.size(); ++q) {
        out.rate[static_cast<Eigen::Index>(q)] = by_patch[static_cast<size_t>(ids[q])];
        out.total += by_patch[static_cast<size_t>(ids[q])];
    }
    return out;
}

}  // namespace sphheat
