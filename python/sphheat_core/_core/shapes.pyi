"""
Analytic solids (Box, Cylinder, Sphere) and their combinations (|, -, &).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Box', 'Cylinder', 'Shape', 'Sphere']
class Shape:
    """
    A solid with named boundary patches: signed distance, outward normals, surface sampler.
    Combine with a | b (union), a - b (difference), a & b (intersection).
    """
    def __and__(self, arg0: Shape) -> Shape:
        ...
    def __or__(self, arg0: Shape) -> Shape:
        ...
    def __repr__(self) -> str:
        ...
    def __sub__(self, arg0: Shape) -> Shape:
        ...
    def cloud(self, dx: typing.SupportsFloat | typing.SupportsIndex, interior_depth: typing.SupportsFloat | typing.SupportsIndex = 0.5, min_spacing: typing.SupportsFloat | typing.SupportsIndex = 0.4, threads: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
        """
        The particle cloud of the solid at spacing dx.
        
        Parameters
        ----------
        dx : float
            particle spacing (length).
        interior_depth : float
            lattice nodes closer to the surface than this times dx are left out.
        min_spacing : float
            two particles closer than this times dx are an error (a sliver).
        threads : int
        
        Returns
        -------
        dict with positions (N, 3), volumes (N,), boundary_particle, boundary_patch (M,), boundary_normal (M, 3), patch_names, feature (N,: 0 face, 1 edge, 2 corner, 255 interior) and report (dict: counts, n_per_patch, n_interior, n_face, n_edge, n_corner, volume (particles), exact_volume, volume_exact, volume_error, min_spacing_over_dx, closest pair, text).
        
        Raises
        ------
        ValueError
            when dx exceeds the part, no lattice node is inside, or the part is a sliver.
        """
    def distance(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Signed distance to the surface.
        
        Parameters
        ----------
        points : (N, 3) array, length
        
        Returns
        -------
        (N,) array: < 0 inside, > 0 outside (exact for primitives, a lower bound of the distance for CSG).
        """
    def normal(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Outward unit normal of the nearest surface point.
        
        Parameters
        ----------
        points : (N, 3) array, length
        
        Returns
        -------
        (N, 3) array of unit vectors.
        """
    def renamed(self, prefix: str = '', names: collections.abc.Mapping[str, str] = {}) -> Shape:
        """
        The same solid with renamed patches.
        
        Parameters
        ----------
        prefix : str
            put in front of every name not in `names`.
        names : dict of str to str
            new names of some patches.
        
        Returns
        -------
        Shape
        
        Raises
        ------
        ValueError
            for a name that is not a patch, or names that collide.
        """
    def volume(self, resolution: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> float:
        """
        Volume of the solid (length^3): exact for primitives, an adaptive integral down to cells of side `resolution` for CSG.
        """
    @property
    def bounds(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        (lower (3,), upper (3,)): an axis-aligned box holding the solid.
        """
    @property
    def patch_names(self) -> list[str]:
        """
        Names of the patches, in id order.
        """
    @property
    def volume_is_exact(self) -> bool:
        ...
def Box(lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> Shape:
    """
    Box [lower, upper] with patches x-, x+, y-, y+, z-, z+.
    
    Parameters
    ----------
    lower, upper : (3,) arrays, length
    
    Returns
    -------
    Shape
    
    Raises
    ------
    ValueError
        unless lower < upper on every axis.
    """
def Cylinder(center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], radius: typing.SupportsFloat | typing.SupportsIndex, length: typing.SupportsFloat | typing.SupportsIndex, axis: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ...) -> Shape:
    """
    Solid cylinder with patches side, bottom (at center - length/2 axis), top.
    
    Parameters
    ----------
    center : (3,) array
        midpoint of the axis (length).
    radius, length : float (length)
    axis : (3,) array
        direction (normalised).
    
    Returns
    -------
    Shape
    
    Raises
    ------
    ValueError
        for a non-positive radius or length or a zero axis.
    """
def Sphere(center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], radius: typing.SupportsFloat | typing.SupportsIndex) -> Shape:
    """
    Solid sphere with one patch, surface.
    
    Parameters
    ----------
    center : (3,) array (length)
    radius : float (length)
    
    Returns
    -------
    Shape
    
    Raises
    ------
    ValueError
        for a non-positive radius.
    """
