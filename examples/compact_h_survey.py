"""Does the compact support find its stencils at h = dx (the default) wherever it did at h = 1.5 dx?

Compact supports grow each particle's support from its nearest neighbours up to 2h, so h only
caps the growth. This script builds the positive scheme with compact supports at h = 1.0 dx and
h = 1.5 dx on every geometry the project ships (the lattice box, jittered cubes, the sphere and
cylinder generators, the CSG parts of the tests, STL surfaces: a cube, an icosphere, a faceted
cylinder and the heat sink) with convection on every patch, and prints for each: whether the
build succeeded (or its error), N, non-zeros a row, the largest h_i / dx, how many stencils hit
the cap (h_i = h), the largest moment residual, and whether the stencils of the two h are the
same (same pattern, weights equal to 1e-12 relative).

Run:  python examples/compact_h_survey.py [--threads 2] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import sphheat_core as sh
from sphheat_core import shapes as S

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from heat_sink.surface_tools import box_triangles, extrude_profile, icosphere, write_stl_ascii, write_stl_binary  # noqa: E402

BOX = dict(lower=(-1.0, -1.0, -1.0), upper=(1.0, 1.0, 1.0))


def jittered(dx, h_over_dx, threads, jitter, seed=7):
    b = sh.Solver.box(**BOX, dx=dx, h_over_dx=h_over_dx)
    p, patch, normal = b.boundary_membership
    x = b.positions.copy()
    step = np.random.default_rng(seed).uniform(-jitter * dx, jitter * dx, x.shape)
    step[np.abs(np.abs(x) - 1.0) < 1e-12] = 0.0
    return sh.Solver(x + step, b.volumes, b.h, p, patch, normal, b.patch_names, threads=threads)


def stl_files(tmp: Path) -> dict[str, Path]:
    out = {}
    write_stl_ascii(tmp / "cube.stl", {"cube": box_triangles([-1, -1, -1], [1, 1, 1])})
    out["cube"] = tmp / "cube.stl"
    v, f = icosphere(1.0, 4)
    write_stl_binary(tmp / "sphere.stl", v[f])
    out["sphere"] = tmp / "sphere.stl"
    a = np.linspace(0, 2 * np.pi, 128, endpoint=False)
    write_stl_ascii(tmp / "cyl.stl", {"cyl": extrude_profile(np.column_stack([np.cos(a), np.sin(a)]), -1.0, 1.0)})
    out["cylinder"] = tmp / "cyl.stl"
    return out


def cases(tmp: Path, threads: int):
    """name -> builder(h_over_dx) for every geometry; dx as the tests and examples use them."""
    stl = stl_files(tmp)
    sink = HERE / "heat_sink" / "heat_sink.stl"
    shape = {
        "l_bracket": (S.Box((0, 0, 0), (2, 2, 0.5)) - S.Box((1, 1, -1), (3, 3, 1)).renamed("notch."), 0.05),
        "plate_with_hole": (S.Box((0, 0, 0), (2, 1, 0.4)) - S.Cylinder((1, 0.5, 0.2), 0.25, 1.0).renamed("hole."), 0.05),
        "pipe": (S.Cylinder((0, 0, 0), 0.5, 1.0) - S.Cylinder((0, 0, 0), 0.3, 1.5).renamed("bore."), 0.05),
        "shape_box": (S.Box((0, 0, 0), (1, 1, 2)), 0.05),
        "shape_cylinder": (S.Cylinder((0, 0, 0), 0.5, 1.0), 0.05),
        "shape_sphere": (S.Sphere((0, 0, 0), 0.5), 0.05),
    }
    c = {
        "box dx=0.1": lambda h: sh.Solver.box(**BOX, dx=0.1, h_over_dx=h, threads=threads),
        "box dx=0.25": lambda h: sh.Solver.box(**BOX, dx=0.25, h_over_dx=h, threads=threads),
        "box trapezoid dx=0.2": lambda h: sh.Solver.box(**BOX, dx=0.2, h_over_dx=h, threads=threads, volumes="trapezoid"),
        "jittered 0.2 dx=0.1": lambda h: jittered(0.1, h, threads, 0.2),
        "jittered 0.45 dx=0.25": lambda h: jittered(0.25, h, threads, 0.45, seed=5),
        "jittered 0.45 dx=0.1": lambda h: jittered(0.1, h, threads, 0.45, seed=5),
        "sphere dx=0.1": lambda h: sh.Solver.sphere((0, 0, 0), 1.0, 0.1, h_over_dx=h, threads=threads),
        "sphere dx=0.25": lambda h: sh.Solver.sphere((0, 0, 0), 1.0, 0.25, h_over_dx=h, threads=threads),
        "cylinder dx=0.1": lambda h: sh.Solver.cylinder((0, 0, 0), 1.0, 2.0, 0.1, h_over_dx=h, threads=threads),
        "cylinder dx=0.25": lambda h: sh.Solver.cylinder((0, 0, 0), 1.0, 2.0, 0.25, h_over_dx=h, threads=threads),
    }
    for name, (part, dx) in shape.items():
        c[f"{name} dx={dx}"] = lambda h, part=part, dx=dx: sh.Solver.from_shape(part, dx, h_over_dx=h, threads=threads)
    c["l_bracket dx=1/6"] = lambda h: sh.Solver.from_shape(shape["l_bracket"][0], 1 / 6, h_over_dx=h, threads=threads)
    c["plate_with_hole dx=0.125"] = lambda h: sh.Solver.from_shape(shape["plate_with_hole"][0], 0.125, h_over_dx=h,
                                                                   threads=threads)
    for name, dx in (("cube", 0.2), ("cube", 0.1), ("sphere", 0.1), ("sphere", 0.2), ("cylinder", 0.05),
                     ("cylinder", 0.1)):
        c[f"stl {name} dx={dx}"] = lambda h, p=stl[name], dx=dx: sh.Solver.from_surface(str(p), dx, h_over_dx=h,
                                                                                        threads=threads)
    for dx in (2e-3, 1e-3):
        c[f"heat_sink dx={dx * 1e3:g}mm"] = lambda h, dx=dx: sh.Solver.from_surface(str(sink), dx, h_over_dx=h, scale=1e-3,
                                                                                    threads=threads)
    return c


def measure(build, h):
    t0 = time.perf_counter()
    try:
        s = build(h)
        s.set_convection("all", alpha=1.0, ambient=0.0)
        st = s.positive_stencils()
    except ValueError as e:
        return dict(error=str(e).splitlines()[0][:160], time=time.perf_counter() - t0)
    w = st["weights"].tocsr()
    w.sort_indices()
    dx = s.h / h
    sup = st["support"][st["support"] > 0]
    return dict(n=s.n_particles, nnz=w.nnz / s.n_particles, hmax=sup.max() / dx, capped=int(np.sum(sup >= s.h * (1 - 1e-12))),
                res=float(st["residual"].max()), w=w, beta=st["beta"], time=time.perf_counter() - t0)


def same(a, b):
    if a["w"].shape != b["w"].shape or not (np.array_equal(a["w"].indptr, b["w"].indptr)
                                            and np.array_equal(a["w"].indices, b["w"].indices)):
        return "no (pattern)"
    scale = max(np.abs(a["w"].data).max(), 1e-300)
    dw = np.abs(a["w"].data - b["w"].data).max() / scale
    db = np.abs(a["beta"] - b["beta"]).max() / max(np.abs(a["beta"]).max(), 1e-300) if len(a["beta"]) else 0.0
    return "yes" if max(dw, db) <= 1e-12 else f"no ({max(dw, db):.1e})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--only", nargs="*", default=None, help="substrings of the case names to run")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cs = cases(Path(tmp), args.threads)
        print("| geometry | N | h=1.0: nnz/row | max h_i/dx | capped | max residual | h=1.5: nnz/row | max h_i/dx "
              "| capped | same stencils | build s (1.0 / 1.5) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for name, build in cs.items():
            if args.only and not any(o in name for o in args.only):
                continue
            r = {h: measure(build, h) for h in (1.0, 1.5)}
            cells = []
            for h in (1.0, 1.5):
                x = r[h]
                if "error" in x:
                    cells += [f"ERROR: {x['error']}", "", ""] + ([""] if h == 1.0 else [])
                else:
                    cells += [f"{x['nnz']:.1f}", f"{x['hmax']:.2f}", f"{x['capped']}"] + ([f"{x['res']:.1e}"] if h == 1.0 else [])
            n = next((x["n"] for x in r.values() if "n" in x), "-")
            sm = same(r[1.0], r[1.5]) if all("w" in x for x in r.values()) else "-"
            print(f"| {name} | {n} | " + " | ".join(cells) + f" | {sm} | {r[1.0]['time']:.2f} / {r[1.5]['time']:.2f} |",
                  flush=True)


if __name__ == "__main__":
    main()
