"""NAFEMS T4 (two-dimensional steady conduction with convection) with solve_steady's defaults.

The benchmark: the rectangle 0 <= x <= 0.6 m, 0 <= y <= 1 m, k = 52 W/(m K); T = 100 °C on
y = 0; convection alpha = 750 W/(m^2 K) to 0 °C on x = 0.6 and y = 1; insulated on x = 0. The
NAFEMS target is T = 18.25 °C at (0.6, 0.2) (NAFEMS, "The Standard NAFEMS Benchmarks", TNSB
rev. 3, 1990, test T4). Here the rectangle is a slab 4 dx thick, insulated in z, so the 3-D
solution is the 2-D one; °C are fine (no radiation).

Before the backward-error tolerance and the 'auto' chain, every linear solver failed this at
dx = 0.025 and 0.0125 (BiCGSTAB stagnated at relative residual 8.6e-10, ILUT 6.6e-10, sparse LU
3.2e-10, all above the old tol 1e-10) although the answer was right.
"""

import numpy as np
import pytest

import sphheat_core as sh

TARGET = 18.25


def t4(dx: float):
    s = sh.Solver.box(lower=(0, 0, 0), upper=(0.6, 1.0, 4 * dx), dx=dx)
    s.set_material(rho=1.0, c=1.0, conductivity=52.0)  # rho c play no part in the steady state
    s.set_temperature("y-", 100.0)
    s.set_convection(["x+", "y+"], alpha=750.0, ambient=0.0)
    s.set_flux(["x-", "z-", "z+"], q=0.0)
    r = s.solve_steady()
    i = int(np.argmin(np.linalg.norm(s.positions - [0.6, 0.2, 2 * dx], axis=1)))
    assert np.allclose(s.positions[i], [0.6, 0.2, 2 * dx]), "the lattice has a particle at the target point"
    return s.temperature[i], r


# Measured (defaults: linear_solver 'auto', tol 1e-12 backward error): T = 18.3493 (+0.544 %),
# 18.2755 (+0.140 %), 18.2592 (+0.050 %), each solved by the first stage (Jacobi BiCGSTAB) in
# 68, 153 and 313 iterations to backward errors 4.4e-14, 3.3e-14 and 2.2e-14.
# The bounds (1 %, 0.5 %, 0.5 %) are the test; the measured errors sit well inside, so
# the errors are also held to 1.5x what was measured.
@pytest.mark.parametrize("dx, bound, measured", [(0.05, 0.01, 0.00544), (0.025, 0.005, 0.00140), (0.0125, 0.005, 0.00050)])
def test_nafems_t4_with_the_defaults(dx, bound, measured):
    T, r = t4(dx)
    err = abs(T - TARGET) / TARGET
    assert err <= bound, f"T = {T:.4f} at dx = {dx}"
    assert err <= 1.5 * measured, f"T = {T:.4f} at dx = {dx}"
    assert r["residual"] <= 1e-12
    assert r["linear_solver"] == "bicgstab"  # the cheap stage suffices once the measure is scale-aware

