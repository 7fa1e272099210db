"""The default "positive" scheme: one non-negative, quadratic-exact stencil per particle.

Truths checked here:
- the stencils are non-negative with zero row sums (the assembled operator is a Metzler matrix
  whose Gershgorin discs lie in Re <= 0), so no eigenvalue has a positive real part: asserted on
  dense spectra of the cube, a jittered cube and a cube with every kind of face;
- exactly one zero eigenvalue for an insulated body;
- the discrete Laplacian is exact for linear and quadratic fields at every particle layer,
  wall layers included (to the moment-solve tolerance);
- the paper's case at the paper's resolution meets the paper's figures and more;
- the heat balance of case N closes to a bound that falls with dx.
"""

import numpy as np
import pytest

import sphheat_core as sh
from sphheat_core.paper import paper_solver

import cubes
from cubes import BOX, spectrum

def cube(bc, dx=0.2, jitter=False, scheme="positive"):
    """The test cube; jittered clouds move every particle by up to 0.2 dx, face particles within
    their faces."""
    return cubes.cube(bc, scheme, dx=dx, jitter=0.2 if jitter else 0.0, seed=7)


@pytest.mark.parametrize("bc", ["R", "N", "insulated", "mixed"])
@pytest.mark.parametrize("jitter", [False, True])
def test_no_growing_modes_on_small_clouds(bc, jitter):
    """Dense spectra at dx = 0.2 (1331 particles): max Re <= 1e-9 rho(A); one zero eigenvalue
    for the insulated-like cases (N, insulated), none for R and mixed."""
    ev, rho = spectrum(cube(bc, jitter=jitter))
    assert ev.real.max() <= 1e-9 * rho, ev.real.max()
    zeros = np.sum(np.abs(ev) <= 1e-9 * rho)
    assert zeros == (1 if bc in ("N", "insulated") else 0)


def test_rightmost_eigenvalue_close_to_exact():
    """Case R at dx = 0.2: the slowest mode decays at -3 mu_1^2 = -2.2205 (mu tan mu = 1),
    measured -2.2428."""
    ev, _ = spectrum(cube("R"))
    mu1 = sh.exact.convection_roots(1.0, 1)[0]
    assert abs(ev.real.max() - (-3 * mu1**2)) < 0.03


@pytest.mark.parametrize("jitter", [False, True])
def test_stencils_are_non_negative_metzler_rows(jitter):
    """w_ij >= 0, beta >= 0; A has non-negative off-diagonal entries and row sums <= 0, so every
    Gershgorin disc lies in Re <= 0. Rows sum to zero exactly where no convection acts."""
    s = cube("mixed", jitter=jitter)
    st = s.positive_stencils()
    assert st["weights"].data.min() >= 0.0 and st["beta"].min() >= 0.0
    a, _ = s.semi_discrete_operator()
    coo = a.tocoo()
    off = coo.row != coo.col
    assert coo.data[off].min() >= 0.0
    rows = np.asarray(a.sum(axis=1)).ravel()
    scale = np.abs(a.diagonal()).max()
    assert rows.max() <= 1e-12 * scale
    free = s.particle_class != int(sh.ParticleClass.dirichlet)
    assert np.all(a.diagonal()[free] < 0.0)
    assert st["residual"].max() < 1e-6


def layers(x, dx):
    return np.round((1.0 - np.abs(x).max(axis=1)) / dx).astype(int)


@pytest.mark.parametrize("jitter", [False, True])
def test_laplacian_of_quadratic_exact_at_every_layer(jitter):
    """T = |x|^2/2 has Laplacian 3 and normal flux n . grad T = 1 on every face of [-1, 1]^3:
    with flux q = 1 on all faces, A T + b = 3 at every particle, every layer (measured
    <= 1e-9; the paper's two passes are off by 0.04-0.22 in the wall layers)."""
    s = cube("N", dx=0.2, jitter=jitter)
    a, b = s.semi_discrete_operator()
    x = s.positions
    lap = a @ (0.5 * np.sum(x**2, axis=1)) + b
    err = np.abs(lap - 3.0)
    for layer in range(6):
        assert err[layers(x, 0.2) == layer].max() < 1e-8, (layer, err[layers(x, 0.2) == layer].max())


