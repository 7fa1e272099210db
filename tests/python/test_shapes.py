"""Analytic shapes and their combinations: the clouds of sphheat_core.shapes.

Truths checked here, per generator (box, cylinder, sphere, plate with a hole, L-bracket, pipe) at
20 particles across the part:
- the volume sum against the exact volume computed here (within 1 %, and near the measured);
- the largest angle between a membership's normal and the exact normal of its patch there;
- the smallest spacing over dx; the class counts (rims and edges type II, faces type I);
and the errors for bad input: dx larger than the part, a sliver, inward normals, coplanar faces.
"""

import numpy as np
import pytest

import sphheat_core as sh

S = sh.shapes


def unit(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def radial(x, centre=(0, 0, 0)):
    r = x - np.asarray(centre, float)
    r[:, 2] = 0.0
    return unit(r)


def axis_normal(axis, sign):
    def f(x):
        n = np.zeros_like(x)
        n[:, axis] = sign
        return n
    return f


BOX_NORMALS = {f"{'xyz'[a]}{'-+'[s]}": axis_normal(a, (-1, 1)[s]) for a in range(3) for s in range(2)}
CYL_NORMALS = {"side": radial, "bottom": axis_normal(2, -1), "top": axis_normal(2, 1)}

# name: (shape, dx for 20 particles across its smallest extent, exact volume, exact normal per patch)
CASES = {
    "box": (lambda: S.Box((0, 0, 0), (1, 1, 2)), 0.05, 2.0, BOX_NORMALS),
    "cylinder": (lambda: S.Cylinder((0, 0, 0), 0.5, 1.0), 0.05, np.pi * 0.25, CYL_NORMALS),
    "sphere": (lambda: S.Sphere((0, 0, 0), 0.5), 0.05, 4 / 3 * np.pi * 0.125, {"surface": unit}),
    # plate 2 x 1 x 0.4 with a through hole of radius 0.25: 20 across its width 1
    "plate_with_hole": (lambda: S.Box((0, 0, 0), (2, 1, 0.4)) - S.Cylinder((1, 0.5, 0.2), 0.25, 1.0).renamed("hole."),
                        0.05, 0.8 - np.pi * 0.25**2 * 0.4,
                        dict(BOX_NORMALS, **{"hole.side": lambda x: -radial(x, (1, 0.5, 0))})),
    # L-bracket: the square 2 x 2 without its quarter [1, 2]^2, 0.5 thick: 20 across 1
    "l_bracket": (lambda: S.Box((0, 0, 0), (2, 2, 0.5)) - S.Box((1, 1, -1), (3, 3, 1)).renamed("notch."),
                  0.05, 1.5, dict(BOX_NORMALS, **{"notch.x-": axis_normal(0, 1), "notch.y-": axis_normal(1, 1)})),
    # pipe of outer radius 0.5 (20 across its diameter), bore 0.3, length 1
    "pipe": (lambda: S.Cylinder((0, 0, 0), 0.5, 1.0) - S.Cylinder((0, 0, 0), 0.3, 1.5).renamed("bore."),
             0.05, np.pi * (0.25 - 0.09) * 1.0, dict(CYL_NORMALS, **{"bore.side": lambda x: -radial(x)})),
}

# Measured (dx as in CASES): |relative volume error| of the volume sum against the exact volume,
# smallest spacing over dx, largest normal angle in degrees.
MEASURED = {
    "box": (1e-13, 1.0, 0.0),
    "cylinder": (1e-13, 0.5137, 0.0),
    "sphere": (1e-13, 0.5143, 0.0),
    "plate_with_hole": (3.7e-5, 0.6477, 0.0),
    "l_bracket": (1e-13, 1.0, 0.0),
    "pipe": (3.6e-5, 0.5137, 0.0),
}


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    make, dx, volume, normals = CASES[request.param]
    shape = make()
    return request.param, shape, dx, volume, normals, shape.cloud(dx)


def test_volume_sum_matches_exact_volume(case):
    name, shape, dx, volume, _, c = case
    err = abs(c["volumes"].sum() - volume) / volume
    # Issue bound 1 %; the CSG volume is an adaptive integral (cells dx/32), measured 3.7e-5 for
    # the plate and 3.6e-5 for the pipe; the primitives' is exact. Margin 1.5x (or round-off).
    assert err < 0.01
    assert err <= max(1.5 * MEASURED[name][0], 1e-12), err
    assert c["report"]["volume_error"] == pytest.approx(0.0, abs=1e-12)
    assert np.all(c["volumes"] > 0)


def test_normals_match_exact_normals(case):
    """Every membership's normal against the exact normal of its patch at the particle: the
    analytic samplers place particles on the surface and take the normal there exactly."""
    name, shape, dx, volume, normals, c = case
    x = c["positions"]
    p = np.asarray(c["boundary_particle"])
    patch = np.asarray(c["boundary_patch"])
    n = c["boundary_normal"]
    worst = 0.0
    for k, pname in enumerate(c["patch_names"]):
        sel = patch == k
        exact = normals[pname](x[p[sel]])
        cos = np.clip(np.sum(exact * n[sel], axis=1), -1, 1)
        worst = max(worst, np.degrees(np.arccos(cos)).max())
    # Measured below 1e-5 degrees (round-off of the projections onto crossing curves).
    assert worst < 1e-4, (name, worst)
    # Every boundary particle lies on the surface (signed distance ~ 0).
    b = np.unique(p)
    assert np.abs(shape.distance(x[b])).max() < 1e-9 * dx


def test_smallest_spacing(case):
    name, shape, dx, volume, normals, c = case
    s = c["report"]["min_spacing_over_dx"]
    # Interior particles keep >= dx/2 from the surface, so 0.5 is the floor by construction;
    # near what was measured (margin 2 % of dx).
    assert s >= 0.5 - 1e-9
    assert s >= MEASURED[name][1] - 0.02, s


def test_boundary_particles_sit_on_their_patches(case):
    """Edges (2 memberships) and corners (3) come from the feature detection; interior particles
    are at least dx/2 deep."""
    name, shape, dx, volume, normals, c = case
    x = c["positions"]
    f = c["feature"]
    counts = np.bincount(np.asarray(c["boundary_particle"]), minlength=len(x))
    assert np.all(counts[f == 0] == 1) and np.all(counts[f == 1] == 2) and np.all(counts[f == 2] >= 3)
    inside = f == 255
    assert np.all(counts[inside] == 0)
    assert shape.distance(x[inside]).max() <= -0.5 * dx + 1e-12


def classes(s):
    s.set_convection("all", alpha=1.0, ambient=0.0)
    return np.bincount(s.particle_class, minlength=4)


def test_class_counts_cylinder_rims_are_type_ii():
    """Cylinder r = 0.5, L = 1 at dx = 0.05: rims of round(2 pi r / dx) = 63 particles each are
    the only type II particles; every other boundary particle is type I."""
    s = sh.Solver.cylinder((0, 0, 0), 0.5, 1.0, dx=0.05)
    x = s.positions
    cls = classes(s)
    nt = round(2 * np.pi * 0.5 / 0.05)
    assert cls[3] == 2 * nt
    ii = s.particle_class == 3
    rim = (np.abs(np.hypot(x[:, 0], x[:, 1]) - 0.5) < 1e-12) & (np.abs(np.abs(x[:, 2]) - 0.5) < 1e-12)
    assert np.array_equal(ii, rim)
    p, _, _ = s.boundary_membership
    assert cls[2] == len(np.unique(p)) - cls[3]


def test_box_shape_reproduces_the_box_lattice():
    """Box shape at dx = 0.1 on [0,1]x[0,1]x[0,2]: the same particles as Solver.box, edges type
    II (4 (n-1) per direction), faces type I, and trapezoid volumes (halved per face)."""
    dx = 0.1
    b = sh.Solver.box((0, 0, 0), (1, 1, 2), dx, volumes="trapezoid")
    s = sh.Solver.from_shape(S.Box((0, 0, 0), (1, 1, 2)), dx)
    key = lambda x: np.lexsort(np.round(x, 12).T[::-1])
    ib, is_ = key(b.positions), key(s.positions)
    assert np.array_equal(b.positions[ib], s.positions[is_])
    np.testing.assert_allclose(s.volumes[is_], b.volumes[ib], rtol=1e-12)
    cb, cs = classes(b), classes(s)
    assert np.array_equal(cb, cs)
    assert cs[3] == 4 * (9 + 9 + 19) + 8


def test_name_collision_and_rename():
    with pytest.raises(ValueError, match="both operands have a patch 'x-'"):
        S.Box((0, 0, 0), (1, 1, 1)) - S.Box((0.5, 0.5, -1), (2, 2, 2))
    r = S.Cylinder((0, 0, 0), 1, 1).renamed("pin.", {"side": "mantle"})
    assert r.patch_names == ["mantle", "pin.bottom", "pin.top"]
    with pytest.raises(ValueError, match="'lid' is not a patch"):
        S.Sphere((0, 0, 0), 1).renamed(names={"lid": "x"})


def test_bad_input_dx_larger_than_part():
    with pytest.raises(ValueError, match="dx = 2 is larger than the part"):
        S.Sphere((0, 0, 0), 0.5).cloud(2.0)
    with pytest.raises(ValueError, match="larger than the part"):
        sh.Solver.cylinder((0, 0, 0), 1.0, 0.1, dx=0.2)


def test_bad_input_sliver():
    """A wall 0.2 dx thick left standing beside a pocket: two layers of surface particles 0.2 dx
    apart, named in the error."""
    part = S.Box((0, 0, 0), (1, 1, 1)) - S.Box((0.3, -1, 0.3), (0.99, 2, 2)).renamed("cut.")
    with pytest.raises(ValueError, match=r"too thin for dx = 0.05 .* particle \d+ at .* are only"):
        part.cloud(0.05)


def test_bad_input_coplanar_faces():
    with pytest.raises(ValueError, match="coplanar touching faces"):
        (S.Box((0, 0, 0), (2, 1, 1)) | S.Box((0, 0, 0), (1, 2, 1)).renamed("b.")).cloud(0.1)


def test_inward_normals_caught_in_general_constructor():
    """A cube whose normals all point inward, given to the general constructor: error naming the
    particle and patch. The same cloud with outward normals is accepted."""
    b = sh.Solver.box((-1, -1, -1), (1, 1, 1), 0.25)
    p, patch, normal = b.boundary_membership
    sh.Solver(b.positions, b.volumes, b.h, p, patch, normal, b.patch_names)
    with pytest.raises(ValueError, match=r"normal .* of particle 0 at \(-1, -1, -1\) on patch 'x-' points into the solid"):
        sh.Solver(b.positions, b.volumes, b.h, p, patch, -normal, b.patch_names)
    # One flipped normal on a face is enough.
    bad = normal.copy()
    k = np.flatnonzero(np.bincount(p)[p] == 1)[5]
    bad[k] *= -1
    with pytest.raises(ValueError, match=f"of particle {p[k]} at .* points into the solid"):
        sh.Solver(b.positions, b.volumes, b.h, p, patch, bad, b.patch_names)


def test_inward_normals_caught_on_shape_clouds():
    """The shapes' own clouds, concave edges included, pass the check (they are built through the
    general constructor), and flipping the hole's normals of the plate is caught."""
    c = CASES["plate_with_hole"][0]().cloud(0.1)
    p, patch, n = np.asarray(c["boundary_particle"]), np.asarray(c["boundary_patch"]), c["boundary_normal"].copy()
    sh.Solver(c["positions"], c["volumes"], 0.15, p, patch, n, c["patch_names"])
    hole = c["patch_names"].index("hole.side")
    n[patch == hole] *= -1
    with pytest.raises(ValueError, match="on patch 'hole.side' points into the solid"):
        sh.Solver(c["positions"], c["volumes"], 0.15, p, patch, n, c["patch_names"])


def test_class_override():
    """override_class forces type II on a face particle and type I on an edge particle; temperature
    patches still win; interior particles are refused; under the positive scheme, which has no
    type I / type II choice, it is an error rather than a silent no-op."""
    with pytest.raises(ValueError, match="positive scheme"):
        sh.Solver.box((0, 0, 0), (1, 1, 1), 0.25).override_class([0], "type_ii")
    s = sh.Solver.box((0, 0, 0), (1, 1, 1), 0.25, scheme="paper")
    s.set_convection("all", 1.0, 0.0)
    p, _, _ = s.boundary_membership
    counts = np.bincount(p, minlength=s.n_particles)
    face, edge = np.flatnonzero(counts == 1)[0], np.flatnonzero(counts == 2)[0]
    s.override_class([int(face)], "type_ii")
    s.override_class([int(edge)], "type_i")
    assert s.particle_class[face] == 3 and s.particle_class[edge] == 2
    s.clear_class_overrides()
    assert s.particle_class[face] == 2 and s.particle_class[edge] == 3
    with pytest.raises(ValueError, match="lies on no patch"):
        s.override_class([int(np.flatnonzero(counts == 0)[0])], "type_i")
    with pytest.raises(ValueError, match="unknown particle class"):
        s.override_class([int(face)], "interior")


def test_cloud_vtu_round_trip(tmp_path):
    """A shape's cloud written to one .vtu and read back by `sphheat check` with every
    membership: same counts per patch."""
    import subprocess, shutil
    s = sh.Solver.from_shape(CASES["l_bracket"][0](), 0.1)
    path = tmp_path / "cloud.vtu"
    s.write_cloud(str(path))
    case = tmp_path / "case.toml"
    case.write_text('[geometry]\ntype = "particles"\nparticles = "cloud.vtu"\n[method]\nh = 0.15\n'
                    '[[boundary]]\npatches = "all"\nkind = "convection"\nalpha = 1.0\nambient = 0.0\n'
                    '[time]\nt_end = 0.01\ndt = 0.0001\n')
    exe = shutil.which("sphheat")
    assert exe
    out = subprocess.run([exe, "check", str(case)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    rep = s.cloud_report(0.1, 1.5)
    for name, count in rep["n_per_patch"].items():
        assert f"{name} {count}" in out.stdout
    assert f"type_ii {rep['n_edge'] + rep['n_corner']}" in out.stdout


def test_cloud_independent_of_thread_count():
    shape = CASES["plate_with_hole"][0]()
    one, two = shape.cloud(0.1, threads=1), shape.cloud(0.1, threads=2)
    assert np.array_equal(one["positions"], two["positions"])
    assert np.array_equal(one["volumes"], two["volumes"])


PLATE_CASE = """[geometry]
type = "shape"
dx = 0.1
csg = "plate - hole"
[geometry.parts.plate]
kind = "box"
lower = [0, 0, 0]
upper = [2, 1, 0.4]
prefix = ""
[geometry.parts.hole]
kind = "cylinder"
center = [1, 0.5, 0.2]
radius = 0.25
length = 1.0
[[boundary]]
patches = "all"
kind = "convection"
alpha = 1.0
ambient = 0.0
[[boundary]]
patches = "hole.side"
kind = "flux"
q = 1.0
[time]
t_end = 0.002
dt = 0.001
"""


def run_cli(tmp_path, text, command="check"):
    import shutil, subprocess
    case = tmp_path / "case.toml"
    case.write_text(text)
    args = [shutil.which("sphheat"), command, str(case)] + (["--out", str(tmp_path / "out"), "--quiet"] if command == "run" else [])
    return subprocess.run(args, capture_output=True, text=True)


def test_case_file_shape_check_and_run(tmp_path):
    """geometry.type = "shape": `sphheat check` prints the counts per patch, the volume check and
    the smallest spacing, equal to the Python cloud's; `sphheat run` runs it."""
    out = run_cli(tmp_path, PLATE_CASE)
    assert out.returncode == 0, out.stderr
    c = CASES["plate_with_hole"][0]().cloud(0.1)
    for name, count in c["report"]["n_per_patch"].items():
        assert f"{name} {count}" in out.stdout
    assert "(integrated), relative error" in out.stdout and "smallest spacing " in out.stdout
    assert run_cli(tmp_path, PLATE_CASE, "run").returncode == 0


def test_case_file_sphere_and_cylinder(tmp_path):
    body = '\n[[boundary]]\npatches = "all"\nkind = "convection"\nalpha = 1.0\nambient = 0.0\n[time]\nt_end = 0.01\ndt = 0.001\n'
    out = run_cli(tmp_path, '[geometry]\ntype = "sphere"\ndx = 0.1\nradius = 0.5\ncenter = [1, 2, 3]\n' + body)
    assert out.returncode == 0, out.stderr
    assert "surface " in out.stdout and "(exact), relative error" in out.stdout
    out = run_cli(tmp_path, '[geometry]\ntype = "cylinder"\ndx = 0.1\nradius = 0.5\nlength = 1.0\naxis = [1, 0, 0]\n' + body)
    assert out.returncode == 0, out.stderr
    assert "side " in out.stdout and "bottom " in out.stdout and "top " in out.stdout


@pytest.mark.parametrize("change, message", [
    (('csg = "plate - hole"', 'csg = "plate - (hole"'), r"case.toml:4: geometry.csg: missing '\)'"),
    (('csg = "plate - hole"', 'csg = "plate - pin"'), r"case.toml:4: geometry.csg: no part 'pin'"),
    (("length = 1.0", 'length = 1.0\nnames = { side = "x-" }'), r"case.toml:4: geometry.csg: CSG: both operands have a patch 'x-'"),
    (("radius = 0.25", "radius = -0.25"), r"case.toml:\d+: geometry.parts.hole.radius: must be > 0"),
    (('kind = "cylinder"', 'kind = "cone"'), r"case.toml:\d+: geometry.parts.hole.kind: expected \"box\", \"cylinder\" or \"sphere\""),
])
def test_case_file_shape_errors(tmp_path, change, message):
    import re
    out = run_cli(tmp_path, PLATE_CASE.replace(*change))
    assert out.returncode == 1
    assert re.search(message, out.stderr), out.stderr


def test_open_crossing_curve_ending_on_an_edge_has_no_near_duplicates():
    """A cylinder cut by a box whose edge the crossing curves end on: before the fix the bisection
    left an edge sample 4.6e-4 dx from the corner, and the part was refused as a sliver. Every
    pair of particles must now keep the generator's spacing floor of dx/2 (interior depth)."""
    S = sh.shapes
    for dx in (0.05, 0.04):
        part = S.Cylinder((0, 0, 0), 0.3, 2, (1, 0, 0)) & S.Box((-.5, -.5, -.5), (.5, .5, .1)).renamed("k.")
        c = part.cloud(dx)
        assert c["report"]["min_spacing_over_dx"] >= 0.5 - 1e-9, (dx, c["report"]["min_spacing_over_dx"])
