"""Steady state (issue 11): solve_steady against a 1-D exact solution the positive scheme must
reproduce to round-off, the long-time limit of backward Euler, the all-flux cases, and the
`sphheat` command with [steady] and with time.integrator keys."""

import json
import re
import shutil
import subprocess

import meshio
import numpy as np
import pytest

import sphheat_core as sh
from cubes import cube

SPHHEAT = shutil.which("sphheat")

L, LAM, ALPHA, T1, TA, Q = 1.0, 2.0, 3.0, 1.0, 0.2, 5.0


def slab(dx: float) -> sh.Solver:
    """[0, 1] x [0, 0.5]^2: T = T1 on x-, lambda dT/dn = alpha (Ta - T) on x+, insulated elsewhere,
    source Q, lambda = 2."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(L, 0.5, 0.5), dx=dx)
    s.set_material(rho=1.0, c=1.0, conductivity=LAM)
    s.set_temperature("x-", T1)
    s.set_convection("x+", alpha=ALPHA, ambient=TA)
    s.set_source(Q)
    return s


def slab_exact(x: np.ndarray) -> np.ndarray:
    """-lambda T'' = Q, T(0) = T1, lambda T'(L) = alpha (Ta - T(L)):
    T = T1 + g x - Q x^2 / (2 lambda), g (lambda + alpha L) = alpha (Ta - T1) + Q L + alpha Q L^2 / (2 lambda)."""
    g = (ALPHA * (TA - T1) + Q * L + ALPHA * Q * L**2 / (2 * LAM)) / (LAM + ALPHA * L)
    return T1 + g * x - Q * x**2 / (2 * LAM)


@pytest.mark.parametrize("linear_solver", ["bicgstab", "bicgstab_ilut", "direct"])
def test_steady_slab_against_its_exact_quadratic(linear_solver):
    """The exact solution is quadratic in x, which the positive scheme differentiates exactly
    (boundary rows included), so the steady field equals it to the solve tolerance: measured
    1.0e-11 (bicgstab, 8 iterations) and 7.6e-13 (direct) at dx = 0.1; bound 1e-9."""
    s = slab(0.1)
    r = s.solve_steady(linear_solver=linear_solver)
    assert np.abs(s.temperature - slab_exact(s.positions[:, 0])).max() <= 1e-9
    assert r["residual"] <= 1e-10 and r["rate_residual"] <= 1e-8 and not r["level_fixed"]
    assert 1 <= r["iterations"] <= 100


def test_steady_state_is_the_long_time_limit_of_stepping():
    """Backward Euler at dt = 1 (40x the cube's slowest time constant after 60 steps) on the mixed
    faces reaches the steady field; its distance to it shrinks like (1 + dt |lambda_1|)^-k.
    Measured 2e-13 after 60 steps; bound 1e-9."""
    s = cube("mixed", "positive", dx=0.2)
    s.temperature = 1.0
    s.advance(60.0, 1.0, integrator="theta", tol=1e-12)
    stepped = s.temperature.copy()
    s.solve_steady(tol=1e-12)
    assert np.abs(stepped - s.temperature).max() <= 1e-9


def test_steady_all_flux_cases():
    """All-flux problems: a net input has no steady state; zero net input needs a reference level
    and then gives the exact linear profile (q = 1 in at x-, out at x+: T' = -1). The message
    leads with the scheme's own mean rise (z^T b / sum z, z the left null vector of A): 1 W
    through the face of the unit cube is q = 1 = n . grad u for u = (x - 1)^2 / 2, so every
    quadratic-exact stencil, compact or fixed, makes the mean rise at exactly 1 K/s
    (tests/python/test_flux_balance.py), whatever the particle volumes (uniform or trapezoidal).
    It no longer quotes a W figure scaled by sum V rho c: the uniform volumes hold 1.728 J/K
    (216 x 0.2^3) for a 1 m^3 body, 72.8 % too much."""
    for support in ("compact", "fixed"):
        s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.2, support=support)
        s.set_flux("x-", 1.0)
        with pytest.raises(ValueError, match=r"no steady state exists: .* mean temperature rises by 1 K/s for ever "
                                             r"\(weighted by the heat capacities the scheme conserves") as e:
            s.solve_steady()
        assert " W into" not in str(e.value) and "J/K" not in str(e.value)
    t = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.2, volumes="trapezoid")
    t.set_flux("x-", 1.0)
    with pytest.raises(ValueError, match=r"rises by 1 K/s for ever"):
        t.solve_steady()
    s.set_flux("x+", -1.0)
    with pytest.raises(ValueError, match="steady temperature level is undetermined"):
        s.solve_steady()
    r = s.solve_steady(reference=0.5)
    x = s.positions[:, 0]
    assert r["level_fixed"]
    assert np.abs(s.temperature - (1.0 - x)).max() <= 1e-9  # measured 1e-10
    s.set_flux("all", 0.0)
    s.solve_steady(reference=0.25)
    np.testing.assert_allclose(s.temperature, 0.25, rtol=0, atol=1e-14)


def test_reference_where_the_level_is_fixed_is_refused():
    s = slab(0.25)
    with pytest.raises(ValueError, match="already fix the steady level"):
        s.solve_steady(reference=1.0)


CASE = """\
[geometry]
type = "box"
lower = [0.0, 0.0, 0.0]
upper = [1.0, 0.5, 0.5]
dx = 0.1

[material]
conductivity = 2.0

[source]
Q = 5.0

[[boundary]]
patches = "x-"
kind = "temperature"
value = 1.0

[[boundary]]
patches = "x+"
kind = "convection"
alpha = 3.0
ambient = 0.2

{time}
"""


def run_cli(*args):
    return subprocess.run([SPHHEAT, *map(str, args)], capture_output=True, text=True, timeout=600)


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH")
@pytest.mark.parametrize("table", ["[steady]\ntol = 1e-11\n", "[time]\nsteady = true\n"])
def test_cli_writes_the_steady_field(tmp_path, table):
    case = tmp_path / "steady.toml"
    case.write_text(CASE.format(time=table))
    r = run_cli("run", case, "--out", tmp_path / "out", "--quiet")
    assert r.returncode == 0, r.stderr
    files = re.findall(r'file="([^"]+)"', (tmp_path / "out/series.pvd").read_text())
    m = meshio.read(tmp_path / "out" / files[-1])
    assert np.abs(m.point_data["T"] - slab_exact(m.points[:, 0])).max() <= 1e-9
    assert json.loads((tmp_path / "out/run.json").read_text())["status"] == "steady"


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH")
def test_cli_runs_an_implicit_integrator_above_the_euler_limit(tmp_path):
    """time.integrator = "theta" takes dt = 0.05 (7x the limit); the CLI equals the Python solver."""
    case = tmp_path / "be.toml"
    case.write_text(CASE.format(time='[time]\nt_end = 0.5\ndt = 0.05\nintegrator = "theta"\ntheta = 0.5\n'))
    r = run_cli("run", case, "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert "dt = 0.05" in r.stdout
    meta = json.loads((tmp_path / "out/run.json").read_text())
    assert meta["integrator"]["name"] == "theta" and meta["integrator"]["linear_solves"] == 10
    s = slab(0.1)
    assert 0.05 > s.stable_dt()
    s.advance(0.5, 0.05, integrator="theta", theta=0.5)
    files = re.findall(r'file="([^"]+)"', (tmp_path / "out/series.pvd").read_text())
    np.testing.assert_array_equal(meshio.read(tmp_path / "out" / files[-1]).point_data["T"], s.temperature)
    case.write_text(CASE.format(time='[time]\nt_end = 0.5\ndt = 0.05\n'))
    r = run_cli("run", case, "--out", tmp_path / "out2", "--quiet")
    assert r.returncode != 0 and re.search(r'be\.toml:\d+: time\.dt = 0\.05 exceeds .* "rkl2" or "theta"', r.stderr), r.stderr


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH")
@pytest.mark.parametrize("time, message", [
    ('[time]\nt_end = 1\ndt = 0.1\nintegrator = "rk4"\n', r':\d+: time\.integrator: expected "euler", "rk2", "rkl2" or "theta"'),
    ('[time]\nt_end = 1\ndt = 0.1\nintegrator = "theta"\ntheta = 0.2\n', r":\d+: time\.theta: must be in \[0\.5, 1\]"),
    ('[steady]\nlinear_solver = "cg"\n', r':\d+: steady\.linear_solver: expected "auto", "bicgstab", "bicgstab_ilut" or "direct"'),
    ('[time]\nt_end = 1\nrtol = 1e-3\n', r":\d+: time\.rtol: applies only to adaptive steps"),
])
def test_cli_bad_time_keys(tmp_path, time, message):
    case = tmp_path / "bad.toml"
    case.write_text(CASE.format(time=time))
    r = run_cli("check", case)
    assert r.returncode != 0 and re.search(message, r.stderr), r.stderr


def test_integrators_example_runs(capsys):
    """examples/integrators.py at dx = 0.25: a table row per target and integrator."""
    import integrators
    rows = integrators.main(["--dx", "0.25", "--t-end", "0.2", "--min-dt", "0.02"])
    assert len(rows) == 2 * len(integrators.INTEGRATORS)
    assert "| t_end | target Re1 |" in capsys.readouterr().out


@pytest.mark.parametrize("support", ["compact", "fixed"])
@pytest.mark.parametrize("dx", [0.2, 0.1])
def test_all_flux_existence_is_decided_from_the_solve(dx, support):
    """Existence of an all-flux steady state is decided after the solve, from the drift left at
    the pinned particle against what the other rows' residuals can carry there (drift_ratio,
    cpp/src/time/steady_state.cpp; at most 1 when balanced, refused above 10). Balanced (q = 1 in
    at x-, out at x+): the answer is 1 - x + const, and the ratio stays at or below 1 with both
    solvers, the loose tol included. Unbalanced by 1 % (x+ takes 0.99): refused at every tol, naming the mean rise
    0.01 K/s (the box theorem: every quadratic-exact stencil; 6 printed digits)."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=dx, support=support)
    x = s.positions[:, 0]
    s.set_flux("x-", 1.0)
    s.set_flux("x+", -1.0)
    ratios = {}
    for solver, tol in (("direct", 1e-10), ("bicgstab", 1e-10), ("bicgstab", 1e-4)):
        s.temperature = 0.0
        r = s.solve_steady(reference=0.5, linear_solver=solver, tol=tol)
        ratios[solver, tol] = r["drift_ratio"]
        assert r["level_fixed"]
        if tol == 1e-10:
            assert np.abs(s.temperature - (1.0 - x)).max() <= 1e-7
    # The identity bound is 1 (z only weighs residuals); measured: direct 0.004-0.016, BiCGSTAB
    # 0.82-0.997 (it leaves residuals comparable to the pinned drift, so z is solved and decides).
    assert max(ratios.values()) <= 1.0 + 1e-6
    s.set_flux("x+", -0.99)
    for solver, tol in (("direct", 1e-10), ("bicgstab", 1e-10), ("bicgstab", 1e-4)):
        s.temperature = 0.0
        with pytest.raises(ValueError, match=r"no steady state exists: .* rises by ([0-9.e+-]+) K/s") as e:
            s.solve_steady(reference=0.5, linear_solver=solver, tol=tol)
        said = float(re.search(r"rises by ([0-9.e+-]+) K/s", str(e.value)).group(1))
        assert said == pytest.approx(0.01, rel=1e-5)


@pytest.mark.parametrize("imbalance", [1e-8, 1e-2])
def test_all_flux_existence_does_not_depend_on_the_reference_level(imbalance):
    """Review: the drift test once used the field after its shift to the reference level, where
    A 1 = 0 holds only to round-off, so a level of 300 K let through an imbalance that level 0
    refused. It now uses the solve's own answer: the decision is the same at reference 0, 300 and
    1e4, and a balanced problem's field is the same up to the shift."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.2)
    s.set_flux("x-", 1.0)
    s.set_flux("x+", -(1.0 - imbalance))
    outcomes = []
    for reference in (0.0, 300.0, 1e4):
        s.temperature = 0.0
        try:
            r = s.solve_steady(reference=reference, linear_solver="direct")
            outcomes.append(("solved", r["drift_ratio"], s.temperature - reference))
        except ValueError as e:
            assert "no steady state exists" in str(e)
            outcomes.append(("refused", None, None))
    assert len({o[0] for o in outcomes}) == 1, outcomes
    assert outcomes[0][0] == "refused"  # both imbalances are far above the direct solve's noise
    s.set_flux("x+", -1.0)
    fields = []
    for reference in (0.0, 300.0):
        s.temperature = 0.0
        s.solve_steady(reference=reference, linear_solver="direct")
        fields.append(s.temperature - reference)
    # Round-off of a 300 K level: 300 * 2.2e-16 = 7e-14; asserted at 1e-11.
    assert np.abs(fields[0] - fields[1]).max() <= 1e-11