def test_linear_fields_are_steady():
    """T = a . x with the matching flux q = n . a on each face is a steady solution: A T + b = 0."""
    g = np.array([0.3, -1.2, 0.7])
    s = cube("insulated", dx=0.2, jitter=True)
    for name, n in zip(s.patch_names, [(-1, 0, 0), (1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1)]):
        s.set_flux(name, q=float(np.dot(n, g)))
    a, b = s.semi_discrete_operator()
    rate = a @ (s.positions @ g) + b
    assert np.abs(rate).max() < 1e-8


def rate_errors(dx):
    """Max |A T + b - dT/dt| per class for the exact solution of case R at t = 0.2."""
    s = paper_solver("R", dx=dx)
    a, b = s.semi_discrete_operator()
    x = s.positions
    t, dt = 0.2, 1e-5
    exact_rate = (sh.exact.case_r(x, t + dt) - sh.exact.case_r(x, t - dt)) / (2 * dt)
    err = np.abs(a @ sh.exact.case_r(x, t) + b - exact_rate)
    cls = s.particle_class
    return [err[cls == int(c)].max() for c in (sh.ParticleClass.interior, sh.ParticleClass.type_i, sh.ParticleClass.type_ii)]


def test_truncation_error_falls_at_every_class():
    """Case R's exact solution (convection on every face, so non-zero mixed derivatives at edges
    and corners) in the semi-discrete equation: the rate error falls at second order inside and at
    first order on faces, edges and corners. Measured with the default compact supports at
    dx = 0.2 / 0.1: interior 0.0128 / 0.00326, type I 0.0367 / 0.0187, type II 0.0438 / 0.0238
    (ratios 3.94, 1.96, 1.84); with the fixed 2h support at dx = 0.2 / 0.1 / 0.05: interior
    0.0356 / 0.0104 / 0.0026, type I 0.107 / 0.059 / 0.031, type II 0.206 / 0.110 / 0.056."""
    coarse, fine = rate_errors(0.2), rate_errors(0.1)
    assert coarse[0] / fine[0] > 3.0
    assert coarse[1] / fine[1] > 1.7 and coarse[2] / fine[2] > 1.7


def errors(case, dx, dt=1e-3, times=(0.001, 0.01, 0.05, 0.1, 0.2)):
    # The fixed 2h support: these are its measured figures, and dt = 1e-3 is within its Euler
    # limit at h = 1.5 dx (the compact default's figures are in test_cli / docs/verification).
    s = paper_solver(case, dx=dx, support="fixed")
    exact = sh.exact.case_r if case == "R" else sh.exact.case_n
    out = []
    for t in times:
        s.advance(t_end=t, dt=dt)
        re1, re2, _ = sh.error_measures(s.temperature, exact(s.positions, t))
        out.append((t, re1, re2))
    return out


def test_paper_case_r_beats_paper_figures():
    """dx = 0.05, dt = 0.001 (the paper's): measured Re1 0.376 / 0.224 / 0.110 / 0.071 / 0.043 %,
    Re2 2.02 / 0.68 / 0.18 / 0.15 / 0.20 % at t = 0.001 / 0.01 / 0.05 / 0.1 / 0.2. The paper:
    Re1 < 1 %, Re2 <= 8.4 %; the stretch goal Re2 <= 1 % is met from t = 0.01, Re1 <= 0.1 %
    from t = 0.1 only."""
    rows = errors("R", 0.05)
    for t, re1, re2 in rows:
        assert re1 < 0.01 and re2 <= 0.084
        if t >= 0.01:
            assert re2 <= 0.01
        if t >= 0.1:
            assert re1 <= 0.001


def test_paper_case_n_beats_paper_figures():
    """dx = 0.05: measured Re1 0.412 / 0.309 / 0.220 / 0.180 / 0.141 %, Re2 2.43 / 0.93 / 0.35 /
    0.23 / 0.15 %; the paper: from t = 0.01, Re1 <= 0.6 %, Re2 <= 6 %."""
    for t, re1, re2 in errors("N", 0.05):
        if t >= 0.01:
            assert re1 <= 0.006 and re2 <= 0.06


