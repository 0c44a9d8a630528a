"""The Python API against Gmsh itself (the `gmsh` module): quality of Gmsh's quad meshes,
Gmsh 1D boundary meshes as input, and our .msh files opened by Gmsh."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import quadpave as qp

gmsh = pytest.importorskip("gmsh")

from test_api import assert_valid, numpy_quality  # noqa: E402


class Gmsh:
    """gmsh.initialize/finalize around a block, quiet."""

    def __enter__(self):
        gmsh.initialize(["-noenv"], readConfigFiles=False)
        gmsh.option.setNumber("General.Terminal", 0)
        return gmsh

    def __exit__(self, *exc):
        gmsh.finalize()


def plate_model(size: float) -> None:
    """4 x 3 plate with a hole; physical groups outer, hole (1D) and plate (2D)."""
    gmsh.model.add("plate")
    rect = gmsh.model.occ.addRectangle(0, 0, 0, 4, 3)
    hole = gmsh.model.occ.addDisk(1.6, 1.4, 0, 0.7, 0.7)
    out, _ = gmsh.model.occ.cut([(2, rect)], [(2, hole)])
    gmsh.model.occ.synchronize()
    surf = out[0][1]
    curves = [c for _, c in gmsh.model.getBoundary([(2, surf)], oriented=False)]
    # OCC reports the disk's edge as "Circle" or "Ellipse" depending on the Gmsh version.
    circle = [c for c in curves if gmsh.model.getType(1, c) in ("Circle", "Ellipse")]
    assert circle, [gmsh.model.getType(1, c) for c in curves]
    straight = [c for c in curves if c not in circle]
    gmsh.model.setPhysicalName(1, gmsh.model.addPhysicalGroup(1, straight), "outer")
    gmsh.model.setPhysicalName(1, gmsh.model.addPhysicalGroup(1, circle), "hole")
    gmsh.model.setPhysicalName(2, gmsh.model.addPhysicalGroup(2, [surf]), "plate")
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.option.setNumber("Mesh.MeshSizeMin", size)


def gmsh_arrays():
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {int(t): i for i, t in enumerate(tags)}
    pts = coords.reshape(-1, 3)
    etypes, _, enodes = gmsh.model.mesh.getElements(2)
    quads = [np.vectorize(index.get)(n.reshape(-1, 4)) for t, n in zip(etypes, enodes) if t == 3]
    return pts, np.concatenate(quads).astype(np.int64)


def test_quality_of_gmsh_quads_matches_numpy():
    with Gmsh():
        plate_model(0.2)
        gmsh.option.setNumber("Mesh.Algorithm", 8)
        gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.model.mesh.generate(2)
        pts, quads = gmsh_arrays()
    assert len(quads) > 100
    q = qp.quality(pts, quads)  # (n, 3) points with z = 0, as Gmsh gives them
    qeas, amin, amax, sj, ar = numpy_quality(pts[:, :2], quads)
    assert np.allclose(q.qeas, qeas, atol=1e-12)
    assert np.allclose(q.min_angle, amin, atol=1e-9) and np.allclose(q.max_angle, amax, atol=1e-9)
    assert np.allclose(q.scaled_jacobian, sj, atol=1e-12)
    assert np.allclose(q.aspect_ratio, ar, rtol=1e-12)
    assert q.elements == len(quads)


def test_gmsh_1d_boundary_mesh_as_input(tmp_path: Path):
    f = tmp_path / "plate_1d.msh"
    with Gmsh():
        plate_model(0.25)
        gmsh.model.mesh.generate(1)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.write(str(f))
    # Gmsh writes 16 significant digits, so compare with the coordinates as written (the
    # file's text read by meshio): those must be kept bit for bit.
    import meshio

    written = meshio.read(f)
    gmsh_nodes = {tuple(p) for p in written.points[np.unique(written.cells_dict["line"])][:, :2]}
    d = qp.Domain.from_file(f)
    assert set(d.tags) >= {"outer", "hole"}
    assert len(d.loops) == 2
    assert {tuple(p) for p in d.boundary_points()} == gmsh_nodes
    m = qp.mesh(f)
    assert_valid(m, d.loops)
    assert set(m.tag_names) >= {"outer", "hole"}


def test_our_msh_opens_in_gmsh(tmp_path: Path):
    from test_api import circle, rectangle

    b = rectangle(6, 4)
    tags = ["bottom"] * 6 + ["right"] * 4 + ["top"] * 6 + ["left"] * 4
    m = qp.mesh(qp.Domain([b, circle(12, 1.0, c=(3.0, 2.0))], edge_tags=[tags, ["hole"] * 12], region="plate"))
    f = tmp_path / "ours.msh"
    m.write(f)
    with Gmsh():
        gmsh.open(str(f))
        groups = {gmsh.model.getPhysicalName(dim, tag): (dim, tag) for dim, tag in gmsh.model.getPhysicalGroups()}
        assert set(groups) == {"bottom", "right", "top", "left", "hole", "plate"}
        pts, quads = gmsh_arrays()
        counts = {}
        for name, (dim, tag) in groups.items():
            n = 0
            for ent in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                _, etags, _ = gmsh.model.mesh.getElements(dim, ent)
                n += sum(len(t) for t in etags)
            counts[name] = n
    assert np.array_equal(pts[:, :2][quads], m.points[m.quads])
    assert counts["plate"] == m.n_quads
    for name in ("bottom", "right", "top", "left", "hole"):
        assert counts[name] == int((m.boundary_tags == m.tag_names.index(name)).sum())
