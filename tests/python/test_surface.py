"""Clouds from STL/OBJ surfaces (issue 8, part B): the same solid by two routes, a sphere against
its exact series, cloud quality figures, and the errors for bad surfaces.

Truths used: a 12-triangle cube must give exactly the trapezoid box lattice (Solver.box); a
sphere cooled by convection at Bi = 1 has T = sum_n C_n exp(-z_n^2 t) sin(z_n r) / (z_n r) with
z_n = (2n - 1) pi / 2 and C_n = 2 (-1)^(n+1) / z_n (derived below and checked numerically).
"""

import numpy as np
import pytest

import sphheat_core as sh
from heat_sink.surface_tools import (box_triangles, extrude_profile, icosphere, signed_volume, write_obj,
                                     write_stl_ascii, write_stl_binary)


def cube_stl(tmp_path, name="cube.stl", flip=False, drop=0):
    tris = box_triangles([-1, -1, -1], [1, 1, 1])
    if flip:
        tris = tris[:, [0, 2, 1]]
    write_stl_ascii(tmp_path / name, {"cube": tris[drop:]})
    return tmp_path / name


def sorted_rows(x):
    return np.lexsort(np.round(np.asarray(x), 9).T[::-1])


# --- the same solid by two routes ------------------------------------------------------------

def test_cube_from_stl_is_the_trapezoid_box_cloud(tmp_path):
    """Cube [-1, 1]^3 from 12 triangles at dx = 0.1: the same 9261 points, volumes and normals as
    Solver.box(volumes='trapezoid'), to round-off."""
    c = sh.surface_cloud(str(cube_stl(tmp_path)), 0.1)
    box = sh.Solver.box([-1, -1, -1], [1, 1, 1], 0.1, volumes="trapezoid")
    a, b = sorted_rows(c["positions"]), sorted_rows(box.positions)
    assert len(a) == len(b) == 21**3
    assert np.abs(c["positions"][a] - box.positions[b]).max() < 1e-12
    assert np.abs(c["volumes"][a] - box.volumes[b]).max() < 1e-15
    # Memberships: the same count per particle and the same set of normals.
    mp, _, mn = box.boundary_membership
    for part, norm, pos in ((c["boundary_particle"], c["boundary_normal"], c["positions"]), (mp, mn, box.positions)):
        key = np.round(np.column_stack([pos[part], norm]), 9)
        key = key[np.lexsort(key.T[::-1])]
        if part is mp:
            assert np.array_equal(key, ref)
        else:
            ref = key
    r = c["report"]
    assert (r["n_interior"], r["n_face"], r["n_edge"], r["n_corner"]) == (19**3, 6 * 19**2, 12 * 19, 8)
    assert r["volume_error"] < 1e-12 and r["boundary_volume_scale"] == pytest.approx(1.0, abs=1e-12)
    assert r["min_spacing_over_dx"] == pytest.approx(1.0)
    assert sorted(r["n_per_patch"]) == sorted({f"cube_{k}": 441 for k in range(1, 7)})


def test_cube_from_stl_solves_like_the_box(tmp_path):
    """Case R (convection, Bi = 1) to t = 0.05 at dx = 0.2: the surface route and Solver.box give
    the same temperatures (same cloud) to round-off."""
    s = sh.Solver.from_surface(str(cube_stl(tmp_path)), 0.2)
    b = sh.Solver.box([-1, -1, -1], [1, 1, 1], 0.2, volumes="trapezoid")
    for solver in (s, b):
        solver.set_material(1.0, 1.0, 1.0)
        solver.set_convection("all", 1.0, 0.0)
        solver.temperature = np.ones(solver.n_particles)
        solver.advance(0.05, 0.002)
    a, k = sorted_rows(s.positions), sorted_rows(b.positions)
    assert np.abs(s.temperature[a] - b.temperature[k]).max() < 1e-10


