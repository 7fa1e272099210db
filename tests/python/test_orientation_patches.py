"""Outward normals and finding patches (issue 17): the orientation check passes valid clouds at
concave edges and across small holes and still refuses flipped normals; patches are listed from a
surface file and chosen by place (`near`, `normal`) in Python and case files; `sphheat check
--write-cloud` writes the cloud before any solver is made.

Truths used: the clouds below are valid by construction (CSG shapes and surfaces, whose normals
are the shapes' own or oriented by signed volume), so every check must pass them; a normal
negated by hand points into the solid, so the check must refuse it; the patches of a box STL are
its six faces, with areas, centroids and normals known exactly.
"""

import re
import shutil
import subprocess

import numpy as np
import pytest

import sphheat_core as sh
from heat_sink.surface_tools import box_triangles, extrude_profile, write_stl_ascii

S = sh.shapes
DX = 0.1


def l_shape():
    """An L-bracket: one concave (270-degree) edge along z."""
    return S.Box((0, 0, 0), (2, 2, 1)) - S.Box((1, 1, -1), (3, 3, 2)).renamed("cut.")


def octant_cut():
    """A cube with one octant removed: three concave edges meeting at a concave corner."""
    return S.Box((-1, -1, -1), (1, 1, 1)) - S.Box((0, 0, 0), (2, 2, 2)).renamed("cut.")


def boss_on_disc():
    """A boss on a disc: a concave circular edge where they meet."""
    return S.Cylinder((0, 0, 0), 1.5, 0.5, (0, 0, 1)) | S.Cylinder((0, 0, 0.6), 0.5, 0.8, (0, 0, 1)).renamed("boss.")


def plate_with_small_holes():
    """A plate with through holes 2 dx and 3 dx across."""
    plate = S.Box((0, 0, 0), (2, 1, 0.5))
    a = S.Cylinder((0.6, 0.5, 0.25), 1.0 * DX, 2.0, (0, 0, 1)).renamed("hole2.")
    b = S.Cylinder((1.4, 0.5, 0.25), 1.5 * DX, 2.0, (0, 0, 1)).renamed("hole3.")
    return plate - a - b


def raised_strokes():
    """Two raised strokes 1.5 dx wide and 1.5 dx high, 0.8 dx apart, on a plate (embossed text):
    walls too thin for interior particles, facing solid across a gap."""
    plate = S.Box((0, 0, 0), (2, 1, 0.3))
    a = S.Box((0.5, 0.2, 0.25), (0.65, 0.8, 0.45)).renamed("stroke.")
    b = S.Box((0.73, 0.2, 0.25), (0.88, 0.8, 0.45)).renamed("stroke2.")
    return plate | a | b


PARTS = {"l_shape": l_shape, "octant_cut": octant_cut, "boss_on_disc": boss_on_disc, "small_holes": plate_with_small_holes,
         "raised_strokes": raised_strokes}


def old_check_refuses(c, h):
    """The check before issue 17: n . mean(x_j - x_i) > 1e-9 h for some membership (neighbours within 2h)."""
    x = c["positions"]
    off, idx = sh.find_neighbours(x, 2 * h)
    for i, n in zip(c["boundary_particle"], c["boundary_normal"]):
        mean = (x[idx[off[i]:off[i + 1]]] - x[i]).mean(axis=0)
        if n @ mean > 1e-9 * h:
            return True
    return False


def general(c, h, normal=None, **kw):
    """The cloud through the general constructor, whose normals are checked."""
    n = c["boundary_normal"] if normal is None else normal
    return sh.Solver(c["positions"], c["volumes"], h, np.asarray(c["boundary_particle"]), np.asarray(c["boundary_patch"]), n,
                     c["patch_names"], **kw)


@pytest.fixture(scope="module", params=list(PARTS))
def part(request):
    return request.param, PARTS[request.param]().cloud(DX)


@pytest.mark.parametrize("h_over_dx", [1.0, 1.5])
def test_valid_clouds_pass_the_check(part, h_over_dx):
    """Concave edges, a concave corner and holes 2 and 3 dx wide: the generator's cloud builds,
    and so does the same cloud given as arrays to the general constructor (checked normals)."""
    name, c = part
    sh.Solver.from_shape(PARTS[name](), DX, h_over_dx=h_over_dx)
    general(c, h_over_dx * DX)


