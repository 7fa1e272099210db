"""What each setting costs: case R (the paper's cube cooling by convection, exact solution known)
to t = 0.2, one row per choice of spacing, support, integrator and step, with the set-up and
stepping CPU seconds (process time: steadier than wall time on a shared machine; run it with
OMP_NUM_THREADS=1 for the cost on one core) and Re1, Re2 against the exact solution.

Run:  python examples/settings_costs.py              (dx = 0.1 and 0.05; about 2 minutes)
      python examples/settings_costs.py --dx 0.1     (one spacing; seconds)
      python examples/settings_costs.py --heat-sink 1 0.5   (the heat sink of examples/heat_sink at
          dx = 1 and 0.5 mm, compact and fixed supports: set-up, explicit limit, step, steady solves)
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


def heat_sink(dx_mm: float, support: str) -> dict:
    """The heat sink (24 W in through the base, convection alpha = 100 to 20 C elsewhere): CPU
    seconds of the set-up, of 200 forward Euler steps at gershgorin_dt, and of the steady solve
    from 20 C with each linear solver."""
    import sys
    import tempfile
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from heat_sink import make_heat_sink

    stl = make_heat_sink.write(Path(tempfile.mkdtemp()) / "heat_sink.stl")
    t0 = time.process_time()
    s = sh.Solver.from_surface(str(stl), dx=dx_mm * 1e-3, scale=1e-3, support=support)
    s.set_material(rho=2700.0, c=900.0, conductivity=200.0)
    s.set_flux("base", q=2.0e4)
    s.set_convection([p for p in s.patch_names if p.startswith("fins")], alpha=100.0, ambient=20.0)
    s.temperature = np.full(s.n_particles, 20.0)
    dt = s.gershgorin_dt()
    t1 = time.process_time()
    s.advance(t_end=200 * dt, dt=dt)
    t2 = time.process_time()
    res = {}
    for solver in ("direct", "bicgstab"):
        s.temperature = np.full(s.n_particles, 20.0)
        t3 = time.process_time()
        try:
            s.solve_steady(linear_solver=solver)
            res[solver] = f"{time.process_time() - t3:.2f} s (mean T {s.temperature.mean():.3f})"
        except (ValueError, RuntimeError) as e:
            res[solver] = f"failed after {time.process_time() - t3:.2f} s: {str(e)[:120]}"
    print(f"dx {dx_mm} mm {support}: N {s.n_particles}, setup {t1 - t0:.2f} s, gershgorin_dt {dt:.3g} s, "
          f"step {(t2 - t1) / 200 * 1e3:.3f} ms, steady direct {res['direct']}, bicgstab {res['bicgstab']}", flush=True)
    return {"dx_mm": dx_mm, "support": support, "n": s.n_particles, "setup": t1 - t0, "dt": dt,
            "step": (t2 - t1) / 200, **res}


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.1, 0.05])
    ap.add_argument("--heat-sink", type=float, nargs="+", default=None, metavar="DX_MM",
                    help="instead of case R: the heat sink at these spacings (mm)")
    args = ap.parse_args(argv)
    if args.heat_sink:
        print(f"heat sink; threads {sh.default_thread_count()}; CPU seconds; load average {os.getloadavg()[0]:.1f}")
        return [heat_sink(dx, support) for dx in args.heat_sink for support in ("compact", "fixed")]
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
