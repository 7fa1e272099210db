"""Time integrators (issue 11): forward Euler, Heun (rk2), Runge-Kutta-Legendre super-time-stepping
(rkl2) and the theta method (backward Euler, Crank-Nicolson), on case R (convection alpha = 1,
Ta = 0 on every face of [-1, 1]^3, T0 = 1) with the positive scheme.

Truth for the temporal order: the exact solution of the semi-discrete system dT/dt = A T + b
itself, exp(t [[A, b], [0, 0]]) [T0; 1] by scipy's expm_multiply (independent of the solver's
stepping), so the spatial error cancels and only the integrator's error is measured.
"""

import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spl

import sphheat_core as sh
from cubes import cube

T_END = 1.0


def semi_discrete_exact(s: sh.Solver, t0: np.ndarray, t: float) -> np.ndarray:
    """exp(A t) T0 + the response to the constant b, from the assembled (A, b) of `s`."""
    a, b = s.semi_discrete_operator()
    n = a.shape[0]
    aug = sp.bmat([[a, b[:, None]], [None, sp.csr_matrix((1, 1))]]).tocsc()
    return spl.expm_multiply(aug * t, np.r_[t0, 1.0])[:n]


@pytest.fixture(scope="module")
def case_r():
    """Case R at dx = 0.1 (9261 particles), its Euler limit and the semi-discrete exact solution at T_END.
    The fixed 2h support: the orders and errors below are its measured figures."""
    s = cube("R", "positive", dx=0.1, support="fixed")
    return s, s.stable_dt(), semi_discrete_exact(s, np.ones(s.n_particles), T_END)


def run(s: sh.Solver, dt: float, t_end: float = T_END, **kw) -> np.ndarray:
    s.temperature = 1.0
    s.time = 0.0
    s.advance(t_end, dt, **kw)
    return s.temperature.copy()


def test_euler_integrator_is_the_default_bit_for_bit():
    """integrator='euler' is today's forward Euler: the same numbers, bit for bit."""
    a = cube("R", "positive", dx=0.2)
    b = cube("R", "positive", dx=0.2)
    dt = 0.5 * a.stable_dt()
    for s in (a, b):
        s.temperature = 1.0
    a.advance(0.1, dt)
    b.advance(0.1, dt, integrator="euler")
    np.testing.assert_array_equal(a.temperature, b.temperature)
    assert b.integrator_stats["steps"] == a.steps_taken


# Multiples of the Euler limit (stable_dt = 6.76e-3 at dx = 0.1), the expected order, and the
# slope measured when the test was written (asserted to +-0.15 around it; the expected order to
# +-0.25), plus the finest relative error measured (bounded at 1.5x).
ORDERS = [
    ("euler", {}, [1.0, 0.5, 0.25], 1, 1.00, 4.2e-3),
    ("rk2", {}, [1.0, 0.5, 0.25], 2, 2.01, 5.3e-6),
    # rkl2 stages from the power-iteration estimate with stable_dt()'s margin (before: the
    # Gershgorin bound, 1.86x larger; slope 2.04, finest error 2.23e-4 with 9, 6, 5 stages).
    ("rkl2", {}, [10.0, 5.0, 2.5], 2, 1.99, 3.13e-4),
    ("theta", dict(theta=1.0), [25.0, 12.5, 6.25], 1, 0.97, 1.02e-1),
    ("theta", dict(theta=0.5), [6.25, 3.125, 1.5625], 2, 2.00, 1.02e-4),
]


@pytest.mark.parametrize("name, kw, mults, order, measured, finest", ORDERS,
                         ids=["euler", "rk2", "rkl2", "backward_euler", "crank_nicolson"])