def test_heat_balance_closes_as_dx_falls():
    """Case N, unit flux into all six faces of area 4: the heat gained, weighted by trapezoidal
    volumes, should grow at rate 24 (examples/heat_balance.py, over t = 0.1). With the fixed 2h
    support the gap falls with dx: measured 1.745 / 0.498 at dx = 0.2 / 0.1. With the default
    compact supports it closes to round-off at both: measured 2.3e-12 / 1.4e-12."""
    import heat_balance  # examples/, on the path through conftest
    args = ["--dx", "0.2", "0.1", "--t-end", "0.1"]
    # Pinned to the fixed support: what falls with dx is its gap (the compact one is round-off).
    fixed = [abs(rate - 24.0) for _, rate in heat_balance.main(args + ["--support", "fixed"])]
    assert fixed[1] < 0.5 * fixed[0], fixed  # measured ratio 0.285
    assert fixed[0] < 1.5 * 1.745 and fixed[1] < 1.5 * 0.498, fixed  # measured 1.745, 0.498; 1.5x
    # The default (compact): measured 2.31e-12 and 1.42e-12 (the gap no longer falls with dx, it
    # is round-off of sums near 24); the bound is 1.5x the larger.
    gaps = [abs(rate - 24.0) for _, rate in heat_balance.main(args)]
    assert max(gaps) < 1.5 * 2.31e-12, gaps


def test_results_do_not_depend_on_threads():
    runs = []
    for threads in (1, 2):
        s = paper_solver("R", dx=0.1, threads=threads)
        s.advance(t_end=0.02, dt=1e-3)
        runs.append(s.temperature.copy())
    np.testing.assert_array_equal(runs[0], runs[1])


@pytest.mark.parametrize("jitter", [False, True])
def test_per_axis_conductivity_quadratic_exact(jitter):
    """Lambda = diag(1, 2.5, 0.4), rho c = 2: T = |x|^2/2 has div(Lambda grad T) = 3.9 and face flux
    (Lambda grad T) . n = lambda_d on the faces normal to axis d, so A T + b = 3.9 / 2 everywhere."""
    k = np.array([1.0, 2.5, 0.4])
    s = cube("insulated", jitter=jitter)
    s.set_material(rho=2.0, c=1.0, conductivity=k)
    for d, axis in enumerate("xyz"):
        s.set_flux([axis + "-", axis + "+"], q=float(k[d]))
    a, b = s.semi_discrete_operator()
    rate = a @ (0.5 * np.sum(s.positions**2, axis=1)) + b
    assert np.abs(rate - k.sum() / 2.0).max() < 1e-8


def l_shaped_prism(dx=0.25):
    """[-1, 1]^3 without the quarter x > 0, y > 0: two re-entrant faces meeting at a concave edge."""
    g = np.arange(-1.0, 1.0 + 1e-9, dx)
    x = np.array([(a, b, c) for a in g for b in g for c in g if not (a > 1e-9 and b > 1e-9)])
    faces = {"x-": (0, -1.0, (-1, 0, 0)), "x+": (0, 1.0, (1, 0, 0)), "y-": (1, -1.0, (0, -1, 0)),
             "y+": (1, 1.0, (0, 1, 0)), "z-": (2, -1.0, (0, 0, -1)), "z+": (2, 1.0, (0, 0, 1)),
             "ix": (0, 0.0, (1, 0, 0)), "iy": (1, 0.0, (0, 1, 0))}
    part, patch, normal = [], [], []
    for i, p in enumerate(x):
        for k, (axis, value, n) in enumerate(faces.values()):
            on = abs(p[axis] - value) < 1e-9
            if axis < 2 and value == 0.0:  # re-entrant faces: x = 0 for y >= 0, y = 0 for x >= 0
                on = on and p[1 - axis] > -1e-9
            if on:
                part.append(i)
                patch.append(k)
                normal.append(n)
    return sh.Solver(x, np.full(len(x), dx**3), 1.5 * dx, part, patch, np.array(normal, float), list(faces))


@pytest.mark.parametrize("alpha", [1.0, 100.0])
def test_concave_edge_keeps_its_mixed_moment_and_does_not_grow(alpha):
    """At a concave edge a non-negative stencil can meet the mixed moment, so it is kept (dropping
    it there, as review found, made the edge-row correction raise the diagonal: at alpha = 40 the
    operator had 7 growing modes). Strong convection must not create growth."""
    s = l_shaped_prism()
    s.set_convection("all", alpha=alpha, ambient=0.0)
    a, _ = s.semi_discrete_operator()
    ev = np.linalg.eigvals(a.toarray())
    rho = np.abs(ev).max()
    assert ev.real.max() <= 1e-9 * rho, ev.real.max()
    assert np.asarray(a.sum(axis=1)).max() <= 1e-12 * np.abs(a.diagonal()).max()


def rotation():
    q, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    return q if np.linalg.det(q) > 0 else q * np.array([-1.0, 1.0, 1.0])


