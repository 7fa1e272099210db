"""Face conditions with per-particle data at edges and corners (issue 18, "exact face conditions
with data").

Truth: a harmonic quadratic T (the patch test of issue 17/18, in coordinates centred on the cloud
and scaled by its half-extent) is the exact steady state of a quadratic-exact scheme when every
patch carries the per-particle data that T satisfies there: Dirichlet T, flux k grad T . n,
convection alpha (ambient - T) = k grad T . n with the ambient (and alpha) per particle, or a flux
beside radiation. The positive scheme closes the mixed second moments its edge and corner
stencils cannot reproduce from the face data differentiated along each face (MixedMoment): with
the slopes of c0 and c1 taken at every evaluation, the curvature of the face and the tangent in
the plane of the two constraint directions, data quadratic along the faces are reproduced at any
dihedral angle; what is not exact is measured below.
"""

import numpy as np
import pytest

import sphheat_core as sh
from patch_field import harmonic_quadratic

S = sh.shapes
SIGMA = sh.STEFAN_BOLTZMANN


PARTS = {
    "box": lambda: S.Box((0, 0, 0), (1, 1, 1)),
    # Concave right-angle edges (the notch) and convex ones.
    "l_bracket": lambda: S.Box((0, 0, 0), (2, 2, 0.5)) - S.Box((1, 1, -1), (3, 3, 1)).renamed("notch."),
    # Curved faces meeting planes at every angle from 90 to 180 degrees, and a concave corner.
    "sphere_minus_cube": lambda: S.Sphere((0, 0, 0), 1.0) - S.Box((0, 0, 0), (2, 2, 2)).renamed("cut."),
    # A cylinder across a cube's diagonal: planes meeting a curved face at acute and obtuse angles.
    "tilted_cylinder": lambda: S.Box((-1, -1, -1), (1, 1, 1)) & S.Cylinder((0, 0, 0), 0.9, 4.0, (1, 1, 0)).renamed("cyl."),
    # Right-angled edges between a cylinder and its caps.
    "cylinder": lambda: S.Cylinder((0, 0, 0), 0.5, 1.0, (0, 0, 1)),
}


def on_patches(s):
    """(name, particle ids, their outward normals) per patch."""
    part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
    for k, name in enumerate(s.patch_names):
        sel = np.where(patch == k)[0]
        where = {int(p): j for p, j in zip(part[sel], sel)}
        idx = np.asarray(s.patch_particles(name))
        yield name, idx, normal[[where[int(p)] for p in idx]]


def patch_error(s, mode, k=1.0):
    """Sets the data of `mode` on every patch of `s` for the exact T, solves the steady state and
    returns max |T - exact| / max |exact|."""
    x = np.asarray(s.positions)
    t, g = harmonic_quadratic(x)
    if mode == "radiation":
        t = t + 300.0  # kelvin
    s.set_material(rho=1.0, c=1.0, conductivity=k)
    for p, (name, idx, n) in enumerate(on_patches(s)):
        q = k * np.einsum("ij,ij->i", g[idx], n)  # the heat flux into the body, k dT/dn (W/m^2)
        if mode == "convection":
            s.set_convection(name, alpha=1.0, ambient=t[idx] + q)
        elif mode == "alpha":
            a = 1.0 + 0.5 * np.sin(3.0 * x[idx, 0]) * np.cos(2.0 * x[idx, 2])
            s.set_convection(name, alpha=a, ambient=t[idx] + q / a)
        elif mode == "mixed":
            # Dirichlet, flux and convection data side by side (one patch in three each).
            if p % 3 == 0:
                s.set_temperature(name, value=t[idx])
            elif p % 3 == 1:
                s.set_flux(name, q)
            else:
                s.set_convection(name, alpha=2.0, ambient=t[idx] + q / 2.0)
        elif mode == "radiation":
            # A per-particle flux beside radiation: q_i + eps sigma (Ta^4 - T^4) = k dT/dn.
            s.set_flux(name, q - 0.5 * SIGMA * (350.0**4 - t[idx] ** 4))
            s.set_radiation(name, emissivity=0.5, ambient=350.0)
    s.temperature = np.full(s.n_particles, 300.0 if mode == "radiation" else 0.0)
    s.solve_steady(linear_solver="direct", nonlinear_tol=1e-14)
    return float(np.abs(np.asarray(s.temperature) - t).max() / np.abs(t).max())


