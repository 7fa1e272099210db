"""Boundary and source data that vary in time and space (issue 11), with the positive scheme.

Truths:
- a flux rising linearly in time, q(t) = a t, on x = 0 of the slab [0, 1] x [0, 0.5]^2 (other faces
  insulated, T0 = 0, rho = c = lambda = 1): T = a t^2 / 2 + a t phi(x) + psi(x) + sum_n B_n cos(n pi x)
  exp(-(n pi)^2 t), with phi = -x + x^2 / 2 + 1/3 and psi = a (-x^3/6 + x^4/24 + x^2/6) - mean; these
  follow from T_t = T_xx, -T_x(0) = a t, T_x(1) = 0 (derived in docs/verification/time-integration.md),
  and B_n = -2 int psi cos(n pi x) dx makes T(x, 0) = 0. The series is checked here against a fine
  1-D finite-difference solution before it is used;
- a flux varying along a face, q(y) = q0 cos(pi y / W) on x = 0, T = 0 on x = L, insulated elsewhere:
  the steady T = q0 / (lambda k) sinh(k (L - x)) / cosh(k L) cos(k y), k = pi / W;
- the temporal order of each integrator with a Dirichlet table and convection alpha and ambient
  tables, against a small-dt reference of the same semi-discrete problem (the spatial error cancels).
"""

import re
import shutil
import subprocess

import meshio
import numpy as np
import pytest
from scipy.linalg import solve_banded

import sphheat_core as sh

A_RATE = 1.0  # q(t) = A_RATE t, W/(m^2 s)


def slab(dx: float, **kw) -> sh.Solver:
    # One thread: these small problems take many cheap steps, which a loaded machine slows down
    # at every OpenMP barrier.
    return sh.Solver.box(lower=(0, 0, 0), upper=(1, 0.5, 0.5), dx=dx, threads=1, **kw)


def ramp_exact(x: np.ndarray, t: float, a: float = A_RATE, modes: int = 200) -> np.ndarray:
    """The series solution of the ramp problem on [0, 1] (see the module docstring)."""
    phi = -x + x**2 / 2 + 1.0 / 3.0
    # Gauss-Legendre quadrature of psi against cos(n pi x): psi is a quartic, 64 points are exact
    # to round-off for the low modes and ample for the rest (their terms are below 1e-17 anyway).
    g, w = np.polynomial.legendre.leggauss(256)
    xg, wg = 0.5 * (g + 1.0), 0.5 * w
    psi_raw = lambda s: a * (-s**3 / 6 + s**4 / 24 + s**2 / 6)  # noqa: E731
    mean = np.sum(wg * psi_raw(xg))
    psi = psi_raw(x) - mean
    out = a * t**2 / 2 + a * t * phi + psi
    for n in range(1, modes + 1):
        bn = -2.0 * np.sum(wg * (psi_raw(xg) - mean) * np.cos(n * np.pi * xg))
        out = out + bn * np.cos(n * np.pi * x) * np.exp(-(n * np.pi) ** 2 * t)
    return out


def ramp_fd(t_end: float, nx: int = 400, a: float = A_RATE) -> tuple[np.ndarray, np.ndarray]:
    """Cell-centred finite volumes on [0, 1] with Crank-Nicolson (second order in x and t); the
    tridiagonal systems are solved by scipy.linalg.solve_banded."""
    h = 1.0 / nx
    xc = (np.arange(nx) + 0.5) * h
    main = -2.0 * np.ones(nx)
    main[0] = main[-1] = -1.0  # insulated ends; the flux enters cell 0 as a source
    off = np.ones(nx - 1)
    steps = 4000
    dt = t_end / steps
    r = 0.5 * dt / h**2
    bands = np.zeros((3, nx))
    bands[0, 1:] = -r * off
    bands[1] = 1.0 - r * main
    bands[2, :-1] = -r * off
    u = np.zeros(nx)
    for k in range(steps):
        rhs = u + r * (main * u + np.r_[u[1:], 0.0] + np.r_[0.0, u[:-1]])
        rhs[0] += dt * 0.5 * a * (2 * k + 1) * dt / h  # q at the mid-step, exact for q linear in t
        u = solve_banded((1, 1), bands, rhs)
    return xc, u


T_RAMP = 0.5


def test_ramp_series_matches_finite_differences():
    """The series is right: a fine 1-D finite-volume Crank-Nicolson solution agrees with it."""
    xc, u = ramp_fd(T_RAMP)
    exact = ramp_exact(xc, T_RAMP)
    # Measured 6.3e-7 relative (second order in h = 1/400 and dt = 1.25e-4); bound 1.5x.
    assert np.abs(u - exact).max() / np.abs(exact).max() < 1.5 * 6.3e-7


