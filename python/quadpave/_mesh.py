"""Meshing, the mesh object and quality."""

from __future__ import annotations

import html
import json
import math
import os
import re
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _quadpave
from ._domain import Domain, as_domains
from ._errors import InvalidDomainError

__all__ = ["QuadMesh", "Quality", "mesh", "quality"]

#: Native writers by extension; any other extension goes through meshio.
NATIVE_FORMATS = {".msh", ".vtu", ".inp", ".json", ".svg"}

#: Per-element quality measures, in the order of :class:`Quality`'s arrays.
MEASURES = ("qeas", "min_angle", "max_angle", "scaled_jacobian", "aspect_ratio")


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


class Quality:
    """Quality of a quad mesh: per-element arrays and the whole-mesh report.

    Per element (one value per quad, in quad order):

    * ``qeas``: equiangle skewness, max((θmax − 90)/90, (90 − θmin)/90); 0 is a square;
    * ``min_angle``, ``max_angle``: interior angles in degrees (> 180 at a reflex corner);
    * ``scaled_jacobian``: smallest corner Jacobian over its two edge lengths (1 for a
      rectangle, ≤ 0 for an inverted or non-convex quad);
    * ``aspect_ratio``: longest over shortest edge.

    The report (:attr:`summary`, a dict) holds the paper's Table 1 QEAS histogram
    (:attr:`histogram`, :attr:`percent`, bin edges :attr:`bins`: 0–0.1, 0.1–0.2, 0.2–0.3,
    0.3–0.4, 0.4–0.5, 0.5–1; a value on an edge counts in the upper bin), the extremes and
    the irregular interior nodes. ``str(q)`` is the printed table.
    """

    __slots__ = MEASURES + ("summary", "_text", "_line")

    def __init__(self, raw: Mapping[str, Any]):
        for k in MEASURES:
            setattr(self, k, _readonly(raw[k]))
        self.summary: Dict[str, Any] = json.loads(raw["report_json"])
        self._text: str = raw["report_text"]
        self._line: str = raw["report_summary"]

    @property
    def elements(self) -> int:
        return int(self.summary["elements"])

    @property
    def bins(self) -> np.ndarray:
        """The 7 bin edges of the Table 1 histogram."""
        h = self.summary["qeas_histogram"]
        return np.array([b["from"] for b in h] + [h[-1]["to"]], dtype=np.float64)

    @property
    def histogram(self) -> np.ndarray:
        """Number of quads in each Table 1 QEAS bin."""
        return np.array([b["count"] for b in self.summary["qeas_histogram"]], dtype=np.int64)

    @property
    def percent(self) -> np.ndarray:
        """Share of quads (percent) in each Table 1 QEAS bin."""
        return np.array([b["percent"] for b in self.summary["qeas_histogram"]], dtype=np.float64)

    @property
    def mean_qeas(self) -> float:
        return float(self.summary["mean_qeas"])

    @property
    def max_qeas(self) -> float:
        return float(self.summary["max_qeas"])

    @property
    def invalid_elements(self) -> int:
        """Quads with a scaled Jacobian ≤ 0 (inverted or not convex)."""
        return int(self.summary["invalid_elements"])

    def as_dict(self) -> Dict[str, Any]:
        """Per-element arrays and the report in one dict."""
        d: Dict[str, Any] = {k: getattr(self, k) for k in MEASURES}
        d.update(self.summary)
        return d

    def __str__(self) -> str:
        return self._text

    def __repr__(self) -> str:
        return f"Quality({self._line})"

    def _repr_html_(self) -> str:
        rows = "".join(
            f"<tr><td>{b['from']:.1f}–{b['to']:.1f}</td><td style='text-align:right'>{b['count']}</td>"
            f"<td style='text-align:right'>{b['percent']:.2f} %</td></tr>"
            for b in self.summary["qeas_histogram"]
        )
        s = self.summary
        return (
            "<table><thead><tr><th>QEAS</th><th>quads</th><th>share</th></tr></thead>"
            f"<tbody>{rows}</tbody></table>"
            f"<p>mean QEAS {s['mean_qeas']:.4f}, max {s['max_qeas']:.4f}; angles "
            f"{s['min_angle']:.1f}°–{s['max_angle']:.1f}°; min scaled Jacobian "
            f"{s['min_scaled_jacobian']:.3f}; irregular interior nodes "
            f"{s['irregular_interior_nodes']} ({s['irregular_percent']:.2f} %)</p>"
        )


