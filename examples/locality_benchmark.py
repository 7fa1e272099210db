"""Does ordering the particles along a space-filling curve speed up the step? A measurement.

Problem: the jittered cube [-1, 1]^3 (spacing dx, every coordinate not on a face moved by up to
0.2 dx, seed 7), rho = c = lambda = 1, convection alpha = 1, Ta = 0 on every face, T(0) = 1,
forward Euler at the provable step gershgorin_dt(). The same cloud is handed to the solver in
four particle orders:
- ``lattice``: the box generator's order (x fastest, then y, then z): already local in slabs;
- ``shuffled``: a random permutation (seed 11), as a cloud read from an unordered file arrives;
- ``morton``: the shuffled cloud re-ordered along a Morton (Z-order) curve over the cells of side
  2h of the neighbour search (ties in a cell by the shuffled index);
- ``cells``: the shuffled cloud re-ordered by those cells taken x fastest, then y, then z (the
  order of the neighbour search's counting sort; ties by the shuffled index);
- ``lattice+inside``, ``shuffled+inside``: the lattice and the shuffled cloud handed over as they
  are, with ``order="morton"``: the solver reorders inside and maps back at the API.

All four solvers are built first; then each round times a fixed number of steps of each order
in turn (at one common dt), so that the load of other jobs falls on every order alike.
Per order: set-up (construction and the operator; wall and CPU seconds), the step (median over
the rounds; wall time, and the process's CPU time over its threads, which holds up better on a
shared machine and still counts the stalls of cache misses), the mean column distance
abs(i - j) of the operator's entries over N (how far a row reaches in memory), and the largest
difference of the final field from the lattice order's, mapped back to the lattice order. That
difference is round-off (the orders sum the operator's rows in another order; each stencil sums
over its neighbours in an order fixed by the geometry, so the stencils are the same bits). The
reach of the ``+inside`` rows is that of the operator the solver steps with (its internal order),
taken from the solver built on the Morton-reordered cloud, whose internal order is the same.

Prints a Markdown table. OMP_WAIT_POLICY=passive unless set.

Run:  python examples/locality_benchmark.py [--dx 0.04] [--threads 2] [--support fixed]
      [--steps 20] [--repeats 7]
"""

from __future__ import annotations

import argparse
import os
import time

# Before the OpenMP runtime starts: on a shared machine, spinning threads turn a 1 ms step into
# 20 ms (docs/performance.md, the benchmark).
os.environ.setdefault("OMP_WAIT_POLICY", "passive")

import numpy as np  # noqa: E402

import sphheat_core as sh  # noqa: E402


def jittered_cube(dx: float, jitter: float = 0.2, seed: int = 7):
    """Positions, volumes, memberships (particle, patch, normal) and patch names of the jittered cube."""
    b = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, h_over_dx=1.0)
    p, patch, normal = b.boundary_membership
    x = b.positions.copy()
    step = np.random.default_rng(seed).uniform(-jitter * dx, jitter * dx, x.shape)
    step[np.abs(np.abs(x) - 1.0) < 1e-12] = 0.0
    return x + step, b.volumes.copy(), np.asarray(p), np.asarray(patch), np.asarray(normal), list(b.patch_names)