@pytest.mark.parametrize("part, dx", [("box", 0.2), ("l_bracket", 0.25), ("sphere_minus_cube", 0.25),
                                      ("cylinder", 0.25)])
@pytest.mark.parametrize("mode", ["convection", "mixed"])
def test_quadratic_face_data_are_exact_at_edges_and_corners(part, dx, mode):
    """Per-particle convection ambients, and Dirichlet / flux / convection data side by side,
    reproduce the harmonic quadratic at faces, edges (right-angled, concave, and curved faces
    meeting planes at 90-180 degrees) and corners. Measured at most 1.4e-12."""
    s = sh.Solver.from_shape(PARTS[part](), dx)
    err = patch_error(s, mode)
    print(f"{part} {mode}: {err:.2e}")
    assert err < TOL


# Not exact, measured (the truth would be exactness; the gaps are what the closure leaves):
# - a per-particle alpha (here 1 + sin(3x) cos(2z) / 2) makes c0 = k dT/dn + alpha T / k cubic or
#   worse along a face, and the slopes are exact only for data quadratic along it;
# - the tilted cylinder's faces meet the box's planes along directions that are not principal
#   directions of the cylinder: the geodesic torsion part of dn'/dt (along the edge) needs the
#   gradient along the edge, which the two face conditions do not give.
INEXACT = {("l_bracket", "alpha"): 1.03e-4, ("sphere_minus_cube", "alpha"): 2.77e-3,
           ("tilted_cylinder", "convection"): 1.73e-2, ("tilted_cylinder", "mixed"): 1.74e-2}


@pytest.mark.parametrize("part, mode", sorted(INEXACT))
def test_face_data_the_closure_does_not_make_exact(part, mode):
    """The cases above stay within 1.5x of their measured error at dx = 0.25 (a regression guard,
    not a truth); the box's lattice edges need no closure and are exact with any alpha."""
    s = sh.Solver.from_shape(PARTS[part](), 0.25)
    err = patch_error(s, mode)
    print(f"{part} {mode}: {err:.2e}")
    assert err < 1.5 * INEXACT[(part, mode)]
    assert patch_error(sh.Solver.from_shape(PARTS["box"](), 0.2), "alpha") < TOL


@pytest.mark.parametrize("support, measured", [("compact", 3.2e-15), ("fixed", 1.68e-5)])
def test_per_particle_flux_beside_radiation(support, measured):
    """A per-particle flux on radiating patches (refused before). Its data are
    q = k dT/dn - eps sigma (Ta^4 - T^4), quartic along a face for this T, so edge rows whose
    stencils need the closure (the fixed support's) keep the slope's truncation error; the
    compact lattice stencils need none and reproduce the quadratic. Within 1.5x of the measured
    error (compact: the tolerance of the exact cases)."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, support=support)
    err = patch_error(s, "radiation")
    print(f"radiation {support}: {err:.2e}")
    assert err < max(1.5 * measured, TOL)


def test_per_particle_ambient_beside_a_table_of_alpha_follows_the_table():
    """A per-particle ambient with alpha given as a table in time (refused before: the slope would
    go stale). Assembled at t = 0 and solved at t = 0.5, where alpha = 2: the quadratic whose
    ambient is T + k dT/dn / 2 is reproduced, so the edge rows took the data at t = 0.5."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.2, support="fixed")
    x = np.asarray(s.positions)
    t, g = harmonic_quadratic(x)
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    for name, idx, n in on_patches(s):
        s.set_convection(name, alpha=[(0.0, 1.0), (1.0, 3.0)], ambient=t[idx] + np.einsum("ij,ij->i", g[idx], n) / 2.0)
    s.semi_discrete_operator()  # assembled at t = 0
    s.time = 0.5
    s.temperature = np.zeros(s.n_particles)
    s.solve_steady(linear_solver="direct")
    assert np.abs(s.temperature - t).max() / np.abs(t).max() < TOL


# The exact cases are measured at or below 1.4e-12 relative; 1e-10 leaves room for the stencil
# solve's accepted residual (1e-11 scaled) on other platforms, far below the 4e-4 - 1.2e-3 of before.
TOL = 1e-10
