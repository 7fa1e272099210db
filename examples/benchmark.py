"""Time to the answer for the paper's case R: sphheat against scikit-fem and a NumPy/SciPy
implementation of the positive scheme, with the memory bandwidth the step reaches and a scaling row.

Case R (Xiao, Zhang & Ping 2014): the cube [-1, 1]^3, rho = c = lambda = 1, T(0) = 1, convection
alpha = 1, Ta = 0 on every face, to t = 0.2; exact solution sphheat_core.exact.case_r. Every figure
comes from this one run on this machine; every measurement runs in a fresh child process (so its
peak RSS is its own), and times are medians of ``--repeats`` repeats.

Rows of the table:
- ``sphheat``: set-up (construction + operator assembly), step (median over repeats of the mean
  step of ``--steps`` steps), total = set-up + steps to t = 0.2 at the step it runs with, Re1/Re2,
  the step's effective bandwidth against the triad (measured here, ``triad_bandwidth``), peak RSS;
  also on a jittered cube (every interior coordinate moved by up to 0.2 dx), where no row repeats.
- ``scikit-fem``: trilinear hexahedra on the same 41^3 nodes, lumped mass, explicit Euler at
  dt = 1e-3, the Robin term assembled on the boundary facets; 2 x 2 x 2 Gauss points (exact for
  these matrices on box elements; scikit-fem's default for ElementHex1 is 4 x 4 x 4, the same
  matrices to round-off at 8 times the cost), the lumped mass as a linear form.
- ``numpy/scipy, compact`` and ``numpy/scipy, fixed``: the positive scheme written with NumPy/SciPy
  (examples/reference_scipy.py: KD-tree neighbours, batched Newton on the maximum-entropy dual, per
  radius level for compact supports, SciPy CSR steps), stepped at sphheat's dt; the speed ratio is
  its total over sphheat's with the same supports, in wall time and in CPU seconds (process_time in
  each child: sphheat runs 2 threads, NumPy/SciPy 1), and the largest field difference is against
  sphheat's final field. The first is the method as sphheat runs it (the issue's comparison).
- ``scaling``: lattice cubes of growing N (set-up, step, peak RSS and bytes a particle), medians of
  ``--repeats`` fresh processes like the other rows.

The effective bytes of a step: the CSR matrix (8 B value + 4 B column a non-zero, 4 B a row
offset) plus one read and one write of T and one read of the boundary term (8 B each a particle),
i.e. the traffic a step cannot avoid.

Run:  python examples/benchmark.py            (dx = 0.05; 5 minutes at load 4-8, with the 2e6-particle scaling row x 3)
      python examples/benchmark.py --quick    (small sizes, for the test suite)
Old form (per scheme and thread count):  python examples/benchmark.py --schemes positive paper
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

import numpy as np

BOX = dict(lower=(-1.0, -1.0, -1.0), upper=(1.0, 1.0, 1.0))
T_END = 0.2


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def current_rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def jittered_solver(sh, dx, h_over_dx, threads, support, jitter=0.2, seed=7):
    """The lattice with every coordinate not on a face moved by up to jitter dx (fixed seed)."""
    b = sh.Solver.box(**BOX, dx=dx, h_over_dx=h_over_dx, threads=threads)
    p, patch, normal = b.boundary_membership
    x = b.positions.copy()
    step = np.random.default_rng(seed).uniform(-jitter * dx, jitter * dx, x.shape)
    step[np.abs(np.abs(x) - 1.0) < 1e-12] = 0.0
    return sh.Solver(x + step, b.volumes, b.h, p, patch, normal, b.patch_names, threads=threads, support=support)


# --- children: each runs in its own process --------------------------------------------------------

def child_sphheat(a: dict) -> dict:
    import sphheat_core as sh
    base = current_rss_mb()
    t0 = time.perf_counter()
    c0 = time.process_time()
    if a.get("jitter"):
        s = jittered_solver(sh, a["dx"], a["h_over_dx"], a["threads"], a["support"])
    else:
        s = sh.Solver.box(**BOX, dx=a["dx"], h_over_dx=a["h_over_dx"], threads=a["threads"], scheme=a["scheme"],
                          support=a["support"])
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    s.temperature = np.ones(s.n_particles)
    limit = s.gershgorin_dt() if a["scheme"] == "positive" else s.stable_dt()
    setup = time.perf_counter() - t0
    setup_cpu = time.process_time() - c0  # CPU seconds of all threads: robust to a loaded machine
    dt = min(a["dt"], limit) if a["dt"] > 0 else limit
    n_steps = int(np.ceil(T_END / dt - 1e-9))
    dt = T_END / n_steps
    out = dict(n=s.n_particles, setup=setup, setup_cpu=setup_cpu, dt=dt, steps_to_end=n_steps)
    if a.get("full", True):
        t1 = time.perf_counter()
        c1 = time.process_time()
        s.advance(T_END, dt)
        out["run"] = time.perf_counter() - t1
        out["run_cpu"] = time.process_time() - c1
        re1, re2, _ = sh.error_measures(s.temperature, sh.exact.case_r(s.positions, T_END))
        out.update(re1=re1, re2=re2, field=s.temperature.tolist() if a.get("field") else None)
        if a.get("field"):
            out["support"] = s.positive_stencils()["support"].tolist()
    steps = []
    for _ in range(a["repeats"]):
        t1 = time.perf_counter()
        s.advance(s.time + a["steps"] * dt, dt)
        steps.append((time.perf_counter() - t1) / a["steps"])
    out["step"] = statistics.median(steps)
    A, _ = s.semi_discrete_operator()
    out["nnz"] = int(A.nnz)
    out["bytes_step"] = 12.0 * A.nnz + 4.0 * (s.n_particles + 1) + 24.0 * s.n_particles
    out["rss"] = rss_mb()
    out["rss_over_base"] = rss_mb() - base
    return out


def child_skfem(a: dict) -> dict:
    import scipy.sparse as sp
    from skfem import Basis, ElementHex1, FacetBasis, LinearForm, MeshHex, asm
    from skfem.models.poisson import laplace, mass

    import sphheat_core as sh
    parts = {}
    t0 = time.perf_counter()
    clock = [t0]

    def lap(name):
        now = time.perf_counter()
        parts[name] = now - clock[0]
        clock[0] = now

    g = np.linspace(-1.0, 1.0, int(round(2.0 / a["dx"])) + 1)
    m = MeshHex.init_tensor(g, g, g)
    e = ElementHex1()
    # 2 x 2 x 2 Gauss points integrate the trilinear stiffness and mass on these box elements
    # exactly (intorder 3); scikit-fem's default (2 x maxdeg = 6: 4 x 4 x 4 points) is 8 times the
    # points for the same matrices to round-off, and was most of the former 20 s.
    order = a.get("intorder", 3)
    basis = Basis(m, e, intorder=order)
    lap("basis")
    k = asm(laplace, basis)
    lap("stiffness")
    facets = FacetBasis(m, e, intorder=order)
    lap("facet basis")
    robin = asm(mass, facets)  # alpha = 1 on every face, Ta = 0
    lap("robin")
    # The lumped (row-sum) mass is the integral of each basis function: a linear form.
    lumped = asm(LinearForm(lambda v, w: v), basis)
    lap("lumped mass")
    a_mat = sp.csr_matrix(-sp.diags(1.0 / lumped) @ (k + robin))
    lap("operator")
    setup = time.perf_counter() - t0
    dt = a["dt"]
    n_steps = int(np.ceil(T_END / dt - 1e-9))
    dt = T_END / n_steps
    b_mat = sp.csr_matrix(sp.identity(a_mat.shape[0], format="csr") + dt * a_mat)
    t = np.ones(m.p.shape[1])
    t1 = time.perf_counter()
    for _ in range(n_steps):
        t = b_mat @ t
    run = time.perf_counter() - t1
    re1, re2, _ = sh.error_measures(t, sh.exact.case_r(np.ascontiguousarray(m.p.T), T_END))
    return dict(n=int(m.p.shape[1]), setup=setup, parts=parts, run=run, step=run / n_steps, dt=dt, steps_to_end=n_steps,
                re1=re1, re2=re2, nnz=int(a_mat.nnz), rss=rss_mb())


def child_scipy(a: dict) -> dict:
    import reference_scipy

    import sphheat_core as sh
    t0 = time.perf_counter()
    # Only the particle arrays come from sphheat (make_box); everything else is NumPy/SciPy.
    b = sh.Solver.box(**BOX, dx=a["dx"], h_over_dx=a["h_over_dx"], threads=1)
    x, vol, h = b.positions, b.volumes, b.h
    mp, _, mn = b.boundary_membership
    mp, mn = np.asarray(mp), np.asarray(mn)
    del b
    t_box = time.perf_counter() - t0
    t0 = time.perf_counter()
    c0 = time.process_time()
    a_mat, diag, info = reference_scipy.operator(x, vol, h, mp, mn, support=a["support"])
    setup = time.perf_counter() - t0
    setup_cpu = time.process_time() - c0
    n_steps = int(np.ceil(T_END / a["dt"] - 1e-9))
    dt = T_END / n_steps
    t1 = time.perf_counter()
    c1 = time.process_time()
    t = reference_scipy.run(a_mat, np.ones(x.shape[0]), dt, n_steps)
    run = time.perf_counter() - t1
    run_cpu = time.process_time() - c1
    re1, re2, _ = sh.error_measures(t, sh.exact.case_r(x, T_END))
    return dict(n=int(x.shape[0]), setup=setup, setup_cpu=setup_cpu, run_cpu=run_cpu, box=t_box, parts=info["timings"], levels=info["levels"], run=run,
                step=run / n_steps, dt=dt, steps_to_end=n_steps, re1=re1, re2=re2, nnz=info["nnz"],
                gershgorin_dt=float(1.0 / np.abs(diag).max()), field=t.tolist(), support=info["support"].tolist(),
                rss=rss_mb())


def child_legacy(a: dict) -> dict:
    from sphheat_core.paper import paper_solver
    t0 = time.perf_counter()
    s = paper_solver("R", dx=a["dx"], threads=a["threads"], scheme=a["scheme"], h_over_dx=a["h_over_dx"])
    s.stable_dt()
    setup = time.perf_counter() - t0
    dt = min(1e-3, s.stable_dt())
    t1 = time.perf_counter()
    s.advance(t_end=a["steps"] * dt, dt=dt)
    return dict(setup=setup, step=(time.perf_counter() - t1) / a["steps"])


def child_triad(a: dict) -> dict:
    from sphheat_core import _core
    return dict(triad=_core.triad_bandwidth(n=a["n"], repeats=a["repeats"], threads=a["threads"]))


PASSIVE = False  # set by --passive

CHILDREN = dict(sphheat=child_sphheat, skfem=child_skfem, scipy=child_scipy, legacy=child_legacy, triad=child_triad)


def run_child(kind: str, **a) -> dict:
    """Runs one measurement in a fresh interpreter with OMP_NUM_THREADS set to its thread count."""
    # The OpenMP runtime's own wait policy (what a user gets) unless --passive: on a machine shared
    # with other jobs, spinning threads that lose their core turn a 1 ms step into 20 ms (measured
    # at load 10 on 2 cores), but on an idle one passive waiting costs a wake-up per parallel
    # region: the jittered step took 1.41 ms passive against 0.77 ms (17 December, load 0.6).
    env = dict(os.environ, OMP_NUM_THREADS=str(a.get("threads", 2)), OPENBLAS_NUM_THREADS="1")
    if PASSIVE:
        env.setdefault("OMP_WAIT_POLICY", "passive")
    cmd = [sys.executable, os.path.abspath(__file__), "--child", kind, json.dumps(a)]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"benchmark child {kind} failed:\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def median_of(kind: str, children: int, keys, **a) -> dict:
    """Medians of the timing keys over `children` fresh processes (other values from the last)."""
    runs = [run_child(kind, **a) for _ in range(children)]
    out = dict(runs[-1])
    for k in keys:
        out[k] = statistics.median(r[k] for r in runs)
    return out


class Table(list):
    """The rows of the old per-scheme table (a list, as before) with the new sections attached."""
    sections: dict


def legacy(args) -> Table:
    rows = Table()
    for scheme in args.schemes:
        for th in args.threads:
            r = median_of("legacy", args.repeats, ["setup", "step"], dx=args.dx, scheme=scheme, threads=th,
                          steps=args.steps, h_over_dx=1.5)
            rows.append({"scheme": scheme, "threads": th, "setup": r["setup"], "step": r["step"]})
    base = rows[0]
    print(f"paper case R, dx = {args.dx}, medians of {args.repeats} runs, {args.steps} steps each")
    print(f"{'scheme':>9} {'threads':>7} {'set-up s':>9} {'ratio':>6} {'step ms':>8} {'ratio':>6}")
    for r in rows:
        print(f"{r['scheme']:>9} {r['threads']:>7} {r['setup']:9.3f} {r['setup'] / base['setup']:6.2f} "
              f"{1e3 * r['step']:8.2f} {r['step'] / base['step']:6.2f}")
    rows.sections = {}
    return rows


def main(argv=None) -> Table:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--h-over-dx", type=float, default=1.0,
                    help="smoothing length (largest support 2h) in units of dx; 1.0 is the solver's default under "
                         "compact supports, and the fixed rows take the same value (their own default is 1.5)")
    ap.add_argument("--steps", type=int, default=50, help="steps a repeat for the step time")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scaling", type=int, nargs="*", default=None,
                    help="particles a side of the scaling cubes (default 22 41 81 127: 1.1e4 to 2.0e6 particles)")
    ap.add_argument("--passive", action="store_true",
                    help="OMP_WAIT_POLICY=passive in the children (for a machine shared with other jobs)")
    ap.add_argument("--quick", action="store_true", help="small sizes (dx = 0.2, scaling 0.2 and 0.1) for the tests")
    ap.add_argument("--no-compare", action="store_true", help="skip scikit-fem and the NumPy/SciPy implementations")
    ap.add_argument("--schemes", nargs="+", default=None, choices=["positive", "paper", "damped"],
                    help="old form: one row per scheme and thread count, nothing else")
    ap.add_argument("--threads", type=int, nargs="+", default=None,
                    help="old form: thread counts of the per-scheme rows (default 1 2)")
    args = ap.parse_args(argv)
    global PASSIVE
    PASSIVE = args.passive
    if args.schemes or args.threads:
        args.schemes = args.schemes or ["positive", "paper"]
        args.threads = args.threads or [1, 2]
        return legacy(args)
    if args.quick:
        args.dx, args.steps, args.repeats = 0.2, 5, 1
        args.scaling = args.scaling if args.scaling is not None else [11, 21]
    if args.scaling is None:
        args.scaling = [22, 41, 81, 127]  # 10,648 to 2,048,383 particles
    th = 2
    load = os.getloadavg()[0]
    triad = run_child("triad", n=1 << (22 if args.quick else 25), repeats=5 if args.quick else 10, threads=th)["triad"]
    common = dict(dx=args.dx, h_over_dx=args.h_over_dx, threads=th, scheme="positive", steps=args.steps,
                  repeats=args.repeats, dt=-1.0, support="compact")
    keys = ["setup", "setup_cpu", "step", "run", "run_cpu"]
    coarse = 2.0 * args.dx
    rows = {}
    rows["sphheat"] = median_of("sphheat", args.repeats, keys, **common, field=True)
    rows["sphheat, jittered"] = median_of("sphheat", args.repeats, keys, **common, jitter=True)
    rows[f"sphheat, dx = {coarse:g}"] = median_of("sphheat", args.repeats, keys, **dict(common, dx=coarse))
    rows["sphheat, fixed"] = median_of("sphheat", args.repeats, keys, **dict(common, support="fixed"), field=True)
    if not args.no_compare:
        # The references step at sphheat's dt (its gershgorin_dt), so that the fields compare.
        for support, name in (("compact", "sphheat"), ("fixed", "sphheat, fixed")):
            rows[f"numpy/scipy, {support}"] = median_of("scipy", args.repeats, ["setup", "setup_cpu", "step", "run", "run_cpu"], dx=args.dx,
                                                        h_over_dx=args.h_over_dx, dt=rows[name]["dt"], threads=1,
                                                        support=support)
        rows["scikit-fem"] = median_of("skfem", args.repeats, ["setup", "step", "run"], dx=args.dx, dt=1e-3, threads=th)
    for r in rows.values():
        r["total"] = r["setup"] + r["run"]
    ref = rows["sphheat"]
    print(f"case R to t = {T_END}; sphheat positive scheme, supports at most 2h, h = {args.h_over_dx} dx ('compact': "
          f"smallest feasible per particle; 'fixed': 2h), dx = {args.dx} ({ref['n']:,} particles) unless named; "
          f"{th} threads; medians of {args.repeats} runs; triad {triad:.1f} GB/s; load average at start {load:.1f}; OpenMP wait policy {'passive' if PASSIVE else os.environ.get('OMP_WAIT_POLICY', 'the runtime default')}")
    print(f"{'code':<22} {'set-up s':>9} {'cpu s':>7} {'step ms':>8} {'steps':>6} {'total s':>8} {'Re1 %':>7} {'Re2 %':>7} "
          f"{'nnz/row':>7} {'GB/s':>6} {'% triad':>7} {'peak MB':>8} {'vs sphheat':>10}")
    for name, r in rows.items():
        gbs = r["bytes_step"] / r["step"] * 1e-9 if "bytes_step" in r else float("nan")
        r["gbs"] = gbs
        print(f"{name:<22} {r['setup']:9.3f} {r.get('setup_cpu', float('nan')):7.3f} {1e3 * r['step']:8.3f} {r['steps_to_end']:6d} {r['total']:8.3f} "
              f"{100 * r['re1']:7.4f} {100 * r['re2']:7.4f} {r['nnz'] / r['n'] if 'nnz' in r else float('nan'):7.1f} "
              f"{gbs:6.1f} {100 * gbs / triad:7.1f} {r['rss']:8.0f} {r['total'] / ref['total']:10.2f}")
    for support, name in (("compact", "sphheat"), ("fixed", "sphheat, fixed")):
        if f"numpy/scipy, {support}" not in rows:
            continue
        own, sp = rows[name], rows[f"numpy/scipy, {support}"]
        diff = np.abs(np.array(sp["field"]) - np.array(own["field"])).max()
        sp["field_difference"] = diff
        differ = np.flatnonzero(np.abs(np.array(sp["support"]) - np.array(own["support"])) > 1e-12 * args.dx)
        sp["support_differs"] = differ.tolist()
        # CPU seconds (all threads) beside the wall ratio: sphheat runs 2 threads, NumPy/SciPy 1.
        own_cpu, sp_cpu = own["setup_cpu"] + own["run_cpu"], sp["setup_cpu"] + sp["run_cpu"]
        sp["cpu_total"], sp["cpu_ratio"] = sp_cpu, sp_cpu / own_cpu
        sp["wall_ratio"] = sp["total"] / own["total"]
        print(f"numpy/scipy against sphheat ({support} supports, same dt): largest field difference {diff:.2e} K at "
              f"t = {T_END}, {differ.size} particles with another support; sphheat {sp['wall_ratio']:.1f} "
              f"times faster in total wall time ({sp['setup'] / own['setup']:.1f} in set-up, {sp['step'] / own['step']:.2f} "
              f"a step) and {sp['cpu_ratio']:.1f} times fewer CPU seconds ({sp_cpu:.3f} s against {own_cpu:.3f} s; "
              f"sphheat {th} threads, NumPy/SciPy 1)")
        parts = ", ".join(f"{k} {v:.3f} s" for k, v in sp["parts"].items())
        levels = "; ".join(f"{lv}: {solved:,} solved, {taken:,} taken" for lv, solved, taken in sp["levels"])
        print(f"  numpy/scipy {support} set-up: {parts}; step {1e3 * sp['step']:.3f} ms; supports tried ({levels})")
    if "scikit-fem" in rows:
        parts = ", ".join(f"{k} {v:.3f} s" for k, v in rows["scikit-fem"]["parts"].items())
        print(f"  scikit-fem assembly: {parts}")
    for r in rows.values():
        r.pop("field", None)
        r.pop("support", None)
    scaling = []
    print(f"scaling, lattice cubes, compact supports, h = {args.h_over_dx} dx, {th} threads (set-up, then {args.steps} steps x {args.repeats}; "
          f"medians of {args.repeats} runs)")
    print(f"{'N':>10} {'set-up s':>9} {'cpu s':>7} {'us/particle':>11} {'step ms':>8} {'ns/particle':>11} {'peak MB':>8} "
          f"{'B/particle':>10}")
    for side in args.scaling:
        r = median_of("sphheat", args.repeats, ["setup", "setup_cpu", "step", "rss", "rss_over_base"], dx=2.0 / (side - 1),
                      h_over_dx=args.h_over_dx, threads=th, scheme="positive", steps=args.steps, repeats=args.repeats,
                      dt=-1.0, full=False, support="compact")
        r["bytes_per_particle"] = r["rss_over_base"] * 2**20 / r["n"]
        scaling.append(r)
        print(f"{r['n']:>10,} {r['setup']:9.3f} {r['setup_cpu']:7.3f} {1e6 * r['setup'] / r['n']:11.2f} {1e3 * r['step']:8.3f} "
              f"{1e9 * r['step'] / r['n']:11.2f} {r['rss']:8.0f} {r['bytes_per_particle']:10.0f}")
    table = Table()
    table.sections = dict(rows=rows, scaling=scaling, triad=triad, load=load)
    return table


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "--child":
        print(json.dumps(CHILDREN[sys.argv[2]](json.loads(sys.argv[3]))))
    else:
        main()
