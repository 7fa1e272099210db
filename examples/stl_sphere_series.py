"""The STL sphere against the exact radial series: the table of docs/verification/geometry-surfaces.md.

Icospheres of radius 1 (level 3, 4, 5: 1280, 5120, 20480 triangles) at dx = 0.2, 0.1, 0.05
(tests/python/test_surface.py, test_sphere_from_stl_converges_to_the_radial_series), positive
scheme, rho = c = lambda = 1, T0 = 1, convection alpha = 1 to 0 (Bi = 1), dt = min(0.9 stable_dt,
0.002) (stable_dt depends on h, so the dt is printed for each h), errors over all particles
(eq. 17) at t = 0.01 and 0.2.

Run:  python examples/stl_sphere_series.py [--h-over-dx 1.0 1.5] [--support compact]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

import sphheat_core as sh

sys.path.insert(0, str(Path(__file__).resolve().parent))
from heat_sink.surface_tools import icosphere, write_stl_binary  # noqa: E402


def sphere_exact(r, t, terms=400):
    """T = sum C_n exp(-z_n^2 t) sin(z_n r)/(z_n r), z_n = (2n - 1) pi / 2, C_n = 2 (-1)^(n+1) / z_n
    (as tests/python/test_surface.py, which checks the series)."""
    z = (2 * np.arange(1, terms + 1) - 1) * np.pi / 2
    cn = 2 * (-1.0) ** np.arange(terms) / z
    r = np.maximum(np.atleast_1d(r), 1e-12)[:, None]
    return np.sum(cn * np.exp(-z**2 * t) * np.sin(z * r) / (z * r), axis=1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-over-dx", type=float, nargs="+", default=[1.0, 1.5])
    ap.add_argument("--support", default="compact", choices=["compact", "fixed"])
    a = ap.parse_args()
    print("| h/dx | dx | triangles | N | dt | Re1 t=0.01 | Re2 t=0.01 | Re1 t=0.2 | Re2 t=0.2 |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for h in a.h_over_dx:
            for dx, level in ((0.2, 3), (0.1, 4), (0.05, 5)):
                v, f = icosphere(1.0, level)
                path = Path(tmp) / f"sphere{level}.stl"
                write_stl_binary(path, v[f])
                s = sh.Solver.from_surface(str(path), dx, h_over_dx=h, support=a.support)
                s.set_material(1.0, 1.0, 1.0)
                s.set_convection("all", 1.0, 0.0)
                s.temperature = np.ones(s.n_particles)
                dt = min(0.9 * s.stable_dt(), 0.002)
                r = np.linalg.norm(s.positions, axis=1)
                cells = []
                for t in (0.01, 0.2):
                    s.advance(t, dt)
                    re1, re2 = sh.error_measures(s.temperature, sphere_exact(r, t))[:2]
                    cells += [f"{100 * re1:.4g} %", f"{100 * re2:.4g} %"]
                print(f"| {h:g} | {dx:g} | {len(f)} | {s.n_particles} | {dt:.3g} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
