//! Bad input: every kind of bad file gives a clear input error naming the problem and where
//! it is (the catalogue in `bad_input_cases/`, also run through the CLI by
//! `quadpave-cli/tests/bad_input_cli.rs`, and printed in `docs/robustness.md`); enormous and
//! tiny coordinates mesh; big boundaries are read and validated fast; the fuzzers' crashes
//! stay fixed (regression tests at the end).

mod bad_input_cases;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bad_input_cases::{cases, repo, Case};
use quadpave::{Domain, Error, MeshOptions, Point};

fn scratch(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("quadpave-bad-input-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The message `read_domain` gives for a case (its folder removed), and the error.
fn read_case(dir: &Path, case: &Case) -> (String, Error) {
    let path = dir.join(&case.file);
    std::fs::write(&path, &case.bytes).unwrap();
    let err = match quadpave::io::read_domain(&path) {
        Ok(d) => panic!(
            "{}: read as a valid domain with {} nodes",
            case.name,
            d.node_count()
        ),
        Err(e) => e,
    };
    let prefix = format!("{}/", dir.display());
    (err.to_string().replace(&prefix, ""), err)
}

/// The message of every case, by name.
/// `test` names the scratch folder (tests run in parallel).
fn messages(test: &str) -> Vec<(Case, String)> {
    let dir = scratch(test);
    let out = cases()
        .into_iter()
        .map(|case| {
            let (msg, err) = read_case(&dir, &case);
            assert!(
                err.is_input_error(),
                "{}: not an input error: {err:?}",
                case.name
            );
            (case, msg)
        })
        .collect();
    std::fs::remove_dir_all(&dir).unwrap();
    out
}

#[test]
fn every_bad_file_is_an_input_error_naming_problem_and_place() {
    let all = messages("names");
    let mut failures = Vec::new();
    for (case, msg) in &all {
        let missing: Vec<&&str> = case.names.iter().filter(|n| !msg.contains(**n)).collect();
        if !missing.is_empty() {
            failures.push(format!("{}: {msg:?} does not name {missing:?}", case.name));
        }
    }
    let names: std::collections::HashSet<&str> = all.iter().map(|(c, _)| c.name).collect();
    assert_eq!(names.len(), all.len(), "case names must be unique");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A markdown table cell holding `text` verbatim in a code span.
fn code_cell(text: &str) -> String {
    let fence = if text.contains('`') { "``" } else { "`" };
    format!("{fence} {} {fence}", text.replace('|', "\\|"))
}

/// The catalogue in `docs/robustness.md` shows every case's exact message: a changed
/// message must be changed there too.
#[test]
fn the_catalogue_in_the_docs_is_up_to_date() {
    let doc = std::fs::read_to_string(repo().join("docs/robustness.md")).unwrap();
    let rows: Vec<String> = messages("docs")
        .iter()
        .map(|(c, msg)| format!("| {} | `{}` | {} |", c.kind, c.file, code_cell(msg)))
        .collect();
    let stale: Vec<&String> = rows.iter().filter(|r| !doc.contains(r.as_str())).collect();
    assert!(
        stale.is_empty(),
        "docs/robustness.md lacks {} of the {} rows of the bad input catalogue; the table \
         should read:\n{}",
        stale.len(),
        rows.len(),
        rows.join("\n")
    );
}

// ---------------------------------------------------------------------------------------
// Enormous and tiny coordinates: valid domains, so they must mesh.

fn shared_domain(name: &str) -> Domain {
    let path = repo()
        .join("../shared/domains")
        .join(format!("{name}.json"));
    quadpave::io::read_domain(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// `domain` with every coordinate mapped by `f` (name kept).
fn mapped(domain: &Domain, f: impl Fn(Point) -> Point) -> Domain {
    let mut d = domain.clone();
    for l in &mut d.loops {
        for p in &mut l.points {
            *p = f(*p);
        }
    }
    d
}

/// Mesh with a time-out; the result must pass `check_mesh` (which `mesh` runs too).
fn mesh_ok(d: &Domain, what: &str) -> quadpave::QuadMesh {
    let mut opts = MeshOptions::default();
    opts.timeout = Some(Duration::from_secs(120));
    let m = quadpave::mesh(d, &opts).unwrap_or_else(|e| panic!("{what}: {e}"));
    quadpave::mesh::check_mesh(&m.points, &m.quads, Some(d))
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    m
}

#[test]
fn enormous_and_tiny_coordinates_mesh() {
    // Scaling by a power of ten rounds every coordinate; the domain stays valid and must mesh
    // like the original, with the element count nearly unchanged.
    let base = shared_domain("pit");
    let n0 = mesh_ok(&base, "pit").quads.len();
    for s in [1e12, 1e-12, 1e90, 1e-90] {
        let d = mapped(&base, |p| Point::new(p.x * s, p.y * s));
        quadpave::validate::validate(&d).unwrap_or_else(|e| panic!("pit × {s:e}: {e}"));
        let n = mesh_ok(&d, &format!("pit × {s:e}")).quads.len();
        let rel = (n as f64 - n0 as f64).abs() / n0 as f64;
        assert!(rel < 0.05, "pit × {s:e}: {n} quads against {n0}");
    }
}

#[test]
fn small_domains_far_from_the_origin_mesh() {
    // 10–50 mm domains moved to (1e7, -1e7) mm: the coordinates keep about 8 significant
    // digits below the node spacing, and the mesh must come out (at 1e3…1e7 the element
    // counts of these stay within a few of the original, measured on 2026-12-13).
    for name in ["pit", "perforated"] {
        let base = shared_domain(name);
        let d = mapped(&base, |p| Point::new(p.x + 1e7, p.y - 1e7));
        quadpave::validate::validate(&d).unwrap_or_else(|e| panic!("{e}"));
        mesh_ok(&d, &format!("{name} moved by 1e7"));
    }
}

/// Saved reproducers of mesher failures found here (reported to the mesher's owner).
fn fuzz_fixture(name: &str) -> Domain {
    let path = repo()
        .join("crates/quadpave/tests/fixtures/fuzz")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    quadpave::io::nodes_json::parse(&text, name).unwrap()
}

/// Far from the origin the mesher works on the domain moved near it (exactly) and moves the
/// mesh back: the boundary nodes are the input's bits, and pit moved by a multiple of that
/// shift gets the very elements of the unmoved pit (the fixture's coordinates are pit's
/// rounded to 1.5e-8, which the smoother's node positions do not follow bit for bit).
#[test]
fn pit_moved_by_1e8_meshes() {
    let d = fuzz_fixture("pit_offset_1e8.json");
    quadpave::validate::validate(&d).unwrap();
    let moved = mesh_ok(&d, "pit moved by 1e8");
    let here = mesh_ok(&shared_domain("pit"), "pit");
    assert_eq!(moved.quads, here.quads, "the same elements");
    let boundary: Vec<Point> = d.boundary_points().collect();
    assert_eq!(&moved.points[..boundary.len()], &boundary[..]);
    for name in ["three_circles", "perforated"] {
        let far = mapped(&shared_domain(name), |p| Point::new(p.x + 1e8, p.y - 1e8));
        mesh_ok(&far, &format!("{name} moved by 1e8"));
        let farther = mapped(&shared_domain(name), |p| {
            Point::new(p.x - 3.7e11, p.y + 1e9)
        });
        mesh_ok(&farther, &format!("{name} moved by (-3.7e11, 1e9)"));
        // Read from a file, whose loops are oriented as read.
        let text = quadpave::testing::domain_to_json(&farther, "far");
        let read = quadpave::io::nodes_json::parse(&text, name).unwrap();
        quadpave::validate::validate(&read).unwrap();
        assert_eq!(read.loops, farther.loops, "{name}: loops kept as written");
    }
}

#[test]
fn the_offset_fixture_is_pit_moved_by_1e8() {
    let moved = mapped(&shared_domain("pit"), |p| Point::new(p.x + 1e8, p.y - 1e8));
    assert_eq!(fuzz_fixture("pit_offset_1e8.json").loops, moved.loops);
}

#[test]
fn precision_loss_far_from_the_origin_is_a_located_error() {
    // pit moved to 1e16: the ulp there is 2, coarser than the node spacing (~0.1), so nodes
    // collapse onto each other. That is the user's input (rounded when it was written), and
    // validation says where.
    let base = shared_domain("pit");
    let d = mapped(&base, |p| Point::new(p.x + 1e16, p.y));
    let msg = match quadpave::validate::validate(&d) {
        Err(Error::InvalidDomain(m)) => m,
        other => panic!("expected an invalid domain, got {other:?}"),
    };
    assert!(msg.contains("loop 0 (outer loop)"), "{msg}");
    assert!(msg.contains("e16"), "the coordinates are named: {msg}");
}

// ---------------------------------------------------------------------------------------
// Big boundaries.

/// A boundary-node file of `n` nodes: a circle of radius 100 and ten holes of 1000 nodes.
fn big_nodes_json(n: usize) -> String {
    let circle = |c: Point, r: f64, m: usize, ccw: bool| -> String {
        let s = if ccw { 1.0 } else { -1.0 };
        let pts: Vec<String> = (0..m)
            .map(|i| {
                let t = s * std::f64::consts::TAU * i as f64 / m as f64;
                format!("[{:?}, {:?}]", c.x + r * t.cos(), c.y + r * t.sin())
            })
            .collect();
        format!("[{}]", pts.join(","))
    };
    let mut loops = vec![circle(Point::new(0.0, 0.0), 100.0, n - 10_000, true)];
    for k in 0..10 {
        loops.push(circle(
            Point::new(-50.0 + 10.0 * k as f64, 0.0),
            2.0,
            1000,
            false,
        ));
    }
    format!("{{\"name\": \"big\", \"loops\": [{}]}}", loops.join(",\n"))
}

/// 1e6 boundary nodes (a 39 MB file): read and validated in seconds, and the mesher honours
/// its time-out on it (a paver would need some 1e10 quads here). Measured in release on this
/// machine (2 shared cores): 1e6 nodes `quadpave check` 1.1 s / 66 MB, 1e7 nodes (390 MB
/// file) 11.5 s / 630 MB; `quadpave mesh --timeout 10` stops after 11.9 s (1e6) and 27 s
/// (1e7), exit code 3, nothing written. 1e7 is left out of the suite to keep it fast.
#[test]
fn a_million_node_boundary_reads_fast_and_the_mesher_stops_on_time() {
    let dir = scratch("big");
    let path = dir.join("big.json");
    std::fs::write(&path, big_nodes_json(1_000_000)).unwrap();
    let t = Instant::now();
    let d = quadpave::io::read_domain(&path).unwrap_or_else(|e| panic!("{e}"));
    let read = t.elapsed();
    assert_eq!(d.node_count(), 1_000_000);
    // Debug builds are several times slower than release; a loose bound for a shared machine.
    assert!(
        read < Duration::from_secs(60),
        "reading and validating took {read:?}"
    );

    let mut opts = MeshOptions::default();
    opts.timeout = Some(Duration::from_secs(2));
    let t = Instant::now();
    let res = quadpave::mesh(&d, &opts);
    let took = t.elapsed();
    assert!(
        matches!(res, Err(Error::Cancelled(_))),
        "expected a time-out, got {:?}",
        res.map(|m| m.quads.len())
    );
    assert!(
        took < Duration::from_secs(40),
        "a 2 s time-out took {took:?}"
    );
    println!("1e6 nodes: read + validate {read:?}, mesh with a 2 s time-out {took:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// One bad point among a million is found and located.
#[test]
fn a_million_node_boundary_with_one_crossing_is_located() {
    let dir = scratch("big-bad");
    let path = dir.join("big_bad.json");
    let text = big_nodes_json(1_000_000);
    // Move the outer loop's point 123456 (at 44°) across the disk to (-150, 0.5): its two
    // edges cross the far side of the outer loop and holes.
    let key = "\"loops\": [[";
    let start = text.find(key).unwrap() + key.len();
    let mut pts: Vec<&str> = text[start..].splitn(123_458, "],").collect();
    let moved = "[-150.0, 0.5";
    pts[123_456] = moved;
    let bad = format!("{}{}", &text[..start], pts.join("],"));
    std::fs::write(&path, bad).unwrap();
    let msg = quadpave::io::read_domain(&path).unwrap_err().to_string();
    assert!(
        msg.contains("loop 0 (outer loop) intersects itself"),
        "{msg}"
    );
    assert!(
        msg.contains("edge 123456") || msg.contains("edge 123455"),
        "{msg}"
    );
    assert!(
        msg.contains("(-150, 0.5)"),
        "the moved point is named: {msg}"
    );
    println!("{msg}");
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------
// Fuzzing: the `mesh_polygon` target's decoder (shared with fuzz/, see docs/robustness.md)
// and replays of saved fuzz inputs.

#[path = "../../../fuzz/fuzz_targets/polygon.rs"]
mod polygon;

/// The decoder turns the seed inputs of `fuzz/seed_corpus.sh` into the domains it promises
/// (valid stars with holes, at 1e±12, far from the origin), and they mesh: so the fuzzer
/// starts from meshable polygons and the decoding is not silently broken.
#[test]
fn fuzz_polygon_decoder_makes_valid_domains_that_mesh() {
    let star: Vec<u8> = [0, 0, 5]
        .into_iter()
        .chain([128, 200].repeat(8))
        .chain([4; 8])
        .collect();
    let mut holes: Vec<u8> = vec![2, 0, 7];
    holes.extend([100, 255].repeat(10));
    holes.extend([6; 10]);
    holes.extend([60, 60, 100, 5]);
    holes.extend([128, 255].repeat(5));
    holes.extend([2; 5]);
    holes.extend([200, 200, 60, 3]);
    holes.extend([128, 255].repeat(3));
    holes.extend([3; 3]);
    let scaled = |flags: u8, shift: u8| -> Vec<u8> {
        [flags, shift, 4]
            .into_iter()
            .chain([128, 255].repeat(7))
            .chain([5; 7])
            .collect()
    };
    for (name, bytes, holes_expected, scale) in [
        ("star", star, 0, 1.0),
        ("holes", holes, 2, 1.0),
        ("huge", scaled(0xD0, 0), 0, 1e12),
        ("tiny", scaled(0xC0, 0), 0, 1e-12),
        ("far", scaled(0, 255), 0, 1.0),
    ] {
        let d = polygon::decode(&bytes);
        assert_eq!(d.loops.len(), 1 + holes_expected, "{name}");
        quadpave::validate::validate(&d).unwrap_or_else(|e| panic!("{name}: {e}"));
        let extent = d.loops[0]
            .points
            .iter()
            .map(|p| p.x.abs().max(p.y.abs()))
            .fold(0.0, f64::max);
        let offset = if name == "far" { 1e8 } else { 0.0 };
        assert!(
            extent <= (1.0 + offset) * scale && extent > 0.4 * scale,
            "{name}: extent {extent}"
        );
        mesh_ok(&d, name);
    }
    // Any bytes decode (missing bytes read as 0), and an odd count is kept only when asked.
    for bytes in [
        &[][..],
        &[8],
        &[255; 3],
        &[4, 0, 9, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10],
    ] {
        let d = polygon::decode(bytes);
        let odd = bytes.first().is_some_and(|b| b & 8 != 0);
        assert!(odd || d.node_count() % 2 == 0, "{bytes:?}");
    }
}

/// Replay a `mesh_polygon` fuzz input outside the fuzzer (prints the domain as JSON, the
/// result and the time):
/// `QUADPAVE_FUZZ_INPUT=fuzz/artifacts/mesh_polygon/crash-... cargo test --release -p quadpave --test bad_input -- --ignored replay --nocapture`
#[test]
#[ignore = "a tool: set QUADPAVE_FUZZ_INPUT"]
fn replay_mesh_polygon_input() {
    let path = std::env::var("QUADPAVE_FUZZ_INPUT").expect("set QUADPAVE_FUZZ_INPUT");
    let d = polygon::decode(&std::fs::read(&path).unwrap());
    println!(
        "{}",
        quadpave::testing::domain_to_json(&d, &format!("decoded from {path}"))
    );
    let t = Instant::now();
    let res = quadpave::validate::validate(&d).and_then(|_| {
        let mut opts = MeshOptions::default();
        opts.timeout = Some(Duration::from_secs(60));
        quadpave::mesh(&d, &opts)
    });
    println!("{:?}: {:?}", t.elapsed(), res.map(|m| m.quads.len()));
}
