//! Element quality (QEAS, angles, scaled Jacobian, aspect ratio) and the mesh report.

use std::fmt;

use serde::Serialize;

use crate::geom::Point;
use crate::mesh::{EdgeLists, PAR_CHUNK};

/// Quality measures of one quad.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct QuadQuality {
    /// Equiangle skewness (paper eq. 2): max((θmax − 90)/90, (90 − θmin)/90); 0 for a square.
    pub qeas: f64,
    /// Smallest interior angle, degrees.
    pub min_angle: f64,
    /// Largest interior angle, degrees.
    pub max_angle: f64,
    /// Smallest corner Jacobian divided by the lengths of its two edges (1 for a rectangle,
    /// ≤ 0 for an inverted or non-convex quad).
    pub scaled_jacobian: f64,
    /// Longest edge over shortest edge.
    pub aspect_ratio: f64,
}

/// The angle measures of [`QuadQuality`] alone (`qeas`, `min_angle`, `max_angle`), bit for
/// bit as [`quad_quality`] gives them, without the edge lengths, the scaled Jacobian and the
/// aspect ratio: for the paver, which scores every element it places by its angles.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct QuadAngles {
    pub qeas: f64,
    pub min_angle: f64,
    pub max_angle: f64,
}

/// The [`QuadAngles`] of a quad given by its four corners, counter-clockwise.
#[inline]
pub fn quad_angles(p: [Point; 4]) -> QuadAngles {
    let (cross, dot) = corner_products(&p);
    angles_of(&cross, &dot)
}

/// The cross and dot products at each corner of `p` of the edges to the next corner and to
/// the previous one (not the reverse of the previous edge: that differs in the sign of a
/// zero).
#[inline]
fn corner_products(p: &[Point; 4]) -> ([f64; 4], [f64; 4]) {
    let (mut cross, mut dot) = ([0.0; 4], [0.0; 4]);
    for i in 0..4 {
        let u = p[(i + 1) % 4] - p[i];
        let v = p[(i + 3) % 4] - p[i];
        (cross[i], dot[i]) = (u.cross(v), u.dot(v));
    }
    (cross, dot)
}

/// The [`QuadAngles`] of the corners whose products are `cross` and `dot`.
#[inline]
fn angles_of(cross: &[f64; 4], dot: &[f64; 4]) -> QuadAngles {
    let (min_angle, max_angle) = angle_extremes(cross, dot);
    let qeas = ((max_angle - 90.0) / 90.0)
        .max((90.0 - min_angle) / 90.0)
        .clamp(0.0, 1.0);
    QuadAngles {
        qeas,
        min_angle,
        max_angle,
    }
}

/// Quality of a quad given by its four corners, counter-clockwise.
pub fn quad_quality(p: [Point; 4]) -> QuadQuality {
    // Edge k runs from corner k to corner k + 1, and its length (hypot ignores signs) is also
    // that of the edge to the previous corner at corner k + 1: computed once.
    let len = [0, 1, 2, 3].map(|k| (p[(k + 1) % 4] - p[k]).norm());
    let (cross, dot) = corner_products(&p);
    let mut sj = f64::INFINITY;
    let mut lmin = f64::INFINITY;
    let mut lmax: f64 = 0.0;
    for i in 0..4 {
        let (lu, lv) = (len[i], len[(i + 3) % 4]);
        lmin = lmin.min(lu);
        lmax = lmax.max(lu);
        let j = if lu > 0.0 && lv > 0.0 {
            cross[i] / (lu * lv)
        } else {
            -1.0
        };
        sj = sj.min(j);
    }
    let QuadAngles {
        qeas,
        min_angle,
        max_angle,
    } = angles_of(&cross, &dot);
    QuadQuality {
        qeas,
        min_angle,
        max_angle,
        scaled_jacobian: sj,
        aspect_ratio: if lmin > 0.0 {
            lmax / lmin
        } else {
            f64::INFINITY
        },
    }
}

/// Interior angle (degrees, in (0, 360): a reflex corner of a non-convex quad counts as
/// more than 180) of a corner whose edges' cross and dot products are `cross` and `dot`.
#[inline]
fn corner_angle(cross: f64, dot: f64) -> f64 {
    let a = cross.atan2(dot).to_degrees();
    if a < 0.0 {
        a + 360.0
    } else {
        a
    }
}

