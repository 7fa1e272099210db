"""References for the radiation tests (tests/python/test_radiation.py), computed independently of
the particle solver with NumPy/SciPy:

- `lumped`: the lumped body ``rho c V dT/dt = -eps sigma A (T^4 - Ta^4)`` (Biot number small),
  solved by solve_ivp to rtol 1e-12;
- `slab_fd`: the 1-D slab ``rho c T_t = lambda T_xx`` on ``0 <= x <= L``, insulated at 0 and
  ``lambda T_x = eps sigma (Ta^4 - T^4)`` at L, by second-order finite differences on nodes
  (ghost-node boundary rows) integrated by a stiff solver (BDF, rtol 1e-10);
- `steady_slab`: the 1-D steady slab with T = T1 at 0, a source Q, and convection plus radiation
  at L: ``T = T1 + g x - Q x^2 / (2 lambda)`` with g the root (brentq) of the face balance.
"""

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.sparse import diags

SIGMA = 5.670374419e-8  # W/(m^2 K^4), CODATA 2018


def lumped(t_eval, t0, ta, eps, rho_c, volume_over_area):
    """Temperature of a lumped body radiating to `ta`, at the times `t_eval` (increasing, from 0)."""
    k = eps * SIGMA / (rho_c * volume_over_area)
    sol = solve_ivp(lambda t, y: -k * (y**4 - ta**4), (0.0, float(t_eval[-1])), [t0], method="DOP853",
                    t_eval=t_eval, rtol=1e-12, atol=1e-12 * t0)
    assert sol.success
    return sol.y[0]


def slab_fd(n, length, t_end, t0, ta, eps, lam, rho_c, t_eval=None):
    """Node temperatures (x, T) of the radiating slab at t_end (or at each of t_eval: rows), on n + 1
    nodes. The boundary rows use a ghost node mirrored through the face, second order."""
    x = np.linspace(0.0, length, n + 1)
    h = length / n
    a = lam / (rho_c * h * h)
    main = np.full(n + 1, -2.0 * a)
    upper = np.full(n, a)
    lower = np.full(n, a)
    upper[0] = 2.0 * a  # insulated x = 0: T_-1 = T_1
    lower[-1] = 2.0 * a  # x = L: T_{n+1} = T_{n-1} + 2 h q / lam
    lap = diags([lower, main, upper], [-1, 0, 1], format="csr")
    face = 2.0 / (rho_c * h)

    def rate(_t, y):
        r = lap @ y
        r[-1] += face * eps * SIGMA * (ta**4 - y[-1] ** 4)
        return r

    def jac(_t, y):
        j = lap.tolil()
        j[n, n] += -face * 4.0 * eps * SIGMA * y[-1] ** 3
        return j.tocsr()

    times = [t_end] if t_eval is None else list(t_eval)
    sol = solve_ivp(rate, (0.0, times[-1]), np.full(n + 1, float(t0)), method="BDF", jac=jac, t_eval=times,
                    rtol=1e-10, atol=1e-8)
    assert sol.success
    return x, (sol.y[:, -1] if t_eval is None else sol.y.T)


def steady_slab(length, lam, t1, q, alpha, t_conv, eps, t_rad):
    """The gradient g at x = 0 and the exact steady field T(x) of the slab described above."""

    def balance(g):
        tl = t1 + g * length - q * length**2 / (2 * lam)
        return lam * (g - q * length / lam) - alpha * (t_conv - tl) - eps * SIGMA * (t_rad**4 - tl**4)

    # The balance rises monotonically in g while T_L >= 0 (T_L rises with g, and with it both
    # losses): bracketed between T_L = 0 and T_L = 1e5 K.
    g_zero = (q * length**2 / (2 * lam) - t1) / length
    g = brentq(balance, g_zero, g_zero + 1e5 / length, xtol=1e-13, rtol=1e-15, maxiter=500)
    return g, (lambda x: t1 + g * x - q * x**2 / (2 * lam))
