//! Points, exact orientation predicates and segment tests.
//!
//! Every sidedness and crossing *decision* in quadpave goes through [`orient`] (exact,
//! `robust` crate); plain floating point is used only for measurements (lengths, angles).

use std::ops::{Add, Mul, Sub};

/// A point (or vector) in the plane.
#[derive(Copy, Clone, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
}

impl Point {
    #[inline]
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }
    #[inline]
    pub fn dot(self, o: Point) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z-component of the cross product (self × o).
    #[inline]
    pub fn cross(self, o: Point) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// Euclidean length. A plain square root (libm's `hypot` cost 9 % of paving); `hypot`
    /// only where the squares would overflow or underflow.
    #[inline]
    pub fn norm(self) -> f64 {
        let s = self.x * self.x + self.y * self.y;
        // `is_finite() && >= MIN_POSITIVE` as one range (NaN fails both comparisons): two
        // comparisons instead of four instructions and two branches, on every length.
        if (f64::MIN_POSITIVE..f64::INFINITY).contains(&s) {
            s.sqrt()
        } else {
            self.x.hypot(self.y)
        }
    }
    #[inline]
    pub fn dist(self, o: Point) -> f64 {
        (self - o).norm()
    }
    #[inline]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
    /// Counter-clockwise perpendicular.
    #[inline]
    pub fn perp(self) -> Point {
        Point::new(-self.y, self.x)
    }
    /// Turned counter-clockwise by the angle whose sine and cosine are given.
    #[inline]
    pub fn rotated(self, (sin, cos): (f64, f64)) -> Point {
        Point::new(self.x * cos - self.y * sin, self.x * sin + self.y * cos)
    }
    #[inline]
    pub fn lerp(self, o: Point, t: f64) -> Point {
        self + (o - self) * t
    }
    /// Unit vector (or zero for the zero vector).
    #[inline]
    pub fn normalized(self) -> Point {
        let n = self.norm();
        if n > 0.0 {
            self * (1.0 / n)
        } else {
            self
        }
    }
}

impl Add for Point {
    type Output = Point;
    #[inline]
    fn add(self, o: Point) -> Point {
        Point::new(self.x + o.x, self.y + o.y)
    }
}
impl Sub for Point {
    type Output = Point;
    #[inline]
    fn sub(self, o: Point) -> Point {
        Point::new(self.x - o.x, self.y - o.y)
    }
}
impl Mul<f64> for Point {
    type Output = Point;
    #[inline]
    fn mul(self, s: f64) -> Point {
        Point::new(self.x * s, self.y * s)
    }
}

impl From<[f64; 2]> for Point {
    fn from(a: [f64; 2]) -> Self {
        Point::new(a[0], a[1])
    }
}
impl From<Point> for [f64; 2] {
    fn from(p: Point) -> Self {
        [p.x, p.y]
    }
}

/// Exact orientation of `c` relative to the directed line `a → b`:
/// positive if `c` is to the left (counter-clockwise), negative if to the right, zero if collinear.
#[inline]
pub fn orient(a: Point, b: Point, c: Point) -> f64 {
    robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    )
}

/// Sign of [`orient`] as -1, 0, 1.
#[inline]
pub fn orient_sign(a: Point, b: Point, c: Point) -> i8 {
    let o = orient(a, b, c);
    if o > 0.0 {
        1
    } else if o < 0.0 {
        -1
    } else {
        0
    }
}

/// Whether the closed segments `a-b` and `c-d` share any point (exact).
pub fn segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool {
    let o1 = orient_sign(a, b, c);
    let o2 = orient_sign(a, b, d);
    let o3 = orient_sign(c, d, a);
    let o4 = orient_sign(c, d, b);
    if o1 != o2
        && o3 != o4
        && o1 * o2 <= 0
        && o3 * o4 <= 0
        && (o1 != 0 || o2 != 0 || o3 != 0 || o4 != 0)
    {
        return true;
    }
    if o1 == 0 && o2 == 0 {
        // Collinear: overlap of the projections.
        return on_segment_collinear(a, b, c)
            || on_segment_collinear(a, b, d)
            || on_segment_collinear(c, d, a)
            || on_segment_collinear(c, d, b);
    }
    (o1 == 0 && on_segment_collinear(a, b, c))
        || (o2 == 0 && on_segment_collinear(a, b, d))
        || (o3 == 0 && on_segment_collinear(c, d, a))
        || (o4 == 0 && on_segment_collinear(c, d, b))
}

/// Whether the open segments `a-b` and `c-d` cross properly (interiors meet in one point,
/// no endpoint on the other segment).
pub fn segments_cross_properly(a: Point, b: Point, c: Point, d: Point) -> bool {
    let o1 = orient_sign(a, b, c);
    let o2 = orient_sign(a, b, d);
    let o3 = orient_sign(c, d, a);
    let o4 = orient_sign(c, d, b);
    o1 * o2 < 0 && o3 * o4 < 0
}

/// For `p` known to be collinear with `a-b`: whether it lies on the closed segment.
#[inline]
fn on_segment_collinear(a: Point, b: Point, p: Point) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Intersection point of the lines through `a-b` and `c-d` (for reporting; not for decisions).
pub fn line_intersection(a: Point, b: Point, c: Point, d: Point) -> Option<Point> {
    let r = b - a;
    let s = d - c;
    let den = r.cross(s);
    if den == 0.0 {
        return None;
    }
    let t = (c - a).cross(s) / den;
    Some(a + r * t)
}

/// Signed area of a closed polygon (positive when counter-clockwise).
pub fn signed_area(pts: &[Point]) -> f64 {
    let n = pts.len();
    let mut s = 0.0;
    for i in 0..n {
        let p = pts[i];
        let q = pts[(i + 1) % n];
        s += p.cross(q);
    }
    0.5 * s
}

