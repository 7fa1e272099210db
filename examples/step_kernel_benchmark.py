"""The explicit step alone, against the memory bandwidth: fused kernel, float32 storage, and
(optionally) an older build of sphheat, all in one run.

Case R's operator (the cube [-1, 1]^3, rho = c = lambda = 1, convection alpha = 1, Ta = 0 on every
face), positive scheme, compact supports, h = dx, on two bodies: the lattice and the jittered cube
(every coordinate not on a face moved by up to 0.2 dx, fixed seed), where no row repeats.

Each configuration (body x storage x build) lives in its own child process, which builds its
solver once and then steps on command. The parent runs rounds: in each round every child steps
``--steps`` forward Euler steps at ``gershgorin_dt`` in turn, and the triad
(``triad_bandwidth``) is measured once, so that the load of other jobs falls on all alike. The
table gives medians over the rounds.

``GB/s`` counts the bytes a step cannot avoid, as ``examples/benchmark.py`` does: 12 B a non-zero
(8 B value, 4 B column), 4 B a row offset, 24 B a particle (T read and written, b read). The
float32 rows also give ``own GB/s``, from the bytes they do need: 8 B a non-zero (4 B value,
4 B column), 4 B a row offset, 8 B a row sum and the same 24 B a particle.

Before the timing, every child runs 20 steps of euler, rk2 and rkl2 from T = 1 and the parent
compares the final fields: float64 against the older build (``--old``: expected identical bits),
float32 against float64 (the float rounding), and 1 against 2 threads.

Run:  python examples/step_kernel_benchmark.py [--old SITE_DIR] [--dx 0.05] [--rounds 9] [--threads 2]
      [--skip-check]
      (SITE_DIR: an older sphheat_core installed with ``pip install --target SITE_DIR``)
      python examples/step_kernel_benchmark.py --dx 0.2 --rounds 2 --steps 5   (quick)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

BOX = dict(lower=(-1.0, -1.0, -1.0), upper=(1.0, 1.0, 1.0))


def jittered_solver(sh, dx, threads, options, jitter=0.2, seed=7):
    """The lattice with every coordinate not on a face moved by up to jitter dx (examples/benchmark.py's)."""
    b = sh.Solver.box(**BOX, dx=dx, h_over_dx=1.0, threads=threads)
    p, patch, normal = b.boundary_membership
    x = b.positions.copy()
    step = np.random.default_rng(seed).uniform(-jitter * dx, jitter * dx, x.shape)
    step[np.abs(np.abs(x) - 1.0) < 1e-12] = 0.0
    return sh.Solver(x + step, b.volumes, b.h, p, patch, normal, b.patch_names, threads=threads, **options)


def child(spec: dict) -> None:
    """Builds one solver, then answers commands on stdin, one JSON line each."""
    import sphheat_core as sh
    options = dict(support="compact")
    if spec["storage"] != "old":
        options["storage"] = spec["storage"]

    def build(threads):
        if spec["body"] == "jittered":
            s = jittered_solver(sh, spec["dx"], threads, options)
        else:
            s = sh.Solver.box(**BOX, dx=spec["dx"], h_over_dx=1.0, threads=threads, **options)
        s.set_convection("all", alpha=1.0, ambient=0.0)
        s.temperature = np.ones(s.n_particles)
        return s

    s = build(spec["threads"])
    dt = s.gershgorin_dt()
    a, _ = s.semi_discrete_operator()
    print(json.dumps(dict(n=s.n_particles, nnz=int(a.nnz), dt=dt)), flush=True)
    for line in sys.stdin:
        cmd = json.loads(line)
        if cmd["do"] == "check":
            fields = {}
            for threads in (1, 2):
                for integrator in ("euler", "rk2", "rkl2"):
                    c = build(threads)
                    # rkl2 at 4x the Euler limit takes several stages a step.
                    step = dt * (4.0 if integrator == "rkl2" else 1.0)
                    c.advance(cmd["steps"] * step, step, integrator=integrator)
                    fields[f"{integrator}/{threads}"] = c.temperature.tolist()
            print(json.dumps(fields), flush=True)
        elif cmd["do"] == "step":
            t0 = time.perf_counter()
            c0 = time.process_time()
            s.advance(s.time + cmd["steps"] * dt, dt)
            wall = (time.perf_counter() - t0) / cmd["steps"]
            cpu = (time.process_time() - c0) / cmd["steps"]
            print(json.dumps(dict(wall=wall, cpu=cpu)), flush=True)
        else:
            return


class Child:
    def __init__(self, spec: dict, old: str | None):
        env = dict(os.environ, OMP_WAIT_POLICY="passive")
        if spec["storage"] == "old":
            env["PYTHONPATH"] = old + os.pathsep + env.get("PYTHONPATH", "")
        self.spec = spec
        self.p = subprocess.Popen([sys.executable, __file__, "--child", json.dumps(spec)], stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE, text=True, env=env)
        self.info = self.ask(None)

    def ask(self, cmd):
        if cmd is not None:
            self.p.stdin.write(json.dumps(cmd) + "\n")
            self.p.stdin.flush()
        line = self.p.stdout.readline()
        if not line:
            raise RuntimeError(f"child {self.spec} ended")
        return json.loads(line)

    def close(self):
        self.p.stdin.write(json.dumps(dict(do="quit")) + "\n")
        self.p.stdin.close()
        self.p.wait()
        self.p.stdout.close()


def step_bytes(n, nnz, storage):
    if storage == "float32":
        return 8.0 * nnz + 4.0 * (n + 1) + 8.0 * n + 24.0 * n
    return 12.0 * nnz + 4.0 * (n + 1) + 24.0 * n


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--steps", type=int, default=100, help="steps a child takes each round")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--old", default=None, help="site dir of an older sphheat_core (pip install --target)")
    ap.add_argument("--triad-n", type=int, default=1 << 24)
    ap.add_argument("--skip-check", action="store_true", help="time only (no comparison of the fields)")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(json.loads(args.child))
        return {}
    from sphheat_core import _core
    storages = (["old"] if args.old else []) + ["float64", "float32"]
    specs = [dict(body=b, storage=st, dx=args.dx, threads=args.threads) for b in ("lattice", "jittered") for st in storages]
    load = os.getloadavg()[0]
    children = [Child(sp, args.old) for sp in specs]
    # Same results: 20 steps of each integrator from T = 1.
    checks = {}
    fields = {} if args.skip_check else {(c.spec["body"], c.spec["storage"]): c.ask(dict(do="check", steps=20))
                                         for c in children}
    for body in ("lattice", "jittered") if fields else ():
        f64 = fields[(body, "float64")]
        for key in f64:
            integ, threads = key.split("/")
            ref = np.asarray(f64[key])
            row = checks.setdefault((body, integ), {})
            if threads == "1":
                row["threads 1 vs 2 (f64)"] = float(np.max(np.abs(ref - np.asarray(f64[f"{integ}/2"]))))
                row["threads 1 vs 2 (f32)"] = float(np.max(np.abs(np.asarray(fields[(body, "float32")][key]) -
                                                              np.asarray(fields[(body, "float32")][f"{integ}/2"]))))
                row["f32 - f64"] = float(np.max(np.abs(np.asarray(fields[(body, "float32")][key]) - ref)))
                if args.old:
                    row["new - old"] = float(np.max(np.abs(np.asarray(fields[(body, "old")][key]) - ref)))
    # Timing rounds.
    times = {id(c): [] for c in children}
    cpus = {id(c): [] for c in children}
    triads = []
    for r in range(args.rounds):
        triads.append(_core.triad_bandwidth(n=args.triad_n, repeats=5, threads=args.threads))
        # Each round starts at the next child, so that no configuration always follows the triad.
        for c in children[r % len(children):] + children[:r % len(children)]:
            r = c.ask(dict(do="step", steps=args.steps))
            times[id(c)].append(r["wall"])
            cpus[id(c)].append(r["cpu"])
    for c in children:
        c.close()
    triad = statistics.median(triads)
    print(f"step alone: case R operator, compact supports, h = dx, dx = {args.dx:g}; {args.threads} threads; "
          f"medians of {args.rounds} rounds of {args.steps} Euler steps; triad {triad:.1f} GB/s "
          f"(rounds {min(triads):.1f}-{max(triads):.1f}); load average at start {load:.1f}")
    print(f"{'body':9} {'build/storage':14} {'N':>8} {'nnz/row':>7} {'step ms':>8} {'cpu ms':>7} "
          f"{'GB/s':>6} {'% triad':>7} {'own GB/s':>8} {'vs f64':>6}")
    rows = []
    for c in children:
        sp, info = c.spec, c.info
        step = statistics.median(times[id(c)])
        gbs = step_bytes(info["n"], info["nnz"], "float64") / step * 1e-9
        own = step_bytes(info["n"], info["nnz"], sp["storage"]) / step * 1e-9
        rows.append(dict(body=sp["body"], storage=sp["storage"], n=info["n"], nnz=info["nnz"], step=step,
                         cpu=statistics.median(cpus[id(c)]), gbs=gbs, own=own, triad=triad, all=times[id(c)]))
    for r in rows:
        ref = next(q for q in rows if q["body"] == r["body"] and q["storage"] == "float64")
        name = "main (old)" if r["storage"] == "old" else r["storage"]
        print(f"{r['body']:9} {name:14} {r['n']:8,d} {r['nnz'] / r['n']:7.1f} {1e3 * r['step']:8.3f} "
              f"{1e3 * r['cpu']:7.3f} {r['gbs']:6.1f} {100 * r['gbs'] / triad:7.1f} {r['own']:8.1f} "
              f"{r['step'] / ref['step']:6.2f}")
    print("largest field differences after 20 steps from T = 1 (K):")
    for (body, integ), row in checks.items():
        print(f"  {body:9} {integ:6} " + "  ".join(f"{k}: {v:.3g}" for k, v in row.items()))
    return dict(rows=rows, checks={f"{b}/{i}": v for (b, i), v in checks.items()}, triad=triad, load=load)


if __name__ == "__main__":
    main()
