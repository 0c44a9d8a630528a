//! Geometry files (TOML or JSON, one schema): loops of curves with sizing and tags.
//!
//! The file deserializes into [`crate::boundary::Geometry`] and is discretized by
//! [`crate::boundary::discretize`]. Unknown keys are errors; syntax errors and per-curve
//! mistakes are reported with the file, line and column; mistakes that involve several curves
//! (gaps, odd totals) name the loop and curves. The format: `docs/geometry-format.md`.

use serde::Deserialize;

use crate::boundary::{self, ArcVia, Curve, CurveSpec, Direction, Geometry, GeometryLoop, Sizing};
use crate::geom::Point;
use crate::{Domain, Error, Result};

/// Surface syntax of a geometry file.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Syntax {
    Toml,
    Json,
}

/// Parse and discretize a geometry file.
pub fn parse(text: &str, syntax: Syntax, file: &str) -> Result<Domain> {
    let (geom, positions) = read(text, syntax, file)?;
    boundary::discretize_located(&geom).map_err(|(e, at)| match e {
        // Point at the curve (or the loop's first curve) when the file gives positions.
        Error::InvalidDomain(msg) => {
            let pos = at.loop_index.and_then(|li| {
                let curves = positions.get(li)?;
                curves.get(at.curve.unwrap_or(0)).copied()
            });
            match pos {
                Some((line, column)) => {
                    Error::InvalidDomain(format!("{file}:{line}:{column}: {msg}"))
                }
                None => Error::InvalidDomain(format!("{file}: {msg}")),
            }
        }
        other => other,
    })
}

/// Parse a geometry file without discretizing it.
pub fn parse_geometry(text: &str, syntax: Syntax, file: &str) -> Result<Geometry> {
    read(text, syntax, file).map(|(g, _)| g)
}

/// 1-based (line, column) of each curve entry, by loop (TOML only: JSON gives none).
type Positions = Vec<Vec<(usize, usize)>>;

fn read(text: &str, syntax: Syntax, file: &str) -> Result<(Geometry, Positions)> {
    match syntax {
        Syntax::Toml => {
            let raw: RawFile<toml::Spanned<RawCurve>> =
                toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
            let positions = raw
                .loops
                .iter()
                .map(|l| {
                    l.curves
                        .iter()
                        .map(|c| line_column(text, c.span().start))
                        .collect()
                })
                .collect();
            let geom = raw.into_geometry(|li, ci, c| {
                let (line, column) = line_column(text, c.span().start);
                c.into_inner()
                    .into_spec()
                    .map_err(|(kind, m)| Error::Parse {
                        file: file.to_string(),
                        line,
                        column,
                        message: match kind {
                            Some(k) => format!("loop {li}, curve {ci} ({k}): {m}"),
                            None => format!("loop {li}, curve {ci}: {m}"),
                        },
                    })
            })?;
            Ok((geom, positions))
        }
        // serde_json has no spans: check inside deserialization so the error gets a position.
        Syntax::Json => {
            let raw: RawFile<CheckedCurve> =
                serde_json::from_str(text).map_err(|e| json_error(file, &e))?;
            Ok((raw.into_geometry(|_, _, c| Ok(c.0))?, Vec::new()))
        }
    }
}

