"""The C++ operators against an independent dense NumPy reference (tests/python/reference_operators.py).

The reference is written from METHOD.md: each operator is a weighted least-squares fit solved by
a batched SVD (the C++ inverts moment matrices), the type I rows are also built a second,
axis-free way, and classes, constraint normals and kappa are derived from the patch memberships
and the conditions this file sets, not read from the solver. Clouds are 9^3 = 729 particles
(dx = 0.25, h = 1.5 dx), so every matrix is compared densely, entry by entry.

Tolerances: operator entries are O(1/dx) (gradients) or O(lambda/(rho c dx^2)) (A); both
implementations differ only by round-off, which the SVD and the normal equations each keep at a
few ulps of the largest entry times the stencil's condition number (~10). atol = 1e-12 * max|entry|
leaves a factor ~100 over the observed <= 1e-14 relative differences; rtol = 1e-10 covers large
entries. A wrong formula shows up far above that (using the patch normal instead of
Lambda n/|Lambda n| on the rotated cloud: 0.5; type II 'known' instead of 'all': 0.2).
"""

from __future__ import annotations

import functools
import pathlib
import sys

import numpy as np
import pytest

import sphheat_core as sh

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import reference_operators as ref  # noqa: E402

CLASS_NAMES = {ref.INTERIOR: "interior", ref.DIRICHLET: "dirichlet", ref.TYPE_I: "type_i", ref.TYPE_II: "type_ii"}
DX = 0.25
BOX = dict(lower=(-1, -1, -1), upper=(1, 1, 1), dx=DX, h_over_dx=1.5, scheme="paper")
# Round-off only (see module docstring): relative to the largest entry of the matrix compared.
ATOL_REL = 1e-12
# Round-off only, for entries much larger than the typical one.
RTOL = 1e-10

PATCHES = ["x-", "x+", "y-", "y+", "z-", "z+"]
CONVECTION_BCS = {p: ("convection", 2.0, 0.5) for p in PATCHES}
MIXED_BCS = {**CONVECTION_BCS, "x+": ("flux", 1.5), "y-": ("flux", 1.5), "z-": ("temperature", 0.3)}


def set_convection(s):
    s.set_convection("all", alpha=2.0, ambient=0.5)
    return CONVECTION_BCS


def set_mixed(s):
    s.set_convection("all", alpha=2.0, ambient=0.5)
    s.set_flux(["x+", "y-"], q=1.5)
    s.set_temperature("z-", value=0.3)
    return MIXED_BCS


def from_membership(positions, volumes, h, membership, patch_names, type_ii="known"):
    particle, patch, normal = membership
    return sh.Solver(np.ascontiguousarray(positions), np.asarray(volumes), h, list(particle), list(patch),
                     np.ascontiguousarray(normal), list(patch_names), type_ii=type_ii, scheme="paper")


