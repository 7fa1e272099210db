"""The assembled semi-discrete operator dT/dt = A T + b, its time-step limit and its growing modes.

`s.semi_discrete_operator()` returns the (A, b) that the solver claims to integrate. These tests
check it against truths that do not come from that assembly: the forward Euler step the solver
actually takes, the physics of an insulated body (constants are steady), the dense spectrum (for
`stable_dt`), and, last, a measured property of the paper's scheme: at dx = 0.2 the rightmost
eigenvalue of A has a positive real part and its mode sits at the edges and corners
(examples/stability.py measures it at dx = 0.2, 0.1, 0.05).

All clouds are the cube [-1, 1]^3 with rho = c = lambda = 1 and h = 1.5 dx: dx = 0.25 (729
particles) except the last test (dx = 0.2, 1,331 particles, one dense eig of a few seconds).
EPS is the double-precision unit roundoff scale (2.2e-16).
"""

from __future__ import annotations

import numpy as np
import pytest

import sphheat_core as sh
from cubes import set_faces

EPS = np.finfo(float).eps
DX = 0.25
BOX = dict(lower=(-1, -1, -1), upper=(1, 1, 1), dx=DX, h_over_dx=1.5, scheme="paper")
TYPE_II = 3  # s.particle_class code of edge and corner particles


def cube(case: str) -> sh.Solver:
    """dx = 0.25 cube: 'R' convection alpha = 1, Ta = 0; 'N' flux q = 1; 'insulated' flux q = 0."""
    s = sh.Solver.box(**BOX)
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    return set_faces(s, case)


@pytest.mark.parametrize("case", ["R", "N"])
def test_forward_euler_step_is_the_assembled_operator(case):
    """Truth: the solver integrates the ODE it reports. One forward Euler step of `advance` from a
    random T0 equals T0 + dt (A T0 + b), with (A, b) from `semi_discrete_operator()`.

    The step evaluates the two sparse passes (flux, then divergence) while A is their product, so
    the two differ by round-off in the sums: a few EPS of the scale |T0| + dt (|A| |T0| + |b|)
    (measured <= 4.3e-16 of it). Tolerance 1e-13 of that scale, ~200 times the measured; a wrong
    b, a missing boundary row or a dt applied twice is O(1) of it.
    """
    s = cube(case)
    A, b = s.semi_discrete_operator()
    n = s.n_particles
    assert A.shape == (n, n) and b.shape == (n,)
    T0 = np.random.default_rng(7).uniform(0.5, 1.5, n)
    s.temperature = T0
    dt = 0.5 * s.stable_dt()
    s.advance(t_end=dt, dt=dt)
    assert s.steps_taken == 1
    expected = T0 + dt * (A @ T0 + b)
    scale = np.abs(T0) + dt * (abs(A) @ np.abs(T0) + np.abs(b))
    # Round-off only (docstring): 1e-13 of the per-particle scale.
    np.testing.assert_array_less(np.abs(s.temperature - expected), 1e-13 * scale)


def test_insulated_operator_annihilates_constants():
    """Truth: in an insulated body (flux q = 0 on every face, no source) a uniform temperature is
    steady, so A @ 1 = 0 and b = 0. The symmetric particle gradient reproduces linear fields, so
    this holds to round-off on the discrete operator too.

    A @ 1 is a sum of O(1/dx^2) entries cancelling to zero: round-off of a few EPS of the row sum
    of |A| (measured 4e-16 of max_i sum_j |A_ij| = 27). Tolerance 1e-13 of that, ~250 times the
    measured. b: every term is a multiple of q = 0 (no ambient, no source), so it is exactly 0.
    """
    s = cube("insulated")
    A, b = s.semi_discrete_operator()
    ones = np.ones(s.n_particles)
    row_abs = abs(A) @ ones
    # Round-off only (docstring): 1e-13 of the largest absolute row sum.
    assert np.max(np.abs(A @ ones)) <= 1e-13 * np.max(row_abs)
    assert np.all(b == 0.0)


@pytest.mark.parametrize("case", ["R", "N"])
def test_stable_dt_matches_dense_spectral_radius(case):
    """Truth: the forward Euler limit of a real-dominated spectrum is dt = 2 / rho(A), rho from the
    dense eigenvalues. `stable_dt` estimates rho by power iteration, so it is approximate.

    Tolerance 10 % (the brief's). Measured at dx = 0.25: stable_dt exceeds 2 / rho(A) by 0.6 %
    (case R) and 1.9 % (case N): power iteration approaches rho from below, so the estimate errs
    on the unsafe side, by little. The dominant eigenvalue is real and negative (measured
    -12.94 and -9.85), which is what makes 2 / rho the limit; that is checked too.
    """
    s = cube(case)
    A, _ = s.semi_discrete_operator()
    w = np.linalg.eigvals(A.toarray())
    dominant = w[np.argmax(np.abs(w))]
    rho = abs(dominant)
    # Dominant eigenvalue real and negative, to round-off (1e-8 of rho: eig of a non-normal matrix).
    assert dominant.real < 0 and abs(dominant.imag) <= 1e-8 * rho
    # Within the brief's 10 % (measured <= 1.9 %).
    assert s.stable_dt() == pytest.approx(2.0 / rho, rel=0.10)


