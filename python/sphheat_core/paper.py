"""The paper's benchmark cube (Xiao, Zhang & Ping 2014, section 3)."""

from __future__ import annotations

import numpy as np

from ._core import Solver

#: Probe points A, B, C of the paper.
PROBES = {"A": (0.0, 0.0, 0.0), "B": (0.5, 0.5, 0.5), "C": (1.0, 1.0, 1.0)}


def paper_solver(case: str, dx: float = 0.05, h_over_dx: float | None = None, type_ii: str = "known",
                 threads: int = 0, volumes: str = "uniform", scheme: str = "positive",
                 damping: float = 0.005, support: str = "compact") -> Solver:
    """Build the paper's cube ``[-1, 1]^3`` with ``rho = c = lambda = 1`` and ``T(0) = 1``.

    Parameters
    ----------
    case
        ``"R"``: convection ``alpha = 1``, ``Ta = 0`` on every face (exact solution
        ``exact.case_r``); ``"N"``: flux ``q = 1`` into every face (``exact.case_n``).
    dx
        Lattice spacing; the paper's is 0.05 (68,921 particles).
    h_over_dx
        Smoothing length in units of ``dx``; None (the default) takes ``Solver.box``'s default:
        1.0 for the positive scheme on compact supports, the paper's 1.5 for ``"fixed"`` supports
        and the paper and damped schemes.
    type_ii
        Neighbours of edge and corner particles: ``"known"`` (the paper's) or ``"all"``.
    threads
        OpenMP threads; 0 takes ``OMP_NUM_THREADS`` or 2.
    volumes
        ``"uniform"`` (``dx^3`` each, the paper's) or ``"trapezoid"``.
    scheme, damping
        ``"positive"`` (the default: non-negative quadratic-exact stencils, no growing modes),
        ``"paper"`` (faithful) or ``"damped"`` (with the hyperviscosity ``damping``); see the
        manual's method pages.
    support
        The positive scheme's stencil support: ``"compact"`` (the default, as in ``Solver``) or
        ``"fixed"`` (every stencil over ``2h``).

    Returns
    -------
    Solver
        The cube with its conditions set and ``T = 1`` at time 0, ready to ``advance``.

    Raises
    ------
    ValueError
        For a case other than ``"R"`` or ``"N"``, or a bad option (from ``Solver.box``).

    Examples
    --------
    >>> from sphheat_core import paper_solver
    >>> s = paper_solver("R", dx=0.2)
    >>> s.n_particles, s.scheme
    (1331, 'positive')
    """
    s = Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, h_over_dx=h_over_dx,
                   type_ii=type_ii, threads=threads, volumes=volumes,
                   scheme=scheme, damping=damping, support=support)
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    if case == "R":
        s.set_convection("all", alpha=1.0, ambient=0.0)
    elif case == "N":
        s.set_flux("all", q=1.0)
    else:
        raise ValueError(f"unknown paper case {case!r}; choose 'R' or 'N'")
    s.temperature = np.ones(s.n_particles)
    return s


def nearest_particle(positions: np.ndarray, point: tuple[float, float, float]) -> int:
    """Index of the particle nearest to ``point``.

    Parameters
    ----------
    positions
        Particle positions, shape (N, 3), m.
    point
        The point, m.

    Returns
    -------
    int
        The index of the nearest particle (the first of equals).
    """
    return int(np.argmin(np.sum((positions - np.asarray(point, float)) ** 2, axis=1)))
