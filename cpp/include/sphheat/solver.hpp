#pragma once
/// \file solver.hpp
/// The user-facing solver: particles, material, boundary conditions, state and time stepping.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/physics/boundary_conditions.hpp"
#include "sphheat/geometry/box.hpp"
#include "sphheat/geometry/cloud.hpp"
#include "sphheat/geometry/surface_cloud.hpp"
#include "sphheat/discretisation/classify.hpp"
#include "sphheat/discretisation/kernel.hpp"
#include "sphheat/physics/material.hpp"
#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/discretisation/operators.hpp"
#include "sphheat/geometry/particles.hpp"
#include "sphheat/discretisation/positive_laplacian.hpp"
#include "sphheat/discretisation/positive_rows.hpp"
#include "sphheat/discretisation/stencil_gradient.hpp"
#include "sphheat/partition/particle_order.hpp"
#include "sphheat/time/adaptive.hpp"
#include "sphheat/time/integrator.hpp"
#include "sphheat/time/semi_discrete.hpp"
#include "sphheat/time/steady_state.hpp"
#include "sphheat/time/step_kernel.hpp"
#include "sphheat/time/stepping.hpp"

namespace sphheat {

/// The discretisation of the heat equation.
enum class Scheme : std::uint8_t {
    paper = 0,     ///< the paper's two passes, faithfully (has growing modes near walls: see README)
    damped = 1,    ///< the paper's two passes plus a resolution-scaled hyperviscosity (experimental)
    positive = 2,  ///< one non-negative, quadratic-exact stencil per particle (positive_laplacian.hpp);
                   ///< no growing modes by construction. The default.
};

/// \returns "paper", "damped" or "positive"; scheme_from_string is the inverse (throws on other names).
std::string to_string(Scheme s);
Scheme scheme_from_string(const std::string& name);

/// Options fixed when a solver is built.
struct SolverOptions {
    std::string kernel = "cubic_spline";                 ///< see make_kernel
    TypeIINeighbours type_ii = TypeIINeighbours::known;  ///< the paper's choice by default
    int threads = 0;                                     ///< 0: OMP_NUM_THREADS, else 2
    Scheme scheme = Scheme::positive;                    ///< see Scheme
    /// beta of the damped scheme: dT/dt -= beta h^2 (V rho c)^-1 S (V lambda_mean)^-1 S T, S the
    /// pairwise Laplacian (operators.hpp); dimensionless, >= 0.
    double damping = 0.005;
    /// Positive scheme: each particle's stencil on the smallest feasible support within 2h
    /// (compact, the default: faster and more accurate at equal dx, but its provable step is
    /// smaller, about dx^2/6 on a lattice) or on the full 2h (fixed); see
    /// PositiveLaplacianOptions::compact and docs/performance.md ("Compact supports").
    Support support = Support::compact;
    /// Positive scheme: how the explicit step reads A (step_kernel.hpp): in double (float64, the
    /// default) or its values as float, accumulated in double (float32). The matrix the API hands
    /// out (semi_discrete()) stays double; implicit integrators use it. float32 with another
    /// scheme is refused.
    Storage storage = Storage::float64;
    /// The order the solver works in. "given": the cloud's. "morton": along a Morton curve over
    /// cells of side 2h (partition/particle_order.hpp), computed once on construction; every input
    /// is mapped in and every output mapped back, so that the API shows the cloud's order only
    /// (see Solver, "The particle order").
    ParticleOrdering order = ParticleOrdering::given;
};

/// The smoothing length, in units of dx, that the constructors (box, from_shape, sphere, cylinder,
/// from_surface), the Python bindings, paper_solver, the case file and `sphheat paper` take when
/// none is given: 1.0 for the positive scheme on compact supports, 1.5 otherwise (the fixed
/// support and the paper and damped schemes: the paper's value). Compact supports grow each
/// stencil up to 2h only where the moment problem needs it, so h merely caps that growth: for
/// uniform conductivity the lattice's stencils at h = dx are those of h = 1.5 dx (a varying one
/// enters through div lambda, a kernel sum at h), at most 1.8 % of a jittered or curved cloud's
/// are capped at 2 dx (errors equal to the digits measured or moved in the last one), and the
/// neighbour search over 2 dx costs far less. Other outputs take h too (flux() at Dirichlet
/// particles, probes, the face-slope fit): docs/performance.md, "The default h: dx under
/// compact supports".
/// The one place this default is stated.
double default_h_over_dx(Scheme scheme, Support support);
/// \returns h_over_dx if given, else default_h_over_dx(options.scheme, options.support).
/// \throws std::invalid_argument for a given h_over_dx that is not finite and positive.
double resolve_h_over_dx(std::optional<double> h_over_dx, const SolverOptions& options);

/// Transient heat conduction rho c dT/dt = div(Lambda grad T) + Q on a particle cloud with the
/// symmetric particle method and the paper's boundary treatment.
///
/// Geometry-only work (neighbours; the plain gradient for the paper and damped schemes) is done on
/// construction; the stepped operator is rebuilt lazily after a change of material or boundary
/// conditions. The positive scheme builds only what it steps with: the paper's gradients (plain,
/// boundary, type II interpolation) are built when first asked for (plain_gradient(),
/// boundary_gradient()), not at set-up, and its flux() is evaluated from its own stencils. Patches with
/// no condition set are insulated (flux 0). Units are those of the inputs (SI: m, s, K, W).
/// Results do not depend on the thread count.
///
/// The particle order: with SolverOptions::order = "morton" the solver steps on a permuted copy of
/// the cloud, for locality. Every per-particle input (temperatures, material, sources, boundary
/// data, class overrides, particle ids) is taken, and every output (temperatures, flux, kappa,
/// classes, particles(), neighbours(), the operators, stencils and semi_discrete()) is returned, in
/// the cloud's order; messages name particles by their index in the cloud. The matrices are
/// permuted back on request (P A P^T, an O(nnz) copy); semi_discrete() is then such a copy without
/// the forcing (its data taken at time()). Explicit results equal the "given" solver's to round-off
/// (the stencils bit for bit for a uniform conductivity: each sums over its neighbours in an order
/// fixed by the geometry; a varying one enters through div Lambda, summed in index order, to
/// round-off); implicit and steady solves agree to the linear solver's tolerance (ILUT and the
/// iteration counts depend on the order).
class Solver {
public:
    /// \param particles the cloud (see ParticleSet).
    /// \param h smoothing length (> 0); the kernel support is 2h.
    /// \throws std::invalid_argument for h <= 0, coincident particles (naming both), a particle
    /// whose stencil is degenerate (naming it, its position and neighbour count), or a boundary
    /// normal that points into the solid (check_outward_normals, discretisation/normal_orientation.hpp;
    /// skipped for clouds whose generator oriented them, ParticleSet::normals_oriented()), naming
    /// the particle, its position and the patch.
    Solver(ParticleSet particles, double h, SolverOptions options = {});

