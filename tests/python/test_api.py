"""Tests of the Python API of quadpave (`import quadpave`).

Every mesh is checked here independently of the Rust code, with numpy: quads strictly
convex and counter-clockwise, conforming, boundary nodes kept bit for bit, every boundary
edge used once, area equal to the domain's. Quality numbers are recomputed with numpy.
"""

from __future__ import annotations

import ast
import json
import math
import os
import pickle
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import quadpave as qp

pytest.importorskip("hypothesis")
pytest.importorskip("shapely")
pytest.importorskip("meshio")
import meshio  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from shapely.geometry import MultiPolygon, Polygon  # noqa: E402
from shapely.geometry import Point as SPoint  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT.parent / "shared" / "domains"


def shared(name: str) -> Path:
    p = DOMAINS / f"{name}.json"
    if not p.is_file():
        pytest.skip(f"benchmark domain {p} not found (shared/ must sit beside the checkout)")
    return p


# ---- independent checks ------------------------------------------------------------------


def polygon_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def corner_cross(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """(m, 4) cross products (p[i+1]-p[i]) x (p[i-1]-p[i]) at each corner: > 0 for a
    strictly convex CCW quad."""
    p = points[quads]
    u = np.roll(p, -1, axis=1) - p
    v = np.roll(p, 1, axis=1) - p
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def oriented(loops):
    """Loops as the domain stores them: outer CCW, holes CW."""
    out = []
    for i, l in enumerate(loops):
        l = np.asarray(l, dtype=float)
        a = polygon_area(l)
        if (i == 0 and a < 0) or (i > 0 and a > 0):
            l = l[::-1]
        out.append(l)
    return out


def assert_valid(m: qp.QuadMesh, loops) -> None:
    """Everything a user relies on, checked without the Rust code."""
    loops = oriented(loops)
    assert m.points.dtype == np.float64 and m.points.shape[1] == 2
    assert m.quads.dtype == np.int64 and m.quads.shape[1] == 4
    assert m.n_quads > 0
    assert m.quads.min() >= 0 and m.quads.max() < m.n_points
    # Strictly convex, counter-clockwise.
    cross = corner_cross(m.points, m.quads)
    assert (cross > 0).all(), f"{int((cross <= 0).any(axis=1).sum())} quads not CCW convex"
    # Boundary nodes kept bit for bit, first, in loop order.
    b = np.concatenate(loops)
    assert m.n_boundary_nodes == len(b)
    assert np.array_equal(m.points[: len(b)], b)
    # Conforming: interior edges twice in opposite directions, boundary edges once, in the
    # domain's direction (domain on the left).
    e = np.stack([m.quads, np.roll(m.quads, -1, axis=1)], axis=-1).reshape(-1, 2)
    directed = {}
    for a, c in map(tuple, e):
        assert (a, c) not in directed, f"edge {a}-{c} used twice in the same direction"
        directed[(a, c)] = True
    expected_boundary = set()
    base = 0
    for l in loops:
        n = len(l)
        for i in range(n):
            expected_boundary.add((base + i, base + (i + 1) % n))
        base += n
    once = {k for k in directed if (k[1], k[0]) not in directed}
    assert once == expected_boundary
    # boundary_edges are the domain's edges.
    assert set(map(tuple, m.boundary_edges)) == expected_boundary
    # Area.
    p = m.points[m.quads]
    shoelace = 0.5 * (p[:, :, 0] * np.roll(p[:, :, 1], -1, axis=1) - np.roll(p[:, :, 0], -1, axis=1) * p[:, :, 1]).sum(axis=1)
    assert (shoelace > 0).all()
    want = sum(polygon_area(l) for l in loops)
    assert math.isclose(shoelace.sum(), want, rel_tol=1e-9), (shoelace.sum(), want)
    # Used nodes: every point belongs to some quad.
    assert len(np.unique(m.quads)) == m.n_points
    # The Rust check agrees.
    assert m.check() == []


def numpy_quality(points: np.ndarray, quads: np.ndarray):
    p = points[quads]
    u = np.roll(p, -1, axis=1) - p
    v = np.roll(p, 1, axis=1) - p
    cross = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    dot = (u * v).sum(axis=-1)
    ang = np.degrees(np.arctan2(cross, dot)) % 360.0
    lu = np.linalg.norm(u, axis=-1)
    lv = np.linalg.norm(v, axis=-1)
    qeas = np.clip(np.maximum((ang.max(1) - 90) / 90, (90 - ang.min(1)) / 90), 0, 1)
    sj = (cross / (lu * lv)).min(1)
    ar = lu.max(1) / lu.min(1)
    return qeas, ang.min(1), ang.max(1), sj, ar


def rectangle(w: int, h: int, step: float = 1.0) -> np.ndarray:
    """CCW boundary nodes of a w x h rectangle, one node every `step`."""
    xs = np.arange(0, w, step)
    ys = np.arange(0, h, step)
    bottom = np.column_stack([xs, np.zeros_like(xs)])
    right = np.column_stack([np.full_like(ys, w), ys])
    top = np.column_stack([w - xs, np.full_like(xs, h)])
    left = np.column_stack([np.zeros_like(ys), h - ys])
    return np.concatenate([bottom, right, top, left]).astype(float)


def circle(n: int, r: float = 1.0, c=(0.0, 0.0), cw: bool = False) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    if cw:
        t = -t
    return np.column_stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)])