/// The smallest and the largest of `values`, each taken in turn with `min` and `max`.
#[inline]
fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    })
}

/// The [`min_max`] of the [`corner_angle`]s of four corners, with an arctangent only at the
/// corners that can hold them. When every corner turns left (`cross > 0`, all finite),
/// `dot / (|dot| + cross)` falls strictly with the angle, at a rate between 1/2 and 1 per
/// radian, and is within a few ulps of its value: a corner more than [`ANGLE_MARGIN`] from
/// the extreme value of it is more than 1e-12 radians from the extreme angle, far beyond
/// the error of the arctangents (an ulp or two of 3), so the extremes over the corners
/// within the margin are those over all four, bit for bit. Anything else (a reflex or
/// degenerate corner, a signed zero that decides `atan2`, a NaN) takes the arctangent of
/// every corner.
#[inline]
fn angle_extremes(cross: &[f64; 4], dot: &[f64; 4]) -> (f64, f64) {
    // `den` is finite only if both products are (a NaN or an infinity fails the test).
    let den = [0, 1, 2, 3].map(|k| dot[k].abs() + cross[k]);
    let turns_left = (0..4).fold(true, |ok, k| {
        ok & (cross[k] > 0.0) & (den[k] < f64::INFINITY)
    });
    if !turns_left {
        return min_max((0..4).map(|k| corner_angle(cross[k], dot[k])));
    }
    let pseudo = [0, 1, 2, 3].map(|k| dot[k] / den[k]);
    let (small, large) = min_max(pseudo.into_iter());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..4 {
        // The largest angle has the smallest pseudo-angle, and the other way round.
        let near_max = pseudo[k] <= small + ANGLE_MARGIN;
        let near_min = pseudo[k] >= large - ANGLE_MARGIN;
        if near_max || near_min {
            let a = corner_angle(cross[k], dot[k]);
            if near_min {
                lo = lo.min(a);
            }
            if near_max {
                hi = hi.max(a);
            }
        }
    }
    (lo, hi)
}

/// How close (in [`angle_extremes`]'s pseudo-angle) a corner must be to the extreme one to
/// have its arctangent taken: a thousand times its rounding error and more.
const ANGLE_MARGIN: f64 = 1e-12;

/// Upper edges of the QEAS histogram bins of the paper's Table 1: 0–0.1, 0.1–0.2, 0.2–0.3,
/// 0.3–0.4, 0.4–0.5, 0.5–1. A value on an edge goes to the upper bin (0.1 is in 0.1–0.2).
pub const QEAS_BIN_EDGES: [f64; 7] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 1.0];

/// Index of the Table 1 bin of a QEAS value (0..6).
pub fn qeas_bin(qeas: f64) -> usize {
    (1..6).take_while(|&i| qeas >= QEAS_BIN_EDGES[i]).count()
}

/// Aspect ratio (longest over shortest edge) above which [`QualityReport`] counts a quad as
/// stretched.
pub const STRETCHED_ASPECT: f64 = 10.0;

/// Quality of every quad of a mesh, in quad order. Large meshes are evaluated on the rayon
/// pool in chunks; each value depends on its quad alone and the results are collected in
/// quad order, so the output is the same whatever the number of threads.
pub fn per_element(points: &[Point], quads: &[[u32; 4]]) -> Vec<QuadQuality> {
    use rayon::prelude::*;
    let one = |q: &[u32; 4]| quad_quality(q.map(|n| points[n as usize]));
    if quads.len() >= 2 * PAR_CHUNK {
        quads.par_iter().with_min_len(PAR_CHUNK).map(one).collect()
    } else {
        quads.iter().map(one).collect()
    }
}

/// One bin of the QEAS histogram.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QeasBin {
    pub from: f64,
    pub to: f64,
    pub count: usize,
    /// Share of all elements, in percent.
    pub percent: f64,
}

