"""Set-up cost of case R on the lattice cube: construction plus the first gershgorin_dt() (the
stencils, A, b and the limit), for compact and fixed supports at h = 1.0 and 1.5 dx, 1 and 2
threads. Medians of --repeats runs in this process; wall and CPU seconds (the process's CPU time
over all threads, steadier than wall time on a shared machine). Rows marked "default" are each
support's default h_over_dx (1.0 compact, 1.5 fixed).

    python examples/setup_timing.py --dx 0.05 --repeats 3
    python examples/setup_timing.py --paper-rss   # peak RSS of scheme="paper" at dx = 0.05, h = 1.5 dx
    python examples/setup_timing.py --stages --repeats 5 [--stages-binary build/setup_stages]

--stages times the calls a user makes to get a solver ready to step (compact, h = dx: Solver.box,
set_material, set_convection, the temperature, gershgorin_dt), each alone, and the neighbour
search over 2h alone (sh.find_neighbours, the constructor's search), for 1 and 2 threads, medians
of --repeats in this process. The split of gershgorin_dt() into the stencils, the CSR assembly and
the limit needs the library's own stages: examples/setup_stages.cpp, whose binary --stages-binary
runs for 1 and 2 threads (its header says how to build it).
"""

import argparse
import os
import subprocess
import sys
import time

import numpy as np
import sphheat_core as sh


def one(dx, support, h_over_dx, threads):
    w0, c0 = time.perf_counter(), time.process_time()
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, h_over_dx=h_over_dx, threads=threads, support=support)
    w1 = time.perf_counter()
    s.set_convection("all", alpha=1.0, ambient=0.0)
    g = s.gershgorin_dt()
    w2, c2 = time.perf_counter(), time.process_time()
    return s.n_particles, w1 - w0, w2 - w1, w2 - w0, c2 - c0, g


# Solver.box's h_over_dx when none is given, per support (positive scheme), read off a small box.
DEFAULT_H = {sup: sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.5, support=sup).h / 0.5
             for sup in ("compact", "fixed")}

PAPER_RSS = """
import resource, sphheat_core as sh
s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.05, scheme="paper", threads=2)
s.set_convection("all", alpha=1.0, ambient=0.0)
s.temperature = 1.0
s.advance(t_end=1e-4, dt=1e-4)
print(s.n_particles, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def paper_rss():
    """Peak RSS (MB) of a fresh process that builds scheme="paper" at dx = 0.05 and takes one step."""
    n, kb = subprocess.run([sys.executable, "-c", PAPER_RSS], capture_output=True, text=True, check=True).stdout.split()
    print(f"scheme='paper', dx = 0.05, h = 1.5 dx, {int(n):,} particles, construction + one step: peak RSS {int(kb) / 1024:.0f} MB")
    return int(kb) / 1024


def stage_rows(dx, threads, repeats):
    """Wall and CPU seconds (medians of repeats) of each call that readies case R (compact, h = dx)."""
    names = ["Solver.box (construction)", "  of it: neighbour search (2h)", "set_material", "set_convection",
             "temperature", "gershgorin_dt (stencils, A, limit)", "total"]
    runs = {k: [] for k in names}

    def clock(name, f):
        w, c = time.perf_counter(), time.process_time()
        out = f()
        runs[name].append((time.perf_counter() - w, time.process_time() - c))
        return out

    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        s = clock(names[0], lambda: sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, h_over_dx=1.0,
                                                    threads=threads, support="compact"))
        clock(names[2], lambda: s.set_material(rho=1.0, c=1.0, conductivity=1.0))
        clock(names[3], lambda: s.set_convection("all", alpha=1.0, ambient=0.0))
        clock(names[4], lambda: setattr(s, "temperature", np.ones(s.n_particles)))
        clock(names[5], s.gershgorin_dt)
        runs[names[6]].append((time.perf_counter() - w0, time.process_time() - c0))
        x = s.positions
        clock(names[1], lambda: sh.find_neighbours(x, 2.0 * s.h, threads))
    return {k: (float(np.median([r[0] for r in v])), float(np.median([r[1] for r in v]))) for k, v in runs.items()}


def stages(dx, repeats, binary=None):
    """The --stages table: the Python calls for 1 and 2 threads, then the C++ stages if a binary is given."""
    rows = {t: stage_rows(dx, t, repeats) for t in (1, 2)}
    print(f"{'call':<38} {'1 thread: wall s':>16} {'cpu s':>7} {'2 threads: wall s':>17} {'cpu s':>7}")
    for name in rows[1]:
        (w1, c1), (w2, c2) = rows[1][name], rows[2][name]
        print(f"{name:<38} {w1:>16.4f} {c1:>7.4f} {w2:>17.4f} {c2:>7.4f}")
    if binary:
        for t in (1, 2):
            print(subprocess.run([binary, str(t), str(repeats), repr(dx)], capture_output=True, text=True, check=True).stdout, end="")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--paper-rss", action="store_true", help="only the peak RSS of scheme='paper' at dx = 0.05")
    ap.add_argument("--stages", action="store_true", help="only the calls that ready case R (compact, h = dx), each timed alone")
    ap.add_argument("--stages-binary", default=None, help="with --stages: the built examples/setup_stages.cpp, run for 1 and 2 threads")
    a = ap.parse_args(argv)
    if a.paper_rss:
        return paper_rss()
    try:
        load = f"{os.getloadavg()[0]:.1f}"
    except OSError:
        load = "?"
    if a.stages:
        print(f"case R set-up by call, lattice cube, dx = {a.dx:g}, compact, h = dx; medians of {a.repeats}; load average at start {load}")
        return stages(a.dx, a.repeats, a.stages_binary)
    print(f"case R set-up, lattice cube, dx = {a.dx:g}; medians of {a.repeats}; load average at start {load}")
    print(f"{'support':>8} {'h/dx':>5} {'threads':>7} {'N':>9} {'construct s':>11} {'prepare s':>9} {'total s':>8} {'cpu s':>7}  gershgorin_dt")
    rows = []
    for threads in (1, 2):
        for support in ("compact", "fixed"):
            for h in (1.0, 1.5):
                runs = sorted((one(a.dx, support, h, threads) for _ in range(a.repeats)), key=lambda r: r[3])
                n, c, p, t, cpu, g = runs[len(runs) // 2]
                cpu = sorted(r[4] for r in runs)[len(runs) // 2]
                default = "  default" if h == DEFAULT_H[support] else ""
                print(f"{support:>8} {h:>5.1f} {threads:>7} {n:>9,} {c:>11.3f} {p:>9.3f} {t:>8.3f} {cpu:>7.3f}  {g!r}{default}")
                rows.append((support, h, threads, n, c, p, t, cpu, g))
    return rows


if __name__ == "__main__":
    main()
