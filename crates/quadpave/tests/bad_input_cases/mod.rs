//! The bad-input catalogue as data: one [`Case`] per kind of bad input file, with the
//! fragments its message must contain (the problem and where it is). The exact messages are
//! in the catalogue table of `docs/robustness.md`, which the tests check. Shared by `crates/quadpave/tests/bad_input.rs` (library: `io::read_domain`, and the
//! catalogue table in `docs/robustness.md`) and `crates/quadpave-cli/tests/bad_input_cli.rs`
//! (`quadpave mesh FILE -o out.msh`: exit code 2, the message, no file left behind).

#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// One bad input file.
pub struct Case {
    /// Short name (also the file's stem, so that messages naming the domain are stable).
    pub name: &'static str,
    /// The catalogue row it belongs to.
    pub kind: &'static str,
    /// File name, with the extension that selects the format.
    pub file: String,
    pub bytes: Vec<u8>,
    /// Parts of the message that name the problem and the location; checked separately so
    /// that a failure says which one is missing.
    pub names: Vec<&'static str>,
}

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read(rel: &str) -> String {
    let p = repo().join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn fixture(name: &str) -> String {
    read(&format!("crates/quadpave/tests/fixtures/input/{name}"))
}

/// A nodes-JSON domain named `name` with these loops.
fn nodes(name: &str, loops: &[&[[f64; 2]]]) -> Vec<u8> {
    let loops: Vec<String> = loops
        .iter()
        .map(|l| {
            let pts: Vec<String> = l
                .iter()
                .map(|p| format!("[{:?}, {:?}]", p[0], p[1]))
                .collect();
            format!("[{}]", pts.join(", "))
        })
        .collect();
    format!(
        "{{\"name\": \"{name}\", \"loops\": [{}]}}\n",
        loops.join(",\n  ")
    )
    .into_bytes()
}

/// The first `lines` lines of `text` and then half of the next line: a file cut short.
fn truncated(text: &str, lines: usize) -> Vec<u8> {
    let mut out = String::new();
    let mut it = text.lines();
    for _ in 0..lines {
        out.push_str(it.next().expect("text too short to truncate"));
        out.push('\n');
    }
    let next = it.next().expect("text too short to truncate");
    let half: String = next.chars().take(next.chars().count() / 2).collect();
    out.push_str(&half);
    out.into_bytes()
}

const SQUARE: &[[f64; 2]] = &[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];

fn hole(x0: f64, y0: f64, x1: f64, y1: f64) -> [[f64; 2]; 4] {
    [[x0, y0], [x0, y1], [x1, y1], [x1, y0]]
}

/// A Triangle `.poly` unit square (1-based) with `x` as vertex 3's x coordinate.
fn poly_square(x3: &str) -> Vec<u8> {
    format!(
        "# unit square\n4 2 0 0\n1 0 0\n2 1 0\n3 {x3} 1\n4 0 1\n4 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n0\n"
    )
    .into_bytes()
}

macro_rules! case {
    ($name:literal, $kind:literal, $ext:literal, $bytes:expr, [$($names:expr),* $(,)?]) => {
        Case {
            name: $name,
            kind: $kind,
            file: format!("{}.{}", $name, $ext),
            bytes: $bytes,
            names: vec![$($names),*],
        }
    };
}

/// Every bad input file of the catalogue.
pub fn cases() -> Vec<Case> {
    let v22 = fixture("gmsh_boundary_v22.msh");
    let v41 = fixture("gmsh_boundary_v41.msh");
    let poly = fixture("plate_hole.poly");
    let toml = read("examples/three_circles.toml");
    let geometry_json = r#"{"name": "g", "size": 0.25, "loop": [
  {"tag": "wall", "curves": [
    {"line": {"from": [0, 0], "to": [4, 0]}},
    {"line": {"to": [4, 2]}},
    {"line": {"to": [0, 2]}},
    {"line": {"to": [0, 0]}}]},
  {"curves": [{"circle": {"center": [1, 1], "radius": 0.25}, "size": 0.05}]}]}
