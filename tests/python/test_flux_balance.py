"""Where an imposed flux goes in the positive scheme (examples/flux_balance.py, docs/verification/
heat-balance.md, "The scheme's own balance").

Truths used. The rate is ``(rho c)_i dT_i/dt = sum_j w_ij (T_j - T_i) + sum_m beta_m kappa_m``;
the heat it conserves is ``sum_i y_i (rho c)_i T_i`` with ``y^T L = 0`` (``L`` the conduction
matrix of the weights), and the flux that enters is ``sum_m a_m q_m``, ``a_m = y_i beta_m / k``.
Exactness for ``u = x`` and ``u = x^2 / 2`` then gives, on a box ``[0, L]^3``, the discrete area
of each face as ``sum(y) / L``: with ``y`` scaled to the box's volume, the true area, for any
quadratic-exact stencil. On the lattice the compact (7-point) stencil is symmetric under the
trapezoidal volumes (``V_i w_ij = V_j w_ji = dx``), so ``y`` is them; a face particle's ghost
weight is ``beta = 2 k / dx``, so ``sum V_i b_i`` with the box's uniform volumes ``dx^3`` is
``2 dx^2 q`` per face particle: ``2 (1 + dx)^2`` W for 1 W through a unit face.
"""

import numpy as np
import pytest

import sphheat_core as sh
from flux_balance import box_face_figures, conserved_volumes, membership_areas  # examples/


@pytest.mark.parametrize("dx", [0.2, 0.1])
def test_compact_lattice_conserves_the_trapezoidal_heat(dx):
    """y equals the trapezoidal volumes: measured 1.85e-13 / 1.89e-13 dx^3 (round-off of the
    sparse solve); bound 3e-13 dx^3 (1.5x). The input y.b is 1 W to 2.2e-13 (bound 3.3e-13).
    The solver's uniform-volume figure sum V b is 2 (1 + dx)^2 W exactly (derived above)."""
    r = box_face_figures(dx, "compact")
    assert r["y_vs_trap"] < 3e-13
    assert abs(r["y_dot_b"] - 1.0) < 3.3e-13
    assert r["v_dot_b"] == pytest.approx(2 * (1 + dx) ** 2, rel=1e-13, abs=0)


def test_fixed_support_box_face_still_gets_its_area():
    """The fixed 2h support is not symmetric under any volumes (y differs from the trapezoidal
    ones by 0.5 dx^3, measured), yet the box theorem holds: x- carries 1 m^2 to 5e-15, and the mean
    temperature rises at 1 K/s (measured 4e-15; bound 1e-13, the solve's round-off on 216
    particles). Its uniform-volume figure is 1.9917 W (measured, no closed form)."""
    r = box_face_figures(0.2, "fixed")
    assert abs(r["area_x-"] - 1.0) < 1e-13 and abs(r["drift"] - 1.0) < 1e-13
    assert 0.3 < r["y_vs_trap"] < 0.75  # measured 0.500
    assert r["v_dot_b"] == pytest.approx(1.9917, abs=1e-4)


def test_conserved_volumes_are_what_stepping_conserves():
    """Stepping checks y independently: on the jittered-free sphere (a curved body, dx = 0.2)
    under a unit flux, forward Euler changes sum y rho c T by exactly dt sum y rho c b per step
    (relative 1e-12, measured 2e-15), while the particle volumes' sum drifts away from it."""
    s = sh.Solver.sphere(center=(0, 0, 0), radius=1.0, dx=0.2)
    s.set_flux("all", 1.0)
    s.temperature = 1.0 + s.positions[:, 0] ** 2
    _, b = s.semi_discrete_operator()
    y = conserved_volumes(s)
    t0 = s.temperature.copy()
    dt = 0.5 * s.gershgorin_dt()
    s.advance(20 * dt, dt)
    gained = y @ (s.temperature - t0)
    assert gained == pytest.approx(20 * dt * (y @ b), rel=1e-12)
    v_gained = s.volumes @ (s.temperature - t0)
    assert abs(v_gained - 20 * dt * (y @ b)) > 1e-6 * abs(gained)
