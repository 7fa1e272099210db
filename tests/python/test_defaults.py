"""Defaults that just work: advance without dt, the linear solves' backward error and 'auto'
chain, progress and after_step from Python, units with radiation, and a case file without
time.dt."""

import json
import math
import shutil
import subprocess
import warnings

import numpy as np
import pytest

import sphheat_core as sh
from cubes import cube
from sphheat_core.paper import paper_solver

SPHHEAT = shutil.which("sphheat")


# --- dt optional ------------------------------------------------------------------------------

def test_paper_cube_runs_without_dt():
    """The paper's cube, case R at dx = 0.05 with the defaults (positive scheme, compact supports,
    euler), to t = 0.2 without a dt: 504 steps of gershgorin_dt() = 3.968e-4 (the last one
    shortened). Truth: the exact solution exact.case_r. Measured Re1 = 0.00728 %, Re2 =
    0.03739 %; bounds 1.5x."""
    s = paper_solver("R", dx=0.05)
    assert s.advance(t_end=0.2) is None
    g = s.gershgorin_dt()
    assert s.time == 0.2 and s.steps_taken == math.ceil(0.2 / g - 1e-9) == 504
    re1, re2, _ = sh.error_measures(s.temperature, sh.exact.case_r(s.positions, 0.2))
    assert re1 <= 1.5 * 7.28e-5 and re2 <= 1.5 * 3.739e-4, (re1, re2)


@pytest.mark.parametrize("integrator", ["euler", "rk2"])
@pytest.mark.parametrize("scheme", ["positive", "paper", "damped"])
def test_no_dt_is_the_provable_step_bit_for_bit(integrator, scheme):
    """Truth: the same run with that dt given. Positive scheme: gershgorin_dt(); paper and damped
    schemes (no Gershgorin limit): stable_dt()."""
    a, b = cube("R", scheme, dx=0.25), cube("R", scheme, dx=0.25)
    for s in (a, b):
        s.temperature = 1.0
    dt = b.gershgorin_dt() if scheme == "positive" else b.stable_dt()
    t_end = 0.05 if scheme == "positive" else 0.5  # 6 and 4 steps
    a.advance(t_end=t_end, integrator=integrator)
    b.advance(t_end=t_end, dt=dt, integrator=integrator)
    assert a.steps_taken == b.steps_taken == math.ceil(t_end / dt - 1e-9) >= 4 and a.time == b.time == t_end
    np.testing.assert_array_equal(a.temperature, b.temperature)


@pytest.mark.parametrize("integrator", ["rkl2", "theta"])
def test_no_dt_is_auto_for_rkl2_and_theta(integrator):
    """Truth: dt="auto" at the default tolerances (the same steps, the same bits, the same report)."""
    a, b = cube("R", "positive", dx=0.25), cube("R", "positive", dx=0.25)
    for s in (a, b):
        s.temperature = 1.0
    ra = a.advance(t_end=0.5, integrator=integrator)
    rb = b.advance(t_end=0.5, dt="auto", integrator=integrator, rtol=1e-3, atol=1e-6)
    assert ra["accepted"] == rb["accepted"] > 1 and ra["rejected"] == rb["rejected"]
    np.testing.assert_array_equal(ra["steps"], rb["steps"])
    np.testing.assert_array_equal(a.temperature, b.temperature)


def test_no_dt_follows_an_alpha_table():
    """Convection alpha rising from 1 to 400 W/m^2 K between t = 0.01 and 0.02: without a dt every
    step is the provable limit of the operator at its start (truth: gershgorin_dt() of a solver
    set to that time), so the steps shrink with the table, and the maximum principle holds (T in
    [0, 1]: ambient 0, start 1)."""
    def make():
        s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
        s.set_convection("all", alpha=[(0.0, 1.0), (0.01, 1.0), (0.02, 400.0), (1.0, 400.0)], ambient=0.0)
        s.temperature = 1.0
        return s
    s = make()
    times = [0.0]
    s.advance(t_end=0.03, after_step=lambda k, t: times.append(t) is None)
    probe = make()
    limits = []
    for t in times[:-1]:
        probe.time = t
        limits.append(probe.gershgorin_dt())
    steps = np.diff(times)
    np.testing.assert_allclose(steps[:-1], limits[:-1], rtol=1e-12)
    assert steps[-1] <= limits[-1] * (1 + 1e-9) and times[-1] == 0.03
    assert limits[0] > 5 * limits[-1]  # the table moved the limit (measured 12.3x)
    assert s.temperature.min() >= 0.0 and s.temperature.max() <= 1.0


def test_dt_above_the_limit_is_still_refused_naming_it():
    s = cube("R", "positive", dx=0.25)
    g = s.gershgorin_dt()
    with pytest.raises(ValueError, match=r"exceeds the forward Euler stability limit .*gershgorin_dt\(\).*'rkl2'.*'theta'"):
        s.advance(t_end=1.0, dt=10 * s.stable_dt())
    assert g > 0


# --- progress and after_step ------------------------------------------------------------------

