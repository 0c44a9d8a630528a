"""Type stubs of the compiled core `quadpave._quadpave` (crates/quadpave-py/src/lib.rs).

Domains and meshes cross the boundary as dicts:

* domain dict: ``loops`` (list of (n, 2) float64), ``edge_tags`` (list of (n,) int64 into
  ``tags``), ``tags`` (list of str), ``region`` (str), ``name`` (str);
* mesh dict: ``points`` (n, 2) float64, ``quads`` (m, 4) int64, ``boundary_edges`` (k, 2)
  int64, ``boundary_tags`` (k,) int64, ``tag_names`` (list of str), ``region`` (str),
  ``n_boundary_nodes`` (int); from :func:`mesh` also ``stats`` (dict of seconds).
"""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

F64Array = npt.NDArray[np.float64]
I64Array = npt.NDArray[np.int64]

class DomainDict(TypedDict):
    loops: List[F64Array]
    edge_tags: List[I64Array]
    tags: List[str]
    region: str
    name: str

class MeshDict(TypedDict, total=False):
    points: F64Array
    quads: I64Array
    boundary_edges: I64Array
    boundary_tags: I64Array
    tag_names: List[str]
    region: str
    n_boundary_nodes: int
    stats: Dict[str, float]
    other_elements: int

class QualityDict(TypedDict):
    qeas: F64Array
    min_angle: F64Array
    max_angle: F64Array
    scaled_jacobian: F64Array
    aspect_ratio: F64Array
    report_json: str
    report_text: str
    report_summary: str

class CancelToken:
    """A cancel flag shared by several :func:`mesh` calls; settable from any thread."""

    def __init__(self) -> None: ...
    def cancel(self) -> None: ...
    @property
    def cancelled(self) -> bool: ...

def normalize_domain(domain: Mapping[str, Any], validate: bool = True) -> DomainDict: ...
def read_domain(path: Union[str, PathLike[str]], validate: bool = True) -> DomainDict: ...
def parse_geometry(text: str, syntax: str = "json", label: str = "<python>") -> DomainDict: ...
def discretize_geometry(geometry: Dict[str, Any]) -> DomainDict: ...
def mesh(
    domain: Mapping[str, Any],
    cleanup: bool = True,
    smooth: bool = True,
    timeout: Optional[float] = None,
    cancel: Optional[CancelToken] = None,
) -> MeshDict: ...
def quality(points: F64Array, quads: I64Array) -> QualityDict: ...
def check_mesh(points: F64Array, quads: I64Array, domain: Optional[Dict[str, Any]] = None) -> List[str]: ...
def write_mesh(mesh: Dict[str, Any], path: Union[str, PathLike[str]], msh22: bool = False) -> None: ...
def mesh_to_string(mesh: Dict[str, Any], format: str) -> str: ...
def read_quad_mesh(path: Union[str, PathLike[str]]) -> MeshDict: ...
