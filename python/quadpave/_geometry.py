"""Geometry builders: domains described by curves (lines, arcs, circles, polylines,
splines) with sizes and tags, discretized by the same Rust code that reads geometry files.

Example::

    import quadpave as qp
    g = qp.Geometry(size=0.25)
    (g.loop(tag="wall")
       .line((0, 0), (4, 0), tag="inlet")
       .line_to((4, 2))
       .arc((0, 2), through=(2, 3), tag="top")
       .close(n=5))
    g.circle((2, 1), 0.5, size=0.1, tag="cylinder")
    mesh = qp.mesh(g)
"""

from __future__ import annotations

import copy as _copy
import json
import os
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Sequence, Tuple

from . import _quadpave
from ._errors import InvalidDomainError

if TYPE_CHECKING:  # pragma: no cover
    from ._domain import Domain

__all__ = ["Geometry", "Loop", "parse_geometry"]

XY = Tuple[float, float]

_SIZING_KEYS = ("size", "n", "size_start", "size_end", "ratio")


def _xy(p: Any, what: str) -> List[float]:
    try:
        x, y = (float(v) for v in p)
    except (TypeError, ValueError):
        raise InvalidDomainError(f"{what}: expected a point (x, y), got {p!r}") from None
    return [x, y]


def _curve(kind: str, tag: Optional[str], sizing: Dict[str, Any], **fields: Any) -> Dict[str, Any]:
    unknown = set(sizing) - set(_SIZING_KEYS)
    if unknown:
        raise TypeError(
            f"{kind}: unknown sizing option(s) {sorted(unknown)} (expected {', '.join(_SIZING_KEYS)})"
        )
    c: Dict[str, Any] = {"kind": kind, "tag": tag}
    c.update(fields)
    for k in _SIZING_KEYS:
        v = sizing.get(k)
        if v is not None:
            c[k] = int(v) if k == "n" else float(v)
    return c


#: Geometry-file keys of each curve kind (the rest of a builder curve is sizing and tag).
_FILE_FIELDS = {
    "line": ("from", "to"),
    "arc": ("from", "to", "center", "through", "direction"),
    "circle": ("center", "radius"),
    "polyline": ("points",),
    "spline": ("points", "periodic"),
}


def _file_curve(c: Dict[str, Any]) -> Dict[str, Any]:
    kind = c["kind"]
    body = {k: c[k] for k in _FILE_FIELDS[kind] if c.get(k) is not None}
    if kind == "arc" and "through" in body:
        body.pop("direction", None)  # an arc through a point has its direction already
    out: Dict[str, Any] = {kind: body}
    for k in ("tag",) + _SIZING_KEYS:
        if c.get(k) is not None:
            out[k] = c[k]
    return out


