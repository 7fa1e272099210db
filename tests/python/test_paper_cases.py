"""The paper's benchmark (METHOD.md, section 3) against the exact solutions.

At the paper's resolution (dx = 0.05, 68,921 particles, dt = 0.001, 200 steps) the run takes a
few seconds, so it is part of the default suite; finer clouds are marked slow.
"""

import numpy as np
import pytest

import sphheat_core as sh
from sphheat_core.paper import PROBES, nearest_particle, paper_solver

TIMES = (0.001, 0.01, 0.05, 0.1, 0.2)


def run(case, dx, dt=1e-3, times=TIMES, type_ii="known"):
    s = paper_solver(case, dx=dx, type_ii=type_ii, scheme="paper")
    exact = sh.exact.case_r if case == "R" else sh.exact.case_n
    probes = {k: nearest_particle(s.positions, p) for k, p in PROBES.items()}
    rows = []
    for t in times:
        s.advance(t_end=t, dt=dt)
        tf = exact(s.positions, t)
        re1, re2, _ = sh.error_measures(s.temperature, tf)
        rows.append((t, re1, re2, {k: (s.temperature[i], tf[i]) for k, i in probes.items()}))
    return rows


def report(case, rows):
    for t, re1, re2, probes in rows:
        cells = "  ".join(f"{k} {v[0]:.5f}/{v[1]:.5f}" for k, v in probes.items())
        print(f"case {case} t={t:<6} Re1={100 * re1:.4f}% Re2={100 * re2:.4f}%  {cells}")


def test_case_r_meets_the_papers_figures():
    """Case R (convection on every face): the paper reports Re1 < 1 % at all times and Re2 at most
    8.4 % (at the start, then falling); the probes may not exceed that pointwise bound either."""
    rows = run("R", 0.05)
    report("R", rows)
    for t, re1, re2, probes in rows:
        assert re1 < 0.01, f"t={t}"
        assert re2 <= 0.084, f"t={t}"
        for name, (tp, tf) in probes.items():
            assert abs(tp - tf) <= 0.084 * abs(tf), f"probe {name} at t={t}"
    assert rows[-1][1] < rows[0][1], "Re1 falls over time, as in the paper's Fig. 4"


def test_case_n_meets_the_papers_figures():
    """Case N (unit flux into every face): the paper reports, against FEM, Re1 <= 0.6 % and Re2
    about 6 %, both falling; from t = 0.01 on we check them against the exact solution."""
    rows = run("N", 0.05)
    report("N", rows)
    for t, re1, re2, probes in rows[1:]:
        assert re1 <= 0.006, f"t={t}"
        assert re2 <= 0.06, f"t={t}"
        for name, (tp, tf) in probes.items():
            assert abs(tp - tf) <= 0.06 * abs(tf), f"probe {name} at t={t}"
    assert rows[-1][1] < rows[1][1] and rows[-1][2] < rows[1][2]


def test_space_convergence_case_r():
    """Refining dx (dt fixed, small) lowers the error at t = 0.1: the log-log slope of Re1 over
    dx = 0.1, 1/15, 0.05 is positive (about 2.3 measured: the scheme is second order inside, the
    boundary rows are first order), and the finest error is bounded."""
    dxs = np.array([0.1, 2.0 / 30.0, 0.05])
    re1 = np.array([run("R", dx, times=(0.1,))[0][1] for dx in dxs])
    order = np.polyfit(np.log(dxs), np.log(re1), 1)[0]
    print("dx", dxs, "Re1 %", 100 * re1, "order", order)
    assert np.all(np.diff(re1) < 0)
    assert order > 1.5  # measured 2.3; first order would already be a regression
    assert re1[-1] < 2.0e-3  # measured 1.47e-3 at dx = 0.05


def test_time_convergence_case_r():
    """Forward Euler is first order in dt: at fixed dx = 0.1, halving dt halves the difference
    from a run with dt = 1.25e-4 (Richardson-style, so the spatial error cancels)."""
    def final(dt):
        s = paper_solver("R", dx=0.1, scheme="paper")
        s.advance(t_end=0.05, dt=dt)
        return s.temperature.copy()
    ref = final(1.25e-4)
    dts = np.array([2e-3, 1e-3, 5e-4])
    err = np.array([np.linalg.norm(final(dt) - ref) for dt in dts])
    # Against a reference with error ~ dt_ref, the observed order is ~log2((2-r)/(1-r)) with
    # r = dt_ref/dt: between 1.0 and 1.2 here for an exactly first-order method.
    order = np.polyfit(np.log(dts), np.log(err), 1)[0]
    print("dt", dts, "error", err, "order", order)
    assert 0.9 < order < 1.3


def test_heat_balance_case_n():
    """With q = 1 on all six faces of area 4, heat enters at the rate 24. The gain of
    sum V_i rho c T_i over [0, 0.1], divided by 0.1, is compared with 24. The paper's uniform
    volumes (dx^3 also for face particles, which stand for dx^3/2) overcount the boundary
    layer's heat capacity, so that balance errs by O(dx); weighting the same temperatures by
    trapezoidal volumes instead isolates the scheme's own balance. Both errors fall with dx."""
    errs_v, errs_trap = [], []
    for dx in (0.2, 0.1, 0.05):
        s = paper_solver("N", dx=dx, scheme="paper")
        trap = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, volumes="trapezoid").volumes
        t0 = s.temperature.copy()
        h0 = s.heat_content()
        s.advance(t_end=0.1, dt=1e-3)
        errs_v.append(abs((s.heat_content() - h0) / 0.1 - 24.0) / 24.0)
        errs_trap.append(abs(trap @ (s.temperature - t0) / 0.1 - 24.0) / 24.0)
    print("relative heat-balance error, scheme volumes:", errs_v, "trapezoid weights:", errs_trap)
    assert errs_v[0] > errs_v[1] > errs_v[2] and errs_trap[0] > errs_trap[1] > errs_trap[2]
    assert errs_v[2] < 0.15  # measured 0.137 at dx = 0.05 (27.28 against 24)
    assert errs_trap[2] < 0.01  # measured 0.0067 (23.84 against 24)


def test_type_ii_all_neighbours_runs_the_paper_case():
    """The type II option 'all' (coupled edge/corner gradients) also meets case R's figures."""
    rows = run("R", 0.05, type_ii="all")
    report("R, type II all", rows)
    for t, re1, re2, _ in rows:
        assert re1 < 0.01 and re2 <= 0.084, f"t={t}"


@pytest.mark.slow
def test_case_r_at_dx_0025_shows_the_growing_corner_modes():
    """At dx = 0.025 (531,441 particles) the paper's scheme meets the paper's figures early on, but
    its growing modes near edges and corners (positive eigenvalues of A) are no longer negligible
    by t = 0.2 (measured: Re2 10 % at t = 0.1 and 67 % at t = 0.2, at the corners). Documented
    here as measured, not hidden: the test asserts the early accuracy and prints the rest."""
    rows = run("R", 0.025, times=(0.001, 0.01, 0.05, 0.1, 0.2))
    report("R dx=0.025", rows)
    for t, re1, re2, _ in rows[:3]:
        assert re1 < 0.01 and re2 <= 0.084, f"t={t}"
