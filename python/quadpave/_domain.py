"""Meshing domains: :class:`Domain` (boundary nodes with tags) and how every supported input
kind becomes one."""

from __future__ import annotations

import math
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _quadpave
from ._errors import InvalidDomainError

__all__ = ["Domain", "as_domains"]


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _loop_array(loop: Any, where: str) -> np.ndarray:
    """One loop as a C-contiguous (n, 2) float64 array (a z column of zeros is dropped)."""
    try:
        a = np.asarray(loop, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InvalidDomainError(f"{where}: not an (n, 2) array of coordinates ({e})") from None
    if a.ndim == 2 and a.shape[1] == 3:
        if np.any(a[:, 2] != a[0, 2]):
            raise InvalidDomainError(
                f"{where}: the points have different z values; quadpave meshes plane domains"
            )
        a = a[:, :2]
    if a.ndim != 2 or a.shape[1] != 2:
        raise InvalidDomainError(
            f"{where}: expected an (n, 2) array of x, y coordinates, got shape {a.shape}"
        )
    return np.ascontiguousarray(a)


def _split_loops(obj: Any) -> List[np.ndarray]:
    """A single (n, 2) loop or a sequence of loops (outer first) → list of arrays."""
    if isinstance(obj, np.ndarray):
        if obj.ndim == 2:
            return [_loop_array(obj, "loop 0")]
        if obj.ndim == 3:
            return [_loop_array(l, f"loop {i}") for i, l in enumerate(obj)]
        raise InvalidDomainError(
            f"expected an (n, 2) array or a list of (n, 2) arrays, got shape {obj.shape}"
        )
    seq = list(obj)
    if not seq:
        raise InvalidDomainError("no boundary loops given")
    first = seq[0]
    # A loop's first element is a coordinate pair (numbers); a list of loops' is a loop.
    if np.ndim(first) == 1 and len(first) in (2, 3) and all(
        isinstance(v, (int, float, np.integer, np.floating)) for v in first
    ):
        return [_loop_array(seq, "loop 0")]
    return [_loop_array(l, f"loop {i}") for i, l in enumerate(seq)]


def _per_edge_tags(
    arrays: Sequence[np.ndarray],
    tags: Optional[Sequence[str]],
    edge_tags: Optional[Sequence[Sequence[Any]]],
) -> Tuple[List[np.ndarray], List[str]]:
    """(edge tag id arrays, tag names) from per-loop names or per-edge names/ids."""
    n = len(arrays)
    if edge_tags is not None:
        if len(edge_tags) != n:
            raise InvalidDomainError(f"{n} loops but {len(edge_tags)} entries in edge_tags")
        names: List[str] = list(tags) if tags is not None else []
        ids = []
        for li, (pts, et) in enumerate(zip(arrays, edge_tags)):
            et = list(et) if not isinstance(et, np.ndarray) else et
            if len(et) != len(pts):
                raise InvalidDomainError(
                    f"loop {li}: {len(pts)} points but {len(et)} edge tags "
                    "(one per edge; edge i joins point i to point i+1)"
                )
            if isinstance(et, np.ndarray) and np.issubdtype(et.dtype, np.integer):
                ids.append(np.asarray(et, dtype=np.int64))
                continue
            row = np.empty(len(et), dtype=np.int64)
            for i, t in enumerate(et):
                if isinstance(t, (int, np.integer)):
                    row[i] = int(t)
                    continue
                if not isinstance(t, str):
                    raise InvalidDomainError(
                        f"loop {li}, edge {i}: a tag must be a name (str) or an index, got {t!r}"
                    )
                if t not in names:
                    names.append(t)
                row[i] = names.index(t)
            ids.append(row)
        return ids, names
    if tags is None:
        tags = ["outer"] + [f"hole{i}" for i in range(1, n)]
    tags = list(tags)
    if len(tags) != n:
        raise InvalidDomainError(f"{n} loops but {len(tags)} loop tags")
    names = []
    ids = []
    for pts, t in zip(arrays, tags):
        if not isinstance(t, str):
            raise InvalidDomainError(f"a loop tag must be a str, got {t!r}")
        if t not in names:
            names.append(t)
        ids.append(np.full(len(pts), names.index(t), dtype=np.int64))
    return ids, names


class Domain:
    """A meshing domain: closed boundary loops of nodes that the mesh keeps exactly, with a
    tag (boundary name) on every edge.

    Loop 0 is the outer boundary, the others are holes. Orientation is fixed on
    construction (outer counter-clockwise, holes clockwise), so the domain is on the left
    of every edge; edge ``i`` of a loop joins point ``i`` to point ``i + 1`` (the last to the
    first, which is not repeated).

    Parameters
    ----------
    loops:
        ``(n, 2)`` arrays of boundary nodes, outer loop first (or a single array).
    tags:
        Name of each loop's edges (default ``outer``, ``hole1``, ``hole2``, ...). With
        ``edge_tags``, the tag-name table the integer ids index.
    edge_tags:
        Per loop, the tag of every edge: names (str) or ids into ``tags``.
    region:
        Name of the meshed region (physical surface in Gmsh output).
    name:
        Name of the domain (used in messages).
    validate:
        Check the domain now (crossing or touching edges, holes outside, odd node count,
        ...), raising :class:`InvalidDomainError` with the location.
    """

    __slots__ = ("_loops", "_edge_tags", "_tags", "_region", "_name")

    def __init__(
        self,
        loops: Any,
        *,
        tags: Optional[Sequence[str]] = None,
        edge_tags: Optional[Sequence[Sequence[Any]]] = None,
        region: str = "domain",
        name: str = "",
        validate: bool = True,
    ) -> None:
        arrays = _split_loops(loops)
        ids, names = _per_edge_tags(arrays, tags, edge_tags)
        d = _quadpave.normalize_domain(
            {"loops": arrays, "edge_tags": ids, "tags": names, "region": str(region), "name": str(name)},
            validate,
        )
        self._set(d)

    # -- construction ---------------------------------------------------------------------

    def _set(self, d: Mapping[str, Any]) -> None:
        self._loops = [_readonly(a) for a in d["loops"]]
        self._edge_tags = [_readonly(a) for a in d["edge_tags"]]
        self._tags = list(d["tags"])
        self._region = d["region"]
        # Messages name the domain; a nameless one would read "paving of ''".
        self._name = d["name"] or "domain"

    @classmethod
    def _from_dict(cls, d: Mapping[str, Any]) -> "Domain":
        self = cls.__new__(cls)
        self._set(d)
        return self

    def _as_dict(self) -> Dict[str, Any]:
        return {
            "loops": self._loops,
            "edge_tags": self._edge_tags,
            "tags": self._tags,
            "region": self._region,
            "name": self._name,
        }

    @classmethod
    def from_loops(
        cls,
        loops: Any,
        tags: Optional[Sequence[str]] = None,
        *,
        region: str = "domain",
        name: str = "",
        validate: bool = True,
    ) -> "Domain":
        """A domain from boundary-node loops (outer first), one tag per loop."""
        return cls(loops, tags=tags, region=region, name=name, validate=validate)

    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"], *, validate: bool = True) -> "Domain":
        """Read a domain from any input file quadpave reads: geometry (``.toml``, ``.json``),
        boundary nodes (``.json``), Triangle ``.poly``, Gmsh 1D ``.msh``."""
        return cls._from_dict(_quadpave.read_domain(os.fspath(path), validate))

    @classmethod
    def from_geometry(cls, geometry: Any, *, validate: bool = True) -> "Domain":
        """Discretize a :class:`quadpave.Geometry` (curves with sizes and tags), a geometry
        dict in the geometry-file schema, or the text of a geometry file (JSON or TOML)."""
        from ._geometry import Geometry, parse_geometry

        if isinstance(geometry, Geometry):
            d = geometry._discretize()
        else:
            d = parse_geometry(geometry)
        return cls._from_dict(_quadpave.normalize_domain(d, validate))

    @classmethod
    def from_shapely(
        cls,
        polygon: Any,
        size: Optional[float] = None,
        *,
        tags: Optional[Sequence[str]] = None,
        region: str = "domain",
        name: str = "",
    ) -> "Domain":
        """A domain from a shapely ``Polygon`` (holes kept): its vertices become boundary
        nodes, exactly. With ``size``, longer edges are also split into pieces of about
        that length (vertices still kept). For a ``MultiPolygon`` use :func:`quadpave.mesh`
        (one domain per part)."""
        from ._shapely import polygon_loops

        loops = polygon_loops(polygon)
        d = cls(loops, tags=tags, region=region, name=name, validate=size is None)
        return d.subdivide(size) if size is not None else d

    # -- properties -----------------------------------------------------------------------

    @property
    def loops(self) -> List[np.ndarray]:
        """Boundary loops as read-only ``(n, 2)`` float64 arrays, outer first (CCW), then
        holes (CW)."""
        return list(self._loops)

    @property
    def edge_tags(self) -> List[np.ndarray]:
        """Per loop, the tag id of every edge (index into :attr:`tags`)."""
        return list(self._edge_tags)

    @property
    def tags(self) -> List[str]:
        """Tag names (boundary names); edge tag ids index this list."""
        return list(self._tags)

    @property
    def region(self) -> str:
        return str(self._region)

    @property
    def name(self) -> str:
        return self._name

    @property
    def node_count(self) -> int:
        """Number of boundary nodes (= boundary edges)."""
        return int(sum(len(l) for l in self._loops))

    @property
    def area(self) -> float:
        """Area enclosed (outer minus holes)."""
        total = 0.0
        for l in self._loops:
            x, y = l[:, 0], l[:, 1]
            total += 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
        return total

    @property
    def bounds(self) -> Tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the outer loop."""
        o = self._loops[0]
        return (float(o[:, 0].min()), float(o[:, 1].min()), float(o[:, 0].max()), float(o[:, 1].max()))

    def boundary_points(self) -> np.ndarray:
        """All boundary nodes in loop order: the first nodes of every mesh of this domain."""
        return np.concatenate(self._loops) if self._loops else np.empty((0, 2))

    # -- operations -----------------------------------------------------------------------

    def validate(self) -> "Domain":
        """Check the domain; raises :class:`InvalidDomainError` naming the loop, edge and
        coordinate at fault. Returns the domain."""
        _quadpave.normalize_domain(self._as_dict(), True)
        return self

    def subdivide(self, size: float) -> "Domain":
        """A new domain whose edges longer than ``size`` are split evenly into pieces of at
        most ``size``; every node is kept, and each piece keeps its edge's tag. If the node
        count comes out odd (no all-quad mesh exists then), the edge with the longest pieces
        gets one piece more."""
        size = float(size)
        if not (math.isfinite(size) and size > 0):
            raise InvalidDomainError(f"size must be a positive number, got {size}")
        counts = []
        for l in self._loops:
            seg = np.linalg.norm(np.roll(l, -1, axis=0) - l, axis=1)
            counts.append(np.maximum(1, np.ceil(seg / size - 1e-9)).astype(np.int64))
        if sum(int(c.sum()) for c in counts) % 2 == 1:
            best, where = -1.0, (0, 0)
            for li, (l, c) in enumerate(zip(self._loops, counts)):
                seg = np.linalg.norm(np.roll(l, -1, axis=0) - l, axis=1) / c
                i = int(np.argmax(seg))
                if seg[i] > best:
                    best, where = float(seg[i]), (li, i)
            counts[where[0]][where[1]] += 1
        loops, tags = [], []
        for l, c, t in zip(self._loops, counts, self._edge_tags):
            nxt = np.roll(l, -1, axis=0)
            start = np.repeat(l, c, axis=0)
            step = np.repeat((nxt - l) / c[:, None], c, axis=0)
            # k-th piece of each edge: 0, 1, ..., c-1 (k = 0 is the original node, exact).
            k = np.arange(int(c.sum())) - np.repeat(np.cumsum(c) - c, c)
            pts = start + step * k[:, None]
            loops.append(pts)
            tags.append(np.repeat(t, c))
        d = _quadpave.normalize_domain(
            {"loops": loops, "edge_tags": tags, "tags": self._tags, "region": self._region, "name": self._name},
            True,
        )
        return Domain._from_dict(d)

    def to_shapely(self) -> Any:
        """The domain as a shapely ``Polygon``."""
        from shapely.geometry import Polygon

        return Polygon(self._loops[0], [l for l in self._loops[1:]])

    def plot(self, ax: Any = None, **kwargs: Any) -> Any:
        """Draw the boundary, coloured by tag, with matplotlib; returns the axes."""
        from ._plot import plot_boundary

        return plot_boundary(self, ax=ax, **kwargs)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Domain):
            return NotImplemented
        return (
            self._tags == other._tags
            and self._region == other._region
            and len(self._loops) == len(other._loops)
            and all(np.array_equal(a, b) for a, b in zip(self._loops, other._loops))
            and all(np.array_equal(a, b) for a, b in zip(self._edge_tags, other._edge_tags))
        )

    __hash__ = None  # type: ignore[assignment]

    def __getstate__(self) -> Dict[str, Any]:
        return self._as_dict()

    def __setstate__(self, state: Mapping[str, Any]) -> None:
        self._set(state)

    def __repr__(self) -> str:
        name = f"{self._name!r}, " if self._name else ""
        return (
            f"Domain({name}{len(self._loops)} loop(s), {self.node_count} boundary nodes, "
            f"tags={self._tags})"
        )


DomainLike = Any


def _is_pathlike(obj: Any) -> bool:
    return isinstance(obj, (str, os.PathLike))


def as_domains(obj: DomainLike, size: Optional[float] = None) -> List[Domain]:
    """Every accepted input of :func:`quadpave.mesh` as a list of domains (one per part:
    a MultiPolygon has several). With ``size``, validation waits until the edges are
    subdivided (subdividing may fix an odd node count)."""
    from ._geometry import Geometry
    from ._shapely import is_shapely, shapely_parts

    check = size is None

    def refine(d: Domain) -> Domain:
        return d if size is None else d.subdivide(size)

    if isinstance(obj, Domain):
        return [refine(obj)]
    # For curves, `size` is the default edge length (an explicit argument wins).
    if isinstance(obj, Geometry):
        return [Domain.from_geometry(obj if size is None else obj.copy(size=size))]
    if isinstance(obj, dict):
        return [Domain.from_geometry(obj if size is None else {**obj, "size": float(size)})]
    if _is_pathlike(obj):
        return [refine(Domain.from_file(obj, validate=check))]
    if is_shapely(obj):
        return [refine(Domain(loops, tags=tags, validate=check)) for loops, tags in shapely_parts(obj)]
    if isinstance(obj, (list, tuple)) and obj and all(isinstance(o, Domain) for o in obj):
        return [refine(d) for d in obj]
    if isinstance(obj, (np.ndarray, list, tuple)):
        return [refine(Domain(obj, validate=check))]
    raise TypeError(
        "quadpave.mesh: domain must be a quadpave.Domain or Geometry, a path to an input file, "
        "a shapely Polygon/MultiPolygon, or an (n, 2) array / list of (n, 2) arrays of "
        f"boundary nodes; got {type(obj).__name__}"
    )
