"""End-to-end tests of the `quadpave` command line against independent tools.

* `quadpave quality` on quad meshes written by Gmsh itself (Frontal-Delaunay for quads +
  Blossom recombination), in MSH 4.1 and 2.2, and as VTU written by meshio: the report must
  match numbers computed here with numpy from Gmsh's own node and element arrays.
* `quadpave mesh` writers read back with meshio: points, quads and physical tags.

The binary is $QUADPAVE_BIN (set by scripts/test.sh), else target/{debug,release}/quadpave,
else built with cargo.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import gmsh
import meshio
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT.parent / "shared" / "domains"

# Upper bounds of the QEAS bins of the paper's Table 1 (lo <= QEAS < hi; the last includes 1).
QEAS_BINS = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 1.0]


# ---- helpers ------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def quadpave_bin() -> Path:
    env = os.environ.get("QUADPAVE_BIN")
    if env:
        p = Path(env)
        assert p.is_file(), f"QUADPAVE_BIN={env} does not exist"
        return p
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "quadpave"
        if p.is_file():
            return p
    subprocess.run(["cargo", "build", "-q", "-p", "quadpave-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "quadpave"


# A mesher that loops must fail the test quickly, not hang the suite: `mesh` runs get a
# time-out (exit code 3), and every run a hard limit.
MESH_TIMEOUT_S = 120


def run(binary: Path, *args: str | Path) -> subprocess.CompletedProcess:
    extra = ["--timeout", str(MESH_TIMEOUT_S)] if args and args[0] == "mesh" else []
    return subprocess.run(
        [str(binary), *map(str, args), *extra],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=MESH_TIMEOUT_S + 60,
    )


def quality_json(binary: Path, mesh: Path) -> dict:
    r = run(binary, "quality", "--json", mesh)
    assert r.returncode == 0, f"{mesh}: exit {r.returncode}: {r.stderr}"
    assert "panicked" not in r.stderr
    return json.loads(r.stdout)


def quad_measures(points: np.ndarray, quads: np.ndarray) -> dict[str, np.ndarray]:
    """Per-quad measures of convex quads, computed independently of quadpave.

    Angles via arccos of the corner's edge vectors (orientation-free, exact for convex
    quads); QEAS per paper eq. 2 with a characteristic angle of 90 degrees.
    """
    p = points[quads][:, :, :2]  # (n, 4, 2)
    u = np.roll(p, -1, axis=1) - p  # to the next corner
    v = np.roll(p, 1, axis=1) - p  # to the previous corner
    lu = np.linalg.norm(u, axis=2)
    lv = np.linalg.norm(v, axis=2)
    cross = u[:, :, 0] * v[:, :, 1] - u[:, :, 1] * v[:, :, 0]
    # Convexity (all corners turn the same way) makes the arccos angles the interior ones.
    assert (np.all(cross > 0, axis=1) | np.all(cross < 0, axis=1)).all(), "non-convex quad"
    cos = np.clip((u * v).sum(axis=2) / (lu * lv), -1.0, 1.0)
    ang = np.degrees(np.arccos(cos))
    amin, amax = ang.min(axis=1), ang.max(axis=1)
    return {
        "qeas": np.clip(np.maximum((amax - 90.0) / 90.0, (90.0 - amin) / 90.0), 0.0, 1.0),
        "min_angle": amin,
        "max_angle": amax,
        "scaled_jacobian": (np.abs(cross) / (lu * lv)).min(axis=1),
        "aspect_ratio": lu.max(axis=1) / lu.min(axis=1),
    }


def node_counts(quads: np.ndarray) -> dict:
    """Used, boundary and interior nodes and interior valences from the quads' edges."""
    e = np.stack([quads, np.roll(quads, -1, axis=1)], axis=2).reshape(-1, 2)
    e = np.sort(e, axis=1)
    edges, uses = np.unique(e, axis=0, return_counts=True)
    used = np.unique(quads)
    boundary = np.unique(edges[uses == 1])
    nodes, valence = np.unique(edges, return_counts=True)
    interior_valence = valence[~np.isin(nodes, boundary)]
    return {
        "elements": len(quads),
        "nodes": len(used),
        "boundary_nodes": len(boundary),
        "interior_nodes": len(used) - len(boundary),
        "irregular_interior_nodes": int((interior_valence != 4).sum()),
        "valence_histogram": np.bincount(interior_valence).tolist(),
    }