def test_after_step_stops_the_run_and_sees_every_step():
    s = cube("R", "positive", dx=0.25)
    s.temperature = 1.0
    seen = []
    assert s.advance(t_end=1.0, after_step=lambda k, t: seen.append((k, t)) or k < 3) is None
    assert [k for k, _ in seen] == [1, 2, 3] and s.steps_taken == 3 and s.time == seen[-1][1]
    # The adaptive path calls it once per accepted step.
    r = s.advance(t_end=0.5, integrator="rkl2", after_step=lambda k, t: seen.append((k, t)) or True)
    assert len(seen) == 3 + r["accepted"] and seen[-1] == (s.steps_taken, 0.5)


def test_an_after_step_that_returns_nothing_does_not_stop_the_run():
    """A callback without ``return`` gives None: the run goes on to t_end (it stopped after one step before)."""
    s = cube("R", "positive", dx=0.25)
    s.temperature = 1.0
    seen = []
    s.advance(t_end=0.2, after_step=lambda k, t: seen.append(t))
    assert s.time == 0.2 and len(seen) == s.steps_taken > 1


def test_an_exception_in_after_step_propagates():
    s = cube("R", "positive", dx=0.25)

    def boom(k, t):
        raise KeyError("from the callback")
    with pytest.raises(KeyError, match="from the callback"):
        s.advance(t_end=1.0, after_step=boom)
    assert s.steps_taken == 1  # the step before the callback completed
    with pytest.raises(ValueError, match="after_step must be a callable"):
        s.advance(t_end=1.0, after_step=3)


def test_progress_prints_the_cli_line(capfd):
    """Not a terminal here, so a plain line every 10 % (as `sphheat run` prints to a pipe)."""
    s = cube("R", "positive", dx=0.25)
    s.advance(t_end=0.1, progress=True)
    out = capfd.readouterr().out.splitlines()
    n = s.steps_taken
    assert out[-1].startswith(f"step {n}/{n}  t = 0.1  dt = ") and "steps/s" in out[-1]
    assert 2 <= len(out) <= 11
    s.advance(t_end=0.3, integrator="theta", progress=True)  # adaptive: the share of the span
    out = capfd.readouterr().out.splitlines()
    assert "(100 %)" in out[-1] and "rejected" in out[-1]
    s.advance(t_end=0.4)
    assert capfd.readouterr().out == ""


# --- the linear solves: backward error, refinement, 'auto' --------------------------------------

