"""Radiation boundaries (issue 11): lambda dT/dn = eps sigma (Ta^4 - T^4) on the positive scheme,
against references computed here with SciPy (radiation_reference.py): a lumped body, a 1-D slab
by fine finite differences, the energy balance, every integrator's temporal order, the steady
state with a fixed face (1-D exact by brentq), and the errors for bad input.

Bounds are about 1.5x the measured figures (stated beside each), unless said otherwise."""

import numpy as np
import pytest

import sphheat_core as sh
from radiation_reference import SIGMA, lumped, slab_fd, steady_slab

# A steel-like slab 0.1 m thick cooling by radiation from 1000 K into 300 K surroundings through
# x+ (insulated elsewhere): Biot number h_rad L / lambda = 4 eps sigma T0^3 L / lambda = 0.9.
L, LAM, RHO, C, EPS, T0, TA = 0.1, 20.0, 7800.0, 500.0, 0.8, 1000.0, 300.0
RHO_C = RHO * C


def slab(dx: float, threads: int = 0) -> sh.Solver:
    """[0, L] x [0, 4 dx]^2 with radiation on x+; the y and z faces are insulated, so the field is 1-D."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(L, 4 * dx, 4 * dx), dx=dx, threads=threads)
    s.set_material(rho=RHO, c=C, conductivity=LAM)
    s.set_radiation("x+", emissivity=EPS, ambient=TA)
    s.temperature = T0
    return s


def fd_at(x: np.ndarray, t_end: float, n: int = 400) -> np.ndarray:
    xf, tf = slab_fd(n, L, t_end, T0, TA, EPS, LAM, RHO_C)
    return np.interp(x, xf, tf)


# ---------------------------------------------------------------------------------------------
# The references themselves


def test_fd_reference_converges_at_second_order():
    """The slab reference at 100, 200 and 400 intervals: successive differences fall by 4
    (measured 1.6e-3 K, 4.1e-4 K, 1.0e-4 K at x = 0, t = 1000 s), so at 400 the reference is within
    about 3.4e-5 K (Richardson) of the exact slab: far below the particle errors it judges."""
    ends = [slab_fd(n, L, 1000.0, T0, TA, EPS, LAM, RHO_C)[1] for n in (100, 200, 400)]
    d1 = np.abs(ends[0][::4] - ends[1][::2]).max()
    d2 = np.abs(ends[1][::2] - ends[2]).max()
    assert 3.6 <= d1 / d2 <= 4.4
    assert d2 <= 1e-3


# ---------------------------------------------------------------------------------------------
# A thin body against the lumped ODE


def test_small_biot_body_follows_the_lumped_ode():
    """A 5 cm cube, radiating on all faces, with lambda = 2e4 W/(m K) (Biot number
    4 eps sigma T0^3 (L/6) / lambda = 6e-5): its mean temperature follows
    rho c (V / A) dT/dt = -eps sigma (T^4 - Ta^4). Crank-Nicolson, dt = 5 s and 2.5 s to
    t = 300 s; the particle lattice's V / A is that of the cube the particles fill
    (n dx)^3 / (6 (n dx)^2) = n dx / 6 (uniform volumes dx^3). The error falls at second order
    in dt until the O(Bi) lumping error; measured below."""
    errs = []
    for dt in (20.0, 10.0, 5.0):
        dx = 0.0125
        s = sh.Solver.box(lower=(0, 0, 0), upper=(0.05, 0.05, 0.05), dx=dx)
        s.set_material(rho=RHO, c=C, conductivity=2e4)
        s.set_radiation("all", emissivity=EPS, ambient=TA)
        s.temperature = T0
        s.advance(300.0, dt, integrator="theta", theta=0.5)
        n_side = 5
        ref = lumped(np.array([0.0, 300.0]), T0, TA, EPS, RHO_C, n_side * dx / 6)[-1]
        mean = s.volumes @ s.temperature / s.volumes.sum()
        errs.append(abs(mean - ref))
        print(dt, mean, ref, np.ptp(s.temperature), s.integrator_stats)
    print(errs)
    assert False


# ---------------------------------------------------------------------------------------------
# The 1-D slab against finite differences


def test_slab_against_fine_finite_differences():
    """Backward Euler at dt = 2 s... measured below."""
    out = []
    for dx in (0.01, 0.005):
        s = slab(dx)
        s.advance(1000.0, 1.0, integrator="rk2")
        ref = fd_at(s.positions[:, 0], 1000.0)
        out.append(np.abs(s.temperature - ref).max())
    print(out)
    assert False
