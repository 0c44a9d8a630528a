//! The meshing domain: closed boundary loops of fixed nodes with a tag on every edge.
//!
//! Whatever the input kind (geometry file, pre-discretized nodes, `.poly`, Gmsh 1D mesh), it
//! ends up as one [`Domain`]. Its nodes are kept exactly by the mesher.

use crate::geom::{signed_area, Point};

/// Index into [`Domain::tags`].
pub type TagId = u32;

/// One closed boundary loop. Edge `i` joins `points[i]` to `points[(i + 1) % n]` and carries
/// `edge_tags[i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryLoop {
    pub points: Vec<Point>,
    pub edge_tags: Vec<TagId>,
}

impl BoundaryLoop {
    pub fn new(points: Vec<Point>, tag: TagId) -> Self {
        let n = points.len();
        BoundaryLoop {
            points,
            edge_tags: vec![tag; n],
        }
    }
    pub fn len(&self) -> usize {
        self.points.len()
    }
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
    /// Signed area (positive counter-clockwise), summed from the first point: far from the
    /// origin the products of raw coordinates (1e20 at 1e10) keep no digit of a small
    /// loop's area, and [`Domain::orient`] would turn loops by rounding noise.
    pub fn signed_area(&self) -> f64 {
        let Some(&o) = self.points.first() else {
            return 0.0;
        };
        let local: Vec<Point> = self.points.iter().map(|&p| p - o).collect();
        signed_area(&local)
    }
    /// Reverse the direction, keeping each edge's tag on the same geometric edge.
    pub fn reverse(&mut self) {
        // Edge i (p_i -> p_{i+1}) becomes edge n-2-i of the reversed loop (p_{i+1} -> p_i).
        self.points.reverse();
        let n = self.edge_tags.len();
        if n > 1 {
            self.edge_tags[..n - 1].reverse();
        }
    }
}

/// A meshing domain. Loop 0 is the outer boundary (counter-clockwise), the others are holes
/// (clockwise): the domain is always on the left of every boundary edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    pub name: String,
    /// Name of the meshed region (a physical surface group in Gmsh output).
    pub region: String,
    pub loops: Vec<BoundaryLoop>,
    /// Tag names; `TagId` indexes this.
    pub tags: Vec<String>,
}

/// How many times its own size a domain must lie from the origin to be meshed moved near it
/// ([`Domain::origin_shift`]).
pub const FAR_FROM_ORIGIN: f64 = 1024.0;

impl Domain {
    /// A domain from bare loops (outer first), tagged `outer`, `hole1`, `hole2`, ... and
    /// oriented; not yet validated (see [`crate::validate::validate`]).
    pub fn from_loops(name: impl Into<String>, loops: Vec<Vec<Point>>) -> Self {
        let mut tags = Vec::with_capacity(loops.len());
        let loops = loops
            .into_iter()
            .enumerate()
            .map(|(i, pts)| {
                tags.push(if i == 0 {
                    "outer".to_string()
                } else {
                    format!("hole{i}")
                });
                BoundaryLoop::new(pts, i as TagId)
            })
            .collect();
        let mut d = Domain {
            name: name.into(),
            region: "domain".to_string(),
            loops,
            tags,
        };
        d.orient();
        d
    }

    /// Make loop 0 counter-clockwise and every hole clockwise.
    pub fn orient(&mut self) {
        for (i, l) in self.loops.iter_mut().enumerate() {
            let a = l.signed_area();
            if (i == 0 && a < 0.0) || (i > 0 && a > 0.0) {
                l.reverse();
            }
        }
    }

    /// Total number of boundary nodes (= boundary edges).
    pub fn node_count(&self) -> usize {
        self.loops.iter().map(|l| l.len()).sum()
    }

    /// Area enclosed: outer minus holes.
    pub fn area(&self) -> f64 {
        self.loops.iter().map(|l| l.signed_area()).sum()
    }

    /// Id of the tag with this name, added if new.
    pub fn tag_id(&mut self, name: &str) -> TagId {
        if let Some(i) = self.tags.iter().position(|t| t == name) {
            return i as TagId;
        }
        self.tags.push(name.to_string());
        (self.tags.len() - 1) as TagId
    }

