"""Several shells in one surface file (issue 17): disjoint shells are bodies, nested shells are
cavities, overlapping shells are united (or kept apart), and concave junctions are not "too thin".

Truths used: box volumes and their intersections in closed form; the cloud's volumes add up to the
solid's volume by construction, so the union's volume error is the overlap estimate's error.
"""

import re
import warnings

import numpy as np
import pytest

import sphheat_core as sh
from surface_meshes import box_tris, manifold_tris, write_stl_binary

manifold3d = pytest.importorskip("manifold3d")


def test_two_disjoint_boxes_are_two_bodies(tmp_path):
    tris = np.concatenate([box_tris([0, 0, 0], [1, 1, 1]), box_tris([2, 0, 0], [3, 0.5, 1])])
    write_stl_binary(tmp_path / "two.stl", tris)
    c = sh.surface_cloud(str(tmp_path / "two.stl"), 0.125)
    assert c["body_names"] == ["body1", "body2"]
    ids = np.asarray(c["body_ids"])
    x = c["positions"]
    assert np.all(ids[x[:, 0] < 1.5] == 0) and np.all(ids[x[:, 0] > 1.5] == 1)
    assert sorted(c["patch_names"]) == sorted([f"body{b}.surface_{k}" for b in (1, 2) for k in range(1, 7)])
    # Exact: 1 and 0.5, each body's volumes add up to its own.
    assert c["volumes"][ids == 0].sum() == pytest.approx(1.0, rel=1e-12)
    assert c["volumes"][ids == 1].sum() == pytest.approx(0.5, rel=1e-12)
    s = sh.Solver.from_surface(str(tmp_path / "two.stl"), 0.125)
    assert s.body_names == ["body1", "body2"]
    assert np.array_equal(np.sort(np.asarray(s.body_ids)), np.sort(ids))


def test_nested_box_is_a_cavity(tmp_path):
    """[0, 3]^3 with [1, 2]^3 inside, both written outward: the inner shell is a cavity (flipped,
    with a warning); one body of volume 27 - 1 = 26, no particle inside the cavity."""
    tris = np.concatenate([box_tris([0, 0, 0], [3, 3, 3]), box_tris([1, 1, 1], [2, 2, 2])])
    write_stl_binary(tmp_path / "hollow.stl", tris)
    with pytest.warns(UserWarning, match="is a cavity inside"):
        c = sh.surface_cloud(str(tmp_path / "hollow.stl"), 0.25)
    assert c["body_names"] == ["body1"]
    assert c["report"]["volume"] == pytest.approx(26.0, rel=1e-12)
    x = c["positions"]
    assert not np.any(np.all((x > 1 + 1e-9) & (x < 2 - 1e-9), axis=1))
    # Cavity particles' normals point into the cavity (out of the solid): on x = 1, -... no, +x? The
    # cavity wall x = 1 faces the solid on x < 1, so its outward normal is +x.
    bp, bn = c["boundary_particle"], c["boundary_normal"]
    on = np.isclose(x[bp, 0], 1.0) & np.all((x[bp, 1:] > 1.1) & (x[bp, 1:] < 1.9), axis=1)
    assert on.sum() > 0 and np.allclose(bn[on], [1, 0, 0])


def overlap_pair(tmp_path):
    """[0, 1]^3 and a unit box shifted by (0.53, 0.21, 0.37): overlap 0.47 * 0.79 * 0.63."""
    tris = np.concatenate([box_tris([0, 0, 0], [1, 1, 1]), box_tris([0.53, 0.21, 0.37], [1.53, 1.21, 1.37])])
    write_stl_binary(tmp_path / "over.stl", tris)
    return tmp_path / "over.stl", 0.47 * 0.79 * 0.63


def test_overlapping_boxes_are_united(tmp_path):
    path, exact = overlap_pair(tmp_path)
    with pytest.warns(UserWarning, match="1 pair of shells intersect or touch") as rec:
        c = sh.surface_cloud(str(path), 0.1)
    msg = [str(w.message) for w in rec if "intersect or touch" in str(w.message)][0]
    est = float(re.search(r"overlap volume ([0-9.e+-]+)", msg).group(1))
    # Measured: 0.2375 against the exact 0.233919 (+1.5 %): cells of dx / 4 = 0.025 counted per
    # axis give 0.475 x 0.8 x 0.625, each side off by under half a cell. Bound: 1.5 x that.
    assert est == pytest.approx(exact, rel=0.023)
    assert c["body_names"] == ["body1"]
    # The particle volumes add up to 2 - estimate: 0.2 % from the exact union 2 - 0.233919.
    assert c["report"]["volume"] == pytest.approx(2.0 - est, rel=1e-6)  # est printed to 4 digits; float32 corners
    assert c["report"]["volume"] == pytest.approx(2.0 - exact, rel=0.003)
    # No particle of the union is inside both boxes' surfaces' clearance... the boundary particles
    # of each box inside the other are gone: none strictly inside the other box by > 0.05.
    x = c["positions"][np.unique(c["boundary_particle"])]
    inside_a = np.all((x > 0.05) & (x < 0.95), axis=1)
    inside_b = np.all((x > np.array([0.58, 0.26, 0.42])) & (x < np.array([1.48, 1.16, 1.32])), axis=1)
    assert not np.any(inside_a) and not np.any(inside_b)


