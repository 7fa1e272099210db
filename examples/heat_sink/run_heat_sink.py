"""A finned aluminium heat sink heated through its base and cooled by convection on its fins.

Solves rho c dT/dt = div(k grad T) on the heat sink of make_heat_sink.py (40 x 30 mm base 5 mm
thick, five fins 2 x 20 mm), rho = 2700 kg/m^3, c = 900 J/kg K, k = 200 W/m K, T0 = 20 °C;
k dT/dn = q = 2e4 W/m^2 on the base (24 W in), k dT/dn = alpha (20 °C - T), alpha = 100 W/m^2 K,
on every other face. Temperatures are in °C (there is no radiation, which would need kelvin:
docs/guide/materials-and-boundaries.md). The case file heat_sink.toml runs through ``sphheat
run``, which writes a ParaView series (series.pvd, fields_*.vtu); this script then draws the temperature on the
mid-plane y = 15 mm (heat_sink.png) and compares the mean temperature with two checks:

* early time (t << the cooling time tau = 35 s): the mean rise should be close to
  q A_base t / (rho c V) (nearly all heat that entered is still in the part);
* the lumped model T_mean - 20 = (q A_base / (alpha A_conv)) (1 - exp(-t / tau)),
  tau = rho c V / (alpha A_conv), good to about the temperature spread over the mean rise.

Run:  python run_heat_sink.py                      (dx = 1 mm, t_end = 30 s; ~2 min on 2 threads)
      python run_heat_sink.py --dx 2 --t-end 1     (what the test suite runs)
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from heat_sink import make_heat_sink  # noqa: E402

RHO, C, K, Q, ALPHA, T_AMB = 2700.0, 900.0, 200.0, 2.0e4, 100.0, 20.0


def find_sphheat() -> str:
    exe = shutil.which("sphheat")
    if exe is None:
        raise RuntimeError("the sphheat executable is not on PATH; pip install the package first")
    return exe


def run(dx_mm: float = 1.0, t_end: float = 30.0, out_dir: Path | str = HERE / "out", picture: bool = True) -> dict:
    """Writes the STL and a case file into out_dir, runs sphheat, and returns the checks."""
    import meshio

    import sphheat_core as sh

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stl = make_heat_sink.write(out / "heat_sink.stl")
    case = (HERE / "heat_sink.toml").read_text()
    case = case.replace("dx = 1e-3 ", f"dx = {dx_mm * 1e-3!r} ").replace("t_end = 30.0", f"t_end = {t_end!r}")
    case = case.replace("times = [5.0, 10.0, 20.0, 30.0]", f"times = [{t_end!r}]")
    # The case's dt = 5 ms is 65 % of the stability limit at dx = 1 mm; at 2 mm the limit is 10 ms.
    dt = min(5e-3 if dx_mm == 1.0 else 4e-3 * min(dx_mm, 2.0), t_end / 20)
    case = case.replace("dt = 5e-3", f"dt = {dt!r}")
    (out / "heat_sink.toml").write_text(case)
    t0 = time.perf_counter()
    subprocess.run([find_sphheat(), "run", str(out / "heat_sink.toml"), "--out", str(out / "run"), "--quiet"], check=True)
    wall = time.perf_counter() - t0

    # The same cloud in Python, for the volumes (the .vtu carries positions and fields only).
    cloud = sh.surface_cloud(str(stl), dx_mm * 1e-3, scale=1e-3)
    series = sorted((out / "run").glob("fields_*.vtu"))
    m = meshio.read(series[-1])
    assert np.allclose(m.points, cloud["positions"], atol=1e-12), "cloud differs from the run's"
    vol = cloud["volumes"]
    temp = m.point_data["T"]
    v_total = vol.sum()
    mean_rise = float(vol @ temp / v_total - T_AMB)
    tris = np.concatenate(list(make_heat_sink.heat_sink_groups().values())) * 1e-3
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1).sum()
    a_base = make_heat_sink.WIDTH * make_heat_sink.DEPTH * 1e-6
    a_conv = area - a_base
    tau = RHO * C * v_total / (ALPHA * a_conv)
    lumped = Q * a_base / (ALPHA * a_conv) * (1 - np.exp(-t_end / tau))
    adiabatic = Q * a_base * t_end / (RHO * C * v_total)
    result = {"particles": len(vol), "wall_s": wall, "t_end": t_end, "mean_rise": mean_rise, "lumped_rise": lumped,
              "adiabatic_rise": adiabatic, "t_max": float(temp.max()), "t_min": float(temp.min()), "tau": tau}
    if picture:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        x = m.points
        mid = np.abs(x[:, 1] - 0.015) <= 0.5 * dx_mm * 1e-3 + 1e-9
        fig, ax = plt.subplots(figsize=(7, 4))
        sc = ax.scatter(1e3 * x[mid, 0], 1e3 * x[mid, 2], c=temp[mid], s=14, cmap="inferno")
        fig.colorbar(sc, ax=ax, label="T (C)")
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("z (mm)")
        ax.set_title(f"heat sink, mid-plane y = 15 mm, t = {t_end:g} s ({len(vol)} particles)")
        fig.tight_layout()
        fig.savefig(out / "heat_sink.png", dpi=120)
        plt.close(fig)
    return result


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dx", type=float, default=1.0, help="particle spacing in mm")
    p.add_argument("--t-end", type=float, default=30.0, help="end time in s")
    p.add_argument("--out", default=str(HERE / "out"))
    a = p.parse_args()
    r = run(a.dx, a.t_end, a.out)
    print(f"{r['particles']} particles, t = {r['t_end']:g} s, sphheat run took {r['wall_s']:.1f} s")
    print(f"mean rise {r['mean_rise']:.4f} K; lumped model {r['lumped_rise']:.4f} K "
          f"(tau = {r['tau']:.1f} s); all heat kept {r['adiabatic_rise']:.4f} K")
    print(f"T from {r['t_min']:.3f} to {r['t_max']:.3f} C; picture {Path(a.out) / 'heat_sink.png'}")


if __name__ == "__main__":
    main()
