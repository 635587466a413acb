"""Exact geodesics, geodesic Voronoi diagrams and intrinsic CVT remeshing on NumPy arrays.

Meshes are ``(V, F)`` pairs: ``V`` a float32/float64 ``(n, 3)`` array of vertex positions,
``F`` an int32/int64 ``(m, 3)`` array of counter-clockwise vertex indices. Surface points
are vertex ids or ``(faces, barycentric)`` pairs of shapes ``(k,)`` and ``(k, 3)``.

>>> import icvt
>>> V, F = icvt.read_mesh("fixtures/spring.obj")
>>> V2, F2, report = icvt.remesh(V, F, n_sites=600)
>>> report["stop_reason"]
'energy plateau'
"""

import os
from typing import Any, Literal, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "read_mesh",
    "write_mesh",
    "inspect",
    "quality",
    "geodesic_distance",
    "voronoi",
    "remesh",
    "GeodesicSolver",
    "IcvtError",
    "ArrayError",
    "MeshFileError",
    "PointError",
    "MeshError",
    "EmptyMeshError",
    "IndexOutOfRangeError",
    "RepeatedIndexError",
    "DuplicateFaceError",
    "NonManifoldEdgeError",
    "NonManifoldVertexError",
    "InconsistentOrientationError",
    "NonFiniteCoordinateError",
    "ZeroAreaFaceError",
    "ComputationError",
    "__version__",
]

_FloatArray = npt.NDArray[np.float64]
_IntArray = npt.NDArray[np.int64]
_ArrayLike = npt.ArrayLike
_Points = Tuple[_ArrayLike, _ArrayLike]
_Point = Union[int, Tuple[int, Sequence[float]]]

class IcvtError(ValueError):
    """Base class of the errors icvt raises for bad input."""

class ArrayError(IcvtError):
    """An input array of the wrong dtype, shape or values."""

class MeshFileError(IcvtError):
    """A mesh file that cannot be read; ``kind`` names the problem."""

    kind: str

class PointError(IcvtError):
    """A surface point that is not on the mesh."""

class MeshError(IcvtError):
    """Not a valid manifold triangle mesh; ``problems`` lists every problem found."""

    problems: list[dict[str, Any]]

class EmptyMeshError(MeshError): ...
class IndexOutOfRangeError(MeshError): ...
class RepeatedIndexError(MeshError): ...
class DuplicateFaceError(MeshError): ...
class NonManifoldEdgeError(MeshError): ...
class NonManifoldVertexError(MeshError): ...
class InconsistentOrientationError(MeshError): ...
class NonFiniteCoordinateError(MeshError): ...
class ZeroAreaFaceError(MeshError): ...

class ComputationError(RuntimeError):
    """A computation that failed on valid input (please report it)."""

def read_mesh(path: Union[str, os.PathLike[str]]) -> Tuple[_FloatArray, _IntArray]:
    """A mesh file (OBJ, OFF, PLY, STL, glTF/GLB) as ``(V, F)``, as stored (not validated).

    >>> V, F = icvt.read_mesh("fixtures/spring.obj")
    >>> V.shape[1], F.shape[1]
    (3, 3)
    """

def write_mesh(path: Union[str, os.PathLike[str]], V: _ArrayLike, F: _ArrayLike) -> None:
    """Writes OBJ, PLY or glTF/GLB (by the extension), atomically."""

def inspect(V: _ArrayLike, F: _ArrayLike) -> dict[str, Any]:
    """The topology report of ``icvt info --json``: counts, components, boundary loops,
    Euler characteristic, genus, manifold, problems.

    >>> icvt.inspect(V, F)["genus"]
    0
    """

def quality(V: _ArrayLike, F: _ArrayLike) -> dict[str, Any]:
    """Triangle quality as ``icvt quality`` measures it: ``q_min``, ``q_avg`` (Q with p the
    half-perimeter), ``angle_min_deg``, ``angle_avg_deg``, ``pct_angle_below_30``,
    ``irregular_vertices``, ``triangles``."""

