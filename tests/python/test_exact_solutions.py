"""Checks of the exact solutions of the paper's benchmark (METHOD.md, "The paper's benchmark").

The solutions live in C++ (`sphheat_core.exact`); every test here checks them against a truth
that does not come from that code: the equation mu tan mu = Bi, the heat equation itself, the
boundary conditions, the initial condition, symmetry, the semi-infinite-solid solutions of early
time, the one-term limit of late time, independent numpy sums of the series, and heat balances.

Conventions (METHOD.md): rho = c = lambda = 1, slab |x| <= 1, outward normal n.
- theta: 3rd kind, lambda dT/dn = alpha (Ta - T), Ta = 0, Bi = alpha * 1 / lambda, so
  at x = +1: theta_x = -Bi theta, at x = -1: -theta_x = -Bi theta, i.e. theta_x = +Bi theta.
- u: 2nd kind, lambda dT/dn = qbar = 1 (positive heats), so u_x(+1) = 1 and u_x(-1) = -1.

Throughout, EPS is the double-precision unit roundoff scale (2.2e-16).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import erfc, erfcx

import sphheat_core as sh

ex = sh.exact
EPS = np.finfo(float).eps
BIOTS = (0.1, 1.0, 10.0)
TIMES = (0.01, 0.1, 0.5)


def theta(x, t, biot=1.0):
    return np.asarray(ex.convection_slab(x, t, biot), dtype=float)


def u(x, t):
    return np.asarray(ex.flux_slab(x, t), dtype=float)


def g_root(mu, biot):
    """mu sin mu - biot cos mu: zero exactly where mu tan mu = biot, and free of the pole of tan."""
    return mu * np.sin(mu) - biot * np.cos(mu)


def reference_roots(biot, count):
    """Independent roots by scipy's brentq on the bracket (n pi, n pi + pi/2) of each root."""
    out = []
    for n in range(count):
        lo, hi = n * math.pi, n * math.pi + 0.5 * math.pi
        out.append(brentq(g_root, lo, hi, args=(biot,), xtol=1e-300, rtol=4 * EPS, maxiter=500))
    return np.array(out)


# --------------------------------------------------------------------------------------------
# 1. Roots of mu tan mu = biot
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("biot", BIOTS)
def test_convection_roots_solve_mu_tan_mu_equals_biot(biot):
    """Truth: each returned mu_n solves mu tan mu = biot, lies in (n pi, n pi + pi/2), and the
    roots increase; they also agree with an independent brentq solve."""
    count = 50
    mu = np.array(ex.convection_roots(biot, count))
    assert mu.shape == (count,)
    n = np.arange(count)
    # The bracket: on (n pi, n pi + pi/2) mu tan mu runs from 0 to +inf, so exactly one root.
    assert np.all(mu > n * np.pi)
    assert np.all(mu < n * np.pi + 0.5 * np.pi)
    assert np.all(np.diff(mu) > 0.0)

    # The first few roots, plainly, to 1e-12 relative. The residual of a root rounded to the last
    # bit is ulp(mu) * d(mu tan mu)/dmu = ulp(mu) * (tan mu + mu sec^2 mu): at most ~3e-14 for
    # n < 6 and these biots (e.g. biot = 10, mu_1 = 1.43: 2.2e-16 * 78 = 1.7e-14, i.e. 1.7e-15
    # of biot; biot = 0.1, mu_5 = 15.7: 1.8e-15 * 15.7 = 2.8e-14, i.e. 2.8e-13 of biot), so
    # 1e-12 relative leaves a margin of >= 3.
    first = mu[:6]
    np.testing.assert_allclose(first * np.tan(first), biot, rtol=1e-12, atol=0.0)

    # All 50 roots: the same residual, with the tolerance from the conditioning above (the last
    # bit of mu times the slope of mu tan mu, times 4 for rounding inside tan and the product);
    # for large n, mu ~ 157 and the slope ~ mu, so the bound grows like mu^2 EPS, far from the
    # O(1) residual of a wrong root.
    slope = np.tan(mu) + mu / np.cos(mu) ** 2
    bound = 4.0 * np.spacing(mu) * np.abs(slope) + 1e-12 * biot
    assert np.all(np.abs(mu * np.tan(mu) - biot) <= bound)

    # The independent brentq roots (rtol = 4 EPS): agreement to a few ulp of mu.
    np.testing.assert_allclose(mu, reference_roots(biot, count), rtol=8 * EPS, atol=0.0)