def histogram(qeas: np.ndarray) -> list[int]:
    counts = []
    for i, (lo, hi) in enumerate(zip(QEAS_BINS[:-1], QEAS_BINS[1:])):
        last = i == len(QEAS_BINS) - 2
        counts.append(int(((qeas >= lo) & ((qeas <= hi) if last else (qeas < hi))).sum()))
    return counts


def assert_report_matches(report: dict, points: np.ndarray, quads: np.ndarray) -> None:
    """The CLI's JSON report against numpy on the same points and quads."""
    want = node_counts(quads)
    for key, value in want.items():
        assert report[key] == value, f"{key}: {report[key]} != {value}"
    assert report["irregular_percent"] == pytest.approx(
        100.0 * want["irregular_interior_nodes"] / want["interior_nodes"]
    )
    assert report["invalid_elements"] == 0
    m = quad_measures(points, quads)

    def close(got: float, value: float, key: str) -> None:
        assert got == pytest.approx(value, rel=1e-9, abs=1e-9), f"{key}: {got} != {value}"

    close(report["mean_qeas"], m["qeas"].mean(), "mean_qeas")
    close(report["max_qeas"], m["qeas"].max(), "max_qeas")
    close(report["min_angle"], m["min_angle"].min(), "min_angle")
    close(report["max_angle"], m["max_angle"].max(), "max_angle")
    close(report["min_scaled_jacobian"], m["scaled_jacobian"].min(), "min_scaled_jacobian")
    close(report["max_aspect_ratio"], m["aspect_ratio"].max(), "max_aspect_ratio")
    assert report["stretched_elements"] == int((m["aspect_ratio"] > 10.0).sum())
    bins = report["qeas_histogram"]
    assert [b["count"] for b in bins] == histogram(m["qeas"])
    assert [b["from"] for b in bins] == QEAS_BINS[:-1]
    assert [b["to"] for b in bins] == QEAS_BINS[1:]
    assert sum(b["percent"] for b in bins) == pytest.approx(100.0)


# ---- a real Gmsh quad mesh ----------------------------------------------------------------


class GmshMesh:
    def __init__(self, points: np.ndarray, quads: np.ndarray, triangles: int, files: dict[str, Path]):
        self.points = points
        self.quads = quads
        self.triangles = triangles
        self.files = files


def gmsh_plate(folder: Path, recombine: bool = True, binary_too: bool = False) -> GmshMesh:
    """A 4x3 plate with a round hole, meshed by Gmsh, written as MSH 4.1 and 2.2."""
    try:
        gmsh.initialize(interruptible=False)
    except TypeError:  # older gmsh
        gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("plate")
        rect = gmsh.model.occ.addRectangle(0, 0, 0, 4, 3)
        hole = gmsh.model.occ.addDisk(1.6, 1.4, 0, 0.7, 0.7)
        out, _ = gmsh.model.occ.cut([(2, rect)], [(2, hole)])
        gmsh.model.occ.synchronize()
        surf = out[0][1]
        curves = [c for _, c in gmsh.model.getBoundary([(2, surf)], oriented=False)]
        circle = [c for c in curves if gmsh.model.getType(1, c) == "Circle"]
        straight = [c for c in curves if c not in circle]
        gmsh.model.setPhysicalName(1, gmsh.model.addPhysicalGroup(1, straight), "outer")
        gmsh.model.setPhysicalName(1, gmsh.model.addPhysicalGroup(1, circle), "hole")
        gmsh.model.setPhysicalName(2, gmsh.model.addPhysicalGroup(2, [surf]), "plate")
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.22)
        gmsh.option.setNumber("Mesh.Algorithm", 8)  # Frontal-Delaunay for quads
        if recombine:
            gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)  # Blossom
            gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.model.mesh.generate(2)

        tags, coords, _ = gmsh.model.mesh.getNodes()
        index = {int(t): i for i, t in enumerate(tags)}
        points = coords.reshape(-1, 3)
        etypes, _, enodes = gmsh.model.mesh.getElements(2)
        quads = np.zeros((0, 4), dtype=np.int64)
        triangles = 0
        for t, nodes in zip(etypes, enodes):
            if t == 3:  # 4-node quadrangle
                quads = np.array([index[int(n)] for n in nodes], dtype=np.int64).reshape(-1, 4)
            elif t == 2:  # 3-node triangle
                triangles += len(nodes) // 3

        files = {}
        for version in ("4.1", "2.2"):
            gmsh.option.setNumber("Mesh.MshFileVersion", float(version))
            gmsh.option.setNumber("Mesh.Binary", 0)
            files[version] = folder / f"plate-{version}.msh"
            gmsh.write(str(files[version]))
        if binary_too:
            gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
            gmsh.option.setNumber("Mesh.Binary", 1)
            files["binary"] = folder / "plate-binary.msh"
            gmsh.write(str(files["binary"]))
            gmsh.option.setNumber("Mesh.Binary", 0)
    finally:
        gmsh.finalize()
    return GmshMesh(points, quads, triangles, files)


