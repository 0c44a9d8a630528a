//! Pre-discretized boundary nodes in JSON: `{"name","description","loops":[[[x,y],...],...]}`.
//!
//! ```json
//! {
//!   "name": "plate",                       // optional (default: the file name)
//!   "description": "...",                  // optional, ignored
//!   "region": "fluid",                     // optional name of the meshed region
//!   "loops": [[[0, 0], [2, 0], [2, 1], [0, 1]], [[0.5, 0.5], ...]],
//!   "tags": ["wall", ["inlet", "wall", "outlet"]]   // optional
//! }
//! ```
//!
//! Loop 0 is the outer boundary, the others are holes; the last point joins the first (a
//! repeated first point at the end, as in GeoJSON, is accepted and dropped). Orientation is fixed as needed (outer counter-clockwise, holes clockwise), with
//! each tag staying on its geometric edge. Coordinates are kept bit for bit.
//!
//! `tags` is optional; entry `k` tags loop `k` and is either one name for the whole loop or a
//! list with one name per edge (edge `i` joins point `i` to point `i + 1` as written in the
//! file). Loops without an entry are tagged `outer`, `hole1`, `hole2`, ...
//!
//! Errors carry the line and column, and name the loop and point (`loops[1][4][0]` is the x
//! coordinate of point 4 of loop 1).

use serde::Deserialize;

use crate::geom::Point;
use crate::{BoundaryLoop, Domain, Error, Result, TagId};

/// Whether a JSON text is a boundary-node file (loops of coordinate pairs): its top-level
/// `loops` is a list whose first entry is a list of lists.
///
/// Streams through the text without building it in memory (a 1e7-node file stays cheap) and
/// ignores the values it does not need (even out-of-range numbers). A text that is not valid
/// JSON (truncated, `NaN`, a missing comma) is judged by how it starts: `"loops": [[[` means
/// boundary nodes, so that the syntax error is reported by the right parser, with the path
/// into the loops.
pub fn looks_like_nodes(text: &str) -> bool {
    match serde_json::from_str::<Sniff>(text) {
        Ok(Sniff(nodes)) => nodes,
        Err(_) => starts_like_nodes(text),
    }
}

/// `"loops"`, `:` and three opening brackets (whitespace allowed between them).
fn starts_like_nodes(text: &str) -> bool {
    text.match_indices("\"loops\"").any(|(i, key)| {
        let mut rest = text[i + key.len()..].trim_start();
        let Some(r) = rest.strip_prefix(':') else {
            return false;
        };
        rest = r;
        for _ in 0..3 {
            match rest.trim_start().strip_prefix('[') {
                Some(r) => rest = r,
                None => return false,
            }
        }
        true
    })
}

/// Result of [`looks_like_nodes`] on valid JSON.
struct Sniff(bool);

impl<'de> serde::Deserialize<'de> for Sniff {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::{IgnoredAny, MapAccess, SeqAccess, Visitor};

