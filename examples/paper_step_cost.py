"""The paper's case R at dx = 0.05 to t = 0.2 under three support / integrator choices: the old
default (fixed support, h = 1.5 dx, forward Euler at the paper's dt = 1e-3), the case files' choice
(compact supports, rkl2 at dt = 1e-3) and compact supports with forward Euler at dt = 2.5e-4
(below their limit gershgorin_dt, about dx^2/6). Prints set-up and stepping, wall and CPU
seconds, and Re1/Re2 at t = 0.2; every configuration twice, interleaved.

Run:  OMP_WAIT_POLICY=passive python examples/paper_step_cost.py [--threads 1] [--dx 0.05]
"""

from __future__ import annotations

import argparse
import time

import sphheat_core as sh
from sphheat_core.paper import paper_solver

CONFIGS = [("fixed", 1e-3, "euler"), ("compact", 1e-3, "rkl2"), ("compact", 2.5e-4, "euler")]


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args(argv)
    rows = []
    for _ in range(args.repeats):
        for support, dt, integrator in CONFIGS:
            t0, c0 = time.perf_counter(), time.process_time()
            s = paper_solver("R", dx=args.dx, support=support, threads=args.threads)
            s.gershgorin_dt()  # builds the operators: part of the set-up
            t1, c1 = time.perf_counter(), time.process_time()
            s.advance(0.2, dt, integrator=integrator)
            t2, c2 = time.perf_counter(), time.process_time()
            re1, re2, _ = sh.error_measures(s.temperature, sh.exact.case_r(s.positions, 0.2))
            r = dict(support=support, dt=dt, integrator=integrator, setup=t1 - t0, setup_cpu=c1 - c0, step=t2 - t1,
                     step_cpu=c2 - c1, re1=re1, re2=re2)
            rows.append(r)
            print(f"{support:<8} {integrator:<6} dt {dt:<8g} set-up {r['setup']:6.2f} s ({r['setup_cpu']:5.2f} cpu) "
                  f"stepping {r['step']:6.2f} s ({r['step_cpu']:5.2f} cpu)  Re1 {100 * re1:.4f} %  Re2 {100 * re2:.4f} %",
                  flush=True)
    return rows


if __name__ == "__main__":
    main()
