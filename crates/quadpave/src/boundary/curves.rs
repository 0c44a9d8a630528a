//! Arclength-parameterised curve pieces: straight segments, circular arcs and centripetal
//! Catmull-Rom splines. Every node placed on a piece is an evaluation of the true curve
//! (arcs via the angle, splines via their cubic), never an interpolation of a polyline.

use crate::geom::{orient, Point};

/// One piece of boundary between two corner nodes, parameterised by arclength.
#[derive(Clone, Debug)]
pub(crate) enum Path {
    Segment { a: Point, b: Point },
    Arc(ArcPath),
    Spline(SplinePath),
}

impl Path {
    pub fn length(&self) -> f64 {
        match self {
            Path::Segment { a, b } => a.dist(*b),
            Path::Arc(arc) => arc.radius * arc.sweep.abs(),
            Path::Spline(sp) => sp.length(),
        }
    }

    /// The exact start point (a corner node).
    pub fn start(&self) -> Point {
        match self {
            Path::Segment { a, .. } => *a,
            Path::Arc(arc) => arc.start,
            Path::Spline(sp) => sp.start,
        }
    }

    /// The point at arclength `s` from the start (`0 <= s <= length`).
    pub fn point_at(&self, s: f64) -> Point {
        match self {
            Path::Segment { a, b } => {
                let l = a.dist(*b);
                a.lerp(*b, if l > 0.0 { s / l } else { 0.0 })
            }
            Path::Arc(arc) => arc.point_at(s),
            Path::Spline(sp) => sp.point_at(s),
        }
    }
}

/// Turning direction of an arc.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Direction {
    /// Counter-clockwise.
    #[default]
    Ccw,
    /// Clockwise.
    Cw,
}

/// A circular arc from `start` around `center`; `sweep` is the signed angle (positive
/// counter-clockwise), `theta0` the angle of `start`. The end node is the next curve's start.
#[derive(Clone, Debug)]
pub(crate) struct ArcPath {
    pub center: Point,
    pub radius: f64,
    pub theta0: f64,
    pub sweep: f64,
    pub start: Point,
}

/// Relative tolerance for "this point lies on that circle".
const ON_CIRCLE_TOL: f64 = 1e-6;

impl ArcPath {
    /// Arc around `center` from `start` to `end` turning `dir`. Both ends must be on one circle.
    pub fn from_center(
        start: Point,
        end: Point,
        center: Point,
        dir: Direction,
    ) -> Result<Self, String> {
        let r = start.dist(center);
        let r_end = end.dist(center);
        if r == 0.0 {
            return Err(format!("the arc's start {} is its center", fmt_pt(start)));
        }
        if start == end {
            return Err(format!(
                "the arc starts and ends at {}; use a circle for a full circle",
                fmt_pt(start)
            ));
        }
        if (r - r_end).abs() > ON_CIRCLE_TOL * r {
            return Err(format!(
                "the arc's end {} is at distance {r_end} from the center {} but its start {} is at \
                 distance {r}; both ends must lie on one circle",
                fmt_pt(end),
                fmt_pt(center),
                fmt_pt(start)
            ));
        }
        let theta0 = (start.y - center.y).atan2(start.x - center.x);
        let theta1 = (end.y - center.y).atan2(end.x - center.x);
        let tau = std::f64::consts::TAU;
        let ccw = (theta1 - theta0).rem_euclid(tau);
        let sweep = match dir {
            Direction::Ccw => ccw,
            Direction::Cw => ccw - tau,
        };
        if sweep == 0.0 || sweep.abs() == tau {
            return Err(format!(
                "the arc from {} to {} has no length; use a circle for a full circle",
                fmt_pt(start),
                fmt_pt(end)
            ));
        }
        Ok(ArcPath {
            center,
            radius: r,
            theta0,
            sweep,
            start,
        })
    }

