"""Writes heat_sink.stl: a small finned heat sink in millimetres.

Base plate 40 x 30 x 5 mm, five fins 2 mm thick and 20 mm tall on top, along y. Two named solids:
``base`` (the bottom face, z = 0, where the heat enters) and ``fins`` (every other face, cooled by
convection). sphheat splits ``fins`` at its sharp edges into patches fins_1, fins_2, ...;
a case file's ``patches = ["fins"]`` selects them all.

Run:  python make_heat_sink.py [OUT.stl]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from heat_sink.surface_tools import extrude_profile, write_stl_ascii  # noqa: E402

WIDTH, DEPTH, BASE, FIN_HEIGHT, FIN_THICK, N_FINS, FIN_PITCH = 40.0, 30.0, 5.0, 20.0, 2.0, 5, 9.0


def profile() -> np.ndarray:
    """The (x, z) outline, counter-clockwise: base plate with fins standing on it."""
    pts = [(0.0, 0.0), (WIDTH, 0.0), (WIDTH, BASE)]
    for k in reversed(range(N_FINS)):
        x0 = 1.0 + FIN_PITCH * k
        pts += [(x0 + FIN_THICK, BASE), (x0 + FIN_THICK, BASE + FIN_HEIGHT), (x0, BASE + FIN_HEIGHT), (x0, BASE)]
    pts.append((0.0, BASE))
    return np.array(pts)


def heat_sink_groups() -> dict[str, np.ndarray]:
    tris = extrude_profile(profile(), 0.0, DEPTH)
    bottom = np.all(np.abs(tris[:, :, 2]) < 1e-12, axis=1)
    return {"base": tris[bottom], "fins": tris[~bottom]}


def write(path) -> Path:
    write_stl_ascii(path, heat_sink_groups())
    return Path(path)


if __name__ == "__main__":
    print(write(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_name("heat_sink.stl")))
