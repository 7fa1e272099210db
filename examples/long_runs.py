"""Long runs of the paper's case R: Re1 and Re2 against the exact solution over time, per scheme.

    python examples/long_runs.py --dx 0.05 --t-end 2 --dt 1e-3 --schemes positive paper
    python examples/long_runs.py --dx 0.025 --t-end 0.5 --dt 2.5e-4 --schemes positive paper
    python examples/long_runs.py --dx 0.05 --t-end 2 --dt 0 --schemes positive   (dt 0: each scheme's own
        provable step, gershgorin_dt() for the positive scheme, stable_dt() for the others)

Prints one row per sample time and writes ``long_runs_dx<dx>.csv`` (and a figure with --plot).
A scheme whose temperatures stop being finite is reported from that time on as 'blown up'.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

import sphheat_core as sh
from sphheat_core.paper import paper_solver


def run(scheme: str, dx: float, dt: float, t_end: float, samples: int) -> list[tuple[float, float, float]]:
    t0 = time.perf_counter()
    s = paper_solver("R", dx=dx, scheme=scheme)
    stable = s.stable_dt()
    if dt <= 0:
        dt = s.gershgorin_dt() if scheme == "positive" else stable
    print(f"# {scheme}: {s.n_particles} particles, dx {dx}, dt {dt} (stable limit {stable:.4g}), "
          f"set-up {time.perf_counter() - t0:.1f} s", flush=True)
    rows = []
    for t in np.linspace(t_end / samples, t_end, samples):
        try:
            s.advance(t_end=float(t), dt=dt)
        except RuntimeError as e:  # non-finite temperatures: the scheme blew up
            print(f"# {scheme}: {e}", flush=True)
            break
        re1, re2, _ = sh.error_measures(s.temperature, sh.exact.case_r(s.positions, float(t)))
        rows.append((float(t), re1, re2))
        print(f"{scheme:>9} t = {t:7.4f}  Re1 {100 * re1:10.4g} %  Re2 {100 * re2:10.4g} %", flush=True)
    return rows


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--schemes", nargs="+", default=["positive", "paper"], choices=["positive", "paper", "damped"])
    ap.add_argument("--out", type=Path, default=Path("results"))
    ap.add_argument("--plot", action="store_true", help="also write long_runs_dx<dx>.png (needs matplotlib)")
    args = ap.parse_args(argv)
    results = {sc: run(sc, args.dx, args.dt, args.t_end, args.samples) for sc in args.schemes}
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"long_runs_dx{args.dx:g}.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scheme", "t", "Re1", "Re2"])
        for sc, rows in results.items():
            w.writerows([sc, *r] for r in rows)
    print(f"wrote {path}")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(10, 4))
        for sc, rows in results.items():
            if rows:
                t, r1, r2 = np.array(rows).T
                ax[0].semilogy(t, 100 * r1, "o-", label=sc)
                ax[1].semilogy(t, 100 * r2, "o-", label=sc)
        for a, name in zip(ax, ["Re1 %", "Re2 %"]):
            a.set_xlabel("t")
            a.set_ylabel(name)
            a.grid(True, which="both", alpha=0.3)
            a.legend()
        fig.suptitle(f"case R, dx = {args.dx:g}, dt = {args.dt:g}")
        fig.tight_layout()
        fig.savefig(args.out / f"long_runs_dx{args.dx:g}.png", dpi=120)
    return results


if __name__ == "__main__":
    main()