    /// \returns a solver on make_box(lower, upper, dx, volumes) with h = h_over_dx * dx. In every
    /// constructor below an empty h_over_dx means default_h_over_dx(options.scheme,
    /// options.support); a given value is always honoured.
    static Solver box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double dx,
                      std::optional<double> h_over_dx = std::nullopt, SolverOptions options = {},
                      BoxVolumes volumes = BoxVolumes::uniform);

    /// \returns a solver on make_cloud(shape, dx) with h = h_over_dx * dx.
    static Solver from_shape(const Shape& shape, double dx, std::optional<double> h_over_dx = std::nullopt, SolverOptions options = {},
                             const CloudOptions& cloud = {});
    /// \returns a solver on the sphere of `radius` about `centre` (make_sphere; patch "surface").
    static Solver sphere(const Eigen::Vector3d& centre, double radius, double dx,
                         std::optional<double> h_over_dx = std::nullopt, SolverOptions options = {});
    /// \returns a solver on the cylinder make_cylinder(centre, radius, length, axis) (patches
    /// "side", "bottom", "top").
    static Solver cylinder(const Eigen::Vector3d& centre, double radius, double length, double dx,
                           const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ(),
                           std::optional<double> h_over_dx = std::nullopt,
                           SolverOptions options = {});

    // --- classification -------------------------------------------------------------------------
    /// Forces the class of the given boundary particles to `cls` (type_i or type_ii) where their
    /// conditions are flux or convection; a temperature patch still makes a particle Dirichlet.
    /// A forced type I particle on several patches is governed by its lowest-id patch. Affects
    /// the paper and damped schemes (the positive scheme gives every membership its own ghost).
    /// \throws std::invalid_argument for another class, an index out of range or an interior
    /// particle (naming it).
    void override_class(const std::vector<int>& particles, ParticleClass cls);
    /// Removes every override: classes follow the patch counts again.
    void clear_class_overrides();
    /// \returns a solver on the cloud of the closed surface in `path` (.stl or .obj; see
    /// read_surface_cloud) at spacing dx, with h = h_over_dx * dx. Patches are the file's groups
    /// split at sharp edges; `report`, when given, receives the cloud's summary and warnings.
    /// \throws std::invalid_argument for a bad file, surface or spacing (see make_surface_cloud).
    static Solver from_surface(const std::string& path, double dx, std::optional<double> h_over_dx = std::nullopt, SolverOptions options = {},
                               const SurfaceCloudOptions& surface = {}, CloudReport* report = nullptr);
    /// \returns the report of the surface reading this solver was made from (from_surface), with
    /// its surface-only fields (triangles, shells, dropped triangles, overlap volume, warnings);
    /// null for a solver made otherwise.
    const CloudReport* surface_report() const { return surface_report_.get(); }

