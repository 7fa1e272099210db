"""Reading surfaces (issue 17): vertex welding, the dropped-triangle counts, binary STL
recognition, every format giving the same cloud, and each broken file its own error.

Truths used: the same triangles written in seven forms must give the bit-identical cloud (the
reader's job is only to recover them); a box written as 6 quads is the 12-triangle box (fan split);
a cube has 8 vertices and 12 triangles once welded.
"""

import numpy as np
import pytest

import sphheat_core as sh
from surface_meshes import (box_quads, box_tris, manifold_tris, weld, write_obj, write_off, write_ply,
                            write_stl_ascii, write_stl_binary)

manifold3d = pytest.importorskip("manifold3d")


def bracket_tris():
    """An L-bracket with a through hole (manifold3d), coordinates rounded to float32 so that
    every format (binary STL stores float32) carries the same numbers."""
    m3 = manifold3d.Manifold
    body = m3.cube([2.0, 1.0, 0.4]) + m3.cube([0.4, 1.0, 1.5])
    hole = m3.cylinder(1.0, 0.25, 0.25, 32).translate([1.3, 0.5, -0.3])
    tris = manifold_tris(body - hole)
    return tris.astype(np.float32).astype(float)


FORMATS = ["stl_binary", "stl_ascii", "obj", "ply_ascii", "ply_le", "ply_be", "off"]


def write_as(fmt, path_stem, tris):
    v, f = weld(tris)
    if fmt == "stl_binary":
        p = path_stem.with_suffix(".stl")
        write_stl_binary(p, tris)
    elif fmt == "stl_ascii":
        p = path_stem.with_suffix(".stl")
        write_stl_ascii(p, tris)
    elif fmt == "obj":
        p = path_stem.with_suffix(".obj")
        write_obj(p, v, f)
    elif fmt == "off":
        p = path_stem.with_suffix(".off")
        write_off(p, v, f)
    else:
        p = path_stem.with_suffix(".ply")
        write_ply(p, v, f, {"ply_ascii": "ascii", "ply_le": "binary_little_endian", "ply_be": "binary_big_endian"}[fmt])
    return p


def test_every_format_gives_the_same_cloud(tmp_path):
    """The bracket in 7 forms at dx = 0.1: the same positions, volumes and patches, bit for bit."""
    tris = bracket_tris()
    ref = None
    for fmt in FORMATS:
        c = sh.surface_cloud(str(write_as(fmt, tmp_path / fmt, tris)), 0.1)
        if ref is None:
            ref = c
            assert c["report"]["n_shells"] == 1 and c["report"]["n_bodies"] == 1
            continue
        assert np.array_equal(c["positions"], ref["positions"]), fmt
        assert np.array_equal(c["volumes"], ref["volumes"]), fmt
        assert np.array_equal(c["boundary_patch"], ref["boundary_patch"]), fmt
        assert c["patch_names"] == ref["patch_names"] or fmt == "stl_ascii"  # the ASCII solid's name is its group


def test_polygons_are_fanned(tmp_path):
    """A box as 6 quads in PLY and OFF: the cloud of the same box as 12 triangles."""
    c8, quads = box_quads([0, 0, 0], [1, 0.6, 0.4])
    write_ply(tmp_path / "q.ply", c8, quads, "binary_little_endian")
    write_off(tmp_path / "q.off", c8, quads)
    write_stl_binary(tmp_path / "t.stl", box_tris([0, 0, 0], [1, 0.6, 0.4]))
    ref = sh.surface_cloud(str(tmp_path / "t.stl"), 0.1)
    for name in ("q.ply", "q.off"):
        c = sh.surface_cloud(str(tmp_path / name), 0.1)
        assert len(c["positions"]) == len(ref["positions"]) == 11 * 7 * 5
        assert c["report"]["volume"] == pytest.approx(0.24, rel=1e-12)


