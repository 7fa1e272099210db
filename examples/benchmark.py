"""Wall-time benchmark of the paper case: set-up (neighbours, operators) and forward Euler steps.

For each scheme and thread count, builds the paper's case R cube and times the set-up and
``--steps`` steps, ``--repeats`` times, and prints the medians with the ratio against the first
row (the baseline: first scheme, first thread count, measured in the same run).

Run:  python examples/benchmark.py [--dx 0.05] [--schemes positive paper] [--threads 1 2]
      [--steps 50] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

from sphheat_core.paper import paper_solver


def measure(dx: float, scheme: str, threads: int, steps: int) -> tuple[float, float]:
    t0 = time.perf_counter()
    s = paper_solver("R", dx=dx, threads=threads, scheme=scheme)
    s.stable_dt()  # forces the operator build
    setup = time.perf_counter() - t0
    t1 = time.perf_counter()
    s.advance(t_end=steps * 1e-3, dt=1e-3)
    return setup, (time.perf_counter() - t1) / steps


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--schemes", nargs="+", default=["positive", "paper"], choices=["positive", "paper", "damped"])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    rows = []
    for scheme in args.schemes:
        for th in args.threads:
            runs = [measure(args.dx, scheme, th, args.steps) for _ in range(args.repeats)]
            rows.append({"scheme": scheme, "threads": th, "setup": statistics.median(r[0] for r in runs),
                         "step": statistics.median(r[1] for r in runs)})
    base = rows[0]
    print(f"paper case R, dx = {args.dx}, medians of {args.repeats} runs, {args.steps} steps each")
    print(f"{'scheme':>9} {'threads':>7} {'set-up s':>9} {'ratio':>6} {'step ms':>8} {'ratio':>6}")
    for r in rows:
        print(f"{r['scheme']:>9} {r['threads']:>7} {r['setup']:9.3f} {r['setup'] / base['setup']:6.2f} "
              f"{1e3 * r['step']:8.2f} {r['step'] / base['step']:6.2f}")
    return rows


if __name__ == "__main__":
    main()