    // --- material and sources -------------------------------------------------------------------
    /// Sets rho, c (N each) and the N x 3 conductivity (see material.hpp for the broadcasting).
    void set_material(Material material);
    /// \returns the material.
    const Material& material() const;
    /// Sets the volumetric heat source Q (N values, W/m^3, > 0 heats).
    void set_source(Eigen::VectorXd q);
    /// Sets Q from a datum: a constant, N values (per particle) or a table Q(t), uniform in space,
    /// evaluated at each stage time (held constant outside the table).
    /// \throws std::invalid_argument for a wrong length or a non-finite entry, naming it.
    void set_source(const Datum& q);
    /// \returns Q (N values; for a table, its value at the time() of the set_source call).
    const Eigen::VectorXd& source() const;

    // --- boundary conditions --------------------------------------------------------------------
    /// Sets the condition of the named patches ("all" selects every patch).
    /// \throws std::invalid_argument naming an unknown patch or a bad value.
    void set_boundary(const std::vector<std::string>& patches, const BoundaryCondition& bc);
    /// Each datum of `bc` (Datum) is a constant, a table in time, or one value per particle: either
    /// one per particle of the patch, in the order of patch_particles(name) (with a single patch
    /// named), or one per particle of the cloud (N values, indexed by particle).
    /// 1st kind: T = value on the patches.
    void set_temperature(const std::vector<std::string>& patches, const Datum& value);
    /// 2nd kind: lambda dT/dn = q on the patches (n outward, q > 0 heats the body).
    void set_flux(const std::vector<std::string>& patches, const Datum& q);
    /// 3rd kind: lambda dT/dn = alpha (ambient - T) on the patches.
    void set_convection(const std::vector<std::string>& patches, const Datum& alpha, const Datum& ambient);
    /// \returns the particles on patch `name`, ascending: the order of per-patch data.
    /// \throws std::invalid_argument for an unknown patch.
    std::vector<int> patch_particles(const std::string& name) const;
    /// Adds radiation to the patches' conditions: lambda dT/dn gains emissivity sigma (ambient^4 - T^4)
    /// (T and ambient in kelvin, sigma = stefan_boltzmann). A flux or convection condition set
    /// before is kept (the two act together); an unset patch becomes radiating and otherwise
    /// insulated. set_flux, set_convection and set_temperature replace the whole condition
    /// (radiation included). Positive scheme only. Temperatures are then linearised about each
    /// stage (explicit integrators: exact) or iterated (theta, solve_steady); see time/boundary_forcing.hpp.
    /// \throws std::invalid_argument naming the patch for emissivity outside (0, 1], ambient <= 0,
    /// a patch with a temperature condition, or a scheme other than "positive".
    void set_radiation(const std::vector<std::string>& patches, double emissivity, double ambient);
    /// \returns the condition of each patch (P entries).
    const std::vector<BoundaryCondition>& boundary_conditions() const { return bcs_; }