def test_binary_stl_with_solid_header_and_trailing_bytes(tmp_path):
    """A binary STL whose header begins with 'solid' and that has 7 bytes after its triangles is
    read as binary (same cloud), with a warning about the ignored bytes."""
    tris = box_tris([0, 0, 0], [1, 1, 1])
    write_stl_binary(tmp_path / "plain.stl", tris)
    write_stl_binary(tmp_path / "odd.stl", tris, header=b"solid exported by CAD", trailing=b"\0" * 7)
    ref = sh.surface_cloud(str(tmp_path / "plain.stl"), 0.25)
    with pytest.warns(UserWarning, match="7 bytes after the 12 triangles"):
        c = sh.surface_cloud(str(tmp_path / "odd.stl"), 0.25)
    assert np.array_equal(c["positions"], ref["positions"])


def test_truncated_binary_stl(tmp_path):
    write_stl_binary(tmp_path / "cut.stl", box_tris([0, 0, 0], [1, 1, 1]))
    data = (tmp_path / "cut.stl").read_bytes()
    (tmp_path / "cut.stl").write_bytes(data[:-20])
    with pytest.raises(ValueError, match=r"cut.stl: truncated binary STL: the header announces 12 triangles"):
        sh.surface_cloud(str(tmp_path / "cut.stl"), 0.25)


@pytest.mark.parametrize("offset, welds", [(1e-12, True), (1e-3, False)])
def test_weld_tolerance(tmp_path, offset, welds):
    """Each STL corner moved by its own offset along x: corners 1e-12 apart merge (1e-7 of the
    diagonal is 1.7e-7), so the cube is closed; 1e-3 apart they stay apart and the surface is open."""
    tris = box_tris([0, 0, 0], [1, 1, 1]).copy()
    tris[:, :, 0] += offset * np.arange(36).reshape(12, 3) / 36
    write_stl_ascii(tmp_path / "w.stl", tris)
    if welds:
        c = sh.surface_cloud(str(tmp_path / "w.stl"), 0.25)
        assert len(c["positions"]) == 5**3
        assert c["report"]["n_welded"] > 0
        with pytest.raises(ValueError, match="one triangle only"):  # bit-equal merging only
            sh.surface_cloud(str(tmp_path / "w.stl"), 0.25, weld_tolerance=0.0)
    else:
        with pytest.raises(ValueError, match="on one triangle only"):
            sh.surface_cloud(str(tmp_path / "w.stl"), 0.25)


def test_dropped_triangles_are_counted(tmp_path):
    """A cube with one triangle repeated, one zero-area triangle and one pair of opposite copies
    of a triangle off the surface (a zero-thickness sheet, warned about): 1 + 2 repeats, 1 zero area."""
    tris = box_tris([0, 0, 0], [1, 1, 1])
    extra = np.array([[[2, 2, 2], [3, 2, 2], [2, 3, 2]]], float)
    bad = np.concatenate([tris, tris[:1], [[tris[0, 0], tris[0, 0], tris[0, 1]]], extra, extra[:, [0, 2, 1]]])
    write_stl_binary(tmp_path / "d.stl", bad)
    with pytest.warns(UserWarning, match="zero-thickness sheet"):
        r = sh.surface_cloud(str(tmp_path / "d.stl"), 0.25)["report"]
    assert (r["n_duplicate_dropped"], r["n_zero_area_dropped"]) == (3, 1)
    assert "1 zero-area and 3 repeated triangles dropped" in r["text"]


# --- each broken file its own error ------------------------------------------------------------

def test_open_surface_names_the_edge_and_triangle(tmp_path):
    write_stl_binary(tmp_path / "open.stl", box_tris([0, 0, 0], [1, 1, 1])[1:])
    with pytest.raises(ValueError, match=r"open.stl: 3 edges are on one triangle only \(the surface is open\): the edge from .* of triangle \d+") as e:
        sh.surface_cloud(str(tmp_path / "open.stl"), 0.25)
    assert "close the surface" in str(e.value)


