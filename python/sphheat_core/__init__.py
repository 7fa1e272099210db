"""sphheat: the meshless symmetric particle method for transient heat conduction.

``rho c dT/dt = div(lambda grad T) + Q`` on particle clouds, with the boundary treatment of
Xiao, Zhang & Ping (2014). The numerics live in the C++ core (``sphheat_core._core``); this
package re-exports it and adds small pure-Python helpers.
"""

from ._core import (  # noqa: F401
    STEFAN_BOLTZMANN,
    ParticleClass,
    PatchSelector,
    Solver,
    __version__,
    default_thread_count,
    error_measures,
    exact,
    find_neighbours,
    find_neighbours_brute_force,
    have_openmp,
    kernel_derivative,
    kernel_value,
    morton_order,
    near,
    normal,
    shapes,
    surface_cloud,
    surface_patches,
)
from .paper import PROBES, paper_solver  # noqa: F401
