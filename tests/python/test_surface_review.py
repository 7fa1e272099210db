"""Surface reading, as found by an independent review: rounded coordinates are no false
self-intersection, a zero-thickness sheet is warned about, the solver's report carries the overlap
volume, an empty patch takes data of length 0, a forgotten scale is refused before any memory
is taken, the winding of the file does not change the cloud, and the cloud .vtu opens in meshio.

Truths used: a part meshed by gmsh and written with 4 decimals is a valid closed surface (its
triangles neither cross nor touch in exact rational arithmetic); two boxes overlapping in a
0.5 x 0.7 x 0.8 block share 0.28; a sheet of two triangles, written on both sides, has twice
their area and no volume; the same triangles wound the other way are the same solid.
"""

import math
import shutil
import subprocess
from collections import defaultdict, deque

import numpy as np
import pytest

import sphheat_core as sh
from surface_meshes import box_tris, manifold_tris, write_stl_binary

SPHHEAT = shutil.which("sphheat")


# --- 1. exact triangle-triangle tests -----------------------------------------------------------

def _gmsh_fillet_block():
    """A 20 x 12 x 8 block (mm) with four rounded edges and a chamfer groove, meshed by gmsh
    (surface by surface, each surface's triangles in turn), wound consistently and outward."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("fillet")
        occ = gmsh.model.occ
        b = occ.addBox(0, 0, 0, 20, 12, 8)
        occ.synchronize()
        edges = [e[1] for e in gmsh.model.getEntities(1)]
        f = occ.fillet([b], edges[:4], [2.0])
        occ.synchronize()
        w = occ.addBox(-1, -1, -1, 30, 2, 2)
        occ.rotate([(3, w)], 0, 0, 0, 1, 0, 0, math.pi / 4)
        occ.translate([(3, w)], 0, 0, 8)
        occ.cut(f, [(3, w)])
        occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMax", 1.0)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.25)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 24)
        gmsh.model.mesh.generate(2)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        idx = {int(t): i for i, t in enumerate(tags)}
        v = coords.reshape(-1, 3)
        faces, groups = [], []
        for _, vol in gmsh.model.getEntities(3):
            for _, s in gmsh.model.getBoundary([(3, vol)], oriented=True):
                _, _, nodes = gmsh.model.mesh.getElements(2, abs(s))
                tri = np.array([idx[int(t)] for t in nodes[0]]).reshape(-1, 3)
                faces.append(tri[:, ::-1] if s < 0 else tri)
                groups += [abs(s)] * len(tri)
    finally:
        gmsh.finalize()
    f = np.vstack(faces)
    groups = np.array(groups)

    def volume(ff):
        return np.einsum("ij,ij->i", v[ff[:, 0]], np.cross(v[ff[:, 1]], v[ff[:, 2]])).sum() / 6

    if volume(f) < 0:
        f = f[:, ::-1]
    # Consistent winding across the surfaces' seams (breadth first from each triangle not seen).
    at_edge = defaultdict(list)
    for t in range(len(f)):
        for k in range(3):
            a, b = f[t, k], f[t, (k + 1) % 3]
            at_edge[(min(a, b), max(a, b))].append(t)
    seen = np.zeros(len(f), bool)
    comp = -np.ones(len(f), int)
    for start in range(len(f)):
        if seen[start]:
            continue
        seen[start] = True
        comp[start] = start
        todo = deque([start])
        while todo:
            t = todo.popleft()
            for k in range(3):
                a, b = f[t, k], f[t, (k + 1) % 3]
                for u in at_edge[(min(a, b), max(a, b))]:
                    if u == t or seen[u]:
                        continue
                    fu = list(f[u])
                    if fu[(fu.index(a) + 1) % 3] == b:
                        f[u] = f[u][::-1]
                    seen[u] = True
                    comp[u] = start
                    todo.append(u)
    for c in np.unique(comp):
        sel = comp == c
        if volume(f[sel]) < 0:
            f[sel] = f[sel][:, ::-1]
    return v, f, groups


def test_coordinates_rounded_to_4_decimals_are_no_self_intersection(tmp_path):
    """Written with 4 decimals and read in metres, one vertex of a triangle lies (to round-off)
    in the plane of a non-adjacent one and on the line of one of its sides, outside that side:
    floating-point orientation signs called the pair crossing ('the surface intersects
    itself'); the exact signs find that they neither cross nor touch."""
    v, f, groups = _gmsh_fillet_block()
    v = np.round(v, 4)
    lines = []
    for g in np.unique(groups):
        lines.append(f"solid g{g}")
        for t in f[groups == g]:
            lines += ["facet normal 0 0 0", " outer loop"]
            lines += ["  vertex %.4f %.4f %.4f" % tuple(q) for q in v[t]]
            lines += [" endloop", "endfacet"]
        lines.append(f"endsolid g{g}")
    path = tmp_path / "fillet_mm.stl"
    path.write_text("\n".join(lines) + "\n")
    d = sh.surface_cloud(str(path), 8e-4, scale=1e-3)
    r = d["report"]
    assert r["n_shells"] == 1 and r["n_bodies"] == 1
    # Measured: 4379 particles, volume error 0 (the boundary volumes make up the mesh volume).
    assert 4379 / 1.5 < len(d["volumes"]) < 4379 * 1.5
    assert r["volume_error"] < 1e-9


# --- 2. zero-thickness sheets --------------------------------------------------------------------

def test_zero_thickness_fin_is_warned_with_its_area_and_place(tmp_path):
    """A unit cube with a 1 x 1 fin of no thickness on its top edge, written as two triangles and
    their reversed copies: the reader drops the cancelling pairs (the cube alone is the solid),
    and says so, with the sheet's area on both sides (2, a quarter of the file's 8) and its box."""
    cube = box_tris([0, 0, 0], [1, 1, 1])
    fin = np.array([[[0, 1, 1], [1, 1, 1], [1, 2, 1]], [[0, 1, 1], [1, 2, 1], [0, 2, 1]]], float)
    write_stl_binary(tmp_path / "fin.stl", np.concatenate([cube, fin, fin[:, ::-1]]))
    with pytest.warns(UserWarning, match=r"2 pairs of coincident triangles wound in opposite senses \(triangles 12 and 14, \.\.\.\) "
                      r"form a zero-thickness sheet outside the solid, between \(0, 1, 1\) and \(1, 2, 1\); dropped: "
                      r"its area 2 \(both sides, 25 % of the file's surface\)"):
        d = sh.surface_cloud(str(tmp_path / "fin.stl"), 0.125)
    assert d["report"]["n_duplicate_dropped"] == 4
    assert np.isclose(d["volumes"].sum(), 1.0)


# --- 3. the solver's report of a surface --------------------------------------------------------

def test_solver_report_carries_the_surface_reading(tmp_path):
    """Two boxes overlapping in 0.5 x 0.7 x 0.8 = 0.28: Solver.cloud_report() gives the overlap
    volume, shells and warnings of the reading (it recounted the cloud alone and said 0.0)."""
    tris = np.concatenate([box_tris([0, 0, 0], [1, 1, 1]), box_tris([0.5, 0.3, 0.2], [1.5, 1.3, 1.2])])
    write_stl_binary(tmp_path / "boxes.stl", tris)
    with pytest.warns(UserWarning, match="overlap volume 0.28 "):
        s = sh.Solver.from_surface(str(tmp_path / "boxes.stl"), 0.1)
    r = s.cloud_report()
    # Measured 0.28 to 2e-14: the boxes' faces lie on the planes of the overlap lattice's cells.
    assert r["overlap_volume"] == pytest.approx(0.28, abs=1e-9)
    # The enclosed volume is the float32 corners' (binary STL): 1.72 to 1.5e-8.
    assert (r["n_shells"], r["n_bodies"], r["n_triangles"]) == (2, 1, 24)
    assert any("overlap volume 0.28" in w for w in r["warnings"])
    assert r["dx"] == 0.1 and r["exact_volume"] == pytest.approx(2 - 0.28, abs=3e-8)
    assert r["n_interior"] + r["n_face"] + r["n_edge"] + r["n_corner"] == s.n_particles
    # A solver made otherwise has no surface fields.
    assert sh.Solver.box((0, 0, 0), (1, 1, 1), 0.25).cloud_report()["overlap_volume"] == 0.0


# --- 4. patches without particles ---------------------------------------------------------------

def test_empty_patch_takes_data_of_length_zero(tmp_path):
    """Two unit cubes sharing a face triangulated differently on each side (the second refined):
    the shared face's patches hold no particle. Per-patch data of length 0 are accepted there,
    and refused (naming the patch and the count it needs) on a patch that has particles."""
    m3 = pytest.importorskip("manifold3d")
    c1 = m3.Manifold.cube([1, 1, 1])
    c2 = m3.Manifold.cube([1, 1, 1]).translate([1, 0, 0]).refine(2)
    write_stl_binary(tmp_path / "touch.stl", np.concatenate([manifold_tris(c1), manifold_tris(c2)]))
    with pytest.warns(UserWarning, match="intersect or touch"):
        s = sh.Solver.from_surface(str(tmp_path / "touch.stl"), 0.1)
    counts = {p: len(s.patch_particles(p)) for p in s.patch_names}
    empty = [p for p, n in counts.items() if n == 0]
    assert empty, counts
    s.set_material(1.0, 1.0, 1.0)
    for p, n in counts.items():
        s.set_convection(p, alpha=np.full(n, 10.0), ambient=np.full(n, 1.0))
    s.set_flux(empty[0], q=np.zeros(0))
    s.advance(1e-3, 1e-4)
    assert np.all(np.isfinite(s.temperature))
    full = next(p for p, n in counts.items() if n > 1)
    with pytest.raises(ValueError, match=f"convection ambient on patch '{full}' has 0 values; give {counts[full]} "):
        s.set_convection(full, alpha=10.0, ambient=np.zeros(0))


# --- 5. a forgotten scale ------------------------------------------------------------------------

def test_forgotten_scale_is_refused_with_the_estimate(tmp_path):
    """A 20 x 12 x 8 block in mm read without scale at dx = 1 mm (in metres) would need about
    1.9e12 particles: refused at once with the estimate, the extent, dx and the likely fix
    (it was a bare MemoryError after seconds)."""
    write_stl_binary(tmp_path / "block_mm.stl", box_tris([0, 0, 0], [20, 12, 8]))
    with pytest.raises(ValueError, match=r"block_mm.stl: at dx = 0.001 the part \(bounding box 20 x 12 x 8, volume 1920\) "
                       r"would need about 1.92e\+12 particles .* use dx above .*read it with scale = 1e-3"):
        sh.Solver.from_surface(str(tmp_path / "block_mm.stl"), 1e-3)
    # With the scale it builds.
    assert sh.Solver.from_surface(str(tmp_path / "block_mm.stl"), 1e-3, scale=1e-3).n_particles > 0


# --- 6. the file's winding ------------------------------------------------------------------------

def test_the_cloud_does_not_depend_on_the_winding(tmp_path):
    """A tube (curved faces: random candidates per triangle) wound outward, and the same
    triangles wound inward (flipped back by the reader, with a warning): the same cloud, bit
    for bit (3745 against 3718 particles before)."""
    m3 = pytest.importorskip("manifold3d")
    tube = m3.Manifold.cylinder(15.0, 10.0, 10.0, 48) - m3.Manifold.cylinder(17.0, 4.0, 4.0, 24).translate([0, 0, -1])
    tris = manifold_tris(tube).astype(np.float32).astype(float)
    write_stl_binary(tmp_path / "out.stl", tris)
    write_stl_binary(tmp_path / "in.stl", tris[:, ::-1])
    a = sh.surface_cloud(str(tmp_path / "out.stl"), 1.1, threads=1)
    with pytest.warns(UserWarning, match="wound inward"):
        b = sh.surface_cloud(str(tmp_path / "in.stl"), 1.1, threads=1)
    for key in ["positions", "volumes", "boundary_particle", "boundary_patch", "boundary_normal"]:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert a["patch_names"] == b["patch_names"]


# --- 7. the cloud file in meshio -----------------------------------------------------------------

@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat command is not installed")
def test_cloud_vtu_opens_in_meshio_with_the_patch_names(tmp_path):
    """`sphheat check --write-cloud` writes a .vtu that meshio reads (it refuses VTK's String
    arrays): the patch names as character codes and one field array 'patch_id:NAME' per patch;
    the file still reads back as a particle cloud, and so does one in the former String form."""
    meshio = pytest.importorskip("meshio")
    write_stl_binary(tmp_path / "box.stl", box_tris([0, 0, 0], [1, 0.5, 0.4]))
    (tmp_path / "case.toml").write_text('[geometry]\ntype = "surface"\nfile = "box.stl"\ndx = 0.1\n[material]\nconductivity = 1.0\n'
                                        '[[boundary]]\npatches = "all"\nkind = "convection"\nalpha = 1.0\nambient = 0.0\n'
                                        '[time]\nt_end = 0.01\ndt = 0.001\n')
    r = subprocess.run([SPHHEAT, "check", "case.toml", "--write-cloud", "cloud.vtu"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    s = sh.Solver.from_surface(str(tmp_path / "box.stl"), 0.1)
    m = meshio.read(tmp_path / "cloud.vtu")
    names = bytes(m.field_data["patch_names"]).decode().split("\0")[:-1]
    assert names == s.patch_names
    for k, name in enumerate(names):
        assert m.field_data[f"patch_id:{name}"].tolist() == [k]
    np.testing.assert_array_equal(m.points, s.positions)
    np.testing.assert_array_equal(m.point_data["volume"], s.volumes)
    # Read back as a particle cloud: the new form, and the former String form.
    text = (tmp_path / "cloud.vtu").read_text()
    start, end = text.index('<DataArray type="UInt8" Name="patch_names"'), text.index("</FieldData>")
    codes = text[start:text.index("</DataArray>", start)].split(">")[1]
    old = text[:start] + f'<DataArray type="String" Name="patch_names" NumberOfTuples="{len(names)}" format="ascii">{codes}</DataArray>\n    ' + text[end:]
    (tmp_path / "old.vtu").write_text(old)
    for cloud in ["cloud.vtu", "old.vtu"]:
        (tmp_path / "p.toml").write_text(f'[geometry]\ntype = "particles"\nparticles = "{cloud}"\n[method]\nh = 0.1\n'
                                         '[[boundary]]\npatches = "all"\nkind = "convection"\nalpha = 1.0\nambient = 0.0\n'
                                         '[time]\nt_end = 0.01\ndt = 0.001\n')
        r = subprocess.run([SPHHEAT, "check", "p.toml"], cwd=tmp_path, capture_output=True, text=True)
        assert r.returncode == 0, (cloud, r.stderr)
        for name, count in s.cloud_report()["n_per_patch"].items():
            assert f"{name} {count}" in r.stdout, (cloud, r.stdout)