def test_ascii_binary_and_obj_give_the_same_cloud(tmp_path):
    tris = box_triangles([0, 0, 0], [1, 0.5, 0.3])
    write_stl_ascii(tmp_path / "a.stl", {"part": tris})
    write_stl_binary(tmp_path / "b.stl", tris)
    verts, faces = np.unique(tris.reshape(-1, 3), axis=0, return_inverse=True)
    write_obj(tmp_path / "c.obj", verts, {"part": faces.reshape(-1, 3)})
    clouds = [sh.surface_cloud(str(tmp_path / n), 0.05) for n in ("a.stl", "b.stl", "c.obj")]
    for c in clouds[1:]:
        assert len(c["positions"]) == len(clouds[0]["positions"])
        # binary STL stores single precision: agreement to float round-off
        a, b = sorted_rows(c["positions"]), sorted_rows(clouds[0]["positions"])
        assert np.abs(c["positions"][a] - clouds[0]["positions"][b]).max() < 1e-6


def test_named_groups_are_patches(tmp_path):
    """STL solid blocks and OBJ groups name the patches; a group without sharp edges stays whole."""
    tris = box_triangles([0, 0, 0], [1, 1, 1])
    names = ["xlo", "xhi", "ylo", "yhi", "zlo", "zhi"]
    # box_triangles orders faces z-, z+, y-, y+, x-, x+ (two triangles each)
    order = ["zlo", "zhi", "ylo", "yhi", "xlo", "xhi"]
    write_stl_ascii(tmp_path / "g.stl", {n: tris[2 * i:2 * i + 2] for i, n in enumerate(order)})
    s = sh.Solver.from_surface(str(tmp_path / "g.stl"), 0.1)
    assert sorted(s.patch_names) == sorted(names)
    part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
    zhi = s.patch_names.index("zhi")
    assert np.allclose(normal[patch == zhi], [0, 0, 1])
    assert np.allclose(s.positions[part[patch == zhi], 2], 1.0)
    s.set_flux("zhi", 1.0)  # names are usable in conditions
    verts, faces = np.unique(tris.reshape(-1, 3), axis=0, return_inverse=True)
    faces = faces.reshape(-1, 3)
    write_obj(tmp_path / "g.obj", verts, {n: faces[2 * i:2 * i + 2] for i, n in enumerate(order)})
    c = sh.surface_cloud(str(tmp_path / "g.obj"), 0.1)
    assert sorted(c["patch_names"]) == sorted(names)


# --- a sphere against its exact series -------------------------------------------------------

def sphere_exact(r, t, terms=400):
    """Sphere of radius 1, rho = c = lambda = 1, T0 = 1, convection alpha = 1 to Ta = 0 (Bi = 1).

    Separation gives T = sum C_n exp(-z^2 t) sin(z r)/(z r) with -dT/dr = T at r = 1, i.e.
    1 - z cot z = Bi = 1, so cos z = 0, z_n = (2n - 1) pi / 2; C_n = 4 (sin z - z cos z) /
    (2 z - sin 2z) = 2 (-1)^(n+1) / z_n."""
    z = (2 * np.arange(1, terms + 1) - 1) * np.pi / 2
    cn = 2 * (-1.0) ** np.arange(terms) / z
    r = np.maximum(np.atleast_1d(r), 1e-12)[:, None]
    return np.sum(cn * np.exp(-z**2 * t) * np.sin(z * r) / (z * r), axis=1)


def test_sphere_series_is_an_exact_solution():
    """The series satisfies the initial value, the convection condition and the heat equation."""
    r = np.linspace(0.05, 0.95, 10)
    assert np.abs(sphere_exact(r, 0.0, terms=20000) - 1.0).max() < 2e-3  # Gibbs-free inside
    t, e = 0.05, 1e-5
    dTdr = (sphere_exact(1 + e, t) - sphere_exact(1 - e, t)) / (2 * e)
    assert abs(-dTdr - sphere_exact(1.0, t)[0]) < 1e-8
    lap = (sphere_exact(r + e, t) - 2 * sphere_exact(r, t) + sphere_exact(r - e, t)) / e**2 \
        + 2 / r * (sphere_exact(r + e, t) - sphere_exact(r - e, t)) / (2 * e)
    dTdt = (sphere_exact(r, t + e) - sphere_exact(r, t - e)) / (2 * e)
    assert np.abs(dTdt - lap).max() < 1e-4