def ramp_error(dx: float) -> float:
    s = slab(dx)
    s.set_flux("x-", q=[(0.0, 0.0), (1.0, A_RATE)])
    s.temperature = 0.0
    # Crank-Nicolson at dt = 5e-3, whose temporal error is far below the spatial one (measured under
    # the compact default: the error changes by 5.4e-7 from dt = 1e-3, at dx = 0.1 and 0.05).
    s.advance(T_RAMP, 5e-3, integrator="theta", theta=0.5)
    exact = ramp_exact(s.positions[:, 0], T_RAMP)
    return np.abs(s.temperature - exact).max() / np.abs(exact).max()


# Measured under the default (compact) supports (relative max error at t = 0.5); bounds 1.5x.
# The fixed 2h support gave 1.085e-2 and 2.820e-3 (rate 1.94).
RAMP_ERRORS = {0.1: 3.569e-3, 0.05: 8.939e-4}


def test_flux_rising_linearly_in_time():
    """q(t) = a t on x = 0 of a slab against the series solution at two resolutions."""
    errs = {dx: ramp_error(dx) for dx in RAMP_ERRORS}
    for dx, e in errs.items():
        assert e < 1.5 * RAMP_ERRORS[dx], (dx, e)  # 1.5x the measured error
    rate = np.log(errs[0.1] / errs[0.05]) / np.log(2.0)
    assert rate > RAMP_RATE - 0.3, rate


RAMP_RATE = 2.00  # measured log2(3.569e-3 / 8.939e-4) = 1.997; asserted to -0.3


# --- a flux varying along a face ---------------------------------------------------------------

Q0, W, L = 1.0, 1.0, 1.0


def cosine_face(dx: float) -> sh.Solver:
    s = sh.Solver.box(lower=(0, 0, 0), upper=(L, W, 0.5), dx=dx, threads=1)
    y = s.positions[s.patch_particles("x-"), 1]
    s.set_flux("x-", q=Q0 * np.cos(np.pi * y / W))
    s.set_temperature("x+", value=0.0)
    return s


def cosine_exact(x: np.ndarray) -> np.ndarray:
    k = np.pi / W
    return Q0 / k * np.sinh(k * (L - x[:, 0])) / np.cosh(k * L) * np.cos(k * x[:, 1])


# Relative max errors of solve_steady under the default compact supports (re-measured; the same
# at h = dx and 1.5 dx, python examples/h_default_effects.py): they fall as dx^1.96. The figures
# listed before, 5.633e-3 and 2.290e-3 (dx^1.30), were those of the fixed 2h support at
# h = 1.5 dx, the default when the test was written; they went stale when compact became the
# default (the bound 1.5x 5.633e-3 still held 8.135e-3 by 4 %). With the fixed support the
# residual A T_exact + b is largest (about 0.1, falling as dx^0.7) one layer in from the flux
# face on the insulated z faces: its one-sided stencils near a Neumann face set that order.
COSINE_ERRORS = {0.1: 8.135e-3, 0.05: 2.086e-3}


def test_flux_varying_along_a_face_steady():
    errs = {}
    for dx in COSINE_ERRORS:
        s = cosine_face(dx)
        s.solve_steady(tol=1e-12)
        exact = cosine_exact(s.positions)
        errs[dx] = np.abs(s.temperature - exact).max() / np.abs(exact).max()
        assert errs[dx] < 1.5 * COSINE_ERRORS[dx], (dx, errs[dx])  # 1.5x the measured error
    rate = np.log(errs[0.1] / errs[0.05]) / np.log(2.0)
    assert rate > COSINE_RATE - 0.3, rate


COSINE_RATE = 1.96  # measured log2(8.135e-3 / 2.086e-3); asserted to -0.3


def test_flux_varying_along_a_face_long_time_limit():
    """Backward Euler to t = 20 (the slowest mode, (pi / 2L)^2 = 2.47 /s, has decayed by e^-49)
    reaches the steady solution of the same discrete problem."""
    s = cosine_face(0.1)
    s.solve_steady(tol=1e-12)
    steady = s.temperature.copy()
    s.temperature = 0.0
    s.advance(20.0, 0.5, integrator="theta", theta=1.0, tol=1e-12)
    # Measured 3e-12 relative (the linear solves' tolerance); bound well above round-off.
    assert np.abs(s.temperature - steady).max() / np.abs(steady).max() < 1e-9