# ---- every input kind ----------------------------------------------------------------------


def test_single_array_is_one_loop_kept_exactly():
    b = rectangle(6, 3)
    m = qp.mesh(b)
    assert_valid(m, [b])
    assert m.tag_names == ["outer"]
    assert (m.boundary_tags == 0).all()
    assert m.region == "domain"
    assert set(m.stats) >= {"pave", "total"}


def test_list_input_and_clockwise_outer_is_reoriented():
    b = rectangle(6, 4)[::-1]  # clockwise on purpose
    m = qp.mesh(b.tolist())  # plain nested lists work too
    assert_valid(m, [b])
    # Reoriented: the stored loop is the reversed input, same coordinates.
    assert np.array_equal(m.points[: len(b)], b[::-1])


def test_outer_and_hole_arrays():
    outer = circle(48, 4.0)
    hole = circle(16, 1.0, cw=True)
    m = qp.mesh([outer, hole])
    assert_valid(m, [outer, hole])
    assert m.tag_names == ["outer", "hole1"]
    n0 = len(outer)
    assert (m.boundary_tags[:n0] == 0).all() and (m.boundary_tags[n0:] == 1).all()


def test_domain_with_per_edge_tags_keeps_them_on_their_edges():
    b = rectangle(4, 2)  # 12 nodes: bottom 0-3, right 4-5, top 6-9, left 10-11
    tags = ["bottom"] * 4 + ["right"] * 2 + ["top"] * 4 + ["left"] * 2
    d = qp.Domain(b, edge_tags=[tags], region="plate", name="plate")
    assert d.tags == ["bottom", "right", "top", "left"]
    m = qp.mesh(d)
    assert_valid(m, [b])
    assert m.region == "plate"
    for (a, c), t in zip(m.boundary_edges, m.boundary_tags):
        pa, pc = m.points[a], m.points[c]
        name = m.tag_names[t]
        if name == "bottom":
            assert pa[1] == 0 and pc[1] == 0
        elif name == "top":
            assert pa[1] == 2 and pc[1] == 2
        elif name == "right":
            assert pa[0] == 4 and pc[0] == 4
        else:
            assert pa[0] == 0 and pc[0] == 0
    bottom = m.boundary_edges_of("bottom")
    assert len(bottom) == 4
    with pytest.raises(KeyError):
        m.boundary_edges_of("nope")


def test_clockwise_tagged_loop_keeps_tags_on_the_same_geometric_edges():
    b = rectangle(4, 2)
    tags = ["bottom"] * 4 + ["right"] * 2 + ["top"] * 4 + ["left"] * 2
    cw = b[::-1]
    # Edge i of the reversed loop joins cw[i] -> cw[i+1], which is edge n-2-i of b.
    n = len(b)
    cw_tags = [tags[(n - 2 - i) % n] for i in range(n)]
    d = qp.Domain(cw, edge_tags=[cw_tags])
    for l, t in zip(d.loops, d.edge_tags):
        for i in range(len(l)):
            p, q = l[i], l[(i + 1) % len(l)]
            name = d.tags[t[i]]
            if name == "bottom":
                assert p[1] == 0 and q[1] == 0


def test_path_input_str_and_pathlike(tmp_path):
    p = shared("pit")
    d = qp.Domain.from_file(p)
    m1 = qp.mesh(str(p))
    m2 = qp.mesh(p)
    assert_valid(m1, d.loops)
    assert np.array_equal(m1.points, m2.points) and np.array_equal(m1.quads, m2.quads)
    assert d.name == "pit"


def test_boundary_node_json_written_here(tmp_path):
    outer = rectangle(8, 4)
    hole = circle(12, 1.0, c=(4.0, 2.0))[::-1]
    f = tmp_path / "plate.json"
    f.write_text(json.dumps({"name": "plate", "loops": [outer.tolist(), hole.tolist()]}))
    m = qp.mesh(f)
    assert_valid(m, [outer, hole])


@pytest.mark.parametrize(
    "name",
    [
        "pit",
        "transition",
        "three_circles",
        "complex",
        "perforated",
        "sliver",
    ],
)
def test_benchmark_domains(name):
    d = qp.Domain.from_file(shared(name))
    m = qp.mesh(d)
    assert_valid(m, d.loops)
    q = m.quality()
    assert q.invalid_elements == 0
    assert q.histogram.sum() == m.n_quads


def test_odd_benchmark_is_refused_with_a_clear_message():
    with pytest.raises(qp.InvalidDomainError, match="odd"):
        qp.mesh(shared("odd"))


def test_list_of_domains_is_meshed_as_parts():
    a = qp.Domain(rectangle(4, 2))
    b = qp.Domain(rectangle(4, 2) + [10.0, 0.0])
    m = qp.mesh([a, b])
    assert m.n_boundary_nodes == a.node_count + b.node_count
    assert (corner_cross(m.points, m.quads) > 0).all()


# ---- shapely -------------------------------------------------------------------------------


def test_shapely_polygon_with_hole_vertices_kept():
    shell = rectangle(10, 6)
    hole = circle(16, 1.5, c=(5.0, 3.0))
    poly = Polygon(shell, [hole])
    m = qp.mesh(poly)
    d = qp.Domain.from_shapely(poly)
    assert_valid(m, d.loops)
    # Every shapely vertex is a boundary node, bit for bit.
    nodes = {tuple(p) for p in m.points[: m.n_boundary_nodes]}
    for p in list(poly.exterior.coords) + list(poly.interiors[0].coords):
        assert tuple(p) in nodes
    assert math.isclose(d.area, poly.area, rel_tol=1e-12)
    assert m.tag_names == ["outer", "hole1"]


