"""Set-up of the positive scheme (issue 9): what is built, the time-step limit it proves, and
thread independence of the assembly.

Truths: the positive scheme's operator A is a Metzler matrix with row sums <= 0 (its
construction), so forward Euler with dt <= 1 / max_i |A_ii| has I + dt A >= 0 entry-wise with row
sums <= 1 (time/stability.hpp): the maximum principle, checked on A itself and on steps taken.
Clouds: the cube [-1, 1]^3 of tests/python/cubes.py at dx = 0.2 (1,331 particles).
"""

from __future__ import annotations

import numpy as np
import pytest

import sphheat_core as sh
import cubes

EPS = np.finfo(float).eps


def jittered_anisotropic(threads: int = 0) -> sh.Solver:
    """Jittered cube, every kind of face, a conductivity varying in space (so div Lambda != 0)."""
    s = cubes.cube("mixed", "positive", dx=0.2, jitter=0.2, seed=11, threads=threads)
    x = s.positions
    lam = np.stack([1.0 + 0.3 * x[:, 0], 2.0 + 0.2 * x[:, 1] ** 2, 0.5 + 0.1 * x[:, 2]], axis=1)
    s.set_material(rho=1.0, c=1.5, conductivity=lam)
    return s


def test_operator_and_flux_identical_for_one_and_two_threads():
    """Assembly straight into CSR writes whole rows per thread: A, b and the reported flux are the
    same bits for 1 and 2 threads (pattern and values)."""
    out = []
    for threads in (1, 2):
        s = jittered_anisotropic(threads)
        a, b = s.semi_discrete_operator()
        s.temperature = np.random.default_rng(1).uniform(0.0, 2.0, s.n_particles)
        out.append((a, b, s.flux(), s.gershgorin_dt()))
    (a1, b1, q1, g1), (a2, b2, q2, g2) = out
    np.testing.assert_array_equal(a1.indptr, a2.indptr)
    np.testing.assert_array_equal(a1.indices, a2.indices)
    np.testing.assert_array_equal(a1.data, a2.data)
    np.testing.assert_array_equal(b1, b2)
    np.testing.assert_array_equal(q1, q2)
    assert g1 == g2


def test_assembled_rows_are_sorted_with_one_diagonal():
    """Every free row holds its stencil's neighbours and exactly one diagonal entry, columns
    strictly increasing (CSR as SciPy and Eigen expect it); Dirichlet rows are empty."""
    s = jittered_anisotropic()
    a, _ = s.semi_discrete_operator()
    fixed = s.particle_class == int(sh.ParticleClass.dirichlet)
    for i in range(s.n_particles):
        cols = a.indices[a.indptr[i]:a.indptr[i + 1]]
        if fixed[i]:
            assert cols.size == 0
            continue
        assert np.all(np.diff(cols) > 0)
        assert np.count_nonzero(cols == i) == 1


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_gershgorin_dt_keeps_the_maximum_principle(jitter):
    """gershgorin_dt is 1 / max |A_ii| over free rows; at that dt, I + dt A has no negative entry
    beyond round-off and row sums <= 1 + round-off, and every eigenvalue of A meets the forward
    Euler condition |1 + dt lambda| <= 1. Round-off: entries are sums of a few terms of size
    <= 1, so 1e-13 is ~450 eps."""
    s = cubes.cube("R", "positive", dx=0.2, jitter=jitter, seed=3)
    dt = s.gershgorin_dt()
    a, _ = s.semi_discrete_operator()
    free = s.particle_class != int(sh.ParticleClass.dirichlet)
    assert dt == pytest.approx(1.0 / np.abs(a.diagonal()[free]).max(), rel=1e-15)
    m = (dt * a).toarray()
    m[np.arange(s.n_particles), np.arange(s.n_particles)] += 1.0
    assert m.min() >= -1e-13
    assert m.sum(axis=1).max() <= 1.0 + 1e-13
    ev = np.linalg.eigvals(a.toarray())
    assert np.abs(1.0 + dt * ev).max() <= 1.0 + 1e-12
    # The provable limit lies inside the power-iteration estimate (measured ratio 0.563 and
    # 0.556 on these clouds); it must not exceed it.
    assert dt <= s.stable_dt()


def test_steps_at_the_gershgorin_limit_keep_the_bounds():
    """Insulated cube, random T in [0, 1], 50 steps at dt = gershgorin_dt: the maximum principle
    keeps every temperature within [min T0, max T0] (to round-off, 1e-14 of the range)."""
    s = cubes.cube("insulated", "positive", dx=0.2, jitter=0.2, seed=5)
    t0 = np.random.default_rng(2).uniform(0.0, 1.0, s.n_particles)
    s.temperature = t0
    dt = s.gershgorin_dt()
    s.advance(t_end=50 * dt, dt=dt)
    assert s.temperature.min() >= t0.min() - 1e-14
    assert s.temperature.max() <= t0.max() + 1e-14