def run_sphere(tmp_path, dx, level):
    v, f = icosphere(1.0, level)
    write_stl_binary(tmp_path / f"sphere{level}.stl", v[f])
    s = sh.Solver.from_surface(str(tmp_path / f"sphere{level}.stl"), dx)
    s.set_material(1.0, 1.0, 1.0)
    s.set_convection("all", 1.0, 0.0)
    s.temperature = np.ones(s.n_particles)
    dt = min(0.9 * s.stable_dt(), 0.002)
    r = np.linalg.norm(s.positions, axis=1)
    out = {}
    for t in (0.01, 0.2):
        s.advance(t, dt)
        out[t] = sh.error_measures(s.temperature, sphere_exact(r, t))[:2]
    return out


def test_sphere_from_stl_converges_to_the_radial_series(tmp_path):
    """Icospheres (level 3, 4, 5: 1280, 5120, 20480 triangles) at dx = 0.2, 0.1, 0.05, positive
    scheme with the default (compact) supports, Bi = 1, dt = min(0.9 stable, 0.002). Measured Re1
    at t = 0.2: 0.313 %, 0.120 %, 0.0284 % (slope 1.73); at t = 0.01 at dx = 0.05: 0.0487 % (the
    issue's external sphere cloud: 0.24 %). The fixed 2h support gave 0.84 %, 0.16 %, 0.060 %
    (slope 1.9) and 0.21 %."""
    res = {dx: run_sphere(tmp_path, dx, lev) for dx, lev in ((0.2, 3), (0.1, 4), (0.05, 5))}
    dxs = np.array(sorted(res))
    re1 = np.array([res[d][0.2][0] for d in dxs])
    slope = np.polyfit(np.log(dxs), np.log(re1), 1)[0]
    assert slope > 1.5  # second order expected; measured 1.73 (compact), 1.9 (fixed 2h)
    # 1.5x the measured values under the default (0.0284 %, 0.0487 %, Re2 0.0508 % at t = 0.2),
    # so a regression fails
    assert res[0.05][0.2][0] < 1.5 * 2.84e-4
    assert res[0.05][0.01][0] < 1.5 * 4.87e-4
    assert res[0.05][0.2][1] < 1.5 * 5.08e-4


def test_sphere_cloud_quality(tmp_path):
    """dx = 0.1 (20 particles across): volume against 4/3 pi, normals against r/|r|, spacing, classes."""
    v, f = icosphere(1.0, 4)
    write_stl_binary(tmp_path / "s.stl", v[f])
    c = sh.surface_cloud(str(tmp_path / "s.stl"), 0.1)
    r = c["report"]
    exact = 4 / 3 * np.pi
    assert abs(r["volume"] - exact) / exact < 0.01  # the bound; measured 0.24 % (tessellation)
    assert abs(r["volume"] - exact) / exact < 1.5 * 2.4e-3
    x = c["positions"][c["boundary_particle"]]
    cosang = np.einsum("ij,ij->i", c["boundary_normal"], x / np.linalg.norm(x, axis=1)[:, None])
    worst = np.degrees(np.arccos(np.clip(cosang.min(), -1, 1)))
    assert worst < 1.5 * 0.15  # degrees; measured 0.1 (interpolated vertex normals)
    assert r["min_spacing_over_dx"] >= 0.5  # the interior keeps dx/2 from the surface
    assert r["n_edge"] == r["n_corner"] == 0 and r["n_face"] > 0


def test_cylinder_rims_are_type_ii(tmp_path):
    """A 64-sided prism (a cylinder of radius 0.5, length 1): the side is smooth (5.6 degrees
    between facets < 30), the two rims are sharp: rim particles on two patches, the rest on one."""
    k = 64
    a = 2 * np.pi * np.arange(k) / k
    tris = extrude_profile(np.column_stack([0.5 * np.cos(a), 0.5 * np.sin(a)]), 0.0, 1.0)
    write_stl_ascii(tmp_path / "cyl.stl", {"cyl": tris})
    s = sh.Solver.from_surface(str(tmp_path / "cyl.stl"), 0.05)
    assert len(s.patch_names) == 3
    s.set_convection("all", 1.0, 0.0)
    cls = s.particle_class
    part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
    count = np.bincount(part, minlength=s.n_particles)
    rim = np.flatnonzero(count == 2)
    assert len(rim) > 0 and np.all(cls[rim] == int(sh.ParticleClass.type_ii))
    assert np.all(cls[count == 1] == int(sh.ParticleClass.type_i))
    # rim particles lie on the rims: y = 0 or 1, radius 0.5 (up to the 64-gon's chord sag)
    y, rad = s.positions[rim, 1], np.hypot(s.positions[rim, 0], s.positions[rim, 2])
    assert np.all((np.abs(y) < 1e-12) | (np.abs(y - 1) < 1e-12))
    assert np.all(rad > 0.5 * np.cos(np.pi / k) - 1e-12)


