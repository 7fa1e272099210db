"""The paper's benchmark: a cube cooling by convection (case R) and heated by flux (case N).

Solves ``rho c dT/dt = div(lambda grad T)`` on the cube ``[-1, 1]^3`` with ``rho = c = lambda = 1``,
``Q = 0`` and ``T(0) = 1``, on the paper's lattice (``dx = 0.05``, 68,921 particles, ``h = 1.5 dx`` for the paper's
scheme; ``h = dx`` by default for the positive scheme with compact supports,
forward Euler with ``dt = 0.001`` to ``t = 0.2``):

- case R: convection ``lambda dT/dn = alpha (Ta - T)``, ``alpha = 1``, ``Ta = 0`` on every face;
  exact solution ``theta(x) theta(y) theta(z)`` (METHOD.md);
- case N: flux ``lambda dT/dn = 1`` into every face; exact ``1 + u(x) + u(y) + u(z)``.

Prints, per case, ``Re1`` and ``Re2`` (paper eq. 17) against the exact solution at
t = 0.001, 0.01, 0.05, 0.1, 0.2 and the temperatures at the probes A (0,0,0), B (0.5,0.5,0.5),
C (1,1,1), with the set-up and stepping wall times; writes ``errors_<case>.csv``,
``probes_<case>.csv`` and, when matplotlib is installed, ``probes_<case>.png`` (paper Figs. 2, 5)
and ``errors_<case>.png`` (Figs. 4, 6) into ``--out``.

Run:  python examples/paper_cases.py [--dx 0.05] [--cases R N] [--type-ii known] [--out results]
      [--support compact|fixed] [--integrator euler|rk2|rkl2|theta]
The positive scheme's default compact supports step with rkl2 at the paper's dt (their forward
Euler limit is about dx^2/6 = 4e-4 at dx = 0.05); ``--support fixed --integrator euler`` gives the
earlier h = 1.5 dx figures.
Expected at the paper's resolution: case R Re1 0.73 % -> 0.09 %, Re2 7.2 % -> 3.7 %;
case N Re1 0.76 % -> 0.20 %, Re2 6.4 % -> 1.2 % (t = 0.001 -> 0.2).
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

import sphheat_core as sh
from sphheat_core.paper import PROBES, nearest_particle, paper_solver

TABLE_TIMES = (0.001, 0.01, 0.05, 0.1, 0.2)


def run_case(case: str, dx: float, dt: float, t_end: float, type_ii: str, every: int = 5,
             scheme: str = "positive", support: str = "compact", integrator: str = "rkl2") -> dict:
    """Run one paper case; return the histories of errors and probe values."""
    t0 = time.perf_counter()
    s = paper_solver(case, dx=dx, type_ii=type_ii, scheme=scheme, support=support)
    stable = s.stable_dt()  # builds the operators: part of the set-up
    setup = time.perf_counter() - t0
    exact = sh.exact.case_r if case == "R" else sh.exact.case_n
    x = s.positions
    probe_ids = {name: nearest_particle(x, p) for name, p in PROBES.items()}
    times = sorted(set(np.round(np.arange(every, int(round(t_end / dt)) + 1, every) * dt, 12)) | set(
        t for t in TABLE_TIMES if t <= t_end + 1e-12))
    rows, stepping = [], 0.0
    for t in times:
        ts = time.perf_counter()
        s.advance(t_end=t, dt=dt, integrator=integrator)
        stepping += time.perf_counter() - ts
        tf = exact(x, t)
        re1, re2, at = sh.error_measures(s.temperature, tf)
        row = {"t": t, "Re1": re1, "Re2": re2, "Re2_at": at}
        for name, i in probe_ids.items():
            row[f"T_{name}"] = s.temperature[i]
            row[f"exact_{name}"] = tf[i]
        rows.append(row)
    return {"case": case, "n": s.n_particles, "dx": dx, "dt": dt, "stable_dt": stable, "rows": rows,
            "integrator": integrator, "support": support,
            "setup": setup, "stepping": stepping, "steps": s.steps_taken, "threads": s.threads}


def print_table(r: dict) -> None:
    print(f"\ncase {r['case']}: {r['n']} particles, dx = {r['dx']}, dt = {r['dt']} "
          f"(stable limit {r['stable_dt']:.4g}), {r['integrator']}, {r['support']} supports, {r['threads']} threads")
    print(f"{'t':>7} {'Re1 %':>8} {'Re2 %':>8} " + " ".join(f"{'T_' + p:>9} {'exact':>9}" for p in PROBES))
    for row in r["rows"]:
        if not any(abs(row["t"] - t) < 1e-12 for t in TABLE_TIMES):
            continue
        probes = " ".join(f"{row['T_' + p]:9.5f} {row['exact_' + p]:9.5f}" for p in PROBES)
        print(f"{row['t']:7.3f} {100 * row['Re1']:8.4f} {100 * row['Re2']:8.4f} {probes}")
    print(f"set-up {r['setup']:.2f} s, stepping {r['stepping']:.2f} s for {r['steps']} steps "
          f"({1e3 * r['stepping'] / r['steps']:.1f} ms per step)")


def write_outputs(r: dict, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    keys = list(r["rows"][0].keys())
    with open(out / f"errors_{r['case']}.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for row in r["rows"]:
            w.writerow([row[k] for k in keys])
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib not installed: no plots; pip install .[plot])")
        return
    t = np.array([row["t"] for row in r["rows"]])
    fig, ax = plt.subplots(figsize=(6, 4))
    for p, colour in zip(PROBES, ("C0", "C1", "C2")):
        ax.plot(t, [row["T_" + p] for row in r["rows"]], "o", ms=3, color=colour, label=f"{p} particles")
        ax.plot(t, [row["exact_" + p] for row in r["rows"]], "-", color=colour, label=f"{p} exact")
    ax.set_xlabel("t")
    ax.set_ylabel("T")
    ax.set_title(f"case {r['case']}: probe temperatures (dx = {r['dx']})")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / f"probes_{r['case']}.png", dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.semilogy(t, [100 * row["Re1"] for row in r["rows"]], label="Re1")
    ax.semilogy(t, [100 * row["Re2"] for row in r["rows"]], label="Re2")
    ax.set_xlabel("t")
    ax.set_ylabel("relative error, %")
    ax.set_title(f"case {r['case']}: errors against the exact solution (dx = {r['dx']})")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / f"errors_{r['case']}.png", dpi=120)
    plt.close(fig)


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--t-end", type=float, default=0.2)
    ap.add_argument("--cases", nargs="+", default=["R", "N"], choices=["R", "N"])
    ap.add_argument("--type-ii", default="known", choices=["known", "all"])
    ap.add_argument("--scheme", default="positive", choices=["positive", "paper", "damped"])
    ap.add_argument("--support", default="compact", choices=["compact", "fixed"])
    ap.add_argument("--integrator", default=None, choices=["euler", "rk2", "rkl2", "theta"],
                    help="default: rkl2 for the positive scheme with compact supports (as in "
                         "examples/cases/paper_r.toml: the paper's dt = 1e-3 is above their Euler limit), else euler")
    ap.add_argument("--out", type=Path, default=Path("results"))
    args = ap.parse_args(argv)
    results = []
    for case in args.cases:
        integrator = args.integrator or ("rkl2" if args.scheme == "positive" and args.support == "compact" else "euler")
        r = run_case(case, args.dx, args.dt, args.t_end, args.type_ii, scheme=args.scheme, support=args.support,
                     integrator=integrator)
        print_table(r)
        write_outputs(r, args.out)
        results.append(r)
    return results


if __name__ == "__main__":
    main()