    // --- state ----------------------------------------------------------------------------------
    /// \returns the N temperatures.
    /// (With order "morton" a copy kept until the temperatures change: call it from one thread.)
    const Eigen::VectorXd& temperature() const;
    /// Sets the N temperatures (finite). Dirichlet particles take their imposed values at the
    /// next step.
    void set_temperature_field(Eigen::VectorXd t);
    /// \returns the simulated time.
    double time() const { return time_; }
    /// Sets the simulated time (finite).
    void set_time(double t);

    // --- stepping -------------------------------------------------------------------------------
    /// Steps of length dt from time() to t_end with the integrator `integrator` (time/integrator.hpp;
    /// default forward Euler), the last one shortened to land on t_end exactly. For "euler" and
    /// "rk2", dt is checked against the explicit stability limit (stable_dt()); "rkl2" and "theta"
    /// take any dt. The integrator (and a theta factorisation) is kept between calls while its
    /// options, the operator and dt stay the same.
    /// Without a dt: advance_auto.
    /// \throws std::invalid_argument for dt <= 0, an explicit dt > stable_dt() (naming the limit and
    /// the integrators that can take dt), bad integrator options, or t_end < time();
    /// std::runtime_error if a temperature becomes non-finite (naming the particle and the step) or
    /// a linear solve does not converge.
    void advance(double t_end, double dt, const IntegratorOptions& integrator = {});
    /// As advance(t_end, dt, integrator), calling `after_step(steps_taken(), time())` after every
    /// step; a false return stops the run there (the state is that of the completed step).
    /// \returns true when t_end was reached.
    bool advance(double t_end, double dt, const IntegratorOptions& integrator,
                 const std::function<bool(long, double)>& after_step);
    /// As above with forward Euler.
    bool advance(double t_end, double dt, const std::function<bool(long, double)>& after_step);
    /// As advance(t_end, dt, integrator, after_step), continuing a sequence of steps of dt that
    /// began at time `origin`, of which `done` are taken (time() = origin + done dt, as that
    /// sequence computed it): step k ends at origin + k dt (t_end for the last), and the integrator
    /// is prepared for the sequence's first step. A run resumed this way takes the very steps,
    /// bit for bit, of the uninterrupted advance(t_end, dt, ...) from `origin`; done = 0 and
    /// origin = time() is that advance.
    /// \throws as advance, and std::invalid_argument for done < 0.
    bool advance_from(double origin, long done, double t_end, double dt, const IntegratorOptions& integrator,
                      const std::function<bool(long, double)>& after_step);
    /// Steps from time() to t_end of lengths chosen by step doubling (adaptive.hpp) to keep the
    /// local error within atol + rtol |T|; for "euler" and "rk2" no step exceeds stable_dt(); for
    /// "theta" the steps are rungs of ladder_dt() (and the last one lands on t_end), so that the
    /// integrator's few cached factorisations serve the whole run.
    /// `after_step(steps_taken(), time())` as in advance. steps_taken() counts accepted steps; the
    /// integrator's own counters include the two half steps of every trial.
    /// \throws as advance, and std::runtime_error when the step would fall below 1e-12 of the span.
    AdaptiveReport advance_adaptive(double t_end, const IntegratorOptions& integrator = {}, const AdaptiveOptions& options = {},
                                    const std::function<bool(long, double)>& after_step = nullptr);
    /// Steps from time() to t_end without a given dt. "euler" and "rk2" take the provable step,
    /// explicit_dt() (gershgorin_dt() under the positive scheme, stable_dt() under the paper and
    /// damped schemes), the last one shortened to land on t_end; where tables in time or radiation
    /// change A during the run (limits_vary()), the step is re-evaluated before every step whose A
    /// changed. "rkl2" and "theta" take adaptive steps at the default AdaptiveOptions
    /// (advance_adaptive). `origin` and `done` resume a sequence of constant steps as in
    /// advance_from (ignored where the limits vary: that sequence depends only on time() and the
    /// temperatures). `after_step` as in advance.
    /// \returns true when t_end was reached.
    /// \throws as advance_from.
    bool advance_auto(double origin, long done, double t_end, const IntegratorOptions& integrator,
                      const std::function<bool(long, double)>& after_step = nullptr);
    /// \returns the step advance_auto takes at the current state with an explicit integrator (s):
    /// gershgorin_dt() under the positive scheme, stable_dt() otherwise, A taken at time() (and
    /// for radiation about its stiffest linearisation).
    double explicit_dt();
    /// \returns true when the problem has data that vary in time or radiation, so that A, and with
    /// it explicit_dt(), can change during a run.
    bool limits_vary();
    /// \returns the controller's report of the adaptive advance in progress (updated before each
    /// after_step call, so its next_dt is the step the run would try next) or of the last one.
    const AdaptiveReport& adaptive_report() const { return adaptive_; }
    /// One forward Euler step of length dt (same checks as advance).
    void step(double dt);
    /// Sets the temperatures to the steady state A T = -b (time() unchanged), with data that vary
    /// in time taken at time(), starting an iterative solve from the current temperatures. See steady_state.hpp for the all-flux cases.
    /// \throws std::invalid_argument when no steady state exists or its level is undetermined
    /// (messages say why and what to change); std::runtime_error when the solve does not converge.
    SteadyReport solve_steady(const SteadyOptions& options = {});
    /// \returns the counters of the integrator of the last advance (zeros before any).
    IntegratorStats integrator_stats() const;
    /// \returns the largest stable forward Euler step, 2 / rho(A), with rho(A) estimated by power
    /// iteration and the limit taken 5 % inside (the estimate approaches rho from below); cached
    /// until the operators change. Infinite when A = 0. For the positive scheme the power
    /// iteration runs only when this is called, or when a step above gershgorin_dt() is asked for,
    /// and the result is never below gershgorin_dt().
    double stable_dt();
    /// \returns the positive scheme's provable limit 1 / max_i |A_ii| over free particles: any
    /// step dt <= it keeps the maximum principle (I + dt A >= 0 entry-wise with row sums <= 1, see
    /// time/stability.hpp); free to compute (found when the operator is assembled). It is at most
    /// stable_dt() (measured 0.55-0.65 of it on the lattice cube with the fixed support, up to
    /// 0.99 with compact supports). Infinite when A = 0.
    /// \throws std::invalid_argument for the paper and damped schemes, whose operators are not
    /// Metzler matrices.
    double gershgorin_dt();
    /// \returns the number of steps taken so far.
    long steps_taken() const { return steps_; }
    /// Sets the step counter (>= 0), as a restart from a saved state needs.
    /// \throws std::invalid_argument for a negative count.
    void set_steps_taken(long steps);