@pytest.fixture(scope="module")
def plate(tmp_path_factory) -> GmshMesh:
    return gmsh_plate(tmp_path_factory.mktemp("gmsh"), binary_too=True)


# ---- quadpave quality ---------------------------------------------------------------------


@pytest.mark.parametrize("version", ["4.1", "2.2"])
def test_quality_of_gmsh_quad_mesh_matches_numpy(quadpave_bin, plate, version):
    assert len(plate.quads) > 200, "Gmsh made too few quads for a meaningful test"
    report = quality_json(quadpave_bin, plate.files[version])
    assert_report_matches(report, plate.points, plate.quads)
    # A hole means a second boundary: some interior nodes are irregular in any Gmsh mesh of
    # this size, and the boundary has nodes on both the rectangle and the circle.
    assert report["boundary_nodes"] > 40


def test_quality_text_report(quadpave_bin, plate):
    r = run(quadpave_bin, "quality", plate.files["4.1"])
    assert r.returncode == 0, r.stderr
    assert re.search(rf"elements\s+{len(plate.quads)}\n", r.stdout), r.stdout
    assert "QEAS" in r.stdout and str(plate.files["4.1"]) in r.stdout


def test_both_msh_versions_give_the_same_report(quadpave_bin, plate):
    assert quality_json(quadpave_bin, plate.files["4.1"]) == quality_json(quadpave_bin, plate.files["2.2"])


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "binary"])
def test_quality_of_meshio_vtu(quadpave_bin, plate, tmp_path, binary):
    m = meshio.read(plate.files["4.1"])
    vtu = tmp_path / "plate.vtu"
    meshio.write(vtu, meshio.Mesh(m.points, [("quad", m.get_cells_type("quad"))]), binary=binary)
    report = quality_json(quadpave_bin, vtu)
    back = meshio.read(vtu)
    assert_report_matches(report, back.points, back.get_cells_type("quad"))
    assert report["elements"] == len(plate.quads)


def test_triangles_are_reported_not_silently_dropped(quadpave_bin, tmp_path):
    tri = gmsh_plate(tmp_path, recombine=False)
    assert len(tri.quads) == 0 and tri.triangles > 0
    r = run(quadpave_bin, "quality", tri.files["4.1"])
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("error: ") and re.search("quadr(ilateral|angle)", r.stderr), r.stderr
    assert str(tri.files["4.1"]) in r.stderr
    assert "panicked" not in r.stderr


def test_unsupported_binary_msh_is_an_input_error(quadpave_bin, plate):
    r = run(quadpave_bin, "quality", plate.files["binary"])
    if r.returncode == 0:  # a reader that supports binary MSH must then be right
        assert_report_matches(quality_json(quadpave_bin, plate.files["binary"]), plate.points, plate.quads)
    else:
        assert r.returncode == 2, r.stderr
        assert r.stderr.startswith("error: ") and str(plate.files["binary"]) in r.stderr
        assert "panicked" not in r.stderr


# ---- quadpave mesh + meshio round trip (needs the paver) -----------------------------------


def domain_loops(name: str) -> list[np.ndarray]:
    data = json.loads((DOMAINS / f"{name}.json").read_text())
    return [np.array(loop, dtype=float) for loop in data["loops"]]