# --------------------------------------------------------------------------------------------
# 2. The heat equation, by finite differences with a Richardson check
# --------------------------------------------------------------------------------------------

def heat_residual(f, x, t, hx, dt):
    """Central differences of f_t - f_xx at (x, t): truncation dt^2/6 f_ttt - hx^2/12 f_xxxx."""
    f_t = (f(x, t + dt) - f(x, t - dt)) / (2.0 * dt)
    f_xx = (f(x + hx, t) - 2.0 * f(x, t) + f(x - hx, t)) / hx**2
    return f_t - f_xx, f_t


SOLUTIONS = [pytest.param(lambda x, t, b=b: theta(x, t, b), id=f"theta-biot{b:g}") for b in BIOTS]
SOLUTIONS.append(pytest.param(u, id="u-flux"))


@pytest.mark.parametrize("t", TIMES)
@pytest.mark.parametrize("f", SOLUTIONS)
def test_heat_equation_residual(f, t):
    """Truth: theta_t = theta_xx and u_t = u_xx at interior points (rho = c = lambda = 1, Q = 0).

    For an exact solution the central-difference residual is pure truncation error,
    dt^2/6 f_ttt - hx^2/12 f_xxxx + O(h^4). Per mode exp(-mu^2 t) cos(mu x) this is
    -(dt^2 mu^6/6 + hx^2 mu^4/12) times the mode, both of one sign, so there is no cancellation
    and the residual must fall by 4 when both steps halve. A field that does not solve the heat
    equation leaves an O(1) residual that does not fall at all.
    """
    x = np.linspace(-0.9, 0.9, 7)
    # Steps on the solution's own scales: the diffusion length sqrt(t) and the time t itself.
    c = 0.025
    hx, dt = c * math.sqrt(t), c * t
    r_coarse, f_t = heat_residual(f, x, t, 2 * hx, 2 * dt)
    r_fine, _ = heat_residual(f, x, t, hx, dt)
    coarse, fine = np.max(np.abs(r_coarse)), np.max(np.abs(r_fine))
    scale = np.max(np.abs(f_t))

    # Size: the effective wavenumber of the modes that matter is mu^2 <~ 1/t, so the relative
    # truncation is <~ c^2/12 + c^2/6 = 1.6e-4 (c = 0.025); roundoff, EPS / hx^2 <~ 4e-11 at
    # t = 0.01, is negligible. Bound 1e-3 of |f_t|: a margin of ~6 over the estimate.
    assert fine <= 1e-3 * scale
    # Richardson: ratio 4 up to the O(h^4) term, whose relative size is ~ (mu h)^2 ~ c^2 ~ 1e-3
    # (observed |ratio - 4| <= 0.008 at these steps); 0.05 is a margin of >= 5.
    assert coarse / fine == pytest.approx(4.0, abs=0.05)


# --------------------------------------------------------------------------------------------
# 3. Boundary conditions, by one-sided differences from inside the body
# --------------------------------------------------------------------------------------------

# Fourth-order one-sided first derivative: f'(x0) = sum_k w_k f(x0 + k h) / h + h^4/5 f^(5) + ...
ONE_SIDED = np.array([-25.0, 48.0, -36.0, 16.0, -3.0]) / 12.0


def inward_derivative(f, x0, h):
    """df/dx at the face x0 = +-1 from points inside the body only (step h toward the centre)."""
    step = -h if x0 > 0 else h
    points = x0 + step * np.arange(5)
    return float(np.dot(ONE_SIDED, f(points))) / step


# Step c sqrt(t): the boundary layer is sqrt(t) thick, so the truncation h^4/5 f^(5) relative to
# f' is ~ (h / sqrt t)^4 / 5 = c^4 / 5 = 3.2e-8 for c = 0.02 (observed: 3.4e-8 at worst). Roundoff,
# ~10 EPS |f| / h relative to f', is <~ 1e-11 (h >= 2e-3, |f'| >= 0.09 here).
# Tolerance 1e-6 relative: a margin of 30 over the estimate.
BC_STEP = 0.02
BC_RTOL = 1e-6