@pytest.mark.parametrize("dx", [0.1, 0.05])
def test_quadratic_with_fluxes_varying_across_edges_is_exact(dx):
    """T = x y is harmonic; its fluxes -y on x-, -x on y-, x on y+ vary along each face and across
    the edges, where the positive scheme's mixed term needs the slope of the data along the other
    face. The scheme is exact on quadratics, so the steady state is T = x y to the solve's
    tolerance (measured 5e-13 and 1.1e-12; without the slope 8.2e-3 at dx = 0.1)."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 0.5), dx=dx, threads=1)
    p = s.positions

    def face(name):
        return p[s.patch_particles(name)]

    s.set_flux("x-", q=-face("x-")[:, 1])
    s.set_flux("y-", q=-face("y-")[:, 0])
    s.set_flux("y+", q=face("y+")[:, 0])
    s.set_temperature("x+", value=face("x+")[:, 1])
    s.solve_steady(tol=1e-12)
    assert np.abs(s.temperature - p[:, 0] * p[:, 1]).max() < 1e-9


def test_per_particle_data_in_either_order():
    """One value per particle of the patch, or one per particle of the cloud: the same condition."""
    a, b = (sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25) for _ in range(2))
    on = a.patch_particles("y+")
    q_all = np.arange(a.n_particles, dtype=float)
    a.set_flux("y+", q=q_all[on])
    b.set_flux("y+", q=q_all)
    for s in (a, b):
        s.temperature = 0.0
        s.advance(0.01, 1e-3)
    np.testing.assert_array_equal(a.temperature, b.temperature)


# --- stage times: the temporal order of every integrator with tables ---------------------------

T_ORDER = 0.5
KNOTS = np.arange(0.0, T_ORDER + 1e-9, 0.05)  # breakpoints at step boundaries of every dt below


def tabled(threads: int = 1, constant: bool = False, support: str = "compact") -> sh.Solver:
    """[0, 1]^3 at dx = 0.25: a Dirichlet table on x-, convection with alpha and ambient tables on
    x+, a source table, insulated elsewhere."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, threads=threads, support=support)
    if constant:
        s.set_temperature("x-", value=[(0.0, 0.5), (1.0, 0.5)])
        s.set_convection("x+", alpha=[(0.0, 2.0), (1.0, 2.0)], ambient=[(0.0, -1.0), (1.0, -1.0)])
        return s
    s.set_temperature("x-", value=np.c_[KNOTS, np.sin(10 * KNOTS)])
    s.set_convection("x+", alpha=np.c_[KNOTS, 1.0 + 4.0 * KNOTS**2], ambient=np.c_[KNOTS, np.cos(8 * KNOTS)])
    s.set_source(np.c_[KNOTS, 2.0 * KNOTS])
    return s


def run(s: sh.Solver, dt: float, **kw) -> np.ndarray:
    s.temperature = 0.0
    s.time = 0.0
    s.advance(T_ORDER, dt, **kw)
    return s.temperature.copy()


@pytest.fixture(scope="module")
def reference():
    """rk2 at dt = 0.05 / 256 (its error, ~1e-9, is far below the errors fitted)."""
    return run(tabled(), 0.05 / 256, integrator="rk2")


# (integrator, options, steps per 0.05, expected order, measured slope, finest relative error);
# stable_dt() = 0.036 here, so rkl2 and theta run at 0.7 to 0.17 of it and above, euler and rk2
# at 0.09 to 0.02 of it. Slopes asserted to +-0.25 of the order and +-0.15 of the measurement.
ORDERS = [
    ("euler", {}, [16, 32, 64], 1, 1.00, 4.14e-4),
    ("rk2", {}, [16, 32, 64], 2, 2.08, 2.19e-6),
    ("rkl2", {}, [2, 4, 8], 2, 1.90, 1.73e-4),
    ("theta", dict(theta=1.0), [2, 4, 8], 1, 0.99, 3.30e-3),
    ("theta", dict(theta=0.5), [2, 4, 8], 2, 2.03, 7.57e-5),
]


@pytest.mark.parametrize("name, kw, per, order, measured, finest", ORDERS,
                         ids=["euler", "rk2", "rkl2", "backward_euler", "crank_nicolson"])