        /// `true` for a list (whose elements are skipped, or checked by `inner`).
        struct IsList(u8);
        impl<'de> serde::de::DeserializeSeed<'de> for IsList {
            type Value = bool;
            fn deserialize<D: serde::Deserializer<'de>>(
                self,
                d: D,
            ) -> std::result::Result<bool, D::Error> {
                d.deserialize_any(self)
            }
        }
        impl<'de> Visitor<'de> for IsList {
            type Value = bool;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("any JSON value")
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<bool, A::Error> {
                // Depth 0: any list. Depth k: a list whose first element is a depth-(k-1) list.
                let ok = if self.0 == 0 {
                    true
                } else {
                    seq.next_element_seed(IsList(self.0 - 1))?.unwrap_or(false)
                };
                while seq.next_element::<IgnoredAny>()?.is_some() {}
                Ok(ok)
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<bool, A::Error> {
                while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
                Ok(false)
            }
            fn visit_bool<E>(self, _: bool) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_i64<E>(self, _: i64) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_u64<E>(self, _: u64) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_f64<E>(self, _: f64) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_str<E>(self, _: &str) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_unit<E>(self) -> std::result::Result<bool, E> {
                Ok(false)
            }
        }

        struct Top;
        impl<'de> Visitor<'de> for Top {
            type Value = bool;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("any JSON value")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<bool, A::Error> {
                let mut nodes = false;
                while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
                    if key == "loops" {
                        // loops → first loop → first point: three nested lists.
                        nodes = map.next_value_seed(IsList(2))?;
                    } else {
                        map.next_value::<IgnoredAny>()?;
                    }
                }
                Ok(nodes)
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<bool, A::Error> {
                while seq.next_element::<IgnoredAny>()?.is_some() {}
                Ok(false)
            }
            fn visit_bool<E>(self, _: bool) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_i64<E>(self, _: i64) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_u64<E>(self, _: u64) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_f64<E>(self, _: f64) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_str<E>(self, _: &str) -> std::result::Result<bool, E> {
                Ok(false)
            }
            fn visit_unit<E>(self) -> std::result::Result<bool, E> {
                Ok(false)
            }
        }
        d.deserialize_any(Top).map(Sniff)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NodesFile {
    #[serde(default)]
    name: String,
    #[serde(default)]
    #[allow(dead_code)]
    description: String,
    #[serde(default)]
    region: Option<String>,
    loops: Vec<Vec<[f64; 2]>>,
    #[serde(default)]
    tags: Vec<LoopTags>,
}

/// Tags of one loop: one name, or one name per edge.
#[derive(Deserialize)]
#[serde(untagged)]
enum LoopTags {
    Loop(String),
    Edges(Vec<String>),
}

/// Parse boundary nodes; they are kept exactly.
pub fn parse(text: &str, file: &str) -> Result<Domain> {
    let mut domain = parse_as_given(text, file)?;
    domain.orient();
    Ok(domain)
}

/// [`parse`] without fixing the orientation: every loop's points in the file's order, so that
/// [`validate_as_given`](crate::validate::validate_as_given) reports the file's point numbers.
pub fn parse_as_given(text: &str, file: &str) -> Result<Domain> {
    let parsed: NodesFile = serde_json::from_str(text).map_err(|e| serde_error(text, file, &e))?;
    if parsed.loops.is_empty() {
        return Err(parse_error(
            text,
            file,
            &[Seg::key("loops")],
            "'loops' is empty: give at least the outer loop".into(),
        ));
    }
    if parsed.tags.len() > parsed.loops.len() {
        let msg = format!(
            "'tags' has {} entries but there are only {} loops",
            parsed.tags.len(),
            parsed.loops.len()
        );
        return Err(parse_error(text, file, &[Seg::key("tags")], msg));
    }
    let mut domain = Domain {
        name: parsed.name,
        region: parsed.region.unwrap_or_else(|| "domain".to_string()),
        loops: Vec::with_capacity(parsed.loops.len()),
        tags: Vec::new(),
    };
    for (l, mut pts) in parsed.loops.into_iter().enumerate() {
        // Closed-polyline convention (GeoJSON and others): the first point repeated at the end.
        if pts.len() > 3
            && pts.first().map(|p| p.map(f64::to_bits)) == pts.last().map(|p| p.map(f64::to_bits))
        {
            pts.pop();
        }
        let n = pts.len();
        let edge_tags = loop_tags(&mut domain, parsed.tags.get(l), l, n)
            .map_err(|m| parse_error(text, file, &[Seg::key("tags"), Seg::Index(l)], m))?;
        let points = pts.into_iter().map(Point::from).collect();
        domain.loops.push(BoundaryLoop { points, edge_tags });
    }
    Ok(domain)
}

/// Tag ids of the `n` edges of loop `l`.
fn loop_tags(
    domain: &mut Domain,
    spec: Option<&LoopTags>,
    l: usize,
    n: usize,
) -> Result<Vec<TagId>, String> {
    match spec {
        None => {
            let name = if l == 0 {
                "outer".to_string()
            } else {
                format!("hole{l}")
            };
            Ok(vec![domain.tag_id(&name); n])
        }
        Some(LoopTags::Loop(name)) => Ok(vec![domain.tag_id(name); n]),
        Some(LoopTags::Edges(names)) if names.len() == n => {
            Ok(names.iter().map(|s| domain.tag_id(s)).collect())
        }
        Some(LoopTags::Edges(names)) => Err(format!(
            "tags[{l}] has {} names but loop {l} has {n} edges (one name per edge, or a single \
             name for the whole loop)",
            names.len()
        )),
    }
}

fn serde_error(text: &str, file: &str, e: &serde_json::Error) -> Error {
    let (line, column) = (e.line(), e.column());
    let offset = byte_offset(text, line, column);
    let path = path_at(text, offset);
    let mut message = strip_position(&e.to_string());
    if let Some(word) = non_finite_word(text, offset) {
        message = format!("'{word}' is not a number in JSON: coordinates must be finite numbers");
    }
    if !path.is_empty() {
        message = format!("at {}{}: {message}", fmt_path(&path), describe(&path));
    }
    Error::Parse {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

/// `NaN`, `inf`, `-Infinity`, ... (any case) at `offset`: not JSON, though Python's `json`
/// module writes them, so they deserve their own message.
fn non_finite_word(text: &str, offset: usize) -> Option<&str> {
    let rest = text.get(offset..)?;
    let end = rest
        .char_indices()
        .find(|&(i, c)| !(c.is_ascii_alphabetic() || (i == 0 && (c == '-' || c == '+'))))
        .map_or(rest.len(), |(i, _)| i);
    let word = &rest[..end];
    let bare = word.trim_start_matches(['-', '+']).to_ascii_lowercase();
    matches!(bare.as_str(), "nan" | "inf" | "infinity").then_some(word)
}

/// serde_json appends " at line L column C"; we report those separately.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

fn parse_error(text: &str, file: &str, path: &[Seg], message: String) -> Error {
    let (line, column) = value_offset(text, path)
        .map(|o| line_column(text, o))
        .unwrap_or((0, 0));
    Error::Parse {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

/// " (loop 1, point 4, x)" for paths into `loops`.
fn describe(path: &[Seg]) -> String {
    let idx = |k: usize| match path.get(k) {
        Some(Seg::Index(i)) => Some(*i),
        _ => None,
    };
    if !matches!(path.first(), Some(Seg::Key(k)) if k == "loops") {
        return String::new();
    }
    match (idx(1), idx(2), idx(3)) {
        (Some(l), Some(p), Some(c)) => {
            let coord = ["x", "y"].get(c).copied().unwrap_or("extra value");
            format!(" (loop {l}, point {p}, {coord})")
        }
        (Some(l), Some(p), None) => format!(" (loop {l}, point {p})"),
        (Some(l), None, _) => format!(" (loop {l})"),
        _ => String::new(),
    }
}

// ---------------------------------------------------------------------------------------
// Locating things in JSON text. serde_json gives line/column but not *where in the
// structure* an error is; this small scanner recovers the path (`loops[1][4][0]`).

/// One step of a JSON path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

impl Seg {
    fn key(k: &str) -> Self {
        Seg::Key(k.to_string())
    }
}

fn fmt_path(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

struct Frame {
    array: bool,
    index: usize,
    key: Option<String>,
}

/// Walk the (possibly malformed) JSON text up to `end`, calling `f(path, offset)` at the start
/// of every value. Tolerant: it never fails, it just stops at `end` or at the end of the text.
fn walk(text: &str, end: usize, mut f: impl FnMut(&[Seg], usize) -> bool) {
    let bytes = text.as_bytes();
    let mut stack: Vec<Frame> = Vec::new();
    let path_of = |stack: &[Frame]| -> Vec<Seg> {
        stack
            .iter()
            .map(|fr| {
                if fr.array {
                    Seg::Index(fr.index)
                } else {
                    Seg::Key(fr.key.clone().unwrap_or_default())
                }
            })
            .collect()
    };
    let mut i = 0;
    let end = end.min(bytes.len());
    while i < end {
        let c = bytes[i];
        let expecting_key = matches!(stack.last(), Some(fr) if !fr.array && fr.key.is_none());
        match c {
            b' ' | b'\t' | b'\r' | b'\n' | b':' => i += 1,
            b',' => {
                if let Some(fr) = stack.last_mut() {
                    if fr.array {
                        fr.index += 1;
                    } else {
                        fr.key = None;
                    }
                }
                i += 1;
            }
            b'}' | b']' => {
                stack.pop();
                i += 1;
            }
            b'"' => {
                let (s, next) = scan_string(bytes, i);
                if expecting_key {
                    if let Some(fr) = stack.last_mut() {
                        fr.key = Some(s);
                    }
                } else if f(&path_of(&stack), i) {
                    return;
                }
                i = next;
            }
            b'{' | b'[' => {
                if f(&path_of(&stack), i) {
                    return;
                }
                stack.push(Frame {
                    array: c == b'[',
                    index: 0,
                    key: None,
                });
                i += 1;
            }
            _ => {
                if f(&path_of(&stack), i) {
                    return;
                }
                while i < bytes.len() && !b" \t\r\n,:]}[{\"".contains(&bytes[i]) {
                    i += 1;
                }
            }
        }
    }
}

/// The string starting at the quote `bytes[start]` and the index after its closing quote.
fn scan_string(bytes: &[u8], start: usize) -> (String, usize) {
    let mut i = start + 1;
    while i < bytes.len() && bytes[i] != b'"' {
        i += if bytes[i] == b'\\' { 2 } else { 1 };
    }
    let end = i.min(bytes.len());
    let s = String::from_utf8_lossy(&bytes[start + 1..end]).into_owned();
    (s, (end + 1).min(bytes.len()))
}

/// Path of the innermost value starting at or before `offset`.
pub(crate) fn path_at(text: &str, offset: usize) -> Vec<Seg> {
    let mut last = Vec::new();
    walk(text, offset + 1, |p, _| {
        last = p.to_vec();
        false
    });
    last
}

/// Byte offset where the value at `path` starts.
pub(crate) fn value_offset(text: &str, path: &[Seg]) -> Option<usize> {
    let mut found = None;
    walk(text, text.len(), |p, o| {
        if p == path {
            found = Some(o);
            true
        } else {
            false
        }
    });
    found
}

/// 1-based line and column (in bytes) of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let col = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, col)
}

/// Byte offset of a 1-based line and column (column 0 = start of line).
fn byte_offset(text: &str, line: usize, column: usize) -> usize {
    let mut off = 0;
    for (k, l) in text.split_inclusive('\n').enumerate() {
        if k + 1 == line {
            return (off + column.saturating_sub(1)).min(text.len());
        }
        off += l.len();
    }
    text.len().saturating_sub(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_err(text: &str) -> (usize, usize, String) {
        match parse(text, "in.json") {
            Err(Error::Parse {
                file,
                line,
                column,
                message,
            }) => {
                assert_eq!(file, "in.json");
                (line, column, message)
            }
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    const SQUARE: &str = r#"{"name": "sq", "loops": [[[0, 0], [1, 0], [1, 1], [0, 1]]]}"#;

    #[test]
    fn parses_loops_and_default_tags() {
        let d = parse(SQUARE, "sq.json").unwrap();
        assert_eq!(d.name, "sq");
        assert_eq!(d.loops.len(), 1);
        assert_eq!(d.loops[0].points[2], Point::new(1.0, 1.0));
        assert_eq!(d.tags, vec!["outer".to_string()]);
    }

    #[test]
    fn clockwise_outer_is_reversed_and_tags_follow_edges() {
        // Outer given clockwise with a tag per edge: edge (0,0)->(0,1) is "left".
        let text = r#"{"loops": [[[0,0],[0,1],[1,1],[1,0]], [[0.25,0.25],[0.75,0.25],[0.5,0.75]]],
                       "tags": [["left","top","right","bottom"], "hole"]}"#;
        let d = parse(text, "t.json").unwrap();
        assert!(d.loops[0].signed_area() > 0.0);
        assert!(d.loops[1].signed_area() < 0.0);
        let l = &d.loops[0];
        let n = l.len();
        let find = |a: Point, b: Point| {
            (0..n)
                .find(|&i| {
                    let (p, q) = (l.points[i], l.points[(i + 1) % n]);
                    (p == a && q == b) || (p == b && q == a)
                })
                .unwrap()
        };
        let left = find(Point::new(0.0, 0.0), Point::new(0.0, 1.0));
        assert_eq!(d.tags[l.edge_tags[left] as usize], "left");
        let bottom = find(Point::new(1.0, 0.0), Point::new(0.0, 0.0));
        assert_eq!(d.tags[l.edge_tags[bottom] as usize], "bottom");
        assert!(d.loops[1]
            .edge_tags
            .iter()
            .all(|&t| d.tags[t as usize] == "hole"));
        assert!(
            !d.tags.iter().any(|t| t == "outer"),
            "unused default tag listed: {:?}",
            d.tags
        );
    }

    #[test]
    fn repeated_closing_point_is_dropped() {
        let d = parse(
            r#"{"loops": [[[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]]}"#,
            "c.json",
        )
        .unwrap();
        assert_eq!(d.loops[0].len(), 4);
        crate::validate::validate(&d).unwrap();
        // Not the same point (bit for bit): kept, and validation reports it.
        let d = parse(
            r#"{"loops": [[[0, 0], [1, 0], [1, 1], [0, 1], [0, 1e-300]]]}"#,
            "c.json",
        )
        .unwrap();
        assert_eq!(d.loops[0].len(), 5);
    }

    #[test]
    fn non_numeric_coordinate_is_located() {
        let text = "{\"loops\": [[[0, 0], [1, 0], [1, 1], [0, 1]],\n  [[0.2, 0.2], [0.4, \"a\"], [0.3, 0.5]]]}";
        let (line, col, msg) = parse_err(text);
        assert_eq!(line, 2);
        assert!(col > 10, "column {col}");
        assert!(msg.contains("loops[1][1][1] (loop 1, point 1, y)"), "{msg}");
        assert!(msg.contains("invalid type"), "{msg}");
    }

    #[test]
    fn out_of_range_coordinate_is_located() {
        let text = "{\"loops\": [[[0, 0], [1e999, 0], [1, 1]]]}";
        let (line, _, msg) = parse_err(text);
        assert_eq!(line, 1);
        assert!(msg.contains("loop 0, point 1, x"), "{msg}");
    }

    #[test]
    fn syntax_errors_and_shape_errors() {
        let (line, _, msg) = parse_err("{\"loops\": [[[0, 0], [1, 0]\n [1, 1]]]}");
        assert_eq!(line, 2);
        assert!(msg.contains("expected"), "{msg}");
        let (_, _, msg) = parse_err("{\"loops\": [[[0, 0, 3], [1, 0], [1, 1]]]}");
        assert!(msg.contains("loop 0, point 0"), "{msg}");
        let (_, _, msg) = parse_err("{\"loop\": []}");
        assert!(msg.contains("unknown field `loop`"), "{msg}");
        let (line, _, msg) = parse_err("{\n\"loops\": []}");
        assert_eq!(line, 2);
        assert!(msg.contains("'loops' is empty"), "{msg}");
    }

    #[test]
    fn tag_count_mismatch_is_located() {
        let text = "{\"loops\": [[[0,0],[1,0],[1,1]]],\n \"tags\": [[\"a\", \"b\"]]}";
        let (line, _, msg) = parse_err(text);
        assert_eq!(line, 2);
        assert!(
            msg.contains("tags[0] has 2 names but loop 0 has 3 edges"),
            "{msg}"
        );
        let (_, _, msg) = parse_err("{\"loops\": [[[0,0],[1,0],[1,1]]], \"tags\": [\"a\", \"b\"]}");
        assert!(
            msg.contains("2 entries but there are only 1 loops"),
            "{msg}"
        );
    }

    /// Every number in the file, parsed independently with the (correctly rounded) standard
    /// library parser, must equal the coordinate we read, bit for bit.
    #[test]
    fn shared_domains_parse_bit_exact() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/domains");
        let mut n_files = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().and_then(|e| e.to_str()) != Some("json") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(looks_like_nodes(&text));
            let d = parse(&text, "x").unwrap();
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            let loops_text = &text[text.find("\"loops\"").unwrap()..];
            let numbers: Vec<f64> = loops_text
                .split(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
                .filter(|s| !s.is_empty() && s.chars().any(|c| c.is_ascii_digit()))
                .map(|s| s.parse::<f64>().unwrap())
                .collect();
            let n_loops = v["loops"].as_array().unwrap().len();
            assert_eq!(d.loops.len(), n_loops);
            // Our points (orientation may differ) as a multiset of bit patterns.
            let mut ours: Vec<(u64, u64)> = d
                .boundary_points()
                .map(|p| (p.x.to_bits(), p.y.to_bits()))
                .collect();
            let mut theirs: Vec<(u64, u64)> = numbers
                .chunks(2)
                .map(|c| (c[0].to_bits(), c[1].to_bits()))
                .collect();
            ours.sort_unstable();
            theirs.sort_unstable();
            assert_eq!(ours, theirs, "{}", path.display());
            n_files += 1;
        }
        assert!(n_files >= 11);
    }

    /// Truncated and corrupted files give errors, never panics.
    #[test]
    fn corrupted_files_never_panic() {
        let mut rng = crate::testing::Rng::new(17);
        let mut rnd = |n: usize| rng.below(n);
        let junk = [
            b'0', b'[', b']', b',', b' ', b'\n', b'"', b'\\', b'e', b'-', b'{', b'}',
        ];
        let text = r#"{"name": "a\"b", "loops": [[[0, 0], [1, 0], [1, 1], [0, 1]], [[0.2, 0.2], [0.2, 0.4], [0.4, 0.2]]],
                       "tags": [["a", "b", "c", "d"], "h"]}"#;
        for k in 0..text.len() {
            let _ = parse(&text[..k], "t.json");
        }
        for _ in 0..3000 {
            let mut bytes = text.as_bytes().to_vec();
            for _ in 0..2 {
                let i = rnd(bytes.len());
                bytes[i] = junk[rnd(junk.len())];
            }
            let _ = parse(&String::from_utf8(bytes).unwrap(), "t.json");
        }
    }

    #[test]
    fn path_scanner() {
        let t = r#"{"a": 1, "loops": [[[0, 1], [2, "x"]]]}"#;
        let off = t.find("\"x\"").unwrap();
        assert_eq!(
            path_at(t, off),
            vec![
                Seg::key("loops"),
                Seg::Index(0),
                Seg::Index(1),
                Seg::Index(1)
            ]
        );
        assert_eq!(
            value_offset(t, &[Seg::key("a")]),
            Some(t.find('1').unwrap())
        );
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
    }

    #[test]
    fn sniffing_tells_nodes_from_geometry_even_in_broken_json() {
        let nodes = r#"{"name": "a", "loops": [[[0, 0], [1, 0], [1, 1]]]}"#;
        assert!(looks_like_nodes(nodes));
        // Broken JSON that starts like nodes goes to this parser, whose error then names
        // the loop and point: truncated, NaN (not JSON) and an out-of-range number.
        for (text, want) in [
            (r#"{"loops": [[[0,0],[1,0],[1,1]"#, "EOF while parsing"),
            (
                r#"{"loops": [[[0,0],[1,0],[1, NaN]]]}"#,
                "loop 0, point 2, y",
            ),
            (
                r#"{"loops": [[[0,0],[1,0],[1, 1e400]]]}"#,
                "loop 0, point 2, y",
            ),
            (
                "{ \"loops\" :\n [ [\t[0,0],[1,0],[1,1]]",
                "EOF while parsing",
            ),
        ] {
            assert!(looks_like_nodes(text), "{text}");
            let (_, _, msg) = parse_err(text);
            assert!(msg.contains(want), "{text}: {msg}");
        }
        for text in [
            r#"{"loops": [{"curves": []}]}"#,
            r#"{"loop": [{"curves": [{"circle": {"center": [0, 0], "radius": 1}}]}]}"#,
            r#"{"loops": [{"curves": [{"line": {"to": [1, 1e400]}}]}]}"#,
            r#"{"loops": [[]]}"#,
            r#"{"loops": []}"#,
            r#"{"loops": 3}"#,
            r#"[[[[0, 0]]]]"#,
            r#"{"loops": [{"curves": ["#,
            "",
            "{",
        ] {
            assert!(!looks_like_nodes(text), "{text}");
        }
    }
}
