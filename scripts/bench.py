#!/usr/bin/env python3
"""Benchmark quadpave against Gmsh (Frontal-Delaunay + Blossom recombination) and Triangle
on the same pre-discretized boundary nodes (../shared/domains/*.json).

Run through scripts/bench.sh, which sets up the virtual environment and builds quadpave.
Each mesher runs in its own subprocess with a time-out, so a hang or a crash on one domain is
recorded in the table ("failed: ...") and the benchmark goes on.

Quality is measured by the same code for both quad meshers: `quadpave quality MESH --json`
on the mesh each of them wrote. Timings are medians of a few runs on one machine.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_DOMAINS = REPO.parent / "shared" / "domains"
# The release build of scripts/bench.sh (it honours CARGO_TARGET_DIR, relative to the repository).
QUADPAVE = REPO / os.environ.get("CARGO_TARGET_DIR", "target") / "release" / "quadpave"
# quadpave runs on one thread like Gmsh and Triangle (its parallel quality evaluation and
# final check would otherwise use every core).
ONE_THREAD = {**os.environ, "RAYON_NUM_THREADS": "1"}
# Domains without an all-quad mesh on their given nodes (by design); not a benchmark.
SKIP = {"odd"}
# Too slow for Gmsh (Blossom) in a quick run.
QUICK_SKIP_GMSH = {"scale_1e5", "scale_1e6"}
# Gmsh element type numbers (Gmsh reference manual, MSH format).
GMSH_TRIANGLE, GMSH_QUAD = 2, 3

TOOLS = ("quadpave", "gmsh", "triangle", "triangle_matched")
LABEL = {"quadpave": "quadpave", "gmsh": "Gmsh", "triangle": "Triangle",
         "triangle_matched": "Triangle, area-matched"}
MAX_ERROR = 200  # characters of an error message kept in the table


# --------------------------------------------------------------------------- domain geometry


def load_loops(path: Path) -> list[list[tuple[float, float]]]:
    data = json.loads(path.read_text())
    return [[(float(x), float(y)) for x, y in loop] for loop in data["loops"]]


def local_spacing(loop: list[tuple[float, float]]) -> list[float]:
    """Mean length of the two boundary edges at each node: the mesh size Gmsh should use there."""
    n = len(loop)
    seg = [_dist(loop[i], loop[(i + 1) % n]) for i in range(n)]
    return [0.5 * (seg[i - 1] + seg[i]) for i in range(n)]


def _dist(a, b) -> float:
    return ((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5


def point_in_polygon(p, poly) -> bool:
    """Even-odd rule; used only to place Triangle's hole seeds, re-checked with margins."""
    x, y = p
    inside = False
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if xc > x:
                inside = not inside
    return inside


def hole_seed(loop: list[tuple[float, float]]) -> tuple[float, float]:
    """A point strictly inside a hole loop: step off an edge midpoint towards the inside,
    shrinking the step until the point is inside the polygon (works for any simple polygon)."""
    n = len(loop)
    # the longest edge gives the most room
    i = max(range(n), key=lambda k: _dist(loop[k], loop[(k + 1) % n]))
    a, b = loop[i], loop[(i + 1) % n]
    mx, my = 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = _dist(a, b)
    nx, ny = -dy / length, dx / length  # left normal
    step = length
    while step > 1e-9 * length:
        for sign in (1.0, -1.0):
            p = (mx + sign * step * nx, my + sign * step * ny)
            if point_in_polygon(p, loop):
                return p
        step *= 0.5
    raise ValueError("could not place a seed point inside a hole loop")


# --------------------------------------------------------------------------- workers