class Loop:
    """One closed boundary loop, built curve by curve; curves join end to end. Every method
    returns the loop, so calls chain.

    Sizing options of every curve (keywords): ``size`` (target edge length), ``n`` (number
    of edges), ``size_start`` / ``size_end`` (graded edge lengths at the curve's ends),
    ``ratio`` (growth factor, with ``n`` or one of ``size_start``/``size_end``). Unset
    values fall back to the loop's and then the geometry's ``size``. ``tag`` names the
    curve's boundary edges (default: the loop's tag).
    """

    def __init__(self, *, tag: Optional[str] = None, size: Optional[float] = None, outer: bool = False):
        self.tag = tag
        self.size = size
        self.outer = outer
        self.curves: List[Dict[str, Any]] = []
        self._start: Optional[List[float]] = None

    def _add(self, c: Dict[str, Any], start: Optional[List[float]]) -> "Loop":
        if self._start is None:
            self._start = start
        self.curves.append(c)
        return self

    def line(self, start: XY, end: XY, *, tag: Optional[str] = None, **sizing: Any) -> "Loop":
        """Straight line from ``start`` to ``end``."""
        s = _xy(start, "line start")
        return self._add(_curve("line", tag, sizing, **{"from": s, "to": _xy(end, "line end")}), s)

    def line_to(self, end: XY, *, tag: Optional[str] = None, **sizing: Any) -> "Loop":
        """Straight line from the previous curve's end to ``end``."""
        return self._add(_curve("line", tag, sizing, to=_xy(end, "line end")), None)

    def arc(
        self,
        end: XY,
        *,
        center: Optional[XY] = None,
        through: Optional[XY] = None,
        start: Optional[XY] = None,
        direction: str = "ccw",
        tag: Optional[str] = None,
        **sizing: Any,
    ) -> "Loop":
        """Circular arc to ``end``, either around ``center`` turning ``direction``
        (``"ccw"`` or ``"cw"``) or through the point ``through``. It starts at ``start`` or,
        by default, at the previous curve's end."""
        if (center is None) == (through is None):
            raise InvalidDomainError("arc: give either center= or through= (exactly one)")
        if direction not in ("ccw", "cw"):
            raise InvalidDomainError(f"arc: direction must be 'ccw' or 'cw', got {direction!r}")
        s = _xy(start, "arc start") if start is not None else None
        fields: Dict[str, Any] = {"from": s, "to": _xy(end, "arc end"), "direction": direction}
        if center is not None:
            fields["center"] = _xy(center, "arc center")
        else:
            fields["through"] = _xy(through, "arc through")
        return self._add(_curve("arc", tag, sizing, **fields), s)

    def polyline(self, points: Sequence[XY], *, tag: Optional[str] = None, **sizing: Any) -> "Loop":
        """Straight segments through ``points`` (all kept as nodes; longer segments are
        subdivided by the sizing)."""
        pts = [_xy(p, f"polyline point {i}") for i, p in enumerate(points)]
        return self._add(_curve("polyline", tag, sizing, points=pts), pts[0] if pts else None)

    def spline(
        self, points: Sequence[XY], *, periodic: bool = False, tag: Optional[str] = None, **sizing: Any
    ) -> "Loop":
        """Smooth (centripetal Catmull-Rom) spline through ``points``. ``periodic=True``
        closes it smoothly on itself; it is then the only curve of its loop."""
        pts = [_xy(p, f"spline point {i}") for i, p in enumerate(points)]
        return self._add(_curve("spline", tag, sizing, points=pts, periodic=bool(periodic)), pts[0] if pts else None)

    def circle(self, center: XY, radius: float, *, tag: Optional[str] = None, **sizing: Any) -> "Loop":
        """Full circle (the only curve of its loop), starting at angle 0."""
        return self._add(
            _curve("circle", tag, sizing, center=_xy(center, "circle center"), radius=float(radius)),
            None,
        )

    def close(self, *, tag: Optional[str] = None, **sizing: Any) -> "Loop":
        """Line back to the loop's first point."""
        if self._start is None:
            raise InvalidDomainError("close(): the loop's first curve has no start point")
        return self.line_to(tuple(self._start), tag=tag, **sizing)  # type: ignore[arg-type]

    def _as_dict(self) -> Dict[str, Any]:
        return {"curves": self.curves, "tag": self.tag, "size": self.size, "outer": self.outer}

    def _file_dict(self) -> Dict[str, Any]:
        """This loop in the geometry-file schema."""
        out: Dict[str, Any] = {}
        if self.tag is not None:
            out["tag"] = self.tag
        if self.size is not None:
            out["size"] = float(self.size)
        if self.outer:
            out["outer"] = True
        out["curves"] = [_file_curve(c) for c in self.curves]
        return out

    def __repr__(self) -> str:
        kinds = ", ".join(c["kind"] for c in self.curves)
        return f"Loop(tag={self.tag!r}, curves=[{kinds}])"


