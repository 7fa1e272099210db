"""What each setting costs: case R (the paper's cube cooling by convection, exact solution known)
to t = 0.2, one row per choice of spacing, support, integrator and step, with the set-up and
stepping CPU seconds (process time: steadier than wall time on a shared machine; run it with
OMP_NUM_THREADS=1 for the cost on one core) and Re1, Re2 against the exact solution.

Run:  python examples/settings_costs.py              (dx = 0.1 and 0.05; about 2 minutes)
      python examples/settings_costs.py --dx 0.1     (one spacing; seconds)
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import sphheat_core as sh

T_END = 0.2


def case_r(dx: float, support: str = "compact") -> tuple[sh.Solver, float]:
    t0 = time.process_time()
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, support=support)
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    s.temperature = np.ones(s.n_particles)
    s.gershgorin_dt()  # assembles the operator: part of the set-up
    return s, time.process_time() - t0


def row(label: str, dx: float, support: str, integrator: str, dt, **kw) -> dict:
    s, setup = case_r(dx, support)
    if dt == "gershgorin":
        dt = s.gershgorin_dt()
    elif dt == "stable":
        dt = s.stable_dt()
    t0 = time.process_time()
    out = s.advance(t_end=T_END, dt=dt, integrator=integrator, **kw)
    wall = time.process_time() - t0
    re1, re2, _ = sh.error_measures(s.temperature, sh.exact.case_r(s.positions, s.time))
    r = {"label": label, "dx": dx, "n": s.n_particles, "support": support, "integrator": integrator,
         "dt": dt if not isinstance(dt, str) else dt, "steps": s.steps_taken, "setup": setup, "wall": wall,
         "re1": re1, "re2": re2, "out": out}
    dts = f"{dt:.3g}" if not isinstance(dt, str) else dt
    print(f"{label:<34} {dx:5.3g} {s.n_particles:>7} {support:>8} {integrator:>6} {dts:>9} {s.steps_taken:>5} "
          f"{setup:8.3f} {wall:8.3f} {100 * re1:8.4f} {100 * re2:8.4f}", flush=True)
    return r


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.1, 0.05])
    args = ap.parse_args(argv)
    print(f"case R to t = {T_END}; threads {sh.default_thread_count()}; CPU seconds; "
          f"load average {os.getloadavg()[0]:.1f}")
    print(f"{'choice':<34} {'dx':>5} {'N':>7} {'support':>8} {'integ':>6} {'dt':>9} {'steps':>5} "
          f"{'setup':>8} {'stepping':>8} {'Re1 %':>8} {'Re2 %':>8}")
    rows = []
    for dx in args.dx:
        rows.append(row("euler at gershgorin_dt (default)", dx, "compact", "euler", "gershgorin"))
        rows.append(row("fixed 2h support, euler", dx, "fixed", "euler", "gershgorin"))
        rows.append(row("rk2 at stable_dt", dx, "compact", "rk2", "stable"))
        for dt in (0.01, 0.04):
            rows.append(row(f"rkl2, dt = {dt:g}", dx, "compact", "rkl2", dt))
        rows.append(row("backward Euler, dt = 0.01", dx, "compact", "theta", 0.01, theta=1.0))
        rows.append(row("Crank-Nicolson, dt = 0.01", dx, "compact", "theta", 0.01, theta=0.5))
        rows.append(row("rkl2, dt = auto (rtol 1e-3)", dx, "compact", "rkl2", "auto"))
    return rows


if __name__ == "__main__":
    main()
