"""The edge and corner closures of the positive scheme on faceted parts (issue 18, "face
conditions with per-particle data exact at edges").

Truth: the patch test's harmonic quadratic (tests/python/test_edge_data.py) with convection
alpha = 1 and the per-particle ambient T + grad T . n on every patch is the exact steady state of
a quadratic-exact scheme, whatever normals the memberships carry. On a file's triangles (single
precision, a curved face faceted, its members' normals each a triangle's or an interpolated vertex
normal) the closures must therefore not rely on the normals being a smooth field:
- the slope functional of a face also meets sum c_q sym(r_q dn_q^T) = 0 and the two complements of
  t of sum c_q dn_q (dn_q = n'_q - n'_a), where a ring of members allows it;
- a wedge that is nearly a right angle leaves one shared direction, not two whose small
  difference would multiply the closures' errors by 1 / |n'_a . n'_b|;
- a plane face of a single-precision file is a plane to its rounding only, so the best fit within
  1e-4 is taken rather than none.
Before these (the installed main of 9f67a20), the same solids gave R = 1.0e-2 (skewed block) and
1.3e-1 (faceted cylinder) at dx = 0.1; the chamfered cube (planes only, right angles and 135
degrees) was exact already (7.4e-14).
"""

import itertools
import warnings

import numpy as np
import pytest

import sphheat_core as sh
from patch_field import harmonic_quadratic
from surface_meshes import write_stl_binary

TOL = 1e-8  # the bound on the patch test


def convex_tris(pts):
    """Outward triangles of the convex hull of a few points (every face a fan)."""
    pts = np.asarray(pts, float)
    c = pts.mean(axis=0)
    faces = {}
    for i, j, k in itertools.combinations(range(len(pts)), 3):
        n = np.cross(pts[j] - pts[i], pts[k] - pts[i])
        if np.linalg.norm(n) < 1e-12:
            continue
        n /= np.linalg.norm(n)
        if np.dot(n, pts[i] - c) < 0:
            n = -n
        d = (pts - pts[i]) @ n
        if (d > 1e-9).any():
            continue
        key = tuple(np.round(np.r_[n, n @ pts[i]], 9))
        faces.setdefault(key, set()).update(np.where(np.abs(d) < 1e-9)[0].tolist())
    tris = []
    for key, ids in faces.items():
        n = np.array(key[:3])
        ids = list(ids)
        f = pts[ids]
        m = f.mean(axis=0)
        u = f[0] - m
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        order = np.argsort(np.arctan2((f - m) @ v, (f - m) @ u))
        f = f[order]
        tris += [(f[0], f[q], f[q + 1]) for q in range(1, len(f) - 1)]
    return np.array(tris)


CUBE = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)


def chamfered_cube():
    """A unit cube whose edge x = z = 1 is chamfered by 0.3: 135-degree edges, 3-patch corners."""
    keep = [p for p in CUBE if not (p[0] == 1 and p[2] == 1)]
    return convex_tris(keep + [[0.7, 0, 1], [0.7, 1, 1], [1, 0, 0.7], [1, 1, 0.7]])


def skewed_block():
    """A parallelepiped: every edge 70-110 degrees, every corner three non-orthogonal faces."""
    return convex_tris(CUBE @ np.array([[1, 0, 0], [0.3, 1, 0], [0.2, 0.25, 1]]))


def faceted_cylinder(sides=40, rings=(0.0, 0.23, 0.51, 0.77, 1.0)):
    """Radius 0.5, height 1: 40 sides, rings at uneven heights, the inner ones turned (as a CAD
    mesher leaves them), so that the side's triangles are not all vertical and the rim's
    members carry normals a few thousandths off the end planes' perpendicular."""
    rng = np.random.default_rng(1)
    ring = []
    for z in rings:
        off = 0.0 if z in (rings[0], rings[-1]) else rng.uniform(0, 2 * np.pi / sides)
        a = 2 * np.pi * np.arange(sides) / sides + off
        ring.append(np.c_[0.5 * np.cos(a), 0.5 * np.sin(a), np.full(sides, z)])
    tris = []
    for lo, hi in zip(ring[:-1], ring[1:]):
        for k in range(sides):
            k1 = (k + 1) % sides
            tris += [(lo[k], lo[k1], hi[k1]), (lo[k], hi[k1], hi[k])]
    for r, up in ((ring[0], False), (ring[-1], True)):
        c = np.r_[0.0, 0.0, r[0, 2]]
        for k in range(sides):
            a, b = r[k], r[(k + 1) % sides]
            tris.append((c, a, b) if up else (c, b, a))
    return np.array(tris)


