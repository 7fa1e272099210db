"""Speed of the surface cloud generator: time per stage for about 10^6 particles from a surface of
about 10^5 triangles (an icosphere of 81,920 triangles, radius 1, dx = 0.0161), on 1 and 2
threads, median of --repeat runs. The target of issue 8 is at most 20 s in total on 2 threads.

Stages (CloudReport.stage_seconds): read (parse the STL, merge vertices), check (edges, closed,
manifold, orientation, volume), features (feature edges, patches, corners, vertex normals),
surface (corners, edges, face sampling), interior (lattice fill: ray parity + narrow band; the
only parallel stage), assemble (ParticleSet), report (counts, smallest spacing).

Run:  python examples/surface_benchmark.py [--level 6] [--dx 0.0161] [--repeat 3]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from heat_sink.surface_tools import icosphere, write_stl_binary  # noqa: E402

import sphheat_core as sh  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--level", type=int, default=6, help="icosphere subdivision level (20 * 4**level triangles)")
    p.add_argument("--dx", type=float, default=0.0161)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "sphere.stl"
        v, f = icosphere(1.0, a.level)
        write_stl_binary(path, v[f])
        rows = {}
        for threads in (1, 2):
            runs = []
            for _ in range(a.repeat):
                t0 = time.perf_counter()
                c = sh.surface_cloud(str(path), a.dx, threads=threads)
                total = time.perf_counter() - t0
                runs.append({**c["report"]["stage_seconds"], "total": total})
            rows[threads] = {k: float(np.median([r[k] for r in runs])) for k in runs[0]}
        rep = c["report"]
        n = len(c["positions"])
        print(f"icosphere level {a.level}: {rep['n_triangles']} triangles, dx = {a.dx}: {n} particles "
              f"(interior {rep['n_interior']}, face {rep['n_face']}); median of {a.repeat}")
        print(f"volume error vs mesh {rep['volume_error']:.2e}, vs sphere {abs(rep['volume'] - 4 / 3 * np.pi) / (4 / 3 * np.pi):.2e}; "
              f"smallest spacing {rep['min_spacing_over_dx']:.3f} dx; boundary volume scale {rep['boundary_volume_scale']:.4f}")
        print(f"{'stage':<10} {'1 thread (s)':>13} {'2 threads (s)':>14} {'ratio':>7}")
        for k in rows[1]:
            print(f"{k:<10} {rows[1][k]:>13.3f} {rows[2][k]:>14.3f} {rows[1][k] / max(rows[2][k], 1e-9):>7.2f}")
        verdict = "meets" if rows[2]["total"] <= 20.0 else "MISSES"
        print(f"2 threads: {rows[2]['total']:.2f} s for {n} particles ({verdict} the 20 s target)")


if __name__ == "__main__":
    main()
