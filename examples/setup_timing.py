"""Set-up cost of case R on the lattice cube: construction plus the first gershgorin_dt() (the
stencils, A, b and the limit), for compact and fixed supports at h = 1.0 and 1.5 dx, 1 and 2
threads. Medians of --repeats runs in this process; wall and CPU seconds (the process's CPU time
over all threads, steadier than wall time on a shared machine). Rows marked "default" are each
support's default h_over_dx (1.0 compact, 1.5 fixed).

    python examples/setup_timing.py --dx 0.05 --repeats 3
    python examples/setup_timing.py --paper-rss   # peak RSS of scheme="paper" at dx = 0.05, h = 1.5 dx
"""

import argparse
import os
import subprocess
import sys
import time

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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--paper-rss", action="store_true", help="only the peak RSS of scheme='paper' at dx = 0.05")
    a = ap.parse_args(argv)
    if a.paper_rss:
        return paper_rss()
    try:
        load = f"{os.getloadavg()[0]:.1f}"
    except OSError:
        load = "?"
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