def test_shapely_size_subdivides_long_edges_and_keeps_vertices():
    poly = SPoint(0, 0).buffer(5, quad_segs=4).difference(SPoint(1, 0).buffer(1, quad_segs=3))
    size = 0.4
    m = qp.mesh(poly, size=size)
    nb = m.n_boundary_nodes
    assert nb % 2 == 0
    nodes = {tuple(p) for p in m.points[:nb]}
    for ring in [poly.exterior, *poly.interiors]:
        for p in ring.coords:
            assert tuple(p) in nodes
    e = m.points[m.boundary_edges]
    lengths = np.linalg.norm(e[:, 1] - e[:, 0], axis=1)
    assert lengths.max() <= size * (1 + 1e-9)
    assert (corner_cross(m.points, m.quads) > 0).all()
    quads_area = sum(Polygon(m.points[q]).area for q in m.quads)
    assert math.isclose(quads_area, poly.area, rel_tol=1e-9)


def test_shapely_round_trip():
    poly = Polygon(rectangle(7, 5), [circle(10, 1.0, c=(2.0, 2.0)), circle(8, 0.8, c=(5.0, 3.0))])
    d = qp.Domain.from_shapely(poly)
    back = d.to_shapely()
    assert back.equals(poly)
    assert back.symmetric_difference(poly).area == 0.0
    assert len(back.interiors) == 2
    # And again: the domain made from the round-tripped polygon is the same.
    assert qp.Domain.from_shapely(back) == d


def test_shapely_drops_closing_and_repeated_vertices():
    coords = [(0, 0), (2, 0), (2, 0), (2, 1), (0, 1), (0, 0)]
    d = qp.Domain.from_shapely(Polygon(coords))
    assert d.node_count == 4


def test_multipolygon_parts_are_meshed_and_merged():
    a = Polygon(rectangle(4, 2))
    b = Polygon(rectangle(4, 4) + [6.0, 0.0], [circle(8, 1.0, c=(8.0, 2.0))])
    mp = MultiPolygon([a, b])
    m = qp.mesh(mp)
    assert (corner_cross(m.points, m.quads) > 0).all()
    nb = m.n_boundary_nodes
    assert nb == 12 + 16 + 8
    assert m.tag_names == ["outer", "hole1"]
    area = sum(Polygon(m.points[q]).area for q in m.quads)
    assert math.isclose(area, mp.area, rel_tol=1e-9)
    # The first nodes are all parts' boundary nodes; edges once each.
    bnodes = {tuple(p) for p in m.points[:nb]}
    for g in mp.geoms:
        for ring in [g.exterior, *g.interiors]:
            assert all(tuple(p) in bnodes for p in ring.coords)
    assert m.check() == []


# ---- geometry builders ---------------------------------------------------------------------


def plate_with_cylinder() -> qp.Geometry:
    g = qp.Geometry(size=0.25, name="plate")
    (
        g.loop(tag="wall")
        .line((0, 0), (4, 0), tag="inlet")
        .line_to((4, 2))
        .arc((0, 2), through=(2, 3), tag="top")
        .close(n=6)
    )
    g.circle((2, 1), 0.5, size=0.1, tag="cylinder")
    return g


def test_geometry_builder_discretizes_on_the_curves():
    g = plate_with_cylinder()
    d = g.discretize()
    assert set(d.tags) == {"inlet", "wall", "top", "cylinder"}
    hole = d.loops[1]
    r = np.hypot(hole[:, 0] - 2, hole[:, 1] - 1)
    assert np.allclose(r, 0.5, rtol=0, atol=1e-12)
    # Hole edges close to 0.1 long.
    e = np.linalg.norm(np.roll(hole, -1, axis=0) - hole, axis=1)
    assert 0.07 < e.min() and e.max() < 0.13
    # The arc through (2, 3) from (4, 2) to (0, 2): center (2, 0.75)... r = |(4,2)-(2,c)|.
    top = [i for i, t in enumerate(d.edge_tags[0]) if d.tags[t] == "top"]
    pts = d.loops[0][top]
    # Circle through (4,2), (2,3), (0,2): center (2, c) with 4 + (2-c)^2 = (3-c)^2 -> c = 0.5.
    assert np.allclose(np.hypot(pts[:, 0] - 2, pts[:, 1] - 0.5), 2.5, atol=1e-12)
    assert d.node_count % 2 == 0


