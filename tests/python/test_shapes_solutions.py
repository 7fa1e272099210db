"""Heat conduction on shape clouds against solutions derived and checked here.

- A finite cylinder (radius a = 0.5, length 2l = 1) at T0 = 1 cooled by convection (alpha = 1,
  Ta = 0, rho = c = lambda = 1) on all faces. Separation of variables gives
  T = R(r, t) Z(z, t), the infinite cylinder's series times the slab's:
    R = sum_n A_n J0(b_n r / a) exp(-b_n^2 t / a^2),  b J1(b) = Bi_r J0(b),  Bi_r = alpha a,
        A_n = 2 J1(b_n) / (b_n (J0(b_n)^2 + J1(b_n)^2)),
    Z = sum_m C_m cos(m_m z / l) exp(-m_m^2 t / l^2),  m tan m = Bi_z,  Bi_z = alpha l,
        C_m = 4 sin m_m / (2 m_m + sin 2 m_m).
  (Each factor solves its 1-D problem with the Robin condition dT/dn = -alpha T and unit initial
  value; the product then solves the 3-D one, since R Z has the Robin condition on every face.)
  The series are checked here against their equations before use.
- A concave L-bracket and a plate with a hole under mixed conditions: no growing modes (dense
  spectra), and the L-bracket's steady state against a trilinear FEM solution of the same solid
  computed here with scikit-fem on a hexahedral mesh.
"""

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.interpolate import RegularGridInterpolator
from scipy.optimize import brentq
from scipy.special import j0, j1

import sphheat_core as sh

S = sh.shapes
A_RADIUS, HALF_LENGTH, ALPHA = 0.5, 0.5, 1.0


def cylinder_roots(biot, count):
    """Roots of b J1(b) = Bi J0(b), from a scan of sign changes (step 1e-3) refined by brentq."""
    f = lambda b: b * j1(b) - biot * j0(b)
    grid = np.arange(1e-6, 4.0 * count + 4.0, 1e-3)
    v = f(grid)
    roots = [brentq(f, grid[k], grid[k + 1], xtol=1e-15) for k in np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:]))]
    return np.array(roots[:count])


B = cylinder_roots(ALPHA * A_RADIUS, 80)
A_N = 2 * j1(B) / (B * (j0(B) ** 2 + j1(B) ** 2))
MU = np.asarray(sh.exact.convection_roots(ALPHA * HALF_LENGTH, 80))
C_M = 4 * np.sin(MU) / (2 * MU + np.sin(2 * MU))


def radial_series(r, t):
    return np.sum(A_N * j0(np.outer(r, B) / A_RADIUS) * np.exp(-B**2 * t / A_RADIUS**2), axis=1)


def axial_series(z, t):
    return np.sum(C_M * np.cos(np.outer(z, MU) / HALF_LENGTH) * np.exp(-MU**2 * t / HALF_LENGTH**2), axis=1)


def exact(x, t):
    return radial_series(np.hypot(x[:, 0], x[:, 1]), t) * axial_series(x[:, 2], t)


def test_series_solve_their_problems():
    """Roots satisfy their equations; the sums are 1 at t = 0 inside; at t > 0 they satisfy the
    1-D heat equations and the Robin conditions (centred differences, step 1e-4)."""
    assert np.all(np.abs(B * j1(B) - ALPHA * A_RADIUS * j0(B)) < 1e-12)
    assert np.all(np.abs(MU * np.tan(MU) - ALPHA * HALF_LENGTH) < 1e-9)
    assert np.all(np.diff(B) > 2.5) and np.all(np.diff(MU) > 2.5)  # one root per branch, none missed
    r = np.array([0.0, 0.1, 0.25, 0.4])
    assert np.abs(radial_series(r, 1e-3) - 1.0).max() < 1e-3
    assert np.abs(axial_series(r, 1e-3) - 1.0).max() < 1e-3
    e, t = 1e-4, 0.02
    for rr in (0.1, 0.3):
        rt = (radial_series([rr], t + e) - radial_series([rr], t - e)) / (2 * e)
        rrr = (radial_series([rr + e], t) - 2 * radial_series([rr], t) + radial_series([rr - e], t)) / e**2
        rr1 = (radial_series([rr + e], t) - radial_series([rr - e], t)) / (2 * e)
        assert abs(rt - (rrr + rr1 / rr)) < 1e-4
        zt = (axial_series([rr], t + e) - axial_series([rr], t - e)) / (2 * e)
        zzz = (axial_series([rr + e], t) - 2 * axial_series([rr], t) + axial_series([rr - e], t)) / e**2
        assert abs(zt - zzz) < 1e-4
    dr = (radial_series([A_RADIUS + e], t) - radial_series([A_RADIUS - e], t)) / (2 * e)
    assert abs(dr + ALPHA * radial_series([A_RADIUS], t)) < 1e-6
    dz = (axial_series([HALF_LENGTH + e], t) - axial_series([HALF_LENGTH - e], t)) / (2 * e)
    assert abs(dz + ALPHA * axial_series([HALF_LENGTH], t)) < 1e-6


