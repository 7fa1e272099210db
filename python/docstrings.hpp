#pragma once
/// \file docstrings.hpp
/// The Python docstrings of the module sphheat_core._core (numpydoc style, read by help() and by
/// the manual's API reference, docs/api.md). Kept apart from bindings.cpp so that the binding
/// stays a short list of definitions. Units are SI throughout.

namespace sphheat::doc {

constexpr const char* module = R"doc(sphheat: meshless symmetric particle method for transient heat conduction (C++ core).

Solves ``rho c dT/dt = div(Lambda grad T) + Q`` on a particle cloud with temperature, flux and
convection boundary conditions. Units are SI (m, s, K, kg/m^3, J/(kg K), W/(m K), W/m^2, W/m^3).
)doc";

constexpr const char* particle_class = R"doc(How a particle's gradient is formed.

``interior`` (0) has no boundary membership; ``dirichlet`` (1) lies on a temperature patch and is
held at its value; ``type_i`` (2) lies on one smooth face (or on several faces that are nearly
parallel), where the face condition enters its gradient fit exactly; ``type_ii`` (3) lies on an
edge or corner, where its gradient is interpolated from its neighbours. ``Solver.particle_class``
returns these codes as uint8.
)doc";

constexpr const char* default_thread_count = R"doc(Number of OpenMP threads a solver uses when given ``threads=0``.

Returns
-------
int
    ``OMP_NUM_THREADS`` when it is set, else 2.
)doc";

constexpr const char* have_openmp = R"doc(Whether the core was built with OpenMP.

Returns
-------
bool
    False when the compiler had no OpenMP: every loop then runs on one thread.
)doc";

constexpr const char* kernel_value = R"doc(Value of a smoothing kernel.

Parameters
----------
name : str
    The kernel; ``"cubic_spline"`` (the only one), with support ``2h``.
d : float
    Distance between two particles, m (>= 0).
h : float
    Smoothing length, m (> 0).

Returns
-------
float
    ``W(d, h)``, 1/m^3 (normalised so that it integrates to 1 over space).

Raises
------
ValueError
    For an unknown kernel name.
)doc";

constexpr const char* kernel_derivative = R"doc(Radial derivative of a smoothing kernel.

Parameters
----------
name : str
    The kernel; ``"cubic_spline"``.
d : float
    Distance, m (>= 0).
h : float
    Smoothing length, m (> 0).

Returns
-------
float
    ``dW/dd`` at ``d``, 1/m^4 (<= 0 for the cubic spline).

Raises
------
ValueError
    For an unknown kernel name.
)doc";

constexpr const char* find_neighbours = R"doc(Cell-list neighbour search: every pair of particles closer than ``radius``.

Parameters
----------
positions : numpy.ndarray, shape (N, 3)
    Particle positions, m.
radius : float
    Search radius, m (pairs at exactly ``radius`` are not neighbours).
threads : int, optional
    OpenMP threads; 0 (default) takes ``OMP_NUM_THREADS`` or 2. The result does not depend on it.

Returns
-------
offsets : numpy.ndarray of int, shape (N + 1,)
    The neighbours of particle ``i`` are ``indices[offsets[i]:offsets[i + 1]]``.
indices : numpy.ndarray of int
    Neighbour indices, sorted within each particle, the particle itself excluded.

Examples
--------
>>> import numpy as np, sphheat_core as sh
>>> off, idx = sh.find_neighbours(np.array([[0., 0, 0], [0.5, 0, 0], [2, 0, 0]]), 1.0)
>>> off.tolist(), idx.tolist()
([0, 1, 2, 2], [1, 0])
)doc";

constexpr const char* morton_order = R"doc(The particles in the order of a Morton (Z-order) curve over cubic cells.

Reordering a cloud by it before building a :class:`Solver` keeps each particle's neighbours close
in memory: on shuffled jittered cubes of 132,651 and 531,441 particles the step ran 1.5-3.0 times
faster after reordering, and set-up took 1.6-2.9 times less CPU time (docs/performance.md,
"Locality"). ``Solver(..., order="morton")`` applies it inside the solver instead, with inputs
and outputs in the cloud's order.

Parameters
----------
positions : numpy.ndarray, shape (N, 3)
    Particle positions, m.
cell : float
    Side of the cells, m; ``2 h`` (the neighbour search's cells) is a good choice.

Returns
-------
list of int
    The permutation ``p``: particle ``k`` of the reordered cloud is particle ``p[k]``
    (``positions[p]``); particles of one cell keep increasing index.

Raises
------
ValueError
    When ``cell`` is not finite and positive, or the cloud spans more than 2^21 cells on an axis.

Examples
--------
>>> import numpy as np, sphheat_core as sh
>>> sh.morton_order(np.array([[1.0, 1, 0], [0, 0, 0], [1, 0, 0], [0, 1, 0]]), 1.0)
[1, 2, 3, 0]
)doc";

constexpr const char* find_neighbours_brute_force = R"doc(All-pairs neighbour search, O(N^2): the reference for ``find_neighbours``.

Parameters
----------
positions : numpy.ndarray, shape (N, 3)
    Particle positions, m.
radius : float
    Search radius, m.

Returns
-------
offsets, indices : numpy.ndarray of int
    As ``find_neighbours``.
)doc";

constexpr const char* error_measures = R"doc(The paper's relative error measures (eq. 17).

Parameters
----------
computed : numpy.ndarray, shape (N,)
    Computed temperatures.
exact : numpy.ndarray, shape (N,)
    Reference temperatures at the same particles.

Returns
-------
re1 : float
    ``sqrt(sum (T - T_exact)^2) / sqrt(sum T_exact^2)``, a fraction (multiply by 100 for %).
re2 : float
    ``max |T - T_exact| / |T_exact|`` over the particles, a fraction.
re2_at : int
    Index of the particle where ``re2`` is reached.

Raises
------
ValueError
    When the two arrays differ in length, or an exact value is 0 (``Re2`` is then undefined).
)doc";

constexpr const char* exact_module = R"doc(Exact solutions of the paper's cube ``[-1, 1]^3`` with ``rho = c = lambda = 1`` and ``T(0) = 1``.

Each series is summed until its terms fall below 1e-17; at ``t = 0`` the solutions return 1.
)doc";

constexpr const char* convection_roots = R"doc(The first positive roots of ``mu tan mu = biot``.

Parameters
----------
biot : float
    Biot number ``alpha L / lambda`` (> 0).
count : int
    How many roots.

Returns
-------
list of float, length count
    ``mu_n`` in ``(n pi, n pi + pi/2)``, to machine precision.
)doc";

constexpr const char* convection_slab = R"doc(The slab ``|x| <= 1`` cooling from 1 into an ambient 0 through both faces.