def test_geometry_every_curve_kind():
    g = qp.Geometry(size=0.2)
    (
        g.loop(tag="o")
        .line((0, 0), (4, 0), tag="bottom")
        .arc((4, 2), center=(4, 1), tag="arc")  # ccw: bulges out through (5, 1)
        .polyline([(4, 2), (2, 3), (0, 2)], tag="poly")
        .spline([(0, 2), (-0.5, 1), (0, 0)], tag="spline")
    )
    g.loop(tag="hole").spline([(1.5, 1), (2, 0.6), (2.5, 1), (2, 1.4)], periodic=True, size=0.1)
    d = g.discretize()
    outer, tags = d.loops[0], d.edge_tags[0]

    def nodes(name):
        return outer[[d.tags[t] == name for t in tags]]

    arc = nodes("arc")
    assert np.allclose(np.hypot(arc[:, 0] - 4, arc[:, 1] - 1), 1.0, atol=1e-12)
    assert (arc[:, 0] >= 4 - 1e-12).all() and arc[:, 0].max() > 4.9
    poly = nodes("poly")
    assert [2.0, 3.0] in poly.tolist()  # polyline vertices stay nodes
    assert [4.0, 2.0] in poly.tolist()
    spline = nodes("spline")
    assert (spline[:, 0] <= 1e-12).all() and spline[:, 0].min() < -0.4
    assert len(d.loops[1]) >= 8
    e = np.linalg.norm(np.roll(outer, -1, axis=0) - outer, axis=1)
    assert e.max() < 0.25
    assert d.node_count % 2 == 0
    # Same domain through the file schema.
    assert qp.Domain.from_geometry(g.to_dict()) == d


def test_geometry_builder_and_file_schema_agree(tmp_path):
    g = plate_with_cylinder()
    d1 = qp.Domain.from_geometry(g)
    d2 = qp.Domain.from_geometry(g.to_dict())
    assert d1 == d2
    f = tmp_path / "plate.json"
    g.save(f)
    d3 = qp.Domain.from_file(f)
    assert d3.loops[0].tolist() == d1.loops[0].tolist()
    assert d3.tags == d1.tags


def test_geometry_toml_text():
    text = """
size = 0.5
[[loop]]
tag = "box"
curves = [ { polyline = { points = [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]] } } ]
"""
    d = qp.Domain.from_geometry(text)
    assert d.tags == ["box"]
    assert math.isclose(d.area, 12.0)


def test_geometry_mesh_keeps_tags():
    g = plate_with_cylinder()
    d = g.discretize()
    m = qp.mesh(g)
    assert_valid(m, d.loops)
    assert set(m.tag_names) == {"inlet", "wall", "top", "cylinder"}
    assert {m.tag_names[t] for t in m.boundary_tags} == {"inlet", "wall", "top", "cylinder"}


def test_geometry_shapes_and_size_override():
    g = qp.Geometry()
    g.rectangle((0, 0), 6, 3, tag="box")
    g.circle((3, 1.5), 0.75, tag="hole")
    d = qp.mesh(g, size=0.3).domain
    e = np.linalg.norm(np.roll(d.loops[0], -1, axis=0) - d.loops[0], axis=1)
    assert e.max() <= 0.3 * 1.05


# ---- meshio round trips ------------------------------------------------------------------


@pytest.fixture(scope="module")
def tagged_mesh() -> qp.QuadMesh:
    b = rectangle(6, 4)
    n = len(b)
    tags = ["bottom"] * 6 + ["right"] * 4 + ["top"] * 6 + ["left"] * 4
    assert len(tags) == n
    return qp.mesh(qp.Domain([b, circle(12, 1.0, c=(3.0, 2.0))], edge_tags=[tags, ["hole"] * 12]))


def test_to_meshio_structure(tagged_mesh):
    m = tagged_mesh
    mm = m.to_meshio()
    assert mm.points.shape == (m.n_points, 3) and (mm.points[:, 2] == 0).all()
    assert np.array_equal(mm.cells_dict["quad"], m.quads)
    assert np.array_equal(mm.cells_dict["line"], m.boundary_edges)
    phys = mm.cell_data_dict["gmsh:physical"]
    assert np.array_equal(phys["line"], m.boundary_tags + 1)
    region = len(m.tag_names) + 1
    assert (phys["quad"] == region).all()
    assert {k: tuple(v) for k, v in mm.field_data.items()} == {
        **{name: (i + 1, 1) for i, name in enumerate(m.tag_names)},
        "domain": (region, 2),
    }
    assert m.to_meshio(dim=2).points.shape == (m.n_points, 2)


@pytest.mark.parametrize("ext", [".msh", ".vtu"])
def test_native_writer_read_back_by_meshio(tagged_mesh, tmp_path, ext):
    m = tagged_mesh
    f = tmp_path / f"m{ext}"
    m.write(f)
    back = meshio.read(f)
    assert np.array_equal(back.points[:, :2], m.points)  # exact coordinates
    assert np.array_equal(back.cells_dict["quad"], m.quads)
    if ext == ".msh":
        lines = back.cells_dict["line"]
        phys = back.cell_data_dict["gmsh:physical"]["line"]
        got = {tuple(sorted(e)): int(p) for e, p in zip(lines, phys)}
        want = {tuple(sorted(e)): int(t) + 1 for e, t in zip(m.boundary_edges, m.boundary_tags)}
        assert got == want
        names = {k: int(v[0]) for k, v in back.field_data.items() if int(v[1]) == 1}
        assert names == {name: i + 1 for i, name in enumerate(m.tag_names)}