def cylinder_roots(biot, count):
    """The first roots of z J1(z) = Bi J0(z) (infinite cylinder, convection)."""
    from scipy.optimize import brentq
    from scipy.special import j0, j1

    f = lambda z: z * j1(z) - biot * j0(z)  # noqa: E731
    grid = np.linspace(1e-9, count * np.pi + 3, 40 * count)
    v = f(grid)
    roots = [brentq(f, a, b) for a, b, fa, fb in zip(grid[:-1], grid[1:], v[:-1], v[1:]) if fa * fb < 0]
    return np.array(roots[:count])


def finite_cylinder_exact(x, t, roots):
    """Cylinder r <= 1, |y| <= 1, rho = c = lambda = 1, T0 = 1, convection alpha = 1 to 0 on all
    faces: the product of the infinite cylinder's series sum C_n exp(-z_n^2 t) J0(z_n r),
    C_n = 2 J1(z_n) / (z_n (J0(z_n)^2 + J1(z_n)^2)), z_n J1(z_n) = Bi J0(z_n), Bi = 1, and the
    slab's (sh.exact.convection_slab)."""
    from scipy.special import j0, j1

    r = np.hypot(x[:, 0], x[:, 2])
    cn = 2 * j1(roots) / (roots * (j0(roots) ** 2 + j1(roots) ** 2))
    radial = np.sum(cn * np.exp(-roots**2 * t) * j0(np.outer(r, roots)), axis=1)
    return radial * sh.exact.convection_slab(x[:, 1], t, 1.0)


def test_finite_cylinder_series_is_exact():
    """The radial factor satisfies its convection condition -dP/dr = P at r = 1 and the equation."""
    from scipy.special import j0, j1

    z = cylinder_roots(1.0, 40)
    assert np.allclose(z * j1(z), j0(z), atol=1e-12)
    t, e = 0.05, 1e-5
    pts = lambda r: np.column_stack([r, np.zeros_like(r), np.zeros_like(r)])  # noqa: E731
    radial = lambda r, tt: finite_cylinder_exact(pts(np.atleast_1d(r)), tt, z) / sh.exact.convection_slab(0.0, tt, 1.0)  # noqa: E731
    d = (radial(1 + e, t) - radial(1 - e, t)) / (2 * e)
    assert abs(-d[0] - radial(1.0, t)[0]) < 1e-7
    r = np.linspace(0.1, 0.9, 5)
    lap = (radial(r + e, t) - 2 * radial(r, t) + radial(r - e, t)) / e**2 + (radial(r + e, t) - radial(r - e, t)) / (2 * e) / r
    dt = (radial(r, t + e) - radial(r, t - e)) / (2 * e)
    assert np.abs(dt - lap).max() < 1e-4


def run_cylinder(tmp_path, dx, sides=128, support="compact"):
    a = 2 * np.pi * np.arange(sides) / sides
    path = tmp_path / f"cyl{sides}.stl"
    write_stl_ascii(path, {"cyl": extrude_profile(np.column_stack([np.cos(a), np.sin(a)]), -1.0, 1.0)})
    s = sh.Solver.from_surface(str(path), dx, support=support)
    s.set_material(1.0, 1.0, 1.0)
    s.set_convection("all", 1.0, 0.0)
    s.temperature = np.ones(s.n_particles)
    dt = min(0.9 * s.stable_dt(), 0.002)
    z = cylinder_roots(1.0, 60)
    out = {}
    for t in (0.01, 0.2):
        s.advance(t, dt)
        out[t] = sh.error_measures(s.temperature, finite_cylinder_exact(s.positions, t, z))[:2]
    return s, out