def t4_like(dx=0.025):
    """NAFEMS T4 (test_nafems_t4.py), the problem whose solves failed the old relative residual."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(0.6, 1.0, 4 * dx), dx=dx)
    s.set_material(rho=1.0, c=1.0, conductivity=52.0)
    s.set_temperature("y-", 100.0)
    s.set_convection(["x+", "y+"], alpha=750.0, ambient=0.0)
    return s


def backward_error(s):
    """Truth: the definition, |K T - r|_inf / (|K|_inf |T|_inf + |r|_inf), K = A with identity rows
    at fixed particles, r = -b there and the imposed values at fixed particles."""
    a, b = s.semi_discrete_operator()
    a = a.tolil()
    fixed = s.particle_class == int(sh.ParticleClass.dirichlet)
    r = -np.asarray(b, float).copy()
    t = s.temperature
    for i in np.flatnonzero(fixed):
        a.rows[i], a.data[i] = [i], [1.0]
        r[i] = t[i]
    k = a.tocsr()
    return np.abs(k @ t - r).max() / (abs(k).sum(axis=1).max() * np.abs(t).max() + np.abs(r).max())


@pytest.mark.parametrize("linear_solver", ["auto", "bicgstab", "bicgstab_ilut", "direct"])
def test_steady_backward_error_is_reached_and_reported(linear_solver):
    """Each solver reaches the default 1e-12 on T4 at dx = 0.025 (measured: bicgstab 3.3e-14 in
    153 iterations, bicgstab_ilut 1.8e-14 in 96, direct 5.0e-16 with no refinement); 'auto' stops
    at its first stage. The reported figure is the true backward error (recomputed here)."""
    s = t4_like()
    r = s.solve_steady(linear_solver=linear_solver)
    assert r["linear_solver"] == ("bicgstab" if linear_solver == "auto" else linear_solver)
    assert r["residual"] <= 1e-12
    assert backward_error(s) == pytest.approx(r["residual"], rel=0.05, abs=1e-15)  # round-off differs below


def test_auto_falls_back_to_the_direct_solve_and_a_chosen_solver_does_not():
    """With a budget of one iteration neither BiCGSTAB stage can solve T4: 'auto' goes down its
    chain and reports 'direct' (truth: the direct solve's field); 'bicgstab' chosen alone fails,
    naming the backward error. (With the full budget BiCGSTAB reaches even 1e-16 here: measured
    9.99e-17 in 194 iterations; so the old failures at relative residual 8.6e-10 were the
    measure's, not the solver's.)"""
    s = t4_like()
    r = s.solve_steady(max_iterations=1)
    assert r["linear_solver"] == "direct" and r["residual"] <= 1e-12
    ref = s.temperature.copy()
    s.temperature = 0.0
    with pytest.raises(RuntimeError, match=r"BiCGSTAB did not converge: backward error .* after 1 iterations \(tol 1e-12"):
        s.solve_steady(max_iterations=1, linear_solver="bicgstab")
    s.temperature = 0.0
    r = s.solve_steady(linear_solver="direct")
    assert r["iterations"] == 1
    np.testing.assert_array_equal(s.temperature, ref)


def test_theta_solves_meet_the_backward_error():
    """theta's solves take the same measure and default (1e-12, 'auto'): every solve of a backward
    Euler run at 50x the Euler limit stays at or below it."""
    s = t4_like()
    s.temperature = 0.0
    s.advance(t_end=50 * s.gershgorin_dt() * 10, dt=50 * s.gershgorin_dt(), integrator="theta")
    st = s.integrator_stats
    assert st["linear_solves"] == 10 and 0 < st["max_linear_residual"] <= 1e-12


def test_an_unknown_linear_solver_names_the_choices():
    with pytest.raises(ValueError, match="unknown linear solver 'cg'; choose 'auto' \\(the default\\)"):
        t4_like().solve_steady(linear_solver="cg")


# --- units --------------------------------------------------------------------------------------

def test_radiation_needs_kelvin():
    """Radiation is in kelvin (°C is fine elsewhere): an ambient <= 0 K is refused, one below
    150 K is warned about (20 °C typed as 20), a start below 0 K stops the run naming the
    particle; convection alone takes °C without a word."""
    def box():
        return sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
    with pytest.raises(ValueError, match="must be finite and > 0: radiation uses absolute temperatures in kelvin"):
        box().set_radiation("x+", emissivity=0.8, ambient=-10.0)
    with pytest.warns(UserWarning, match=r"radiation ambient 20 K on patch 'x\+' is below 150 K.*293\.15 K"):
        box().set_radiation("x+", emissivity=0.8, ambient=20.0)
    s = box()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.set_radiation("x+", emissivity=0.8, ambient=293.15)
        s.set_convection("x-", alpha=10.0, ambient=-5.0)  # °C
    s.temperature = -5.0
    with pytest.raises(RuntimeError, match="is negative at t = 0: radiation needs absolute temperatures in kelvin"):
        s.advance(t_end=0.01)


# --- case files ---------------------------------------------------------------------------------

CASE = """\
[geometry]
type = "box"
lower = [-1.0, -1.0, -1.0]
upper = [1.0, 1.0, 1.0]
dx = 0.25

[material]
rho = 1.0
c = 1.0
conductivity = 1.0

[initial]
temperature = 1.0

[[boundary]]
patches = "all"
kind = "convection"
alpha = {alpha}
ambient = 0.0

[time]
t_end = 0.05
{time}
"""


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")
@pytest.mark.parametrize("integrator", ["euler", "rk2", "theta"])
def test_case_file_without_dt(tmp_path, integrator):
    """time.dt omitted: euler and rk2 step at gershgorin_dt (truth: the Python run without dt, bit
    for bit, and its step count); theta takes dt = "auto" (run.json says so)."""
    case = tmp_path / "c.toml"
    case.write_text(CASE.format(alpha="1.0", time=f'integrator = "{integrator}"'))
    r = subprocess.run([SPHHEAT, "run", str(case), "--out", str(tmp_path / "out"), "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    meta = json.loads((tmp_path / "out" / "run.json").read_text())
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    s.temperature = 1.0
    rep = s.advance(t_end=0.05, integrator=integrator)
    if integrator == "theta":
        assert meta["dt"] == "auto" and meta["adaptive"]["accepted"] == rep["accepted"]
    else:
        assert meta["dt"] == s.gershgorin_dt() and meta["steps"] == s.steps_taken
    import meshio
    files = sorted((tmp_path / "out").glob("fields_*.vtu"))
    np.testing.assert_array_equal(meshio.read(files[-1]).point_data["T"], s.temperature)


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")
def test_case_file_without_dt_follows_an_alpha_table(tmp_path):
    """With a table in time the step is re-evaluated as A changes: run.json records "provable" and
    the field equals the Python run without dt, bit for bit."""
    case = tmp_path / "c.toml"
    case.write_text(CASE.format(alpha="[[0.0, 1.0], [0.02, 50.0], [1.0, 50.0]]", time=""))
    r = subprocess.run([SPHHEAT, "run", str(case), "--out", str(tmp_path / "out"), "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    meta = json.loads((tmp_path / "out" / "run.json").read_text())
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25)
    s.set_convection("all", alpha=[(0.0, 1.0), (0.02, 50.0), (1.0, 50.0)], ambient=0.0)
    s.temperature = 1.0
    s.advance(t_end=0.05)
    assert meta["dt"] == "provable" and meta["steps"] == s.steps_taken
    import meshio
    files = sorted((tmp_path / "out").glob("fields_*.vtu"))
    np.testing.assert_array_equal(meshio.read(files[-1]).point_data["T"], s.temperature)