def run_quadpave(domain: Path, runs: int, timeout: float, workdir: Path) -> dict:
    out = workdir / "quadpave.msh"
    rep = workdir / "quadpave_report.json"
    walls, totals = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(
                [str(QUADPAVE), "mesh", str(domain), "-o", str(out), "--json-report", str(rep),
                 "--quiet", "--timeout", str(timeout)],
                capture_output=True, text=True, timeout=timeout + 30, env=ONE_THREAD,
            )
        except subprocess.TimeoutExpired:
            # A hang that its own --timeout did not stop: data for the table, not a crash.
            return {"error": f"time-out after {timeout + 30:.0f} s (killed)"}
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            return {"error": first_line(proc.stderr) or f"exit code {proc.returncode}"}
        report = json.loads(rep.read_text())
        walls.append(wall)
        # The pipeline ends with the quality evaluation, which the CLI times apart.
        totals.append(report["timings_s"]["total"] + report["timings_s"]["quality"])
    return {
        "time_s": statistics.median(totals),
        "wall_s": statistics.median(walls),
        "runs": runs,
        "mesh": str(out),
    }


def run_gmsh(domain: Path, runs: int, workdir: Path) -> dict:
    import gmsh

    loops = load_loops(domain)
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(domain.stem)
        curve_loops = []
        for loop in loops:
            sizes = local_spacing(loop)
            pts = [gmsh.model.geo.addPoint(x, y, 0.0, h) for (x, y), h in zip(loop, sizes)]
            lines = [gmsh.model.geo.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
            curve_loops.append(gmsh.model.geo.addCurveLoop(lines))
            for ln in lines:
                # 2 nodes per line: each given boundary segment is exactly one mesh edge
                gmsh.model.geo.mesh.setTransfiniteCurve(ln, 2)
        gmsh.model.geo.addPlaneSurface(curve_loops)
        gmsh.model.geo.synchronize()
        gmsh.option.setNumber("Mesh.Algorithm", 6)  # Frontal-Delaunay
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)  # Blossom
        times = []
        for _ in range(runs):
            gmsh.model.mesh.clear()
            t0 = time.perf_counter()
            gmsh.model.mesh.generate(2)
            times.append(time.perf_counter() - t0)
        types, tags, nodes = gmsh.model.mesh.getElements(2)
        counts = {int(t): len(tg) for t, tg in zip(types, tags)}
        quads = counts.get(GMSH_QUAD, 0)
        tris = counts.get(GMSH_TRIANGLE, 0)
        node_tags, coords, _ = gmsh.model.mesh.getNodes()
        xy = {int(t): (float(coords[3 * i]), float(coords[3 * i + 1])) for i, t in enumerate(node_tags)}
        elems = []
        for t, conn in zip(types, nodes):
            k = 4 if int(t) == GMSH_QUAD else 3 if int(t) == GMSH_TRIANGLE else 0
            if k:
                elems += [tuple(int(v) for v in conn[i:i + k]) for i in range(0, len(conn), k)]
        kept = boundary_kept(loops, elems, xy)
        out = workdir / "gmsh.msh"
        write_msh22_quads(out, xy, [e for e in elems if len(e) == 4])
        return {
            "time_s": statistics.median(times),
            "runs": runs,
            "quads": quads,
            "triangles": tris,
            "mesh": str(out) if quads else None,
            **kept,
        }
    finally:
        gmsh.finalize()


def boundary_kept(loops, elems, xy) -> dict:
    """Nodes on the mesh boundary (edges used by one element) versus the given boundary nodes:
    the count must match and every given node must be a mesh boundary node."""
    use: dict[tuple[int, int], int] = {}
    for e in elems:
        for i in range(len(e)):
            a, b = e[i], e[(i + 1) % len(e)]
            key = (a, b) if a < b else (b, a)
            use[key] = use.get(key, 0) + 1
    bnodes = {v for edge, c in use.items() if c == 1 for v in edge}
    given = {(round(x, 9), round(y, 9)) for loop in loops for x, y in loop}
    found = {(round(xy[v][0], 9), round(xy[v][1], 9)) for v in bnodes}
    return {
        "boundary_nodes": len(bnodes),
        "given_boundary_nodes": len(given),
        "boundary_exact": len(bnodes) == len(given) and given == found,
    }


