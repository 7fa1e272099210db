"""Candidate (i) of issue 18's conservation: the scheme's own quadrature.

    python examples/conserved_areas.py [--heat-sink 1]

For each cloud: the conserved volumes y (Solver.conserved_volumes, the left null vector of the
insulated conduction matrix scaled to sum V) against the cloud's volumes V, and the boundary areas
a_k (Solver.boundary_areas) against the true surface area. With y as the volumes and a_k as the
areas the heat balance closes to round-off by construction; how far y is from V and sum a_k from
the area decides whether that is also the physical balance. Prints max |y/V - 1|, the 99th
percentile of |y/V - 1|, sum a_k / area - 1, the set-up and the y solve's seconds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import sphheat_core as sh

S = sh.shapes
PI = np.pi


def jittered_cube(dx: float, jitter: float = 0.3, seed: int = 7) -> sh.Solver:
    b = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, volumes="trapezoid")
    p, patch, normal = b.boundary_membership
    x = b.positions.copy()
    step = np.random.default_rng(seed).uniform(-jitter * dx, jitter * dx, x.shape)
    step[np.abs(np.abs(x) - 1.0) < 1e-12] = 0.0
    return sh.Solver(x + step, b.volumes, b.h, p, patch, normal, b.patch_names)


def clouds(dx: float):
    """(name, solver factory, true area)."""
    yield "lattice cube", lambda: sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, volumes="trapezoid"), 24.0
    yield "jittered cube 0.3 dx", lambda: jittered_cube(dx), 24.0
    yield "sphere", lambda: sh.Solver.sphere((0, 0, 0), 1.0, dx), 4 * PI
    yield "sphere minus cube", lambda: sh.Solver.from_shape(S.Sphere((0, 0, 0), 1.0) - S.Box((0, 0, 0), (2, 2, 2)).renamed("cut."), dx), 4.25 * PI
    yield "L-bracket", lambda: sh.Solver.from_shape(S.Box((0, 0, 0), (2, 2, 0.5)) - S.Box((1, 1, -1), (3, 3, 1)).renamed("notch."), dx), 10.0


def measure(make, area):
    t0 = time.perf_counter()
    s = make()
    s.set_material(1.0, 1.0, 1.0)
    s.positive_stencils()
    t1 = time.perf_counter()
    y = np.asarray(s.conserved_volumes)
    t2 = time.perf_counter()
    v = np.asarray(s.volumes)
    dev = np.abs(y / v - 1)
    a = np.asarray(s.boundary_areas)
    return dict(n=s.n_particles, max_dev=dev.max(), p99=np.percentile(dev, 99), area_gap=a.sum() / area - 1,
                setup=t1 - t0, solve=t2 - t1, s=s, y=y, a=a)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.2, 0.1])
    ap.add_argument("--heat-sink", type=float, nargs="*", default=[], metavar="DX_MM")
    args = ap.parse_args(argv)
    print(f"{'cloud':>22} {'dx':>6} {'N':>7} {'max|y/V-1|':>11} {'p99':>8} {'sum a/A-1':>10} {'setup s':>8} {'y s':>6}")
    for dx in args.dx:
        for name, make, area in clouds(dx):
            try:
                r = measure(make, area)
            except ValueError as e:
                print(f"{name:>22} {dx:6g} refused: {str(e)[:80]}")
                continue
            print(f"{name:>22} {dx:6g} {r['n']:7d} {r['max_dev']:11.3g} {r['p99']:8.3g} {r['area_gap']:10.2e} "
                  f"{r['setup']:8.2f} {r['solve']:6.2f}")
    for dx_mm in args.heat_sink:
        import tempfile

        sys.path.insert(0, str(Path(__file__).parent))
        from heat_sink import make_heat_sink

        with tempfile.TemporaryDirectory() as tmp:
            stl = make_heat_sink.write(Path(tmp) / "heat_sink.stl")
            r = measure(lambda: sh.Solver.from_surface(str(stl), dx_mm * 1e-3, scale=1e-3, feature_angle=30), np.nan)
        s, a = r["s"], r["a"]
        _, patch, _ = (np.asarray(q) for q in s.boundary_membership)
        base = list(s.patch_names).index("base")
        print(f"{'heat sink':>22} {dx_mm:5g}mm {r['n']:7d} {r['max_dev']:11.3g} {r['p99']:8.3g} "
              f"base {1e6 * a[patch == base].sum():.1f} mm^2 (true 1200) {r['setup']:8.2f} {r['solve']:6.2f}")


if __name__ == "__main__":
    main()
