"""The experimental "damped" scheme: the paper's two passes plus the hyperviscosity
-beta h^2 (V rho c)^-1 S (V lambda)^-1 S T, S the symmetric pairwise kernel Laplacian.

Truths: S is symmetric and negative semi-definite with S 1 = 0 (so the added term is dissipative
in the heat-capacity inner product); the assembled operator has no eigenvalue with positive real
part on the small clouds where the paper's scheme has hundreds (measured here, not proven); the
paper's accuracy figures still hold at the paper's resolution.
"""

import numpy as np
import pytest
import scipy.sparse as sp

import sphheat_core as sh
from sphheat_core.paper import paper_solver

import cubes
from cubes import spectrum


def cube(scheme, bc, damping=0.005, jitter=False):
    return cubes.cube(bc, scheme, jitter=0.2 if jitter else 0.0, seed=1, damping=damping)


@pytest.mark.parametrize("bc, damping, jitter", [("R", 0.005, False), ("N", 0.005, False), ("mixed", 0.005, False),
                                                 ("R", 0.01, True), ("N", 0.01, True)])
def test_no_growing_modes_on_small_clouds(bc, damping, jitter):
    """Dense eigenvalues at dx = 0.2 (1331 particles): max Re <= 1e-9 rho(A) with damping (the
    jittered cloud needs beta = 0.01; at 0.005 it keeps 3 growing modes), while the paper's scheme
    has growing modes on the same cloud. For the insulated-like case N exactly one eigenvalue is
    zero (the constant mode)."""
    ev, rho = spectrum(cube("damped", bc, damping, jitter))
    assert ev.real.max() <= 1e-9 * rho, ev.real.max()
    if bc == "N":
        assert np.sum(np.abs(ev) <= 1e-9 * rho) == 1
    ev_paper, rho_paper = spectrum(cube("paper", bc, jitter=jitter))
    assert ev_paper.real.max() > 0.1  # the growth the damping removes (measured +0.34 to +0.76)


def test_damping_term_is_symmetric_negative_semidefinite():
    """The added operator, times V rho c, is symmetric and negative semi-definite and kills
    constants: checked by differencing the damped and paper operators on an insulated cube."""
    s_d, s_p = cube("damped", "N"), cube("paper", "N")
    a_d, _ = s_d.semi_discrete_operator()
    a_p, _ = s_p.semi_discrete_operator()
    m = (sp.diags(s_d.volumes) @ (a_d - a_p)).toarray()  # rho = c = 1
    # Entries are O(beta h^2 / h^4 * V); the assembly sums products in different orders.
    assert np.abs(m - m.T).max() <= 1e-12 * np.abs(m).max()
    assert np.linalg.eigvalsh(0.5 * (m + m.T)).max() <= 1e-12 * np.abs(m).max()
    assert np.abs(m @ np.ones(len(m))).max() <= 1e-12 * np.abs(m).max()


@pytest.mark.parametrize("case", ["R", "N"])
def test_damped_scheme_meets_the_papers_figures(case):
    """At the paper's resolution the damped scheme meets the same figures as the paper's scheme
    (case R: Re1 < 1 %, Re2 <= 8.4 %; case N from t = 0.01: Re1 <= 0.6 %, Re2 <= 6 %)."""
    s = paper_solver(case, dx=0.05, scheme="damped")
    exact = sh.exact.case_r if case == "R" else sh.exact.case_n
    for t in (0.001, 0.01, 0.05, 0.1, 0.2):
        s.advance(t_end=t, dt=1e-3)
        re1, re2, _ = sh.error_measures(s.temperature, exact(s.positions, t))
        print(f"damped case {case} t={t}: Re1 {100 * re1:.4f} % Re2 {100 * re2:.4f} %")
        if case == "R":
            assert re1 < 0.01 and re2 <= 0.084, t
        elif t >= 0.01:
            assert re1 <= 0.006 and re2 <= 0.06, t


def test_scheme_names():
    """Unknown scheme names and negative damping are errors naming them."""
    with pytest.raises(ValueError, match="unknown scheme 'stable'"):
        sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, scheme="stable")
    with pytest.raises(ValueError, match="damping = -1 must be finite and >= 0"):
        sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, scheme="damped", damping=-1.0)
    assert sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25).scheme == "positive"