/// Quality of a whole quad mesh: the paper's Table 1 histogram plus the usual extremes and
/// the node-valence structure. Works on any quad mesh (ours or one read from a file).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QualityReport {
    pub elements: usize,
    /// Nodes used by at least one quad.
    pub nodes: usize,
    /// Table 1 bins (see [`QEAS_BIN_EDGES`]).
    pub qeas_histogram: Vec<QeasBin>,
    pub mean_qeas: f64,
    pub max_qeas: f64,
    /// Smallest / largest interior angle over all quads, degrees.
    pub min_angle: f64,
    pub max_angle: f64,
    pub min_scaled_jacobian: f64,
    pub max_aspect_ratio: f64,
    /// Quads whose aspect ratio exceeds [`STRETCHED_ASPECT`]: slivers and quads with a
    /// vanishing edge, which QEAS and the scaled Jacobian do not see.
    pub stretched_elements: usize,
    /// Quads with a scaled Jacobian ≤ 0 (inverted or not convex).
    pub invalid_elements: usize,
    /// Nodes not on a boundary edge (an edge used by one quad only).
    pub interior_nodes: usize,
    /// Interior nodes whose valence (number of edges) is not 4.
    pub irregular_interior_nodes: usize,
    /// `irregular_interior_nodes` as a percentage of `interior_nodes`.
    pub irregular_percent: f64,
    /// `valence_histogram[v]` = number of interior nodes with v edges.
    pub valence_histogram: Vec<usize>,
    /// Nodes on the mesh boundary.
    pub boundary_nodes: usize,
}

/// Compute the [`QualityReport`] of a quad mesh (quads as node indices into `points`).
/// Indices out of range are a caller bug and panic; readers check them.
pub fn report(points: &[Point], quads: &[[u32; 4]]) -> QualityReport {
    // Element measures and node topology are independent: on two threads when large.
    let (per, topo) = if quads.len() >= 2 * PAR_CHUNK {
        rayon::join(
            || per_element(points, quads),
            || Topology::of(points.len(), quads),
        )
    } else {
        (
            per_element(points, quads),
            Topology::of(points.len(), quads),
        )
    };
    let n = quads.len();
    let mut bins = [0usize; 6];
    let (mut sum, mut max_q) = (0.0, 0.0f64);
    let (mut min_a, mut max_a) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut min_sj, mut max_ar) = (f64::INFINITY, 0.0f64);
    let (mut invalid, mut stretched) = (0, 0);
    for q in &per {
        bins[qeas_bin(q.qeas)] += 1;
        sum += q.qeas;
        max_q = max_q.max(q.qeas);
        min_a = min_a.min(q.min_angle);
        max_a = max_a.max(q.max_angle);
        min_sj = min_sj.min(q.scaled_jacobian);
        max_ar = max_ar.max(q.aspect_ratio);
        invalid += usize::from(q.scaled_jacobian <= 0.0);
        stretched += usize::from(q.aspect_ratio > STRETCHED_ASPECT);
    }
    let pct = |c: usize, of: usize| {
        if of == 0 {
            0.0
        } else {
            100.0 * c as f64 / of as f64
        }
    };
    let qeas_histogram = (0..6)
        .map(|i| QeasBin {
            from: QEAS_BIN_EDGES[i],
            to: QEAS_BIN_EDGES[i + 1],
            count: bins[i],
            percent: pct(bins[i], n),
        })
        .collect();
    let mut valence_histogram = Vec::new();
    let (mut interior, mut irregular, mut boundary, mut used) = (0, 0, 0, 0);
    for v in 0..points.len() {
        if !topo.used[v] {
            continue;
        }
        used += 1;
        if topo.on_boundary[v] {
            boundary += 1;
            continue;
        }
        interior += 1;
        let val = topo.valence[v] as usize;
        irregular += usize::from(val != 4);
        if valence_histogram.len() <= val {
            valence_histogram.resize(val + 1, 0);
        }
        valence_histogram[val] += 1;
    }
    let finite_or_zero = |x: f64| if n == 0 { 0.0 } else { x };
    QualityReport {
        elements: n,
        nodes: used,
        qeas_histogram,
        mean_qeas: if n == 0 { 0.0 } else { sum / n as f64 },
        max_qeas: max_q,
        min_angle: finite_or_zero(min_a),
        max_angle: finite_or_zero(max_a),
        min_scaled_jacobian: finite_or_zero(min_sj),
        max_aspect_ratio: finite_or_zero(max_ar),
        stretched_elements: stretched,
        invalid_elements: invalid,
        interior_nodes: interior,
        irregular_interior_nodes: irregular,
        irregular_percent: pct(irregular, interior),
        valence_histogram,
        boundary_nodes: boundary,
    }
}