def morton_order(x: np.ndarray, cell: float) -> np.ndarray:
    """The permutation that orders x along a Morton curve over cubic cells of side `cell`
    (21 bits an axis; ties by index)."""
    c = np.floor((x - x.min(axis=0)) / cell).astype(np.uint64)
    code = np.zeros(len(x), dtype=np.uint64)
    for bit in range(21):
        for a in range(3):
            code |= ((c[:, a] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + a)
    return np.lexsort((np.arange(len(x)), code))


def cell_order(x: np.ndarray, cell: float) -> np.ndarray:
    """The permutation that orders x by cubic cells of side `cell`, x fastest (ties by index)."""
    c = np.floor((x - x.min(axis=0)) / cell).astype(np.int64)
    return np.lexsort((np.arange(len(x)), c[:, 0], c[:, 1], c[:, 2]))


def permuted(cloud, perm: np.ndarray):
    """The cloud with particle k of the result being particle perm[k] of the input."""
    x, vol, p, patch, normal, names = cloud
    inverse = np.empty_like(perm)
    inverse[perm] = np.arange(len(perm))
    return x[perm], vol[perm], inverse[p], patch, normal, names


def build(cloud, h: float, threads: int, support: str, order: str = "given"):
    """A solver on the cloud with case R's conditions, its operator assembled; the set-up's wall
    and CPU seconds (construction and operator)."""
    x, vol, p, patch, normal, names = cloud
    t0, c0 = time.perf_counter(), time.process_time()
    s = sh.Solver(x, vol, h, p, patch, normal, names, threads=threads, support=support, order=order)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    s.temperature = np.ones(s.n_particles)
    s.gershgorin_dt()  # assembles the operator
    setup, setup_cpu = time.perf_counter() - t0, time.process_time() - c0
    a, _ = s.semi_discrete_operator()
    coo = a.tocoo()
    reach = float(np.mean(np.abs(coo.row - coo.col))) / s.n_particles
    return s, dict(setup=setup, setup_cpu=setup_cpu, reach=reach, nnz=a.nnz / s.n_particles, step=[], step_cpu=[])


def time_steps(s: sh.Solver, dt: float, steps: int):
    """Wall and CPU seconds a step over `steps` steps of dt."""
    t1, c1 = time.perf_counter(), time.process_time()
    s.advance(s.time + steps * dt, dt)
    return (time.perf_counter() - t1) / steps, (time.process_time() - c1) / steps


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.04)
    ap.add_argument("--h-over-dx", type=float, default=1.5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--support", default="fixed", choices=["fixed", "compact"])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    h = args.h_over_dx * args.dx
    base = jittered_cube(args.dx)
    n = len(base[0])
    shuffle = np.random.default_rng(11).permutation(n)
    t0 = time.perf_counter()
    shuffled_x = base[0][shuffle]
    morton = shuffle[np.asarray(sh.morton_order(shuffled_x, 2.0 * h))]
    order_seconds = time.perf_counter() - t0
    assert np.array_equal(morton, shuffle[morton_order(shuffled_x, 2.0 * h)])  # C++ and NumPy agree
    cells = shuffle[cell_order(shuffled_x, 2.0 * h)]
    orders = {"lattice": np.arange(n), "shuffled": shuffle, "morton": morton, "cells": cells,
              "lattice+inside": np.arange(n), "shuffled+inside": shuffle}
    rows, solvers = {}, {}
    for name, perm in orders.items():
        inside = name.endswith("+inside")
        solvers[name], rows[name] = build(permuted(base, perm), h, args.threads, args.support,
                                          "morton" if inside else "given")
    for name in ("lattice+inside", "shuffled+inside"):
        # The solver's internal order is the Morton order of its cloud (ties by index); for both
        # clouds it is the Morton-reordered cloud's order up to ties within a cell.
        rows[name]["reach"] = rows["morton"]["reach"]
    # One dt for all (the smallest provable one), and the orders timed in turn in every round, so
    # that the load of other jobs falls on all of them alike.
    dt = min(s.gershgorin_dt() for s in solvers.values())
    for _ in range(args.repeats):
        for name, s in solvers.items():
            wall, cpu = time_steps(s, dt, args.steps)
            rows[name]["step"].append(wall)
            rows[name]["step_cpu"].append(cpu)
    for name, perm in orders.items():
        r = rows[name]
        r["step"], r["step_cpu"] = float(np.median(r["step"])), float(np.median(r["step_cpu"]))
        r["back"] = np.empty(n)
        r["back"][perm] = solvers[name].temperature
    print(f"# jittered cube, N = {n}, dx = {args.dx}, h/dx = {args.h_over_dx}, support {args.support}, "
          f"{args.threads} threads; step: median of {args.repeats} rounds of {args.steps} steps, the orders in turn; "
          f"Morton order computed in {order_seconds:.3f} s (sphheat_core.morton_order)")
    print("| order | set-up (s) | set-up cpu (s) | step (ms) | step / lattice | step cpu (ms) | cpu / lattice | mean abs(i - j) / N | "
          "non-zeros a row | max field difference |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    ref = rows["lattice"]
    for name, r in rows.items():
        diff = float(np.max(np.abs(r["back"] - ref["back"])))
        print(f"| {name} | {r['setup']:.2f} | {r['setup_cpu']:.2f} | {1e3 * r['step']:.2f} | {r['step'] / ref['step']:.2f} | "
              f"{1e3 * r['step_cpu']:.2f} | {r['step_cpu'] / ref['step_cpu']:.2f} | "
              f"{r['reach']:.4f} | {r['nnz']:.1f} | {diff:.1e} |")
    return rows


if __name__ == "__main__":
    main()