def test_the_old_check_refused_these_clouds():
    """The parts above hold the cases of the issue: the old per-particle heuristic, evaluated
    here with its formula, refuses the boss on the disc and the plate with small holes at the
    default h = dx, and the raised strokes at both h (measured: exactly these four of the ten),
    which the test above passes."""
    refused = {(name, r) for name in PARTS for r in (1.0, 1.5) if old_check_refuses(PARTS[name]().cloud(DX), r * DX)}
    assert {("boss_on_disc", 1.0), ("small_holes", 1.0), ("raised_strokes", 1.0), ("raised_strokes", 1.5)} <= refused, refused


def test_l_shape_surface_passes(tmp_path):
    """The L-bracket as an STL (an extruded profile): Solver.from_surface builds, and its cloud
    passes the general constructor's check."""
    profile = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    write_stl_ascii(tmp_path / "l.stl", {"l": extrude_profile(profile, 0.0, 1.0)})
    sh.Solver.from_surface(str(tmp_path / "l.stl"), DX)
    c = sh.surface_cloud(str(tmp_path / "l.stl"), DX)
    general(c, DX)
    general(c, 1.5 * DX)


def face_membership(c, patch_name, k=0):
    """The k-th membership on patch `patch_name` whose particle lies on that patch only (on any
    number of patches where the patch has no such particle, as a stroke 1.5 dx high)."""
    p, patch = np.asarray(c["boundary_particle"]), np.asarray(c["boundary_patch"])
    on = patch == c["patch_names"].index(patch_name)
    single = np.bincount(p, minlength=len(c["positions"]))[p] == 1
    return np.flatnonzero(on & single)[k] if np.any(on & single) else np.flatnonzero(on)[k]


@pytest.mark.parametrize("name, patch", [("l_shape", "cut.x-"), ("octant_cut", "cut.z-"), ("small_holes", "hole2.side"),
                                         ("boss_on_disc", "boss.side"), ("raised_strokes", "stroke.x+")])
def test_one_flipped_normal_is_refused(name, patch):
    """One negated normal on a face next to a concave edge or a hole: refused, naming the normal,
    the particle (index and position) and the patch."""
    c = PARTS[name]().cloud(DX)
    k = face_membership(c, patch, 3)
    n = c["boundary_normal"].copy()
    n[k] *= -1
    i = c["boundary_particle"][k]
    x = c["positions"][i]
    with pytest.raises(ValueError, match=rf"normal .* of particle {i} at \({x[0]:.10g}, .* on patch '{re.escape(patch)}' points into the solid"):
        general(c, DX, n)


@pytest.mark.parametrize("name, patch", [("octant_cut", "cut.x-"), ("small_holes", "hole3.side"), ("boss_on_disc", "side"),
                                         ("raised_strokes", "stroke2.x-")])
def test_a_flipped_patch_is_refused(name, patch):
    """A whole patch given inward normals (they agree with one another, so only the side tells).
    The strokes' flipped face turns the witnesses of the face across the 0.8 dx gap too: both
    are named."""
    c = PARTS[name]().cloud(DX)
    n = c["boundary_normal"].copy()
    n[np.asarray(c["boundary_patch"]) == c["patch_names"].index(patch)] *= -1
    with pytest.raises(ValueError, match=r"points into the solid, as do the normals at \d+ of the patch's \d+") as err:
        general(c, DX, n)
    # The flipped patch is named first, or, facing another across a gap, in the list after it.
    assert re.search(rf"on patch '{re.escape(patch)}' points|so do those of patch .*'{re.escape(patch)}'", str(err.value)), err.value


def test_generated_clouds_skip_the_check_and_morton_keeps_it():
    """Clouds of the generators are oriented by construction; a user cloud in Morton order is
    checked on its permuted copy and names the particle by its index in the cloud."""
    c = octant_cut().cloud(DX)
    k = face_membership(c, "cut.y-", 2)
    n = c["boundary_normal"].copy()
    n[k] *= -1
    i = c["boundary_particle"][k]
    with pytest.raises(ValueError, match=rf"of particle {i} at .* on patch 'cut.y-'"):
        general(c, DX, n, order="morton")


# --- finding patches -------------------------------------------------------------------------