def geodesic_distance(V: _ArrayLike, F: _ArrayLike, sources: _ArrayLike) -> _FloatArray:
    """Exact geodesic distance from every vertex to the nearest of the source vertex ids.

    >>> d = icvt.geodesic_distance(V, F, [0])
    >>> float(d[0])
    0.0
    """

@final
class GeodesicSolver:
    """Exact geodesics on one mesh (ICH window propagation); the mesh is validated and the
    solver's tables are built once, then reused by every query. One solver serves one
    thread at a time (a call while another thread's call runs raises ``RuntimeError``);
    give each thread its own.

    >>> solver = icvt.GeodesicSolver(V, F)
    >>> dist, nearest = solver.distance(vertices=[0, 10])
    """

    def __new__(cls, V: _ArrayLike, F: _ArrayLike) -> GeodesicSolver: ...
    def distance(
        self, vertices: Optional[_ArrayLike] = None, points: Optional[_Points] = None
    ) -> Tuple[_FloatArray, _IntArray]:
        """Per vertex: the exact distance to the nearest source (``inf`` if none is
        reachable) and that source's index (``-1``); sources are ``vertices`` then
        ``points``."""
    def distance_at(self, points: _Points) -> Tuple[_FloatArray, _IntArray]:
        """The exact distance at surface points to the last ``distance`` call's sources,
        and the nearest source. ``RuntimeError`` before any ``distance`` call."""
    def path(self, source: _Point, target: _Point) -> _FloatArray:
        """The exact geodesic from ``source`` to ``target`` as an ``(m, 3)`` polyline."""
    def log_map(self, point: _Point, radius: float) -> Tuple[_IntArray, _FloatArray]:
        """The vertices within geodesic distance ``radius`` of ``point`` (``inf``: all) and
        their ``(k, 2)`` exact log-map coordinates."""

def voronoi(
    V: _ArrayLike,
    F: _ArrayLike,
    sites: Optional[_Points] = None,
    n_sites: Optional[int] = None,
    seed: int = 0,
) -> Tuple[_IntArray, _FloatArray, Tuple[_FloatArray, _IntArray], list[str]]:
    """The exact geodesic Voronoi diagram: per vertex its cell (``-1`` unreached), per
    cell its area, the dual triangulation ``(site positions, triangles)``, its problems."""

def remesh(
    V: _ArrayLike,
    F: _ArrayLike,
    n_sites: Optional[int] = None,
    sites: Optional[_Points] = None,
    edge_length: Optional[float] = None,
    method: Literal["lbfgs", "lloyd", "both"] = "lbfgs",
    seed: int = 0,
    max_iter: Optional[int] = None,
    tol: Optional[float] = None,
    density: Union[None, _ArrayLike, str] = None,
    fix_topology: bool = False,
    threads: Optional[int] = None,
    progress: bool = False,
    boundary: Literal["keep", "free"] = "keep",
    creases: Optional[float] = None,
) -> Tuple[_FloatArray, _IntArray, dict[str, Any]]:
    """The remesh ``icvt remesh`` makes, with its defaults: ``(V2, F2, report)``, ``V2`` the
    final sites' positions, ``F2`` the dual triangles, ``report`` the run (sites, energy,
    gradient, timings per iteration, stop reason, quality, dual, ``duplicates_merged`` as
    ``{index, same_as}`` dicts; with ``method="both"`` the L-BFGS run's). ``density`` is
    an array of one value per vertex, ``"curvature"`` or ``"curvature:EXP"``. On an open
    surface ``boundary="keep"`` keeps the boundary loops as ``icvt remesh --boundary`` does
    (``report["boundary"]`` says what was placed; a warning and a free run when the loops
    would take every site), ``"free"`` lets every site move. ``creases=ANGLE`` (degrees,
    strictly between 0 and 180) keeps the edges whose dihedral angle exceeds it as edge
    chains of the output, as ``icvt remesh --creases ANGLE`` does (``report["creases"]``:
    ``angle_deg``, ``edges``, ``curves``, ``corners``, ``sites``; ``None`` when off, the
    default). Ctrl-C stops it with ``KeyboardInterrupt``.

    >>> V2, F2, r = icvt.remesh(V, F, n_sites=600)
    >>> r["quality"]["q_avg"] > 0.9
    True
    """
