"""The fused explicit step and float32 storage (time/step_kernel.hpp, docs/performance.md, "The
step kernel").

Truths: forward Euler equals T + dt (A T + b), with A and b the matrix and vector the API hands out,
computed here with SciPy's CSR product (which sums each row in the same order), bit for bit, and
the imposed value at Dirichlet particles; float32 storage gives the same bits for 1 and 2 threads,
leaves the matrix handed out unchanged, and stays near float64 (bounds 1.5x the measured
differences); bad names are refused with ValueError.
"""

import numpy as np
import pytest

import sphheat_core as sh
import step_kernel_benchmark

BOX = dict(lower=(-1, -1, -1), upper=(1, 1, 1))


def case(dx=0.2, support="compact", storage="float64", threads=2, alpha=1.0):
    s = sh.Solver.box(**BOX, dx=dx, h_over_dx=1.0, support=support, storage=storage, threads=threads)
    s.set_convection("all", alpha=alpha, ambient=0.0)
    s.temperature = np.ones(s.n_particles)
    return s


def test_storage_option_and_its_errors():
    assert case().storage == "float64"
    assert case(storage="float32").storage == "float32"
    with pytest.raises(ValueError, match="unknown storage 'half'.*'float32'"):
        sh.Solver.box(**BOX, dx=0.5, storage="half")
    with pytest.raises(ValueError, match="storage 'float32' needs scheme 'positive'"):
        sh.Solver.box(**BOX, dx=0.5, scheme="paper", storage="float32")


@pytest.mark.parametrize("support", ["compact", "fixed"])
def test_euler_step_equals_a_t_plus_b_bit_for_bit(support):
    s = sh.Solver.box(**BOX, dx=0.2, h_over_dx=1.0, support=support)
    s.set_temperature("x-", 0.5)
    s.set_flux("y+", 2.0)
    s.set_convection(["z-", "z+"], alpha=3.0, ambient=0.25)
    s.set_source(np.linspace(-1.0, 1.0, s.n_particles))
    x = s.positions
    t0 = 1.0 + 0.3 * np.sin(3 * x[:, 0]) * np.cos(2 * x[:, 1]) + 0.2 * x[:, 2] ** 2
    fixed = s.patch_particles("x-")
    t0[fixed] = 0.5  # a step starts from the imposed values (the Solver writes them first)
    s.temperature = t0
    a, b = s.semi_discrete_operator()
    dt = s.gershgorin_dt()
    expected = t0 + dt * (a @ t0 + b)
    expected[fixed] = 0.5
    s.step(dt)
    assert np.array_equal(s.temperature, expected)


def test_float32_matrix_handed_out_is_unchanged():
    a64, b64 = case().semi_discrete_operator()
    a32, b32 = case(storage="float32").semi_discrete_operator()
    assert a32.dtype == np.float64
    assert np.array_equal(a64.indptr, a32.indptr) and np.array_equal(a64.indices, a32.indices)
    assert np.array_equal(a64.data, a32.data) and np.array_equal(b64, b32)


@pytest.mark.parametrize("integrator", ["euler", "rk2", "rkl2"])
def test_float32_same_bits_for_1_and_2_threads(integrator):
    fields = []
    for threads in (1, 2):
        s = case(storage="float32", threads=threads)
        dt = s.gershgorin_dt() * (4.0 if integrator == "rkl2" else 1.0)
        s.advance(20 * dt, dt, integrator=integrator)
        fields.append(s.temperature)
    assert np.array_equal(fields[0], fields[1])


@pytest.mark.parametrize("integrator", ["euler", "rk2", "rkl2"])
def test_float32_stays_near_float64_on_case_r(integrator):
    """Case R at dx = 0.1 to t = 0.2. Measured largest differences float32 - float64: see BOUND
    (bounds 1.5x the measured); the errors against the exact solution move far less than they are."""
    out = {}
    for storage in ("float64", "float32"):
        s = case(dx=0.1, storage=storage)
        dt = s.gershgorin_dt() * (4.0 if integrator == "rkl2" else 1.0)
        n = int(np.ceil(0.2 / dt - 1e-9))
        s.advance(0.2, 0.2 / n, integrator=integrator)
        out[storage] = (s.temperature, sh.error_measures(s.temperature, sh.exact.case_r(s.positions, 0.2)))
    diff = np.max(np.abs(out["float32"][0] - out["float64"][0]))
    assert 0.0 < diff < BOUND[integrator]
    # Re1 (about 3e-4 to 9e-4 here) moved by at most 2.7e-13 (measured); bound 1.5x.
    assert abs(out["float32"][1][0] - out["float64"][1][0]) < 1.5 * 2.7e-13


# Largest abs(T_float32 - T_float64), K, case R (T from 1 towards 0), dx = 0.1, compact supports,
# t = 0.2: measured 2.25e-13 (euler), 2.24e-13 (rk2), 2.25e-13 (rkl2); bounds 1.5x. The float
# rounding touches only the differences T_j - T_i (step_kernel.hpp), so it stays near round-off.
BOUND = dict(euler=1.5 * 2.25e-13, rk2=1.5 * 2.25e-13, rkl2=1.5 * 2.25e-13)


def test_float32_on_the_jittered_cube():
    """Where the weights are not exact in float (the lattice's compact 1/dx^2 are): case R on the
    jittered cube, dx = 0.2, to t = 0.2 (47 steps). Measured largest difference 3.45e-9 K and Re1
    moving by 6.3e-11; bounds 1.5x."""
    out = {}
    for storage in ("float64", "float32"):
        s = step_kernel_benchmark.jittered_solver(sh, 0.2, 2, dict(support="compact", storage=storage))
        s.set_convection("all", alpha=1.0, ambient=0.0)
        s.temperature = np.ones(s.n_particles)
        n = int(np.ceil(0.2 / s.gershgorin_dt() - 1e-9))
        s.advance(0.2, 0.2 / n)
        out[storage] = (s.temperature, sh.error_measures(s.temperature, sh.exact.case_r(s.positions, 0.2))[0])
    assert 0.0 < np.max(np.abs(out["float32"][0] - out["float64"][0])) < 1.5 * 3.45e-9
    assert abs(out["float32"][1] - out["float64"][1]) < 1.5 * 6.3e-11


def test_float32_follows_a_changing_operator():
    """An alpha table changes A's diagonal every stage: the float copy's row sums follow it (a stale
    copy would keep alpha = 1: the constant-alpha run differs by 0.28 K). Measured difference
    1.66e-13 K; bound 1.5x."""
    out = []
    for storage in ("float64", "float32"):
        s = case(dx=0.2, storage=storage)
        s.set_convection("all", alpha=[(0.0, 1.0), (0.2, 5.0)], ambient=0.0)
        dt = s.gershgorin_dt() * 0.5
        s.advance(40 * dt, dt)
        out.append(s.temperature)
    assert np.max(np.abs(out[1] - out[0])) < TABLE_BOUND


TABLE_BOUND = 1.5 * 1.66e-13


def test_step_kernel_benchmark_runs(capsys):
    r = step_kernel_benchmark.main(["--dx", "0.2", "--rounds", "1", "--steps", "3"])
    assert [(q["body"], q["storage"]) for q in r["rows"]] == [("lattice", "float64"), ("lattice", "float32"),
                                                              ("jittered", "float64"), ("jittered", "float32")]
    for row in r["checks"].values():
        assert row["threads 1 vs 2 (f64)"] == 0.0 and row["threads 1 vs 2 (f32)"] == 0.0
        assert 0.0 < row["f32 - f64"] < 1e-6
    assert "% triad" in capsys.readouterr().out
