//! `quadpave check IN`: describe a domain (loops, nodes, orientation, parity, spacing, tags,
//! area) and say whether it can be meshed, without meshing it.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use quadpave::{BoundaryLoop, Domain, Result};
use serde::Serialize;

/// Parity of the boundary node count: an all-quad mesh that keeps every boundary edge
/// exists only for an even total.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Parity {
    Even,
    Odd,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Orientation {
    Ccw,
    Cw,
    /// Zero signed area (a collapsed loop).
    Degenerate,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Outer,
    Hole,
}

/// min / max / mean of the edge lengths of a loop.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    pub mean: f64,
}

impl Range {
    fn of(values: impl Iterator<Item = f64>) -> Option<Range> {
        let (mut min, mut max, mut sum, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        for v in values {
            min = min.min(v);
            max = max.max(v);
            sum += v;
            n += 1;
        }
        (n > 0).then(|| Range {
            min,
            max,
            mean: sum / n as f64,
        })
    }
}

/// One loop of the domain.
#[derive(Clone, Debug, Serialize)]
pub struct LoopInfo {
    pub index: usize,
    pub role: Role,
    pub nodes: usize,
    pub orientation: Orientation,
    /// Boundary edge lengths of the loop.
    pub edge_length: Option<Range>,
    /// Tag name → number of edges of this loop carrying it.
    pub tags: BTreeMap<String, usize>,
    /// Signed area (positive counter-clockwise).
    pub signed_area: f64,
}

/// What `check` reports.
#[derive(Clone, Debug, Serialize)]
pub struct DomainInfo {
    pub file: String,
    pub name: String,
    pub region: String,
    pub loops: Vec<LoopInfo>,
    pub nodes: usize,
    pub parity: Parity,
    /// Enclosed area (outer minus holes).
    pub area: f64,
    /// Whether the domain passed validation; if not, `error` says why.
    pub valid: bool,
    pub error: Option<String>,
}

fn orientation(a: f64) -> Orientation {
    if a > 0.0 {
        Orientation::Ccw
    } else if a < 0.0 {
        Orientation::Cw
    } else {
        Orientation::Degenerate
    }
}

/// A length with 6 significant digits, whatever the units' scale.
fn significant(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..=9).contains(&magnitude) {
        return format!("{x:.5e}");
    }
    format!("{x:.*}", (5 - magnitude).max(0) as usize)
}

fn loop_info(index: usize, l: &BoundaryLoop, tag_names: &[String]) -> LoopInfo {
    let n = l.len();
    let lengths = (0..n).map(|i| l.points[i].dist(l.points[(i + 1) % n]));
    let mut tags = BTreeMap::new();
    for &t in &l.edge_tags {
        let name = tag_names
            .get(t as usize)
            .cloned()
            .unwrap_or_else(|| format!("#{t}"));
        *tags.entry(name).or_insert(0) += 1;
    }
    let a = l.signed_area();
    LoopInfo {
        index,
        role: if index == 0 { Role::Outer } else { Role::Hole },
        nodes: n,
        orientation: orientation(a),
        edge_length: Range::of(lengths),
        tags,
        signed_area: a,
    }
}

impl DomainInfo {
    pub fn new(file: &Path, d: &Domain, validation: &Result<()>) -> DomainInfo {
        let nodes = d.node_count();
        DomainInfo {
            file: file.display().to_string(),
            name: d.name.clone(),
            region: d.region.clone(),
            loops: d
                .loops
                .iter()
                .enumerate()
                .map(|(i, l)| loop_info(i, l, &d.tags))
                .collect(),
            nodes,
            parity: if nodes % 2 == 0 {
                Parity::Even
            } else {
                Parity::Odd
            },
            area: d.area(),
            valid: validation.is_ok(),
            error: validation.as_ref().err().map(|e| e.to_string()),
        }
    }
}