    /// Arc from `start` through `via` to `end`.
    pub fn through(start: Point, via: Point, end: Point) -> Result<Self, String> {
        // Exact predicate: which way the three points turn decides the direction.
        let o = orient(start, via, end);
        if o == 0.0 || start == end {
            return Err(format!(
                "the arc points {}, {}, {} are collinear or coincide; they define no circle",
                fmt_pt(start),
                fmt_pt(via),
                fmt_pt(end)
            ));
        }
        let center = circumcenter(start, via, end);
        if !center.is_finite() {
            return Err(format!(
                "the arc points {}, {}, {} are too nearly collinear to define a circle",
                fmt_pt(start),
                fmt_pt(via),
                fmt_pt(end)
            ));
        }
        let dir = if o > 0.0 {
            Direction::Ccw
        } else {
            Direction::Cw
        };
        ArcPath::from_center(start, end, center, dir)
    }

    /// A full circle starting (and ending) at angle 0.
    pub fn circle(center: Point, radius: f64) -> Self {
        let p = Point::new(center.x + radius, center.y);
        ArcPath {
            center,
            radius,
            theta0: 0.0,
            sweep: std::f64::consts::TAU,
            start: p,
        }
    }

    fn point_at(&self, s: f64) -> Point {
        let t = self.theta0 + self.sweep.signum() * s / self.radius;
        let (sin, cos) = t.sin_cos();
        Point::new(
            self.center.x + self.radius * cos,
            self.center.y + self.radius * sin,
        )
    }
}

fn circumcenter(a: Point, b: Point, c: Point) -> Point {
    // Relative to a, for accuracy far from the origin.
    let (b, c) = (b - a, c - a);
    let d = 2.0 * b.cross(c);
    let (bb, cc) = (b.dot(b), c.dot(c));
    a + Point::new(c.y * bb - b.y * cc, b.x * cc - c.x * bb) * (1.0 / d)
}

pub(crate) fn fmt_pt(p: Point) -> String {
    format!("({}, {})", p.x, p.y)
}

/// A cubic `a + b u + c u² + d u³`, `u ∈ [0, 1]`.
#[derive(Copy, Clone, Debug)]
struct Cubic {
    a: Point,
    b: Point,
    c: Point,
    d: Point,
}

impl Cubic {
    fn eval(&self, u: f64) -> Point {
        self.a + (self.b + (self.c + self.d * u) * u) * u
    }
    fn speed(&self, u: f64) -> f64 {
        // Plain sqrt, not hypot: this is the inner loop of spline placement.
        let v = self.b + (self.c * 2.0 + self.d * (3.0 * u)) * u;
        (v.x * v.x + v.y * v.y).sqrt()
    }
    /// Arclength from `u0` to `u1` (5-point Gauss-Legendre).
    fn length(&self, u0: f64, u1: f64) -> f64 {
        const X: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683_1,
            0.538_469_310_105_683_1,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let (m, h) = (0.5 * (u0 + u1), 0.5 * (u1 - u0));
        h * X
            .iter()
            .zip(W)
            .map(|(x, w)| w * self.speed(m + h * x))
            .sum::<f64>()
    }
}

/// Sub-intervals per spline segment in the arclength table.
const SUB: usize = 64;

/// A centripetal Catmull-Rom spline through its points (no cusps or self-intersections within
/// a segment), open (ends reflected) or periodic.
#[derive(Clone, Debug)]
pub(crate) struct SplinePath {
    segs: Vec<Cubic>,
    /// Cumulative arclength at `u = k / SUB` of each segment, flattened; `SUB * segs + 1` values.
    table: Vec<f64>,
    /// The through-points (segment ends), kept exactly.
    knots: Vec<Point>,
    start: Point,
}