TIMES = (0.01, 0.05, 0.1)


def cooled_cylinder(dx):
    s = sh.Solver.cylinder((0, 0, 0), A_RADIUS, 2 * HALF_LENGTH, dx=dx)
    s.set_convection("all", alpha=ALPHA, ambient=0.0)
    s.temperature = np.ones(s.n_particles)
    dt = 0.25 * s.stable_dt()  # time error well below the spatial one
    out = []
    for t in TIMES:
        s.advance(t, dt)
        re1, re2, _ = sh.error_measures(s.temperature, exact(s.positions, t))
        out.append((re1, re2))
    return np.array(out)


@pytest.fixture(scope="module")
def cylinder_errors():
    return {dx: cooled_cylinder(dx) for dx in (0.1, 1 / 14, 0.05)}


def test_finite_cylinder_against_exact_solution(cylinder_errors, capsys):
    """Re1 and Re2 (paper eq. 17) at t = 0.01, 0.05, 0.1 for dx = 0.1, 1/14, 0.05."""
    with capsys.disabled():
        for dx, e in cylinder_errors.items():
            print(f"\ncylinder dx={dx:.4f}: " + ", ".join(f"t={t}: Re1 {100*a:.3f}% Re2 {100*b:.3f}%" for t, (a, b) in zip(TIMES, e)))
    fine = cylinder_errors[0.05]
    # The default (compact) supports, measured at dx = 0.05: Re1 0.116 / 0.0564 / 0.0332 %, Re2
    # 0.244 / 0.0746 / 0.0467 % (see docs/verification/geometry.md; the fixed 2h support gave
    # Re1 0.473 / 0.271 / 0.161 %, Re2 0.869 / 0.308 / 0.243 %); bounds 1.5x.
    assert np.all(fine[:, 0] < 1.5 * np.array(MEASURED_RE1))
    assert np.all(fine[:, 1] < 1.5 * np.array(MEASURED_RE2))


def test_finite_cylinder_order_under_refinement(cylinder_errors):
    """Slope of log Re1 against log dx at t = 0.1 over the three resolutions."""
    dxs = np.array(sorted(cylinder_errors))
    re1 = np.array([cylinder_errors[d][-1, 0] for d in dxs])
    slope = np.polyfit(np.log(dxs), np.log(re1), 1)[0]
    assert slope > MEASURED_SLOPE - 0.3, slope


# Default (compact) supports, dt = stable_dt / 4, at dx = 0.05 (t = 0.01, 0.05, 0.1).
MEASURED_RE1 = (0.001163, 0.000564, 0.000332)
MEASURED_RE2 = (0.002436, 0.000746, 0.000467)
MEASURED_SLOPE = 1.96  # second order: Re1(t = 0.1) 0.129, 0.0718, 0.0332 % (fixed 2h: 1.93)


def l_bracket():
    return S.Box((0, 0, 0), (2, 2, 0.5)) - S.Box((1, 1, -1), (3, 3, 1)).renamed("notch.")


def plate_with_hole():
    return S.Box((0, 0, 0), (2, 1, 0.4)) - S.Cylinder((1, 0.5, 0.2), 0.25, 1.0).renamed("hole.")


def mixed(s, notch=("notch.x-", "notch.y-")):
    """T = 0 on x-, convection alpha = 2, Ta = 0 on the concave faces, flux 0.5 into y-, the rest
    insulated; source Q = 1."""
    s.set_temperature("x-", 0.0)
    s.set_convection(list(notch), alpha=2.0, ambient=0.0)
    s.set_flux("y-", 0.5)
    s.set_source(np.ones(s.n_particles))
    return s


@pytest.mark.parametrize("make, dx, notch", [(l_bracket, 1 / 6, ("notch.x-", "notch.y-")),
                                             (plate_with_hole, 0.125, ("hole.side",))])
def test_concave_parts_have_no_growing_modes(make, dx, notch):
    s = mixed(sh.Solver.from_shape(make(), dx), notch)
    a, _ = s.semi_discrete_operator()
    free = s.particle_class != int(sh.ParticleClass.dirichlet)
    ev = np.linalg.eigvals(a[free][:, free].toarray())
    rho = np.abs(ev).max()
    assert ev.real.max() <= 1e-9 * rho, ev.real.max() / rho