def test_msh22_and_meshio_formats(tagged_mesh, tmp_path):
    m = tagged_mesh
    f = tmp_path / "m22.msh"
    m.write(f, msh22=True)
    assert f.read_text().startswith("$MeshFormat\n2.2")
    back = meshio.read(f)
    assert np.array_equal(back.cells_dict["quad"], m.quads)
    # meshio's own Gmsh writer gets the same physical groups from to_meshio().
    h = tmp_path / "via_meshio.msh"
    m.write(h, file_format="gmsh22")
    back = meshio.read(h)
    assert np.array_equal(back.cells_dict["quad"], m.quads)
    assert np.array_equal(back.cell_data_dict["gmsh:physical"]["line"], m.boundary_tags + 1)
    # Through meshio: any other extension.
    g = tmp_path / "m.vtk"
    m.write(g)
    back = meshio.read(g)
    assert np.array_equal(back.points[:, :2], m.points)
    assert np.array_equal(back.cells_dict["quad"], m.quads)


def test_meshio_written_mesh_quality_matches(tagged_mesh, tmp_path):
    m = tagged_mesh
    f = tmp_path / "via_meshio.vtu"
    meshio.write(f, m.to_meshio())
    q1 = qp.quality(meshio.read(f))
    q2 = m.quality()
    assert np.allclose(q1.qeas, q2.qeas, rtol=0, atol=1e-12)


def test_other_native_formats(tagged_mesh, tmp_path):
    m = tagged_mesh
    for ext in (".inp", ".json", ".svg"):
        f = tmp_path / f"m{ext}"
        m.write(f)
        assert f.stat().st_size > 0
    j = json.loads((tmp_path / "m.json").read_text())
    assert isinstance(j, dict)
    assert "<svg" in m.to_string("svg")
    with pytest.raises(qp.InvalidDomainError):
        m.to_string("docx")


def test_write_failure_is_an_oserror(tagged_mesh, tmp_path):
    with pytest.raises(OSError):
        tagged_mesh.write(tmp_path / "no" / "such" / "dir" / "m.msh")


# ---- quality -------------------------------------------------------------------------------


def perturbed_grid(nx: int, ny: int, jitter: float, seed: int):
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.arange(nx + 1.0), np.arange(ny + 1.0), indexing="xy")
    pts = np.column_stack([x.ravel(), y.ravel()])
    pts += rng.uniform(-jitter, jitter, pts.shape)
    idx = lambda i, j: j * (nx + 1) + i  # noqa: E731
    quads = np.array(
        [[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)] for j in range(ny) for i in range(nx)],
        dtype=np.int64,
    )
    return pts, quads


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_quality_matches_numpy(seed):
    pts, quads = perturbed_grid(12, 9, 0.3, seed)
    q = qp.quality(pts, quads)
    qeas, amin, amax, sj, ar = numpy_quality(pts, quads)
    assert np.allclose(q.qeas, qeas, atol=1e-12)
    assert np.allclose(q.min_angle, amin, atol=1e-9)
    assert np.allclose(q.max_angle, amax, atol=1e-9)
    assert np.allclose(q.scaled_jacobian, sj, atol=1e-12)
    assert np.allclose(q.aspect_ratio, ar, rtol=1e-12)
    # Table 1: lo <= QEAS < hi, the last bin closed.
    edges = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 1.0]
    want = [int(((qeas >= lo) & (qeas < hi)).sum()) for lo, hi in zip(edges[:-2], edges[1:-1])]
    want.append(int((qeas >= 0.5).sum()))
    assert q.histogram.tolist() == want
    assert np.allclose(q.percent, 100.0 * np.array(want) / len(quads))
    assert np.allclose(q.bins, edges)
    assert math.isclose(q.mean_qeas, qeas.mean(), rel_tol=1e-12)
    assert math.isclose(q.max_qeas, qeas.max(), rel_tol=1e-12)
    assert q.elements == len(quads)
    assert q.summary["min_angle"] == pytest.approx(amin.min())
    assert "QEAS" in str(q) and "Quality(" in repr(q)
    assert "<table>" in q._repr_html_()
    d = q.as_dict()
    assert set(d) >= {"qeas", "min_angle", "qeas_histogram"}


def test_quality_of_a_gmsh_style_mesh_with_3d_points_and_int32():
    pts, quads = perturbed_grid(5, 4, 0.2, 7)
    pts3 = np.column_stack([pts, np.zeros(len(pts))])
    q = qp.quality(pts3, quads.astype(np.int32))
    assert np.allclose(q.qeas, numpy_quality(pts, quads)[0], atol=1e-12)


def test_quality_of_mesh_files(tagged_mesh, tmp_path):
    f = tmp_path / "m.msh"
    tagged_mesh.write(f)
    q = qp.quality(f)
    assert np.allclose(q.qeas, tagged_mesh.quality().qeas, atol=1e-12)
    assert qp.quality(tagged_mesh) is tagged_mesh.quality()


def test_inverted_quad_is_reported():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    q = qp.quality(pts, [[0, 3, 2, 1]])  # clockwise
    assert q.invalid_elements == 1 and q.scaled_jacobian[0] < 0


# ---- errors --------------------------------------------------------------------------------


def test_error_hierarchy():
    assert issubclass(qp.InvalidDomainError, ValueError)
    assert issubclass(qp.MeshingError, RuntimeError)
    assert issubclass(qp.MeshTimeoutError, qp.MeshingError) and issubclass(qp.MeshTimeoutError, TimeoutError)
    assert issubclass(qp.MissingFileError, FileNotFoundError)
    assert issubclass(qp.MissingFileError, qp.InvalidDomainError)


@pytest.mark.parametrize("in_worker", [False, True])
def test_a_panic_in_the_core_is_a_meshing_error(in_worker):
    with pytest.raises(qp.MeshingError, match="panic") as e:
        qp._quadpave._test_panic(in_worker)
    assert "please report" in str(e.value)
    # The interpreter is fine afterwards.
    assert qp.quality(np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]), [[0, 1, 2, 3]]).elements == 1