    // --- inspection -----------------------------------------------------------------------------
    /// \returns the particles.
    const ParticleSet& particles() const { return user_particles_ ? *user_particles_ : particles_; }
    /// \returns N.
    int n_particles() const { return particles_.size(); }
    /// \returns the smoothing length h.
    double h() const { return h_; }
    /// \returns the options.
    const SolverOptions& options() const { return options_; }
    /// \returns the neighbour lists (support 2h).
    const NeighbourList& neighbours() const;
    /// \returns the classes under the current boundary conditions (N entries).
    const Classification& classification();
    /// \returns the plain gradient operator (eqs. 3-4), also used as the divergence. Built on first
    /// use for the positive scheme (not thread-safe then: call it from one thread).
    const VectorOperator& plain_gradient() const;
    /// \returns the boundary gradient under the current conditions: grad T = g T + k kappa.
    const BoundaryGradient& boundary_gradient();
    /// \returns the type II interpolation weights (eqs. 14-16) under the current conditions (N x N).
    SparseRowMatrix type_ii_interpolation();
    /// \returns kappa (N values) at the current temperatures: q/|Lambda n| (flux) or
    /// alpha (Ta - T)/|Lambda n| (convection), plus eps sigma (Ta^4 - T^4)/|Lambda n| where the
    /// patch radiates, at type I particles, 0 elsewhere.
    Eigen::VectorXd kappa();
    /// \returns the unit constraint direction Lambda n / |Lambda n| of each particle (N x 3; zero
    /// rows except at type I particles; equal to n for an isotropic material).
    const Points& constraint_normal();
    /// \returns the stencils of the positive scheme (empty weights for the other schemes).
    const PositiveLaplacian& positive_stencils();
    /// \returns the semi-discrete problem (operators with the boundary data folded in; data that
    /// vary in time are taken at time(), radiation linearised about the current temperatures).
    const SemiDiscrete& semi_discrete();
    /// Builds the classification and the stepped operators now (they are otherwise built on the
    /// first step or request), without handing anything out: no copy is made in any order.
    void set_up() { prepare(); }
    /// \returns the rows `rows` (distinct particle ids, any order) of the positive scheme's stencil
    /// weights, operator A and boundary vector b under the current conditions, assembled from those
    /// particles and their halo only (discretisation/positive_rows.hpp): the same rows, bit for bit,
    /// as semi_discrete().direct and direct_b. For tests of the assembly a distributed run would use;
    /// the per-particle boundary data come from prepare(), which also builds the solver's own A.
    /// \throws std::invalid_argument for the paper and damped schemes, or bad rows (naming them).
    PositiveRows operator_rows(const std::vector<int>& rows);
    /// \returns lambda grad T at the current temperatures (N x 3). Paper and damped schemes: from
    /// the paper's boundary gradient (eqs. 3-4 and 10-16). Positive scheme: the constrained
    /// least-squares fit over each particle's own stencil (discretisation/stencil_gradient.hpp):
    /// its T-independent factors are made on the first call after the stencils and kept, so a
    /// later call is one pass over the stencils (about 157 B a particle kept). Both are exact for
    /// linear fields and meet n' . grad T = kappa to round-off at type I particles (the positive fit at edges and corners
    /// too, for each face).
    Points flux();
    /// \returns the total heat sum_i V_i rho_i c_i T_i.
    double heat_content() const;
    /// \returns the scheme's conserved volumes y (N values, m^3, cloud order): the left null vector
    /// of the insulated conduction matrix (positive scheme, every particle with its stencil, the
    /// Dirichlet ones too), scaled so that sum y = sum V. d/dt sum y rho c T is exactly the heat
    /// that the boundary terms and sources bring in. Solved once (sparse LU) and kept until the
    /// cloud or material change.
    /// \throws std::invalid_argument for the paper and damped schemes, or a cloud that is not one
    /// connected body.
    const Eigen::VectorXd& conserved_volumes();
    /// \returns the area a_k = y_i beta_k / |Lambda_i n_k| of every boundary membership k (M values,
    /// m^2, in the order of ParticleSet::member_patch, cloud numbering): the area through which a
    /// flux q_k enters the scheme's balance (a flux patch brings in exactly sum_k q_k a_k).
    /// \throws as conserved_volumes.
    const Eigen::VectorXd& boundary_areas();
    /// Heat into the body through patches (positive scheme), from the scheme's own boundary terms.
    struct HeatRate {
        std::vector<std::string> patches;  ///< the patches, groups expanded ("fins" -> fins_1, fins_2, ...)
        Eigen::VectorXd rate;              ///< W into the body through each patch
        double total = 0.0;                ///< their sum, W
    };
    /// \returns the heat rate into the body through each of `patches` ("all", names, or group names
    /// NAME for NAME_1, NAME_2, ...) at the current temperatures and time: sum over the patch's
    /// memberships k of y_i beta_k kappa_k |Lambda n_k| / |Lambda n_k| (= q_k a_k for a flux) plus
    /// the edge and corner closures of its faces, weighted by the conserved volumes y; a patch with
    /// prescribed temperatures through the reaction of its particles' rows (what the full stencil
    /// of each fixed particle would need, its temperature held: the heat it passes on). Over all
    /// patches the rates add up to d/dt sum y rho c T - sum y Q exactly (to round-off).
    /// \throws std::invalid_argument for an unknown patch, the paper and damped schemes.
    HeatRate boundary_heat_rate(const std::vector<std::string>& patches);

private:
    void invalidate();
    void prepare();
    void check_dt(double dt, const Integrator& integrator);
    Integrator& integrator_for(const IntegratorOptions& options);
    void impose_dirichlet();
    void prepare_positive();
    // Data that vary in time: the forcing of problem_ (none when nothing varies) and its use.
    void build_forcing();
    void refresh_data();
    Datum resolve(const Datum& d, int patch, const std::string& what) const;
    /// The condition of membership k of particle i as n' . grad T = kappa = c0 + c1 T
    /// (n' = Lambda n / |Lambda n|; c0 = c1 = 0 for a temperature patch).
    struct FaceCondition {
        Eigen::Vector3d normal;
        double c0, c1;
    };
    /// Linearises a radiation problem about Forcing::stiffest(temperature_) for the limits
    /// gershgorin_dt_ and stable_dt_ (recomputed when that point moved).
    void linearise_for_limits();
    /// Brings A to time() (tables) or to the stiffest linearisation (radiation) and drops the
    /// cached limits when A changed since they were taken.
    void refresh_limits();
    unsigned long limits_version_ = ~0ul;  // SemiDiscrete::operator_version the limits were taken at
    FaceCondition face_condition(int i, int k) const;
    std::vector<int> select(const std::vector<std::string>& patches) const;
    void build_boundary_gradient();
    void temperature_changed() { ++temperature_version_; }
    VectorOperator to_user(const VectorOperator& op) const;
    const VectorOperator& internal_plain_gradient() const;  // plain_gradient() in the internal order

