"""The explicit step alone, against the memory bandwidth: fused kernel, float32 storage, and
(optionally) an older build of sphheat, all in one run.

Case R's operator (the cube [-1, 1]^3, rho = c = lambda = 1, convection alpha = 1, Ta = 0 on every
face), positive scheme, compact supports, h = dx, on two bodies: the lattice and the jittered cube
(every coordinate not on a face moved by up to 0.2 dx, fixed seed), where no row repeats.

Each configuration (body x storage x build x thread count) lives in its own child process, which
builds its solver once and then steps on command. The parent runs rounds: in each round every
child steps ``--steps`` forward Euler steps at ``gershgorin_dt`` in turn, and the triads are
measured once, so that the load of other jobs falls on all alike. The table gives medians over
the rounds.

Two triads (``triad_bandwidth``, a_i = b_i + s c_i, 24 B an element), measured with the same
thread counts: ``DRAM``, on arrays of ``--triad-n`` doubles each (3 x 128 MB by default, far beyond
the 48 MB L3: a memory figure), and ``same size``, on arrays whose 24 B an element add up to the
step's own bytes (below), so that the triad and the step stream the same volume from the same
level of the memory hierarchy. At dx = 0.05 a step's bytes (6-15 MB) fit in the L3; at
dx = 0.025 (0.53 M particles, 52-120 MB) they do not.

``% triad`` is against the DRAM triad (the issue's figure), ``% same`` against the same-size one.
``GB/s`` counts the bytes a step cannot avoid, as ``examples/benchmark.py`` does: 12 B a non-zero
(8 B value, 4 B column), 4 B a row offset, 24 B a particle (T read and written, b read). The
float32 rows also give ``own GB/s``, from the bytes they do need: 8 B a non-zero (4 B value,
4 B column), 4 B a row offset, 8 B a row sum and the same 24 B a particle.

Before the timing, every child of the first thread count runs 20 steps of euler, rk2 and rkl2
from T = 1 on 1 and on 2 threads, and the parent compares the final fields: float64 against the
older build (``--old``: expected identical bits), float32 against float64 (the float rounding),
and 1 against 2 threads.

``--fresh K`` instead starts K fresh processes per configuration, one after another and
alternating between configurations, each of which builds its solver, steps 20 steps, times
7 x ``--steps`` steps and reports the median and its ``AnonHugePages``: the process-to-process
spread. ``--thp`` runs each configuration two ways: ``4 KB`` (as a user's process runs: THP is
``madvise`` on this machine and nothing asks for huge pages) and ``malloc``
(``GLIBC_TUNABLES=glibc.malloc.hugetlb=1``: malloc asks for transparent huge pages on every large
block it maps, A and the vectors included).

Run:  python examples/step_kernel_benchmark.py [--old SITE_DIR] [--dx 0.05] [--rounds 9] [--threads 1 2]
      [--bodies lattice jittered] [--storages float64 float32] [--skip-check]
      (SITE_DIR: an older sphheat_core installed with ``pip install --target SITE_DIR``)
      python examples/step_kernel_benchmark.py --fresh 10 --thp --bodies jittered --storages float64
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
    if spec["body"] == "triad":
        # The triads, in a child like the steps (same OpenMP wait policy, same module).
        print(json.dumps({}), flush=True)
        for line in sys.stdin:
            cmd = json.loads(line)
            if cmd["do"] != "triad":
                return
            print(json.dumps(dict(gbs=sh._core.triad_bandwidth(n=cmd["n"], repeats=cmd["repeats"], threads=cmd["threads"]))),
                  flush=True)
        return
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
        elif cmd["do"] == "fresh":
            s.advance(s.time + 20 * dt, dt)
            walls, cpus = [], []
            for _ in range(7):
                t0 = time.perf_counter()
                c0 = time.process_time()
                s.advance(s.time + cmd["steps"] * dt, dt)
                walls.append((time.perf_counter() - t0) / cmd["steps"])
                cpus.append((time.process_time() - c0) / cmd["steps"])
            huge = -1
            with open("/proc/self/smaps_rollup") as f:
                for line in f:
                    if line.startswith("AnonHugePages:"):
                        huge = int(line.split()[1])
            print(json.dumps(dict(wall=statistics.median(walls), cpu=statistics.median(cpus), huge_kb=huge)), flush=True)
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
    def __init__(self, spec: dict, old: str | None, pages: str = "4 KB"):
        env = dict(os.environ, OMP_WAIT_POLICY="passive")
        if pages == "malloc":
            env["GLIBC_TUNABLES"] = "glibc.malloc.hugetlb=1"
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


def fresh(args, specs) -> dict:
    """K fresh processes a configuration, alternating: the process-to-process spread."""
    modes = ["4 KB", "malloc"] if args.thp else ["4 KB"]
    runs = {(i, mode): [] for i in range(len(specs)) for mode in modes}
    load = os.getloadavg()[0]
    for _ in range(args.fresh):
        for i, sp in enumerate(specs):
            for mode in modes:
                c = Child(sp, args.old, mode)
                r = c.ask(dict(do="fresh", steps=args.steps))
                r["load"] = os.getloadavg()[0]
                c.close()
                runs[(i, mode)].append(r)
    print(f"process-to-process spread: {args.fresh} fresh processes a configuration, each the median of 7 x "
          f"{args.steps} Euler steps after 20; dx = {args.dx:g}; load average {load:.1f} at the start, "
          f"{min(r['load'] for v in runs.values() for r in v):.1f}-{max(r['load'] for v in runs.values() for r in v):.1f} between processes")
    print(f"{'body':9} {'storage':8} {'thr':>3} {'pages':>7} {'median ms':>9} {'min ms':>7} {'max ms':>7} {'cpu med':>7} "
          f"{'huge MB':>7}  every process (ms)")
    out = []
    for (i, mode), v in runs.items():
        sp = specs[i]
        w = [1e3 * r["wall"] for r in v]
        c = [1e3 * r["cpu"] for r in v]
        huge = statistics.median(r["huge_kb"] for r in v) / 1024.0
        print(f"{sp['body']:9} {sp['storage']:8} {sp['threads']:3d} {mode:>7} {statistics.median(w):9.3f} "
              f"{min(w):7.3f} {max(w):7.3f} {statistics.median(c):7.3f} {huge:7.1f}  " + " ".join(f"{x:.2f}" for x in w) +
              "  (cpu: " + " ".join(f"{x:.2f}" for x in c) + ")")
        out.append(dict(spec=sp, pages=mode, walls=w, cpus=c, huge_mb=huge))
    return dict(fresh=out, load=load)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--steps", type=int, default=100, help="steps a child takes each round")
    ap.add_argument("--threads", type=int, nargs="+", default=[2], help="thread counts (a child each)")
    ap.add_argument("--bodies", nargs="+", default=["lattice", "jittered"], choices=["lattice", "jittered"])
    ap.add_argument("--storages", nargs="+", default=["float64", "float32"], choices=["float64", "float32"])
    ap.add_argument("--old", default=None, help="site dir of an older sphheat_core (pip install --target)")
    ap.add_argument("--triad-n", type=int, default=1 << 24, help="elements of each DRAM triad array")
    ap.add_argument("--skip-check", action="store_true", help="time only (no comparison of the fields)")
    ap.add_argument("--fresh", type=int, default=0, help="K fresh processes a configuration instead of rounds")
    ap.add_argument("--thp", action="store_true",
                    help="with --fresh: processes on 4 KB pages and with malloc's transparent huge pages")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(json.loads(args.child))
        return {}
    storages = (["old"] if args.old else []) + list(args.storages)
    if "float64" not in storages:
        storages.append("float64")  # the reference of every comparison
    specs = [dict(body=b, storage=st, dx=args.dx, threads=t) for b in args.bodies for st in storages for t in args.threads]
    if args.fresh:
        return fresh(args, specs)
    load = os.getloadavg()[0]
    children = [Child(sp, args.old) for sp in specs]
    # Same results: 20 steps of each integrator from T = 1, on 1 and on 2 threads in each child.
    checks = {}
    first_threads = args.threads[0]
    fields = {} if args.skip_check else {(c.spec["body"], c.spec["storage"]): c.ask(dict(do="check", steps=20))
                                         for c in children if c.spec["threads"] == first_threads}
    for body in args.bodies if fields else ():
        f64 = fields[(body, "float64")]
        for key in f64:
            integ, threads = key.split("/")
            ref = np.asarray(f64[key])
            row = checks.setdefault((body, integ), {})
            if threads == "1":
                row["threads 1 vs 2 (f64)"] = float(np.max(np.abs(ref - np.asarray(f64[f"{integ}/2"]))))
                if (body, "float32") in fields:
                    f32 = fields[(body, "float32")]
                    row["threads 1 vs 2 (f32)"] = float(np.max(np.abs(np.asarray(f32[key]) - np.asarray(f32[f"{integ}/2"]))))
                    row["f32 - f64"] = float(np.max(np.abs(np.asarray(f32[key]) - ref)))
                if args.old:
                    row["new - old"] = float(np.max(np.abs(np.asarray(fields[(body, "old")][key]) - ref)))
    # The step's bytes (float64 count) of each body, for the same-size triad.
    body_bytes = {c.spec["body"]: step_bytes(c.info["n"], c.info["nnz"], "float64") for c in children}
    # Timing rounds.
    times = {id(c): [] for c in children}
    cpus = {id(c): [] for c in children}
    dram = {t: [] for t in args.threads}
    same = {(b, t): [] for b in args.bodies for t in args.threads}
    triad = Child(dict(body="triad", storage="float64"), None)
    for r in range(args.rounds):
        for t in args.threads:
            dram[t].append(triad.ask(dict(do="triad", n=args.triad_n, repeats=5, threads=t))["gbs"])
            for b in args.bodies:
                same[(b, t)].append(triad.ask(dict(do="triad", n=max(1, int(body_bytes[b] / 24)), repeats=20, threads=t))["gbs"])
        # Each round starts at the next child, so that no configuration always follows the triad.
        for c in children[r % len(children):] + children[:r % len(children)]:
            q = c.ask(dict(do="step", steps=args.steps))
            times[id(c)].append(q["wall"])
            cpus[id(c)].append(q["cpu"])
    for c in children + [triad]:
        c.close()
    dram_med = {t: statistics.median(v) for t, v in dram.items()}
    same_med = {k: statistics.median(v) for k, v in same.items()}
    print(f"step alone: case R operator, compact supports, h = dx, dx = {args.dx:g}; threads {' '.join(map(str, args.threads))}; "
          f"medians of {args.rounds} rounds of {args.steps} Euler steps; load average at start {load:.1f}; OMP_WAIT_POLICY=passive")
    for t in args.threads:
        print(f"  triad, {t} thread(s): DRAM {dram_med[t]:.1f} GB/s (3 x {8 * args.triad_n / 2**20:.0f} MiB; rounds "
              f"{min(dram[t]):.1f}-{max(dram[t]):.1f}); same size as the step: " +
              ", ".join(f"{b} {same_med[(b, t)]:.1f} GB/s (3 x {body_bytes[b] / 3e6:.1f} MB)" for b in args.bodies))
    print(f"{'body':9} {'build/storage':14} {'thr':>3} {'N':>8} {'nnz/row':>7} {'step ms':>8} {'cpu ms':>7} "
          f"{'GB/s':>6} {'% triad':>7} {'% same':>6} {'own GB/s':>8} {'vs f64':>6} {'1->2 thr':>8}")
    rows = []
    for c in children:
        sp, info = c.spec, c.info
        step = statistics.median(times[id(c)])
        gbs = step_bytes(info["n"], info["nnz"], "float64") / step * 1e-9
        own = step_bytes(info["n"], info["nnz"], sp["storage"]) / step * 1e-9
        rows.append(dict(body=sp["body"], storage=sp["storage"], threads=sp["threads"], n=info["n"], nnz=info["nnz"],
                         step=step, cpu=statistics.median(cpus[id(c)]), gbs=gbs, own=own, triad=dram_med[sp["threads"]],
                         triad_same=same_med[(sp["body"], sp["threads"])], all=times[id(c)]))
    for r in rows:
        ref = next(q for q in rows if q["body"] == r["body"] and q["storage"] == "float64" and q["threads"] == r["threads"])
        one = next((q for q in rows if q["body"] == r["body"] and q["storage"] == r["storage"] and q["threads"] == 1), None)
        name = "main (old)" if r["storage"] == "old" else r["storage"]
        speedup = f"{one['step'] / r['step']:8.2f}" if one is not None and r["threads"] > 1 else f"{'':8}"
        print(f"{r['body']:9} {name:14} {r['threads']:3d} {r['n']:8,d} {r['nnz'] / r['n']:7.1f} {1e3 * r['step']:8.3f} "
              f"{1e3 * r['cpu']:7.3f} {r['gbs']:6.1f} {100 * r['gbs'] / r['triad']:7.1f} {100 * r['gbs'] / r['triad_same']:6.1f} "
              f"{r['own']:8.1f} {r['step'] / ref['step']:6.2f} {speedup}")
    if checks:
        print("largest field differences after 20 steps from T = 1 (K):")
    for (body, integ), row in checks.items():
        print(f"  {body:9} {integ:6} " + "  ".join(f"{k}: {v:.3g}" for k, v in row.items()))
    return dict(rows=rows, checks={f"{b}/{i}": v for (b, i), v in checks.items()}, triad=dram_med[args.threads[-1]],
                triad_dram=dram_med, triad_same={f"{b}/{t}": v for (b, t), v in same_med.items()}, load=load)


if __name__ == "__main__":
    main()