SOLIDS = {"chamfered_cube": chamfered_cube, "skewed_block": skewed_block, "faceted_cylinder": faceted_cylinder}


def convection_patch_test(s):
    """Sets the exact field's convection data on every patch; returns (solver, exact T)."""
    t, g = harmonic_quadratic(np.asarray(s.positions))
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
    for k, name in enumerate(s.patch_names):
        sel = np.where(patch == k)[0]
        where = {int(p): j for p, j in zip(part[sel], sel)}
        idx = np.asarray(s.patch_particles(name))
        n = normal[[where[int(p)] for p in idx]]
        s.set_convection(name, alpha=1.0, ambient=t[idx] + np.einsum("ij,ij->i", g[idx], n))
    return s, t


def solid(tmp_path, name, dx=0.1):
    path = tmp_path / f"{name}.stl"
    write_stl_binary(path, SOLIDS[name]())
    return sh.Solver.from_surface(str(path), dx)


@pytest.mark.parametrize("name", sorted(SOLIDS))
def test_convection_patch_test_on_faceted_solids(tmp_path, name):
    """Exact to the issue's 1e-8 (measured at dx = 0.1: chamfered cube 7.3e-14, skewed block
    7.2e-10, its plane fits within the file's rounding; faceted cylinder 1.8e-12); the Dirichlet
    test beside it stays at round-off."""
    s, t = convection_patch_test(solid(tmp_path, name))
    s.temperature = np.zeros(s.n_particles)
    s.solve_steady(linear_solver="direct")
    err = np.abs(np.asarray(s.temperature) - t).max() / np.abs(t).max()
    print(f"{name}: R {err:.2e}")
    assert err < TOL
    d = solid(tmp_path, name)
    d.set_material(rho=1.0, c=1.0, conductivity=1.0)
    d.set_temperature("all", value=t)
    d.temperature = np.zeros(d.n_particles)
    d.solve_steady(linear_solver="direct")
    assert np.abs(np.asarray(d.temperature) - t).max() / np.abs(t).max() < 1e-11


def test_nearly_right_angle_rim_leaves_one_direction(tmp_path):
    """At the faceted cylinder's rims (members 0.003 off perpendicular) each wedge's two records
    share one direction: equal gamma, of the size of the stencil's moment error. Before, the two
    directions' small difference took gammas of 1e2 (measured 128 and 300, opposite in sign
    between the faces' records), which multiplied the slopes' errors. Measured max |gamma| 0.87;
    asserted below 1.3 (1.5x)."""
    s = solid(tmp_path, "faceted_cylinder")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mx = s.positive_stencils()["mixed"]
    part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
    assert len(mx["gamma"]) > 0
    cos = np.abs(np.einsum("ij,ij->i", normal[mx["a"]], normal[mx["b"]]))
    assert cos.max() < 0.1 and cos.max() > 1e-4  # nearly, not exactly, right angles
    assert np.abs(mx["gamma"]).max() < 1.3
    pairs = {}
    for p, a, b, gam in zip(mx["particle"], mx["a"], mx["b"], mx["gamma"]):
        pairs.setdefault((int(p), min(a, b), max(a, b)), []).append(gam)
    for g in pairs.values():
        assert len(g) == 2 and abs(g[0] - g[1]) <= 1e-12 * abs(g[0])
    # Every record has a slope functional (the plane ends' fits within the file's rounding).
    assert (np.diff(mx["slope_begin"]) > 0).all()
