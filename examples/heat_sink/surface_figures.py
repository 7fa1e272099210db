"""The verification figures of docs/verification/geometry-surfaces.md: cloud quality of surface
clouds (volume, normals, spacing, classes) and a sphere from an STL against its exact series.

Run:  python examples/heat_sink/surface_figures.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from heat_sink import make_heat_sink  # noqa: E402
from heat_sink.surface_tools import box_triangles, extrude_profile, icosphere, write_stl_ascii, write_stl_binary  # noqa: E402

import sphheat_core as sh  # noqa: E402


def sphere_exact(r, t, terms=400):
    z = (2 * np.arange(1, terms + 1) - 1) * np.pi / 2
    cn = 2 * (-1.0) ** np.arange(terms) / z
    r = np.maximum(np.atleast_1d(r), 1e-12)[:, None]
    return np.sum(cn * np.exp(-z**2 * t) * np.sin(z * r) / (z * r), axis=1)


def quality(name, path, dx, exact_volume, exact_normal, scale=1.0):
    c = sh.surface_cloud(str(path), dx, scale=scale)
    r = c["report"]
    worst = float("nan")
    if exact_normal is not None:
        x = c["positions"][c["boundary_particle"]]
        n = c["boundary_normal"]
        # exact normal of every membership's patch: exact_normal(x, n) returns unit normals
        cosang = np.einsum("ij,ij->i", n, exact_normal(x, n))
        worst = np.degrees(np.arccos(np.clip(cosang.min(), -1, 1)))
    verr = abs(r["volume"] - exact_volume) / exact_volume
    print(f"| {name} | {dx:g} | {len(c['positions'])} | {r['n_interior']} / {r['n_face']} / {r['n_edge']} / {r['n_corner']} "
          f"| {len(c['patch_names'])} | {verr:.2e} | {r['volume_error']:.1e} | {worst:.3f} | {r['min_spacing_over_dx']:.3f} "
          f"| {r['boundary_volume_scale']:.3f} |")


def main() -> None:
    tmp = Path(tempfile.mkdtemp())
    print("| part | dx | N | interior / face / edge / corner | patches | volume vs exact | vs mesh | "
          "largest normal error (deg) | smallest spacing / dx | boundary volume scale |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    write_stl_ascii(tmp / "cube.stl", {"cube": box_triangles([-1, -1, -1], [1, 1, 1])})

    def box_normal(x, n):  # exact normals of a box: the axis of the normal, signed
        e = np.zeros_like(n)
        k = np.argmax(np.abs(n), axis=1)
        e[np.arange(len(n)), k] = np.sign(n[np.arange(len(n)), k])
        return e

    quality("cube, 12 triangles", tmp / "cube.stl", 0.1, 8.0, box_normal)
    for dx, lev in ((0.2, 3), (0.1, 4), (0.05, 5)):
        v, f = icosphere(1.0, lev)
        write_stl_binary(tmp / f"s{lev}.stl", v[f])
        quality(f"sphere, {len(f)} triangles", tmp / f"s{lev}.stl", dx, 4 / 3 * np.pi,
                lambda x, n: x / np.linalg.norm(x, axis=1)[:, None])
    k = 256
    a = 2 * np.pi * np.arange(k) / k
    write_stl_ascii(tmp / "cyl.stl", {"cyl": extrude_profile(np.column_stack([0.5 * np.cos(a), 0.5 * np.sin(a)]), 0.0, 1.0)})

    def cyl_normal(x, n):  # caps: -/+ y; side: radial in (x, z)
        e = np.zeros_like(n)
        cap = np.abs(n[:, 1]) > 0.5
        e[cap, 1] = np.sign(n[cap, 1])
        rad = np.column_stack([x[:, 0], np.zeros(len(x)), x[:, 2]])
        e[~cap] = rad[~cap] / np.linalg.norm(rad[~cap], axis=1)[:, None]
        return e

    quality(f"cylinder r = 0.5, L = 1, {k}-gon", tmp / "cyl.stl", 0.05, np.pi * 0.25, cyl_normal)
    make_heat_sink.write(tmp / "hs.stl")
    quality("heat sink (mm, scale 1e-3)", tmp / "hs.stl", 1e-3, 1.2e-5, box_normal, scale=1e-3)

    print()
    print("| dx | triangles | N | dt | Re1 t=0.01 | Re2 t=0.01 | Re1 t=0.2 | Re2 t=0.2 |")
    print("|---|---|---|---|---|---|---|---|")
    re1 = []
    for dx, lev in ((0.2, 3), (0.1, 4), (0.05, 5)):
        s = sh.Solver.from_surface(str(tmp / f"s{lev}.stl"), dx)
        s.set_material(1.0, 1.0, 1.0)
        s.set_convection("all", 1.0, 0.0)
        s.temperature = np.ones(s.n_particles)
        dt = min(0.9 * s.stable_dt(), 0.002)
        r = np.linalg.norm(s.positions, axis=1)
        row = []
        for t in (0.01, 0.2):
            s.advance(t, dt)
            row += list(sh.error_measures(s.temperature, sphere_exact(r, t))[:2])
        re1.append(row[2])
        print(f"| {dx} | {20 * 4**lev} | {s.n_particles} | {dt:.3g} | {100 * row[0]:.3f} % | {100 * row[1]:.3f} % "
              f"| {100 * row[2]:.3f} % | {100 * row[3]:.3f} % |")
    slope = np.polyfit(np.log([0.2, 0.1, 0.05]), np.log(re1), 1)[0]
    print(f"\nsphere: fitted order of Re1 at t = 0.2 over the three resolutions: {slope:.2f}")

    # Finite cylinder r <= 1, |y| <= 1 (a 128-gon prism), Bi = 1 on all faces, against the product
    # of the infinite cylinder's and the slab's series (tests/python/test_surface.py derives it).
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "python"))
    from test_surface import run_cylinder

    print()
    print("| dx | N | Re1 t=0.01 | Re2 t=0.01 | Re1 t=0.2 | Re2 t=0.2 |")
    print("|---|---|---|---|---|---|")
    re1 = []
    for dx in (0.2, 0.1, 0.05):
        s, out = run_cylinder(tmp, dx)
        re1.append(out[0.2][0])
        print(f"| {dx} | {s.n_particles} | {100 * out[0.01][0]:.3f} % | {100 * out[0.01][1]:.3f} % "
              f"| {100 * out[0.2][0]:.3f} % | {100 * out[0.2][1]:.3f} % |")
    slope = np.polyfit(np.log([0.2, 0.1, 0.05]), np.log(re1), 1)[0]
    print(f"\nfinite cylinder: fitted order of Re1 at t = 0.2: {slope:.2f}")


if __name__ == "__main__":
    main()