@pytest.mark.parametrize("t", TIMES)
@pytest.mark.parametrize("biot", BIOTS)
def test_convection_boundary_condition(biot, t):
    """Truth: lambda dT/dn = alpha (Ta - T) with Ta = 0, n outward: theta_x + Bi theta = 0 at
    x = +1 and theta_x - Bi theta = 0 at x = -1."""
    h = BC_STEP * math.sqrt(t)
    f = lambda x: theta(x, t, biot)  # noqa: E731
    flux_scale = biot * float(theta(1.0, t, biot))  # = |theta_x| on a face
    right = inward_derivative(f, 1.0, h) + biot * float(theta(1.0, t, biot))
    left = inward_derivative(f, -1.0, h) - biot * float(theta(-1.0, t, biot))
    assert abs(right) <= BC_RTOL * flux_scale
    assert abs(left) <= BC_RTOL * flux_scale


@pytest.mark.parametrize("t", TIMES)
def test_flux_boundary_condition(t):
    """Truth: lambda dT/dn = qbar = 1 into the body, n outward: u_x(+1) = 1, u_x(-1) = -1."""
    h = BC_STEP * math.sqrt(t)
    f = lambda x: u(x, t)  # noqa: E731
    # Same tolerance as above (here the odd x-derivatives of order >= 3 vanish on the faces, so
    # the truncation is even smaller, O(h^5): observed 5e-10).
    assert inward_derivative(f, 1.0, h) == pytest.approx(1.0, rel=0.0, abs=BC_RTOL)
    assert inward_derivative(f, -1.0, h) == pytest.approx(-1.0, rel=0.0, abs=BC_RTOL)