def test_temporal_order_with_time_tables(reference, name, kw, per, order, measured, finest):
    s = tabled()
    dts = [0.05 / p for p in per]
    errs = [np.abs(run(s, dt, integrator=name, **kw) - reference).max() / np.abs(reference).max() for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert abs(slope - order) < 0.25, (slope, errs)
    assert abs(slope - measured) < 0.15, (slope, errs)
    assert errs[-1] < 1.5 * finest, errs  # 1.5x the measured finest error


INTEGRATORS = [("euler", {}), ("rk2", {}), ("rkl2", {}), ("theta", dict(theta=1.0)), ("theta", dict(theta=0.5))]


@pytest.mark.parametrize("name, kw", INTEGRATORS, ids=["euler", "rk2", "rkl2", "backward_euler", "crank_nicolson"])
def test_constant_tables_equal_scalars_bit_for_bit(name, kw):
    # Pinned to the fixed 2h support: rkl2 takes its stage count from the Gershgorin radius when
    # a table can change A, and from the power-iteration estimate otherwise; with the compact
    # default's 7-point rows the two bounds give different stage counts at dt = 0.01, so the
    # results differ by 2e-6 to 5e-6 K (measured) although the data are equal.
    a = tabled(constant=True, support="fixed")
    b = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, threads=1, support="fixed")
    b.set_temperature("x-", value=0.5)
    b.set_convection("x+", alpha=2.0, ambient=-1.0)
    dt = 0.01
    np.testing.assert_array_equal(run(a, dt, integrator=name, **kw), run(b, dt, integrator=name, **kw))


@pytest.mark.parametrize("name, kw", INTEGRATORS, ids=["euler", "rk2", "rkl2", "backward_euler", "crank_nicolson"])
def test_one_and_two_threads_identical(name, kw):
    dt = 0.05 / 16
    np.testing.assert_array_equal(run(tabled(threads=1), dt, integrator=name, **kw),
                                  run(tabled(threads=2), dt, integrator=name, **kw))


def test_steady_state_uses_the_data_at_time():
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
    s.set_temperature("x-", value=[(0.0, 0.0), (1.0, 2.0)])
    s.set_temperature("x+", value=0.0)
    s.time = 0.5
    s.solve_steady(tol=1e-12)
    # Steady T is linear in x between T(0) = 1 (the table at t = 0.5) and T(1) = 0; the positive
    # scheme is exact on linear fields (measured error 1e-12).
    np.testing.assert_allclose(s.temperature, 1.0 - s.positions[:, 0], atol=1e-9)


# --- bad input ---------------------------------------------------------------------------------

def test_bad_input_is_named():
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
    n_face = len(s.patch_particles("x-"))
    with pytest.raises(ValueError, match=rf"flux q on patch 'x-' has 3 values; give {n_face} .* or {s.n_particles}"):
        s.set_flux("x-", q=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"table times must increase strictly, but entry 2 has t = 0.5 after t = 1"):
        s.set_flux("x-", q=[(0.0, 0.0), (1.0, 1.0), (0.5, 2.0)])
    with pytest.raises(ValueError, match=r"table entry 1 \(t = 1, value = nan\) is not finite"):
        s.set_flux("x-", q=[(0.0, 0.0), (1.0, np.nan)])
    with pytest.raises(ValueError, match=r"patch 'x\+'.*alpha table entry 1 \(t = 1, value = -2\) must be >= 0"):
        s.set_convection("x+", alpha=[(0.0, 1.0), (1.0, -2.0)], ambient=0.0)
    q = np.zeros(n_face)
    q[3] = np.inf
    with pytest.raises(ValueError, match=r"patch 'x-'.*q value 3 \(inf\) is non-finite"):
        s.set_flux("x-", q=q)
    with pytest.raises(ValueError, match=r"expected a number, one value per particle .* not an array of shape \(2, 3\)"):
        s.set_flux("x-", q=np.zeros((2, 3)))


def test_alpha_table_needs_the_positive_scheme():
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, scheme="paper")
    s.set_convection("all", alpha=[(0.0, 1.0), (1.0, 2.0)], ambient=0.0)
    with pytest.raises(ValueError, match=r"alpha that varies in time needs scheme 'positive'"):
        s.advance(0.01, 1e-3)


def test_ambient_table_with_the_paper_scheme():
    """The paper scheme takes time-varying c0 (flux, ambient): a constant ambient table equals the
    scalar bit for bit, and a rising one heats."""
    a = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, scheme="paper")
    b = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, scheme="paper")
    a.set_convection("all", alpha=1.0, ambient=[(0.0, 1.0), (1.0, 1.0)])
    b.set_convection("all", alpha=1.0, ambient=1.0)
    for s in (a, b):
        s.temperature = 0.0
        s.advance(0.05, 1e-3)
    np.testing.assert_array_equal(a.temperature, b.temperature)