def test_temporal_order_on_case_r(case_r, name, kw, mults, order, measured, finest):
    """Error at t = 1 against the semi-discrete exact solution, relative to its maximum, over three
    step sizes halving: the fitted log-log slope is the integrator's order."""
    s, limit, ref = case_r
    dts, errs = [], []
    for m in mults:
        dt = T_END / np.ceil(T_END / (m * limit))
        t = run(s, dt, integrator=name, **kw)
        dts.append(dt)
        errs.append(np.abs(t - ref).max() / np.abs(ref).max())
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    st = s.integrator_stats
    print(f"\n{name} {kw}: dt {['%.4g' % d for d in dts]} error {['%.3e' % e for e in errs]} slope {slope:.3f}"
          f" (last stages {st['stages']}, max linear iterations {st['max_linear_iterations']})")
    assert abs(slope - order) <= 0.25, (slope, errs)
    assert abs(slope - measured) <= 0.15, (slope, errs)
    assert errs[-1] <= 1.5 * finest, errs


@pytest.mark.slow
def test_rkl2_order_at_10_to_40x_the_euler_limit_at_dx_005():
    """Issue 11: rkl2 at 10-40 times the Euler limit at fixed dx = 0.05 (case R, 68,921
    particles, stable_dt = 1.71e-3) is second order. Truth: rkl2 itself at dt = 1 / 256 (2.3x the
    limit, 3 stages; its error about (1/4.3)^2 = 0.05 of the finest below), so the spatial error
    cancels; error at t = 1 relative to the maximum. Measured: 40, 20, 10x (13, 9, 6 stages):
    3.71e-3, 7.49e-4, 1.97e-4, fitted slope 2.14 (pairwise 2.31 and 1.97). At t = 0.2 the same
    multiples are pre-asymptotic (slopes 2.8 and 3.4: the start-up layer dominates). Slope asserted
    within 0.25 of 2 and 0.15 of the measured one, the finest error bounded at 1.5x. A few minutes
    on a loaded machine."""
    from sphheat_core.paper import paper_solver
    s = paper_solver("R", dx=0.05, support="fixed")  # the measured figures are the fixed 2h support's
    t_end = 1.0
    ref = run(s, t_end / 256, t_end, integrator="rkl2")
    limit = s.stable_dt()
    dts, errs, stages = [], [], []
    for m in (40.0, 20.0, 10.0):
        dt = t_end / np.ceil(t_end / (m * limit))
        t = run(s, dt, t_end, integrator="rkl2")
        dts.append(dt)
        errs.append(np.abs(t - ref).max() / np.abs(ref).max())
        stages.append(s.integrator_stats["stages"])
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    print(f"\nrkl2 dx 0.05: dt {['%.4g' % d for d in dts]} stages {stages} error {['%.3e' % e for e in errs]} slope {slope:.3f}")
    measured_slope, measured_finest = 2.14, 1.97e-4
    assert abs(slope - 2) <= 0.25 and abs(slope - measured_slope) <= 0.15, (slope, errs)
    assert errs[-1] <= 1.5 * measured_finest, errs


def test_backward_euler_keeps_the_maximum_principle_at_100x_the_euler_limit():
    """Backward Euler at dt = 100 stable_dt(): every temperature of every step stays within the range
    of the initial and boundary data (T0 = 1, ambient 0, a fixed face at 0.3), as the M-matrix
    structure of I - dt A promises for the positive scheme; forward Euler at that dt is refused."""
    s = cube("R", "positive", dx=0.1)
    s.set_temperature("z-", 0.3)
    s.temperature = 1.0
    dt = 100.0 * s.stable_dt()
    for k in range(8):
        s.advance(s.time + dt, dt, integrator="theta")
        t = s.temperature
        assert t.min() >= 0.0 and t.max() <= 1.0, (k, t.min(), t.max())
    assert s.integrator_stats["factorisations"] == 1  # one factorisation for all eight steps
    with pytest.raises(ValueError, match="exceeds the forward Euler stability limit"):
        s.advance(s.time + dt, dt)