def test_mesh_outputs_round_trip_through_meshio(quadpave_bin, tmp_path):
    name = "three_circles"
    msh, vtu, msh22 = tmp_path / f"{name}.msh", tmp_path / f"{name}.vtu", tmp_path / f"{name}-22.msh"
    r = run(quadpave_bin, "mesh", DOMAINS / f"{name}.json", "-o", msh, "-o", vtu, "--quiet")
    assert r.returncode == 0, r.stderr
    r = run(quadpave_bin, "mesh", DOMAINS / f"{name}.json", "-o", msh22, "--msh22", "--quiet")
    assert r.returncode == 0, r.stderr

    loops = domain_loops(name)
    boundary = np.concatenate(loops)
    nb = len(boundary)
    a, b, c = meshio.read(msh), meshio.read(vtu), meshio.read(msh22)
    for m in (a, b, c):
        # Boundary nodes first, bit for bit, in loop order; a flat mesh.
        assert np.array_equal(m.points[:nb, :2], boundary)
        assert m.points.shape[1] == 2 or np.all(m.points[:, 2] == 0.0)
        assert np.array_equal(m.points[:, :2], a.points[:, :2])
    qa, qb, qc = (m.get_cells_type("quad") for m in (a, b, c))
    assert len(qa) > 0
    assert np.array_equal(qa, qb) and np.array_equal(qa, qc)

    # The same report from the file as from quadpave's own arrays.
    report = quality_json(quadpave_bin, msh)
    assert_report_matches(report, a.points, qa)
    assert report["boundary_nodes"] == nb

    # Physical groups: every loop's edges as line elements tagged with the loop's name.
    names = {tag: nm for nm, (tag, dim) in ((k, v[:2]) for k, v in a.field_data.items()) if dim == 1}
    assert sorted(names.values()) == ["hole1", "hole2", "hole3", "outer"]
    lines = a.get_cells_type("line")
    phys = np.concatenate(
        [d for blk, d in zip(a.cells, a.cell_data["gmsh:physical"]) if blk.type == "line"]
    )
    assert len(lines) == nb
    start = 0
    for i, loop in enumerate(loops):
        want_name = "outer" if i == 0 else f"hole{i}"
        idx = np.arange(start, start + len(loop))
        want = {tuple(sorted((int(p), int(q)))) for p, q in zip(idx, np.roll(idx, -1))}
        got = {tuple(sorted(map(int, e))) for e, t in zip(lines, phys) if names[int(t)] == want_name}
        assert got == want, f"loop {i} ({want_name})"
        start += len(loop)
    # The region is a 2D physical group holding every quad.
    surf = [k for k, v in a.field_data.items() if v[1] == 2]
    assert len(surf) == 1


def test_geometry_tags_reach_the_msh_physical_groups(quadpave_bin, tmp_path):
    """examples/three_circles.toml: curve tags become named 1D physical groups on the right
    edges, the region a named 2D group."""
    msh = tmp_path / "tc.msh"
    r = run(quadpave_bin, "mesh", ROOT / "examples" / "three_circles.toml", "-o", msh, "--quiet")
    assert r.returncode == 0, r.stderr
    m = meshio.read(msh)
    dims = {name: int(v[1]) for name, v in m.field_data.items()}
    assert dims == {
        "wall": 1, "inlet": 1, "outlet": 1, "cylinder1": 1, "cylinder2": 1, "cylinder3": 1, "fluid": 2,
    }
    by_tag = {int(v[0]): name for name, v in m.field_data.items()}
    lines = m.get_cells_type("line")
    phys = np.concatenate([d for blk, d in zip(m.cells, m.cell_data["gmsh:physical"]) if blk.type == "line"])
    xy = m.points[:, :2]
    on = {
        "inlet": lambda p: np.isclose(p[:, 0], 0.0, atol=1e-12),
        "outlet": lambda p: np.isclose(p[:, 0], 30.0, atol=1e-12),
        "wall": lambda p: np.isclose(p[:, 1], 0.0, atol=1e-12) | np.isclose(p[:, 1], 12.0, atol=1e-12),
    }
    for k, cx in enumerate([7.5, 15.0, 22.5], start=1):
        on[f"cylinder{k}"] = lambda p, cx=cx: np.isclose(np.hypot(p[:, 0] - cx, p[:, 1] - 6.0), 1.5, rtol=1e-9)
    for tag in np.unique(phys):
        name = by_tag[int(tag)]
        ends = xy[lines[phys == tag].ravel()]
        assert on[name](ends).all(), f"an edge tagged {name} is not on its curve"
    # Every boundary edge of the quads is a tagged line, and the quads fill the domain.
    quads = m.get_cells_type("quad")
    e = np.sort(np.stack([quads, np.roll(quads, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    edges, uses = np.unique(e, axis=0, return_counts=True)
    assert {tuple(x) for x in edges[uses == 1]} == {tuple(x) for x in np.sort(lines, axis=1)}
    p = xy[quads]
    area = 0.5 * np.sum(p[:, :, 0] * np.roll(p[:, :, 1], -1, axis=1) - np.roll(p[:, :, 0], -1, axis=1) * p[:, :, 1])
    assert area == pytest.approx(30 * 12 - 3 * np.pi * 1.5**2, rel=2e-3)
    c = run(quadpave_bin, "check", "--json", ROOT / "examples" / "three_circles.toml")
    assert area == pytest.approx(json.loads(c.stdout)["area"], rel=1e-9)