def test_gershgorin_dt_only_for_the_positive_scheme():
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25, scheme="paper")
    with pytest.raises(ValueError, match="not a Metzler matrix"):
        s.gershgorin_dt()


def test_step_above_gershgorin_still_checked_against_stable_dt():
    """Between the provable and the estimated limit a step is accepted; above the estimate it is
    refused with the limit named."""
    s = cubes.cube("R", "positive", dx=0.25)
    g, st = s.gershgorin_dt(), s.stable_dt()
    assert g < st
    s.advance(t_end=0.5 * (g + st), dt=0.5 * (g + st))
    with pytest.raises(ValueError, match="exceeds the forward Euler stability limit"):
        s.advance(t_end=1.0, dt=1.01 * st)


# --- compact supports -------------------------------------------------------------------------------

import supports  # examples/, on the path through conftest  # noqa: E402


def compact_cube(bc, jitter):
    return cubes.cube(bc, "positive", dx=0.2, jitter=jitter, seed=7, support="compact")


def test_compact_supports_on_the_lattice_are_seven_point_stencils():
    """On the lattice the 6 face neighbours (first support 1.2 dx, h_i = 0.6 dx) already admit the
    non-negative quadratic-exact stencil: the standard 7-point Laplacian, w = 1/dx^2, at interior
    particles; every stencil takes that first support (Seibold's minimal count in 3-D)."""
    s = compact_cube("R", 0.0)
    st = s.positive_stencils()
    assert np.allclose(st["support"], 0.6 * 0.2, rtol=1e-12)
    w = st["weights"]
    counts = np.diff(w.indptr)
    interior = s.particle_class == int(sh.ParticleClass.interior)
    assert np.all(counts[interior] == 6)
    np.testing.assert_allclose(w.data[np.repeat(interior, counts)], 1.0 / 0.2**2, rtol=1e-9)


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_compact_stencils_exact_for_quadratics(jitter):
    """T = |x|^2/2: Laplacian 3, n . grad T = 1 on every face; flux q = 1 on all faces, so
    A T + b = 3 at every particle with compact supports too (measured 2.1e-11 and 7.5e-11; bound 1e-8, that
    of the fixed-support test), and the weights stay non-negative."""
    s = compact_cube("N", jitter)
    a, b = s.semi_discrete_operator()
    x = s.positions
    assert np.abs(a @ (0.5 * np.sum(x**2, axis=1)) + b - 3.0).max() < 1e-8
    assert s.positive_stencils()["weights"].data.min() >= 0.0


def test_compact_stencils_on_a_sphere_are_exact_for_quadratics_and_do_not_grow():
    """The curved body of examples/supports.py (lattice inside, Fibonacci points on the unit
    sphere, dx = 0.25, 380 particles): with flux q = 1 through the surface, T = |x|^2/2 (radial
    derivative r = 1 on it) has A T + b = 3 everywhere (measured 3.9e-11; bound 1e-8), and the
    dense spectrum with convection has no growing mode (Metzler rows: max Re <= round-off)."""
    s = supports.sphere_cloud(0.25, 1.5, support="compact")
    s.set_flux("all", q=1.0)
    a, b = s.semi_discrete_operator()
    x = s.positions
    assert np.abs(a @ (0.5 * np.sum(x**2, axis=1)) + b - 3.0).max() < 1e-8
    s.set_convection("all", alpha=1.0, ambient=0.0)
    a, _ = s.semi_discrete_operator()
    ev = np.linalg.eigvals(a.toarray())
    assert ev.real.max() <= 1e-9 * np.abs(ev).max()


def test_sphere_exact_solution_is_the_series():
    """The ball's exact solution (Bi = 1, roots mu_n = (n - 1/2) pi) starts at T = 1 inside (the
    series converges slowly at t = 0: 2e-3 at 200 terms away from the surface) and meets the
    convection condition -dT/dr = T at r = 1 for t > 0 (central difference, 1e-6)."""
    x = np.array([[0.0, 0.0, 0.0], [0.3, 0.2, 0.1], [0.0, 0.5, 0.0]])
    np.testing.assert_allclose(supports.sphere_exact(x, 0.0, terms=2000), 1.0, atol=2e-3)
    e = 1e-5
    r = np.array([[1.0 - e, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0 + e, 0.0, 0.0]])
    t = supports.sphere_exact(r, 0.1)
    assert abs(-(t[2] - t[0]) / (2 * e) - t[1]) < 1e-6


