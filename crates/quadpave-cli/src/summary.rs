//! The quality summary printed by `quadpave mesh --report` and `quadpave quality`: element
//! count, QEAS (paper eq. 2) with the paper's Table 1 histogram, angles, scaled Jacobian,
//! aspect ratio and irregular interior nodes. Per-quad measures come from
//! [`quadpave::quality::quad_quality`]; this module only aggregates them.

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

use quadpave::quality::quad_quality;
use quadpave::{Error, Point, Result};
use serde::Serialize;

/// Upper bounds of the QEAS bins of the paper's Table 1 (the last bin is 0.5–1).
const QEAS_BIN_UPPER: [f64; 6] = [0.1, 0.2, 0.3, 0.4, 0.5, 1.0];

/// min / max / mean of one measure over all quads.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    pub mean: f64,
}

impl Range {
    pub fn of(values: impl Iterator<Item = f64>) -> Option<Range> {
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

/// One bin of the QEAS histogram: `lo <= QEAS < hi` (the last bin includes 1).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Bin {
    pub lo: f64,
    pub hi: f64,
    pub count: usize,
    pub percent: f64,
}

/// Quality summary of a quad mesh.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    pub quads: usize,
    /// Nodes used by at least one quad.
    pub nodes: usize,
    /// Nodes on the mesh boundary (on an edge that only one quad uses).
    pub boundary_nodes: usize,
    pub interior_nodes: usize,
    /// Interior nodes whose valence (number of edges) is not 4.
    pub irregular_interior_nodes: usize,
    /// Quads with a corner of non-positive Jacobian (inverted or not convex).
    pub inverted_quads: usize,
    /// Equiangle skewness, paper eq. 2 (0 square, 1 degenerate). `None` without quads.
    pub qeas: Option<Range>,
    /// Paper Table 1 bins.
    pub qeas_histogram: Vec<Bin>,
    /// Smallest / largest interior angle per quad, degrees.
    pub min_angle: Option<Range>,
    pub max_angle: Option<Range>,
    pub scaled_jacobian: Option<Range>,
    pub aspect_ratio: Option<Range>,
}

impl Summary {
    /// Summarize quads given as counter-clockwise indices into `points`. Indices must be in
    /// range (the readers and the mesher guarantee it).
    pub fn new(points: &[Point], quads: &[[u32; 4]]) -> Summary {
        let q: Vec<_> = quads
            .iter()
            .map(|qd| quad_quality(qd.map(|i| points[i as usize])))
            .collect();
        let (nodes, boundary_nodes, irregular) = node_counts(quads);
        let mut counts = [0usize; QEAS_BIN_UPPER.len()];
        for x in &q {
            counts[qeas_bin(x.qeas)] += 1;
        }
        let total = q.len().max(1) as f64;
        let qeas_histogram = counts
            .iter()
            .enumerate()
            .map(|(i, &count)| Bin {
                lo: if i == 0 { 0.0 } else { QEAS_BIN_UPPER[i - 1] },
                hi: QEAS_BIN_UPPER[i],
                count,
                percent: 100.0 * count as f64 / total,
            })
            .collect();
        Summary {
            quads: quads.len(),
            nodes,
            boundary_nodes,
            interior_nodes: nodes - boundary_nodes,
            irregular_interior_nodes: irregular,
            inverted_quads: q.iter().filter(|x| !(x.scaled_jacobian > 0.0)).count(),
            qeas: Range::of(q.iter().map(|x| x.qeas)),
            qeas_histogram,
            min_angle: Range::of(q.iter().map(|x| x.min_angle)),
            max_angle: Range::of(q.iter().map(|x| x.max_angle)),
            scaled_jacobian: Range::of(q.iter().map(|x| x.scaled_jacobian)),
            aspect_ratio: Range::of(q.iter().map(|x| x.aspect_ratio)),
        }
    }
}

/// Index of the Table 1 bin of a QEAS value (NaN counts as degenerate).
fn qeas_bin(qeas: f64) -> usize {
    QEAS_BIN_UPPER
        .iter()
        .position(|&hi| qeas < hi)
        .unwrap_or(QEAS_BIN_UPPER.len() - 1)
}

/// (used nodes, boundary nodes, irregular interior nodes). A boundary edge is one used by a
/// single quad; the valence of a node is its number of distinct edges.
fn node_counts(quads: &[[u32; 4]]) -> (usize, usize, usize) {
    let mut edge_use: HashMap<(u32, u32), u32> = HashMap::with_capacity(quads.len() * 2);
    for q in quads {
        for i in 0..4 {
            let (a, b) = (q[i], q[(i + 1) % 4]);
            *edge_use.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let mut valence: HashMap<u32, usize> = HashMap::with_capacity(quads.len() + 16);
    let mut on_boundary = std::collections::HashSet::new();
    for (&(a, b), &uses) in &edge_use {
        *valence.entry(a).or_insert(0) += 1;
        *valence.entry(b).or_insert(0) += 1;
        if uses == 1 {
            on_boundary.insert(a);
            on_boundary.insert(b);
        }
    }
    let irregular = valence
        .iter()
        .filter(|(n, &v)| v != 4 && !on_boundary.contains(n))
        .count();
    (valence.len(), on_boundary.len(), irregular)
}

fn fmt_range(
    f: &mut fmt::Formatter<'_>,
    name: &str,
    r: &Option<Range>,
    digits: usize,
) -> fmt::Result {
    match r {
        Some(r) => writeln!(
            f,
            "  {name:<18} min {:>9.prec$}  max {:>9.prec$}  mean {:>9.prec$}",
            r.min,
            r.max,
            r.mean,
            prec = digits
        ),
        None => writeln!(f, "  {name:<18} -"),
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} quads, {} nodes ({} boundary, {} interior, {} irregular interior)",
            self.quads,
            self.nodes,
            self.boundary_nodes,
            self.interior_nodes,
            self.irregular_interior_nodes
        )?;
        if self.inverted_quads > 0 {
            writeln!(
                f,
                "  WARNING: {} inverted or non-convex quads",
                self.inverted_quads
            )?;
        }
        fmt_range(f, "QEAS", &self.qeas, 4)?;
        fmt_range(f, "min angle (deg)", &self.min_angle, 2)?;
        fmt_range(f, "max angle (deg)", &self.max_angle, 2)?;
        fmt_range(f, "scaled Jacobian", &self.scaled_jacobian, 4)?;
        fmt_range(f, "aspect ratio", &self.aspect_ratio, 3)?;
        writeln!(f, "  QEAS histogram (paper Table 1 bins):")?;
        for b in &self.qeas_histogram {
            writeln!(
                f,
                "    {:.1}-{:.1}  {:>9}  {:>6.2}%",
                b.lo, b.hi, b.count, b.percent
            )?;
        }
        Ok(())
    }
}