def test_finite_cylinder_from_stl_positive_scheme(tmp_path):
    """Radius 1, length 2 (a 128-gon prism), dx = 0.1, positive scheme, convection Bi = 1 on all
    faces, against the product series. Measured under the default (compact) supports: Re1
    0.256 % (t = 0.01), 0.0632 % (t = 0.2); Re2 0.251 % at t = 0.2 (fixed 2h: 1.01 %, 0.233 %,
    0.334 %). Bounds 1.5x."""
    s, out = run_cylinder(tmp_path, 0.1)
    count = np.bincount(np.asarray(s.boundary_membership[0]), minlength=s.n_particles)
    assert np.all(s.particle_class[count == 2] == int(sh.ParticleClass.type_ii))
    assert out[0.01][0] < 1.5 * 2.56e-3
    assert out[0.2][0] < 1.5 * 6.32e-4
    assert out[0.2][1] < 1.5 * 2.51e-3


# Re1 at t = 0.2 for dx = 0.2, 0.1, 0.05 as measured per support and polygon, and the
# least-squares order. The exact series is for the circular cylinder; the STL is a prism on an
# inscribed polygon, whose cross-section is pi (1 - (2 pi / sides)^2 / 6): 4.0e-4 short with 128
# sides, 6.3e-6 with 1024. That geometry error does not fall with dx, and compact's errors reach
# it first. 128 sides: compact 0.171 %, 0.0632 %, 0.0240 %, order 1.42; fixed 2h 1.26 %, 0.233 %,
# 0.058 %, order 2.2. 1024 sides: compact 0.178 %, 0.0450 %, 0.0111 %, order 2.00 (steps 1.99,
# 2.02); fixed 1.27 %, 0.244 %, 0.0517 %, order 2.31. So compact's 1.42 is the polygon, not the
# scheme. Bounds: the finest at 1.5x, the order 0.2 below the measured one.
@pytest.mark.slow
@pytest.mark.parametrize("support, sides, finest, order", [("compact", 128, 2.40e-4, 1.42), ("fixed", 128, 5.8e-4, 2.2),
                                                           ("compact", 1024, 1.11e-4, 2.00), ("fixed", 1024, 5.17e-4, 2.31)])
def test_finite_cylinder_from_stl_converges(tmp_path, support, sides, finest, order):
    """dx = 0.2, 0.1, 0.05: Re1 at t = 0.2 falls with dx, at the order measured for each support."""
    re1 = [run_cylinder(tmp_path, dx, sides=sides, support=support)[1][0.2][0] for dx in (0.2, 0.1, 0.05)]
    slope = np.polyfit(np.log([0.2, 0.1, 0.05]), np.log(re1), 1)[0]
    assert slope > order - 0.2, (slope, re1)
    assert re1[-1] < 1.5 * finest, re1


def test_thread_count_does_not_change_the_cloud(tmp_path):
    v, f = icosphere(1.0, 3)
    write_stl_binary(tmp_path / "s.stl", v[f])
    a = sh.surface_cloud(str(tmp_path / "s.stl"), 0.1, threads=1)
    b = sh.surface_cloud(str(tmp_path / "s.stl"), 0.1, threads=2)
    assert np.array_equal(a["positions"], b["positions"]) and np.array_equal(a["volumes"], b["volumes"])


# --- bad surfaces ----------------------------------------------------------------------------

def test_open_surface_is_an_error(tmp_path):
    with pytest.raises(ValueError, match=r"3 edges are on one triangle only \(the surface is open\).*midpoint"):
        sh.surface_cloud(str(cube_stl(tmp_path, drop=1)), 0.1)