``theta(x, t) = sum_n C_n exp(-mu_n^2 t) cos(mu_n x)`` with ``C_n = 4 sin mu_n / (2 mu_n + sin 2 mu_n)``.

Parameters
----------
x : float or numpy.ndarray
    Position, m (|x| <= 1).
t : float or numpy.ndarray
    Time, s (>= 0). ``x`` and ``t`` broadcast together.
biot : float, optional
    Biot number (default 1, the paper's case R).

Returns
-------
float or numpy.ndarray
    ``theta``, dimensionless, of the broadcast shape.
)doc";

constexpr const char* flux_slab = R"doc(The slab ``|x| <= 1`` heated from 0 by a unit flux into both faces.

``u(x, t) = t + (3 x^2 - 1)/6 - (2/pi^2) sum_n (-1)^n/n^2 exp(-n^2 pi^2 t) cos(n pi x)``.

Parameters
----------
x, t : float or numpy.ndarray
    Position (m) and time (s, >= 0); they broadcast together.

Returns
-------
float or numpy.ndarray
    ``u``, K, of the broadcast shape.
)doc";

constexpr const char* case_r = R"doc(Exact temperature of the paper's case R: convection ``alpha = 1``, ``Ta = 0`` on every face.

``T = theta(x) theta(y) theta(z)`` (see ``convection_slab``).

Parameters
----------
positions : numpy.ndarray, shape (N, 3)
    Points in ``[-1, 1]^3``, m.
t : float
    Time, s (>= 0).
biot : float, optional
    Biot number ``alpha / lambda`` (default 1).

Returns
-------
numpy.ndarray, shape (N,)
    Temperatures, K.
)doc";

constexpr const char* case_n = R"doc(Exact temperature of the paper's case N: a unit flux into every face.

``T = 1 + u(x) + u(y) + u(z)`` (see ``flux_slab``).

Parameters
----------
positions : numpy.ndarray, shape (N, 3)
    Points in ``[-1, 1]^3``, m.
t : float
    Time, s (>= 0).

Returns
-------
numpy.ndarray, shape (N,)
    Temperatures, K.
)doc";

constexpr const char* solver = R"doc(Transient heat conduction ``rho c dT/dt = div(Lambda grad T) + Q`` on a particle cloud.

The general constructor takes the cloud itself; ``Solver.box`` builds a box lattice. Neighbours
and the plain gradient are built at construction; the boundary operators are built lazily at
the first call that needs them and rebuilt after a change of material or boundary conditions.
A patch with no condition is insulated. Results do not depend on the thread count.

Parameters
----------
positions : numpy.ndarray, shape (N, 3)
    Particle positions, m.
volumes : numpy.ndarray, shape (N,)
    Particle volumes, m^3 (> 0).
h : float
    Smoothing length, m (> 0); neighbours are the particles closer than ``2h``.
boundary_particle : list of int, length M
    Particle of each boundary membership (a particle on an edge has two memberships, a corner
    three).
boundary_patch : list of int, length M
    Patch of each membership, an index into ``patch_names``.
boundary_normal : numpy.ndarray, shape (M, 3)
    Outward unit normal of each membership's patch at its particle.
patch_names : list of str
    Names of the patches (``"all"`` is reserved).
kernel : str, optional
    Smoothing kernel; ``"cubic_spline"`` (default, the only one).
type_ii : str, optional
    Neighbours of edge and corner (type II) particles in the paper's interpolation:
    ``"known"`` (default, the paper's: only neighbours whose gradient is known) or ``"all"``.
threads : int, optional
    OpenMP threads; 0 (default) takes ``OMP_NUM_THREADS`` or 2.
scheme : str, optional
    ``"positive"`` (default: non-negative, quadratic-exact stencils, no growing modes),
    ``"paper"`` (the paper's scheme, faithfully) or ``"damped"`` (the paper's plus a
    hyperviscosity).
damping : float, optional
    ``beta`` of the damped scheme (default 0.005, dimensionless, >= 0).
support : {"compact", "fixed"}, optional
    The positive scheme's stencil support: ``"compact"`` (the default: each particle's smallest
    feasible support, at most ``2h``; on a lattice the 7-point stencil) or ``"fixed"`` (every
    stencil over the kernel support ``2h``). Compact stencils are more accurate at equal ``dx``
    and cheaper a step, but their provable step ``gershgorin_dt()`` is smaller (about ``dx**2/6``
    on a lattice): take ``dt`` from it, or use ``integrator="rkl2"`` or ``"theta"``.
storage : {"float64", "float32"}, optional
    How the positive scheme's explicit step reads its matrix ``A``: in double (``"float64"``, the
    default) or with its values stored as float and accumulated in double (``"float32"``: less
    memory traffic a step, results within about 1e-7 relative of float64's; see the manual's
    performance page). The matrix handed out stays double. ``"float32"`` needs
    ``scheme="positive"``.
order : {"given", "morton"}, optional
    The order the solver works in: ``"given"`` (the cloud's, the default) or ``"morton"`` (along
    a Morton curve over cells of side ``2h``, for locality: 1.5-3 times faster steps on an
    unordered cloud, see docs/performance.md). Either way every input and output (temperatures,
    material, boundary data, flux, classes, positions, neighbours, operators, stencils) is in the
    cloud's order and messages use the cloud's particle numbers; explicit results agree to round-off,
    implicit and steady ones to the linear solver's tolerance.

Raises
------
ValueError
    For inconsistent shapes, a non-finite position, coincident particles (naming both), a zero
    normal, an unknown patch or option name, ``h <= 0``, or a particle with no neighbour or a
    degenerate stencil (naming it, its position and neighbour count).

Examples
--------
>>> import numpy as np, sphheat_core as sh
>>> s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
>>> p, k, n = s.boundary_membership          # the box's cloud, rebuilt by the general constructor
>>> t = sh.Solver(s.positions, s.volumes, s.h, p, k, n, s.patch_names)
>>> t.n_particles
125
)doc";

constexpr const char* solver_init = R"doc(A solver on a particle cloud; the parameters are listed under ``Solver``.)doc";

constexpr const char* box = R"doc(A solver on a box lattice.

The lattice ``[lower, upper]`` with spacing ``dx`` in every direction, and the six patches
``x-``, ``x+``, ``y-``, ``y+``, ``z-``, ``z+``; ``h = h_over_dx * dx``.

Parameters
----------
lower, upper : array_like, shape (3,)
    Opposite corners, m; every edge must be a whole multiple of ``dx``.
dx : float
    Lattice spacing, m (> 0).