def test_rkl2_is_stable_at_50x_the_euler_limit(case_r):
    """rkl2 at dt = 50 stable_dt() for 100 steps (t = 34, past every time scale of the cube): the
    field decays to the ambient 0 monotonically in max norm instead of growing. (Stable is not
    accurate: at this dt, 0.34, three quarters of the cube's slowest time constant 1 / 2.2, the
    error at t = 1 after 3 steps is 62 %; the order test above covers 2.5-10x.)"""
    s, limit, ref = case_r
    dt = 50.0 * limit
    s.temperature = 1.0
    s.time = 0.0
    peak = []
    for _ in range(100):
        s.advance(s.time + dt, dt, integrator="rkl2")
        peak.append(np.abs(s.temperature).max())
    assert s.integrator_stats["stages"] >= 10  # ~ sqrt(dt rho) stages per step
    assert np.all(np.diff(peak) <= 1e-15), "max |T| grew"
    assert peak[-1] < 1e-12


@pytest.mark.parametrize("name", ["euler", "rk2"])
def test_explicit_dt_above_the_limit_is_refused(name):
    """The message names the limit and the integrators that take the step."""
    s = cube("R", "positive", dx=0.2, support="fixed")  # its limit, 0.02..., is the fixed support's
    with pytest.raises(ValueError, match=r"exceeds the forward Euler stability limit 0\.02.*'rkl2'.*'theta'"):
        s.advance(1.0, 2.0 * s.stable_dt(), integrator=name)


@pytest.mark.parametrize("kw, message", [
    (dict(integrator="rk4"), "unknown integrator 'rk4'"),
    (dict(integrator="theta", theta=0.3), r"theta = 0\.3 must be in \[0\.5, 1\]"),
    (dict(integrator="theta", linear_solver="cg"), "unknown linear solver 'cg'"),
    (dict(integrator="theta", tol=0.0), r"tol = 0 must be in \(0, 1\)"),
    (dict(integrator="theta", max_iterations=0), "max_iterations = 0 must be >= 1"),
])
def test_bad_integrator_options(kw, message):
    s = cube("R", "positive", dx=0.25)
    with pytest.raises(ValueError, match=message):
        s.advance(0.1, 0.01, **kw)


def test_non_converged_linear_solve_is_an_error():
    """One BiCGSTAB iteration, chosen alone, cannot reach 1e-14: RuntimeError naming the iterations
    and the backward error. Under 'auto' (the default) the chain goes on to the sparse LU."""
    s = cube("R", "positive", dx=0.2)
    s.temperature = 1.0
    with pytest.raises(RuntimeError, match=r"BiCGSTAB did not converge: backward error .* after 1 iterations"):
        s.advance(0.5, 0.5, integrator="theta", linear_solver="bicgstab", tol=1e-14, max_iterations=1)
    s.advance(0.5, 0.5, integrator="theta", tol=1e-14, max_iterations=1)
    assert s.time == 0.5 and s.integrator_stats["max_linear_residual"] <= 1e-14


def test_iteration_counts_and_factorisation_reuse():
    """Counters: one factorisation per operator and dt, reused across advance calls; a new boundary
    condition forces a new one; BiCGSTAB iterations are counted and the residual meets tol."""
    s = cube("R", "positive", dx=0.2)
    s.temperature = 1.0
    s.advance(0.5, 0.1, integrator="theta", tol=1e-9)
    s.advance(1.0, 0.1, integrator="theta", tol=1e-9)
    st = s.integrator_stats
    assert st["steps"] == 10 and st["linear_solves"] == 10 and st["factorisations"] == 1
    assert 1 <= st["max_linear_iterations"] <= 100 and st["linear_iterations"] >= 10
    assert st["max_linear_residual"] <= 1e-9
    s.set_convection("x+", alpha=2.0, ambient=0.0)
    s.advance(1.1, 0.1, integrator="theta", tol=1e-9)
    assert s.integrator_stats["factorisations"] == 2


def test_direct_and_iterative_solves_agree():
    """Sparse LU and BiCGSTAB give the same Crank-Nicolson steps to the solve tolerance."""
    s = cube("mixed", "positive", dx=0.2)
    a = run(s, 0.05, 0.5, integrator="theta", theta=0.5, linear_solver="direct")
    b = run(s, 0.05, 0.5, integrator="theta", theta=0.5, tol=1e-12)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-10)


