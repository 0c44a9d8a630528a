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
    pub fn signed_area(&self) -> f64 {
        signed_area(&self.points)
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