h_over_dx : float, optional
    Smoothing length in units of ``dx``. The default (None) depends on the support: 1.0 for
    the positive scheme on ``support="compact"``, whose stencils grow up to ``2h`` only where
    they must, so that h merely caps them (for uniform conductivity the lattice's stencils at
    h = dx equal those of h = 1.5 dx; on jittered and curved clouds at most 1.8 % of them are
    capped at ``2 dx``, with errors equal to the digits measured or moved in the last one; the
    set-up takes 2-3 times less CPU; ``flux()`` and probes also depend on h); 1.5, the paper's,
    for ``support="fixed"`` and the paper and damped schemes. A given value is always used;
    a cloud too irregular for ``2 dx`` needs a larger one (the error says so).
kernel, type_ii, threads, scheme, damping, support, storage, order
    As for the general constructor ``Solver(...)``.
volumes : str, optional
    ``"uniform"`` (default, the paper's: ``dx^3`` each) or ``"trapezoid"`` (halved once per
    face the particle lies on, so that the volumes sum to the box volume).

Returns
-------
Solver
    Insulated on every face, ``rho = c = conductivity = 1``, ``T = 0``, ``Q = 0``, time 0.

Raises
------
ValueError
    When ``dx <= 0``, ``h_over_dx`` is given and not finite and positive, an edge is not a whole
    multiple of ``dx``, ``upper <= lower``, or an option name is unknown.

Examples
--------
>>> import sphheat_core as sh
>>> s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.2)
>>> s.n_particles, s.h
(1331, 0.2)
>>> sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.2, support="fixed").h
0.30000000000000004
)doc";

constexpr const char* set_material = R"doc(Sets the material.

Parameters
----------
rho : float or numpy.ndarray, shape (N,)
    Density, kg/m^3 (> 0).
c : float or numpy.ndarray, shape (N,)
    Specific heat, J/(kg K) (> 0).
conductivity : float or numpy.ndarray, shape (3,), (N,) or (N, 3)
    Conductivity, W/(m K) (> 0): isotropic (scalar), per axis ``(kx, ky, kz)``, isotropic per
    particle, or per axis and per particle.

Raises
------
ValueError
    For a shape that fits none of these, or a value that is not finite and positive (naming the
    particle).
)doc";

constexpr const char* set_source = R"doc(Sets the volumetric heat source ``Q``.

Parameters
----------
q : float, numpy.ndarray of shape (N,), or a table
    ``Q``, W/m^3 (> 0 heats): a constant, one value per particle, or a piecewise-linear table in
    time ``[(t0, Q0), (t1, Q1), ...]`` (uniform in space, held constant outside the table,
    evaluated at each stage time).

Raises
------
ValueError
    For a wrong shape, a non-finite value (naming the particle or table entry) or table times that
    do not increase strictly.

Examples
--------
>>> import sphheat_core as sh
>>> s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
>>> s.set_source([(0.0, 0.0), (1.0, 2.0)])                  # Q rises from 0 to 2 W/m^3 over 1 s
)doc";

constexpr const char* set_temperature = R"doc(Imposes a temperature (1st kind) on patches: ``T = value``.

Where a temperature patch meets a flux or convection patch, the temperature wins. The particles
on it become Dirichlet particles, held at ``value``.

Parameters
----------
patches : str or list of str
    A patch name, a list of names, ``"all"``, or a group name ``NAME`` for the patches
    ``NAME_1``, ``NAME_2``, ... (as case files take them).
value : float, numpy.ndarray or table
    Temperature, K (see below).

Raises
------
ValueError
    For an unknown patch name (listing the patches), a wrong array length, a non-finite entry or
    table times that do not increase strictly (naming the patch and the entry).

Each datum (``value``, ``q``, ``alpha``, ``ambient``) is one of: a float; an array of one value per
particle of the patch, in the order of ``patch_particles(name)`` (only when one patch is named),
or one per particle of the cloud (shape (N,), indexed by particle); or a piecewise-linear table in
time, a list of pairs ``[(t0, v0), (t1, v1), ...]`` or an array of shape (k, 2), ``t`` strictly
increasing, held at ``v0`` before ``t0`` and at the last value after the last time. Integrators
evaluate tables at their stage times; ``solve_steady`` uses the data at ``time``.

Examples
--------
>>> s.set_temperature("z-", value=0.0)                      # doctest: +SKIP
>>> s.set_temperature(["x-", "x+"], value=300.0)            # doctest: +SKIP
)doc";

constexpr const char* patch_particles = R"doc(The particles on a patch, ascending: the order of per-patch data.

Parameters
----------
name : str
    A patch name.

Returns
-------
numpy.ndarray of int, shape (n,)
    Particle indices.

Raises
------
ValueError
    For an unknown patch name (listing the patches).

Examples
--------
>>> import sphheat_core as sh
>>> s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.5)
>>> s.patch_particles("x-").tolist()
[0, 3, 6, 9, 12, 15, 18, 21, 24]
)doc";

constexpr const char* one_patch = R"doc(The same, with ``patches`` one patch name (a str) or ``"all"``.)doc";

constexpr const char* set_flux = R"doc(Imposes a flux (2nd kind) on patches: ``lambda dT/dn = q``, ``n`` the outward normal.

Parameters
----------
patches : str or list of str
    A patch name, a list of names, ``"all"``, or a group name ``NAME`` for the patches
    ``NAME_1``, ``NAME_2``, ... (as case files take them).
q : float, numpy.ndarray or table
    Flux into the body, W/m^2: ``q > 0`` heats it, ``q = 0`` insulates (see below).

Raises
------
ValueError
    For an unknown patch name, a wrong array length, a non-finite entry or table times that do
    not increase strictly (naming the patch and the entry).

Each datum (``value``, ``q``, ``alpha``, ``ambient``) is one of: a float; an array of one value per
particle of the patch, in the order of ``patch_particles(name)`` (only when one patch is named),
or one per particle of the cloud (shape (N,), indexed by particle); or a piecewise-linear table in
time, a list of pairs ``[(t0, v0), (t1, v1), ...]`` or an array of shape (k, 2), ``t`` strictly
increasing, held at ``v0`` before ``t0`` and at the last value after the last time. Integrators
evaluate tables at their stage times; ``solve_steady`` uses the data at ``time``.

Examples
--------
>>> import numpy as np, sphheat_core as sh
>>> s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
>>> s.set_flux("x-", q=[(0.0, 0.0), (1.0, 5.0)])            # q rises from 0 to 5 W/m^2 over 1 s
>>> y = s.positions[s.patch_particles("x-"), 1]
>>> s.set_flux("x-", q=np.cos(np.pi * y))                   # q varies along the face
)doc";

constexpr const char* set_convection = R"doc(Imposes convection (3rd kind) on patches: ``lambda dT/dn = alpha (ambient - T)``.