class Geometry:
    """A domain described by curves, before discretization: the Python form of a geometry
    file. The first loop is the outer boundary (unless another has ``outer=True``); the
    others are holes. Loop orientation does not matter.

    Parameters
    ----------
    size: default edge length of every curve.
    max_ratio: largest length ratio of neighbouring boundary edges where curves of
        different sizes meet (> 1; default 1.5).
    name, region: domain name and name of the meshed region.
    """

    def __init__(
        self,
        *,
        size: Optional[float] = None,
        max_ratio: Optional[float] = None,
        name: str = "",
        region: str = "domain",
    ):
        self.size = size
        self.max_ratio = max_ratio
        self.name = name
        self.region = region
        self.loops: List[Loop] = []

    def loop(self, *, tag: Optional[str] = None, size: Optional[float] = None, outer: bool = False) -> Loop:
        """Start a new loop; add its curves with the returned :class:`Loop`."""
        l = Loop(tag=tag, size=size, outer=outer)
        self.loops.append(l)
        return l

    def circle(self, center: XY, radius: float, *, tag: Optional[str] = None, outer: bool = False, **sizing: Any) -> Loop:
        """A loop that is one circle (typically a hole)."""
        return self.loop(tag=tag, outer=outer).circle(center, radius, **sizing)

    def polygon(self, points: Sequence[XY], *, tag: Optional[str] = None, outer: bool = False, **sizing: Any) -> Loop:
        """A loop of straight edges through ``points`` (the last joins the first)."""
        pts = list(points)
        if len(pts) < 3:
            raise InvalidDomainError(f"polygon: needs at least 3 points, got {len(pts)}")
        return self.loop(tag=tag, outer=outer).polyline(pts + [pts[0]], **sizing)

    def rectangle(
        self, corner: XY, width: float, height: float, *, tag: Optional[str] = None, outer: bool = False, **sizing: Any
    ) -> Loop:
        """An axis-aligned rectangle loop from its lower-left corner."""
        x, y = _xy(corner, "rectangle corner")
        w, h = float(width), float(height)
        return self.polygon([(x, y), (x + w, y), (x + w, y + h), (x, y + h)], tag=tag, outer=outer, **sizing)

    def copy(self, **changes: Any) -> "Geometry":
        g = _copy.deepcopy(self)
        for k, v in changes.items():
            if not hasattr(g, k):
                raise TypeError(f"Geometry has no attribute {k!r}")
            setattr(g, k, v)
        return g

    def _as_dict(self) -> Dict[str, Any]:
        return {
            "name": self.name,
            "region": self.region,
            "size": None if self.size is None else float(self.size),
            "max_ratio": None if self.max_ratio is None else float(self.max_ratio),
            "loops": [l._as_dict() for l in self.loops],
        }

    def to_dict(self) -> Dict[str, Any]:
        """The geometry in the geometry-file schema (docs/geometry-format.md): save it with
        ``json.dump`` and the CLI or :meth:`Domain.from_file` read the same domain."""
        out: Dict[str, Any] = {}
        if self.name:
            out["name"] = self.name
        if self.region != "domain":
            out["region"] = self.region
        if self.size is not None:
            out["size"] = float(self.size)
        if self.max_ratio is not None:
            out["max_ratio"] = float(self.max_ratio)
        out["loops"] = [l._file_dict() for l in self.loops]
        return out

    def save(self, path: "os.PathLike[str] | str") -> None:
        """Write the geometry as a JSON geometry file."""
        with open(os.fspath(path), "w", encoding="utf-8") as f:
            json.dump(self.to_dict(), f, indent=2)
            f.write("\n")

    def _discretize(self) -> Mapping[str, Any]:
        if not self.loops:
            raise InvalidDomainError("the geometry has no loops")
        return _quadpave.discretize_geometry(self._as_dict())

    def discretize(self, *, validate: bool = True) -> "Domain":
        """The boundary nodes: a :class:`quadpave.Domain`."""
        from ._domain import Domain

        return Domain.from_geometry(self, validate=validate)

    def __repr__(self) -> str:
        return f"Geometry(size={self.size!r}, loops={self.loops!r})"


def parse_geometry(obj: Any) -> Mapping[str, Any]:
    """A geometry in the geometry-file schema — a dict, or the text of a JSON or TOML
    geometry file — discretized by the Rust reader (same code as for files)."""
    if isinstance(obj, dict):
        return _quadpave.parse_geometry(json.dumps(obj), "json", "<dict>")
    if isinstance(obj, str):
        syntax = "json" if obj.lstrip().startswith("{") else "toml"
        return _quadpave.parse_geometry(obj, syntax, "<string>")
    raise TypeError(
        f"expected a quadpave.Geometry, a geometry dict or geometry file text, got {type(obj).__name__}"
    )
