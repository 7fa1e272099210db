"""Three real parts, solved to their steady state, each drawn as a temperature field.

* ``heat_sink``: the finned aluminium heat sink of examples/heat_sink (STL in mm): 24 W enter
  through the base (q = 2e4 W/m^2 on 40 x 30 mm), every other face is cooled by convection
  (alpha = 100 W/m^2 K, 20 C). k = 200 W/m K. With the fixed 2h support, as its case file
  heat_sink.toml (on this part's concave fin roots it keeps the heat balance better than the
  default compact supports: the script prints the check).
* ``plate``: a CSG part, a steel plate 80 x 50 x 10 mm with two bores (``Box - Cylinder -
  Cylinder``); hot oil at 120 C flows in the left bore (convection alpha = 500 W/m^2 K), the right
  bore is held at 20 C (a cooled pin), the outside is cooled by air (alpha = 10, 20 C). k = 45.
* ``bracket``: a surface part, an L-shaped aluminium bracket 40 x 20 x 30 mm written as an OBJ
  file; 5 W enter through the foot's end face (a 20 x 5 mm pad), the top of the upright is held at
  20 C, the rest is insulated. k = 200.

Each is solved with ``solve_steady`` (BiCGSTAB, sparse LU if it stagnates) on the defaults
(positive scheme, compact supports; the heat sink: fixed supports) and drawn with matplotlib from ``s.positions`` and ``s.temperature``: the
boundary particles in 3-D, and a section through the part.

Run:  python examples/part_figures.py                      (all three, dx as below; ~1 min)
      python examples/part_figures.py --parts heat_sink --dx-mm 1 --out docs/figures
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from heat_sink import make_heat_sink  # noqa: E402
from heat_sink.surface_tools import extrude_profile, write_obj  # noqa: E402

import sphheat_core as sh  # noqa: E402

DX_MM = {"heat_sink": 1.0, "plate": 2.0, "bracket": 1.0}
HEAT_SINK_SUPPORT = "fixed"


def heat_sink(dx_mm: float, folder: Path) -> tuple[sh.Solver, dict]:
    stl = make_heat_sink.write(folder / "heat_sink.stl")
    s = sh.Solver.from_surface(str(stl), dx=dx_mm * 1e-3, scale=1e-3, support=HEAT_SINK_SUPPORT)
    s.set_material(rho=2700.0, c=900.0, conductivity=200.0)
    s.set_flux("base", q=2.0e4)
    s.set_convection([p for p in s.patch_names if p.startswith("fins")], alpha=100.0, ambient=20.0)
    # The energy balance at steady state: the 24 W that enter leave by convection, so the convective
    # faces (8300 mm^2) must average 24 / (100 * 8.3e-3) = 28.9 K above ambient, area-weighted.
    return s, {"title": "heat sink: 24 W in through the base, convection elsewhere", "section": (1, 0.015),
               "unit": "°C", "check": ("fins", 24.0 / (100.0 * 8.3e-3))}


def plate(dx_mm: float, folder: Path) -> tuple[sh.Solver, dict]:
    S = sh.shapes
    body = S.Box((0.0, 0.0, 0.0), (0.08, 0.05, 0.01))
    oil = S.Cylinder((0.02, 0.025, 0.005), 0.008, 0.02, (0.0, 0.0, 1.0)).renamed(prefix="oil_", names={"side": "oil"})
    pin = S.Cylinder((0.06, 0.025, 0.005), 0.005, 0.02, (0.0, 0.0, 1.0)).renamed(prefix="pin_", names={"side": "pin"})
    s = sh.Solver.from_shape(body - oil - pin, dx=dx_mm * 1e-3)
    s.set_material(rho=7800.0, c=460.0, conductivity=45.0)
    s.set_convection("oil", alpha=500.0, ambient=120.0)
    s.set_temperature("pin", value=20.0)
    s.set_convection([p for p in s.patch_names if p not in ("oil", "pin")], alpha=10.0, ambient=20.0)
    return s, {"title": "CSG plate: oil bore (left) at 120 °C, cooled pin (right) at 20 °C", "section": (2, 0.005),
               "unit": "°C"}


def bracket(dx_mm: float, folder: Path) -> tuple[sh.Solver, dict]:
    # L profile in (x, z), mm: foot 40 x 5 along x, upright 5 x 30 at x = 0.
    profile = np.array([(0, 0), (40, 0), (40, 5), (5, 5), (5, 30), (0, 30)], float)
    tris = extrude_profile(profile, 0.0, 20.0)
    c = tris.mean(axis=1)
    pad = np.abs(c[:, 0] - 40.0) < 1e-9
    top = np.abs(c[:, 2] - 30.0) < 1e-9
    groups = {"pad": tris[pad], "top": tris[top], "rest": tris[~pad & ~top]}
    vertices, index = np.unique(np.concatenate(list(groups.values())).reshape(-1, 3), axis=0, return_inverse=True)
    faces, k = {}, 0
    for name, t in groups.items():
        faces[name] = index.reshape(-1)[3 * k:3 * (k + len(t))].reshape(-1, 3)
        k += len(t)
    obj = folder / "bracket.obj"
    write_obj(obj, vertices, faces)
    s = sh.Solver.from_surface(str(obj), dx=dx_mm * 1e-3, scale=1e-3)
    s.set_material(rho=2700.0, c=900.0, conductivity=200.0)
    s.set_flux([p for p in s.patch_names if p.startswith("pad")], q=5.0 / (0.02 * 0.005))
    s.set_temperature([p for p in s.patch_names if p.startswith("top")], value=20.0)
    s.set_flux([p for p in s.patch_names if p.startswith("rest")], q=0.0)
    return s, {"title": "OBJ bracket: 5 W into the foot's end, top held at 20 °C", "section": (1, 0.010),
               "unit": "°C"}


PARTS = {"heat_sink": heat_sink, "plate": plate, "bracket": bracket}


def draw(s: sh.Solver, info: dict, path: Path) -> None:
    """The boundary particles in 3-D and a section (axis, position) of all particles, coloured by T."""
    import matplotlib.pyplot as plt

    x, T = 1e3 * s.positions, s.temperature  # mm
    boundary = np.unique(s.boundary_membership[0])
    fig = plt.figure(figsize=(8.0, 3.3))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    b = boundary
    sc = ax.scatter(x[b, 0], x[b, 1], x[b, 2], c=T[b], s=2, cmap="inferno", vmin=T.min(), vmax=T.max(),
                    depthshade=False)
    extent = np.ptp(x, axis=0)
    ax.set_box_aspect(np.maximum(extent, 0.25 * extent.max()))  # a thin plate stays readable
    ax.set_xlabel("x (mm)", fontsize=8)
    ax.set_ylabel("y (mm)", fontsize=8)
    ax.set_zlabel("z (mm)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.view_init(elev=25, azim=-60)
    axis, where = info["section"]
    keep = np.abs(s.positions[:, axis] - where) <= 0.6 * info["dx"]
    u, v = [a for a in range(3) if a != axis]
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.scatter(x[keep, u], x[keep, v], c=T[keep], s=6, cmap="inferno", vmin=T.min(), vmax=T.max())
    ax2.set_aspect("equal")
    ax2.set_xlabel(f"{'xyz'[u]} (mm)", fontsize=8)
    ax2.set_ylabel(f"{'xyz'[v]} (mm)", fontsize=8)
    ax2.set_title(f"section {'xyz'[axis]} = {1e3 * where:g} mm", fontsize=9)
    ax2.tick_params(labelsize=7)
    cb = fig.colorbar(sc, ax=ax2, shrink=0.9)
    cb.set_label(f"T ({info['unit']})", fontsize=8)
    fig.suptitle(f"{info['title']} (dx = {1e3 * info['dx']:g} mm, {s.n_particles:,} particles)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(name: str, dx_mm: float, out: Path) -> dict:
    """Builds, solves and draws one part; returns its figures (particles, times, T range)."""
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        s, info = PARTS[name](dx_mm, Path(tmp))
        t1 = time.perf_counter()
        try:  # BiCGSTAB first (cheap), sparse LU when it stagnates
            rep = s.solve_steady(linear_solver="bicgstab")
        except RuntimeError:
            rep = s.solve_steady(linear_solver="direct")
        t2 = time.perf_counter()
    info["dx"] = dx_mm * 1e-3
    png = out / f"{name}_field.png"
    draw(s, info, png)
    row = {"part": name, "dx_mm": dx_mm, "particles": s.n_particles, "patches": len(s.patch_names),
           "setup_s": t1 - t0, "steady_s": t2 - t1, "T_min": float(s.temperature.min()),
           "T_mean": float(s.temperature.mean()), "T_max": float(s.temperature.max()), "residual": rep["residual"],
           "png": str(png)}
    if "check" in info:
        group, need = info["check"]
        idx = np.unique(np.concatenate([s.patch_particles(p) for p in s.patch_names if p.startswith(group)]))
        row["surface_excess"] = float(s.temperature[idx].mean() - 20.0)
        print(f"{name}: the {group} particles average {row['surface_excess']:.2f} K above ambient; the energy "
              f"balance needs {need:.2f} K (area-weighted)")
    print(f"{name}: dx = {dx_mm:g} mm, {row['particles']} particles, {row['patches']} patches, set-up "
          f"{row['setup_s']:.2f} s, steady {row['steady_s']:.2f} s, T {row['T_min']:.2f} .. {row['T_max']:.2f} "
          f"(mean {row['T_mean']:.2f}), residual {row['residual']:.1e} -> {png}")
    return row


def main(argv=None) -> list[dict]:
    global HEAT_SINK_SUPPORT
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--parts", nargs="+", default=list(PARTS), choices=list(PARTS))
    ap.add_argument("--dx-mm", type=float, default=None, help="particle spacing in mm (default per part)")
    ap.add_argument("--out", default="part_figures")
    ap.add_argument("--heat-sink-support", default=HEAT_SINK_SUPPORT, choices=["compact", "fixed"])
    args = ap.parse_args(argv)
    HEAT_SINK_SUPPORT = args.heat_sink_support
    return [run(p, args.dx_mm or DX_MM[p], Path(args.out)) for p in args.parts]


if __name__ == "__main__":
    main()