def write_msh22_quads(path: Path, xy: dict, quads: list) -> None:
    """Quads only, so `quadpave quality` measures exactly the quads (triangles are counted apart)."""
    used = sorted({v for q in quads for v in q})
    lines = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$Nodes", str(len(used))]
    lines += [f"{v} {xy[v][0]!r} {xy[v][1]!r} 0" for v in used]
    lines += ["$EndNodes", "$Elements", str(len(quads))]
    lines += [f"{i + 1} 3 2 1 1 {q[0]} {q[1]} {q[2]} {q[3]}" for i, q in enumerate(quads)]
    lines += ["$EndElements", ""]
    path.write_text("\n".join(lines))


def polygon_area(loop) -> float:
    """Signed (shoelace): outer loops counter-clockwise > 0, holes clockwise < 0."""
    n = len(loop)
    return 0.5 * sum(loop[i][0] * loop[(i + 1) % n][1] - loop[(i + 1) % n][0] * loop[i][1]
                     for i in range(n))


def run_triangle(domain: Path, runs: int, quads: int | None = None) -> dict:
    """`pq30Y`; with `quads` (the quad count of quadpave, or Gmsh), also with a maximum
    triangle area such that there are about two triangles per quad, a like-sized mesh."""
    import numpy as np
    import triangle

    loops = load_loops(domain)
    verts, segs, holes = [], [], []
    for k, loop in enumerate(loops):
        base = len(verts)
        verts += loop
        segs += [(base + i, base + (i + 1) % len(loop)) for i in range(len(loop))]
        if k > 0:
            holes.append(hole_seed(loop))
    pslg = {"vertices": np.array(verts), "segments": np.array(segs)}
    if holes:
        pslg["holes"] = np.array(holes)
    # Y: no Steiner points on the boundary segments, so the boundary nodes are kept as given
    res = {"plain": triangulate_timed(triangle, pslg, "pq30Y", runs, loops)}
    if quads:
        area = sum(polygon_area(loop) for loop in loops) / (2 * quads)
        res["matched"] = triangulate_timed(triangle, pslg, f"pq30Ya{area:.6g}", runs, loops)
    return res


def triangulate_timed(triangle, pslg: dict, opts: str, runs: int, loops) -> dict:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        tri = triangle.triangulate(pslg, opts)
        times.append(time.perf_counter() - t0)
    t = tri["triangles"]
    xy = {i: (float(p[0]), float(p[1])) for i, p in enumerate(tri["vertices"])}
    kept = boundary_kept(loops, [tuple(int(v) for v in row) for row in t], xy)
    return {"time_s": statistics.median(times), "runs": runs, "triangles": int(len(t)),
            "switches": opts, **kept}


def first_line(text: str) -> str:
    for line in text.strip().splitlines():
        if line.strip():
            return line.strip()
    return ""


def worker_main(args) -> None:
    """Subprocess entry: one tool on one domain, result as JSON on stdout."""
    domain, workdir = Path(args.domain), Path(args.workdir)
    try:
        if args.worker == "gmsh":
            res = run_gmsh(domain, args.runs, workdir)
        else:
            res = run_triangle(domain, args.runs, args.quads)
    except Exception as exc:  # any failure is data for the table, not a crash of the benchmark
        res = {"error": f"{type(exc).__name__}: {exc}"}
    print(json.dumps(res))


# --------------------------------------------------------------------------- driver


def run_worker(tool: str, domain: Path, runs: int, timeout: float, workdir: Path,
               quads: int | None = None) -> dict:
    cmd = [sys.executable, __file__, "--worker", tool, "--domain", str(domain),
           "--workdir", str(workdir), "--runs", str(runs)]
    if quads:
        cmd += ["--quads", str(quads)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"time-out after {timeout:.0f} s"}
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not lines:
        return {"error": first_line(proc.stderr[-2000:]) or f"exit code {proc.returncode}"}
    return json.loads(lines[-1])