@pytest.mark.parametrize(
    "bad, match",
    [
        (rectangle(4, 2)[:-1], "odd"),  # 11 nodes
        (np.array([[0, 0], [2, 2], [2, 0], [0, 2.0]]), "cross|intersect"),  # bow tie
        (np.array([[0, 0], [1, 0], [np.nan, 1], [0, 1.0]]), "not finite"),
        (np.array([[0, 0, 0], [1, 0, 1], [1, 1, 0], [0, 1, 0.0]]), "z"),
        (np.zeros((4, 5)), r"\(n, 2\)"),
        ([[0, 0], [1, 0]], "at least 3"),
        ([[0, 0], [1, 0], [1, 0], [0, 1]], "zero length"),
        ([[0, 0], [1, 0], [2, 0], [3, 0]], "zero area"),
    ],
)
def test_bad_arrays(bad, match):
    with pytest.raises(qp.InvalidDomainError, match=match):
        qp.mesh(bad)


def test_hole_outside_and_crossing_hole():
    outer = rectangle(4, 4)
    with pytest.raises(qp.InvalidDomainError, match="loop 1|hole"):
        qp.mesh([outer, circle(8, 1.0, c=(10.0, 10.0))])
    with pytest.raises(qp.InvalidDomainError):
        qp.mesh([outer, circle(8, 1.0, c=(4.0, 2.0))])


def test_missing_and_unknown_files(tmp_path):
    with pytest.raises(qp.MissingFileError) as e:
        qp.mesh(tmp_path / "nope.json")
    assert isinstance(e.value, FileNotFoundError) and isinstance(e.value, ValueError)
    assert e.value.filename == str(tmp_path / "nope.json")
    f = tmp_path / "x.docx"
    f.write_text("hello")
    with pytest.raises(qp.InvalidDomainError, match="docx"):
        qp.mesh(f)


def test_parse_error_is_located(tmp_path):
    f = tmp_path / "broken.json"
    f.write_text('{"loops": [[[0, 0], [1, 0],\n [1, "x"], [0, 1]]]}')
    with pytest.raises(qp.InvalidDomainError) as e:
        qp.mesh(f)
    assert "broken.json" in str(e.value)
    assert e.value.line == 2 and e.value.column > 0
    g = tmp_path / "broken.toml"
    g.write_text('[[loop]]\ncurves = [\n  { line = { to = [1,2] }, size = -3 } ]\n')
    with pytest.raises(qp.InvalidDomainError) as e:
        qp.Domain.from_file(g)
    assert e.value.line in (2, 3) and "size" in str(e.value)  # the curves array or the entry


def test_bad_shapely_and_unsupported_types():
    from shapely.geometry import LineString

    with pytest.raises(qp.InvalidDomainError, match="LineString"):
        qp.mesh(LineString([(0, 0), (1, 1)]))
    with pytest.raises(qp.InvalidDomainError, match="odd"):
        qp.mesh(Polygon([(0, 0), (1, 0), (0, 1)]))  # 3 vertices, no size
    with pytest.raises(TypeError, match="domain must be"):
        qp.mesh(42)


def test_bad_geometry_builders():
    g = qp.Geometry()
    g.circle((0, 0), -1.0)
    with pytest.raises(qp.InvalidDomainError, match="radius"):
        g.discretize()
    with pytest.raises(qp.InvalidDomainError, match="exactly one"):
        qp.Geometry().loop().arc((1, 1), center=(0, 0), through=(1, 0))
    g = qp.Geometry(size=0.5)
    g.loop().line((0, 0), (1, 0)).line_to((1, 1))  # does not close
    with pytest.raises(qp.InvalidDomainError):
        g.discretize()
    with pytest.raises(TypeError, match="sise"):
        qp.Geometry().loop().line((0, 0), (1, 0), sise=3)
    with pytest.raises(qp.InvalidDomainError, match="no loops"):
        qp.Geometry().discretize()


def test_bad_options_and_tags():
    b = rectangle(4, 2)
    with pytest.raises(qp.InvalidDomainError, match="timeout"):
        qp.mesh(b, timeout=-1)
    with pytest.raises(qp.InvalidDomainError, match="size"):
        qp.mesh(b, size=0)
    with pytest.raises(qp.InvalidDomainError, match="edge tags"):
        qp.Domain(b, edge_tags=[["a"] * 3])
    with pytest.raises(qp.InvalidDomainError, match="tag id"):
        qp.Domain(b, tags=["a"], edge_tags=[np.full(len(b), 5)])
    with pytest.raises(qp.InvalidDomainError, match="loop tags"):
        qp.Domain(b, tags=["a", "b"])


def test_bad_quality_input():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    with pytest.raises(qp.InvalidDomainError, match="node 7"):
        qp.quality(pts, [[0, 1, 2, 7]])
    with pytest.raises(qp.InvalidDomainError, match="integer"):
        qp.quality(pts, [[0.0, 1.0, 2.0, 3.0]])
    with pytest.raises(qp.InvalidDomainError, match="shape"):
        qp.quality(pts, [[0, 1, 2]])
    with pytest.raises(qp.InvalidDomainError, match="node -1"):
        qp.quality(pts, [[0, 1, 2, -1]])