impl fmt::Display for DomainInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: domain '{}' (region '{}'): {} loop(s), {} boundary nodes ({}), area {}",
            self.file,
            self.name,
            self.region,
            self.loops.len(),
            self.nodes,
            match self.parity {
                Parity::Even => "even",
                Parity::Odd => "odd",
            },
            self.area
        )?;
        writeln!(
            f,
            "  {:>4}  {:<5}  {:>7}  {:<6} {:>11}  {:>11}  {:>11}  tags (edges)",
            "loop", "role", "nodes", "orient", "min edge", "max edge", "mean edge"
        )?;
        for l in &self.loops {
            let (lo, hi, mean) = l
                .edge_length
                .as_ref()
                .map_or((f64::NAN, f64::NAN, f64::NAN), |r| (r.min, r.max, r.mean));
            let tags: Vec<String> = l.tags.iter().map(|(k, v)| format!("{k} ({v})")).collect();
            writeln!(
                f,
                "  {:>4}  {:<5}  {:>7}  {:<6} {:>11}  {:>11}  {:>11}  {}",
                l.index,
                match l.role {
                    Role::Outer => "outer",
                    Role::Hole => "hole",
                },
                l.nodes,
                match l.orientation {
                    Orientation::Ccw => "ccw",
                    Orientation::Cw => "cw",
                    Orientation::Degenerate => "flat",
                },
                significant(lo),
                significant(hi),
                significant(mean),
                tags.join(", ")
            )?;
        }
        if self.valid {
            writeln!(f, "OK: the domain can be meshed")?;
        }
        Ok(())
    }
}

/// `quadpave check IN [--json]`. Prints the description, then fails with the validation
/// error (if any) so that the exit code says whether the domain can be meshed.
pub fn run(path: &Path, json: bool) -> Result<()> {
    // Validated as `mesh` does, so that both name the same point numbers.
    let (d, validation) = quadpave::io::read_domain_and_validation(path)?;
    let info = DomainInfo::new(path, &d, &validation);
    if json {
        let text = serde_json::to_string_pretty(&info).map_err(|e| {
            quadpave::Error::Internal(format!("JSON of the domain description: {e}"))
        })?;
        println!("{text}");
    } else {
        print!("{info}");
    }
    validation
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadpave::Point;

    #[test]
    fn square_with_hole_is_described() {
        let sq = |s: f64, o: f64| {
            vec![
                Point::new(o, o),
                Point::new(o + s, o),
                Point::new(o + s, o + s),
                Point::new(o, o + s),
            ]
        };
        let mut d = Domain::from_loops("t", vec![sq(10.0, 0.0), sq(2.0, 4.0)]);
        let t = d.tag_id("wall");
        d.loops[0].edge_tags[0] = t;
        let info = DomainInfo::new(Path::new("t.json"), &d, &Ok(()));
        assert_eq!(info.nodes, 8);
        assert_eq!(info.parity, Parity::Even);
        assert!((info.area - 96.0).abs() < 1e-12);
        let outer = &info.loops[0];
        assert_eq!(
            (outer.role, outer.orientation),
            (Role::Outer, Orientation::Ccw)
        );
        assert_eq!(outer.tags.get("wall"), Some(&1));
        assert_eq!(outer.tags.get("outer"), Some(&3));
        let e = outer.edge_length.as_ref().unwrap();
        assert_eq!((e.min, e.max, e.mean), (10.0, 10.0, 10.0));
        assert_eq!(info.loops[1].orientation, Orientation::Cw);
        let text = info.to_string();
        assert!(
            text.contains("8 boundary nodes (even)") && text.contains("OK"),
            "{text}"
        );
    }

    #[test]
    fn lengths_keep_six_significant_digits() {
        assert_eq!(significant(0.238095238), "0.238095");
        assert_eq!(significant(1234.5678), "1234.57");
        assert_eq!(significant(2.5e-7), "2.50000e-7");
        assert_eq!(significant(0.0), "0");
    }

    #[test]
    fn invalid_domain_keeps_the_error() {
        let d = Domain::from_loops(
            "odd",
            vec![vec![
                Point::new(0.0, 0.0),
                Point::new(1.0, 0.0),
                Point::new(0.0, 1.0),
            ]],
        );
        let v = Err(quadpave::Error::InvalidDomain("odd count".into()));
        let info = DomainInfo::new(Path::new("odd.json"), &d, &v);
        assert_eq!(info.parity, Parity::Odd);
        assert!(!info.valid);
        assert!(info.error.as_deref().unwrap().contains("odd count"));
        assert!(!info.to_string().contains("OK"));
    }
}