def steady_sph(dx):
    s = mixed(sh.Solver.from_shape(l_bracket(), dx))
    a, b = s.semi_discrete_operator()
    free = s.particle_class != int(sh.ParticleClass.dirichlet)
    t = np.zeros(s.n_particles)
    a = a.tocsr()
    t[free] = spla.spsolve(a[free][:, free].tocsc(), -b[free])
    return s.positions, t


def steady_fem(per_unit):
    """Trilinear hexahedra of side 1/per_unit on the same L-bracket, same conditions."""
    import skfem
    from skfem.helpers import dot, grad
    m = skfem.MeshHex.init_tensor(np.linspace(0, 2, 2 * per_unit + 1), np.linspace(0, 2, 2 * per_unit + 1),
                                  np.linspace(0, 0.5, per_unit // 2 + 1))
    mid = m.p[:, m.t].mean(axis=1)
    m = m.remove_elements(np.flatnonzero((mid[0] > 1) & (mid[1] > 1)))
    e = skfem.ElementHex1()
    basis = skfem.Basis(m, e)

    @skfem.BilinearForm
    def laplace(u, v, w):
        return dot(grad(u), grad(v))

    @skfem.BilinearForm
    def robin(u, v, w):
        return 2.0 * u * v

    @skfem.LinearForm
    def load(v, w):
        return 1.0 * v

    @skfem.LinearForm
    def influx(v, w):
        return 0.5 * v

    eps = 1e-9
    notch = m.facets_satisfying(lambda x: ((np.abs(x[0] - 1) < eps) & (x[1] > 1 - eps)) |
                                ((np.abs(x[1] - 1) < eps) & (x[0] > 1 - eps)), boundaries_only=True)
    bottom = m.facets_satisfying(lambda x: np.abs(x[1]) < eps, boundaries_only=True)
    k = skfem.asm(laplace, basis) + skfem.asm(robin, skfem.FacetBasis(m, e, facets=notch))
    f = skfem.asm(load, basis) + skfem.asm(influx, skfem.FacetBasis(m, e, facets=bottom))
    dirichlet = basis.get_dofs(lambda x: np.abs(x[0]) < eps)
    u = skfem.solve(*skfem.condense(k, f, D=dirichlet))
    # Q1 interpolation on this tensor-product mesh is trilinear interpolation of the nodal values
    # on the grid. The notch's nodes get weight 0 at particles on the notch's faces (the
    # interpolator may pick the cell beyond); 0 stands in for them.
    h = 1.0 / per_unit
    idx = np.rint(m.p / h).astype(int)
    grid = np.zeros(idx.max(axis=1) + 1)
    grid[idx[0], idx[1], idx[2]] = u
    axes = [np.arange(n) * h for n in grid.shape]
    return RegularGridInterpolator(axes, grid, method="linear")


@pytest.fixture(scope="module")
def fem():
    return steady_fem(16)


def test_l_bracket_steady_state_agrees_with_fem(fem, capsys):
    """SPH steady state (A T + b = 0) at dx = 0.1 and 0.05 against FEM at h = 1/16, sampled at
    the particles: the difference falls under refinement."""
    interpolate = fem
    res = []
    for dx in (0.1, 0.05):
        x, t = steady_sph(dx)
        tf = interpolate(np.clip(x, 0.0, [2.0, 2.0, 0.5]))
        re1 = np.linalg.norm(t - tf) / np.linalg.norm(tf)
        re2 = np.abs(t - tf).max() / np.abs(tf).max()
        res.append((re1, re2))
    with capsys.disabled():
        print("\nL-bracket steady vs FEM: " + ", ".join(f"dx={d}: Re1 {100*a:.3f}% max {100*b:.3f}%" for d, (a, b) in zip((0.1, 0.05), res)))
    assert res[1][0] < res[0][0]
    assert res[1][0] < 1.5 * MEASURED_FEM[1][0]
    assert res[1][1] < 1.5 * MEASURED_FEM[1][1]


# (Re1, max) at dx = 0.1, 0.05 under the default (compact) supports; bounds 1.5x. The fixed 2h
# support gave (0.00497, 0.01915), (0.00213, 0.00877): the difference includes the FEM mesh's
# own error (h = 1/16), so the two supports' figures are not a ranking of their accuracy.
MEASURED_FEM = ((0.00689, 0.01706), (0.00280, 0.00915))