    ParticleSet particles_;  // in the internal order (order_)
    ParticleOrder order_;    // internal particle k is the cloud's particle order_.user(k)
    std::shared_ptr<const ParticleSet> user_particles_;  // the cloud as given (null: order_ is the identity)
    std::shared_ptr<const CloudReport> surface_report_;  // from_surface's report (null otherwise)
    // Outputs in the cloud's order (order "morton" only), made when asked for.
    struct UserViews {
        Material material;
        Eigen::VectorXd temperature, source;
        unsigned long temperature_at = 0;  // temperature_version_ of `temperature` (0: none)
        Classification classes;
        Points constraint_normal;
        NeighbourList neighbours;
        VectorOperator plain;
        BoundaryGradient gradient;
        PositiveLaplacian positive;
        SemiDiscrete problem;
    };
    mutable UserViews view_;
    unsigned long temperature_version_ = 1;
    std::vector<std::int8_t> class_override_;  // N entries: -1 none, else a ParticleClass
    double h_;
    SolverOptions options_;
    std::shared_ptr<const Kernel> kernel_;
    NeighbourList neighbours_;
    mutable VectorOperator plain_;  // built on first use for the positive scheme
    mutable bool plain_ready_ = false;
    Material material_;
    Eigen::VectorXd source_;
    std::vector<BoundaryCondition> bcs_;  // per-particle data in patch order (resolve)
    Datum source_data_;                   // source_ as given (a table varies in time)
    std::vector<int> member_index_;       // M: position of each membership's particle in its patch
    Eigen::VectorXd temperature_;
    double time_ = 0.0;
    long steps_ = 0;