"#;
    vec![
        // --- Geometry of the boundary loops -------------------------------------------
        case!(
            "bowtie",
            "self-intersection",
            "json",
            nodes(
                "bowtie",
                &[&[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]]]
            ),
            [
                "intersects itself",
                "loop 0 (outer loop)",
                "at (1, 1)",
                "edge 1",
                "edge 3"
            ]
        ),
        case!(
            "fold_back",
            "self-intersection",
            "json",
            nodes(
                "fold_back",
                &[&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]]
            ),
            [
                "folds back",
                "loop 0 (outer loop)",
                "edge 1",
                "edge 0",
                "at (2, 0)"
            ]
        ),
        case!(
            "hole_crosses_outer",
            "loops crossing",
            "json",
            nodes("hole_crosses_outer", &[SQUARE, &hole(3.0, 1.0, 5.0, 2.0)]),
            [
                "cross or touch",
                "loop 0 (outer loop)",
                "loop 1 (hole 1)",
                "at (4, 2)",
                "edge 1"
            ]
        ),
        case!(
            "touching_holes",
            "touching holes",
            "json",
            nodes(
                "touching_holes",
                &[
                    SQUARE,
                    &hole(1.0, 1.0, 2.0, 2.0),
                    &[[2.0, 1.5], [3.0, 1.0], [3.5, 1.5], [3.0, 2.0]]
                ]
            ),
            [
                "cross or touch",
                "loop 1 (hole 1)",
                "loop 2 (hole 2)",
                "at (2, 1.5)"
            ]
        ),
        case!(
            "holes_share_a_node",
            "touching holes",
            "json",
            nodes(
                "holes_share_a_node",
                &[
                    SQUARE,
                    &hole(1.0, 1.0, 2.0, 2.0),
                    &[[2.0, 2.0], [3.0, 1.0], [3.5, 1.5], [3.0, 3.0]]
                ]
            ),
            [
                "appears twice",
                "(2, 2)",
                "loop 1 (hole 1) point 2",
                "loop 2 (hole 2) point 0"
            ]
        ),
        case!(
            "nested_holes",
            "nested holes",
            "json",
            nodes(
                "nested_holes",
                &[SQUARE, &hole(1.0, 1.0, 3.0, 3.0), &hole(1.5, 1.5, 2.0, 2.0)]
            ),
            [
                "lies inside",
                "loop 2 (hole 2)",
                "loop 1 (hole 1)",
                "(1.5, 1.5)"
            ]
        ),
        case!(
            "hole_outside",
            "hole outside the outer loop",
            "json",
            nodes("hole_outside", &[SQUARE, &hole(5.0, 1.0, 6.0, 2.0)]),
            ["lies outside the outer loop", "loop 1 (hole 1)", "(5, 1)"]
        ),
        case!(
            "hole_encloses_outer",
            "hole outside the outer loop",
            "json",
            nodes(
                "hole_encloses_outer",
                &[SQUARE, &hole(-1.0, -1.0, 5.0, 5.0)]
            ),
            ["encloses the outer loop", "loop 1 (hole 1)", "(-1, -1)"]
        ),
        case!(
            "duplicate_point",
            "duplicate points",
            "json",
            nodes(
                "duplicate_point",
                &[&[
                    [0.0, 0.0],
                    [2.0, 0.0],
                    [1.0, 1.0],
                    [2.0, 2.0],
                    [0.0, 2.0],
                    [1.0, 1.0]
                ]]
            ),
            [
                "appears twice",
                "(1, 1)",
                "loop 0 (outer loop) point 2",
                "point 5"
            ]
        ),
        case!(
            "zero_length_edge",
            "duplicate points",
            "json",
            nodes(
                "zero_length_edge",
                &[&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]]]
            ),
            [
                "zero length",
                "loop 0 (outer loop) edge 1",
                "points 1 and 2",
                "(1, 0)"
            ]
        ),
        case!(
            "zero_area_hole",
            "zero-area loops",
            "json",
            nodes(
                "zero_area_hole",
                &[SQUARE, &[[1.0, 1.0], [1.5, 1.5], [2.0, 2.0], [3.0, 3.0]]]
            ),
            ["zero area", "loop 1 (hole 1)", "(1, 1)"]
        ),
        case!(
            "two_node_loop",
            "zero-area loops",
            "json",
            nodes("two_node_loop", &[SQUARE, &[[1.0, 1.0], [2.0, 2.0]]]),
            ["2 node(s)", "at least 3", "loop 1 (hole 1)"]
        ),
        case!(
            "odd_count",
            "odd node counts",
            "json",
            nodes(
                "odd_count",
                &[&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [2.0, 5.0], [0.0, 4.0]]]
            ),
            [
                "odd number of boundary nodes",
                "5 in total",
                "loop 0 (outer loop): 5"
            ]
        ),
        case!(
            "odd_fixed_counts",
            "odd node counts",
            "toml",
            b"[[loop]]\ncurves = [\n  { line = { from = [0, 0], to = [1, 0] }, n = 3 },\n  \
              { line = { to = [0, 1] }, n = 2 },\n  { line = { to = [0, 0] }, n = 2 },\n]\n"
                .to_vec(),
            ["odd number", "loop 0 ('outer') curve 0 (n = 3)", "7 edges"]
        ),
        // --- Numbers ------------------------------------------------------------------
        case!(
            "nan_in_nodes",
            "NaN / inf coordinates",
            "json",
            b"{\"loops\": [[[0, 0], [1, 0],\n  [1, NaN], [0, 1]]]}\n".to_vec(),
            ["nan_in_nodes.json:2:", "loop 0, point 2, y"]
        ),
        case!(
            "inf_in_nodes",
            "NaN / inf coordinates",
            "json",
            b"{\"loops\": [[[0, 0], [1, 0],\n  [1, 1e400], [0, 1]]]}\n".to_vec(),
            ["inf_in_nodes.json:2:", "loop 0, point 2, y"]
        ),
        case!(
            "nan_in_toml",
            "NaN / inf coordinates",
            "toml",
            b"size = 0.1\n[[loop]]\ncurves = [\n  { line = { from = [0, 0], to = [1, nan] } },\n  \
              { line = { to = [0, 1] } },\n  { line = { to = [0, 0] } },\n]\n"
                .to_vec(),
            ["nan_in_toml.toml:4:", "loop 0, curve 0", "NaN"]
        ),
        case!(
            "inf_radius_toml",
            "NaN / inf coordinates",
            "toml",
            b"size = 0.1\n[[loop]]\ncurves = [{ circle = { center = [0, 0], radius = inf } }]\n"
                .to_vec(),
            [
                "inf_radius_toml.toml:3:11",
                "loop 0, curve 0",
                "radius",
                "inf"
            ]
        ),
        case!(
            "inf_in_poly",
            "NaN / inf coordinates",
            "poly",
            poly_square("inf"),
            ["inf_in_poly.poly:5:", "vertex 3", "not finite"]
        ),
        case!(
            "nan_in_msh",
            "NaN / inf coordinates",
            "msh",
            v22.replacen("\n3 4 0 0\n", "\n3 nan 0 0\n", 1).into_bytes(),
            ["nan_in_msh.msh:16:", "not finite"]
        ),
        case!(
            "beyond_1e100",
            "enormous coordinates",
            "json",
            nodes(
                "beyond_1e100",
                &[&[[0.0, 0.0], [1e200, 0.0], [1e200, 1e200], [0.0, 1e200]]]
            ),
            ["beyond ±1e100", "loop 0 (outer loop) point 1", "(1e200, 0)"]
        ),
        case!(
            "size_too_small",
            "enormous node counts",
            "toml",
            b"size = 1e-300\n[[loop]]\ncurves = [{ circle = { center = [0, 0], radius = 1 } }]\n"
                .to_vec(),
            [
                "size_too_small.toml:3:11",
                "loop 0",
                "curve 0",
                "more than 1e8"
            ]
        ),
        case!(
            "too_many_edges",
            "enormous node counts",
            "toml",
            b"size = 1e-7\n[[loop]]\ncurves = [{ circle = { center = [0, 0], radius = 1 } }]\n\
              [[loop]]\ncurves = [{ circle = { center = [0, 0], radius = 0.9 } }]\n"
                .to_vec(),
            [
                "too_many_edges.toml:3:",
                "1.194e8 edges in total",
                "loop 0 ('outer'), curve 0"
            ]
        ),
        // --- Structure and schema -----------------------------------------------------
        case!(
            "gap_between_curves",
            "wrong schema",
            "toml",
            b"size = 0.1\n[[loop]]\ncurves = [\n  { line = { from = [0, 0], to = [1, 0] } },\n  \
              { line = { from = [1, 0.5], to = [0, 1] } },\n  { line = { to = [0, 0] } },\n]\n"
                .to_vec(),
            [
                "gap_between_curves.toml:5:",
                "loop 0",
                "curve 0",
                "curve 1",
                "(1, 0.5)",
                "gap"
            ]
        ),
        case!(
            "unknown_key",
            "wrong schema",
            "toml",
            b"sise = 0.1\n[[loop]]\ncurves = [{ circle = { center = [0, 0], radius = 1 } }]\n"
                .to_vec(),
            ["unknown_key.toml:1:1", "unknown field `sise`"]
        ),
        case!(
            "two_curve_kinds",
            "wrong schema",
            "toml",
            b"size = 0.1\n[[loop]]\ncurves = [\n  { circle = { center = [0, 0], radius = 1 }, \
              line = { to = [1, 1] } },\n]\n"
                .to_vec(),
            [
                "two_curve_kinds.toml:4:",
                "loop 0, curve 0",
                "exactly one of"
            ]
        ),
        case!(
            "string_coordinate",
            "wrong schema",
            "json",
            b"{\"loops\": [[[0, 0], [1, 0],\n  [1, \"1\"], [0, 1]]]}\n".to_vec(),
            ["string_coordinate.json:2:", "loop 0, point 2, y", "string"]
        ),
        case!(
            "loops_not_a_list",
            "wrong schema",
            "json",
            b"{\"name\": \"x\",\n \"loops\": 3}\n".to_vec(),
            ["loops_not_a_list.json:2:", "integer `3`"]
        ),
        case!(
            "curves_not_a_list",
            "wrong schema",
            "json",
            b"{\"loop\": [{\"curves\": 5}]}\n".to_vec(),
            ["curves_not_a_list.json:1:", "integer `5`"]
        ),
        case!(
            "msh_version_3",
            "wrong schema",
            "msh",
            v41.replacen("4.1 0 8", "3.0 0 8", 1).into_bytes(),
            ["msh_version_3.msh:2:", "3.0"]
        ),
        case!(
            "poly_3d",
            "wrong schema",
            "poly",
            b"4 3 0 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n".to_vec(),
            ["poly_3d.poly:1:", "3"]
        ),
        case!(
            "open_chain",
            "wrong schema",
            "poly",
            fixture("open_chain.poly").into_bytes(),
            ["open_chain.poly:", "open"]
        ),
        // --- Truncated files ------------------------------------------------------------
        case!(
            "truncated_toml",
            "truncated files",
            "toml",
            truncated(&toml, 12),
            ["truncated_toml.toml:13:", "cut short"]
        ),
        case!(
            "truncated_geometry_json",
            "truncated files",
            "json",
            truncated(geometry_json, 3),
            ["truncated_geometry_json.json:4:", "EOF"]
        ),
        case!(
            "truncated_nodes_json",
            "truncated files",
            "json",
            truncated(&read("../shared/domains/pit.json"), 0),
            ["truncated_nodes_json.json:1:", "EOF"]
        ),
        case!(
            "truncated_poly",
            "truncated files",
            "poly",
            truncated(&poly, 9),
            ["truncated_poly.poly:10:", "end of file", "vertex"]
        ),
        case!(
            "truncated_msh22",
            "truncated files",
            "msh",
            truncated(&v22, 24),
            ["truncated_msh22.msh:25:", "end of file"]
        ),
        case!(
            "truncated_msh41",
            "truncated files",
            "msh",
            truncated(&v41, 20),
            ["truncated_msh41.msh:21:", "expected an entity coordinate"]
        ),
        // --- Empty, unknown, not text ---------------------------------------------------
        case!(
            "empty_toml",
            "empty files",
            "toml",
            Vec::new(),
            ["empty_toml.toml:1:1", "the file is empty"]
        ),
        case!(
            "empty_json",
            "empty files",
            "json",
            b"  \n".to_vec(),
            ["empty_json.json:1:1", "the file is empty"]
        ),
        case!(
            "empty_poly",
            "empty files",
            "poly",
            Vec::new(),
            ["empty_poly.poly:1:1", "the file is empty"]
        ),
        case!(
            "empty_msh",
            "empty files",
            "msh",
            Vec::new(),
            ["empty_msh.msh:1:1", "the file is empty"]
        ),
        case!(
            "only_comments",
            "empty files",
            "poly",
            b"# nothing here\n\n".to_vec(),
            ["only_comments.poly:", "end of file"]
        ),
        case!(
            "unknown_format",
            "unknown format",
            "stl",
            b"solid x\nendsolid x\n".to_vec(),
            ["unknown_format.stl", "unknown input format '.stl'"]
        ),
        case!(
            "binary_msh",
            "not text",
            "msh",
            std::fs::read(repo().join("crates/quadpave/tests/fixtures/input/gmsh_binary_v41.msh"))
                .unwrap(),
            ["binary_msh.msh:2:", "binary .msh files are not supported"]
        ),
        case!(
            "latin1_json",
            "not text",
            "json",
            b"{\"name\": \"Stra\xdfe\", \"loops\": [[[0, 0], [1, 0], [1, 1], [0, 1]]]}".to_vec(),
            ["latin1_json.json:1:15", "not a UTF-8 text file", "0xDF"]
        ),
        case!(
            "utf16_toml",
            "not text",
            "toml",
            [0xFFu8, 0xFE]
                .iter()
                .copied()
                .chain("size = 1".encode_utf16().flat_map(|u| u.to_le_bytes()))
                .collect(),
            ["utf16_toml.toml:1:1", "UTF-16"]
        ),
    ]
}
