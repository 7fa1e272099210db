"""The same solid by two routes: a sphere from a triangulated STL (Solver.from_surface) against the
analytic sphere (Solver.sphere). The clouds differ (a Poisson-disk sampling of 1280 / 5120 facets
against the analytic sampler), so the fields are compared where both have a particle, the centre,
and each against the exact radial series (test_surface.sphere_exact, derived and checked there).

Measured (case: r = 1, rho = c = lambda = 1, T0 = 1, convection alpha = 1 to 0, Bi = 1, t = 0.2,
positive scheme with the fixed 2h support, pinned here because these are its figures,
dt = min(0.9 stable_dt, 0.002)):

| dx | route | N | Re1 | T(0) | T(0) exact |
|---|---|---|---|---|---|
| 0.2 | STL (icosphere level 3) | 680 | 0.840 % | 0.781827 | 0.772312 |
| 0.2 | Solver.sphere | 752 | 1.084 % | 0.783307 | 0.772312 |
| 0.1 | STL (icosphere level 4) | 4862 | 0.161 % | 0.774706 | 0.772312 |
| 0.1 | Solver.sphere | 5146 | 0.200 % | 0.775106 | 0.772312 |

The routes differ at the centre by 1.5e-3 at dx = 0.2 and 4.0e-4 at dx = 0.1 (a factor 3.7,
about dx^1.9): less than either route's own error there, and falling with it.

With the default compact supports (not asserted here) the STL route is more accurate: T(0) error
9.7e-4 / 5.0e-5 (STL) and 2.4e-3 / 3.7e-4 (Solver.sphere) at dx = 0.2 / 0.1, Re1 0.12 % / 0.057 %
at dx = 0.1, and the routes' gap 1.4e-3 / 3.2e-4, below the larger of the two errors only.
"""
import numpy as np
import pytest

import sphheat_core as sh

from heat_sink.surface_tools import icosphere, write_stl_binary
from test_surface import sphere_exact


def centre_and_re1(s, t=0.2):
    s.set_convection("all", 1.0, 0.0)
    s.temperature = 1.0
    s.advance(t, min(0.9 * s.stable_dt(), 0.002))
    r = np.linalg.norm(s.positions, axis=1)
    c = int(np.argmin(r))
    assert r[c] < 1e-12  # both clouds have a particle at the centre
    return s.temperature[c], sh.error_measures(s.temperature, sphere_exact(r, t))[0]


@pytest.fixture(scope="module")
def routes(tmp_path_factory):
    out = {}
    for dx, level in ((0.2, 3), (0.1, 4)):
        path = tmp_path_factory.mktemp("sphere") / "s.stl"
        v, f = icosphere(1.0, level)
        write_stl_binary(path, v[f])
        out[dx] = (centre_and_re1(sh.Solver.from_surface(str(path), dx, support="fixed")),
                   centre_and_re1(sh.Solver.sphere((0, 0, 0), 1.0, dx, support="fixed")))
    return out


def test_sphere_from_stl_agrees_with_solver_sphere(routes):
    exact = sphere_exact(np.array([0.0]), 0.2)[0]
    gap = {dx: abs(a[0] - b[0]) for dx, (a, b) in routes.items()}
    for dx, (a, b) in routes.items():
        # The routes agree to within the discretisation error of either.
        assert gap[dx] < min(abs(a[0] - exact), abs(b[0] - exact)), (dx, gap[dx])
    # 1.5x the measured gaps (1.5e-3, 4.0e-4) and Re1 (0.161 %, 0.200 % at dx = 0.1).
    assert gap[0.2] < 1.5 * 1.5e-3 and gap[0.1] < 1.5 * 4.0e-4
    assert gap[0.2] / gap[0.1] > 2.5  # falls like the discretisation error (measured 3.7)
    (stl, sphere) = routes[0.1]
    assert stl[1] < 1.5 * 1.61e-3 and sphere[1] < 1.5 * 2.0e-3