def jittered_box(type_ii="known"):
    """The box lattice with every interior particle moved by up to 0.1 dx (fixed seed)."""
    box = sh.Solver.box(**BOX)
    x = np.array(box.positions)
    interior = np.ones(len(x), dtype=bool)
    interior[np.asarray(box.boundary_membership[0])] = False
    rng = np.random.default_rng(20140101)
    direction = rng.normal(size=(len(x), 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    step = 0.1 * DX * rng.uniform(size=(len(x), 1)) * direction
    x[interior] += step[interior]
    return from_membership(x, box.volumes, box.h, box.boundary_membership, box.patch_names, type_ii)


def rotated_box(type_ii="known"):
    """The box lattice and its face normals rotated rigidly: no face normal is along an axis."""
    box = sh.Solver.box(**BOX)
    angles = (0.3, -0.5, 0.7)
    rot = np.eye(3)
    for axis, a in enumerate(angles):
        c, s = np.cos(a), np.sin(a)
        r = np.eye(3)
        i, j = [(1, 2), (0, 2), (0, 1)][axis]
        r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
        rot = r @ rot
    particle, patch, normal = box.boundary_membership
    return from_membership(np.asarray(box.positions) @ rot.T, box.volumes, box.h,
                           (particle, patch, np.asarray(normal) @ rot.T), box.patch_names, type_ii)


def per_particle_axes(n):
    """A smooth, strongly anisotropic per-particle conductivity (N, 3)."""
    t = np.linspace(0.0, 1.0, n)
    return np.stack([1.0 + t, 2.5 - 2.0 * t**2, 0.4 + 0.3 * np.sin(7 * t)], axis=1)


# name -> (build the solver, set its conditions, conductivity or None)
CASES = {
    "convection cube": (lambda: sh.Solver.box(**BOX), set_convection, None),
    "mixed cube": (lambda: sh.Solver.box(**BOX), set_mixed, None),
    "per-axis conductivity": (lambda: sh.Solver.box(**BOX), set_mixed, (1.0, 2.5, 0.4)),
    "jittered cloud": (jittered_box, set_mixed, None),
    "type_ii all, convection": (lambda: sh.Solver.box(**BOX, type_ii="all"), set_convection, None),
    "type_ii all, mixed jittered": (lambda: jittered_box("all"), set_mixed, None),
    "rotated, per-axis conductivity": (rotated_box, set_mixed, (1.0, 2.5, 0.4)),
    "rotated, per-particle axes, all": (lambda: rotated_box("all"), set_convection, "per-particle"),
}


@functools.lru_cache(maxsize=None)
def case(name):
    """(solver, reference cloud, reference boundary data, reference (G, K) as (3, N, N))."""
    build, set_bcs, conductivity = CASES[name]
    s = build()
    bcs = set_bcs(s)
    if isinstance(conductivity, str):
        conductivity = per_particle_axes(s.n_particles)
    if conductivity is not None:
        s.set_material(rho=1.0, c=1.0, conductivity=np.asarray(conductivity, dtype=float))
    lam = np.ones(3) if conductivity is None else conductivity
    cloud = ref.Cloud(s.positions, s.volumes, s.h)
    boundary = ref.Boundary(s.n_particles, s.boundary_membership, list(s.patch_names), bcs, lam)
    g, k = ref.boundary_gradient(cloud, boundary.classes, boundary.constraint_normal, type_ii=s.type_ii)
    return s, cloud, boundary, g, k


def assert_entries_equal(actual, expected, what, classes, rows_per_particle):
    """Dense entry-by-entry comparison; on failure, name the particle classes of the bad rows."""
    actual = np.asarray(actual)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    scale = np.abs(expected).max()
    diff = np.abs(actual - expected)
    bad = diff > ATOL_REL * scale + RTOL * np.abs(expected)
    if bad.any():
        bad_rows = np.flatnonzero(bad.any(axis=1)) if bad.ndim == 2 else np.flatnonzero(bad)
        row_diff = diff.max(axis=1) if diff.ndim == 2 else diff
        report = []
        for code, label in CLASS_NAMES.items():
            mine = bad_rows[classes[bad_rows // rows_per_particle] == code]
            if mine.size:
                worst = mine[np.argmax(row_diff[mine])]
                report.append(f"{label}: {mine.size} rows, worst row {worst} (particle {worst // rows_per_particle}) "
                              f"off by {row_diff[worst]:.3e}")
        pytest.fail(f"{what} differs from the reference (max |entry| {scale:.3e}): " + "; ".join(report))


def test_kernel_is_eq2():
    """Truth: eq. 2, the cubic spline with support 2h, including both break points and the edge."""
    h = 0.375
    d = np.concatenate([np.linspace(0.0, 2.5 * h, 101), [h, 2 * h, np.nextafter(2 * h, 0.0)]])
    got = np.array([sh.kernel_value("cubic_spline", float(di), h) for di in d])
    # Round-off: W <= 1/(pi h^3) ~ 6, a few ulps per polynomial evaluation.
    np.testing.assert_allclose(got, ref.cubic_spline(d, h), rtol=1e-13, atol=1e-13 * ref.cubic_spline(0.0, h))


@pytest.mark.parametrize("name", ["mixed cube", "jittered cloud"])
def test_neighbours_are_strictly_within_2h(name):
    """Truth: the neighbours of i are all j != i with |x_j - x_i| < 2h (lattice distances hit 2h exactly)."""
    s, cloud = case(name)[:2]
    offsets, indices = s.neighbours()
    got = np.zeros((s.n_particles, s.n_particles), dtype=bool)
    got[np.repeat(np.arange(s.n_particles), np.diff(offsets)), indices] = True
    np.testing.assert_array_equal(got, cloud.neighbour)


def test_reference_plain_gradient_is_exact_for_linear_fields():
    """Truth (self-check of the reference): eq. 4 reproduces the gradient of a linear field exactly."""
    cloud = case("jittered cloud")[1]
    d = ref.plain_gradient(cloud)
    a = np.array([0.7, -1.3, 2.1])
    grad = np.stack([d[k] @ (cloud.x @ a + 0.4) for k in range(3)], axis=1)
    # Round-off: entries ~3.4 times |T| ~ 4 summed over ~100 neighbours, ~1e-13; margin 100.
    np.testing.assert_allclose(grad, np.broadcast_to(a, grad.shape), rtol=0, atol=1e-11)


@pytest.mark.parametrize("name", ["convection cube", "jittered cloud", "rotated, per-axis conductivity"])
def test_plain_gradient_matches_reference(name):
    """Truth: eqs. 3-4, grad f_i = sum_j (f_j - f_i) W_ij M_i^{-1} x_ji V_j, at every particle."""
    s, cloud, boundary = case(name)[:3]
    expected = ref.interleave(ref.plain_gradient(cloud))
    # Tolerance: round-off, ATOL_REL * max|entry| (entries O(1/dx)) and RTOL.
    assert_entries_equal(s.plain_gradient_operator().toarray(), expected, "plain gradient", boundary.classes, 3)


@pytest.mark.parametrize("name", list(CASES))
def test_boundary_gradient_matches_reference(name):
    """Truth: eqs. 10-13 at type I, eqs. 14-16 at type II (composed, or coupled for 'all'), eqs. 3-4 elsewhere;
    classes from the memberships (temperature wins; one patch -> type I; several -> type II),
    n' = Lambda n / |Lambda n| and kappa = (qbar or alpha (Ta - T)) / |Lambda n|."""
    s, cloud, boundary, g, k = case(name)
    np.testing.assert_array_equal(s.particle_class, boundary.classes)
    # Round-off: unit vectors, one division by a norm.
    np.testing.assert_allclose(s.constraint_normal(), boundary.constraint_normal, rtol=0, atol=1e-14)
    t = np.random.default_rng(7).uniform(0.0, 2.0, s.n_particles)
    s.temperature = t
    # Round-off: kappa = O(alpha Ta / lambda) ~ 1-10, two operations.
    np.testing.assert_allclose(s.kappa(), boundary.kappa(t), rtol=1e-14, atol=1e-14)

    g_cpp, k_cpp = (m.toarray() for m in s.gradient_operator())
    # Tolerance: round-off, ATOL_REL * max|entry| (G entries O(1/dx), K entries O(1)) and RTOL.
    assert_entries_equal(g_cpp, ref.interleave(g), "G", boundary.classes, 3)
    assert_entries_equal(k_cpp, ref.interleave(k), "K", boundary.classes, 3)


@pytest.mark.parametrize("name", ["mixed cube", "rotated, per-particle axes, all"])
def test_reference_type_i_forms_agree(name):
    """Truth (self-check of the reference): the constrained least-squares minimiser is unique, so eqs. 12-13
    (solve for axis k) and an axis-free parametrisation of the constraint plane give the same rows."""
    s, cloud, boundary, g, k = case(name)
    g2, k2 = ref.boundary_gradient(cloud, boundary.classes, boundary.constraint_normal, type_ii=s.type_ii,
                                   type_i_form="nullspace")
    # Tolerance: round-off, as for the C++ comparison.
    assert_entries_equal(ref.interleave(g2), ref.interleave(g), "G (null-space form)", boundary.classes, 3)
    assert_entries_equal(ref.interleave(k2), ref.interleave(k), "K (null-space form)", boundary.classes, 3)


@pytest.mark.parametrize("name", ["mixed cube", "type_ii all, mixed jittered", "rotated, per-particle axes, all"])
def test_boundary_gradient_exact_for_linear_fields_and_constraint_holds(name):
    """Truths independent of both implementations: (a) for T = a.x + b and kappa_i = n'_i . a, G T + K kappa = a
    at every particle (eq. 4 exactness, the fit of eqs. 10-13 is exact for fields that satisfy the
    constraint, eqs. 14-16 reproduce constants); (b) n'_i . (G T + K kappa)_i = kappa_i at type I for any T."""
    s, cloud, boundary = case(name)[:3]
    g_cpp, k_cpp = (m.toarray() for m in s.gradient_operator())
    a = np.array([0.7, -1.3, 2.1])
    kappa = boundary.constraint_normal @ a  # zero off type I
    grad = (g_cpp @ (cloud.x @ a + 0.4) + k_cpp @ kappa).reshape(-1, 3)
    # Round-off: entries ~3.4 times |T| ~ 4 summed over ~100 terms (and the type II compositions), ~1e-13.
    np.testing.assert_allclose(grad, np.broadcast_to(a, grad.shape), rtol=0, atol=1e-10)

    rng = np.random.default_rng(3)
    t = rng.uniform(0.0, 2.0, s.n_particles)
    kappa = rng.uniform(-1.0, 1.0, s.n_particles) * (boundary.classes == ref.TYPE_I)
    grad = (g_cpp @ t + k_cpp @ kappa).reshape(-1, 3)
    t1 = boundary.classes == ref.TYPE_I
    # Round-off: gradients of a random field are O(|T|/dx) ~ 10; n'.g cancels to kappa ~ 1.
    np.testing.assert_allclose(np.einsum("id,id->i", boundary.constraint_normal[t1], grad[t1]), kappa[t1],
                               rtol=0, atol=1e-11)


@pytest.mark.parametrize("conductivity", ["per-axis", "per-particle per-axis"])
def test_semi_discrete_operator_matches_reference(conductivity):
    """Truth: eqs. 5-6, dT/dt = (sum_d D_d Lambda_d (G_eff T + g0)_d + Q)/(rho c) with G_eff = G + K diag(c1),
    g0 = K c0, D the plain gradient; rows of Dirichlet particles zero. Mixed cube, per-particle rho, c, Q."""
    s = sh.Solver.box(**BOX)
    bcs = set_mixed(s)
    n = s.n_particles
    x = np.asarray(s.positions)
    rho = 1.0 + 0.5 * np.cos(x[:, 0] + 2 * x[:, 1])
    c = 0.8 + 0.3 * x[:, 2] ** 2
    lam = np.array([1.0, 2.5, 0.4]) if conductivity == "per-axis" else per_particle_axes(n)
    q = np.sin(3 * x[:, 0]) * np.exp(x[:, 1]) + 0.2
    s.set_material(rho=rho, c=c, conductivity=lam)
    s.set_source(q=q)

    cloud = ref.Cloud(s.positions, s.volumes, s.h)
    boundary = ref.Boundary(n, s.boundary_membership, list(s.patch_names), bcs, lam)
    np.testing.assert_array_equal(s.particle_class, boundary.classes)
    g, k = ref.boundary_gradient(cloud, boundary.classes, boundary.constraint_normal)
    a_ref, b_ref = ref.semi_discrete(ref.plain_gradient(cloud), g, k, boundary, lam, rho, c, q)

    a_cpp, b_cpp = s.semi_discrete_operator()
    # Tolerance: round-off, ATOL_REL * max|entry| (A entries O(lambda/(rho c dx^2)), a product of two
    # O(1/dx) operators summed over ~100 terms, observed ~5e-15 relative) and RTOL.
    assert_entries_equal(a_cpp.toarray(), a_ref, "A", boundary.classes, 1)
    assert_entries_equal(b_cpp, b_ref, "b", boundary.classes, 1)
    assert not a_ref[boundary.classes == ref.DIRICHLET].any() and not b_ref[boundary.classes == ref.DIRICHLET].any()