Parameters
----------
patches : str or list of str
    A patch name, a list of names, ``"all"``, or a group name ``NAME`` for the patches
    ``NAME_1``, ``NAME_2``, ... (as case files take them).
alpha : float, numpy.ndarray or table
    Heat transfer coefficient, W/(m^2 K) (>= 0 in every entry).
ambient : float, numpy.ndarray or table
    Ambient temperature, K.

Raises
------
ValueError
    For an unknown patch name, ``alpha < 0``, a wrong array length, a non-finite entry or table
    times that do not increase strictly (naming the patch and the entry); for an ``alpha`` table
    with ``scheme="paper"`` or ``"damped"`` (their operators fold ``alpha`` in: use
    ``scheme="positive"``), at the next step.

Each datum (``value``, ``q``, ``alpha``, ``ambient``) is one of: a float; an array of one value per
particle of the patch, in the order of ``patch_particles(name)`` (only when one patch is named),
or one per particle of the cloud (shape (N,), indexed by particle); or a piecewise-linear table in
time, a list of pairs ``[(t0, v0), (t1, v1), ...]`` or an array of shape (k, 2), ``t`` strictly
increasing, held at ``v0`` before ``t0`` and at the last value after the last time. Integrators
evaluate tables at their stage times; ``solve_steady`` uses the data at ``time``.
)doc";

constexpr const char* set_radiation = R"doc(Adds radiation to patches: ``lambda dT/dn`` gains ``emissivity sigma (ambient^4 - T^4)``.

``sigma = 5.670374419e-8`` W/(m^2 K^4) (CODATA 2018; ``sphheat_core.STEFAN_BOLTZMANN``); temperatures are absolute, in K. The
patch keeps the flux or convection condition set before (call `set_convection`, then
`set_radiation`, for both on one patch); an unset patch radiates and is otherwise insulated.
`set_flux`, `set_convection` and `set_temperature` replace the whole condition, radiation
included. Explicit integrators evaluate the term exactly at every stage; 'theta' and
`solve_steady` iterate its linearisation about the latest iterate (``nonlinear_tol``).
Positive scheme only.

Parameters
----------
patches : str or list of str
    A patch name, a list of names, ``"all"``, or a group name ``NAME`` for the patches
    ``NAME_1``, ``NAME_2``, ... (as case files take them).
emissivity : float
    In (0, 1].
ambient : float
    Temperature of the surroundings, K, > 0.

Raises
------
ValueError
    Naming the patch: emissivity outside (0, 1], ambient <= 0 or non-finite, a patch with a
    temperature condition, or a scheme other than "positive". A negative temperature at a
    radiating particle during a run raises RuntimeError naming the particle, its position and
    the time.

Warns
-----
UserWarning
    When ambient is below 150 K: radiation needs kelvin, and a room given in °C (20) reads as
    20 K. A cold ambient (space) is legitimate: the warning can then be ignored.

Examples
--------
>>> import sphheat_core as sh
>>> s = sh.Solver.box(lower=(0, 0, 0), upper=(0.1, 0.1, 0.1), dx=0.025)
>>> s.set_material(rho=7800.0, c=500.0, conductivity=40.0)
>>> s.set_radiation("all", emissivity=0.8, ambient=300.0)
>>> s.temperature = 1000.0
>>> s.advance(t_end=10.0, dt=1.0, integrator="theta")
>>> print(f"{s.temperature.mean():.1f} K, {s.integrator_stats['max_nonlinear_iterations']} iterations at most")
990.1 K, 3 iterations at most
)doc";

constexpr const char* temperature = R"doc(Temperatures, K: numpy.ndarray, shape (N,).

Set it with a scalar or an (N,) array (finite). Dirichlet particles take their imposed values at
the next step. Setting it raises ValueError for a wrong shape or a non-finite value.
)doc";

constexpr const char* time = R"doc(Simulated time, s (float). Settable (finite), e.g. to restart a run.)doc";

constexpr const char* advance = R"doc(Advance the temperatures from `time` to `t_end` in steps of `dt` (or steps it chooses).

Parameters
----------
t_end : float
    End time (s), not before `time`. The last step is shortened to land on it.
dt : float, "auto" or None
    Step length (s), > 0. For 'euler' and 'rk2' at most `stable_dt()`. "auto": steps chosen by
    step doubling so that the local error estimate stays within ``atol + rtol abs(T)`` at every particle
    (explicit integrators capped at `stable_dt()`). None (the default): 'euler' and 'rk2' take the
    provable step, `gershgorin_dt()` under the positive scheme and `stable_dt()` under the paper
    and damped schemes, the last step shortened to land on `t_end`; where tables in time or
    radiation change the operator during the run, that step is re-evaluated before each step
    whose operator changed. 'rkl2' and 'theta' take dt="auto" at the default rtol = 1e-3 and
    atol = 1e-6 K.
integrator : str
    'euler' (forward Euler, the default), 'rk2' (Heun, second order), 'rkl2' (Runge-Kutta-Legendre
    super-time-stepping, second order, any dt: s stages with dt rho <= (s^2 + s - 2) / 2, rho the
    power-iteration estimate of the spectral radius of A with `stable_dt()`'s 5 % margin, never
    above the Gershgorin bound) or 'theta' (implicit, any dt; with dt="auto" and a factorising
    linear_solver, 'auto', 'direct' or 'bicgstab_ilut', its steps are rungs 2^(k/4) of a geometric ladder,
    so that its four cached factorisations serve many steps).
theta : float
    For 'theta': 1 backward Euler (first order, keeps the maximum principle for the positive
    scheme), 0.5 Crank-Nicolson (second order); in [0.5, 1].
linear_solver : str
    For 'theta': 'auto' (the default: BiCGSTAB with a diagonal preconditioner, then BiCGSTAB with
    incomplete LU, then sparse LU with iterative refinement, each from the best iterate so far,
    until one reaches `tol`), or one of them alone: 'bicgstab', 'bicgstab_ilut' or 'direct'. Set
    up once per operator and dt and reused; after a stage has failed once, later solves with the
    same matrix start past it.
tol : float
    Normwise backward error every linear solve must reach, in (0, 1):
    ``max abs(K x - r) / (norm_inf(K) max abs(x) + max abs(r))`` (infinity norms; 1e-12 by default).
max_iterations : int
    BiCGSTAB iterations allowed per solve and per stage.
progress : bool
    Print a progress line as ``sphheat run`` does (rewritten in place on a terminal, every 10 %
    otherwise), on the process's standard output.
after_step : callable, optional
    Called as ``after_step(steps_taken, time)`` after every (accepted) step, with the GIL held;
    a false return (``False``, ``0``; not ``None``, which a function without ``return`` gives)
    stops the run there (the state is that of the completed step). An exception
    it raises stops the run and propagates.