def quality_of(mesh: str | None) -> dict | None:
    if not mesh:
        return None
    proc = subprocess.run([str(QUADPAVE), "quality", mesh, "--json"], capture_output=True,
                          text=True, timeout=600)
    if proc.returncode != 0:
        return {"error": first_line(proc.stderr)}
    return json.loads(proc.stdout)


def runs_for(domain: str, runs: int, tool: str) -> int:
    """Fewer repetitions on the big domains so a full run stays within minutes: Gmsh takes
    about half a minute per run on scale_1e5 and times out on scale_1e6, the others take
    seconds."""
    if domain == "scale_1e6" and tool == "gmsh":
        return 1
    if domain in ("scale_1e5", "scale_1e6"):
        return min(runs, 3)
    return runs


def bench_domain(path: Path, args) -> dict:
    name = path.stem
    res: dict = {"domain": name}
    with tempfile.TemporaryDirectory(prefix=f"bench_{name}_") as tmp:
        work = Path(tmp)
        runs = runs_for(name, args.runs, "quadpave")
        qp = run_quadpave(path, runs, args.timeout, work) if QUADPAVE.exists() else {
            "error": f"{QUADPAVE} not built"}
        if "error" not in qp:
            qp["quality"] = quality_of(qp["mesh"])
        res["quadpave"] = qp

        def triangle_runs(quads: int | None) -> None:
            runs = runs_for(name, args.runs, "triangle")
            tri = run_worker("triangle", path, runs, args.timeout * runs + 60, work, quads=quads)
            if "error" in tri:
                res["triangle"] = res["triangle_matched"] = tri
            else:
                res["triangle"] = tri["plain"]
                res["triangle_matched"] = tri.get("matched", {"skipped": "no quad mesh to match"})

        # Triangle right after quadpave: the machine's speed drifts (by a third within an
        # hour here), and Gmsh may take minutes in between. Where quadpave failed, Triangle
        # is matched to Gmsh's quad count, so it runs after Gmsh.
        if quad_count(qp):
            triangle_runs(quad_count(qp))
        if args.quick and name in QUICK_SKIP_GMSH:
            res["gmsh"] = {"skipped": "--quick"}
        else:
            runs = runs_for(name, args.runs, "gmsh")
            g = run_worker("gmsh", path, runs, args.timeout * runs + 60, work)
            if "error" not in g:
                g["quality"] = quality_of(g.get("mesh"))
            res["gmsh"] = g
        if not quad_count(qp):
            triangle_runs(quad_count(res["gmsh"]))
    for tool in TOOLS:
        res[tool].pop("mesh", None)
        print(f"  {name:14s} {tool:9s} {summary(res[tool])}", flush=True)
    return res


def quad_count(r: dict) -> int | None:
    if "quads" in r:
        return r["quads"] or None
    q = r.get("quality") or {}
    return q.get("elements")


def summary(r: dict) -> str:
    if "error" in r:
        return "failed: " + r["error"]
    if "skipped" in r:
        return "skipped (" + r["skipped"] + ")"
    return f"{1e3 * r['time_s']:.1f} ms"


# --------------------------------------------------------------------------- report


def elements(tool: str, r: dict) -> int:
    if tool.startswith("triangle"):
        return r["triangles"]
    if tool == "gmsh":
        return r["quads"] + r["triangles"]
    return r["quality"]["elements"] if r.get("quality") and "elements" in r["quality"] else 0


def qeas_cols(q: dict | None) -> list[str]:
    if not q or "qeas_histogram" not in q:
        return ["–"] * 4
    h = q["qeas_histogram"]
    below = h[0]["percent"]
    above = sum(b["percent"] for b in h if b["from"] >= 0.5)
    return [f"{below:.1f}", f"{above:.2f}", f"{q['max_qeas']:.3f}", f"{q['irregular_percent']:.1f}"]


def cell(r: dict, fmt) -> str:
    if "error" in r:
        return "failed"
    if "skipped" in r:
        return "skipped"
    return fmt(r)