def box_stl(tmp_path, lower=(0, 0, 0), upper=(2, 1, 0.5)):
    write_stl_ascii(tmp_path / "box.stl", {"box": box_triangles(lower, upper)})
    return str(tmp_path / "box.stl")


def test_surface_patches_of_a_box(tmp_path):
    """Six faces: areas, centroids and normals of the box [0, 2] x [0, 1] x [0, 0.5], exact up to
    round-off (each face is two triangles), scaled by `scale`."""
    patches = sh.surface_patches(box_stl(tmp_path), scale=2.0)
    assert len(patches) == 6
    lo, hi = np.zeros(3), 2.0 * np.array([2.0, 1.0, 0.5])
    got = {tuple(np.round(p["normal"]).astype(int)): p for p in patches}
    for a in range(3):
        for sign in (-1, 1):
            n = np.zeros(3, int)
            n[a] = sign
            p = got[tuple(n)]
            centre = (lo + hi) / 2
            centre[a] = hi[a] if sign > 0 else lo[a]
            area = np.prod(np.delete(hi - lo, a))
            assert p["area"] == pytest.approx(area, rel=1e-14)
            np.testing.assert_allclose(p["centroid"], centre, atol=1e-14)
            np.testing.assert_allclose(p["normal"], n, atol=1e-15)
            assert p["triangles"] == 2
    # The same names as the cloud's patches at the same feature angle.
    assert [p["name"] for p in patches] == sh.surface_cloud(box_stl(tmp_path), 0.25, scale=2.0)["patch_names"]


def test_select_by_place_on_a_box():
    """near: the patch nearest the point, an edge particle told apart by the tangent planes;
    a point on an edge is ambiguous and the error lists both. normal: within the tolerance."""
    s = sh.Solver.box((0, 0, 0), (2, 1, 0.5), 0.1)
    assert s.patch_name(sh.near([1.0, 0.5, 0.55])) == "z+"
    assert s.patch_name(sh.near([0.03, 0.5, 0.25])) == "x-"
    assert s.patch_name(sh.near([0.0, 0.5, 0.49])) == "x-"  # at the x- / z+ edge's particles, on x-'s plane
    with pytest.raises(ValueError, match=r"near \(2, 1, 0.25\) \} matches 2 patches: 'x\+' \(centroid .*\); 'y\+'"):
        s.patch_name(sh.near([2.0, 1.0, 0.25]))
    assert s.patch_name(sh.normal([0, 0, -1])) == "z-"
    assert s.patch_name(sh.normal([0.05, 0, -1])) == "z-"  # 2.9 degrees off
    with pytest.raises(ValueError, match=r"no patch has its mean normal within 5 degrees"):
        s.patch_name(sh.normal([0.1, 0, -1]))  # 5.7 degrees off
    assert s.patch_name(sh.normal([0.1, 0, -1], tolerance=6)) == "z-"
    with pytest.raises(ValueError, match=r"matches 2 patches: 'x\+' .* 'z\+'"):
        s.patch_name(sh.normal([1, 0, 1], tolerance=46))
    with pytest.raises(ValueError, match=r"tolerance = 0 degrees must be in \(0, 180\)"):
        sh.normal([0, 0, 1], tolerance=0)


def test_selector_sets_the_same_condition_as_the_name():
    """set_flux / set_temperature / set_convection with a selector: the same operator and
    forcing as with the patch's name, bit for bit."""
    def rhs(select):
        s = sh.Solver.box((0, 0, 0), (1, 1, 1), 0.2)
        s.set_flux(select(s, "x+", [1.0, 0.5, 0.5]), 3.0)
        s.set_temperature(select(s, "z-", [0.5, 0.5, 0.0]), 2.0)
        s.set_convection(select(s, "y+", [0.5, 1.0, 0.5]), 4.0, 1.0)
        s.temperature = 1.0
        s.step(1e-3)
        return s.temperature

    by_name = rhs(lambda s, name, x: name)
    by_place = rhs(lambda s, name, x: sh.near(x))
    assert np.array_equal(by_name, by_place)
    s = sh.Solver.box((0, 0, 0), (1, 1, 1), 0.2)
    assert np.array_equal(s.patch_particles(sh.normal([0, -1, 0])), s.patch_particles("y-"))


# --- case files and the check command ---------------------------------------------------------

SPHHEAT = shutil.which("sphheat")
needs_cli = pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")

