"""matplotlib drawing of meshes and domains (matplotlib is imported only when used)."""

from __future__ import annotations

from typing import Any, List, Sequence

import numpy as np

from ._errors import InvalidDomainError


def _axes(ax: Any) -> Any:
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    return ax


def _tag_colors(n: int) -> List[Any]:
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    return [cmap(i % 10) for i in range(n)]


def _boundary_lines(
    ax: Any, segments: np.ndarray, tags: np.ndarray, names: Sequence[str], linewidth: float, legend: bool
) -> None:
    from matplotlib.collections import LineCollection

    colors = _tag_colors(len(names))
    for t, name in enumerate(names):
        sel = segments[tags == t]
        if len(sel):
            ax.add_collection(LineCollection(sel, colors=[colors[t]], linewidths=linewidth, label=name))
    if legend and len(names) > 1:
        ax.legend(loc="best", fontsize="small")


def plot_mesh(
    m: Any,
    ax: Any = None,
    color: Any = "qeas",
    *,
    edgecolor: Any = "k",
    linewidth: float = 0.3,
    cmap: str = "viridis_r",
    colorbar: bool = True,
    boundary: bool = True,
    legend: bool = True,
    **kwargs: Any,
) -> Any:
    from matplotlib.collections import PolyCollection

    from ._mesh import MEASURES

    ax = _axes(ax)
    verts = m.points[m.quads]
    pc = PolyCollection(verts, edgecolors=edgecolor, linewidths=linewidth, **kwargs)
    values = None
    label = None
    if isinstance(color, str) and color in MEASURES:
        values, label = getattr(m.quality(), color), color
    elif color is None or (isinstance(color, str) and color.lower() == "none"):
        pc.set_facecolor("none")
    elif isinstance(color, (str, tuple)):
        pc.set_facecolor(color)  # a matplotlib colour: name, '#rrggbb' or (r, g, b[, a])
    else:
        values = np.asarray(color, dtype=np.float64)
        if values.shape != (len(m.quads),):
            raise InvalidDomainError(
                f"color: expected one value per quad ({len(m.quads)}), got shape {values.shape}"
            )
    if values is not None:
        pc.set_array(values)
        pc.set_cmap(cmap)
        if label == "qeas":
            pc.set_clim(0.0, 1.0)
    ax.add_collection(pc)
    if boundary and len(m.boundary_edges):
        _boundary_lines(ax, m.points[m.boundary_edges], m.boundary_tags, m.tag_names, 4 * linewidth + 0.5, legend)
    if values is not None and colorbar:
        ax.figure.colorbar(pc, ax=ax, label=label)
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax


def plot_boundary(d: Any, ax: Any = None, *, linewidth: float = 1.5, nodes: bool = True, legend: bool = True) -> Any:
    ax = _axes(ax)
    segs, tags = [], []
    for l, t in zip(d.loops, d.edge_tags):
        segs.append(np.stack([l, np.roll(l, -1, axis=0)], axis=1))
        tags.append(t)
    segs_a = np.concatenate(segs)
    _boundary_lines(ax, segs_a, np.concatenate(tags), d.tags, linewidth, legend)
    if nodes:
        p = d.boundary_points()
        ax.plot(p[:, 0], p[:, 1], ".", color="k", markersize=2)
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax
