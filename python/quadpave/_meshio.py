"""QuadMesh → meshio.Mesh, numbered like quadpave's own .msh writer."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from ._mesh import QuadMesh

#: Gmsh entity dimensions of the cells.
LINE_DIM, SURFACE_DIM = 1, 2


def to_meshio(m: "QuadMesh", dim: int = 3) -> Any:
    import meshio

    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim}")
    pts = m.points if dim == 2 else np.column_stack([m.points, np.zeros(len(m.points))])
    region_id = len(m.tag_names) + 1
    line_phys = m.boundary_tags + 1
    quad_phys = np.full(len(m.quads), region_id, dtype=np.int64)
    cells = [("quad", np.asarray(m.quads)), ("line", np.asarray(m.boundary_edges))]
    # Only tags that have edges get a physical group, as in the .msh writer.
    used = sorted(set(int(t) for t in m.boundary_tags))
    field_data = {m.tag_names[t]: np.array([t + 1, LINE_DIM]) for t in used}
    field_data[m.region] = np.array([region_id, SURFACE_DIM])
    cell_data = {
        "gmsh:physical": [quad_phys, line_phys],
        "gmsh:geometrical": [np.ones(len(m.quads), dtype=np.int64), line_phys.copy()],
    }
    return meshio.Mesh(pts, cells, cell_data=cell_data, field_data=field_data)
