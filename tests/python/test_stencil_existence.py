"""Existence of the positive scheme's stencils (issue 18, "existence, always").

Parts as CAD exporters write them: made with manifold3d in millimetres, vertices rounded to float32 and
a third of them moved one ulp (so that faces are planar only to float32 rounding), read with scale 1e-3.
On such parts the regular solve at 2h finds no stencil at some edge particles, because a neighbour lies
about 1e-6 h outside a face of a convex edge and the mixed moment is then kept; the fallbacks of
positive_laplacian (lp, wedge, grown, first_order) take those particles. The truths checked: every
particle gets a stencil with w >= 0 and moment residual <= 1e-6; the route counts measured; the
Dirichlet patch test (a harmonic quadratic, exact for a quadratic-exact scheme) to <= 1e-8.
"""
import numpy as np
import pytest

import sphheat_core as sh
from patch_field import harmonic_quadratic

m3 = pytest.importorskip("manifold3d")


def cad_like_stl(man, path, seed=0):
    """Writes `man` as a binary STL with float32 vertices, a third of them one ulp up in one coordinate."""
    mesh = man.to_mesh()
    v = np.asarray(mesh.vert_properties)[:, :3].astype(np.float32)
    f = np.asarray(mesh.tri_verts)
    rng = np.random.default_rng(seed)
    rows = np.where(rng.random(len(v)) < 1 / 3)[0]
    axis = rng.integers(0, 3, len(rows))
    v[rows, axis] = np.nextafter(v[rows, axis], np.float32(np.inf))
    t = v[f]
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    rec = np.zeros(len(f), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["n"] = n / np.linalg.norm(n, axis=1, keepdims=True)
    rec["v"] = t
    with open(path, "wb") as out:
        out.write(b"\0" * 80 + np.uint32(len(f)).tobytes() + rec.tobytes())
    return str(path)


def hex_nut():
    """24 mm across flats, 10 thick, a 12 mm bore, 30-degree chamfers on both faces. (The bore's own chamfers
    are left out: at their concave edge the solver's normal-orientation check, issue 17, refuses the cloud
    before the stencils are built.)"""
    r_out = 24 / np.sqrt(3)
    body = m3.Manifold.cylinder(10, r_out, r_out, 6, False)
    k = 10 / np.tan(np.radians(30))
    lo = m3.Manifold.cylinder(10, r_out - 1.0, r_out - 1.0 + k, 48)
    hi = m3.Manifold.cylinder(10, r_out - 1.0 + k, r_out - 1.0, 48)
    bore = m3.Manifold.cylinder(14, 6, 6, 48).translate((0, 0, -2))
    return (body ^ lo ^ hi) - bore


def octant_cube():
    """The cube [0, 1]^3 (in m) without the octant [0.5, 1]^3: three concave edges meeting at a concave corner."""
    return m3.Manifold.cube((1, 1, 1)) - m3.Manifold.cube((1, 1, 1)).translate((0.5, 0.5, 0.5))


def rod():
    """8 mm across, 80 mm long, 48 facets."""
    return m3.Manifold.cylinder(80, 4, 4, 48).translate((0, 0, -40))


PARTS = {"hex_nut": (hex_nut, 1e-3), "octant_cube": (octant_cube, 1.0), "rod": (rod, 1e-3)}


@pytest.fixture(scope="module")
def stl(tmp_path_factory):
    d = tmp_path_factory.mktemp("parts")
    return {name: cad_like_stl(make(), d / f"{name}.stl") for name, (make, _) in PARTS.items()}


def stencils(path, dx, scale, **kw):
    s = sh.Solver.from_surface(path, dx, scale=scale, **kw)
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    return s, s.positive_stencils()


# Measured at the merge of the fallbacks (particles, fallback stencils lp + wedge + grown + first_order):
# hex_nut 1608 / 1, 4748 / 2, 10490 / 2; octant_cube 1206 / 0, 3032 / 0; rod 4849 / 8, 13257 / 9. No
# first-order stencil anywhere; largest moment residual 7.9e-7 (the nut at 0.75 mm); Dirichlet patch test
# 1.4e-12 at worst. Bounds: fallbacks at most 1.5x the measured count plus 2 (a change of route is not an
# error, an explosion of them is); the patch test to the 1e-8.
CASES = [("hex_nut", 1.5e-3, 1), ("hex_nut", 1.0e-3, 2), ("hex_nut", 0.75e-3, 2), ("octant_cube", 0.1, 0),
         ("octant_cube", 0.07, 0), ("rod", 1.0e-3, 8), ("rod", 0.7e-3, 9)]


@pytest.mark.parametrize("name,dx,fallbacks", CASES)
def test_every_particle_gets_a_non_negative_quadratic_exact_stencil(stl, name, dx, fallbacks):
    """The nut at dx = 1.5, 1.0 and 0.75 mm, the cube without an octant and the rod were refused with 'no
    non-negative Laplacian stencil' before the fallbacks (issue 18); now each builds with the defaults."""
    import scipy.sparse as sp

    s, st = stencils(stl[name], dx, PARTS[name][1])
    w = sp.csr_matrix(st["weights"])
    assert w.data.min() >= 0.0 and np.asarray(st["beta"]).min() >= 0.0
    assert np.asarray(st["residual"]).max() <= 1e-6
    rc = st["route_counts"]
    assert rc["first_order"] == 0
    assert rc["lp"] + rc["wedge"] + rc["grown"] <= 1.5 * fallbacks + 2, rc
    assert (np.asarray(st["route"]) >= 0).all()  # every particle has a route (no Dirichlet patch here)
    T, _ = harmonic_quadratic(np.asarray(s.positions))
    for p in s.patch_names:
        s.set_temperature(p, T[np.asarray(s.patch_particles(p))])
    s.temperature = np.zeros(s.n_particles)
    s.solve_steady()
    assert np.abs(np.asarray(s.temperature) - T).max() / np.abs(T).max() <= 1e-8


def test_the_operator_keeps_its_sign_structure_and_no_eigenvalue_grows(stl):
    """Convection with per-particle alpha (0.5-2 x 1e3 W/m^2K) on every patch of the nut at 1.5 mm: the
    rate matrix has non-negative off-diagonal entries and row sums <= 0 (to round-off of its diagonal),
    so by Gershgorin no eigenvalue has a positive real part; the dense spectrum confirms it."""
    import scipy.sparse as sp

    s, _ = stencils(stl["hex_nut"], 1.5e-3, 1e-3)
    rng = np.random.default_rng(1)
    for p in s.patch_names:
        s.set_convection(p, alpha=rng.uniform(0.5, 2.0, len(s.patch_particles(p))) * 1e3, ambient=0.0)
    a = sp.csr_matrix(s.semi_discrete_operator()[0])
    d = np.abs(a.diagonal()).max()
    assert (a - sp.diags(a.diagonal())).min() >= 0.0
    assert np.asarray(a.sum(axis=1)).max() <= 1e-12 * d
    ev = np.linalg.eigvals(a.toarray())
    assert ev.real.max() <= 1e-12 * d
