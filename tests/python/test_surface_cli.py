"""Surface geometry in case files: `sphheat check` prints the cloud report, `sphheat run` solves
the same cloud as Python, warnings reach the terminal, and bad keys or surfaces are named."""

import shutil
import subprocess

import meshio
import numpy as np
import pytest

import sphheat_core as sh
from heat_sink.surface_tools import box_triangles, write_stl_ascii

SPHHEAT = shutil.which("sphheat")
pytestmark = pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")

CASE = """\
[geometry]
type = "surface"
file = "part.stl"
dx = 0.1
{extra}
[material]
conductivity = 1.0

[initial]
temperature = 1.0

[[boundary]]
patches = ["top"]
kind = "flux"
q = 1.0

[[boundary]]
patches = ["sides"]
kind = "convection"
alpha = 1.0
ambient = 0.0

[time]
t_end = 0.02
dt = 0.001
"""


def make_case(tmp_path, extra="", flip=False, scale=1.0):
    tris = box_triangles([0, 0, 0], [1, 0.5, 0.4]) * scale
    if flip:
        tris = tris[:, [0, 2, 1]]
    # faces z-, z+, y-, y+, x-, x+: "top" is z+, "sides" the rest (split into sides_1..sides_5)
    write_stl_ascii(tmp_path / "part.stl", {"sides": np.concatenate([tris[:2], tris[4:]]), "top": tris[2:4]})
    (tmp_path / "case.toml").write_text(CASE.format(extra=extra))
    return tmp_path / "case.toml"


def run_cli(*args):
    return subprocess.run([SPHHEAT, *map(str, args)], capture_output=True, text=True, timeout=600)


def test_check_prints_the_cloud_report(tmp_path):
    r = run_cli("check", make_case(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "cloud: 330 particles (interior 108, face 150, edge 64, corner 8) from 12 triangles" in r.stdout
    assert "relative error" in r.stdout and "smallest spacing 1 dx" in r.stdout
    assert "6 patches: sides_1 " in r.stdout and "top 66" in r.stdout


def test_run_matches_python_and_expands_groups(tmp_path):
    case = make_case(tmp_path)
    r = run_cli("run", case, "--out", tmp_path / "out", "--quiet")
    assert r.returncode == 0, r.stderr
    s = sh.Solver.from_surface(str(tmp_path / "part.stl"), 0.1)
    s.set_material(1.0, 1.0, 1.0)
    s.set_flux("top", 1.0)
    s.set_convection([p for p in s.patch_names if p.startswith("sides_")], 1.0, 0.0)
    s.temperature = np.ones(s.n_particles)
    s.advance(0.02, 0.001)
    m = meshio.read(sorted((tmp_path / "out").glob("fields_*.vtu"))[-1])
    assert np.allclose(m.points, s.positions, atol=1e-12)
    assert np.abs(m.point_data["T"] - s.temperature).max() < 1e-12


def test_scale_key_and_inward_warning(tmp_path):
    """A file in mm with scale = 1e-3 gives the same cloud as one in m; an inward surface is
    flipped with a warning on stderr."""
    case = make_case(tmp_path, extra="scale = 1e-3\n", flip=True, scale=1000.0)
    r = run_cli("check", case)
    assert r.returncode == 0, r.stderr
    assert "warning:" in r.stderr and "wound inward" in r.stderr
    assert "cloud: 330 particles (interior 108, face 150, edge 64, corner 8)" in r.stdout


@pytest.mark.parametrize("extra, message", [
    ("feature_angle = 200\n", r"case.toml:5: geometry.feature_angle: must be below 180 degrees"),
    ("colour = 1\n", r"case.toml:5: unknown key 'geometry.colour'"),
])
def test_bad_surface_keys_are_named(tmp_path, extra, message):
    r = run_cli("check", make_case(tmp_path, extra=extra))
    assert r.returncode != 0
    assert pytest.importorskip("re").search(message, r.stderr), r.stderr


def test_bad_surface_is_named(tmp_path):
    case = make_case(tmp_path)
    write_stl_ascii(tmp_path / "part.stl", {"p": box_triangles([0, 0, 0], [1, 1, 1])[1:]})
    r = run_cli("check", case)
    assert r.returncode != 0
    assert "part.stl: 3 edges are on one triangle only (the surface is open)" in r.stderr