CASE = """\
[geometry]
type = "surface"
file = "box.stl"
dx = 0.1
scale = 2.0

[[boundary]]
patches = {patches}
kind = "temperature"
value = 1.0

[time]
t_end = 0.001
dt = 0.0001
steady = true
"""


def write_case(tmp_path, patches):
    box_stl(tmp_path)
    (tmp_path / "case.toml").write_text(CASE.format(patches=patches))
    return tmp_path / "case.toml"


def run_cli(*args):
    return subprocess.run([SPHHEAT, *map(str, args)], capture_output=True, text=True, timeout=300)


@needs_cli
def test_case_file_places(tmp_path):
    """`patches = { near = [...] }`, `{ normal = [...] }` and a mix with names build; a place
    matching two patches, or an unknown key in the table, is an error naming the file and line."""
    for patches in ['{ near = [2.0, 1.0, 1.1] }', '{ normal = [0, 0, -1] }', '["box_1", { normal = [0.08, 0, 1], tolerance = 6 }]']:
        r = run_cli("check", write_case(tmp_path, patches))
        assert r.returncode == 0, r.stderr
    r = run_cli("check", write_case(tmp_path, "{ near = [4.0, 2.0, 0.5] }"))
    assert r.returncode == 1
    assert "case.toml:7: boundary: patches = { near (4, 2, 0.5) } matches 2 patches" in r.stderr, r.stderr
    r = run_cli("check", write_case(tmp_path, "{ near = [1, 1, 1], tolerance = 3 }"))
    assert "boundary.patches.tolerance: goes with `normal`, not with `near`" in r.stderr, r.stderr
    r = run_cli("check", write_case(tmp_path, "{ normal = [0, 0, 1], size = 3 }"))
    assert "unknown key 'boundary.patches.size'" in r.stderr, r.stderr
    keys = run_cli("keys").stdout
    for key in ("boundary.patches.near", "boundary.patches.normal", "boundary.patches.tolerance"):
        assert key in keys


@needs_cli
def test_check_writes_the_cloud_the_solver_refuses(tmp_path):
    """A particle-file case with one flipped normal: `check --write-cloud` writes the cloud (with
    its volume, body, patch and normal fields) and then reports the solver's error."""
    c = octant_cut().cloud(0.25)
    k = face_membership(c, "cut.x-", 1)
    n = c["boundary_normal"].copy()
    n[k] *= -1
    x = c["positions"]
    np.savetxt(tmp_path / "p.csv", np.column_stack([x, c["volumes"]]), delimiter=",", header="x,y,z,volume", comments="")
    names = [c["patch_names"][q] for q in c["boundary_patch"]]
    with open(tmp_path / "b.csv", "w") as f:
        f.write("particle,patch,nx,ny,nz\n")
        for i, name, v in zip(c["boundary_particle"], names, n):
            f.write(f"{i},{name},{float(v[0])!r},{float(v[1])!r},{float(v[2])!r}\n")
    (tmp_path / "case.toml").write_text(
        '[geometry]\ntype = "particles"\nparticles = "p.csv"\nboundary = "b.csv"\n\n[method]\nh = 0.25\n\n'
        "[time]\nt_end = 0.1\ndt = 0.001\n")
    r = run_cli("check", tmp_path / "case.toml", "--write-cloud", tmp_path / "cloud.vtu")
    assert r.returncode == 1
    assert f"particle {c['boundary_particle'][k]} at" in r.stderr and "points into the solid" in r.stderr, r.stderr
    assert f"wrote the cloud to {tmp_path / 'cloud.vtu'}: {len(x)} particles" in r.stdout
    # Read back by the case reader (meshio does not read the VTK String array of patch names):
    # the same cloud, memberships and flipped normal included, gives the same error.
    text = (tmp_path / "cloud.vtu").read_text()
    assert all(f'Name="{f}"' in text for f in ("volume", "body", "patch_0", "normal_0", "patch_names"))
    (tmp_path / "again.toml").write_text(
        '[geometry]\ntype = "particles"\nparticles = "cloud.vtu"\n\n[method]\nh = 0.25\n\n[time]\nt_end = 0.1\ndt = 0.001\n')
    again = run_cli("check", tmp_path / "again.toml")
    assert again.returncode == 1
    assert again.stderr.split("geometry: ")[-1] == r.stderr.split("geometry: ")[-1], (again.stderr, r.stderr)
