"""The cost of boundary data that vary in time: case R (convection alpha = 1, Ta = 0 on every face
of [-1, 1]^3, T0 = 1, positive scheme) stepped with alpha given as a scalar and as a constant
table [(0, 1), (10, 1)]. Both give the same temperatures bit for bit (checked here); the table
attaches a forcing that re-evaluates the boundary terms at every stage, which is what is timed.

Run:  python examples/varying_data_cost.py [--dx 0.1] [--repeats 5] [--threads 1]
Prints the median wall time of advance() to t = 0.2 for each integrator and form of alpha.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import sphheat_core as sh


def solver(dx: float, threads: int, table: bool) -> sh.Solver:
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, threads=threads)
    s.set_convection("all", alpha=[(0.0, 1.0), (10.0, 1.0)] if table else 1.0, ambient=0.0)
    return s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.1)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--t-end", type=float, default=0.2)
    a = ap.parse_args()
    for name, kw, dt in [("euler", {}, None), ("theta", dict(theta=1.0), 0.02)]:
        out = {}
        for table in (False, True):
            s = solver(a.dx, a.threads, table)
            step = 0.5 * s.stable_dt() if dt is None else dt
            times = []
            for _ in range(a.repeats):
                s.temperature = 1.0
                s.time = 0.0
                t0 = time.perf_counter()
                s.advance(a.t_end, step, integrator=name, **kw)
                times.append(time.perf_counter() - t0)
            out[table] = s.temperature.copy()
            steps = s.integrator_stats["steps"] // a.repeats
            print(f"{name:6s} alpha {'table ' if table else 'scalar'}: median {np.median(times):.3f} s "
                  f"({steps} steps of {step:.3g}, {s.n_particles} particles)")
        assert np.array_equal(out[False], out[True]), "a constant table must equal its scalar bit for bit"


if __name__ == "__main__":
    main()