    /// All boundary nodes in loop order (the order the mesh's first nodes keep).
    pub fn boundary_points(&self) -> impl Iterator<Item = Point> + '_ {
        self.loops.iter().flat_map(|l| l.points.iter().copied())
    }

    /// The translation that brings the domain near the origin, where the mesher's
    /// products of coordinates keep their precision (areas and angles from coordinates
    /// of 1e8 lose the digits that decide them). It is the centre of the boundary's box
    /// rounded to a multiple of a power of two `s` no smaller than the box, so that
    /// subtracting it from every coordinate is exact (the difference is a multiple of the
    /// coordinate's ulp, or of `s`, of magnitude at most `s`) and adding it back gives
    /// each boundary node bit for bit. Zero unless the domain lies over [`FAR_FROM_ORIGIN`]
    /// times its size from the origin (10 bits of the coordinates lost to the offset), so
    /// that every other domain is meshed exactly as given: moving back rounds the interior
    /// nodes, which can tip an element with a corner within rounding of 180°.
    pub fn origin_shift(&self) -> Point {
        let b = crate::geom::BBox::of(self.boundary_points());
        let size = b.width().max(b.height());
        if !(size > 0.0 && size.is_finite()) {
            return Point::new(0.0, 0.0);
        }
        let s = 2f64.powi(size.log2().ceil() as i32);
        let centre = b.min.lerp(b.max, 0.5);
        if centre.x.abs().max(centre.y.abs()) < FAR_FROM_ORIGIN * s {
            return Point::new(0.0, 0.0);
        }
        Point::new((centre.x / s).round() * s, (centre.y / s).round() * s)
    }

    /// This domain moved by `-by` (see [`Domain::origin_shift`]).
    pub fn translated(&self, by: Point) -> Domain {
        let mut d = self.clone();
        for p in d.loops.iter_mut().flat_map(|l| l.points.iter_mut()) {
            *p = *p - by;
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_origin_shift_is_exact_and_zero_near_the_origin() {
        let ring = |c: Point, r: f64, m: usize| -> Vec<Point> {
            (0..m)
                .map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / m as f64 + 0.1;
                    Point::new(c.x + r * t.cos(), c.y + r * t.sin())
                })
                .collect()
        };
        for (c, r) in [
            (Point::new(3.0, -2.0), 5.0),
            (Point::new(-100.0, 7.0), 40.0),
        ] {
            let near = Domain::from_loops("near", vec![ring(c, r, 40)]);
            assert_eq!(near.origin_shift(), Point::new(0.0, 0.0), "{c:?}");
        }
        for (c, r) in [
            (Point::new(1e8 + 0.3, -1e8), 7.0),
            (Point::new(-3.7e11, 1e9), 0.01),
            (Point::new(123456.789, 9.87e15), 3e3),
            (Point::new(-0.5, 2.5e-7), 1e-9),
        ] {
            let d = Domain::from_loops("far", vec![ring(c, r, 64)]);
            let s = d.origin_shift();
            assert_ne!(s, Point::new(0.0, 0.0), "{c:?} is far");
            let moved = d.translated(s);
            let b = crate::geom::BBox::of(moved.boundary_points());
            let size = b.width().max(b.height());
            for (p, q) in moved.boundary_points().zip(d.boundary_points()) {
                assert_eq!(p + s, q, "moved back bit for bit ({c:?}, {r})");
                assert_eq!(p, q - s, "the move is exact ({c:?}, {r})");
                assert!(
                    p.x.abs().max(p.y.abs()) <= 2.0 * size,
                    "{p:?} near the origin"
                );
            }
        }
    }

    #[test]
    fn orientation_is_fixed_and_tags_follow_edges() {
        let sq = |s: f64, o: f64| {
            vec![
                Point::new(o, o),
                Point::new(o + s, o),
                Point::new(o + s, o + s),
                Point::new(o, o + s),
            ]
        };
        let mut outer = sq(10.0, 0.0);
        outer.reverse(); // clockwise on purpose
        let d = Domain::from_loops("t", vec![outer, sq(2.0, 4.0)]);
        assert!(d.loops[0].signed_area() > 0.0);
        assert!(d.loops[1].signed_area() < 0.0);
        assert!((d.area() - 96.0).abs() < 1e-12);

        let mut l = BoundaryLoop {
            points: vec![
                Point::new(0.0, 0.0),
                Point::new(1.0, 0.0),
                Point::new(0.0, 1.0),
            ],
            edge_tags: vec![0, 1, 2],
        };
        // edge (0,0)-(1,0) has tag 0; after reversing it must still.
        l.reverse();
        let n = l.len();
        let i = (0..n)
            .find(|&i| {
                let (a, b) = (l.points[i], l.points[(i + 1) % n]);
                (a == Point::new(1.0, 0.0)) && (b == Point::new(0.0, 0.0))
            })
            .unwrap();
        assert_eq!(l.edge_tags[i], 0);
    }
}