/// Edge-based node data of a quad mesh given as plain arrays.
struct Topology {
    used: Vec<bool>,
    on_boundary: Vec<bool>,
    valence: Vec<u32>,
}

impl Topology {
    fn of(n_points: usize, quads: &[[u32; 4]]) -> Self {
        let mut used = vec![false; n_points];
        for q in quads {
            for &a in q {
                used[a as usize] = true;
            }
        }
        // Every undirected edge once, with the number of quads using it.
        let edges = EdgeLists::build(n_points, quads, true, |_| false);
        let mut on_boundary = vec![false; n_points];
        let mut valence = vec![0u32; n_points];
        edges.for_each_run(|a, b, count| {
            valence[a as usize] += 1;
            valence[b as usize] += 1;
            if count == 1 {
                on_boundary[a as usize] = true;
                on_boundary[b as usize] = true;
            }
        });
        Topology {
            used,
            on_boundary,
            valence,
        }
    }
}

impl QualityReport {
    /// Share of elements (percent) in Table 1 bin `i` (0 = QEAS below 0.1).
    pub fn percent_in_bin(&self, i: usize) -> f64 {
        self.qeas_histogram[i].percent
    }

    /// One line for logs and scripts.
    pub fn summary(&self) -> String {
        format!(
            "{} quads, {} nodes, QEAS<0.1 {:.2} %, mean QEAS {:.3}, max QEAS {:.3}, angles {:.1}°–{:.1}°, \
             min scaled Jacobian {:.3}, max aspect ratio {:.1}, irregular interior nodes {} ({:.2} %)",
            self.elements,
            self.nodes,
            self.percent_in_bin(0),
            self.mean_qeas,
            self.max_qeas,
            self.min_angle,
            self.max_angle,
            self.min_scaled_jacobian,
            self.max_aspect_ratio,
            self.irregular_interior_nodes,
            self.irregular_percent
        )
    }

    /// The report as pretty-printed JSON (field names as in this struct).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report of plain numbers always serializes")
    }
}