impl SplinePath {
    /// `points` are passed through in order; for `periodic`, the last joins the first smoothly
    /// (a repeated first point at the end is dropped).
    pub fn new(points: &[Point], periodic: bool) -> Result<Self, String> {
        let mut pts = points.to_vec();
        if periodic && pts.len() > 1 && pts.first() == pts.last() {
            pts.pop();
        }
        let need = if periodic { 3 } else { 2 };
        if pts.len() < need {
            return Err(format!(
                "a{} spline needs at least {need} distinct points, got {}",
                if periodic { " periodic" } else { "n open" },
                pts.len()
            ));
        }
        let n = pts.len();
        let nseg = if periodic { n } else { n - 1 };
        for i in 0..nseg {
            let (p, q) = (pts[i], pts[(i + 1) % n]);
            if p == q {
                return Err(format!(
                    "spline points {i} and {} coincide at {}",
                    (i + 1) % n,
                    fmt_pt(p)
                ));
            }
        }
        // Control point k for k = -1 ..= n (reflected phantom ends when open).
        let ctrl = |k: isize| -> Point {
            if periodic {
                pts[k.rem_euclid(n as isize) as usize]
            } else if k < 0 {
                pts[0] * 2.0 - pts[1]
            } else if k as usize >= n {
                pts[n - 1] * 2.0 - pts[n - 2]
            } else {
                pts[k as usize]
            }
        };
        let segs: Vec<Cubic> = (0..nseg as isize)
            .map(|i| catmull_rom(ctrl(i - 1), ctrl(i), ctrl(i + 1), ctrl(i + 2)))
            .collect();
        let mut table = Vec::with_capacity(nseg * SUB + 1);
        let mut acc = 0.0;
        table.push(0.0);
        for seg in &segs {
            for k in 0..SUB {
                acc += seg.length(k as f64 / SUB as f64, (k + 1) as f64 / SUB as f64);
                table.push(acc);
            }
        }
        let mut knots: Vec<Point> = pts.clone();
        if periodic {
            knots.push(pts[0]);
        }
        Ok(SplinePath {
            segs,
            table,
            start: knots[0],
            knots,
        })
    }

    fn length(&self) -> f64 {
        *self.table.last().expect("table is never empty")
    }

    /// Segment index and local parameter of arclength `s`.
    fn locate(&self, s: f64) -> (usize, f64) {
        let last = self.table.len() - 1;
        let i = self.table.partition_point(|&t| t <= s).clamp(1, last) - 1;
        let (seg, k) = (i / SUB, i % SUB);
        let cubic = &self.segs[seg];
        let (mut lo, mut hi) = (k as f64 / SUB as f64, (k + 1) as f64 / SUB as f64);
        let u0 = lo;
        let ds = s - self.table[i];
        let sub_len = self.table[i + 1] - self.table[i];
        if sub_len <= 0.0 {
            return (seg, u0);
        }
        // Newton on the arclength, safeguarded by bisection.
        let mut u = u0 + (hi - lo) * (ds / sub_len).clamp(0.0, 1.0);
        // Converged when the arclength is right to 1e-13 of the sub-interval (far below any
        // spacing that matters; the node is on the curve whatever `u` is).
        let tol = 1e-13 * sub_len;
        for _ in 0..40 {
            let f = cubic.length(u0, u) - ds;
            if f.abs() <= tol {
                break;
            }
            if f > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let d = cubic.speed(u);
            let next = if d > 0.0 { u - f / d } else { f64::NAN };
            u = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= f64::EPSILON * hi {
                break;
            }
        }
        (seg, u)
    }

    fn point_at(&self, s: f64) -> Point {
        let (seg, u) = self.locate(s);
        if u == 0.0 {
            return self.knots[seg];
        }
        self.segs[seg].eval(u)
    }

    /// Evaluate segment `seg` at local parameter `u` (for tests: nodes are such evaluations).
    #[cfg(test)]
    pub fn eval(&self, seg: usize, u: f64) -> Point {
        self.segs[seg].eval(u)
    }

    #[cfg(test)]
    pub fn segment_count(&self) -> usize {
        self.segs.len()
    }

    #[cfg(test)]
    pub fn param_of(&self, s: f64) -> (usize, f64) {
        self.locate(s)
    }
}