nonlinear_tol : float
    For 'theta' with radiation: each step iterates the linearisation about its latest iterate
    until ``max abs(T_new - T_old) <= nonlinear_tol max abs(T_new)``, in (0, 1).
max_nonlinear_iterations : int
    Iterations a 'theta' step with radiation may take before it is an error.
rtol, atol : float
    For dt="auto": relative and absolute (K) local error tolerances.
dt_initial : float
    For dt="auto": first trial step (s); 0 takes (t_end - time) / 100.
dt_max : float
    For dt="auto": largest step (s); 0 sets none (besides `stable_dt()` for 'euler' and 'rk2').

Returns
-------
None, or for dt="auto" (and dt=None with 'rkl2' or 'theta') a dict: accepted and rejected step counts, last_dt (the last accepted
step), next_dt (the next trial step) and steps (array of the accepted steps' lengths, in order).

Raises
------
ValueError
    dt <= 0; an explicit dt above `stable_dt()` (the message names the limit and the integrators
    that take that dt); unknown integrator or linear solver; theta outside [0.5, 1]; t_end before
    `time`.
RuntimeError
    A temperature became non-finite, a linear solve did not reach `tol` (the solvers tried, their
    iterations and backward errors named), a radiation iteration did not reach `nonlinear_tol`, a radiating particle's temperature
    fell below 0 K (naming it), or an adaptive step fell below 1e-12 of the span. See
    `integrator_stats`.

Examples
--------
>>> import numpy as np, sphheat_core as sh
>>> s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.2)
>>> s.set_convection("all", alpha=1.0, ambient=0.0)
>>> s.temperature = 1.0
>>> s.advance(t_end=0.1, dt=0.005)        # below s.gershgorin_dt() = 0.0056 (compact supports)
>>> s.time, s.steps_taken
(0.1, 20)
>>> s.advance(t_end=0.2)                   # no dt: steps of s.gershgorin_dt()
>>> s.time, s.steps_taken
(0.2, 38)
)doc";

constexpr const char* write_fields = R"doc(Write the current state to one ParaView .vtu file (VTK XML, points as vertex cells).

Point data: ``T`` (the temperatures), ``q`` (``lambda grad T``, W/m^2, as `flux()`: minus the heat-flux vector),
``class`` (the `ParticleClass` codes) and, for each patch, ``patch:NAME`` (1 on the patch's
particles, 0 elsewhere); field data ``TimeValue`` (`time`). All floating-point data are Float64.

Parameters
----------
path : str
    The file, written atomically (a reader never sees half of it).

Raises
------
RuntimeError
    When the file cannot be written (the path is named).)doc";

constexpr const char* write_series = R"doc(Write a ParaView .pvd series of the fields as `advance` runs.

Writes the current state now as ``fields_NNNNNN.vtu`` (NNNNNN = `steps_taken`, as ``sphheat run``
names them, with the point data of `write_fields`) and ``series.pvd``; then every later
`advance` writes a file at every ``every``-th step (counted by `steps_taken`) and at its last
step, and rewrites ``series.pvd``. ``every`` has the meaning of a case file's ``output.every``:
0 writes only the first and the last state. A new call starts a new series; ``directory=None``
stops writing.

Parameters
----------
directory : str or None
    Made if missing.
every : int
    Steps between field files, >= 0.

Returns
-------
FieldSeries or None
    Its ``files`` lists the (time, file name) pairs written so far.

Raises
------
ValueError
    every < 0.
RuntimeError
    When the directory or a file cannot be written.)doc";

constexpr const char* field_series = R"doc(A .pvd series being written by `Solver.write_series` (directory, every, files).)doc";

constexpr const char* integrator_stats = R"doc(Counters of the integrator of the last `advance` (dict): steps, rate_evaluations (products A T), stages
(of the last step), linear_solves, linear_iterations (summed), max_linear_iterations, max_linear_residual,
factorisations, nonlinear_iterations (radiation linearisations solved by 'theta', summed over steps) and
max_nonlinear_iterations (the most in one step). Kept while the same integrator options are used; zeros
before any advance.)doc";

constexpr const char* step = R"doc(One forward Euler step of length ``dt``.

Parameters
----------
dt : float
    Time step, s: finite, > 0 and at most ``stable_dt()``.

Raises
------
ValueError
    When ``dt`` is not positive or exceeds ``stable_dt()``.
RuntimeError
    When a temperature becomes non-finite.
)doc";

constexpr const char* stable_dt = R"doc(The largest forward Euler step that ``advance`` accepts.

``2 / rho(A)``, with the spectral radius of the semi-discrete operator ``A`` estimated by 60
power iterations and the limit taken 5 % inside (the estimate approaches ``rho`` from below).
Builds the operators if needed; cached until the material or the conditions change. For the
positive scheme the power iteration runs only when this is called, or when a step above
``gershgorin_dt()`` is asked for.

Returns
-------
float
    The limit, s; infinite when ``A = 0`` (every particle fixed).
)doc";

constexpr const char* gershgorin_dt = R"doc(The positive scheme's provable forward Euler limit ``1 / max_i |A_ii|`` over free particles.

Any ``dt`` at or below it keeps the maximum principle: ``I + dt A`` is entry-wise non-negative
with row sums <= 1 (``A`` is a Metzler matrix with row sums <= 0), so no perturbation grows in the
max norm. Found when the operator is assembled: free, no power iteration. Steps up to it are
accepted without estimating ``stable_dt()``.

Returns
-------
float
    The limit, s; infinite when ``A = 0``.

Raises
------
ValueError
    For the ``"paper"`` and ``"damped"`` schemes (their operators are not Metzler matrices).
)doc";