fn toml_error(text: &str, file: &str, e: &toml::de::Error) -> Error {
    let (line, column) = e.span().map_or((0, 0), |s| line_column(text, s.start));
    let mut message = e.message().trim().to_string();
    // A syntax error at the very end of the text: most likely a file cut short.
    if e.span().is_some_and(|s| s.start >= text.trim_end().len()) && !text.trim().is_empty() {
        message.push_str(" (the file ends here: is it cut short?)");
    }
    Error::Parse {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

fn json_error(file: &str, e: &serde_json::Error) -> Error {
    // serde_json's Display appends " at line L column C"; we report those separately.
    let text = e.to_string();
    let message = match text.rfind(" at line ") {
        Some(i) if e.line() > 0 => text[..i].to_string(),
        _ => text,
    };
    Error::Parse {
        file: file.to_string(),
        line: e.line(),
        column: e.column(),
        message,
    }
}

/// 1-based line and column (in characters) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

type XY = [f64; 2];

fn pt(p: XY) -> Point {
    Point::new(p[0], p[1])
}

/// The file, generic over how curve entries are read (spanned for TOML, checked for JSON).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile<C> {
    name: Option<String>,
    /// Free text, ignored.
    #[allow(dead_code)]
    description: Option<String>,
    region: Option<String>,
    size: Option<f64>,
    max_ratio: Option<f64>,
    #[serde(rename = "loop", alias = "loops")]
    loops: Vec<RawLoop<C>>,
}

impl<C> RawFile<C> {
    fn into_geometry(
        self,
        mut curve: impl FnMut(usize, usize, C) -> Result<CurveSpec>,
    ) -> Result<Geometry> {
        let mut loops = Vec::with_capacity(self.loops.len());
        for (li, l) in self.loops.into_iter().enumerate() {
            let curves = l
                .curves
                .into_iter()
                .enumerate()
                .map(|(ci, c)| curve(li, ci, c))
                .collect::<Result<Vec<_>>>()?;
            let mut gl = GeometryLoop::new(curves);
            gl.tag = l.tag;
            gl.size = l.size;
            gl.outer = l.outer;
            loops.push(gl);
        }
        let mut g = Geometry::new(loops);
        g.name = self.name.unwrap_or_default();
        if let Some(r) = self.region {
            g.region = r;
        }
        g.size = self.size;
        if let Some(r) = self.max_ratio {
            g.max_ratio = r;
        }
        Ok(g)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoop<C> {
    tag: Option<String>,
    size: Option<f64>,
    #[serde(default)]
    outer: bool,
    curves: Vec<C>,
}

/// A curve entry checked during deserialization (so that the error carries a position).
#[derive(Deserialize)]
#[serde(try_from = "RawCurve")]
struct CheckedCurve(CurveSpec);

impl TryFrom<RawCurve> for CheckedCurve {
    type Error = String;

    fn try_from(r: RawCurve) -> Result<Self, String> {
        r.into_spec()
            .map(CheckedCurve)
            .map_err(|(kind, m)| match kind {
                Some(k) => format!("{k} curve: {m}"),
                None => m,
            })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCurve {
    line: Option<RawLine>,
    arc: Option<RawArc>,
    circle: Option<RawCircle>,
    polyline: Option<RawPolyline>,
    spline: Option<RawSpline>,
    tag: Option<String>,
    size: Option<f64>,
    n: Option<usize>,
    size_start: Option<f64>,
    size_end: Option<f64>,
    ratio: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLine {
    from: Option<XY>,
    to: XY,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArc {
    from: Option<XY>,
    to: XY,
    center: Option<XY>,
    through: Option<XY>,
    direction: Option<RawDirection>,
}

#[derive(Deserialize)]
#[serde(rename_all = "lowercase")]
enum RawDirection {
    Ccw,
    Cw,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCircle {
    center: XY,
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPolyline {
    points: Vec<XY>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpline {
    points: Vec<XY>,
    #[serde(default)]
    periodic: bool,
}

impl RawCurve {
    /// The checked curve; errors say which kind of curve (when that much is clear).
    fn into_spec(self) -> Result<CurveSpec, (Option<&'static str>, String)> {
        let given = self.kinds_given();
        let curve = self
            .curve(&given)
            .map_err(|m| ((given.len() == 1).then(|| given[0]), m))?;
        let kind = curve.kind();
        let mut spec = CurveSpec::new(curve);
        spec.tag = self.tag;
        spec.sizing = Sizing {
            size: self.size,
            n: self.n,
            size_start: self.size_start,
            size_end: self.size_end,
            ratio: self.ratio,
        };
        spec.check().map_err(|e| (Some(kind), e))?;
        Ok(spec)
    }

    /// The curve kinds this entry sets (exactly one is right).
    fn kinds_given(&self) -> Vec<&'static str> {
        [
            ("line", self.line.is_some()),
            ("arc", self.arc.is_some()),
            ("circle", self.circle.is_some()),
            ("polyline", self.polyline.is_some()),
            ("spline", self.spline.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, set)| set.then_some(k))
        .collect()
    }

    fn curve(&self, given: &[&str]) -> Result<Curve, String> {
        if given.len() != 1 {
            return Err(format!(
                "a curve entry needs exactly one of `line`, `arc`, `circle`, `polyline`, `spline`; \
                 this one has {}",
                if given.is_empty() {
                    "none".to_string()
                } else {
                    given.join(", ")
                }
            ));
        }
        if let Some(l) = &self.line {
            return Ok(Curve::Line {
                from: l.from.map(pt),
                to: pt(l.to),
            });
        }
        if let Some(a) = &self.arc {
            let via = match (a.center, a.through, &a.direction) {
                (Some(c), None, Some(d)) => ArcVia::Center {
                    center: pt(c),
                    direction: match d {
                        RawDirection::Ccw => Direction::Ccw,
                        RawDirection::Cw => Direction::Cw,
                    },
                },
                (Some(_), None, None) => {
                    return Err(
                        "an arc with a `center` needs `direction = \"ccw\"` or \"cw\"".into(),
                    )
                }
                (None, Some(t), None) => ArcVia::Through(pt(t)),
                (None, Some(_), Some(_)) => {
                    return Err(
                        "`direction` goes with `center`; an arc `through` a point already has one"
                            .into(),
                    )
                }
                (Some(_), Some(_), _) => return Err("give `center` or `through`, not both".into()),
                (None, None, _) => {
                    return Err("give `center` (with `direction`) or `through`".into())
                }
            };
            return Ok(Curve::Arc {
                from: a.from.map(pt),
                to: pt(a.to),
                via,
            });
        }
        if let Some(c) = &self.circle {
            return Ok(Curve::Circle {
                center: pt(c.center),
                radius: c.radius,
            });
        }
        if let Some(p) = &self.polyline {
            return Ok(Curve::Polyline {
                points: p.points.iter().copied().map(pt).collect(),
            });
        }
        let s = self.spline.as_ref().expect("exactly one kind is set");
        Ok(Curve::Spline {
            points: s.points.iter().copied().map(pt).collect(),
            periodic: s.periodic,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");

    fn toml(text: &str) -> Result<Domain> {
        parse(text, Syntax::Toml, "g.toml")
    }

    fn parse_err(r: Result<Domain>) -> (usize, usize, String) {
        match r {
            Err(Error::Parse {
                file,
                line,
                column,
                message,
            }) => {
                assert!(file == "g.toml" || file == "g.json");
                (line, column, message)
            }
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    const SQUARE: &str = r#"
name = "sq"
size = 0.5
[[loop]]
curves = [
  { line = { from = [0, 0], to = [2, 0] }, tag = "bottom" },
  { line = { to = [2, 2] } },
  { line = { to = [0, 2] } },
  { line = { to = [0, 0] }, n = 3 },
]
"#;

    #[test]
    fn every_example_parses_discretizes_to_an_even_count_and_keeps_its_tags() {
        let mut seen = 0;
        for entry in std::fs::read_dir(EXAMPLES).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().and_then(|e| e.to_str()) != Some("toml") {
                continue;
            }
            seen += 1;
            let text = std::fs::read_to_string(&path).unwrap();
            let label = path.display().to_string();
            assert!(
                text.starts_with('#'),
                "{label}: start with a comment saying what it is"
            );
            let d = parse(&text, Syntax::Toml, &label).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(d.node_count() % 2, 0, "{label}");
            assert!(!d.name.is_empty(), "{label}");
            crate::validate::validate(&d).unwrap_or_else(|e| panic!("{label}: {e}"));
            // Every tag written in the file is on some edge, and every edge tag is known.
            for line in text.lines() {
                for part in line.split("tag = \"").skip(1) {
                    let tag = &part[..part.find('"').unwrap()];
                    let id = d
                        .tags
                        .iter()
                        .position(|t| t == tag)
                        .unwrap_or_else(|| panic!("{label}: tag {tag}"));
                    assert!(
                        d.loops.iter().any(|l| l.edge_tags.contains(&(id as u32))),
                        "{label}: tag {tag} is on no edge"
                    );
                }
            }
            for l in &d.loops {
                assert!(l.edge_tags.iter().all(|&t| (t as usize) < d.tags.len()));
            }
        }
        assert!(seen >= 8, "only {seen} examples");
    }

    #[test]
    fn paper_examples_match_the_benchmark_domains() {
        // Same shapes and comparable spacing as the pre-discretized benchmark files.
        for name in ["pit", "transition", "three_circles", "complex"] {
            let text = std::fs::read_to_string(format!("{EXAMPLES}/{name}.toml")).unwrap();
            let d = toml(&text).unwrap();
            let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/domains/");
            let Ok(reference) = std::fs::read_to_string(format!("{path}{name}.json")) else {
                continue; // the shared folder is beside the clone in CI; skip when absent
            };
            let v: serde_json::Value = serde_json::from_str(&reference).unwrap();
            let loops = v["loops"].as_array().unwrap();
            assert_eq!(loops.len(), d.loops.len(), "{name}");
            let ref_area: f64 = loops
                .iter()
                .map(|l| {
                    let p: Vec<Point> = l
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|q| Point::new(q[0].as_f64().unwrap(), q[1].as_f64().unwrap()))
                        .collect();
                    crate::geom::signed_area(&p)
                })
                .sum();
            assert!(
                (d.area() - ref_area.abs()).abs() < 0.01 * ref_area.abs(),
                "{name}: {} vs {ref_area}",
                d.area()
            );
            let ref_n: usize = loops.iter().map(|l| l.as_array().unwrap().len()).sum();
            let n = d.node_count() as f64;
            assert!(
                (n / ref_n as f64 - 1.0).abs() < 0.15,
                "{name}: {n} nodes vs {ref_n}"
            );
        }
    }

    #[test]
    fn toml_and_json_give_the_same_domain() {
        let json = r#"{"name": "sq", "size": 0.5, "loop": [{"curves": [
            {"line": {"from": [0, 0], "to": [2, 0]}, "tag": "bottom"},
            {"line": {"to": [2, 2]}}, {"line": {"to": [0, 2]}}, {"line": {"to": [0, 0]}, "n": 3}]}]}"#;
        let a = toml(SQUARE).unwrap();
        let b = parse(json, Syntax::Json, "g.json").unwrap();
        assert_eq!(a, b);
        assert_eq!(
            a.node_count(),
            4 + 4 + 4 + 3 + 1,
            "parity fixed on a free side"
        );
        assert_eq!(a.tags, vec!["bottom", "outer"]);
        assert!(!crate::io::nodes_json::looks_like_nodes(json));
        // `loops` is accepted for `loop`, and `description` is free text.
        let alias = json.replacen("\"loop\"", "\"description\": \"a square\", \"loops\"", 1);
        assert_eq!(parse(&alias, Syntax::Json, "g.json").unwrap(), a);
        assert!(!crate::io::nodes_json::looks_like_nodes(&alias));
    }

    #[test]
    fn toml_syntax_errors_have_line_and_column() {
        let (line, col, msg) = parse_err(toml(
            "size = 0.5\n[[loop]]\ncurves = [\n  { line = { to = [1, 2 } },\n]\n",
        ));
        assert_eq!(line, 4, "{msg}");
        assert!(col > 20, "{col}: {msg}");
        let (line, col, msg) = parse_err(toml("size = 0.5\nname = 3\n"));
        assert_eq!((line, col), (2, 8), "{msg}");
        assert!(msg.contains("expected a string"), "{msg}");
    }

    #[test]
    fn unknown_keys_are_errors_naming_the_key() {
        let bad = SQUARE.replace("tag = \"bottom\"", "tga = \"bottom\"");
        let (line, col, msg) = parse_err(toml(&bad));
        assert!(
            msg.contains("unknown field `tga`") && msg.contains("`tag`"),
            "{msg}"
        );
        assert_eq!(line, 6);
        assert!(col > 40, "{col}");
        let (line, _, msg) = parse_err(toml(&SQUARE.replace("size = 0.5", "sise = 0.5")));
        assert!(msg.contains("unknown field `sise`"), "{msg}");
        assert_eq!(line, 3);
        let (_, _, msg) = parse_err(toml(
            &SQUARE.replace("to = [2, 2]", "to = [2, 2], center = [1, 1]"),
        ));
        assert!(msg.contains("unknown field `center`"), "{msg}");
        let json =
            r#"{"loop": [{"curves": [{"circle": {"center": [0, 0], "radius": 1}, "sizes": 1}]}]}"#;
        let (line, col, msg) = parse_err(parse(json, Syntax::Json, "g.json"));
        assert!(
            msg.contains("unknown field `sizes`") && line == 1 && col > 50,
            "{line}:{col}: {msg}"
        );
    }

    #[test]
    fn bad_curve_values_point_at_the_curve() {
        for (from, to, want) in [
            (
                "size = 0.5\n",
                "size = nan\n",
                "`size` must be a positive finite number, got NaN",
            ),
            (
                "n = 3",
                "n = 0",
                "`n` (the number of edges) must be at least 1",
            ),
            ("n = 3", "n = 3, size = 1", "either `n`"),
            (
                "to = [2, 2]",
                "to = [2, inf]",
                "`to` (2, inf) is not a finite point",
            ),
            (
                "{ line = { to = [0, 2] } }",
                "{ tag = \"x\" }",
                "exactly one of `line`",
            ),
            (
                "{ line = { to = [0, 2] } }",
                "{ line = { to = [0, 2] }, arc = { to = [1, 1], through = [0, 0] } }",
                "this one has line, arc",
            ),
            (
                "{ line = { to = [0, 2] } }",
                "{ arc = { to = [0, 2], center = [1, 2] } }",
                "needs `direction",
            ),
            (
                "{ line = { to = [0, 2] } }",
                "{ circle = { center = [1, 2], radius = -1 } }",
                "radius must be a positive number, got -1",
            ),
            (
                "{ line = { to = [0, 2] } }",
                "{ line = { to = [0, 2] }, ratio = 1.1 }",
                "`ratio` needs `n`",
            ),
        ] {
            let text = SQUARE.replace(from, to);
            assert_ne!(text, SQUARE, "{from}");
            let r = toml(&text);
            if from.starts_with("size") {
                // The file-level size is checked when discretizing.
                let m = r.unwrap_err().to_string();
                assert!(
                    m.starts_with("invalid domain: g.toml: ") && m.contains(want),
                    "{m}"
                );
                continue;
            }
            let (line, col, msg) = parse_err(r);
            assert!(msg.contains(want), "{msg}");
            assert!(msg.starts_with("loop 0, curve "), "{msg}");
            if !want.contains("exactly one") && !want.contains("this one has") {
                assert!(msg.contains("): "), "names the curve kind: {msg}");
            }
            let curve_line = text
                .lines()
                .position(|l| l.contains(to.lines().next().unwrap()))
                .unwrap()
                + 1;
            assert_eq!((line, col), (curve_line, 3), "{msg}");
        }
        // JSON: the same check, positioned by serde_json.
        let json = r#"{"loop": [{"curves": [
            {"circle": {"center": [0, 0], "radius": 0}, "size": 1}]}]}"#;
        let (line, _, msg) = parse_err(parse(json, Syntax::Json, "g.json"));
        assert!(
            line == 2 && msg.contains("radius must be a positive number, got 0"),
            "{line}: {msg}"
        );
        let (line, col, msg) = parse_err(parse(
            "{\"loop\": [\n  {\"curves\": [}]}",
            Syntax::Json,
            "g.json",
        ));
        assert!(
            line == 2 && col > 10 && !msg.contains(" at line "),
            "{line}:{col}: {msg}"
        );
    }

    #[test]
    fn loop_level_errors_name_the_file_and_loop() {
        let text = SQUARE.replace(
            "{ line = { to = [0, 0] }",
            "{ line = { from = [0, 2.5], to = [0, 0] }",
        );
        let m = toml(&text).unwrap_err().to_string();
        assert!(
            m.contains("g.toml:9:3: loop 0 ('outer'): curve 2 (line) ends at (0, 2) but curve 3 (line) starts at (0, 2.5) (gap 5e-1)"),
            "{m}"
        );
        let odd = "[[loop]]\ncurves = [{ circle = { center = [0, 0], radius = 1 }, n = 7 }]\n";
        let m = toml(odd).unwrap_err().to_string();
        assert!(
            m.contains("7 edges in total, an odd number")
                && m.contains("loop 0 ('outer') curve 0 (n = 7)"),
            "{m}"
        );
    }

    #[test]
    fn line_column_counts_characters() {
        let t = "ab\nµx\ny";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 3), (2, 1));
        assert_eq!(line_column(t, 5), (2, 2)); // after the two-byte µ
        assert_eq!(line_column(t, 100), (3, 2));
    }
}
