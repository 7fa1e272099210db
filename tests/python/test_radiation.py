"""Radiation boundaries (issue 11): lambda dT/dn = eps sigma (Ta^4 - T^4) on the positive scheme,
against references computed here with SciPy (radiation_reference.py): a lumped body, a 1-D slab
by fine finite differences, the energy balance, every integrator's temporal order, the steady
state with a fixed face (1-D exact by brentq), and the errors for bad input.

Bounds are about 1.5x the measured figures (stated beside each), unless said otherwise."""

import re
import shutil
import subprocess

import meshio
import numpy as np
import pytest

import sphheat_core as sh
from radiation_reference import SIGMA, lumped, slab_fd, steady_slab

# A steel-like slab 0.1 m thick cooling by radiation from 1000 K into 300 K surroundings through
# x+ (insulated elsewhere): Biot number h_rad L / lambda = 4 eps sigma T0^3 L / lambda = 0.9.
L, LAM, RHO, C, EPS, T0, TA = 0.1, 20.0, 7800.0, 500.0, 0.8, 1000.0, 300.0
RHO_C = RHO * C


def slab(dx: float, threads: int = 0) -> sh.Solver:
    """[0, L] x [0, 4 dx]^2 with radiation on x+; the y and z faces are insulated, so the field is 1-D."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(L, 4 * dx, 4 * dx), dx=dx, threads=threads, support="fixed")
    s.set_material(rho=RHO, c=C, conductivity=LAM)
    s.set_radiation("x+", emissivity=EPS, ambient=TA)
    s.temperature = T0
    return s


def fd_at(x: np.ndarray, t_end: float, n: int = 400) -> np.ndarray:
    xf, tf = slab_fd(n, L, t_end, T0, TA, EPS, LAM, RHO_C)
    return np.interp(x, xf, tf)


# ---------------------------------------------------------------------------------------------
# The references themselves


def test_fd_reference_converges_at_second_order():
    """The slab reference at 100, 200 and 400 intervals, t = 1000 s: the max differences between
    successive ones, measured 4.09e-4 K and 1.02e-4 K, fall by 4 (second order), so at 400 the
    reference is within about 3.4e-5 K (Richardson) of the exact slab: far below the particle
    errors it judges (0.06-0.22 K)."""
    ends = [slab_fd(n, L, 1000.0, T0, TA, EPS, LAM, RHO_C)[1] for n in (100, 200, 400)]
    d1 = np.abs(ends[0] - ends[1][::2]).max()
    d2 = np.abs(ends[1] - ends[2][::2]).max()
    assert 3.6 <= d1 / d2 <= 4.4
    assert d2 <= 1.5e-4


# ---------------------------------------------------------------------------------------------
# A thin body against the lumped ODE


def test_small_biot_body_follows_the_lumped_ode():
    """A 5 cm cube radiating on all faces with lambda = 2e4 W/(m K): Biot number
    4 eps sigma T0^3 (L / 6) / lambda = 8e-5, so its mean temperature follows the lumped
    rho c (L / 6) dT/dt = -eps sigma (T^4 - Ta^4) (764.660 K at t = 300 s). Backward Euler (the
    fast conduction modes need an L-stable method at these steps: Crank-Nicolson rings) at
    dt = 20, 10, 5 s: errors measured 4.913, 2.498, 1.260 K, first order (0.98, 0.99); the
    Richardson extrapolation 2 e(5) - e(10) = 0.023 K is what is left of the lumping and spatial
    errors (halving dx changed e(5) by 2e-3 K, measured). Newton took at most 4 iterations a step."""
    ref = lumped(np.array([0.0, 300.0]), T0, TA, EPS, RHO_C, 0.05 / 6)[-1]
    errs = []
    for dt in (20.0, 10.0, 5.0):
        s = sh.Solver.box(lower=(0, 0, 0), upper=(0.05, 0.05, 0.05), dx=0.0125, support="fixed")
        s.set_material(rho=RHO, c=C, conductivity=2e4)
        s.set_radiation("all", emissivity=EPS, ambient=TA)
        s.temperature = T0
        s.advance(300.0, dt, integrator="theta")
        errs.append(s.volumes @ s.temperature / s.volumes.sum() - ref)
        assert s.integrator_stats["max_nonlinear_iterations"] <= 6  # measured 4 (dt = 20), 3
    errs = np.array(errs)
    assert np.all(errs > 0)  # backward Euler lags the cooling
    assert errs[0] <= 7.4 and errs[2] <= 1.9  # 1.5x measured
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all((orders > 0.9) & (orders < 1.1))
    assert abs(2 * errs[2] - errs[1]) <= 0.035  # 1.5x measured 0.023 K


# ---------------------------------------------------------------------------------------------
# The 1-D slab against finite differences


def test_slab_against_fine_finite_differences():
    """rk2 at dt = 1 s (its temporal error is below 1e-4 K here) to t = 1000 s, when the face has
    cooled from 1000 K to 875 K: max error against the FD reference measured 0.223 K
    (dx = 0.01) and 0.0577 K (dx = 0.005), order 1.95."""
    out = []
    for dx in (0.01, 0.005):
        s = slab(dx)
        s.advance(1000.0, 1.0, integrator="rk2")
        ref = fd_at(s.positions[:, 0], 1000.0)
        out.append(np.abs(s.temperature - ref).max())
    assert out[0] <= 0.34 and out[1] <= 0.087
    assert np.log2(out[0] / out[1]) >= 1.7


def test_energy_balance_heat_lost_equals_radiated_heat():
    """Heat lost per unit face area, rho c int_0^L (T0 - T) dx (trapezoid in x over the particle
    planes), against the time integral of the radiated flux eps sigma (T_L^4 - Ta^4) at the face
    (Simpson over 5 s samples), to t = 1000 s with rk2 at dt = 1 s (3.1e7 J/m^2 lost). Relative
    gap measured 3.4e-3 (dx = 0.01) and 9.2e-4 (dx = 0.005), order 1.9: the positive scheme is
    not exactly conservative at walls, and its balance error falls at its order."""
    gaps = []
    for dx in (0.01, 0.005):
        s = slab(dx)
        x = s.positions[:, 0]
        planes = np.unique(np.round(x / dx).astype(int))
        face = np.isclose(x, L)
        samples = [np.mean(s.temperature[face])]
        for k in range(1, 201):
            s.advance(5.0 * k, 1.0, integrator="rk2")
            samples.append(np.mean(s.temperature[face]))
        flux = EPS * SIGMA * (np.array(samples) ** 4 - TA**4)
        radiated = 5.0 / 3.0 * (flux[0] + flux[-1] + 4 * flux[1:-1:2].sum() + 2 * flux[2:-1:2].sum())
        profile = np.array([s.temperature[np.round(x / dx).astype(int) == p].mean() for p in planes])
        lost = RHO_C * np.trapezoid(T0 - profile, dx=dx)
        gaps.append(abs(lost - radiated) / radiated)
    assert gaps[0] <= 5.2e-3 and gaps[1] <= 1.4e-3
    assert np.log2(gaps[0] / gaps[1]) >= 1.6


# ---------------------------------------------------------------------------------------------
# Every integrator


@pytest.fixture(scope="module")
def slab_reference():
    """The slab at dx = 0.01 to t = 200 s by rk2 at dt = 0.05 s (temporal error below 1e-7 K):
    the same spatial discretisation, so the differences below are temporal."""
    s = slab(0.01)
    s.advance(200.0, 0.05, integrator="rk2")
    return s.temperature.copy()


# (integrator, theta, two steps (s), expected order, measured max errors at the two steps (K)).
# gershgorin_dt() is 7.2 s here, so euler and rk2 run at 0.7 and 0.35 of it; rkl2 took 4 and 3
# stages; at dt = 5 it drops to its minimum of 2 stages and the fit mixes error constants (1.36),
# so its pair stops at 10 s. theta's Newton iteration took at most 3 iterations a step.
CASES = [
    ("euler", 1.0, (5.0, 2.5), 1, (0.2467, 0.1233)),
    ("rk2", 1.0, (5.0, 2.5), 2, (3.467e-3, 8.463e-4)),
    ("rkl2", 1.0, (20.0, 10.0), 2, (3.809e-2, 9.831e-3)),
    ("theta", 1.0, (20.0, 10.0), 1, (0.9802, 0.4914)),
    ("theta", 0.5, (20.0, 10.0), 2, (2.983e-2, 7.477e-3)),
]


@pytest.mark.parametrize("name,theta,steps,order,measured", CASES)
def test_each_integrator_keeps_its_order_with_radiation(slab_reference, name, theta, steps, order, measured):
    """Radiation evaluated at every stage (explicit) or iterated within the step (theta) keeps
    each integrator's temporal order on the radiating slab (measured orders 1.00, 2.03, 1.95,
    1.00, 2.00); theta's Newton iteration counts are reported and bounded."""
    errs = []
    for dt in steps:
        s = slab(0.01)
        s.advance(200.0, dt, integrator=name, theta=theta)
        errs.append(np.abs(s.temperature - slab_reference).max())
        st = s.integrator_stats
        if name == "theta":
            assert st["nonlinear_iterations"] >= st["steps"]
            assert st["max_nonlinear_iterations"] <= 4  # measured 3
        else:
            assert st["nonlinear_iterations"] == 0
    assert errs[0] <= 1.5 * measured[0] and errs[1] <= 1.5 * measured[1]
    assert abs(np.log2(errs[0] / errs[1]) - order) <= 0.15