def _points_2d(points: Any) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim == 2 and p.shape[1] == 3:
        if len(p) and np.any(p[:, 2] != p[0, 2]):
            raise InvalidDomainError("points: the z values differ; quadpave measures plane quad meshes")
        p = p[:, :2]
    if p.ndim != 2 or p.shape[1] != 2:
        raise InvalidDomainError(f"points: expected an (n, 2) or (n, 3) array, got shape {p.shape}")
    return np.ascontiguousarray(p)


def _as_is(a: np.ndarray, src: Any) -> np.ndarray:
    return a


def _private_copy(a: np.ndarray, src: Any) -> np.ndarray:
    """`a`, copied if it shares memory with the caller's `src`."""
    if isinstance(src, np.ndarray) and np.may_share_memory(a, src):
        return a.copy()
    return a


def _index_array(a: Any, k: int, what: str) -> np.ndarray:
    a = np.asarray(a)
    if a.size == 0:
        a = a.reshape(0, k).astype(np.int64)
    if not np.issubdtype(a.dtype, np.integer):
        raise InvalidDomainError(f"{what}: expected integer node indices, got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] != k:
        raise InvalidDomainError(f"{what}: expected an (m, {k}) array, got shape {a.shape}")
    return np.ascontiguousarray(a, dtype=np.int64)


class QuadMesh:
    """An all-quadrilateral mesh.

    Attributes
    ----------
    points: ``(n, 2)`` float64 node coordinates; the first ``n_boundary_nodes`` are the
        domain's boundary nodes, bit for bit, in loop order.
    quads: ``(m, 4)`` int64 node indices, counter-clockwise.
    boundary_edges: ``(k, 2)`` int64, domain on the left.
    boundary_tags: ``(k,)`` int64 tag of each boundary edge, indexing ``tag_names``.
    tag_names: boundary names.
    region: name of the meshed region.
    stats: seconds spent in each pipeline stage (empty if not made by :func:`mesh`).
    domain: the :class:`Domain` it was made for (``None`` if unknown).
    """

    __slots__ = (
        "points",
        "quads",
        "boundary_edges",
        "boundary_tags",
        "tag_names",
        "region",
        "n_boundary_nodes",
        "stats",
        "domain",
        "_quality",
    )

    def __init__(
        self,
        points: Any,
        quads: Any,
        boundary_edges: Any = None,
        boundary_tags: Any = None,
        tag_names: Sequence[str] = (),
        region: str = "domain",
        n_boundary_nodes: int = 0,
        *,
        stats: Optional[Dict[str, float]] = None,
        domain: Optional[Domain] = None,
        _owned: bool = False,
    ) -> None:
        # The arrays are made read-only; never do that to the caller's own arrays.
        own = _as_is if _owned else _private_copy
        self.points = _readonly(own(_points_2d(points), points))
        self.quads = _readonly(own(_index_array(quads, 4, "quads"), quads))
        be = np.empty((0, 2), np.int64) if boundary_edges is None else boundary_edges
        self.boundary_edges = _readonly(own(_index_array(be, 2, "boundary_edges"), be))
        bt = np.zeros(len(self.boundary_edges), np.int64) if boundary_tags is None else boundary_tags
        self.boundary_tags = _readonly(own(np.ascontiguousarray(bt, dtype=np.int64), bt))
        if self.boundary_tags.shape != (len(self.boundary_edges),):
            raise InvalidDomainError(
                f"boundary_tags: expected one tag per boundary edge ({len(self.boundary_edges)}), "
                f"got shape {self.boundary_tags.shape}"
            )
        self.tag_names = list(tag_names) or (["boundary"] if len(self.boundary_edges) else [])
        self.region = str(region)
        self.n_boundary_nodes = int(n_boundary_nodes)
        self.stats = dict(stats or {})
        self.domain = domain
        self._quality: Optional[Quality] = None

    @classmethod
    def _from_raw(cls, raw: Mapping[str, Any], domain: Optional[Domain]) -> "QuadMesh":
        return cls(
            raw["points"],
            raw["quads"],
            raw["boundary_edges"],
            raw["boundary_tags"],
            raw["tag_names"],
            raw["region"],
            raw["n_boundary_nodes"],
            stats=raw.get("stats"),
            domain=domain,
            _owned=True,
        )

    def _as_dict(self) -> Dict[str, Any]:
        return {
            "points": self.points,
            "quads": self.quads,
            "boundary_edges": self.boundary_edges,
            "boundary_tags": self.boundary_tags,
            "tag_names": self.tag_names,
            "region": self.region,
            "n_boundary_nodes": self.n_boundary_nodes,
        }

    # -- sizes ----------------------------------------------------------------------------

    @property
    def n_points(self) -> int:
        return int(len(self.points))

    @property
    def n_quads(self) -> int:
        return int(len(self.quads))

    def boundary_edges_of(self, tag: str) -> np.ndarray:
        """Boundary edges carrying the tag called ``tag``."""
        if tag not in self.tag_names:
            raise KeyError(f"no boundary tag {tag!r} (tags: {self.tag_names})")
        out: np.ndarray = self.boundary_edges[self.boundary_tags == self.tag_names.index(tag)]
        return out

    # -- quality and checks ---------------------------------------------------------------

    def quality(self) -> Quality:
        """Per-element quality arrays and the Table 1 report (computed once, cached)."""
        if self._quality is None:
            self._quality = Quality(_quadpave.quality(self.points, self.quads))
        return self._quality

    def check(self) -> List[str]:
        """Independent validity check; the list of defects (empty when valid): every quad
        strictly convex and CCW, conforming, and — when the domain is known — the boundary
        nodes kept bit for bit, each boundary edge used once, area equal to the domain's."""
        d = self.domain._as_dict() if self.domain is not None else None
        return list(_quadpave.check_mesh(self.points, self.quads, d))

    # -- output ---------------------------------------------------------------------------

    def to_meshio(self, *, dim: int = 3) -> Any:
        """A ``meshio.Mesh``: quad cells plus the tagged boundary edges as line cells, with
        ``gmsh:physical`` / ``gmsh:geometrical`` cell data and ``field_data`` names numbered
        as quadpave's own .msh writer does (boundary tag ``t`` → physical ``t + 1``, the
        region → ``len(tag_names) + 1``). ``dim=3`` pads z = 0 (what most formats need)."""
        from ._meshio import to_meshio

        return to_meshio(self, dim=dim)

    def write(self, path: Union[str, "os.PathLike[str]"], *, msh22: bool = False, file_format: Optional[str] = None) -> None:
        """Write the mesh. ``.msh`` (Gmsh 4.1, or 2.2 with ``msh22``), ``.vtu``, ``.inp``
        (Abaqus), ``.json`` and ``.svg`` use quadpave's writers (exact coordinates, tags as
        physical groups / sets); any other extension, or ``file_format``, goes through
        meshio."""
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        if file_format is None and ext in NATIVE_FORMATS:
            _quadpave.write_mesh(self._as_dict(), path, msh22)
            return
        import meshio

        meshio.write(path, self.to_meshio(), file_format=file_format)

    def to_string(self, fmt: str) -> str:
        """The mesh in a native format: ``msh``, ``msh22``, ``vtu``, ``inp``, ``json``,
        ``svg``."""
        return _quadpave.mesh_to_string(self._as_dict(), fmt)

    def plot(self, ax: Any = None, color: Any = "qeas", **kwargs: Any) -> Any:
        """Draw with matplotlib (PolyCollection); ``color`` is a quality measure name
        (``"qeas"``, ``"min_angle"``, ...), a per-quad array, a matplotlib colour, or
        ``None`` for no fill. Boundary edges are drawn coloured by tag. Returns the axes."""
        from ._plot import plot_mesh

        return plot_mesh(self, ax=ax, color=color, **kwargs)

    # -- display --------------------------------------------------------------------------

    def __repr__(self) -> str:
        q = self.quality() if self.n_quads else None
        tail = f", mean QEAS {q.mean_qeas:.3f}, max QEAS {q.max_qeas:.3f}" if q else ""
        return (
            f"QuadMesh({self.n_quads} quads, {self.n_points} nodes "
            f"({self.n_boundary_nodes} boundary), tags={self.tag_names}{tail})"
        )

    def _repr_html_(self) -> str:
        head = html.escape(
            f"QuadMesh: {self.n_quads} quads, {self.n_points} nodes "
            f"({self.n_boundary_nodes} boundary), region {self.region!r}, tags {self.tag_names}"
        )
        body = self.quality()._repr_html_() if self.n_quads else ""
        svg = ""
        if 0 < self.n_quads <= 20000:
            try:
                svg = self.to_string("svg")
            except Exception:  # a display helper must never raise
                svg = ""
            svg = _inline_svg(svg)
        return f"<div><p><b>{head}</b></p>{svg}{body}</div>"

    def __getstate__(self) -> Dict[str, Any]:
        return {k: getattr(self, k) for k in self.__slots__ if k != "_quality"}

    def __setstate__(self, state: Mapping[str, Any]) -> None:
        for k, v in state.items():
            setattr(self, k, v)
        self._quality = None


def _inline_svg(svg: str) -> str:
    """The SVG writer's document, scaled to fit a notebook cell (or "" if not an SVG)."""
    start = svg.find("<svg")
    if start < 0:
        return ""
    end = svg.index(">", start)
    tag = re.sub(r'\s(width|height)="[^"]*"', "", svg[start:end])
    return f"<div style='max-width:480px'>{tag} style='width:100%;height:auto'{svg[end:]}</div>"


def _merge(meshes: List[QuadMesh], domain_parts: List[Domain]) -> QuadMesh:
    """One mesh of several parts: all boundary nodes first (part by part, so the
    "boundary nodes first" rule holds), then the interior nodes; tag names unified."""
    names: List[str] = []
    for m in meshes:
        for t in m.tag_names:
            if t not in names:
                names.append(t)
    nb_total = sum(m.n_boundary_nodes for m in meshes)
    boundary, interior = [], []
    quads, edges, tags = [], [], []
    b_off, i_off = 0, nb_total
    for m in meshes:
        nb = m.n_boundary_nodes
        ni = m.n_points - nb
        remap = np.concatenate([np.arange(b_off, b_off + nb), np.arange(i_off, i_off + ni)])
        boundary.append(m.points[:nb])
        interior.append(m.points[nb:])
        quads.append(remap[m.quads])
        edges.append(remap[m.boundary_edges])
        tmap = np.array([names.index(t) for t in m.tag_names], dtype=np.int64)
        tags.append(tmap[m.boundary_tags] if len(tmap) else m.boundary_tags)
        b_off += nb
        i_off += ni
    stats: Dict[str, float] = {}
    for m in meshes:
        for k, v in m.stats.items():
            stats[k] = stats.get(k, 0.0) + v
    return QuadMesh(
        np.concatenate(boundary + interior),
        np.concatenate(quads),
        np.concatenate(edges),
        np.concatenate(tags),
        names,
        meshes[0].region,
        nb_total,
        stats=stats,
    )


def _mesh_one(
    d: Domain, cleanup: bool, smooth: bool, timeout: Optional[float], cancel: Optional[Any] = None
) -> QuadMesh:
    raw = _quadpave.mesh(d._as_dict(), cleanup, smooth, timeout, cancel)
    return QuadMesh._from_raw(raw, d)


def _mesh_parts(parts: List[Domain], cleanup: bool, smooth: bool, timeout: Optional[float]) -> List[QuadMesh]:
    """Mesh independent parts on a thread pool (the core releases the GIL). A failure or
    Ctrl-C in one stops the others at once through the shared cancel token."""
    token = _quadpave.CancelToken()
    workers = max(1, min(len(parts), os.cpu_count() or 1))
    pool = ThreadPoolExecutor(workers, thread_name_prefix="quadpave")
    try:
        futures = [pool.submit(_mesh_one, d, cleanup, smooth, timeout, token) for d in parts]
        return [f.result() for f in futures]
    except BaseException:
        token.cancel()
        raise
    finally:
        pool.shutdown(wait=True)


def mesh(
    domain: Any,
    *,
    size: Optional[float] = None,
    cleanup: bool = True,
    smooth: bool = True,
    timeout: Optional[float] = None,
) -> QuadMesh:
    """Mesh a domain with quadrilaterals (improved paving), keeping its boundary nodes
    exactly and its boundary tags.

    ``domain`` may be a :class:`Domain`, a :class:`Geometry`, a path to any input file
    (geometry ``.toml``/``.json``, boundary-node ``.json``, ``.poly``, 1D ``.msh``), a
    shapely ``Polygon``/``MultiPolygon`` (holes kept, vertices kept as boundary nodes), or
    an ``(n, 2)`` array / list of ``(n, 2)`` arrays of boundary nodes (outer first).

    ``size``: if given, boundary edges longer than this are split into pieces of about
    that length (given nodes still kept); for a Geometry, its default edge length.
    ``cleanup`` / ``smooth``: run the topological clean-up / the final smoothing.
    ``timeout``: seconds before giving up with :class:`MeshTimeoutError`.

    The GIL is released while meshing (threads mesh in parallel) and Ctrl-C interrupts.
    Raises :class:`InvalidDomainError` for bad input, :class:`MeshingError` on internal
    failure.
    """
    if timeout is not None:
        timeout = float(timeout)
        if not (math.isfinite(timeout) and timeout > 0):
            raise InvalidDomainError(f"timeout must be a positive number of seconds, got {timeout}")
    parts = as_domains(domain, size)
    if len(parts) == 1:
        return _mesh_one(parts[0], cleanup, smooth, timeout)
    return _merge(_mesh_parts(parts, cleanup, smooth, timeout), parts)


def quality(points: Any, quads: Any = None) -> Quality:
    """Quality of any quad mesh, e.g. one made by Gmsh: ``quality(points, quads)`` with
    ``(n, 2)`` (or ``(n, 3)``, plane) points and ``(m, 4)`` counter-clockwise quads; or
    ``quality(mesh)`` for a :class:`QuadMesh` or ``meshio.Mesh``; or ``quality(path)`` for a
    ``.msh``/``.vtu`` file. Same :class:`Quality` as :meth:`QuadMesh.quality`."""
    if quads is None:
        if isinstance(points, QuadMesh):
            return points.quality()
        if isinstance(points, (str, os.PathLike)):
            raw = _quadpave.read_quad_mesh(os.fspath(points))
            return Quality(_quadpave.quality(raw["points"], raw["quads"]))
        cells = getattr(points, "cells_dict", None)
        if cells is not None:  # meshio.Mesh
            q = cells.get("quad")
            if q is None:
                raise InvalidDomainError("the meshio mesh has no 'quad' cells")
            return quality(points.points, q)
        raise TypeError("quality(points, quads), quality(QuadMesh), quality(meshio.Mesh) or quality(path)")
    return Quality(_quadpave.quality(_points_2d(points), _index_array(quads, 4, "quads")))
