"""quadpave — all-quadrilateral 2D meshes by improved paving (Zhao et al. 2013).

Boundary nodes are kept exactly, boundary tags are preserved, errors say where the input is
wrong. numpy in, numpy out::

    import quadpave as qp
    m = qp.mesh("plate.toml")                 # any input file
    m = qp.mesh(shapely_polygon, size=0.5)    # shapely, holes kept
    m = qp.mesh([outer_xy, hole_xy])          # boundary nodes, kept exactly
    m.points, m.quads, m.boundary_edges, m.boundary_tags, m.tag_names
    print(m.quality())                        # Table 1 QEAS histogram and extremes
    m.write("plate.msh")                      # .msh .vtu .inp .json .svg, or via meshio
"""

from ._errors import (
    FileError,
    InvalidDomainError,
    MeshingError,
    MeshTimeoutError,
    MissingFileError,
    QuadpaveError,
)
from . import _quadpave
from ._domain import Domain
from ._geometry import Geometry, Loop
from ._mesh import QuadMesh, Quality, mesh, quality

__version__: str = _quadpave.__version__

__all__ = [
    "Domain",
    "Geometry",
    "Loop",
    "QuadMesh",
    "Quality",
    "mesh",
    "quality",
    "QuadpaveError",
    "InvalidDomainError",
    "FileError",
    "MissingFileError",
    "MeshingError",
    "MeshTimeoutError",
    "__version__",
]
