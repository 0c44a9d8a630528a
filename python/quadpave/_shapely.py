"""shapely polygons → boundary loops (shapely is optional: imported only when used)."""

from __future__ import annotations

import sys
from typing import Any, List, Tuple

import numpy as np

from ._errors import InvalidDomainError


def is_shapely(obj: Any) -> bool:
    """Whether `obj` is a shapely geometry, without importing shapely if it is not loaded."""
    if "shapely" not in sys.modules:
        return False
    from shapely.geometry.base import BaseGeometry

    return isinstance(obj, BaseGeometry)


def _ring(ring: Any, where: str) -> np.ndarray:
    """A shapely ring's vertices without the closing repeat and without exact consecutive
    duplicates (zero-length edges carry no geometry)."""
    a = np.asarray(ring.coords, dtype=np.float64)[:, :2]
    if len(a) and np.array_equal(a[0], a[-1]):
        a = a[:-1]
    if len(a) > 1:
        keep = np.any(a != np.roll(a, 1, axis=0), axis=1)
        a = a[keep]
    if len(a) < 3:
        raise InvalidDomainError(f"{where} has fewer than 3 distinct vertices")
    return np.ascontiguousarray(a)


def polygon_loops(polygon: Any, hole_base: int = 0, where: str = "polygon") -> List[np.ndarray]:
    """Loops (exterior, then interiors) of a shapely ``Polygon``."""
    from shapely.geometry import Polygon

    if not isinstance(polygon, Polygon):
        raise InvalidDomainError(
            f"expected a shapely Polygon, got {type(polygon).__name__}"
            + (" (mesh a MultiPolygon with quadpave.mesh)" if polygon.geom_type == "MultiPolygon" else "")
        )
    if polygon.is_empty:
        raise InvalidDomainError(f"{where} is empty")
    loops = [_ring(polygon.exterior, f"{where} exterior")]
    loops += [_ring(r, f"{where} interior {i}") for i, r in enumerate(polygon.interiors)]
    return loops


def shapely_parts(geom: Any) -> List[Tuple[List[np.ndarray], List[str]]]:
    """(loops, per-loop tags) of each part of a Polygon or MultiPolygon. Exteriors are
    tagged ``outer``; holes ``hole1``, ``hole2``, ... numbered across all parts, so that
    every hole keeps its own name in the merged mesh."""
    kind = geom.geom_type
    if kind == "Polygon":
        polys = [geom]
    elif kind == "MultiPolygon":
        polys = list(geom.geoms)
    else:
        raise InvalidDomainError(f"cannot mesh a shapely {kind}: expected a Polygon or MultiPolygon")
    if not polys:
        raise InvalidDomainError("the MultiPolygon is empty")
    parts = []
    holes = 0
    for k, p in enumerate(polys):
        where = "polygon" if len(polys) == 1 else f"polygon {k} of the MultiPolygon"
        loops = polygon_loops(p, where=where)
        tags = ["outer"] + [f"hole{holes + i}" for i in range(1, len(loops))]
        holes += len(loops) - 1
        parts.append((loops, tags))
    return parts