def overview_table(results: list[dict]) -> list[str]:
    """One line per domain: times and element counts side by side; details follow."""
    out = ["| domain | quadpave ms | Gmsh ms | Triangle ms (`pq30Y` / area-matched) "
           "| quadpave quads | Gmsh quads + tris | Triangle tris (`pq30Y` / area-matched) "
           "| quadpave max QEAS | Gmsh max QEAS | Gmsh time / quadpave time "
           "| Triangle tris/s / quadpave quads/s (area-matched) |", "|" + "---|" * 11]

    def per_s(tool: str, r: dict) -> float | None:
        n, t = elements(tool, r), r.get("time_s")
        return n / t if n and t else None

    def ratio(a: float | None, b: float | None) -> str:
        return f"{a / b:.1f}" if a and b else "–"

    def ms(r):
        return f"{1e3 * r['time_s']:.1f}"

    def maxq(r):
        q = r.get("quality") or {}
        return f"{q['max_qeas']:.3f}" if "max_qeas" in q else "–"

    for res in results:
        qp, gm, tr, tm = (res[t] for t in TOOLS)
        out.append(" | ".join([
            f"| [{res['domain']}](#{res['domain']})", cell(qp, ms), cell(gm, ms),
            cell(tr, ms) + " / " + cell(tm, ms),
            cell(qp, lambda r: str(elements("quadpave", r))),
            cell(gm, lambda r: f"{r['quads']} + {r['triangles']}"),
            cell(tr, lambda r: str(r["triangles"])) + " / " + cell(tm, lambda r: str(r["triangles"])),
            cell(qp, maxq), cell(gm, maxq),
            ratio(gm.get("time_s"), qp.get("time_s")),
            ratio(per_s("triangle_matched", tm) if "time_s" in tm else None,
                  per_s("quadpave", qp) if "time_s" in qp else None),
        ]) + " |")
    return out + [""]


def domain_table(res: dict) -> list[str]:
    head = ("| mesher | time (ms) | elements | elements/s | time / quadpave | QEAS<0.1 % | "
            "QEAS≥0.5 % | max QEAS | irregular interior nodes % | notes |")
    out = [f"### {res['domain']}", "", head, "|" + "---|" * 10]
    qp = res["quadpave"]
    qp_t = qp.get("time_s")
    for tool in TOOLS:
        r = res[tool]
        if "error" in r or "skipped" in r:
            msg = ("failed: " + short(r["error"])) if "error" in r else \
                "skipped (" + r["skipped"] + ")"
            out.append(f"| {LABEL[tool]} | {msg.replace('|', '/')} |" + " |" * 8)
            continue
        n = elements(tool, r)
        t = r["time_s"]
        ratio = f"{t / qp_t:.2f}" if qp_t else "–"
        notes = []
        if tool == "quadpave":
            notes.append(f"wall {1e3 * r['wall_s']:.0f} ms incl. process start and I/O")
            cols = qeas_cols(r.get("quality"))
        elif tool == "gmsh":
            notes.append(f"{r['quads']} quads + {r['triangles']} triangles")
            cols = qeas_cols(r.get("quality"))
            if r.get("quality") and "error" in r["quality"]:
                notes.append("quality: " + r["quality"]["error"])
        elif tool == "triangle":
            notes.append(f"triangles only (`{r['switches']}`: no size limit)")
            cols = ["–"] * 4
        else:
            notes.append(f"triangles only (`{r['switches']}`: area limit for about two "
                         "triangles per quad of quadpave, of Gmsh where quadpave failed), "
                         "a throughput bound")
            cols = ["–"] * 4
        if "boundary_exact" in r:
            notes.append("boundary nodes kept" if r["boundary_exact"] else
                         f"boundary NOT kept: {r['boundary_nodes']} mesh boundary nodes "
                         f"vs {r['given_boundary_nodes']} given")
        out.append(f"| {LABEL[tool]} | {1e3 * t:.1f} | {n} | {n / t:,.0f} | {ratio} | "
                   + " | ".join(cols) + " | " + "; ".join(notes) + " |")
    return out + [""]