def test_overlapping_boxes_kept_apart(tmp_path):
    path, exact = overlap_pair(tmp_path)
    with pytest.warns(UserWarning, match="kept as separate bodies"):
        c = sh.surface_cloud(str(path), 0.1, bodies="keep")
    ids = np.asarray(c["body_ids"])
    assert c["body_names"] == ["body1", "body2"]
    v = c["volumes"]
    # body1 keeps its whole unit volume; body2 the rest of its box.
    assert v[ids == 0].sum() == pytest.approx(1.0, rel=1e-12)
    assert v[ids == 1].sum() == pytest.approx(1.0 - exact, rel=0.01)
    with pytest.raises(ValueError, match='bodies = "glue"; expected "union" or "keep"'):
        sh.surface_cloud(str(path), 0.1, bodies="glue")


# --- concave junctions and thin walls ------------------------------------------------------------

def rib_plate(angle_deg):
    """A plate 4 x 2 x 0.5 with a rib 0.6 thick leaning at angle_deg to it (manifold3d union)."""
    m3 = manifold3d.Manifold
    plate = m3.cube([4.0, 2.0, 0.5])
    rib = m3.cube([0.6, 2.0, 2.5]).rotate([0.0, -(90.0 - angle_deg), 0.0]).translate([2.0, 0.0, 0.3])
    return manifold_tris(plate + rib)


@pytest.mark.parametrize("angle", [45, 30])
def test_leaning_rib_on_a_plate_builds(tmp_path, angle):
    """The rib meets the plate at a concave edge of air angle `angle`; nothing there is thin
    (rib 0.6 = 3 dx, plate 0.5 = 2.5 dx), so the cloud builds and keeps >= 0.3 dx spacing."""
    write_stl_binary(tmp_path / "rib.stl", rib_plate(angle))
    c = sh.surface_cloud(str(tmp_path / "rib.stl"), 0.2)
    assert c["report"]["min_spacing_over_dx"] >= 0.3


def test_boss_on_a_disc_builds(tmp_path):
    m3 = manifold3d.Manifold
    part = m3.cylinder(0.5, 2.0, 2.0, 64) + m3.cylinder(1.2, 0.6, 0.6, 48).translate([0.5, 0.3, 0.4])
    write_stl_binary(tmp_path / "boss.stl", manifold_tris(part))
    c = sh.surface_cloud(str(tmp_path / "boss.stl"), 0.15)
    assert c["report"]["min_spacing_over_dx"] >= 0.3


@pytest.mark.parametrize("t_over_dx", [2.0, 1.0])
def test_wall_of_one_or_two_dx_builds(tmp_path, t_over_dx):
    """A plate 2 x 2 x t at dx = 0.1 with t = 2 dx and 1 dx, tilted so its faces are off the
    lattice: it builds at the uniform spacing."""
    m = manifold3d.Manifold.cube([2.0, 2.0, t_over_dx * 0.1]).rotate([17.0, 11.0, 0.0])
    write_stl_binary(tmp_path / "wall.stl", manifold_tris(m))
    c = sh.surface_cloud(str(tmp_path / "wall.stl"), 0.1)
    assert c["report"]["min_spacing_over_dx"] >= 0.3


def test_thin_wall_is_too_thin(tmp_path):
    """A wall 0.02 = 0.2 dx thick: 'too thin', with the place and the spacing."""
    m = manifold3d.Manifold.cube([2.0, 2.0, 0.02]).rotate([17.0, 11.0, 0.0])
    write_stl_binary(tmp_path / "foil.stl", manifold_tris(m))
    with pytest.raises(ValueError, match=r"foil.stl: the part is too thin for dx = 0.1 near \(.*\): particles \d+ and \d+ .* are only 0\.[0-2]\d* dx apart"):
        sh.surface_cloud(str(tmp_path / "foil.stl"), 0.1)


def test_case_file_groups_expand_over_bodies(tmp_path):
    """Two boxes with groups 'top' and 'sides' in one ASCII STL: the case file's boundaries on
    'top' and 'sides' reach every body's patches (body1.top, body2.sides_3, ...), and 'sphheat
    run' solves; the cloud report names 2 shells and 2 bodies."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    from heat_sink.surface_tools import write_stl_ascii as write_groups

    # The executable installed with this Python's sphheat_core, else the one on PATH.
    exe = Path(sys.executable).parent / "sphheat"
    exe = str(exe) if exe.exists() else shutil.which("sphheat")
    if exe is None:
        pytest.skip("the sphheat executable is not on PATH (pip install .)")
    a, b = box_tris([0, 0, 0], [1, 0.5, 0.4]), box_tris([2, 0, 0], [3, 0.5, 0.4])
    # faces z-, z+, y-, y+, x-, x+ (2 triangles each): "top" is y- here, as in test_surface_cli.
    groups = {"sides": np.concatenate([a[:2], a[4:], b[:2], b[4:]]), "top": np.concatenate([a[2:4], b[2:4]])}
    write_groups(tmp_path / "part.stl", groups)
    (tmp_path / "case.toml").write_text(
        '[geometry]\ntype = "surface"\nfile = "part.stl"\ndx = 0.1\n\n[material]\nconductivity = 1.0\n\n'
        '[initial]\ntemperature = 1.0\n\n[[boundary]]\npatches = ["top"]\nkind = "flux"\nq = 1.0\n\n'
        '[[boundary]]\npatches = ["sides"]\nkind = "convection"\nalpha = 1.0\nambient = 0.0\n\n'
        '[time]\nt_end = 0.004\ndt = 0.001\n'
    )
    r = subprocess.run([exe, "check", str(tmp_path / "case.toml")], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "2 shells, 2 bodies" in r.stdout and "body2.top" in r.stdout
    r = subprocess.run([exe, "run", str(tmp_path / "case.toml")], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