def test_inward_surface_is_flipped_with_a_warning(tmp_path):
    with pytest.warns(UserWarning, match="wound inward"):
        c = sh.surface_cloud(str(cube_stl(tmp_path, flip=True)), 0.1)
    ref = sh.surface_cloud(str(cube_stl(tmp_path, name="ok.stl")), 0.1)
    assert c["report"]["warnings"] and len(c["positions"]) == len(ref["positions"])
    a, b = sorted_rows(c["positions"]), sorted_rows(ref["positions"])
    assert np.abs(c["positions"][a] - ref["positions"][b]).max() < 1e-12
    with pytest.warns(UserWarning, match="wound inward"):
        s = sh.Solver.from_surface(str(cube_stl(tmp_path, flip=True)), 0.2)
    part, _, normal = (np.asarray(a) for a in s.boundary_membership)
    # outward: the normal points away from the centre
    assert np.all(np.einsum("ij,ij->i", normal, s.positions[part]) > 0)


def test_inconsistent_winding_is_an_error(tmp_path):
    tris = box_triangles([-1, -1, -1], [1, 1, 1])
    tris[3] = tris[3][[0, 2, 1]]
    write_stl_ascii(tmp_path / "bad.stl", {"cube": tris})
    with pytest.raises(ValueError, match="3 edges are between triangles wound in opposite senses"):
        sh.surface_cloud(str(tmp_path / "bad.stl"), 0.1)


def test_non_manifold_surface_is_an_error(tmp_path):
    """Two cubes that share one edge: that edge has four triangles."""
    tris = np.concatenate([box_triangles([0, 0, 0], [1, 1, 1]), box_triangles([1, 1, 0], [2, 2, 1])])
    write_stl_ascii(tmp_path / "nm.stl", {"two": tris})
    with pytest.raises(ValueError, match=r"1 edge is shared by more than two triangles \(non-manifold\).*\(1, 1, 0\) to \(1, 1, 1\)"):
        sh.surface_cloud(str(tmp_path / "nm.stl"), 0.1)


def test_dx_larger_than_the_part_is_an_error(tmp_path):
    write_stl_ascii(tmp_path / "small.stl", {"p": box_triangles([0, 0, 0], [1, 1, 0.05])})
    with pytest.raises(ValueError, match=r"dx = 0.1 is larger than the part \(bounding box 1 x 1 x 0.05\)"):
        sh.surface_cloud(str(tmp_path / "small.stl"), 0.1)


def test_sliver_too_thin_for_a_particle_is_an_error(tmp_path):
    """A block with a fin 0.02 thick (a fifth of dx): particles on its two faces come 0.2 dx close."""
    prof = [(0, 0), (1, 0), (1, 0.5), (0.51, 0.5), (0.51, 1.0), (0.49, 1.0), (0.49, 0.5), (0, 0.5)]
    write_stl_ascii(tmp_path / "fin.stl", {"p": extrude_profile(prof, 0.0, 1.0)})
    with pytest.raises(ValueError, match=r"too thin for dx = 0.1 near .* dx apart across it"):
        sh.surface_cloud(str(tmp_path / "fin.stl"), 0.1)


def test_bad_files_name_file_and_line(tmp_path):
    p = tmp_path / "broken.stl"
    p.write_text("solid a\n facet normal 0 0 1\n  outer loop\n   vertex 0 0\n")
    with pytest.raises(ValueError, match=r"broken.stl:4: expected 'vertex x y z'"):
        sh.surface_cloud(str(p), 0.1)
    q = tmp_path / "x.ply"
    q.write_text("ply\n")
    with pytest.raises(ValueError, match=r"x.ply: the PLY header has no 'end_header'"):
        sh.surface_cloud(str(q), 0.1)
    q = tmp_path / "x.step"
    q.write_text("ISO-10303-21;\n")
    with pytest.raises(ValueError, match=r"unknown surface format '.step'"):
        sh.surface_cloud(str(q), 0.1)
    with pytest.raises(ValueError, match="cannot read"):
        sh.surface_cloud(str(tmp_path / "missing.stl"), 0.1)
    o = tmp_path / "bad.obj"
    o.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(ValueError, match=r"bad.obj:3: vertex reference 7 outside 1..2"):
        sh.surface_cloud(str(o), 0.1)


def test_extruded_profile_volume():
    prof = [(0, 0), (2, 0), (2, 1), (0, 1)]
    assert signed_volume(extrude_profile(prof, 0, 3)) == pytest.approx(6.0)