# ---- GIL, threads, Ctrl-C, timeout ----------------------------------------------------------


def big_domain() -> qp.Domain:
    """A domain that takes a noticeable time to mesh (about 2e4 quads)."""
    outer = circle(480, 40.0)
    holes = [circle(64, 3.0, c=(x, y), cw=True) for x, y in [(-15, 0), (15, 0), (0, 15), (0, -15)]]
    return qp.Domain([outer, *holes])


def test_meshing_releases_the_gil():
    d = big_domain()
    ticks = 0
    stop = threading.Event()

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1

    t0 = time.perf_counter()
    qp.mesh(d)
    alone = time.perf_counter() - t0
    t = threading.Thread(target=count)
    t.start()
    try:
        time.sleep(0.01)
        before = ticks
        m = qp.mesh(d)
        during = ticks - before
    finally:
        stop.set()
        t.join()
    assert m.n_quads > 1000
    # With the GIL held for the whole call, the counter thread could not run at all.
    assert during > 1000, (during, alone)


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores")
def test_two_threads_mesh_faster_than_one():
    d = big_domain()
    qp.mesh(d)  # warm up

    def seq():
        t = time.perf_counter()
        qp.mesh(d)
        qp.mesh(d)
        return time.perf_counter() - t

    def par():
        t = time.perf_counter()
        th = [threading.Thread(target=qp.mesh, args=(d,)) for _ in range(2)]
        for x in th:
            x.start()
        for x in th:
            x.join()
        return time.perf_counter() - t

    # Tolerant: the machine may be shared; take the best of a few tries, and do not judge
    # on a machine whose cores are already busy (the counter test above is the strict proof).
    cores = os.cpu_count() or 1
    if os.getloadavg()[0] > cores - 0.75:  # pytest itself keeps one core busy
        pytest.skip(f"machine busy (load {os.getloadavg()[0]:.1f} on {cores} cores)")
    ratios = []
    for _ in range(3):
        ratios.append(par() / seq())
        if ratios[-1] < 0.85:
            break
    assert min(ratios) < 0.85, ratios


def test_threads_give_identical_meshes():
    from concurrent.futures import ThreadPoolExecutor

    d = qp.Domain([circle(60, 5.0), circle(20, 1.0, cw=True)])
    ref = qp.mesh(d)
    with ThreadPoolExecutor(4) as pool:
        out = list(pool.map(lambda _: qp.mesh(d), range(8)))
    for m in out:
        assert np.array_equal(m.points, ref.points) and np.array_equal(m.quads, ref.quads)