# ---------------------------------------------------------------------------------------------
# Steady state

T1, Q, ALPHA_C, T_CONV, T_RAD = 1200.0, 2e5, 15.0, 350.0, 300.0


def steady_slab_solver(dx: float, support: str = "fixed") -> sh.Solver:
    """T = T1 on x-, convection and radiation on x+, a source Q; insulated elsewhere."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(L, 4 * dx, 4 * dx), dx=dx, support=support)
    s.set_material(rho=RHO, c=C, conductivity=LAM)
    s.set_temperature("x-", T1)
    s.set_convection("x+", alpha=ALPHA_C, ambient=T_CONV)
    s.set_radiation("x+", emissivity=EPS, ambient=T_RAD)
    s.set_source(Q)
    return s


# Measured errors (K), 1 and 2 threads alike; bounds 1.5x. The fixed support's direct figure was
# 1.6e-11 on main and 1.15e-10 when the Newton solve stopped at its tolerance from the scaled-prior
# start; with its polishing step it is 5.9e-12. The compact BiCGSTAB figure (2.46e-8 before) is
# 1.45e-7 since the edge closures record every non-zero mixed moment (issue 18): the iterative
# solve's error at tol 1e-12, not the scheme's (the direct solve's stays 4.6e-11).
@pytest.mark.parametrize("support,linear_solver,tol,bound", [
    ("compact", "direct", 1e-10, 1.5 * 4.62e-11), ("compact", "bicgstab", 1e-12, 1.5 * 1.45e-7),
    ("fixed", "direct", 1e-10, 1.5 * 5.9e-12), ("fixed", "bicgstab", 1e-12, 1.5 * 1.78e-8)])
def test_steady_state_with_radiation_and_convection_is_the_exact_quadratic(support, linear_solver, tol, bound):
    """-lambda T_xx = Q, T(0) = T1, lambda T_x(L) = alpha (Tc - T_L) + eps sigma (Tr^4 - T_L^4): T is
    quadratic, g = T_x(0) the root of the face balance (brentq; T_L = 987.93 K). The positive
    scheme is exact on quadratics, face rows included, with either support, so the steady field
    is the exact one to the solves' tolerance: measured 4.6e-11 K (compact, the default) and
    5.9e-12 K (fixed) with direct solves, 2.5e-8 K and 1.8e-8 K with bicgstab at tol 1e-12 (whose
    relative residual is dominated by the fixed rows' 1200 K), after 6 Newton iterations from
    T = 300 K; bounds 1.5x."""
    g, exact = steady_slab(L, LAM, T1, Q, ALPHA_C, T_CONV, EPS, T_RAD)
    s = steady_slab_solver(0.01, support)
    s.temperature = 300.0
    r = s.solve_steady(tol=tol, linear_solver=linear_solver)
    assert np.abs(s.temperature - exact(s.positions[:, 0])).max() <= bound
    assert 2 <= r["nonlinear_iterations"] <= 8  # measured 6
    assert r["rate_residual"] <= 1e-9  # measured 1.8e-13 / 2.1e-13 (direct), 5.8e-11 / 9.8e-11 K/s (fixed / compact)


def test_steady_state_is_the_long_time_limit_with_radiation():
    """Backward Euler at dt = 2000 s (the slowest time constant is about 800 s) for 100 steps
    from 1000 K ends within 3.8e-10 K of the exact steady field (measured; bound 6e-10), with at
    most 4 Newton iterations a step (measured). tol is a backward error: at this dt |K| |T| is
    far above |r|, so 1e-14 is asked (measured at the default 1e-12: 5.2e-8 K; 1e-13: 1.0e-8 K;
    the old relative residual 1e-12 gave 6.3e-10 K)."""
    _, exact = steady_slab(L, LAM, T1, Q, ALPHA_C, T_CONV, EPS, T_RAD)
    s = steady_slab_solver(0.01)
    s.temperature = T0
    s.advance(2e5, 2000.0, integrator="theta", tol=1e-14)
    assert np.abs(s.temperature - exact(s.positions[:, 0])).max() <= 6e-10
    assert s.integrator_stats["max_nonlinear_iterations"] <= 6


# ---------------------------------------------------------------------------------------------
# Explicit stability


def insulator() -> sh.Solver:
    """A low-conductivity slab (lambda = 0.5, rho c = 1e6) at 1500 K radiating into 300 K: here
    radiation (h_rad = 4 sigma T^3 = 766 W/(m^2 K)) dominates the face rows of A."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(0.1, 0.04, 0.04), dx=0.01, support="fixed")
    s.set_material(rho=1000.0, c=1000.0, conductivity=0.5)
    s.set_radiation("x+", emissivity=1.0, ambient=300.0)
    s.temperature = 1500.0
    return s


def test_explicit_limits_follow_the_radiation_linearisation():
    """The limits are taken on A linearised about max(T, ambient) at radiating particles:
    measured gershgorin_dt 73.9 s without radiation, 8.29 s with it at 1500 K, 73.9 s at 300 K,
    and 8.29 s again at 300 K in 1500 K surroundings (the body will heat up to them)."""
    s = insulator()
    g_hot = s.gershgorin_dt()
    s.set_flux("x+", 0.0)  # clears the radiation
    g_none = s.gershgorin_dt()
    assert g_hot == pytest.approx(8.287, rel=1e-3) and g_none == pytest.approx(73.92, rel=1e-3)
    s = insulator()
    s.temperature = 300.0
    assert s.gershgorin_dt() == pytest.approx(g_none, rel=1e-3)
    s.set_radiation("x+", emissivity=1.0, ambient=1500.0)
    assert s.gershgorin_dt() == pytest.approx(g_hot, rel=1e-9)


def test_explicit_step_above_the_radiation_limit_is_refused_and_below_it_is_stable():
    """dt = 20 s is inside the conduction-only limit (73.9 s) but above the radiating one
    (stable_dt 15.8 s at 1500 K, measured): refused, naming the limit. Forward Euler at
    gershgorin_dt keeps every temperature within [300, 1500] K (maximum principle) and the face
    cools monotonically."""
    s = insulator()
    limit = s.stable_dt()
    assert 8.2 < limit < 20.0
    with pytest.raises(ValueError, match="exceeds the forward Euler stability limit"):
        s.advance(100.0, 20.0)
    dt = s.gershgorin_dt()
    face = np.isclose(s.positions[:, 0], 0.1)
    last = s.temperature[face].copy()
    for k in range(1, 41):
        s.advance(k * 10 * dt, dt)
        assert s.temperature.min() >= 300.0 and s.temperature.max() <= 1500.0
        assert np.all(s.temperature[face] <= last)
        last = s.temperature[face].copy()
    # rkl2 takes the step explicit integrators refuse, its stage count from the same linearisation.
    s = insulator()
    s.advance(200.0, 20.0, integrator="rkl2")
    assert s.integrator_stats["stages"] >= 2
    assert s.temperature.min() >= 300.0 and s.temperature.max() <= 1500.0


# ---------------------------------------------------------------------------------------------
# Threads, combinations, input


def test_results_do_not_depend_on_the_thread_count():
    """1 and 2 threads, bit for bit, for euler, rkl2, theta and the steady state."""
    for name in ("euler", "rkl2", "theta"):
        out = []
        for threads in (1, 2):
            s = slab(0.01, threads=threads)
            s.advance(50.0, 5.0, integrator=name)
            out.append(s.temperature.copy())
        assert np.array_equal(out[0], out[1]), name
    out = []
    for threads in (1, 2):
        s = sh.Solver.box(lower=(0, 0, 0), upper=(L, 0.04, 0.04), dx=0.01, threads=threads, support="fixed")
        s.set_material(rho=RHO, c=C, conductivity=LAM)
        s.set_temperature("x-", T1)
        s.set_radiation("x+", emissivity=EPS, ambient=T_RAD)
        s.solve_steady()
        out.append(s.temperature.copy())
    assert np.array_equal(out[0], out[1])


def test_radiation_adds_to_a_flux_and_a_later_condition_replaces_it():
    """A flux q plus radiation on x+: the steady face balance q = eps sigma (T_L^4 - Ta^4) with
    T = T1 on x- (linear T, lambda (T_L - T1) / L = q + eps sigma (Ta^4 - T_L^4)), exact to round-off
    (direct solve); set_flux afterwards removes the radiation (the steady field is then linear with
    slope q / lambda)."""
    q = 2e4
    s = sh.Solver.box(lower=(0, 0, 0), upper=(L, 0.04, 0.04), dx=0.01, support="fixed")
    s.set_material(rho=RHO, c=C, conductivity=LAM)
    s.set_temperature("x-", T1)
    s.set_flux("x+", q)
    s.set_radiation("x+", emissivity=EPS, ambient=TA)
    s.solve_steady(linear_solver="direct")
    tl = s.temperature[np.isclose(s.positions[:, 0], L)].mean()
    assert LAM * (tl - T1) / L == pytest.approx(q + EPS * SIGMA * (TA**4 - tl**4), rel=1e-9)
    s.set_flux("x+", q)
    s.solve_steady(linear_solver="direct")
    assert np.abs(s.temperature - (T1 + q / LAM * s.positions[:, 0])).max() <= 1e-8


def test_bad_radiation_input_is_a_clear_error():
    s = slab(0.01)
    for eps in (0.0, -0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="patch 'x\\+'"):
            s.set_radiation("x+", emissivity=eps, ambient=TA)
    for ta in (0.0, -5.0, float("inf")):
        with pytest.raises(ValueError, match="patch 'x\\+'"):
            s.set_radiation("x+", emissivity=EPS, ambient=ta)
    with pytest.raises(ValueError, match="emissivity = 1.5 on patch 'x\\+' must be in \\(0, 1\\]"):
        s.set_radiation("x+", emissivity=1.5, ambient=TA)
    with pytest.raises(ValueError, match="must be finite and > 0: radiation uses absolute temperatures in kelvin"):
        s.set_radiation("x+", emissivity=EPS, ambient=-5.0)
    with pytest.raises(ValueError, match="unknown patch|no patch|'nope'"):
        s.set_radiation("nope", emissivity=EPS, ambient=TA)
    s.set_temperature("x-", 500.0)
    with pytest.raises(ValueError, match="patch 'x-', which has a temperature condition"):
        s.set_radiation("x-", emissivity=EPS, ambient=TA)
    p = sh.Solver.box(lower=(0, 0, 0), upper=(L, 0.04, 0.04), dx=0.01, scheme="paper")
    with pytest.raises(ValueError, match="needs scheme 'positive'"):
        p.set_radiation("x+", emissivity=EPS, ambient=TA)


def test_negative_temperature_at_a_radiating_particle_is_an_error():
    """Heat drawn out of a face at 2e5 W/m^2 from 5 K drives its particles below 0 K: the run stops
    with RuntimeError naming the particle, its position, the patch and the time. A negative
    initial field is refused at the first step."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(L, 0.04, 0.04), dx=0.01, support="fixed")
    s.set_material(rho=RHO, c=C, conductivity=LAM)
    s.set_flux("x+", -2e5)
    s.set_radiation("x+", emissivity=EPS, ambient=TA)
    s.temperature = 5.0
    with pytest.raises(RuntimeError, match=r"temperature -[0-9.e+-]+ K of particle \d+ at \(0\.1, .*radiating patch 'x\+' is negative at t = "):
        s.advance(100.0, 1.0, integrator="theta")
    s = slab(0.01)
    s.temperature = -1.0
    with pytest.raises(RuntimeError, match="is negative at t = 0"):
        s.advance(10.0, 1.0)


# ---------------------------------------------------------------------------------------------
# Case files

CASE = """\
[geometry]
type = "box"
lower = [0.0, 0.0, 0.0]
upper = [0.1, 0.04, 0.04]
dx = 0.01

[material]
rho = 7800.0
c = 500.0
conductivity = 20.0

[initial]
temperature = 1000.0

[[boundary]]
patches = "x+"
kind = "convection"
alpha = 15.0
ambient = 300.0
emissivity = 0.8

[[boundary]]
patches = "x-"
kind = "radiation"
emissivity = 0.5
ambient = 400.0

[time]
t_end = 200.0
dt = 20.0
integrator = "theta"

[output]
exact = "none"
"""


@pytest.mark.skipif(shutil.which("sphheat") is None, reason="the sphheat executable is not on PATH (pip install .)")
def test_case_file_radiation_equals_the_python_solver(tmp_path):
    """kind = "radiation", and emissivity with convection (radiating to the same ambient), through
    `sphheat run` give exactly the Python solver's temperatures; a bad emissivity is refused with
    its line."""
    case = tmp_path / "rad.toml"
    case.write_text(CASE)
    out = tmp_path / "out"
    r = subprocess.run([shutil.which("sphheat"), "run", str(case), "--out", str(out), "--quiet"], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = sh.Solver.box(lower=(0, 0, 0), upper=(0.1, 0.04, 0.04), dx=0.01)
    s.set_material(rho=RHO, c=C, conductivity=LAM)
    s.set_convection("x+", alpha=15.0, ambient=300.0)
    s.set_radiation("x+", emissivity=0.8, ambient=300.0)
    s.set_radiation("x-", emissivity=0.5, ambient=400.0)
    s.temperature = T0
    s.advance(200.0, 20.0, integrator="theta")
    files = re.findall(r'file="([^"]+)"', (out / "series.pvd").read_text())
    np.testing.assert_array_equal(meshio.read(out / files[-1]).point_data["T"], s.temperature)
    bad = tmp_path / "bad.toml"
    bad.write_text(CASE.replace("emissivity = 0.8", "emissivity = 1.2"))
    r = subprocess.run([shutil.which("sphheat"), "check", str(bad)], capture_output=True, text=True, timeout=600)
    assert r.returncode != 0 and "emissivity" in r.stderr and "must be in (0, 1]" in r.stderr


def test_radiation_cost_example_runs():
    """examples/radiation_cost.py at a small size: radiation's theta run iterates (Newton) and
    refactorises once per iteration, the convection run factorises once."""
    import radiation_cost

    rows = {(r[0], r[1]): r[3] for r in radiation_cost.main(["--dx", "0.025", "--repeats", "1"])}
    assert rows[("theta", "convection")]["factorisations"] == 1
    rad = rows[("theta", "radiation")]
    assert rad["nonlinear_iterations"] >= rad["steps"] and rad["factorisations"] == rad["nonlinear_iterations"]


def test_radiation_with_a_convection_table_keeps_crank_nicolson_second_order():
    """Radiation on top of a convection coefficient rising in time (a table, 0 to 50 W/(m^2 K) over
    100 s, then held): the two enter the same Newton iteration at t + dt. Crank-Nicolson at
    dt = 20 and 10 s against rk2 at 0.05 s: measured 3.62e-2 and 9.08e-3 K (order 2.00), at most
    3 Newton iterations a step; the table itself changes the field by 39.7 K."""

    def made():
        s = slab(0.01)
        s.set_convection("x+", alpha=[(0.0, 0.0), (100.0, 50.0)], ambient=300.0)
        s.set_radiation("x+", emissivity=EPS, ambient=TA)
        s.temperature = T0
        return s

    s = made()
    s.advance(200.0, 0.05, integrator="rk2")
    ref = s.temperature.copy()
    errs = []
    for dt in (20.0, 10.0):
        s = made()
        s.advance(200.0, dt, integrator="theta", theta=0.5)
        errs.append(np.abs(s.temperature - ref).max())
        assert s.integrator_stats["max_nonlinear_iterations"] <= 4
    assert errs[0] <= 5.4e-2 and errs[1] <= 1.4e-2
    assert abs(np.log2(errs[0] / errs[1]) - 2) <= 0.15