    // Derived from the above; rebuilt by prepare() when `ready_` is false.
    bool ready_ = false;
    Classification classes_;
    Points constraint_normal_;
    Eigen::VectorXd kappa_c0_, kappa_c1_;  // kappa = c0 + c1 T at type I particles, 0 elsewhere
    BoundaryGradient gradient_;
    bool gradient_ready_ = false;  // the positive scheme builds gradient_ only for flux output
    PositiveLaplacian positive_;
    Points ghost_normal_;                   // M x 3: positive scheme ghosts (zero rows: none)
    Eigen::VectorXd ghost_c0_, ghost_c1_;   // M values: kappa = c0 + c1 T of each ghost
    // Conserved volumes and areas (internal order; empty until asked for): the stencils of every
    // particle (fixed ones too) for the reaction of prescribed-temperature patches.
    void build_areas();
    void steady_balance(SteadyReport& r);  // the report's net heat input and discrete balance
    Eigen::VectorXd conserved_volumes_, areas_, user_volumes_, user_areas_;
    PositiveLaplacian full_;
    Points full_ghost_normal_;
    // The flux fit's factors (positive scheme), made on the first flux() after the stencils.
    std::shared_ptr<const StencilGradientFit> flux_fit_;
    Eigen::VectorXd limits_at_;  // radiation: the linearisation point of the two limits (empty: none yet)
    SemiDiscrete problem_;
    double stable_dt_ = -1.0;  // < 0: not estimated yet
    double gershgorin_dt_ = -1.0;  // positive scheme: found on assembly
    AdaptiveReport adaptive_;  // of the adaptive advance in progress or the last one
    std::unique_ptr<Integrator> integrator_;  // of the last advance; reset when the operators change
};

}  // namespace sphheat