/// The centripetal (alpha = 1/2) Catmull-Rom segment from `p1` to `p2` as a cubic in `u`.
fn catmull_rom(p0: Point, p1: Point, p2: Point, p3: Point) -> Cubic {
    let knot = |a: Point, b: Point| a.dist(b).sqrt();
    let (t01, t12, t23) = (knot(p0, p1), knot(p1, p2), knot(p2, p3));
    // Hermite tangents of the Barry-Goldman pyramid, scaled to u ∈ [0, 1].
    let m1 =
        ((p1 - p0) * (1.0 / t01) - (p2 - p0) * (1.0 / (t01 + t12)) + (p2 - p1) * (1.0 / t12)) * t12;
    let m2 =
        ((p2 - p1) * (1.0 / t12) - (p3 - p1) * (1.0 / (t12 + t23)) + (p3 - p2) * (1.0 / t23)) * t12;
    Cubic {
        a: p1,
        b: m1,
        c: p1 * -3.0 + p2 * 3.0 - m1 * 2.0 - m2,
        d: p1 * 2.0 - p2 * 2.0 + m1 + m2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_by_center_and_by_three_points_agree() {
        let c = Point::new(1.0, 2.0);
        let a = ArcPath::from_center(
            Point::new(3.0, 2.0),
            Point::new(1.0, 4.0),
            c,
            Direction::Ccw,
        )
        .unwrap();
        assert!((a.sweep - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let cw = ArcPath::from_center(Point::new(3.0, 2.0), Point::new(1.0, 4.0), c, Direction::Cw)
            .unwrap();
        assert!((cw.sweep + 1.5 * std::f64::consts::PI).abs() < 1e-15);
        let via = Point::new(1.0 + 2f64.sqrt(), 2.0 + 2f64.sqrt());
        let b = ArcPath::through(Point::new(3.0, 2.0), via, Point::new(1.0, 4.0)).unwrap();
        assert!(b.center.dist(c) < 1e-14 && (b.sweep - a.sweep).abs() < 1e-14);
        let p = Path::Arc(a);
        let mid = p.point_at(p.length() / 2.0);
        assert!(mid.dist(via) < 1e-14);
    }

    #[test]
    fn arc_errors() {
        let c = Point::new(0.0, 0.0);
        let e = ArcPath::from_center(
            Point::new(1.0, 0.0),
            Point::new(0.0, 1.1),
            c,
            Direction::Ccw,
        )
        .unwrap_err();
        assert!(e.contains("one circle"), "{e}");
        let e = ArcPath::through(
            Point::new(0.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(2.0, 2.0),
        )
        .unwrap_err();
        assert!(e.contains("collinear"), "{e}");
        let e = ArcPath::from_center(
            Point::new(1.0, 0.0),
            Point::new(1.0, 0.0),
            c,
            Direction::Ccw,
        )
        .unwrap_err();
        assert!(e.contains("circle"), "{e}");
    }

    #[test]
    fn spline_passes_through_its_points_and_arclength_is_consistent() {
        let pts = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(3.0, 1.2),
            Point::new(4.0, 0.0),
        ];
        let sp = SplinePath::new(&pts, false).unwrap();
        for (i, p) in pts.iter().enumerate().take(3) {
            assert_eq!(sp.eval(i, 0.0), *p);
        }
        assert!(sp.eval(2, 1.0).dist(pts[3]) < 1e-14);
        // Arclength against a fine polyline.
        let mut poly = 0.0;
        let mut prev = sp.eval(0, 0.0);
        for seg in 0..sp.segment_count() {
            for k in 1..=20000 {
                let q = sp.eval(seg, k as f64 / 20000.0);
                poly += prev.dist(q);
                prev = q;
            }
        }
        assert!(
            (poly - sp.length()).abs() < 1e-8 * poly,
            "{poly} vs {}",
            sp.length()
        );
        // point_at inverts arclength.
        for k in 1..50 {
            let s = sp.length() * k as f64 / 50.0;
            let (seg, u) = sp.param_of(s);
            let k = ((u * SUB as f64).floor() as usize).min(SUB - 1);
            let along = sp.table[seg * SUB + k] + sp.segs[seg].length(k as f64 / SUB as f64, u);
            assert!((along - s).abs() < 1e-12 * sp.length());
        }
    }

    #[test]
    fn periodic_spline_closes() {
        let pts = [
            Point::new(1.0, 0.0),
            Point::new(0.0, 1.0),
            Point::new(-1.0, 0.0),
            Point::new(0.0, -1.0),
        ];
        let sp = SplinePath::new(&pts, true).unwrap();
        assert_eq!(sp.segment_count(), 4);
        assert_eq!(sp.start, *sp.knots.last().unwrap());
        assert!(sp.eval(3, 1.0).dist(pts[0]) < 1e-15);
        assert!(SplinePath::new(&pts[..2], true).is_err());
        let e = SplinePath::new(&[pts[0], pts[0], pts[1]], false).unwrap_err();
        assert!(e.contains("coincide"), "{e}");
    }
}
