"""Where an imposed flux goes in the positive scheme (examples/flux_balance.py, docs/verification/
heat-balance.md, "Where an imposed flux goes").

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

import re
import tempfile
from pathlib import Path

import numpy as np
import pytest

import sphheat_core as sh
from flux_balance import box_face_figures, conserved_volumes, heat_sink_figures  # examples/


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
    ones by 0.5 dx^3, measured), yet the box theorem holds: x- carries 1 m^2 (measured error
    5.3e-15) and the mean temperature rises at 1 K/s (measured error 3.8e-15). Both are round-off
    of the sparse solve on 216 particles: bound 2e-14, about 4x the measured (round-off moves
    with the build's instruction choice, so a few times rather than 1.5x). Its uniform-volume
    figure is 1.9917 W (measured 1.99172, no closed form)."""
    r = box_face_figures(0.2, "fixed")
    assert abs(r["area_x-"] - 1.0) < 2e-14 and abs(r["drift"] - 1.0) < 2e-14
    assert 0.3 < r["y_vs_trap"] < 0.75  # measured 0.500
    assert r["v_dot_b"] == pytest.approx(1.9917, abs=1e-4)


def test_conserved_volumes_are_what_stepping_conserves():
    """Stepping checks y independently: on the sphere (a curved body, dx = 0.2)
    under a unit flux, forward Euler changes sum y rho c T by exactly dt sum y rho c b per step
    (measured relative 9.1e-16 over 20 steps: round-off, bound 5e-15, about 5x), while the particle
    volumes' sum drifts away from it (measured 3.43e-3 of the gain: the scheme's consistency error,
    a deterministic figure, asserted to 1 %)."""
    s = sh.Solver.sphere(center=(0, 0, 0), radius=1.0, dx=0.2)
    s.set_flux("all", 1.0)
    s.temperature = 1.0 + s.positions[:, 0] ** 2
    _, b = s.semi_discrete_operator()
    y = conserved_volumes(s)
    t0 = s.temperature.copy()
    dt = 0.5 * s.gershgorin_dt()
    s.advance(20 * dt, dt)
    gained = y @ (s.temperature - t0)
    assert abs(gained - 20 * dt * (y @ b)) < 5e-15 * abs(gained)
    v_gained = s.volumes @ (s.temperature - t0)
    assert abs(v_gained - 20 * dt * (y @ b)) / abs(gained) == pytest.approx(3.43e-3, rel=1e-2)


def test_heat_sink_base_flux_is_not_conserved_exactly():
    """The heat sink (examples/heat_sink, dx = 1 mm), 24 W through the base, all else insulated:
    a flux on the base alone is not the normal derivative of a quadratic, so the discrete
    measure errs. Measured: the scheme's mean temperature rises at 1.10861 (compact) and 0.94651
    (fixed) times the true 24 W / (rho c V); the conserved volumes y are 1.1086 V in the plate
    and 0.8914 V in the fins under compact (the asymmetric concave-edge rows at the fin roots,
    docs/verification/heat-balance.md). These are the scheme's figures, not error bounds: the
    window of 1e-3 around them flags any change to the concave-edge stencils (a fix included),
    after which the figures are to be re-measured. Stepping checks y independently: backward
    Euler to t = 40 s (20 slowest decay times) leaves every particle rising at y's rate
    (measured min = max = 1.10861 to 5 digits; bound 1e-4), and so does the steady solver's
    message, from its own (C++) null vector."""
    compact = heat_sink_figures(1.0, "compact")
    fixed = heat_sink_figures(1.0, "fixed")
    assert compact["n"] == 16926
    assert abs(compact["rate_ratio"] - 1.10861) < 1e-3
    assert abs(fixed["rate_ratio"] - 0.94651) < 1e-3
    assert abs(compact["y_over_v_plate"] - 1.1086) < 1e-3 and abs(compact["y_over_v_fins"] - 0.8914) < 1e-3
    assert compact["v_rate_ratio"] == pytest.approx(1.0, abs=1e-9)  # the cloud's V beta / k is the base area

    from heat_sink import make_heat_sink

    stl = make_heat_sink.write(Path(tempfile.mkdtemp()) / "heat_sink.stl")
    s = sh.Solver.from_surface(str(stl), 1e-3, scale=1e-3, feature_angle=30)
    s.set_material(2700.0, 900.0, 200.0)
    s.set_flux(["base"], 2.0e4)
    s.temperature = 20.0
    # The steady solver's existence test uses the same balance, solved in C++ (its message prints
    # 6 digits): it must name the rate that the SciPy null vector gives.
    with pytest.raises(ValueError, match="no steady state exists") as e:
        s.solve_steady()
    said = float(re.search(r"rises by ([0-9.e+-]+) K/s", str(e.value)).group(1))
    assert said == pytest.approx(compact["rate_ratio"] * 24.0 / (2700.0 * 900.0 * 1.2e-5), rel=2e-6)
    s.advance(40.0, 0.5, integrator="theta", tol=1e-12)
    a, b = s.semi_discrete_operator()
    rate = (a @ s.temperature + b) / (24.0 / (2700.0 * 900.0 * 1.2e-5))
    assert np.abs(rate - compact["rate_ratio"]).max() < 1e-4


def test_flux_balance_example_runs():
    """The example's command prints its table; one row checked (compact, dx = 0.25: 2 (1.25)^2 W)."""
    import flux_balance

    rows = flux_balance.main(["--dx", "0.25", "--support", "compact"])
    assert rows[0]["v_dot_b"] == pytest.approx(3.125, rel=1e-13) and abs(rows[0]["drift"] - 1) < 1e-12
