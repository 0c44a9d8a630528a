"""scripts/bench.py: the overview table's ratios (issue 6's targets) and the run counts."""
import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("bench", ROOT / "scripts" / "bench.py")
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)


def result(qp_ms, quads, gmsh_ms, tri_ms, tris):
    return {
        "domain": "d",
        "quadpave": {"time_s": qp_ms / 1e3, "quality": {"elements": quads, "max_qeas": 0.3}},
        "gmsh": {"time_s": gmsh_ms / 1e3, "quads": 10, "triangles": 0} if gmsh_ms else
        {"error": "time-out after 210 s"},
        "triangle": {"time_s": 1e-3, "triangles": 5},
        "triangle_matched": {"time_s": tri_ms / 1e3, "triangles": tris},
    }


def columns(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def test_the_overview_gives_both_ratios_of_the_targets():
    # quadpave 1000 quads in 20 ms (50k/s), Gmsh 300 ms, Triangle 6000 tris in 4 ms (1.5M/s).
    out = bench.overview_table([result(20.0, 1000, 300.0, 4.0, 6000)])
    head, row = columns(out[0]), columns(out[2])
    assert len(head) == len(row) == 11
    assert row[head.index("Gmsh time / quadpave time")] == "15.0"
    assert row[-1] == "30.0"


def test_a_failed_mesher_has_no_ratio():
    row = columns(bench.overview_table([result(20.0, 1000, None, 4.0, 6000)])[2])
    assert row[2] == "failed"
    assert row[-2] == "–"
    assert row[-1] == "30.0"


def test_gmsh_alone_runs_once_on_a_million():
    assert bench.runs_for("scale_1e6", 5, "gmsh") == 1
    assert bench.runs_for("scale_1e6", 5, "quadpave") == 3
    assert bench.runs_for("scale_1e6", 5, "triangle") == 3
    assert bench.runs_for("scale_1e5", 5, "gmsh") == 3
    assert bench.runs_for("pit", 5, "gmsh") == 5