def short(msg: str) -> str:
    return msg if len(msg) <= MAX_ERROR else msg[:MAX_ERROR].rstrip() + " …"


def machine_info() -> list[str]:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import gmsh
    import triangle  # noqa: F401
    from importlib.metadata import version
    return [
        f"- date: {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC",
        f"- CPU: {cpu}, {os.cpu_count()} logical cores (`nproc`), shared with other work",
        f"- OS: {platform.platform()}; Python {platform.python_version()}",
        f"- Gmsh {gmsh.__version__} (PyPI `gmsh`), Triangle (PyPI `triangle` {version('triangle')}), "
        f"quadpave {quadpave_version()} (release build of {source_state()})",
    ]


def source_state() -> str:
    """The commit the binary was built from, and whether the tree had local changes."""
    try:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain",
                                "--untracked-files=no", "--", "crates"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown commit"
    return f"commit {rev}" + (" with uncommitted changes in crates/" if dirty else "")


def quadpave_version() -> str:
    try:
        return subprocess.run([str(QUADPAVE), "--version"], capture_output=True, text=True,
                              timeout=10).stdout.strip().split()[-1]
    except Exception:
        return "?"


def plot(results: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    for tool, marker in zip(TOOLS, "osd^"):
        pts = sorted((elements(tool, r[tool]), r[tool]["time_s"]) for r in results
                     if "time_s" in r[tool] and elements(tool, r[tool]) > 0)
        if pts:
            ax.loglog([p[0] for p in pts], [1e3 * p[1] for p in pts], marker=marker,
                      linestyle="none", label=LABEL[tool])
        scale = sorted((elements(tool, r[tool]), r[tool]["time_s"]) for r in results
                       if r["domain"].startswith("scale_") and "time_s" in r[tool])
        if len(scale) > 1:
            ax.loglog([p[0] for p in scale], [1e3 * p[1] for p in scale], linestyle="-",
                      color=ax.lines[-1].get_color(), alpha=0.5)
    ax.set_xlabel("elements")
    ax.set_ylabel("time (ms, median)")
    ax.set_title("Meshing time vs elements (lines: scale_* series)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def write_report(results: list[dict], args, out: Path) -> None:
    cmd = "scripts/bench.sh" + (" --quick" if args.quick else "")
    lines = [
        "# Benchmarks: quadpave vs Gmsh vs Triangle",
        "",
        f"Regenerate with `{cmd}` (from the repository root; it creates `.venv-bench`, "
        "builds quadpave in release mode and rewrites this file and `docs/img/bench_time.png`).",
        "",
        "These are medians of a few runs from **one run on one machine**, shared with other "
        "work while it ran: read them as orders of magnitude, not as guarantees.",
        "",
        "## Machine",
        "",
        *machine_info(),
        "",
        "## Method",
        "",
        "All three meshers get the same boundary nodes, those of `shared/domains/*.json` "
        "(`odd` is left out: it has no all-quad mesh by design).",
        "",
        "- **quadpave**: `quadpave mesh DOMAIN.json -o out.msh --json-report rep.json --quiet` "
        "with `RAYON_NUM_THREADS=1` (one core, like the other two; the output is the same on "
        "any number of threads); "
        "the time is the in-process total from the JSON report (validation, paving, clean-up, "
        "smoothing, final check) plus its quality evaluation (QEAS and the rest of the report); "
        "the wall time of the whole process (start-up, reading, "
        "writing) is in the notes.",
        "- **Gmsh**: Python API, built-in kernel; one point per boundary node with the mesh size "
        "set to the mean length of its two boundary edges, one line per boundary segment made "
        "transfinite with 2 nodes (so each given segment is one mesh edge), curve loops and one "
        "plane surface with holes. `Mesh.Algorithm = 6` (Frontal-Delaunay), "
        "`Mesh.RecombineAll = 1`, `Mesh.RecombinationAlgorithm = 1` (Blossom), other options at "
        "their defaults (including smoothing). Timed: `gmsh.model.mesh.generate(2)`. Leftover "
        "triangles are counted; the quality columns are of its quads only.",
        "- **Triangle**: quality triangulation of the same PSLG with switches `pq30Y` "
        "(`Y` forbids Steiner points on the boundary so the given nodes are the boundary), "
        "which gives the coarsest mesh with angles ≥ 30°; and again with a maximum area "
        "`a` = domain area / (2 × quadpave's quad count), about two triangles per quad, for a "
        "like-sized mesh. No quads: a bound on throughput, not a like-for-like mesher.",
        "- Quality of both quad meshes is measured by the same code, `quadpave quality MESH "
        "--json`. QEAS is the equiangle skewness; \"irregular\" interior nodes have a valence "
        "other than 4.",
        "- Each tool checks that the mesh boundary is exactly the given nodes (notes column).",
        "- The meshers choose their interior sizes differently (quadpave's paving lets the "
        "elements grow away from a fine boundary; Gmsh interpolates the point sizes; Triangle "
        "only bounds angles), so element counts differ: compare elements/s and quality as well "
        "as time.",
        f"- Runs per domain: {args.runs} (3 on scale_1e5 and scale_1e6, where Gmsh runs once); "
        "Triangle runs right after quadpave, Gmsh last; time-out "
        f"{args.timeout:.0f} s per run." + (" `--quick`: Gmsh skipped on scale_1e5 and "
                                             "scale_1e6." if args.quick else ""),
        "",
        "- A mesher that fails or times out on a domain is listed as failed with its "
        "message; quadpave is still being improved, so such rows are expected to change.",
        "",
        "Per-stage timings of quadpave (boundary discretization of the example geometry "
        "files, validation, paving, intersection queries, clean-up, smoothing, quality, final "
        "check, whole pipeline) on named domains are Criterion benchmarks: "
        "`cargo bench -p quadpave --bench pipeline` (a few minutes; `-- stage/pave` for one "
        "group; reports in `target/criterion/`). Instruction counts that do not depend on the "
        "load of the machine: `valgrind --tool=callgrind "
        "target/release/examples/pave_domains ../shared/domains/three_circles.json`.",
        "",
        "![time vs elements](img/bench_time.png)",
        "",
        "## Results",
        "",
    ]
    lines += overview_table(results)
    for r in results:
        lines += domain_table(r)
    out.write_text("\n".join(lines))


def main() -> None:
    global QUADPAVE  # --quadpave picks the binary for every helper
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domains", type=Path, default=DEFAULT_DOMAINS)
    ap.add_argument("--only", nargs="*", help="domain names to run (default: all)")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per run")
    ap.add_argument("--quick", action="store_true", help="skip Gmsh on scale_1e5 and scale_1e6")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "benchmarks.md")
    ap.add_argument("--plot", type=Path, default=REPO / "docs" / "img" / "bench_time.png")
    ap.add_argument("--json", type=Path, help="also write the raw results here")
    ap.add_argument("--quadpave", type=Path, default=QUADPAVE,
                    help="the quadpave binary (default: target/release/quadpave)")
    # internal: run one tool on one domain in this subprocess
    ap.add_argument("--worker", choices=["gmsh", "triangle"], help=argparse.SUPPRESS)
    ap.add_argument("--domain", help=argparse.SUPPRESS)
    ap.add_argument("--workdir", help=argparse.SUPPRESS)
    ap.add_argument("--quads", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    QUADPAVE = args.quadpave.resolve()
    if args.worker:
        worker_main(args)
        return
    paths = sorted(p for p in args.domains.glob("*.json") if p.stem not in SKIP)
    if args.only:
        paths = [p for p in paths if p.stem in args.only]
    if not paths:
        sys.exit(f"no domain files in {args.domains}")
    results = [bench_domain(p, args) for p in paths]
    results.sort(key=lambda r: (r["domain"].startswith("scale_"), r["domain"]))
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    plot(results, args.plot)
    write_report(results, args, args.out)
    print(f"wrote {args.out} and {args.plot}")


if __name__ == "__main__":
    main()
