"""Rows of the positive scheme assembled per subset (Solver.operator_rows: the rows and a halo of
their neighbours only) against the same rows of the whole-cloud operator, bit for bit.

Truth: the whole-cloud assembly (semi_discrete_operator, positive_stencils). The subset code runs
the same stencil solve on local copies of the rows' and halo's data, so every value, column and
boundary term must be identical (not merely close): np.array_equal, no tolerance."""

import numpy as np
import pytest

import sphheat_core as sh

from cubes import cube, set_faces


def rebuild(s: sh.Solver, threads: int, support: str) -> sh.Solver:
    """The same cloud in a new solver with the given thread count and support."""
    p, patch, normal = s.boundary_membership
    return sh.Solver(s.positions, s.volumes, s.h, p, patch, normal, s.patch_names, threads=threads, support=support)


def varied_material(s: sh.Solver) -> None:
    """A per-particle, per-axis conductivity and rho c that vary in space, so that div Lambda is
    not zero and each row's scaling differs."""
    x = s.positions
    lam = np.column_stack([1.0 + 0.3 * x[:, 0], 1.2 + 0.2 * x[:, 1] ** 2, 0.8 + 0.1 * x[:, 2]])
    s.set_material(rho=1.0 + 0.1 * x[:, 1] ** 2, c=1.0, conductivity=lam)


def slabs(s: sh.Solver, k: int, axis: int = 0) -> list[np.ndarray]:
    """k slabs of about equal count along one axis (a plane cut, as a 1-D domain split makes)."""
    order = np.argsort(s.positions[:, axis], kind="stable")
    return [np.sort(part) for part in np.array_split(order, k)]


def morton_parts(s: sh.Solver, k: int) -> list[np.ndarray]:
    """k contiguous pieces of the particles ordered along a Morton curve over cells of side 2h
    (the neighbour search's grid); each piece is given in curve order, not sorted."""
    x = s.positions
    cell = np.floor((x - x.min(axis=0)) / (2.0 * s.h)).astype(np.uint64)
    code = np.zeros(len(x), dtype=np.uint64)
    for bit in range(21):
        for a in range(3):
            code |= ((cell[:, a] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + a)
    order = np.lexsort((np.arange(len(x)), code))
    return np.array_split(order, k)


def assert_rows_equal(s: sh.Solver, parts: list[np.ndarray]) -> None:
    a, b = s.semi_discrete_operator()
    w = s.positive_stencils()["weights"]
    covered = np.zeros(s.n_particles, dtype=int)
    for rows in parts:
        r = s.operator_rows(rows.tolist())
        for got, whole in ((r["a"], a), (r["weights"], w)):
            ref = whole[rows]
            ref.sort_indices()
            assert got.shape == ref.shape
            assert np.array_equal(got.indptr, ref.indptr)
            assert np.array_equal(got.indices, ref.indices)
            assert np.array_equal(got.data, ref.data)  # bit for bit: no tolerance
        # b of semi_discrete_operator includes the source, zero here.
        assert np.array_equal(r["b"], b[rows])
        assert 0 < r["halo"] < s.n_particles
        covered[rows] += 1
    assert np.all(covered == 1)


def lattice(threads, support):
    return set_faces(rebuild(sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.2), threads, support), "mixed")


def jittered(threads, support):
    s = rebuild(cube("mixed", "positive", dx=0.2, jitter=0.3), threads, support)
    varied_material(s)
    return set_faces(s, "mixed")


def sphere(threads, support):
    s = rebuild(sh.Solver.sphere(center=(0, 0, 0), radius=1.0, dx=0.2), threads, support)
    s.set_convection("all", alpha=2.0, ambient=0.5)
    varied_material(s)
    return s


def cylinder(threads, support):
    s = rebuild(sh.Solver.cylinder(center=(0, 0, 0), radius=0.6, length=1.2, dx=0.15), threads, support)
    s.set_convection("side", alpha=1.5, ambient=0.2)
    s.set_flux("top", q=1.0)
    s.set_temperature("bottom", value=0.3)
    return s


CLOUDS = {"lattice": lattice, "jittered": jittered, "sphere": sphere, "cylinder": cylinder}


@pytest.mark.parametrize("support", ["fixed", "compact"])
@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("cloud", sorted(CLOUDS))
def test_slabs_and_morton_cuts_equal_the_whole_operator(cloud, threads, support):
    s = CLOUDS[cloud](threads, support)
    assert_rows_equal(s, slabs(s, 3, axis=0))
    assert_rows_equal(s, morton_parts(s, 4))


def test_rows_in_any_order_and_single_rows():
    s = jittered(2, "fixed")
    a, _ = s.semi_discrete_operator()
    rows = np.random.default_rng(3).permutation(s.n_particles)[:50]
    r = s.operator_rows(rows.tolist())
    assert (r["a"] != a[rows]).nnz == 0
    # A single row needs only its own neighbours as halo.
    i = int(rows[0])
    one = s.operator_rows([i])
    assert one["halo"] == s.neighbour_counts[i]
    assert (one["a"] != a[[i]]).nnz == 0


def test_thread_counts_agree():
    parts = morton_parts(jittered(1, "compact"), 2)
    r1 = jittered(1, "compact").operator_rows(parts[0].tolist())
    r2 = jittered(2, "compact").operator_rows(parts[0].tolist())
    assert np.array_equal(r1["a"].data, r2["a"].data) and np.array_equal(r1["a"].indices, r2["a"].indices)


def test_bad_rows_are_refused():
    s = lattice(1, "fixed")
    with pytest.raises(ValueError, match="outside"):
        s.operator_rows([0, s.n_particles])
    with pytest.raises(ValueError, match="listed twice"):
        s.operator_rows([3, 3])
    with pytest.raises(ValueError, match="no rows"):
        s.operator_rows([])
    paper = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, scheme="paper")
    with pytest.raises(ValueError, match="positive"):
        paper.operator_rows([0])
