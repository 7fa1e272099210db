"""Cost of radiation against convection: a 0.1 m steel cube at 1000 K cooling for 200 s into 300 K,
through convection (alpha = 181 W/(m^2 K), radiation's linearised coefficient 4 eps sigma T^3 at
1000 K) or radiation (emissivity 0.8) on every face, with forward Euler (dt = 0.4 s) and
backward Euler (dt = 20 s).

    python examples/radiation_cost.py [--dx 0.005] [--repeats 3]

Prints the median wall time of each run and the integrator's counters: radiation re-evaluates
its face terms at every stage (explicit) or iterates each implicit step (Newton, refactorising
K every iteration).
"""

import argparse
import time

import numpy as np

import sphheat_core as sh


def run(kind: str, integrator: str, dt: float, dx: float):
    s = sh.Solver.box(lower=(0, 0, 0), upper=(0.1, 0.1, 0.1), dx=dx)
    s.set_material(rho=7800.0, c=500.0, conductivity=20.0)
    if kind == "radiation":
        s.set_radiation("all", emissivity=0.8, ambient=300.0)
    else:
        s.set_convection("all", alpha=181.0, ambient=300.0)
    s.temperature = 1000.0
    s.stable_dt()  # the limit's power iteration outside the timing
    t0 = time.perf_counter()
    s.advance(200.0, dt, integrator=integrator)
    return time.perf_counter() - t0, s.integrator_stats, s.n_particles


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.005)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    rows = []
    for integrator, dt in (("euler", 0.4), ("theta", 20.0)):
        for kind in ("convection", "radiation"):
            runs = [run(kind, integrator, dt, args.dx) for _ in range(args.repeats)]
            wall = float(np.median([r[0] for r in runs]))
            st, n = runs[0][1], runs[0][2]
            rows.append((integrator, kind, wall, st))
            print(f"{integrator:6} {kind:11} N = {n}: median {wall:7.3f} s, {st['steps']} steps, "
                  f"{st['linear_iterations']} BiCGSTAB iterations, {st['nonlinear_iterations']} Newton iterations, "
                  f"{st['factorisations']} factorisations")
    return rows


if __name__ == "__main__":
    main()
