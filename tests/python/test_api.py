"""The Python face: construction, material broadcasting, boundary conditions, state, inspection
and bad input (ValueError naming the culprit)."""

import numpy as np
import pytest
import scipy.sparse as sp

import sphheat_core as sh


@pytest.fixture
def cube():
    return sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25, h_over_dx=1.5)


def test_box_layout(cube):
    """The box lattice: 9^3 particles, faces named, uniform volumes dx^3, h = 1.5 dx."""
    assert cube.n_particles == 729
    assert cube.patch_names == ["x-", "x+", "y-", "y+", "z-", "z+"]
    assert cube.h == pytest.approx(0.375)
    np.testing.assert_array_equal(cube.volumes, np.full(729, 0.25**3))
    assert cube.positions.shape == (729, 3)
    assert cube.positions.min() == -1 and cube.positions.max() == 1
    trap = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25, volumes="trapezoid")
    assert trap.volumes.sum() == pytest.approx(8.0, rel=1e-14)  # trapezoid weights integrate 1 exactly


def test_classes_under_convection(cube):
    """Interior 7^3, type I 6 faces x 7^2, type II 12 edges x 7 + 8 corners."""
    cube.set_convection("all", alpha=1.0, ambient=0.0)
    counts = np.bincount(cube.particle_class, minlength=4)
    assert list(counts) == [343, 0, 294, 92]
    assert int(sh.ParticleClass.type_ii) == 3


def test_material_broadcasting(cube):
    """Scalars, (3,) per axis, (N,) per particle and (N, 3) all reach the per-particle arrays."""
    n = cube.n_particles
    cube.set_material(rho=2.0, c=3.0, conductivity=[1.0, 2.0, 3.0])
    np.testing.assert_array_equal(cube.conductivity, np.tile([1.0, 2.0, 3.0], (n, 1)))
    np.testing.assert_array_equal(cube.rho, np.full(n, 2.0))
    lam = np.linspace(1, 2, n)
    cube.set_material(rho=np.ones(n), c=np.ones(n), conductivity=lam)
    np.testing.assert_array_equal(cube.conductivity, np.repeat(lam[:, None], 3, axis=1))
    lam3 = np.random.default_rng(0).uniform(0.5, 2, (n, 3))
    cube.set_material(rho=1.0, c=1.0, conductivity=lam3)
    np.testing.assert_array_equal(cube.conductivity, lam3)


@pytest.mark.parametrize("kwargs, message", [
    (dict(rho=-1.0, c=1.0, conductivity=1.0), "rho must be finite and positive; entry 0"),
    (dict(rho=1.0, c=np.nan, conductivity=1.0), "c must be finite"),
    (dict(rho=1.0, c=1.0, conductivity=[1.0, 2.0]), "conductivity has shape (2,)"),
    (dict(rho=np.ones(5), c=1.0, conductivity=1.0), "rho has shape (5,)"),
])
def test_bad_material(cube, kwargs, message):
    """Bad material values are rejected with the argument named."""
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        cube.set_material(**kwargs)


def test_bad_boundary_and_parameters(cube):
    """Unknown face names, bad coefficients and bad steps each get a ValueError naming them."""
    with pytest.raises(ValueError, match="unknown patch 'top'; the patches are: x-, x\\+"):
        cube.set_flux("top", q=1.0)
    with pytest.raises(ValueError, match="alpha = -2"):
        cube.set_convection(["x+", "y-"], alpha=-2.0, ambient=0.0)
    with pytest.raises(ValueError, match="dt = 0"):
        cube.advance(t_end=1.0, dt=0.0)
    with pytest.raises(ValueError, match="exceeds the forward Euler stability limit"):
        cube.advance(t_end=1.0, dt=10.0)
    with pytest.raises(ValueError, match="unknown type II neighbour choice 'some'"):
        sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25, type_ii="some")
    with pytest.raises(ValueError, match="not a whole multiple of dx"):
        sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.3)
    t = np.ones(cube.n_particles)
    t[5] = np.inf
    with pytest.raises(ValueError, match="temperature must be finite; entry 5 is inf"):
        cube.temperature = t