/// `quadpave quality MESH [--json]`.
pub fn run_quality(path: &Path, json: bool) -> Result<()> {
    let m = quadpave::io::read_quad_mesh(path)?;
    if m.quads.is_empty() {
        return Err(Error::InvalidDomain(format!(
            "{}: the file has no quadrilateral elements{}",
            path.display(),
            if m.other_elements > 0 {
                format!(" (only {} other 2D elements)", m.other_elements)
            } else {
                String::new()
            }
        )));
    }
    if m.other_elements > 0 {
        eprintln!(
            "warning: {}: {} non-quad 2D elements skipped; the report covers the {} quads only",
            path.display(),
            m.other_elements,
            m.quads.len()
        );
    }
    let s = Summary::new(&m.points, &m.quads);
    if json {
        println!("{}", to_json(&s)?);
    } else {
        print!("{}: {s}", path.display());
    }
    Ok(())
}

/// Pretty JSON; non-finite numbers (e.g. the aspect ratio of a degenerate quad) become null.
pub fn to_json<T: Serialize>(v: &T) -> Result<String> {
    serde_json::to_string_pretty(v).map_err(|e| Error::Internal(format!("JSON report: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2x2 grid of unit squares, then the centre node moved: 9 nodes, 1 interior node of
    /// valence 4.
    fn grid() -> (Vec<Point>, Vec<[u32; 4]>) {
        let mut pts = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                pts.push(Point::new(i as f64, j as f64));
            }
        }
        let id = |i: u32, j: u32| j * 3 + i;
        let mut quads = Vec::new();
        for j in 0..2 {
            for i in 0..2 {
                quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        (pts, quads)
    }

    #[test]
    fn square_grid_is_perfect() {
        let (pts, quads) = grid();
        let s = Summary::new(&pts, &quads);
        assert_eq!(
            (s.quads, s.nodes, s.boundary_nodes, s.interior_nodes),
            (4, 9, 8, 1)
        );
        assert_eq!(s.irregular_interior_nodes, 0);
        assert_eq!(s.inverted_quads, 0);
        assert!(s.qeas.as_ref().unwrap().max.abs() < 1e-12);
        assert_eq!(s.qeas_histogram[0].count, 4);
        assert!((s.qeas_histogram[0].percent - 100.0).abs() < 1e-12);
        let text = s.to_string();
        assert!(text.starts_with("4 quads, 9 nodes"), "{text}");
    }

    #[test]
    fn moved_centre_changes_angles_and_bins() {
        let (mut pts, quads) = grid();
        pts[4] = Point::new(1.3, 1.2);
        let s = Summary::new(&pts, &quads);
        let expect: Vec<f64> = quads
            .iter()
            .map(|q| quad_quality(q.map(|i| pts[i as usize])).qeas)
            .collect();
        let max = expect.iter().cloned().fold(0.0, f64::max);
        assert_eq!(s.qeas.as_ref().unwrap().max, max);
        assert!(max > 0.1, "{s}");
        for b in &s.qeas_histogram {
            let want = expect.iter().filter(|&&x| b.lo <= x && x < b.hi).count();
            assert_eq!(b.count, want, "{s}");
        }
    }

    #[test]
    fn irregular_interior_node_is_counted() {
        // Three quads around an interior node: valence 3.
        let pts = vec![
            Point::new(0.0, 0.0), // centre
            Point::new(2.0, 0.0),
            Point::new(1.0, 1.7),
            Point::new(-1.0, 1.7),
            Point::new(-2.0, 0.0),
            Point::new(-1.0, -1.7),
            Point::new(1.0, -1.7),
        ];
        let quads = vec![[0, 1, 2, 3], [0, 3, 4, 5], [0, 5, 6, 1]];
        let s = Summary::new(&pts, &quads);
        assert_eq!((s.interior_nodes, s.irregular_interior_nodes), (1, 1));
    }

    #[test]
    fn bins_follow_table_1() {
        assert_eq!(qeas_bin(0.0), 0);
        assert_eq!(qeas_bin(0.0999), 0);
        assert_eq!(qeas_bin(0.1), 1);
        assert_eq!(qeas_bin(0.49), 4);
        assert_eq!(qeas_bin(0.5), 5);
        assert_eq!(qeas_bin(1.0), 5);
        assert_eq!(qeas_bin(f64::NAN), 5);
    }
}