# --- case files --------------------------------------------------------------------------------

SPHHEAT = shutil.which("sphheat")

CASE = """\
[geometry]
type = "box"
lower = [0.0, 0.0, 0.0]
upper = [1.0, 1.0, 0.5]
dx = 0.25

[source]
Q = [[0.0, 0.0], [0.1, 1.0]]

[[boundary]]
patches = "x-"
kind = "flux"
q = "q.csv"

[[boundary]]
patches = "x+"
kind = "convection"
alpha = [[0.0, 1.0], [0.1, 3.0]]
ambient = [[0.0, 0.0], [0.05, 1.0], [0.1, 0.5]]

[[boundary]]
patches = "y-"
kind = "temperature"
value = [[0.0, 0.0], [0.1, 2.0]]

[time]
t_end = 0.1
dt = 0.005
integrator = "rk2"
"""


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH")
def test_case_file_tables_and_csv_equal_python(tmp_path):
    """Tables and a CSV file of x,y,z,value rows (shuffled, 6 significant digits) give the very
    numbers of the same data set from Python."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 0.5), dx=0.25)
    on = s.patch_particles("x-")
    x = s.positions[on]
    q = 1.0 + np.cos(np.pi * x[:, 1]) * x[:, 2]
    rows = np.c_[x, q][np.random.default_rng(3).permutation(len(on))]
    (tmp_path / "q.csv").write_text("x,y,z,value\n" + "".join(f"{a:.6g},{b:.6g},{c:.6g},{v:.17g}\n" for a, b, c, v in rows))
    (tmp_path / "case.toml").write_text(CASE)
    r = subprocess.run([SPHHEAT, "run", tmp_path / "case.toml", "--out", tmp_path / "out", "--quiet"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    files = re.findall(r'file="([^"]+)"', (tmp_path / "out/series.pvd").read_text())
    got = meshio.read(tmp_path / "out" / files[-1]).point_data["T"]
    s.set_source([(0.0, 0.0), (0.1, 1.0)])
    s.set_flux("x-", q=q)
    s.set_convection("x+", alpha=[(0.0, 1.0), (0.1, 3.0)], ambient=[(0.0, 0.0), (0.05, 1.0), (0.1, 0.5)])
    s.set_temperature("y-", value=[(0.0, 0.0), (0.1, 2.0)])
    s.advance(0.1, 0.005, integrator="rk2")
    np.testing.assert_array_equal(got, s.temperature)
    # A particle without a row is named.
    (tmp_path / "q.csv").write_text("x,y,z,value\n" + "".join(f"{a:.17g},{b:.17g},{c:.17g},{v:.17g}\n" for a, b, c, v in rows[1:]))
    r = subprocess.run([SPHHEAT, "check", tmp_path / "case.toml"], capture_output=True, text=True, timeout=600)
    assert r.returncode != 0 and "no row for particle" in r.stderr and "on patch 'x-'" in r.stderr, r.stderr


def test_semi_discrete_operator_takes_the_data_at_time():
    """semi_discrete_operator() gives b at time(): a flux table at t = 0.25 equals the scalar it
    takes there (0.5), bit for bit."""
    a = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
    b = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
    a.set_flux("x+", q=[(0.0, 0.0), (1.0, 2.0)])
    b.set_flux("x+", q=0.5)
    a.time = 0.25
    (aa, ba), (ab, bb) = a.semi_discrete_operator(), b.semi_discrete_operator()
    np.testing.assert_array_equal(ba, bb)
    np.testing.assert_array_equal(aa.toarray(), ab.toarray())


# --- combinations the edge rows once refused (now taken: tests/python/test_edge_data.py) ---------

def test_edge_rows_take_data_whose_slope_they_once_refused():
    """At an edge the positive scheme adds the slopes of the face data along the face, now
    evaluated with the data at every stage (fold_face_conditions). The three combinations that
    were refused are taken, and a steady state with them reproduces the linear field that the
    data are taken from (exact for a quadratic-exact scheme, up to the slope's truncation on the
    radiating face's quartic data): a per-particle alpha, per-particle data beside a table in
    time, and per-particle data beside radiation. The quadratic patch
    tests of all three are in test_edge_data.py."""
    def box():
        return sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, threads=1, support="fixed")

    exact = lambda x: 300.0 + x[:, 0] + 0.5 * x[:, 1]  # grad (1, 0.5, 0), k = 1
    s = box()
    s.set_material(1.0, 1.0, 1.0)
    for name, n in [("x-", (-1, 0, 0)), ("x+", (1, 0, 0)), ("y-", (0, -1, 0)), ("y+", (0, 1, 0)), ("z-", (0, 0, -1)), ("z+", (0, 0, 1))]:
        x = s.positions[s.patch_particles(name)]
        dn = np.dot([1.0, 0.5, 0.0], n)
        if name == "x-":
            a = 1.0 + x[:, 1]  # per-particle alpha
            s.set_convection(name, alpha=a, ambient=exact(x) + dn / a)
        elif name == "y-":
            s.set_flux(name, q=dn - 0.5 * sh.STEFAN_BOLTZMANN * (310.0**4 - exact(x) ** 4))  # beside radiation
            s.set_radiation(name, emissivity=0.5, ambient=310.0)
        elif name == "x+":
            s.set_convection(name, alpha=[(0.0, 1.0), (1.0, 3.0)], ambient=exact(x) + dn / 2.0)  # alpha(0.5) = 2
        else:
            s.set_flux(name, q=np.full(len(x), dn))
    s.time = 0.5
    s.temperature = 300.0
    s.solve_steady(linear_solver="direct", nonlinear_tol=1e-14)
    # Measured 1.17e-10 relative: the radiating face's flux data are quartic along it for this T
    # (the slopes are exact for quadratic data), the other data exact to 2e-15; 1.5x.
    err = np.abs(s.temperature - exact(s.positions)).max() / 300.0
    print(f"relative error {err:.2e}")
    assert err < 1.8e-10


def test_compact_edge_rows_take_the_data_the_fixed_support_refuses():
    """The three combinations refused above under support="fixed" are taken by the compact default
    at the same dx: its edge stencils carry no mixed-moment terms, so no slope of the face data
    is needed. Each advances: the field stays finite and within the bounds of its initial and
    ambient values (maximum principle of the positive scheme), and the flux heats."""
    def box():
        return sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, threads=1)

    y = lambda s, p: s.positions[s.patch_particles(p)][:, 1]
    s = box()
    s.temperature = 1.0
    s.set_convection("x-", alpha=1.0 + y(s, "x-"), ambient=0.0)
    s.advance(0.01, 1e-3)
    assert np.isfinite(s.temperature).all()
    assert s.temperature.min() >= 0.0 and s.temperature.max() <= 1.0
    assert s.temperature.min() < 1.0  # heat left through x-
    s = box()
    s.temperature = 0.0
    s.set_convection("x-", alpha=[(0.0, 1.0), (1.0, 2.0)], ambient=1.0 + y(s, "x-"))
    s.advance(0.01, 1e-3)
    assert np.isfinite(s.temperature).all() and s.temperature.max() > 0.0
    assert s.temperature.min() >= 0.0 and s.temperature.max() <= 2.0  # ambient within [1, 2]
    s = box()
    s.temperature = 300.0
    s.set_flux("x-", q=1.0 + y(s, "x-"))
    s.set_radiation("x-", emissivity=0.5, ambient=300.0)
    s.advance(0.01, 1e-3)
    assert np.isfinite(s.temperature).all() and s.temperature.max() > 300.0  # the flux heats x-


def test_per_patch_arrays_for_several_patches_are_refused():
    """One value per particle of a patch is defined for one patch only: opposite faces of a box
    have equal counts, and each would read the array in its own order."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
    m = len(s.patch_particles("x-"))
    assert m == len(s.patch_particles("x+"))
    with pytest.raises(ValueError, match=rf"per-particle flux data for 2 patches have {m} values: with several patches give {s.n_particles}"):
        s.set_flux(["x-", "x+"], q=np.ones(m))
    s.set_flux(["x-", "x+"], q=np.ones(s.n_particles))  # N values: each patch takes its own


def test_paper_scheme_flux_takes_the_data_at_time():
    """flux() of the paper scheme evaluates a flux table at time(), not at the last stage an
    integrator or semi_discrete_operator() evaluated (review: it was off by the table's change)."""
    def solver():
        s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, scheme="paper", threads=1)
        s.set_flux("x-", q=[(0.0, 0.0), (1.0, 2.0)])
        return s
    a, b = solver(), solver()
    a.semi_discrete_operator()  # data at t = 0
    a.time = 1.0
    b.time = 1.0
    np.testing.assert_array_equal(a.flux(), b.flux())