def test_non_manifold_surface(tmp_path):
    """Two cubes sharing one edge (welded): 4 triangles on that edge."""
    tris = np.concatenate([box_tris([0, 0, 0], [1, 1, 1]), box_tris([1, 1, 0], [2, 2, 1])])
    write_stl_binary(tmp_path / "nm.stl", tris)
    with pytest.raises(ValueError, match=r"shared by more than two triangles \(non-manifold\): the edge from \(1, 1, 0\) to \(1, 1, 1\) .*of triangles \d+, \d+, \d+ and \d+"):
        sh.surface_cloud(str(tmp_path / "nm.stl"), 0.25)


def test_inconsistent_winding(tmp_path):
    tris = box_tris([0, 0, 0], [1, 1, 1])
    tris[3] = tris[3][[0, 2, 1]]
    write_stl_binary(tmp_path / "w.stl", tris)
    with pytest.raises(ValueError, match=r"wound in opposite senses \(inconsistent orientation\): the edge .* of triangles 3 and \d+"):
        sh.surface_cloud(str(tmp_path / "w.stl"), 0.25)


def test_self_intersecting_shell(tmp_path):
    """A subdivided sphere with one vertex pushed through the far side: closed, manifold and
    consistently wound, but its triangles cross."""
    m = manifold3d.Manifold.sphere(1.0, 24)
    tris = manifold_tris(m)
    top = np.argmax(tris[:, :, 2].max(axis=1))
    apex = tris[top][np.argmax(tris[top][:, 2])].copy()
    tris[np.all(tris == apex, axis=2)] = [0.05, 0.03, -1.6]
    write_stl_binary(tmp_path / "dent.stl", tris)
    with pytest.raises(ValueError, match=r"dent.stl: the surface intersects itself: triangle \d+ \(centroid .*\) crosses triangle \d+"):
        sh.surface_cloud(str(tmp_path / "dent.stl"), 0.2)


def test_torus_is_not_self_intersecting(tmp_path):
    """A valid torus (manifold3d revolve) builds: no false self-intersection."""
    circle = [[1.0 + 0.35 * np.cos(a), 0.35 * np.sin(a)] for a in np.linspace(0, 2 * np.pi, 24, endpoint=False)]
    torus = manifold3d.Manifold.revolve(manifold3d.CrossSection([circle]), 48)
    write_stl_binary(tmp_path / "torus.stl", manifold_tris(torus))
    c = sh.surface_cloud(str(tmp_path / "torus.stl"), 0.1)
    assert c["report"]["n_shells"] == 1 and not c["report"]["warnings"]


def test_malformed_ply_and_off(tmp_path):
    c8, quads = box_quads([0, 0, 0], [1, 1, 1])
    bad = quads.copy()
    bad[2, 1] = 99
    write_ply(tmp_path / "bad.ply", c8, bad, "ascii")
    with pytest.raises(ValueError, match=r"bad.ply:22: vertex id 99 outside 0..7"):
        sh.surface_cloud(str(tmp_path / "bad.ply"), 0.25)
    write_ply(tmp_path / "bad_le.ply", c8, bad, "binary_little_endian")
    with pytest.raises(ValueError, match=r"bad_le.ply: face 2: vertex id 99 outside 0..7"):
        sh.surface_cloud(str(tmp_path / "bad_le.ply"), 0.25)
    write_off(tmp_path / "bad.off", c8, bad)
    with pytest.raises(ValueError, match=r"bad.off:14: face 2: vertex id 99 outside 0..7"):
        sh.surface_cloud(str(tmp_path / "bad.off"), 0.25)
    write_ply(tmp_path / "good_le.ply", c8, quads, "binary_little_endian")
    (tmp_path / "short.ply").write_bytes((tmp_path / "good_le.ply").read_bytes()[:-10])
    with pytest.raises(ValueError, match=r"short.ply: the PLY file ends inside record 5 of element 'face'"):
        sh.surface_cloud(str(tmp_path / "short.ply"), 0.25)
    (tmp_path / "x.3mf").write_text("x")
    with pytest.raises(ValueError, match=r"unknown surface format '.3mf'; expected .stl, .obj, .ply or .off"):
        sh.surface_cloud(str(tmp_path / "x.3mf"), 0.25)
