"""
Exact solutions of the paper's cube ``[-1, 1]^3`` with ``rho = c = lambda = 1`` and ``T(0) = 1``.

Each series is summed until its terms fall below 1e-17; at ``t = 0`` the solutions return 1.
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['case_n', 'case_r', 'convection_roots', 'convection_slab', 'flux_slab']
def case_n(positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"], t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Exact temperature of the paper's case N: a unit flux into every face.
    
    ``T = 1 + u(x) + u(y) + u(z)`` (see ``flux_slab``).
    
    Parameters
    ----------
    positions : numpy.ndarray, shape (N, 3)
        Points in ``[-1, 1]^3``, m.
    t : float
        Time, s (>= 0).
    
    Returns
    -------
    numpy.ndarray, shape (N,)
        Temperatures, K.
    """
def case_r(positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"], t: typing.SupportsFloat | typing.SupportsIndex, biot: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Exact temperature of the paper's case R: convection ``alpha = 1``, ``Ta = 0`` on every face.
    
    ``T = theta(x) theta(y) theta(z)`` (see ``convection_slab``).
    
    Parameters
    ----------
    positions : numpy.ndarray, shape (N, 3)
        Points in ``[-1, 1]^3``, m.
    t : float
        Time, s (>= 0).
    biot : float, optional
        Biot number ``alpha / lambda`` (default 1).
    
    Returns
    -------
    numpy.ndarray, shape (N,)
        Temperatures, K.
    """
def convection_roots(biot: typing.SupportsFloat | typing.SupportsIndex, count: typing.SupportsInt | typing.SupportsIndex) -> list[float]:
    """
    The first positive roots of ``mu tan mu = biot``.
    
    Parameters
    ----------
    biot : float
        Biot number ``alpha L / lambda`` (> 0).
    count : int
        How many roots.
    
    Returns
    -------
    list of float, length count
        ``mu_n`` in ``(n pi, n pi + pi/2)``, to machine precision.
    """
def convection_slab(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], t: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], biot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 1.0) -> typing.Any:
    """
    The slab ``|x| <= 1`` cooling from 1 into an ambient 0 through both faces.
    
    ``theta(x, t) = sum_n C_n exp(-mu_n^2 t) cos(mu_n x)`` with ``C_n = 4 sin mu_n / (2 mu_n + sin 2 mu_n)``.
    
    Parameters
    ----------
    x : float or numpy.ndarray
        Position, m (|x| <= 1).
    t : float or numpy.ndarray
        Time, s (>= 0). ``x`` and ``t`` broadcast together.
    biot : float, optional
        Biot number (default 1, the paper's case R).
    
    Returns
    -------
    float or numpy.ndarray
        ``theta``, dimensionless, of the broadcast shape.
    """
def flux_slab(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], t: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    The slab ``|x| <= 1`` heated from 0 by a unit flux into both faces.
    
    ``u(x, t) = t + (3 x^2 - 1)/6 - (2/pi^2) sum_n (-1)^n/n^2 exp(-n^2 pi^2 t) cos(n pi x)``.
    
    Parameters
    ----------
    x, t : float or numpy.ndarray
        Position (m) and time (s, >= 0); they broadcast together.
    
    Returns
    -------
    float or numpy.ndarray
        ``u``, K, of the broadcast shape.
    """