# --------------------------------------------------------------------------------------------
# 4. Symmetry and the 3-D products
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("t", (1e-3,) + TIMES)
def test_slabs_are_even_in_x(t):
    """Truth: both problems are symmetric about x = 0 (same condition on both faces), so theta
    and u are even in x."""
    x = np.linspace(0.0, 1.0, 41)
    # Each term is cos(mu x) and cos(-a) = cos(a); the only allowed difference is roundoff in
    # the sums, a few EPS times the O(1) terms: 1e-15 absolute.
    for biot in BIOTS:
        np.testing.assert_allclose(theta(-x, t, biot), theta(x, t, biot), rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(u(-x, t), u(x, t), rtol=0.0, atol=1e-15)


@pytest.mark.parametrize("t", (0.0,) + TIMES)
def test_case_r_and_case_n_are_the_slab_products(t):
    """Truth: separation of variables in the cube (METHOD.md): case R = theta(x) theta(y)
    theta(z) (the product of 1-D solutions solves the 3-D equation and each face condition), and
    case N = 1 + u(x) + u(y) + u(z) (the sum of 1-D solutions, T0 = 1)."""
    rng = np.random.default_rng(20140)
    p = rng.uniform(-1.0, 1.0, size=(200, 3))
    # Corners and face centres too, where the boundary conditions act.
    p = np.vstack([p, [[1.0, 1.0, 1.0], [-1.0, 1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]])
    x, y, z = p.T
    for biot in BIOTS:
        r = np.asarray(ex.case_r(p, t, biot))
        assert r.shape == (len(p),)
        # Same 1-D factors; only the rounding of a product of three numbers (<= 2 ulp) may
        # differ: 1e-14 relative is generous.
        np.testing.assert_allclose(r, theta(x, t, biot) * theta(y, t, biot) * theta(z, t, biot),
                                   rtol=1e-14, atol=0.0)
    r_default = np.asarray(ex.case_r(p, t))
    np.testing.assert_allclose(r_default, theta(x, t) * theta(y, t) * theta(z, t), rtol=1e-14, atol=0.0)
    n = np.asarray(ex.case_n(p, t))
    assert n.shape == (len(p),)
    # A sum of four O(1) numbers: rounding of a few EPS of the largest, 1e-14 is generous.
    np.testing.assert_allclose(n, 1.0 + u(x, t) + u(y, t) + u(z, t), rtol=1e-14, atol=1e-14)


# --------------------------------------------------------------------------------------------
# 5. Initial condition and early time
# --------------------------------------------------------------------------------------------

def test_initial_values_at_t_zero():
    """Truth: T(x, 0) = 1 in the cube: theta = 1, u = 0, case R = case N = 1, exactly."""
    x = np.linspace(-1.0, 1.0, 21)
    for biot in BIOTS:
        assert np.all(theta(x, 0.0, biot) == 1.0)
    assert np.all(u(x, 0.0) == 0.0)
    p = np.random.default_rng(1).uniform(-1.0, 1.0, size=(50, 3))
    assert np.all(np.asarray(ex.case_r(p, 0.0)) == 1.0)
    assert np.all(np.asarray(ex.case_r(p, 0.0, 10.0)) == 1.0)
    assert np.all(np.asarray(ex.case_n(p, 0.0)) == 1.0)


def test_deep_interior_has_not_felt_the_boundary():
    """Truth: at t = 1e-4 the boundaries' influence on |x| <= 0.5 is ~ erfc(0.5 / (2 sqrt t)) =
    erfc(25) ~ 1e-273: theta = 1 and u = 0 there, to roundoff."""
    t = 1e-4
    x = np.linspace(-0.5, 0.5, 101)
    # The series has ~200 terms of size <= 1.3 (|C_n|) that must cancel to give 1 (resp. -1/6 +
    # t for u): roundoff ~ 200 * EPS * 1.3 ~ 6e-14; observed 1.3e-15. Tolerance 1e-12.
    for biot in BIOTS:
        np.testing.assert_allclose(theta(x, t, biot), 1.0, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(u(x, t), 0.0, rtol=0.0, atol=1e-12)
    # And at the centre, as the brief states it.
    assert float(theta(0.0, t)) == pytest.approx(1.0, abs=1e-12)
    assert float(u(0.0, t)) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("t", (1e-4, 1e-3, 1e-2))
def test_early_time_near_face_matches_semi_infinite_solid(t):
    """Truth: at early time, near a face, the slab is a semi-infinite solid (Carslaw & Jaeger,
    Conduction of Heat in Solids: constant surface flux; surface heat transfer into a medium at 0). At depth s = 1 - x from the face:
      convection: theta = 1 - [erfc(z) - exp(Bi s + Bi^2 t) erfc(z + Bi sqrt t)],
      flux q = 1:  u = 2 sqrt(t) ierfc(z),  ierfc(z) = exp(-z^2)/sqrt(pi) - z erfc(z),
    with z = s / (2 sqrt t). The far face is >= 1.8 away: its effect is ~ erfc(1.8/(2 sqrt t))
    <= erfc(9) ~ 4e-37 here. This checks the series coefficients, not just the PDE and BCs."""
    s = np.linspace(0.0, 0.2, 41)
    z = s / (2.0 * math.sqrt(t))
    # Roundoff of the series (~200 terms at t = 1e-4; see the test above) and of the closed
    # forms: observed <= 1.7e-15. Tolerance 1e-12.
    for biot in BIOTS:
        # exp(Bi s + Bi^2 t) erfc(w) = exp(-z^2) erfcx(w) with w = z + Bi sqrt t (w^2 - z^2 = Bi s
        # + Bi^2 t), which does not overflow.
        w = z + biot * math.sqrt(t)
        semi = 1.0 - (erfc(z) - np.exp(-z * z) * erfcx(w))
        np.testing.assert_allclose(theta(1.0 - s, t, biot), semi, rtol=0.0, atol=1e-12)
        np.testing.assert_allclose(theta(-1.0 + s, t, biot), semi, rtol=0.0, atol=1e-12)
    semi_u = 2.0 * math.sqrt(t) * (np.exp(-z * z) / math.sqrt(math.pi) - z * erfc(z))
    np.testing.assert_allclose(u(1.0 - s, t), semi_u, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(u(-1.0 + s, t), semi_u, rtol=0.0, atol=1e-12)


# --------------------------------------------------------------------------------------------
# 6. The series: independent sums, late-time limits, heat balances
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("t", TIMES)
def test_series_match_independent_numpy_sums(t):
    """Truth: METHOD.md's series, summed independently in numpy (brentq roots, 200 terms: the
    dropped tail is below exp(-(200 pi)^2 0.01) ~ 0)."""
    x = np.linspace(-1.0, 1.0, 41)
    n_terms = 200
    for biot in BIOTS:
        mu = reference_roots(biot, n_terms)
        c = 4.0 * np.sin(mu) / (2.0 * mu + np.sin(2.0 * mu))
        ref = (c * np.exp(-mu**2 * t) * np.cos(np.outer(x, mu))).sum(axis=1)
        # Two roundings of sums of O(1) terms (<= 1.3 each, few that matter): 1e-13 is ~100 EPS.
        np.testing.assert_allclose(theta(x, t, biot), ref, rtol=0.0, atol=1e-13)
    n = np.arange(1, n_terms + 1)
    series = ((-1.0) ** n / n**2 * np.exp(-(n**2) * np.pi**2 * t) * np.cos(np.outer(x, n) * np.pi)).sum(axis=1)
    ref_u = t + (3.0 * x**2 - 1.0) / 6.0 - 2.0 / np.pi**2 * series
    np.testing.assert_allclose(u(x, t), ref_u, rtol=0.0, atol=1e-13)


@pytest.mark.parametrize("biot", BIOTS)
def test_convection_late_time_is_the_first_mode(biot):
    """Truth: for large t, theta -> C_1 exp(-mu_1^2 t) cos(mu_1 x), C_1 = 4 sin mu_1 /
    (2 mu_1 + sin 2 mu_1), with mu_1 the root in (0, pi/2) (computed here by brentq)."""
    t = 3.0
    mu1 = brentq(g_root, 0.0, 0.5 * math.pi, args=(biot,), xtol=1e-300, rtol=4 * EPS)
    c1 = 4.0 * math.sin(mu1) / (2.0 * mu1 + math.sin(2.0 * mu1))
    lead = c1 * math.exp(-mu1**2 * t)
    x = np.linspace(-1.0, 1.0, 41)
    # The dropped second mode relative to the first: |C_2/C_1| exp(-(mu_2^2 - mu_1^2) t) is
    # largest for Bi = 0.1: 0.02 * exp(-9.97 * 3) ~ 2e-15. A few-ulp difference in mu_1 changes
    # exp(-mu_1^2 t) by ~ 2 mu_1^2 t EPS ~ 1e-15. Tolerance 1e-12 of the first mode's amplitude.
    np.testing.assert_allclose(theta(x, t, biot), lead * np.cos(mu1 * x), rtol=0.0, atol=1e-12 * abs(lead))


@pytest.mark.parametrize("t", (0.5, 1.0, 3.0))
def test_flux_late_time_tends_to_the_quasi_steady_profile(t):
    """Truth: u - t - (3x^2 - 1)/6 = -(2/pi^2) sum (-1)^n/n^2 exp(-n^2 pi^2 t) cos(n pi x) -> 0,
    led by its n = 1 term (2/pi^2) exp(-pi^2 t) cos(pi x)."""
    x = np.linspace(-1.0, 1.0, 41)
    rest = u(x, t) - t - (3.0 * x**2 - 1.0) / 6.0
    lead = 2.0 / np.pi**2 * np.exp(-np.pi**2 * t) * np.cos(np.pi * x)
    # Beyond the leading term: sum_{n>=2} (2/pi^2) exp(-n^2 pi^2 t)/n^2 (computed, n <= 50),
    # e.g. 1.0e-7 at t = 0.5, 3.6e-14 at t = 1. Plus the roundoff of subtracting O(1 + t)
    # numbers: 8 EPS (1 + t).
    n = np.arange(2, 51)
    tail = float((2.0 / np.pi**2 * np.exp(-(n**2) * np.pi**2 * t) / n**2).sum())
    roundoff = 8.0 * EPS * (1.0 + t)
    assert np.max(np.abs(rest - lead)) <= tail + roundoff
    # ... and the leading term does dominate: it is much larger than all the rest.
    assert tail <= 1e-6 * np.max(np.abs(lead))
    # Decay: the whole remainder is below its leading bound (2/pi^2) exp(-pi^2 t), plus tail
    # and roundoff; at t = 3 this is 3e-14, i.e. u has reached t + (3x^2 - 1)/6.
    assert np.max(np.abs(rest)) <= 2.0 / np.pi**2 * np.exp(-np.pi**2 * t) + tail + roundoff
    if t >= 3.0:
        assert np.max(np.abs(rest)) <= 1e-12


# quad to 1e-12 (absolute and relative); its own error estimates are ~1e-14 on these smooth
# integrands. Tolerance 1e-11: ten times the requested accuracy.
QUAD_TOL = 1e-12
BALANCE_TOL = 1e-11


@pytest.mark.parametrize("t", TIMES + (2.0,))
def test_flux_heat_balance(t):
    """Truth: energy conservation, d/dt int_{-1}^{1} u dx = u_x(1) - u_x(-1) = 2 (unit flux in at
    each face), u(., 0) = 0, so int_{-1}^{1} u(x, t) dx = 2 t."""
    total, _ = quad(lambda x: float(u(x, t)), -1.0, 1.0, epsabs=QUAD_TOL, epsrel=QUAD_TOL, limit=200)
    assert total == pytest.approx(2.0 * t, rel=0.0, abs=BALANCE_TOL)


@pytest.mark.parametrize("t", TIMES)
@pytest.mark.parametrize("biot", BIOTS)
def test_convection_heat_balance(biot, t):
    """Truth: energy conservation, d/dt int theta dx = theta_x(1) - theta_x(-1) = -2 Bi theta(1, t),
    theta(., 0) = 1, so int_{-1}^{1} theta(x, t) dx = 2 - 2 Bi int_0^t theta(1, s) ds.
    (The time integral is taken in r = sqrt(s), where theta(1, r^2) ~ 1 - 2 Bi r / sqrt(pi) is
    smooth.) This ties the coefficients C_n to the initial value and the boundary loss."""
    content, _ = quad(lambda x: float(theta(x, t, biot)), -1.0, 1.0,
                      epsabs=QUAD_TOL, epsrel=QUAD_TOL, limit=200)
    lost, _ = quad(lambda r: float(theta(1.0, r * r, biot)) * 2.0 * r, 0.0, math.sqrt(t),
                   epsabs=QUAD_TOL, epsrel=QUAD_TOL, limit=200)
    assert content == pytest.approx(2.0 - 2.0 * biot * lost, rel=0.0, abs=BALANCE_TOL)


# --------------------------------------------------------------------------------------------
# 7. Bad input
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("t", (-1.0, -1e-12, -np.inf, np.nan))
def test_negative_or_non_finite_time_raises(t):
    """Truth (documented contract): the solutions are defined for t >= 0 only; t < 0 (and a
    non-finite t, which the C++ check also refuses) raises ValueError."""
    p = np.zeros((3, 3))
    with pytest.raises(ValueError):
        ex.convection_slab(0.0, t)
    with pytest.raises(ValueError):
        ex.convection_slab(np.array([0.0, 0.5]), np.array([0.1, t]), 10.0)
    with pytest.raises(ValueError):
        ex.flux_slab(0.0, t)
    with pytest.raises(ValueError):
        ex.flux_slab(np.array([0.0, 0.5]), np.array([0.1, t]))
    with pytest.raises(ValueError):
        ex.case_r(p, t)
    with pytest.raises(ValueError):
        ex.case_n(p, t)


@pytest.mark.parametrize("biot", (0.0, -1.0, -1e-300, np.nan, np.inf))
def test_non_positive_biot_raises(biot):
    """Truth: mu tan mu = Bi has the stated roots in (n pi, n pi + pi/2) only for Bi > 0 (a
    physical convection coefficient); Bi <= 0 (or non-finite) raises ValueError, also through the
    solutions that use the roots (t > 0)."""
    with pytest.raises(ValueError):
        ex.convection_roots(biot, 5)
    with pytest.raises(ValueError):
        ex.convection_slab(0.0, 0.1, biot)
    with pytest.raises(ValueError):
        ex.case_r(np.zeros((2, 3)), 0.1, biot)