def test_rotated_box_quadratic_with_mixed_hessian_is_exact():
    """A cube rotated off the axes, T = (x'^2 - y'^2)/2 in the cube's frame (Laplacian 0; face
    fluxes +1 on x' faces, -1 on y' faces, 0 on z'): exact at every particle, edges and corners
    included (before the review fix the edge rows were off by 0.384 at every dx)."""
    r = rotation()
    b = sh.Solver.box(**BOX, dx=0.2)
    p, patch, normal = b.boundary_membership
    s = sh.Solver(b.positions @ r.T, b.volumes, b.h, p, patch, np.asarray(normal) @ r.T, b.patch_names)
    s.set_flux(["x-", "x+"], q=1.0)
    s.set_flux(["y-", "y+"], q=-1.0)
    a, rhs = s.semi_discrete_operator()
    x0 = b.positions
    rate = a @ (0.5 * (x0[:, 0] ** 2 - x0[:, 1] ** 2)) + rhs
    assert np.abs(rate).max() < 1e-8


def test_seam_between_two_patches_of_one_face_is_exact():
    """A face split into two patches: particles on the seam belong to both, with the same normal.
    Their normal second moment must not be dropped as if the seam were an edge."""
    b = sh.Solver.box(**BOX, dx=0.2)
    p, patch, normal = b.boundary_membership
    x = b.positions
    part, pat, nrm = [], [], []
    for i, k, n in zip(p, patch, np.asarray(normal)):
        if k == 1 and x[i, 1] > -1e-9:  # x+ for y >= 0 becomes patch 6; the seam y = 0 is on both
            part.append(i), pat.append(6), nrm.append(n)
            if abs(x[i, 1]) < 1e-9:
                part.append(i), pat.append(1), nrm.append(n)
        else:
            part.append(i), pat.append(k), nrm.append(n)
    s = sh.Solver(x, b.volumes, b.h, part, pat, np.array(nrm), list(b.patch_names) + ["x+ upper"])
    s.set_flux("all", q=1.0)
    a, rhs = s.semi_discrete_operator()
    assert np.abs(a @ (0.5 * np.sum(x**2, axis=1)) + rhs - 3.0).max() < 1e-8


def test_reported_flux_satisfies_type_i_condition_exactly():
    """The flux the positive scheme reports (s.flux(), lambda grad T from the paper's boundary
    gradient) meets n' . grad T = kappa at every type I particle, for any temperature field."""
    s = cube("mixed", jitter=True)
    s.set_material(rho=1.0, c=1.0, conductivity=(1.0, 2.5, 0.4))
    s.temperature = np.random.default_rng(3).uniform(0.0, 2.0, s.n_particles)
    grad = s.flux() / np.array([1.0, 2.5, 0.4])
    type_i = s.particle_class == int(sh.ParticleClass.type_i)
    residual = np.sum(s.constraint_normal() * grad, axis=1) - s.kappa()
    assert np.abs(residual[type_i]).max() < 1e-12 * max(1.0, np.abs(grad).max())


@pytest.mark.parametrize("jitter", [False, True])
def test_stable_dt_is_inside_the_true_euler_limit(jitter):
    """A is not symmetric, so forward Euler needs |1 + dt lambda| <= 1 for complex lambda, not only
    dt <= 2/rho. At dt = stable_dt() every eigenvalue satisfies it (measured on the lattice:
    stable_dt 0.0262 against the exact limit min -2 Re(lambda)/|lambda|^2 = 0.0274)."""
    s = cube("R", jitter=jitter)
    dt = s.stable_dt()
    ev, _ = spectrum(s)
    assert np.abs(1.0 + dt * ev).max() <= 1.0 + 1e-12


@pytest.mark.parametrize("h_over_dx", [1.2, 2.0])
def test_other_smoothing_lengths_and_strong_jitter(h_over_dx):
    """h = 1.2 dx and 2 dx, interior particles jittered by up to 0.45 dx, convection alpha = 5:
    the stencil solve succeeds (measured residual <= 1e-11, at most 9 Newton steps) and the
    dense spectrum has no growing mode (measured max Re / rho -0.026 and -0.037)."""
    s = cubes.cube("R", "positive", dx=0.25, jitter=0.45, seed=5, h_over_dx=h_over_dx)
    s.set_convection("all", alpha=5.0, ambient=0.0)
    assert s.positive_stencils()["residual"].max() < 1e-10
    ev, rho = spectrum(s)
    assert ev.real.max() <= 1e-9 * rho