constexpr const char* steps_taken = R"doc(Number of time steps taken so far (int).)doc";
constexpr const char* n_particles = R"doc(Number of particles ``N`` (int).)doc";
constexpr const char* h = R"doc(Smoothing length, m (float); the kernel support is ``2h``.)doc";
constexpr const char* threads = R"doc(Number of OpenMP threads the solver uses (int).)doc";
constexpr const char* type_ii = R"doc(Type II neighbours, ``"known"`` or ``"all"`` (str).)doc";
constexpr const char* scheme = R"doc(The discretisation, ``"positive"``, ``"paper"`` or ``"damped"`` (str).)doc";
constexpr const char* support = R"doc(The positive scheme's stencil support, ``"fixed"`` (2h) or ``"compact"`` (each particle's smallest feasible support) (str).)doc";
constexpr const char* storage = R"doc(How the explicit step reads the positive scheme's matrix, ``"float64"`` or ``"float32"`` (values as float, accumulated in double) (str).)doc";
constexpr const char* order = R"doc(The order the solver works in internally, ``"given"`` or ``"morton"`` (str); inputs and outputs are in the cloud's order either way.)doc";
constexpr const char* damping = R"doc(``beta`` of the damped scheme (float, dimensionless).)doc";
constexpr const char* positions = R"doc(Particle positions, m: numpy.ndarray, shape (N, 3).)doc";
constexpr const char* volumes = R"doc(Particle volumes, m^3: numpy.ndarray, shape (N,).)doc";
constexpr const char* patch_names = R"doc(Names of the boundary patches (list of str), in patch-id order.)doc";
constexpr const char* rho = R"doc(Density per particle, kg/m^3: numpy.ndarray, shape (N,).)doc";
constexpr const char* c = R"doc(Specific heat per particle, J/(kg K): numpy.ndarray, shape (N,).)doc";
constexpr const char* conductivity = R"doc(Conductivity per particle and axis, W/(m K): numpy.ndarray, shape (N, 3).)doc";
constexpr const char* source = R"doc(Volumetric heat source per particle, W/m^3: numpy.ndarray, shape (N,).)doc";

constexpr const char* boundary_membership = R"doc(The boundary memberships of the cloud.

A tuple ``(particle, patch, normal)``: ``particle``, a list of M particle indices; ``patch``, a
list of M patch ids (indices into ``patch_names``); ``normal``, a numpy.ndarray (M, 3) of outward
unit normals. Passed back to
``Solver(...)`` they rebuild the same cloud.
)doc";

constexpr const char* particle_class_property = R"doc(Class of each particle under the current conditions.

numpy.ndarray of uint8, shape (N,): codes of ``ParticleClass`` (0 interior, 1 dirichlet,
2 type_i, 3 type_ii).
)doc";

constexpr const char* neighbour_counts = R"doc(Number of neighbours (particles closer than ``2h``) of each particle: numpy.ndarray of int, shape (N,).)doc";

constexpr const char* neighbours = R"doc(The neighbour lists of the solver (support ``2h``).

Returns
-------
offsets : numpy.ndarray of int, shape (N + 1,)
indices : numpy.ndarray of int
    As ``find_neighbours``: the neighbours of ``i`` are ``indices[offsets[i]:offsets[i + 1]]``.
)doc";

constexpr const char* plain_gradient_operator = R"doc(The plain least-squares gradient (paper eqs. 3-4), without boundary data.

Returns
-------
scipy.sparse.csr_matrix, shape (3N, N)
    Row ``3 i + d`` gives component ``d`` of ``grad T`` at particle ``i``, 1/m.
)doc";

constexpr const char* gradient_operator = R"doc(The boundary gradient under the current conditions: ``grad T = G T + K kappa``.

Returns
-------
G : scipy.sparse.csr_matrix, shape (3N, N)
    Row ``3 i + d`` is component ``d`` at particle ``i``, 1/m.
K : scipy.sparse.csr_matrix, shape (3N, N)
    Weights of ``kappa`` (see ``kappa()``), dimensionless.
)doc";

constexpr const char* type_ii_interpolation = R"doc(The type II interpolation weights ``What_ij V_j`` (paper eqs. 14-16).

Returns
-------
scipy.sparse.csr_matrix, shape (N, N)
    Rows of type II particles; the other rows are empty.
)doc";

constexpr const char* kappa = R"doc(The normal-derivative data of the face conditions at the current temperatures.

``n' . grad T = kappa`` at type I particles, with ``n'`` = ``constraint_normal()``:
``q / |Lambda n|`` (flux) or ``alpha (ambient - T) / |Lambda n|`` (convection).

Returns
-------
numpy.ndarray, shape (N,)
    ``kappa``, K/m; 0 at particles that are not type I.
)doc";

constexpr const char* constraint_normal = R"doc(The direction of each face condition, ``n' = Lambda n / |Lambda n|``.

Returns
-------
numpy.ndarray, shape (N, 3)
    Unit vectors at type I particles (equal to the outward normal ``n`` for an isotropic
    material); zero rows elsewhere.
)doc";

constexpr const char* semi_discrete_operator = R"doc(The semi-discrete problem ``dT/dt = A T + b`` under the current conditions.

For eigenvalue studies (``scipy.sparse.linalg.eigs(A, which="LR")``) and checks of consistency.

Returns
-------
A : scipy.sparse.csr_matrix, shape (N, N)
    1/s; the rows of Dirichlet particles are zero.
b : numpy.ndarray, shape (N,)
    K/s, the boundary and source data at the current temperatures.
)doc";

constexpr const char* operator_rows = R"doc(Rows of the positive scheme's operator, assembled from those particles and their halo only.

The rows are built as one process of a distributed run would build the rows it owns: from the
particles ``rows``, the particles within the support ``2h`` of one of them (the halo, found by a
neighbour search over the rows' bounding box widened by ``2h``), and their per-particle data; the
assembly uses no neighbour list or operator of the whole cloud. (This method takes the
per-particle boundary data from the solver, which prepares its own operator first.) The rows
equal the same rows of :meth:`semi_discrete_operator` and :meth:`positive_stencils` bit for bit.

Parameters
----------
rows : list of int
    Distinct particle indices in ``[0, N)``, in any order.

Returns
-------
dict
    ``a``: scipy.sparse.csr_matrix, shape (R, N), row ``k`` is row ``rows[k]`` of ``A`` (1/s),
    global column indices; ``b``: numpy.ndarray (R,), those rows of the boundary-data vector
    ``b`` without the source term (K/s); ``weights``: scipy.sparse.csr_matrix (R, N), the stencil
    weights ``w_ij`` of those rows (W/(m^3 K)); ``halo``: int, the number of halo particles read.

Raises
------
ValueError
    For the paper and damped schemes, an empty list, an index out of range or repeated.

Examples
--------
>>> import sphheat_core as sh
>>> s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
>>> r = s.operator_rows([0, 1, 2])
>>> a, _ = s.semi_discrete_operator()
>>> bool((r["a"] != a[[0, 1, 2]]).nnz == 0)
True
)doc";

constexpr const char* positive_stencils = R"doc(The stencils of the positive scheme.