def test_general_constructor_errors():
    """The general constructor names the offending particle or membership."""
    box = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
    p, patch, normal = box.boundary_membership
    x = box.positions.copy()
    x[7, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite position for particle 7"):
        sh.Solver(x, box.volumes, box.h, p, patch, normal, box.patch_names)
    x = box.positions.copy()
    x[12] = x[13]
    with pytest.raises(ValueError, match="particles 12 and 13 coincide"):
        sh.Solver(x, box.volumes, box.h, p, patch, normal, box.patch_names)
    bad = normal.copy()
    bad[3] = 0.0
    with pytest.raises(ValueError, match=f"zero or non-finite normal .* particle {p[3]} at"):
        sh.Solver(box.positions, box.volumes, box.h, p, patch, bad, box.patch_names)
    with pytest.raises(ValueError, match="names patch 9, outside"):
        sh.Solver(box.positions, box.volumes, box.h, p, np.where(np.arange(len(patch)) == 0, 9, patch), normal,
                  box.patch_names)
    with pytest.raises(ValueError, match="no neighbour within 2h"):
        sh.Solver(box.positions, box.volumes, 0.01, p, patch, normal, box.patch_names)


def test_state_and_time(cube):
    """advance() lands on t_end; temperature round-trips; Dirichlet values are imposed."""
    cube.set_temperature("z+", value=2.0)
    cube.temperature = np.zeros(cube.n_particles)
    cube.advance(t_end=0.0125, dt=0.005)
    assert cube.time == 0.0125
    assert cube.steps_taken == 3
    on_top = cube.positions[:, 2] == 1.0
    np.testing.assert_array_equal(cube.temperature[on_top], 2.0)
    assert np.all(cube.particle_class[on_top] == int(sh.ParticleClass.dirichlet))


def test_inspection_shapes(cube):
    """Operators come out as scipy CSR of the documented shapes."""
    cube.set_convection("all", alpha=1.0, ambient=0.0)
    n = cube.n_particles
    g, k = cube.gradient_operator()
    assert sp.issparse(g) and g.format == "csr" and g.shape == (3 * n, n)
    assert k.shape == (3 * n, n)
    a, b = cube.semi_discrete_operator()
    assert a.shape == (n, n) and b.shape == (n,)
    assert cube.plain_gradient_operator().shape == (3 * n, n)
    assert cube.flux().shape == (n, 3)
    assert cube.type_ii_interpolation().shape == (n, n)
    offsets, indices = cube.neighbours()
    np.testing.assert_array_equal(np.diff(offsets), cube.neighbour_counts)


def test_flux_sign_convention(cube):
    """A positive flux heats the body; convection to a colder ambient cools it."""
    cube.set_flux("all", q=1.0)
    cube.temperature = np.zeros(cube.n_particles)
    cube.advance(t_end=0.01, dt=0.005)
    assert cube.heat_content() > 0
    cold = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25)
    cold.set_convection("all", alpha=1.0, ambient=-1.0)
    cold.temperature = np.zeros(cold.n_particles)
    cold.advance(t_end=0.01, dt=0.005)
    assert cold.heat_content() < 0


def test_threads_give_identical_results():
    """1 and 2 OpenMP threads give bit-identical temperatures (rows are written by one thread each)."""
    out = []
    for threads in (1, 2):
        s = sh.paper_solver("R", dx=0.1, threads=threads)
        assert s.threads == threads
        s.advance(t_end=0.02, dt=1e-3)
        out.append(s.temperature.copy())
    np.testing.assert_array_equal(out[0], out[1])


def test_source_set_after_the_operators_are_built():
    """A source set after set-up takes effect exactly as one set before it: an insulated body
    with Q = 2 (rho = c = 1) warms at the rate 2 everywhere."""
    out = []
    for build_first in (True, False):
        s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.25)
        if build_first:
            s.stable_dt()
        s.set_source(q=2.0)
        s.temperature = 0.0
        s.advance(t_end=0.01, dt=1e-3)
        out.append(s.temperature.copy())
    np.testing.assert_array_equal(out[0], out[1])
    np.testing.assert_allclose(out[0], 0.02, rtol=1e-12)  # 10 steps of dt Q / (rho c), round-off only
