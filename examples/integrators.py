"""Time to accuracy of each integrator on the paper's case R (convection on every face of
[-1, 1]^3, alpha = 1, Ta = 0, T0 = 1, positive scheme).

For each end time and integrator, runs step sizes halving from the largest the integrator accepts
(explicit ones: ``stable_dt()``; rkl2 and theta: ``t_end / 2``) and measures the wall time of
``advance`` and Re1 (paper eq. 17) against the exact solution at ``t_end``. For each target
(Re1 <= 1 %, Re1 <= 0.1 %) it reports the fastest run that reaches it and whose smaller steps all
reach it too (so that a lucky cancellation of time against space error does not count), with
its steps, dt, and the
ratio of its wall time to the baseline: forward Euler at dt = 1e-3 (the paper's), measured in the
same run. Re1 cannot fall below the spatial error of the lattice: a target below it is "not
reached" by every integrator.

Wall times are the median of ``--repeats`` runs (the baseline's too); the products with A
(``rate_evaluations``) are exact and do not depend on the machine's load. ``--factor`` divides dt
between trials (2: halving; 2**0.25 gives a finer grid), ``--max-dt`` caps the first trial.

Run:  python examples/integrators.py [--dx 0.05] [--t-end 0.2 2] [--threads 2] [--min-dt 2e-4]
          [--repeats 3] [--factor 2] [--max-dt 0.125] [--only rkl2]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import sphheat_core as sh
from sphheat_core.paper import paper_solver

INTEGRATORS = [
    ("euler", {}),
    ("rk2", {}),
    ("rkl2", {}),
    ("backward Euler", dict(integrator="theta", theta=1.0)),
    ("Crank-Nicolson", dict(integrator="theta", theta=0.5)),
]
TARGETS = [0.01, 0.001]


def timed_run(s: sh.Solver, t_end: float, dt: float, kw: dict, repeats: int = 1) -> dict:
    walls = []
    for _ in range(repeats):
        s.temperature = 1.0
        s.time = 0.0
        before = dict(s.integrator_stats)
        t0 = time.perf_counter()
        s.advance(t_end, dt, **kw)
        walls.append(time.perf_counter() - t0)
        st = s.integrator_stats
        # The counters run on while the integrator's options stay the same: take this run's share.
        same = before["steps"] <= st["steps"]
        products = st["rate_evaluations"] - (before["rate_evaluations"] if same else 0)
        solves = st["linear_solves"] - (before["linear_solves"] if same else 0)
        iterations = st["linear_iterations"] - (before["linear_iterations"] if same else 0)
    re1, _, _ = sh.error_measures(s.temperature, sh.exact.case_r(s.positions, t_end))
    return dict(dt=dt, steps=int(round(t_end / dt)), wall=float(np.median(walls)), re1=re1, stages=st["stages"],
                iterations=iterations / solves if solves else 0, products=products)


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--t-end", type=float, nargs="+", default=[0.2, 2.0])
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--support", default="fixed", choices=["fixed", "compact"],
                    help="the fixed 2h support (default here: the targets and tables were measured with it)")
    ap.add_argument("--min-dt", type=float, default=2e-4, help="smallest step tried")
    ap.add_argument("--only", nargs="+", default=[n for n, _ in INTEGRATORS], choices=[n for n, _ in INTEGRATORS],
                    help="integrators to run")
    ap.add_argument("--no-baseline", action="store_true", help="skip the forward Euler dt = 1e-3 baseline run")
    ap.add_argument("--repeats", type=int, default=1, help="runs per dt; the wall time is their median")
    ap.add_argument("--factor", type=float, default=2.0, help="dt is divided by this between trials")
    ap.add_argument("--max-dt", type=float, default=0.0, help="largest trial dt (0: the largest accepted)")
    args = ap.parse_args(argv)
    s = paper_solver("R", dx=args.dx, threads=args.threads, support=args.support)
    limit = s.stable_dt()
    print(f"case R, dx = {args.dx}, {s.n_particles} particles, {s.threads} threads, stable_dt = {limit:.4g}")
    rows = []
    for t_end in args.t_end:
        base = dict(wall=float("nan")) if args.no_baseline else timed_run(s, t_end, 1e-3, {}, args.repeats)
        if not args.no_baseline:
            print(f"\nt_end = {t_end}: baseline forward Euler dt = 1e-3: {base['steps']} steps, "
                  f"{base['wall']:.2f} s, Re1 = {100 * base['re1']:.3f} %")
        integrators = [(n, kw) for n, kw in INTEGRATORS if n in args.only]
        runs = {}
        for name, kw in integrators:
            kw = dict(kw) if "integrator" in kw else dict(integrator=name)
            dt = min(limit, t_end) if kw["integrator"] in ("euler", "rk2") else t_end / 2
            if args.max_dt > 0:
                dt = min(dt, args.max_dt)
            runs[name] = []
            while dt >= args.min_dt:
                dt_run = t_end / np.ceil(t_end / dt - 1e-9)
                r = timed_run(s, t_end, dt_run, kw, args.repeats)
                runs[name].append(r)
                print(f"  {name:15s} dt = {dt_run:9.3g}  steps {r['steps']:5d}  stages {r['stages']:3d}  "
                      f"iterations/solve {r['iterations']:5.1f}  products {r['products']:6d}  {r['wall']:7.2f} s  "
                      f"Re1 = {100 * r['re1']:.4f} %", flush=True)
                # Two runs in a row at the finest target: the error is then controlled, not a lucky
                # cancellation of temporal against spatial error.
                if len(runs[name]) >= 2 and max(x["re1"] for x in runs[name][-2:]) <= min(TARGETS):
                    break
                dt /= args.factor
        print(f"\n| t_end | target Re1 | integrator | dt | steps | products with A | wall time (s) | Re1 (%) | ratio to baseline |")
        print("|---|---|---|---|---|---|---|---|---|")
        for target in TARGETS:
            for name, _ in integrators:
                # A dt counts when it and every smaller dt tried reach the target.
                rs = runs[name]
                ok = [r for k, r in enumerate(rs) if all(x["re1"] <= target for x in rs[k:])]
                if not ok:
                    best_re1 = min(r["re1"] for r in runs[name])
                    print(f"| {t_end} | {100 * target:g} % | {name} | - | - | - | not reached (best Re1 {100 * best_re1:.3f} %) | | |")
                    rows.append(dict(t_end=t_end, target=target, integrator=name, reached=False))
                    continue
                r = min(ok, key=lambda r: r["wall"])
                print(f"| {t_end} | {100 * target:g} % | {name} | {r['dt']:.3g} | {r['steps']} | {r['products']} | {r['wall']:.2f} | "
                      f"{100 * r['re1']:.3f} | {r['wall'] / base['wall']:.3f} |")
                rows.append(dict(t_end=t_end, target=target, integrator=name, reached=True, **r,
                                 ratio=r["wall"] / base["wall"]))
    return rows


if __name__ == "__main__":
    main()