def test_paper_scheme_has_a_growing_edge_mode_case_r():
    """DOCUMENTS THE PAPER SCHEME'S KNOWN INSTABILITY (issue: "do not hide the growth").

    Truth for the PDE: case R (convection alpha = 1 on every face of [-1, 1]^3) is dissipative,
    its rightmost eigenvalue is -3 mu_1^2 = -2.22 (mu_1 tan mu_1 = 1). The paper's discrete
    operator (type_ii = "known", h = 1.5 dx) is not: at dx = 0.2, dense eig of A (1,331 particles)
    measures a rightmost eigenvalue +0.341 (real; 250 of the 1,331 eigenvalues have Re > 0), and
    its mode is 99.9 % (|v|^2) on particles within 2 dx of an edge, a zone holding 56.8 % of the
    particles. Refining does not cure it: the growth rate roughly quadruples per halving of dx
    (+1.39 at dx = 0.1, +5.62 at the paper's dx = 0.05, examples/stability.py), i.e. it scales
    like 1/dx^2; over the paper's t_end = 0.2 the mode grows by e^{0.2 Re}: 1.07 at dx = 0.2,
    3.1 at dx = 0.05.

    This test asserts what is measured, with margins: Re(lambda_max) > 0.1 (round-off in the
    eigenvalues is ~1e-13 rho = 2e-12; measured 0.341), an eigenpair residual below 1e-8
    (measured 5e-14), the near-edge share of |v|^2 > 0.9 (measured 0.999; an evenly spread mode
    would give 0.568) and the largest |v| within 2 dx of an edge; and that `advance` itself,
    started on that mode, grows it by (1 + dt lam)^n. If the scheme is fixed this
    test must fail and be replaced by one asserting Re(lambda) <= 0: that is the point.
    """
    dx = 0.2
    s = sh.paper_solver("R", dx=dx, type_ii="known", scheme="paper")
    A, b = s.semi_discrete_operator()
    w, V = np.linalg.eig(A.toarray())
    i = int(np.argmax(w.real))
    lam, v = w[i], V[:, i]
    # The eigenpair is genuine: relative residual far below any physical scale (measured 5e-14).
    assert np.linalg.norm(A @ v - lam * v) <= 1e-8 * abs(lam) * np.linalg.norm(v)
    # Growing mode: measured +0.341, margin > 3x over the 0.1 threshold; exact PDE value is -2.22.
    assert lam.real > 0.1
    x = s.positions
    near_edge = (np.abs(x) >= 1.0 - 2.0 * dx - 1e-9).sum(axis=1) >= 2
    p = np.abs(v) ** 2
    p /= p.sum()
    # Concentrated at edges/corners: measured 0.999 against a zone share of 0.568.
    assert p[near_edge].sum() > 0.9
    assert near_edge[np.argmax(p)]
    # Type II (edge and corner) particles are 8.7 % of the cloud but carry a third of the mode
    # (measured 0.338): more than 3x over-represented; asserted > 2x.
    share_ii = np.mean(s.particle_class == TYPE_II)
    assert p[s.particle_class == TYPE_II].sum() > 2 * share_ii

    # The solver's own time stepping grows it: T(0) = v (real, unit norm), 1000 forward Euler
    # steps of dt = 1e-3 (well inside stable_dt = 0.106) to t = 1 give (1 + dt lam)^1000 v =
    # 1.4067 v, where the PDE would decay by at least e^{-2.22}. b = 0 here (Ta = 0) so the step
    # is T <- (I + dt A) T exactly. Measured relative deviation 9e-14 (round-off of 1000 steps);
    # tolerance 1e-9.
    assert np.all(b == 0.0)
    assert np.max(np.abs(v.imag)) == 0.0  # a real eigenvalue of a real matrix: real eigenvector
    v = v.real / np.linalg.norm(v.real)
    s.temperature = v
    dt = 1e-3
    s.advance(t_end=1.0, dt=dt)
    assert s.steps_taken == 1000
    growth = (1.0 + dt * lam.real) ** 1000
    assert growth > 1.3  # measured 1.4067
    assert np.linalg.norm(s.temperature - growth * v) <= 1e-9 * growth
