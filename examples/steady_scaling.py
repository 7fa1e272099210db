"""Cost of the default steady solve (linear_solver="auto", tol = 1e-12 backward error) as the
cloud grows: NAFEMS T4 (tests/python/test_nafems_t4.py) at four spacings, and the paper's cube
(convection alpha = 1 to 0 on every face, source Q = 1) at three.

Run:  OMP_NUM_THREADS=1 python examples/steady_scaling.py   (docs/guide/time-stepping.md)
"""
import time

import numpy as np

import sphheat_core as sh
from sphheat_core.paper import paper_solver


def report(name, s):
    s.gershgorin_dt()  # builds the operators, so that the time below is the solve's alone
    t = time.perf_counter()
    r = s.solve_steady()
    el = time.perf_counter() - t
    print(f"  {name} n={s.n_particles} {r['linear_solver']} it={r['iterations']} omega={r['residual']:.2e} solve {el:.2f} s",
          flush=True)
    return s


print("NAFEMS T4 slab (target 18.25 at (0.6, 0.2)):")
for dx in [0.05, 0.025, 0.0125, 0.00625]:
    s = sh.Solver.box(lower=(0, 0, 0), upper=(0.6, 1.0, 4 * dx), dx=dx)
    s.set_material(rho=1.0, c=1.0, conductivity=52.0)
    s.set_temperature("y-", 100.0)
    s.set_convection(["x+", "y+"], alpha=750.0, ambient=0.0)
    report(f"dx={dx}", s)
    i = int(np.argmin(np.linalg.norm(s.positions - [0.6, 0.2, 2 * dx], axis=1)))
    print(f"    T = {s.temperature[i]:.4f} ({100 * (s.temperature[i] - 18.25) / 18.25:+.3f} %)")
print("paper cube, convection on every face, Q = 1:")
for dx in [0.1, 0.05, 0.025]:
    s = paper_solver("R", dx=dx)
    s.set_source(1.0)
    report(f"dx={dx}", s)