/// Largest corner (degrees) the mesher leaves at a boundary node by its own choice: boundary
/// nodes never move, so a flatter corner there (a node on a straight part of the boundary
/// held by a single quad) could never be improved.
pub const MAX_BOUNDARY_CORNER_DEG: f64 = 165.0;

/// Whether the corner at `b` of the region on the left of `a → b → c` is flatter than
/// [`MAX_BOUNDARY_CORNER_DEG`] (or reflex).
#[inline]
pub fn too_flat_for_boundary(a: Point, b: Point, c: Point) -> bool {
    interior_angle(a, b, c).to_degrees() > MAX_BOUNDARY_CORNER_DEG
}

/// Interior angle at `b` of the polyline `a → b → c` for a region on the left of the
/// polyline, in radians in `(0, 2π)`. 180° means straight.
#[inline]
pub fn interior_angle(a: Point, b: Point, c: Point) -> f64 {
    let u = a - b;
    let v = c - b;
    // Angle measured counter-clockwise from (c - b) to (a - b).
    let ang = v.cross(u).atan2(v.dot(u));
    if ang <= 0.0 {
        ang + std::f64::consts::TAU
    } else {
        ang
    }
}

/// Whether the quad `p` (counter-clockwise) turns left at every corner, decided exactly:
/// the validity test of every element quadpave makes.
#[inline]
pub fn is_strictly_convex(p: &[Point; 4]) -> bool {
    (0..4).all(|k| orient(p[(k + 3) % 4], p[k], p[(k + 1) % 4]) > 0.0)
}

/// Whether `p` is inside the closed polygon `poly` (crossing rule, exact sidedness; a point
/// on the boundary may go either way).
pub fn point_in_polygon(p: Point, poly: &[Point]) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        inside ^= ray_crosses(p, poly[i], poly[(i + 1) % n]);
    }
    inside
}

/// Whether the edge `a → b` crosses the ray from `p` to the right (the crossing rule of
/// [`point_in_polygon`]; symmetric in `a` and `b`).
#[inline]
pub fn ray_crosses(p: Point, a: Point, b: Point) -> bool {
    // Edge straddles the horizontal through p: is p left of it (going upward)?
    (a.y > p.y) != (b.y > p.y) && {
        let o = orient(a, b, p);
        (b.y > a.y && o > 0.0) || (b.y < a.y && o < 0.0)
    }
}

/// Axis-aligned bounding box.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct BBox {
    pub min: Point,
    pub max: Point,
}

impl BBox {
    pub fn empty() -> Self {
        BBox {
            min: Point::new(f64::INFINITY, f64::INFINITY),
            max: Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        }
    }
    pub fn of(pts: impl IntoIterator<Item = Point>) -> Self {
        let mut b = BBox::empty();
        for p in pts {
            b.add(p);
        }
        b
    }
    pub fn add(&mut self, p: Point) {
        self.min.x = self.min.x.min(p.x);
        self.min.y = self.min.y.min(p.y);
        self.max.x = self.max.x.max(p.x);
        self.max.y = self.max.y.max(p.y);
    }
    /// Whether `p` lies in the box, its boundary included (exact comparisons).
    #[inline]
    pub fn contains(&self, p: Point) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
    pub fn width(&self) -> f64 {
        self.max.x - self.min.x
    }
    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_and_crossings() {
        let a = Point::new(0.0, 0.0);
        let b = Point::new(1.0, 0.0);
        assert!(orient(a, b, Point::new(0.5, 1.0)) > 0.0);
        assert!(orient(a, b, Point::new(0.5, -1.0)) < 0.0);
        assert_eq!(orient(a, b, Point::new(2.0, 0.0)), 0.0);
        let c = Point::new(0.5, -1.0);
        let d = Point::new(0.5, 1.0);
        assert!(segments_intersect(a, b, c, d));
        assert!(segments_cross_properly(a, b, c, d));
        // Touching at an endpoint: intersect, but not properly.
        assert!(segments_intersect(a, b, b, Point::new(2.0, 1.0)));
        assert!(!segments_cross_properly(a, b, b, Point::new(2.0, 1.0)));
        // Collinear overlap.
        assert!(segments_intersect(
            a,
            b,
            Point::new(0.5, 0.0),
            Point::new(3.0, 0.0)
        ));
        assert!(!segments_intersect(
            a,
            b,
            Point::new(1.5, 0.0),
            Point::new(3.0, 0.0)
        ));
    }

    #[test]
    fn point_in_polygon_crossing_rule() {
        let sq = [
            Point::new(0.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(2.0, 2.0),
            Point::new(0.0, 2.0),
        ];
        assert!(point_in_polygon(Point::new(1.0, 1.0), &sq));
        assert!(!point_in_polygon(Point::new(3.0, 1.0), &sq));
        assert!(!point_in_polygon(Point::new(-1.0, 1.0), &sq));
        let mut cw = sq;
        cw.reverse();
        assert!(point_in_polygon(Point::new(1.5, 0.5), &cw));
    }

    #[test]
    fn angles_and_area() {
        let sq = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(0.0, 1.0),
        ];
        assert!((signed_area(&sq) - 1.0).abs() < 1e-15);
        // CCW square: interior angle 90° at each corner.
        let ang = interior_angle(sq[3], sq[0], sq[1]);
        assert!((ang.to_degrees() - 90.0).abs() < 1e-12);
        // Reflex: 270°.
        let ang = interior_angle(sq[1], sq[0], sq[3]);
        assert!((ang.to_degrees() - 270.0).abs() < 1e-12);
    }
}