Returns
-------
dict
    ``weights``: scipy.sparse.csr_matrix (N, N), ``w_ij >= 0`` in W/(m^3 K), so that
    ``div(Lambda grad T)_i = sum_j w_ij (T_j - T_i) + sum_m beta_m kappa_m``; ``beta``:
    numpy.ndarray (M,), the ghost weight of each boundary membership, W/(m^2 K);
    ``residual``: numpy.ndarray (N,), the max-norm residual of each particle's scaled moment
    conditions; ``iterations``:
    numpy.ndarray (N,), its Newton steps; ``support``: numpy.ndarray (N,), the smoothing length
    of each stencil, m (its radius is twice that); ``route``, ``route_counts``: how each stencil
    was found; ``mixed``: the edge and corner closures, a dict of arrays with one entry per mixed
    moment left free (``particle``, memberships ``a`` (the face differentiated) and ``b``,
    ``gamma``, ``along_a``, ``along_b``, ``curvature``) and its slope functional over memberships
    (``slope_member``, ``slope_coefficient``, entry q in ``slope_begin[q]:slope_begin[q + 1]``).
    The arrays are empty for the other schemes.

Raises
------
ValueError
    When a particle's moment conditions have no non-negative solution (naming it, its neighbour
    count and the residual).
)doc";

constexpr const char* flux = R"doc(``lambda grad T`` at the current temperatures, from the paper's boundary gradient.

This is the paper's ``q_i`` (eq. 6), that is minus the heat-flux vector; on type I particles
``n . q`` equals the imposed flux.

Returns
-------
numpy.ndarray, shape (N, 3)
    W/m^2.
)doc";

constexpr const char* heat_content = R"doc(The heat held by the particles, ``sum_i V_i rho_i c_i T_i``.

Returns
-------
float
    J (relative to ``T = 0``).
)doc";

constexpr const char* conserved_volumes = R"doc(The volumes the positive scheme conserves.

The left null vector ``y`` of the insulated conduction matrix (every particle with its stencil,
prescribed-temperature ones too), scaled so that ``sum(y) == sum(volumes)``: the scheme's rates
satisfy ``d/dt sum(y rho c T) = sum(y Q) + (heat through the boundary)`` exactly. Solved once by
sparse LU and kept until the cloud, material or conditions change.

Returns
-------
numpy.ndarray, shape (N,)
    m^3, in cloud order.

Raises
------
ValueError
    For the paper and damped schemes, or a cloud that is not one connected body.
)doc";

constexpr const char* boundary_areas = R"doc(The area of each boundary membership in the scheme's heat balance.

``a_k = y_i beta_k / |Lambda_i n_k|`` (``y`` the conserved volumes, ``beta_k`` the ghost weight of
membership ``k`` of particle ``i``): a flux ``q`` on a patch brings in exactly ``sum_k q_k a_k``.
In the order of ``boundary_membership``.

Returns
-------
numpy.ndarray, shape (M,)
    m^2.

Raises
------
ValueError
    As ``conserved_volumes``.
)doc";

constexpr const char* boundary_heat_rate = R"doc(The heat flowing into the body through patches, now.

From the scheme's own boundary terms, weighted by the conserved volumes: ``q_k a_k`` summed over
a flux patch, ``alpha (T_a - T_i) a_k`` (and radiation) over a convection patch, plus the edge and
corner terms of its faces; a prescribed-temperature patch through the reaction of its particles
(what their stencils pass on with the temperature held). Over all patches the rates add up to
``d/dt sum(y rho c T) - sum(y Q)`` to round-off (zero at a steady state).

Parameters
----------
patches : str or list of str
    Patch names, ``"all"``, or a group name ``NAME`` for the patches ``NAME_1``, ``NAME_2``, ...
    (as case files take them).

Returns
-------
dict
    ``"patches"``: the patch names (groups expanded); ``"rate"``: numpy.ndarray of W per patch;
    ``"total"``: their sum, W.

Raises
------
ValueError
    For an unknown patch name, or the paper and damped schemes.
)doc";

constexpr const char* solve_steady = R"doc(Set `temperature` to the steady state, A T = -b (`time` is unchanged).

Parameters
----------
tol : float
    Normwise backward error the sparse solve must reach, in (0, 1):
    ``max abs(K T - r) / (norm_inf(K) max abs(T) + max abs(r))`` (infinity norms; K is A with
    identity rows at fixed particles, r the right-hand side). The default 1e-12 is reached in
    double precision on well-posed problems (the direct solver with refinement gets ~1e-16).
reference : float, optional
    Only when every boundary is a prescribed flux with zero net input (the level is then free):
    the heat-weighted mean temperature sum(V rho c T) / sum(V rho c) of the answer, in K (the
    scheme itself conserves a slightly different weighting, its left null vector).
linear_solver : str
    'auto' (the default: BiCGSTAB with a diagonal preconditioner, starting from the current
    temperatures, then BiCGSTAB with incomplete LU, then sparse LU with iterative refinement,
    each from the best iterate so far, until one reaches `tol`), or one of them alone, used as
    chosen: 'bicgstab', 'bicgstab_ilut' or 'direct'.
max_iterations : int
    BiCGSTAB iterations allowed (per stage).
nonlinear_tol : float
    With radiation: the linearisation is iterated (from ``max(T, ambient)`` at radiating particles)
    until ``max abs(T_new - T_old) <= nonlinear_tol max abs(T_new)``.
max_nonlinear_iterations : int
    Linearisations allowed before it is an error.

Returns
-------
dict
    iterations (summed over the stages tried), residual (backward error of the last linear solve),
    linear_solver (the one that reached `tol`: 'bicgstab', 'bicgstab_ilut' or 'direct'), rate_residual (``max abs(A T + b)`` in
    K/s at the answer, over all particles; with radiation that of the nonlinear rate), level_fixed
    (True when `reference` set the level), drift_ratio (all-flux problems: the drift left at the
    pinned particle over what the other rows' residuals can carry there: at most 1 when the input
    balances, above 10 a refusal; 0 for other problems) and nonlinear_iterations (0 without radiation).
    Positive scheme: also net_heat_input (W: the boundary heat rates of every patch plus the
    sources, weighted by ``conserved_volumes``) and heat_balance (W: the rate of change of the
    conserved heat content at the answer, equal to net_heat_input to round-off); both left out,
    with a UserWarning saying why, where the conserved volumes cannot be found.

Raises
------
ValueError
    No steady state exists (all boundaries flux, net heat input; the message names the mean rise
    in K/s, decided from the solve's drift at the pinned particle), the level is undetermined (all
    flux, zero net input, no `reference`), or `reference` is given where the boundaries fix the
    level.
RuntimeError
    The solve did not reach `tol` (naming the solvers tried and their backward errors), or the
    radiation iteration `nonlinear_tol`.)doc";

constexpr const char* surface_patches = R"doc(The patches of a closed triangle surface, found as ``surface_cloud`` finds them, without particles.

The file is read, checked and oriented outward, and split at sharp edges; no cloud is made, so
this is quick and shows which names and places to give to ``set_flux`` and friends.

Parameters
----------
path : str
    ``.stl``, ``.obj``, ``.ply`` or ``.off``, as ``surface_cloud`` reads.