@pytest.mark.parametrize("name, kw", [("rk2", {}), ("rkl2", {}), ("theta", {}), ("theta", dict(theta=0.5))])
def test_results_do_not_depend_on_the_thread_count(name, kw):
    out = []
    for threads in (1, 2):
        s = cube("mixed", "positive", dx=0.2, threads=threads)
        dt = 0.9 * s.stable_dt() if name == "rk2" else 0.1
        out.append(run(s, dt, 0.5, integrator=name, **kw))
    np.testing.assert_array_equal(out[0], out[1])


@pytest.mark.parametrize("scheme", ["paper", "damped"])
def test_integrators_converge_on_the_two_pass_schemes(scheme):
    """The integrators run on the paper's operators too (assembled for theta); the support option
    is the positive scheme's, so these figures hold under either (checked: the same A and
    stable_dt with support="fixed" and the default). Against rk2 at
    dt / 8, halving dt divides each error by 2^order: measured log2 ratios at dx = 0.25, mixed
    faces: euler 1.04, rk2 and rkl2 (2 stages at this dt) 2.37, backward Euler 0.96,
    Crank-Nicolson 1.87; asserted within [order - 0.25, order + 0.5]."""
    s = cube("mixed", scheme, dx=0.25)
    f = cube("mixed", scheme, dx=0.25, support="fixed")
    assert f.stable_dt() == s.stable_dt() and (f.semi_discrete_operator()[0] != s.semi_discrete_operator()[0]).nnz == 0
    dt = 0.25 * s.stable_dt()
    ref = run(s, dt / 8, 0.2, integrator="rk2")
    for name, kw, order in [("euler", {}, 1), ("rk2", {}, 2), ("rkl2", {}, 2), ("theta", {}, 1),
                            ("theta", dict(theta=0.5), 2)]:
        e = [np.abs(run(s, d, 0.2, integrator=name, **kw) - ref).max() for d in (dt, dt / 2)]
        assert order - 0.25 <= np.log2(e[0] / e[1]) <= order + 0.5, (name, kw, e)


def test_adaptive_steps_meet_their_tolerance():
    """dt="auto" (step doubling): on case R at dx = 0.2 to t = 1, the error against the
    semi-discrete exact solution falls as rtol falls, the report counts accepted and rejected
    steps. Measured under the default (compact) supports (rkl2, atol 1e-8): rtol 1e-2 / 1e-3 /
    1e-4 give errors 6.35e-3 / 2.15e-3 / 6.1e-4 in 11 / 21 / 42 steps; Crank-Nicolson at rtol
    1e-3: 2.6e-3 in 19 steps (fixed 2h: 8.1e-3 / 2.8e-3 / 7.0e-4 in 12 / 22 / 45, 2.5e-3 in 18).
    Bounds 1.5x."""
    s = cube("R", "positive", dx=0.2)
    ref = semi_discrete_exact(s, np.ones(s.n_particles), T_END)
    errs = []
    for rtol, bound in [(1e-2, 6.35e-3), (1e-3, 2.15e-3), (1e-4, 6.1e-4)]:
        s.temperature = 1.0
        s.time = 0.0
        r = s.advance(T_END, "auto", integrator="rkl2", rtol=rtol, atol=1e-8)
        assert s.time == T_END and r["accepted"] >= 5 and r["last_dt"] > 0
        errs.append(np.abs(s.temperature - ref).max() / np.abs(ref).max())
        assert errs[-1] <= 1.5 * bound, (rtol, errs)
    assert errs[0] > errs[1] > errs[2]
    s.temperature = 1.0
    s.time = 0.0
    r = s.advance(T_END, "auto", integrator="theta", theta=0.5, rtol=1e-3, atol=1e-8)
    assert np.abs(s.temperature - ref).max() / np.abs(ref).max() <= 1.5 * 2.6e-3
    assert r["accepted"] <= 1.5 * 19  # measured 19