impl fmt::Display for QualityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "elements           {}", self.elements)?;
        writeln!(
            f,
            "nodes              {} ({} boundary, {} interior)",
            self.nodes, self.boundary_nodes, self.interior_nodes
        )?;
        if self.elements == 0 {
            return writeln!(f, "(no elements)");
        }
        writeln!(f, "QEAS (equiangle skewness, 0 = square)")?;
        writeln!(f, "  bin         count   share")?;
        for b in &self.qeas_histogram {
            writeln!(
                f,
                "  {:.1}–{:.1}   {:>7}  {:>6.2} %",
                b.from, b.to, b.count, b.percent
            )?;
        }
        writeln!(f, "  mean {:.4}   max {:.4}", self.mean_qeas, self.max_qeas)?;
        writeln!(
            f,
            "angles             min {:.2}°   max {:.2}°",
            self.min_angle, self.max_angle
        )?;
        writeln!(f, "scaled Jacobian    min {:.4}", self.min_scaled_jacobian)?;
        writeln!(
            f,
            "aspect ratio       max {:.3}   above {STRETCHED_ASPECT}: {}",
            self.max_aspect_ratio, self.stretched_elements
        )?;
        if self.invalid_elements > 0 {
            writeln!(
                f,
                "INVALID elements   {} (inverted or not convex)",
                self.invalid_elements
            )?;
        }
        writeln!(
            f,
            "irregular interior nodes {} of {} ({:.2} %)",
            self.irregular_interior_nodes, self.interior_nodes, self.irregular_percent
        )?;
        let vals: Vec<String> = self
            .valence_histogram
            .iter()
            .enumerate()
            .filter(|&(_, &c)| c > 0)
            .map(|(v, c)| format!("{v}: {c}"))
            .collect();
        writeln!(f, "interior valences  {}", vals.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(nx: usize, ny: usize) -> (Vec<Point>, Vec<[u32; 4]>) {
        let mut pts = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                pts.push(Point::new(i as f64, j as f64));
            }
        }
        let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
        let mut quads = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        (pts, quads)
    }

    #[test]
    fn report_of_a_grid_with_one_sheared_column() {
        // 3x3 grid of unit squares; shift the top row right by 1/sqrt(3) so that the top
        // row quads become parallelograms with 60°/120° corners. Computed by hand:
        // 6 squares (QEAS 0) + 3 parallelograms (QEAS 1/3).
        let (mut pts, quads) = grid(3, 3);
        let t = 1.0 / 3f64.sqrt();
        for p in pts.iter_mut().filter(|p| p.y == 3.0) {
            p.x += t;
        }
        let r = report(&pts, &quads);
        assert_eq!(r.elements, 9);
        assert_eq!(r.nodes, 16);
        let counts: Vec<usize> = r.qeas_histogram.iter().map(|b| b.count).collect();
        assert_eq!(counts, vec![6, 0, 0, 3, 0, 0]);
        assert!((r.percent_in_bin(0) - 600.0 / 9.0).abs() < 1e-9);
        assert!((r.max_qeas - 1.0 / 3.0).abs() < 1e-12);
        assert!((r.mean_qeas - 1.0 / 9.0).abs() < 1e-12);
        assert!((r.min_angle - 60.0).abs() < 1e-9 && (r.max_angle - 120.0).abs() < 1e-9);
        assert!((r.min_scaled_jacobian - 3f64.sqrt() / 2.0).abs() < 1e-12);
        // Parallelogram edges: 1 (horizontal) and 2/sqrt(3) (slanted).
        assert!((r.max_aspect_ratio - 2.0 / 3f64.sqrt()).abs() < 1e-12);
        // 4 interior nodes, all of valence 4; 12 boundary nodes.
        assert_eq!(
            (
                r.interior_nodes,
                r.boundary_nodes,
                r.irregular_interior_nodes
            ),
            (4, 12, 0)
        );
        assert_eq!(r.valence_histogram, vec![0, 0, 0, 0, 4]);
        assert_eq!(r.invalid_elements, 0);
        assert_eq!(r.stretched_elements, 0);
    }

    #[test]
    fn report_counts_stretched_quads() {
        // A 1×3 strip of squares, then the middle column squeezed to widths 0.09 and 0.11:
        // aspect ratios 1/0.09 (above 10) and 1/0.11 (below).
        let (mut pts, quads) = grid(3, 1);
        let r = report(&pts, &quads);
        assert_eq!(r.stretched_elements, 0);
        for p in pts.iter_mut().filter(|p| p.x == 2.0) {
            p.x = 1.09;
        }
        let r = report(&pts, &quads);
        assert!((r.max_aspect_ratio - 1.0 / 0.09).abs() < 1e-9);
        assert_eq!(r.stretched_elements, 1);
        pts.iter_mut()
            .filter(|p| p.x == 1.09)
            .for_each(|p| p.x = 1.11);
        assert_eq!(report(&pts, &quads).stretched_elements, 0);
    }

    #[test]
    fn report_counts_irregular_nodes_and_ignores_unused_points() {
        // A square split into 3 quads around a centre node c (valence 3), plus an unused point.
        //   3-----6-----2
        //   |     |     |
        //   7-----c     5      c = (0.5, 0.5) is interior, valence 3
        //   |      \    |
        //   0-----4-----1
        let pts = vec![
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(0.0, 1.0),
            Point::new(0.5, 0.0),
            Point::new(1.0, 0.5),
            Point::new(0.5, 1.0),
            Point::new(0.0, 0.5),
            Point::new(0.5, 0.5),
            Point::new(9.0, 9.0),
        ];
        let quads = vec![[0, 4, 8, 7], [4, 1, 5, 8], [8, 5, 2, 6]];
        // Only 3 of the 4 quads: the fourth corner is left out so that 8 sits on the
        // boundary; then add it back to make 8 interior with valence 4.
        let r = report(&pts, &quads);
        assert_eq!((r.interior_nodes, r.irregular_interior_nodes), (0, 0));
        let mut quads4 = quads.clone();
        quads4.push([7, 8, 6, 3]);
        let r = report(&pts, &quads4);
        assert_eq!(
            (r.nodes, r.interior_nodes, r.irregular_interior_nodes),
            (9, 1, 0)
        );
        // Merge the two left quads into one ([0,4,8,6], cutting corner 3): the centre keeps
        // edges to 4, 5 and 6 only, all shared by two quads, so it is interior with valence 3.
        let quads3 = vec![[0, 4, 8, 6], [4, 1, 5, 8], [8, 5, 2, 6]];
        let r = report(&pts, &quads3);
        assert_eq!((r.elements, r.nodes), (3, 7));
        assert_eq!(
            (r.interior_nodes, r.irregular_interior_nodes),
            (1, 1),
            "{r}"
        );
        assert_eq!(r.valence_histogram, vec![0, 0, 0, 1]);
    }

    #[test]
    fn valence_three_interior_node_and_outputs() {
        // Hexagon-like patch: 3 quads around an interior node of valence 3.
        let c = Point::new(0.0, 0.0);
        let mut pts = vec![c];
        for k in 0..6 {
            let a = std::f64::consts::PI / 3.0 * k as f64 - std::f64::consts::FRAC_PI_2 / 3.0;
            pts.push(Point::new(a.cos(), a.sin()));
        }
        let quads = vec![[0, 1, 2, 3], [0, 3, 4, 5], [0, 5, 6, 1]];
        let r = report(&pts, &quads);
        assert_eq!((r.interior_nodes, r.irregular_interior_nodes), (1, 1));
        assert_eq!(r.valence_histogram, vec![0, 0, 0, 1]);
        assert!((r.irregular_percent - 100.0).abs() < 1e-12);
        // Each quad: corners 120° at c and at the far vertex, 60° at the two sides...
        // the far vertex corner is 120°, sides 60°: QEAS = 30/90.
        assert!((r.max_qeas - 1.0 / 3.0).abs() < 1e-9, "{}", r.max_qeas);
        let text = r.to_string();
        assert!(
            text.contains("0.3–0.4") && text.contains("irregular interior nodes 1 of 1"),
            "{text}"
        );
        let json: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
        assert_eq!(json["elements"], 3);
        assert_eq!(json["qeas_histogram"][3]["count"], 3);
        assert!(r.summary().contains("3 quads"));
        assert_eq!(qeas_bin(0.0), 0);
        assert_eq!(qeas_bin(0.1), 1);
        assert_eq!(qeas_bin(0.49), 4);
        assert_eq!(qeas_bin(1.0), 5);
        // Empty mesh: no panic, zeros.
        let e = report(&pts, &[]);
        assert_eq!((e.elements, e.nodes), (0, 0));
        assert!(e.to_string().contains("no elements"));
    }

    /// The per-corner formulation `quad_quality` had before each edge length was shared
    /// between its two corners; the two must agree bit for bit.
    fn reference_quality(p: [Point; 4]) -> QuadQuality {
        let mut min_a = f64::INFINITY;
        let mut max_a = f64::NEG_INFINITY;
        let mut sj = f64::INFINITY;
        let mut lmin = f64::INFINITY;
        let mut lmax: f64 = 0.0;
        for i in 0..4 {
            let (prev, cur, next) = (p[(i + 3) % 4], p[i], p[(i + 1) % 4]);
            let (u, v) = (next - cur, prev - cur);
            let (lu, lv) = (u.norm(), v.norm());
            lmin = lmin.min(lu);
            lmax = lmax.max(lu);
            let cross = u.cross(v);
            sj = sj.min(if lu > 0.0 && lv > 0.0 {
                cross / (lu * lv)
            } else {
                -1.0
            });
            let mut a = cross.atan2(u.dot(v)).to_degrees();
            if a < 0.0 {
                a += 360.0;
            }
            min_a = min_a.min(a);
            max_a = max_a.max(a);
        }
        let qeas = ((max_a - 90.0) / 90.0)
            .max((90.0 - min_a) / 90.0)
            .clamp(0.0, 1.0);
        QuadQuality {
            qeas,
            min_angle: min_a,
            max_angle: max_a,
            scaled_jacobian: sj,
            aspect_ratio: if lmin > 0.0 {
                lmax / lmin
            } else {
                f64::INFINITY
            },
        }
    }

    fn bits(q: QuadQuality) -> [u64; 5] {
        [
            q.qeas,
            q.min_angle,
            q.max_angle,
            q.scaled_jacobian,
            q.aspect_ratio,
        ]
        .map(f64::to_bits)
    }

    #[test]
    fn shared_edge_lengths_change_no_bit() {
        let mut rng = crate::testing::Rng::new(0x853c_49e6_748f_ea9bu64);
        let mut rnd = || rng.range(-1.0, 1.0);
        for k in 0..20_000 {
            let s = if k % 3 == 0 { 1e-7 } else { 1e3 };
            let q = [(); 4].map(|_| Point::new(rnd() * s + 5.0, rnd() * s - 3.0));
            assert_eq!(bits(quad_quality(q)), bits(reference_quality(q)), "{q:?}");
        }
        // Degenerate: repeated corners, signed zeros.
        let a = Point::new(1.0, 2.0);
        let z = Point::new(0.0, -0.0);
        let nz = Point::new(-0.0, 0.0);
        for q in [
            [a, a, Point::new(3.0, 2.0), Point::new(1.0, 4.0)],
            [z, nz, Point::new(1.0, 0.0), Point::new(0.0, 1.0)],
            [nz, z, nz, z],
        ] {
            assert_eq!(bits(quad_quality(q)), bits(reference_quality(q)), "{q:?}");
        }
    }

    #[test]
    fn angle_extremes_from_a_few_arctangents_change_no_bit() {
        // Convex quads, where the arctangents are taken at the extreme corners only: squares
        // and rectangles turned and moved, their corners shaken by 1e-3 down to below an ulp
        // (angles that differ by about the margin or less), and corners on a circle.
        let mut rng = crate::testing::Rng::new(0x2545_f491_4f6c_dd1du64);
        let mut rnd = || rng.range(-1.0, 1.0);
        let mut quads = Vec::new();
        for k in 0..40_000 {
            let shake = [0.0, 1e-16, 1e-14, 1e-12, 1e-10, 1e-6, 1e-3][k % 7];
            let (w, h) = (1.0 + rnd().abs() * 3.0, 1.0);
            let (c, s) = if k % 2 == 0 {
                (1.0, 0.0)
            } else {
                let t: f64 = rnd() * 3.2;
                (t.cos(), t.sin())
            };
            let o = Point::new(rnd() * 1e3, rnd() * 1e3);
            let mut q = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)].map(|(x, y)| {
                let (x, y) = (x + rnd() * shake, y + rnd() * shake);
                Point::new(o.x + c * x - s * y, o.y + s * x + c * y)
            });
            if k % 5 == 0 {
                // On a circle, counter-clockwise: convex, angles anywhere in (0, 180).
                let mut t = [(); 4].map(|_| (rnd() + 1.0) * std::f64::consts::PI);
                t.sort_by(f64::total_cmp);
                q = t.map(|t| Point::new(o.x + t.cos(), o.y + t.sin()));
            }
            quads.push(q);
        }
        let mut fast = 0;
        for q in quads {
            let got = quad_quality(q);
            assert_eq!(bits(got), bits(reference_quality(q)), "{q:?}");
            fast += usize::from(got.max_angle < 180.0 && got.scaled_jacobian > 0.0);
        }
        assert!(fast > 35_000, "{fast} convex quads");
    }

    #[test]
    fn angle_extremes_hold_for_corners_a_rounding_apart() {
        // Four corners at angles within a few ulps of each other (and of 90°, 45°, 135°),
        // given by products of very different sizes: where the pseudo-angle and the
        // arctangent may round into different orders. The extremes must be those of all
        // four arctangents.
        let mut rng = crate::testing::Rng::new(0x9e37_79b9_7f4a_7c15);
        let mut rnd = || rng.f64();
        let reference = |cross: &[f64; 4], dot: &[f64; 4]| {
            min_max((0..4).map(|k| corner_angle(cross[k], dot[k])))
        };
        let mut disagree = 0;
        for k in 0..200_000 {
            let base = [0.25, 0.5, 0.75][k % 3] * std::f64::consts::PI;
            let (mut cross, mut dot) = ([0.0; 4], [0.0; 4]);
            for i in 0..4 {
                let t = base * (1.0 + (rnd() - 0.5) * 1e-15);
                let r = 10f64.powf(rnd() * 12.0 - 6.0);
                (cross[i], dot[i]) = (r * t.sin(), r * t.cos());
            }
            let (want, got) = (reference(&cross, &dot), angle_extremes(&cross, &dot));
            assert_eq!(
                [got.0, got.1].map(f64::to_bits),
                [want.0, want.1].map(f64::to_bits),
                "{cross:?} {dot:?}"
            );
            // How often the pseudo-angle's order is not the arctangents' (the margin's work).
            let pseudo = |i: usize| dot[i] / (dot[i].abs() + cross[i]);
            let angle = |i: usize| corner_angle(cross[i], dot[i]);
            disagree += usize::from(
                (0..4).any(|i| (0..4).any(|j| pseudo(i) < pseudo(j) && angle(i) < angle(j))),
            );
        }
        assert!(
            disagree > 0,
            "no corners whose orders differ: the test shows nothing"
        );
    }

    #[test]
    fn report_is_identical_on_one_and_two_threads() {
        // A perturbed 120 x 100 grid: large enough for the parallel path, every quad distinct.
        let (mut pts, quads) = grid(120, 100);
        assert!(quads.len() >= 2 * PAR_CHUNK);
        for (k, p) in pts.iter_mut().enumerate() {
            let t = k as f64 * 0.618_033_988_749_895;
            p.x += 0.2 * (t * 7.0).sin();
            p.y += 0.2 * (t * 3.0).cos();
        }
        let run = |k: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .unwrap()
                .install(|| (report(&pts, &quads), per_element(&pts, &quads)))
        };
        let (r1, p1) = run(1);
        let (r2, p2) = run(2);
        assert_eq!(r1.to_json(), r2.to_json());
        assert_eq!(r1, r2);
        assert_eq!(p1.len(), quads.len());
        for (k, (a, b)) in p1.iter().zip(&p2).enumerate() {
            assert_eq!(bits(*a), bits(*b), "quad {k}");
            let seq = quad_quality(quads[k].map(|n| pts[n as usize]));
            assert_eq!(bits(*a), bits(seq), "quad {k}");
        }
        // The perturbation makes a spread of qualities: the comparison is not vacuous.
        assert!(r1.max_qeas > r1.mean_qeas && r1.mean_qeas > 0.0);
        assert_eq!(
            (r1.interior_nodes, r1.irregular_interior_nodes),
            (119 * 99, 0)
        );
    }

    #[test]
    fn the_whole_pipeline_gives_the_same_mesh_on_one_and_two_threads() {
        // A square with 100 boundary segments a side: about 10^4 quads, past the size at
        // which quality evaluation and the final check go parallel.
        let n = 100;
        let mut pts = Vec::new();
        for k in 0..4 * n {
            let t = (k % n) as f64 / n as f64;
            pts.push(match k / n {
                0 => Point::new(t, 0.0),
                1 => Point::new(1.0, t),
                2 => Point::new(1.0 - t, 1.0),
                _ => Point::new(0.0, 1.0 - t),
            });
        }
        let d = crate::Domain::from_loops("square", vec![pts]);
        let run = |k: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .unwrap()
                .install(|| {
                    let m = crate::mesh(&d, &crate::MeshOptions::default()).expect("meshes");
                    let r = report(&m.points, &m.quads);
                    (m, r)
                })
        };
        let (m1, r1) = run(1);
        let (m2, r2) = run(2);
        assert!(m1.quads.len() >= 2 * PAR_CHUNK, "{}", m1.quads.len());
        assert_eq!(m1, m2);
        let bits = |m: &crate::QuadMesh| -> Vec<u64> {
            m.points
                .iter()
                .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
                .collect()
        };
        assert_eq!(bits(&m1), bits(&m2));
        assert_eq!(r1.to_json(), r2.to_json());
    }

    #[test]
    fn square_rhombus_and_dart() {
        let sq = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(0.0, 1.0),
        ];
        let q = quad_quality(sq);
        assert!(q.qeas.abs() < 1e-12 && (q.scaled_jacobian - 1.0).abs() < 1e-12);
        // Rhombus with 60° and 120° corners: QEAS = 30/90.
        let s = 3f64.sqrt() / 2.0;
        let rh = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.5, s),
            Point::new(0.5, s),
        ];
        let q = quad_quality(rh);
        assert!((q.qeas - 1.0 / 3.0).abs() < 1e-12, "{q:?}");
        assert!((q.min_angle - 60.0).abs() < 1e-9 && (q.max_angle - 120.0).abs() < 1e-9);
        assert!((q.scaled_jacobian - s).abs() < 1e-12);
        // A dart (non-convex) has a negative scaled Jacobian and QEAS 1.
        let dart = [
            Point::new(0.0, 0.0),
            Point::new(2.0, 1.0),
            Point::new(0.0, 2.0),
            Point::new(0.5, 1.0),
        ];
        let q = quad_quality(dart);
        assert!(q.scaled_jacobian < 0.0 && q.qeas == 1.0 && q.max_angle > 180.0);
    }
}