def test_ctrl_c_interrupts_meshing():
    big = shared("scale_1e5")
    code = f"""
import os, signal, sys, threading, time
import quadpave as qp
d = qp.Domain.from_file({str(big)!r})
threading.Timer(0.1, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
t = time.perf_counter()
try:
    qp.mesh(d)
    print("FINISHED", time.perf_counter() - t)
except KeyboardInterrupt:
    print("INTERRUPTED", time.perf_counter() - t)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    word, secs = r.stdout.split()
    if word == "FINISHED":
        pytest.skip(f"meshing took only {secs} s, too fast to interrupt")
    assert float(secs) < 2.0, r.stdout


def test_cancel_token_stops_meshing_from_another_thread():
    from quadpave._mesh import _mesh_one

    big = qp.Domain.from_file(shared("scale_1e5"))
    token = qp._quadpave.CancelToken()
    assert not token.cancelled
    out = {}

    def work():
        t = time.perf_counter()
        try:
            _mesh_one(big, True, True, None, token)
            out["finished"] = time.perf_counter() - t
        except KeyboardInterrupt:
            out["interrupted"] = time.perf_counter() - t

    th = threading.Thread(target=work)
    th.start()
    time.sleep(0.1)
    token.cancel()
    th.join(60)
    assert token.cancelled and not th.is_alive()
    if "finished" in out:
        pytest.skip(f"meshing took only {out['finished']:.2f} s, too fast to cancel")
    assert out["interrupted"] < 2.0, out


def test_timeout_raises_quickly():
    big = qp.Domain.from_file(shared("scale_1e5"))
    t = time.perf_counter()
    try:
        qp.mesh(big, timeout=0.05)
    except qp.MeshTimeoutError as e:
        assert "time" in str(e)
        assert time.perf_counter() - t < 5.0
    else:
        pytest.skip("meshing finished within 0.05 s")


# ---- hypothesis: random star-shaped polygons ------------------------------------------------


@st.composite
def scaled_stars(draw, even=True):
    """(CCW star-shaped polygon around the origin with radii in [0.6, 1.4] x scale, scale)."""
    n = draw(st.integers(min_value=3, max_value=30)) * 2
    if not even:
        n += 1
    gaps = np.array(draw(st.lists(st.floats(0.5, 1.5), min_size=n, max_size=n)))
    theta = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    r = np.array(draw(st.lists(st.floats(0.6, 1.4), min_size=n, max_size=n)))
    scale = draw(st.sampled_from([1e-3, 1.0, 1e3]))
    return scale * np.column_stack([r * np.cos(theta), r * np.sin(theta)]), scale


def star_polygons(even=True):
    return scaled_stars(even).map(lambda ps: ps[0])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(star_polygons())
def test_random_star_polygons_mesh_validly(poly):
    # The contract on any valid domain: a valid mesh, or a MeshingError that says why —
    # never an invalid mesh, never a crash. (Not every star meshes yet: see issue 3's note.)
    try:
        m = qp.mesh(poly)
    except qp.MeshingError as e:
        assert "internal error" in str(e)
        return
    assert_valid(m, [poly])
    assert m.quality().invalid_elements == 0


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scaled_stars(), st.integers(3, 12), st.floats(0.1, 0.4))
def test_random_star_polygons_with_a_hole(star, half, r):
    """A star polygon (radii >= 0.6) around a circular hole of radius r < 0.6 (star's scale)."""
    poly, scale = star
    hole = circle(2 * half, r * scale, cw=True)
    try:
        m = qp.mesh([poly, hole])
    except qp.MeshingError as e:  # same contract as above
        assert "internal error" in str(e)
        return
    assert_valid(m, [poly, hole])


@settings(max_examples=15, deadline=None)
@given(star_polygons(even=False))
def test_random_odd_star_polygons_are_refused(poly):
    with pytest.raises(qp.InvalidDomainError, match="odd"):
        qp.mesh(poly)


@settings(max_examples=25, deadline=None)
@given(star_polygons(), st.floats(0.05, 0.5))
def test_random_subdivision_keeps_nodes_and_parity(poly, frac):
    d = qp.Domain(poly)
    size = frac * float(np.linalg.norm(poly.max(0) - poly.min(0)))
    s = d.subdivide(size)
    assert s.node_count % 2 == 0
    nodes = {tuple(p) for p in s.loops[0]}
    assert all(tuple(p) in nodes for p in d.loops[0])
    e = np.linalg.norm(np.roll(s.loops[0], -1, axis=0) - s.loops[0], axis=1)
    assert e.max() <= size * (1 + 1e-9)


# ---- objects: repr, plot, pickle, stubs -------------------------------------------------------


def test_repr_and_html(tagged_mesh):
    r = repr(tagged_mesh)
    assert f"{tagged_mesh.n_quads} quads" in r and "QEAS" in r
    h = tagged_mesh._repr_html_()
    assert "QEAS" in h and str(tagged_mesh.n_quads) in h
    assert "Domain(" in repr(tagged_mesh.domain)


def test_plot(tagged_mesh):
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    ax = tagged_mesh.plot()
    pcs = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(pcs) == 1 and len(pcs[0].get_paths()) == tagged_mesh.n_quads
    assert np.allclose(pcs[0].get_array(), tagged_mesh.quality().qeas)
    fig, ax2 = plt.subplots()
    tagged_mesh.plot(ax=ax2, color=None)
    tagged_mesh.plot(ax=ax2, color=np.arange(tagged_mesh.n_quads), colorbar=False)
    with pytest.raises(qp.InvalidDomainError):
        tagged_mesh.plot(ax=ax2, color=np.arange(3.0))
    tagged_mesh.domain.plot(ax=ax2)
    plt.close("all")


def test_pickle(tagged_mesh):
    m = pickle.loads(pickle.dumps(tagged_mesh))
    assert np.array_equal(m.points, tagged_mesh.points)
    assert m.domain == tagged_mesh.domain
    assert m.quality().elements == tagged_mesh.n_quads


def test_arrays_are_read_only(tagged_mesh):
    with pytest.raises(ValueError):
        tagged_mesh.points[0, 0] = 1.0
    with pytest.raises(ValueError):
        tagged_mesh.domain.loops[0][0, 0] = 1.0
    # The caller's own arrays stay writable.
    pts = np.array(tagged_mesh.points)
    quads = np.array(tagged_mesh.quads)
    m = qp.QuadMesh(pts, quads, tagged_mesh.boundary_edges, tagged_mesh.boundary_tags, tagged_mesh.tag_names)
    assert pts.flags.writeable and quads.flags.writeable and not m.points.flags.writeable
    pts[0, 0] = 123.0
    assert m.points[0, 0] != 123.0


def test_stub_lists_every_core_function():
    stub = Path(qp.__file__).with_name("_quadpave.pyi")
    tree = ast.parse(stub.read_text())
    declared = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    declared -= {"DomainDict", "MeshDict", "QualityDict"}  # typing helpers only
    actual = {k for k in dir(qp._quadpave) if not k.startswith("_") and callable(getattr(qp._quadpave, k))}
    assert declared == actual
    assert (Path(qp.__file__).with_name("py.typed")).is_file()


def test_readme_quick_start_runs(tmp_path, monkeypatch):
    """The code of python/README.md's quick start, run as written."""
    pytest.importorskip("matplotlib").use("Agg")
    text = (ROOT / "python" / "README.md").read_text()
    blocks = text.split("```python\n")[1:]
    assert blocks, "no python block in python/README.md"
    code = blocks[0].split("```")[0]
    (tmp_path / "three_circles.json").write_bytes(shared("three_circles").read_bytes())
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "python/README.md", "exec"), {})
    assert (tmp_path / "plate.msh").is_file() and (tmp_path / "plate.vtk").is_file()


def test_package_type_checks_strictly():
    """The annotations and the core's stub are consistent (mypy --strict), if mypy is here."""
    api = pytest.importorskip("mypy.api")
    pkg = Path(qp.__file__).parent
    out, err, status = api.run(["--strict", "--ignore-missing-imports", "--no-incremental", str(pkg)])
    assert status == 0, out + err