@pytest.mark.parametrize("theta, steps, factorisations, error", [(0.5, 25, 10, 1.22e-3), (1.0, 102, 12, 1.86e-2)],
                         ids=["crank_nicolson", "backward_euler"])
def test_adaptive_theta_steps_lie_on_the_ladder_and_reuse_factorisations(theta, steps, factorisations, error):
    """dt="auto" with a factorising solver (sparse LU): the steps are rungs 2^(k/4) that grow by
    doublings, so the cached factorisations serve many steps. Case R, dx = 0.2, to t = 1, rtol
    1e-3, atol 1e-8, measured under the default (compact) supports: Crank-Nicolson 25 steps, 10
    factorisations; backward Euler 102 steps, 12 factorisations; errors against the semi-discrete
    exact solution 1.22e-3 and 1.86e-2. Bounds 1.5x. (The fixed 2h support: 23 steps, 10
    factorisations, 1.80e-3; 114 steps, 11, 1.44e-2; a free controller with a factorisation per
    new dt there: 18 steps, 36 and 71, 146.)"""
    s = cube("R", "positive", dx=0.2)
    ref = semi_discrete_exact(s, np.ones(s.n_particles), T_END)
    s.temperature = 1.0
    r = s.advance(T_END, "auto", integrator="theta", theta=theta, linear_solver="direct", rtol=1e-3, atol=1e-8)
    st = s.integrator_stats
    assert s.time == T_END and r["accepted"] <= 1.5 * steps
    assert st["factorisations"] <= 1.5 * factorisations and st["linear_solves"] >= 3 * r["accepted"]
    assert np.abs(s.temperature - ref).max() / np.abs(ref).max() <= 1.5 * error
    # Every accepted step but the last (cut to land on t_end) is a rung 2^(k/4), exactly as
    # ladder_dt builds it: 2^e times one of 1, 2^(1/4), 2^(1/2), 2^(3/4) (frexp gives the mantissa
    # without rounding). A step grows only by doubling: the next is the same, twice it, or a rung below.
    steps = r["steps"]
    assert len(steps) == r["accepted"] and math.fsum(steps) == pytest.approx(T_END, rel=1e-12)
    rungs = {1.0, math.pow(2.0, 0.25), math.sqrt(2.0), math.pow(2.0, 0.75)}
    for h in steps[:-1]:
        m, _ = math.frexp(h)
        assert 2.0 * m in rungs, h
    assert len({float(h) for h in steps[:-1]}) >= 3, steps  # the test sees the ladder move
    for a, b in zip(steps[:-2], steps[1:-1]):
        assert b in (a, 2.0 * a) or b < a, (a, b)
    assert steps[-1] <= 2.0 * steps[-2]
    # The free controller (Jacobi BiCGSTAB chosen alone, no ladder) meets a new dt at nearly every
    # step. ('auto', the default, steps on the ladder: its chain may reach the sparse LU.)
    free = cube("R", "positive", dx=0.2)
    free.temperature = 1.0
    free.advance(T_END, "auto", integrator="theta", theta=theta, linear_solver="bicgstab", rtol=1e-3, atol=1e-8)
    assert free.integrator_stats["factorisations"] >= 3 * st["factorisations"]


def test_adaptive_explicit_steps_stay_under_the_limit():
    """rk2 with dt="auto" and a loose tolerance is capped at stable_dt()."""
    s = cube("R", "positive", dx=0.2)
    s.temperature = 1.0
    r = s.advance(1.0, "auto", integrator="rk2", rtol=0.1, atol=1e-3)
    assert r["last_dt"] <= s.stable_dt() and r["next_dt"] <= s.stable_dt()
    assert s.steps_taken == r["accepted"] >= 1.0 / s.stable_dt()
    with pytest.raises(ValueError, match="dt must be a number, 'auto' or None"):
        s.advance(2.0, "fast")
