"""The paper's figures from the outputs of ``sphheat run`` (examples/cases/paper_r.toml, paper_n.toml).

From a run folder (probes.csv, errors.csv, series.pvd and its .vtu files) draws:

- ``probes.png``: temperature histories at the probes A, B, C against the exact solution
  (paper Figs. 2 and 5);
- ``top_face.png``: contours of T on the top face z = 1 at the last output time, particles (solid)
  against the exact solution (dashed) (Fig. 3);
- ``errors.png``: Re1 and Re2 (eq. 17) over time (Figs. 4 and 6).

Needs matplotlib and meshio (``pip install .[plot]``).
Run:  python examples/paper_figures.py RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """Columns of a sphheat CSV (``#`` lines are comments, then a header)."""
    lines = [ln for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]]).reshape(-1, len(header))
    return {h: data[:, k] for k, h in enumerate(header)}


def last_fields(run: Path):
    """Time and mesh of the last .vtu listed in series.pvd."""
    import meshio
    entries = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', (run / "series.pvd").read_text())
    t, name = entries[-1]
    return float(t), meshio.read(run / name)


def draw(run: Path, label: str | None = None) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.tri as mtri

    label = label or run.name
    out = []
    probes = read_csv(run / "probes.csv")
    names = ["A", "B", "C"]
    fig, ax = plt.subplots(figsize=(6, 4))
    for k in range(sum(1 for c in probes if c.endswith("_nearest"))):
        colour = f"C{k}"
        name = names[k] if k < 3 else f"p{k}"
        ax.plot(probes["t"], probes[f"p{k}_nearest"], "o", ms=2.5, color=colour, label=f"{name}: particles")
        if f"p{k}_exact" in probes:
            ax.plot(probes["t"], probes[f"p{k}_exact"], "-", color=colour, lw=1, label=f"{name}: exact")
    ax.set_xlabel("t")
    ax.set_ylabel("T")
    ax.set_title(f"{label}: probe temperatures")
    ax.legend(fontsize=7)
    fig.tight_layout()
    out.append(run / "probes.png")
    fig.savefig(out[-1], dpi=120)
    plt.close(fig)

    t, mesh = last_fields(run)
    top = np.isclose(mesh.points[:, 2], mesh.points[:, 2].max())
    tri = mtri.Triangulation(mesh.points[top, 0], mesh.points[top, 1])
    fig, ax = plt.subplots(figsize=(5, 4.5))
    levels = np.linspace(mesh.point_data["T"][top].min(), mesh.point_data["T"][top].max(), 10)
    cs = ax.tricontour(tri, mesh.point_data["T"][top], levels=levels, colors="C0", linewidths=1)
    ax.clabel(cs, fontsize=7, fmt="%.3f")
    if "T_exact" in mesh.point_data:
        ax.tricontour(tri, mesh.point_data["T_exact"][top], levels=levels, colors="k", linestyles="--", linewidths=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"{label}: T on the top face at t = {t:g}\nparticles (solid), exact (dashed)")
    fig.tight_layout()
    out.append(run / "top_face.png")
    fig.savefig(out[-1], dpi=120)
    plt.close(fig)

    if (run / "errors.csv").exists():
        err = read_csv(run / "errors.csv")
        keep = err["t"] > 0
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.semilogy(err["t"][keep], 100 * err["Re1"][keep], "o-", ms=3, label="Re1")
        ax.semilogy(err["t"][keep], 100 * err["Re2"][keep], "s-", ms=3, label="Re2")
        ax.set_xlabel("t")
        ax.set_ylabel("relative error, %")
        ax.set_title(f"{label}: errors against the exact solution")
        ax.legend()
        fig.tight_layout()
        out.append(run / "errors.png")
        fig.savefig(out[-1], dpi=120)
        plt.close(fig)
    return out


def main(argv=None) -> list[Path]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    args = ap.parse_args(argv)
    written = []
    for run in args.runs:
        written += draw(run)
    for p in written:
        print("wrote", p)
    return written


if __name__ == "__main__":
    main()