def test_supports_example_compact_is_more_accurate():
    """examples/supports.py at dx = 0.2 on the three bodies: compact supports reach a smaller Re1
    than the fixed support of 2h = 3 dx on each (measured at dx = 0.1: 0.028 against 0.171 %
    (lattice), 0.040 against 0.175 % (jittered), 0.040 against 0.145 % (sphere))."""
    rows = supports.main(["--dx", "0.2", "--configs", "compact:1.5", "fixed:1.5"])
    by = {(r["body"], r["support"]): r for r in rows}
    for body in ("lattice", "jittered", "sphere"):
        assert by[(body, "compact")]["re1"] < by[(body, "fixed")]["re1"], body


def test_case_r_converges_under_the_default_support():
    """Case R (convection alpha = 1 on the whole cube, exact.case_r) with the default solver
    (positive scheme, compact supports, h = 1.5 dx) stepped by forward Euler at gershgorin_dt to
    t = 0.2: Re1 falls at second order. Measured Re1 1.0638e-3 / 2.7923e-4 / 7.2751e-5 at
    dx = 0.2 / 0.1 / 0.05 (fitted order 1.935); asserted within 1.5x of each measurement and an
    order in (1.8, 2.1) (the scheme is quadratic-exact in space and dt ~ dx^2 keeps the Euler
    error at the same order)."""
    dxs, measured = (0.2, 0.1, 0.05), (1.0638e-3, 2.7923e-4, 7.2751e-5)
    re1 = []
    for dx in dxs:
        s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx)
        assert s.support == "compact"
        s.set_material(rho=1.0, c=1.0, conductivity=1.0)
        s.set_convection("all", alpha=1.0, ambient=0.0)
        s.temperature = np.ones(s.n_particles)
        n = int(np.ceil(0.2 / s.gershgorin_dt() - 1e-9))
        s.advance(0.2, 0.2 / n)
        re1.append(sh.error_measures(s.temperature, sh.exact.case_r(s.positions, 0.2))[0])
    for got, want in zip(re1, measured):
        assert got < 1.5 * want
    order = np.polyfit(np.log(dxs), np.log(re1), 1)[0]
    assert 1.8 < order < 2.1, (re1, order)


def test_every_constructor_takes_support_and_defaults_to_compact(tmp_path):
    """Solver, box, from_shape, sphere, cylinder and from_surface accept support= "compact" (the
    default) or "fixed"; another name is a ValueError that lists both. The stencils differ: the
    fixed support puts every stencil on 2h, the compact one stays inside it."""
    box = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.5)
    p, k, n = box.boundary_membership
    stl = cubes.cube_stl(tmp_path / "cube.stl")
    makers = {
        "Solver": lambda **kw: sh.Solver(box.positions, box.volumes, box.h, p, k, n, box.patch_names, **kw),
        "box": lambda **kw: sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.5, **kw),
        "from_shape": lambda **kw: sh.Solver.from_shape(sh.shapes.Box((-1, -1, -1), (1, 1, 1)), 0.5, **kw),
        "sphere": lambda **kw: sh.Solver.sphere((0, 0, 0), 1.0, 0.4, **kw),
        "cylinder": lambda **kw: sh.Solver.cylinder((0, 0, 0), 0.6, 1.5, 0.3, **kw),
        "from_surface": lambda **kw: sh.Solver.from_surface(stl, 0.5, **kw),
    }
    for name, make in makers.items():
        default, fixed = make(), make(support="fixed")
        assert default.support == "compact" and make(support="compact").support == "compact", name
        assert fixed.support == "fixed", name
        for s in (default, fixed):
            s.set_convection("all", alpha=1.0, ambient=0.0)
        h_compact, h_fixed = default.positive_stencils()["support"], fixed.positive_stencils()["support"]
        assert np.all(h_fixed[h_fixed > 0] == fixed.h) and h_compact.max() <= default.h, name
        with pytest.raises(ValueError, match=r"unknown support 'wide'.*'compact'.*'fixed'"):
            make(support="wide")


def test_too_large_euler_step_names_gershgorin_dt_and_the_ways_out():
    """Under the default compact supports the paper's dt = 1e-3 at dx = 0.05 is above the Euler
    limit; here, at dx = 0.25 (gershgorin_dt 8.33e-3 = dx^2/7.5 with convection), twice the limit
    is refused. The error names gershgorin_dt with its value and suggests rkl2, theta or a smaller
    dt, and rkl2 then takes the step."""
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    s.temperature = np.ones(s.n_particles)
    g = s.gershgorin_dt()
    with pytest.raises(ValueError) as e:
        s.advance(1.0, 2.0 * g)
    msg = str(e.value)
    assert f"gershgorin_dt() = {g:.6g}" in msg and "compact supports" in msg
    assert "'rkl2'" in msg and "'theta'" in msg and f"use dt <= {g:.6g}" in msg
    s.advance(1.0, 2.0 * g, integrator="rkl2")  # the way out it names