feature_angle : float
    Degrees, as in ``surface_cloud``: the same value gives the same patches.
scale : float
    Multiplies the file's coordinates; areas and centroids are given after it.

Returns
-------
list of dict
    One per patch, in patch order: ``name`` (str), ``area`` (float, length^2), ``centroid``
    ((3,) area-weighted), ``normal`` ((3,) unit area-weighted mean outward normal; zeros for a
    closed patch such as a whole sphere), ``triangles`` (int).

Raises
------
ValueError
    For a file or surface that ``surface_cloud`` refuses (naming the file).

Warns
-----
UserWarning
    When the surface was wound inward and is flipped.)doc";

constexpr const char* patch_selector = R"doc(A patch chosen by place rather than by name: made by ``near`` or ``normal``.

It is accepted wherever one patch name is (``set_temperature``, ``set_flux``,
``set_convection``, ``set_radiation``, ``patch_particles``, ``patch_name``) and stands for the
one patch it picks on that solver's cloud. ``kind`` is ``"near"`` or ``"normal"``, ``value`` the
point or unit direction, ``tolerance`` degrees (``normal``).)doc";

constexpr const char* near = R"doc(Selects the patch whose surface is nearest a point.

Parameters
----------
point : (3,) array_like
    In the cloud's coordinates (after ``scale`` for a surface).

Returns
-------
PatchSelector
    Picks the patch of the boundary particle nearest ``point``; where that particle lies on
    several patches (an edge), the one whose tangent plane there is nearest the point.

Raises
------
ValueError
    For a non-finite point. When used: for a point equally near several patches (on an edge),
    listing them with their centroids.

Examples
--------
>>> import sphheat_core as sh
>>> s = sh.Solver.box((0, 0, 0), (1, 1, 1), 0.25)
>>> s.set_flux(sh.near([0.5, 0.5, 1.0]), q=5.0)   # the face through (0.5, 0.5, 1)
>>> s.patch_name(sh.near([0.5, 0.5, 1.0]))
'z+'
)doc";

constexpr const char* normal = R"doc(Selects the patch whose mean outward normal points along a direction.

Parameters
----------
direction : (3,) array_like
    Any non-zero length; normalised.
tolerance : float
    Degrees, in (0, 180): the largest angle between ``direction`` and the patch's mean normal
    (the mean of its particles' normals).

Returns
-------
PatchSelector

Raises
------
ValueError
    For a zero direction or a tolerance outside (0, 180). When used: when no patch or several
    patches match, listing them with their centroids and normals.

Examples
--------
>>> import sphheat_core as sh
>>> s = sh.Solver.box((0, 0, 0), (1, 1, 1), 0.25)
>>> s.set_temperature(sh.normal([0, 0, -1]), 300.0)   # the one face looking down
>>> s.patch_name(sh.normal([0, 0.05, -1]))
'z-'
)doc";

constexpr const char* by_place = R"doc(The same, with ``patches`` a ``PatchSelector`` (``near`` or ``normal``): the one patch it picks.)doc";

constexpr const char* patch_name = R"doc(The name of the patch a selector picks on this cloud.

Parameters
----------
selector : PatchSelector
    From ``near`` or ``normal``.

Returns
-------
str

Raises
------
ValueError
    When no patch or several match, listing them with their centroids and normals.)doc";

constexpr const char* surface_cloud = R"doc(Particle cloud of the solids bounded by a closed triangle surface.

Parameters
----------
path : str
    ``.stl`` (binary or ASCII; each ``solid NAME`` block is a group), ``.obj`` (``g``/``o``
    groups), ``.ply`` (ASCII or binary) or ``.off``; polygons are split into triangles.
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
weld_tolerance : float, keyword-only
    Vertices closer than this times the bounding-box diagonal are merged (default 1e-7; 0:
    bit-equal vertices only).
bodies : {'union', 'keep'}, keyword-only
    Shells that intersect or touch are united into one body (``'union'``), or each stays a body
    of its own (``'keep'``; the overlap goes to the body of lower id).

Returns
-------
dict
    ``positions`` (N, 3), ``volumes`` (N,) summing to the enclosed volume, ``patch_names`` (P,),
    ``boundary_particle`` (M,), ``boundary_patch`` (M,), ``boundary_normal`` (M, 3) outward unit
    normals (the general ``Solver`` constructor's arguments), ``body_ids`` (N,) and
    ``body_names`` (B,): disjoint shells are separate bodies (patch names then begin with
    ``bodyK.``), a shell inside another is a cavity of its body. ``report``: a dict with
    ``n_per_patch``, ``n_interior``, ``n_face``, ``n_edge``, ``n_corner``, ``volume``,
    ``exact_volume``, ``volume_error``, ``min_spacing_over_dx``, ``boundary_volume_scale``,
    ``n_triangles``, ``n_feature_edges``, ``n_welded``, ``n_zero_area_dropped``,
    ``n_duplicate_dropped``, ``n_shells``, ``n_bodies``, ``overlap_volume`` (length^3),
    ``warnings``, ``stage_seconds`` and ``text``.

Raises
------
ValueError
    Unreadable, malformed or truncated file (file and line or record named), an open,
    non-manifold or inconsistently wound surface (count of bad edges, up to three with their
    positions and triangles), a shell that intersects itself (two crossing triangles named),
    zero volume, dx larger than the part, a cloud that would need more than 2e8 particles
    (the estimate, extent and dx named; ``scale = 1e-3`` suggested for a part in mm read as m),
    a part too thin for dx or two bodies closer than 0.3 dx (the two particles named), or an
    unknown ``bodies``.

Warns
-----
UserWarning
    A shell wound the wrong way is flipped (outward for a solid, inward for a cavity); shells
    that intersect or touch are united (or kept apart), with the overlap volume; coincident
    triangles of opposite winding outside the solid (a zero-thickness sheet) are dropped, with
    their area and place.)doc";

constexpr const char* body_ids = R"doc((N,) int array: the body of each particle (index into ``body_names``; all 0 for one solid).)doc";

constexpr const char* body_names = R"doc(list of str: the names of the bodies, ``body1``, ``body2``, ... (one for a single solid).)doc";

constexpr const char* triad_bandwidth = R"doc(Memory bandwidth of the STREAM triad ``a = b + s c`` (median of ``repeats`` passes).

Parameters
----------
n : int
    Doubles per array (three arrays; the default 2^24 is 384 MB in all).
repeats : int
    Timed passes.
threads : int
    OpenMP threads; 0 takes the default count.

Returns
-------
float
    GB/s (1e9 bytes/s), counting 24 bytes an element.

Raises
------
ValueError
    For n < 1 or repeats < 1.
)doc";

}  // namespace sphheat::doc
