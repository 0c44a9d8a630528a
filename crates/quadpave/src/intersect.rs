//! Step 4: local intersection detection (§3.2.1).
//!
//! The paper localizes the crossing test by walking the pointer chain upstream and then
//! downstream from the current edge; we go further and keep every front edge in a uniform
//! grid, so a test touches only the edges near the new element: O(1) expected per check,
//! never a scan of all fronts. Every decision is made with exact predicates.

use crate::front::{EntryId, Front};
use crate::geom::{orient, segments_intersect, BBox, Point};
use crate::mesh::{Mesh, NodeId};

/// Uniform grid over the domain's bounding box; each cell lists the front edges (by the
/// entry they start at) whose bounding box overlaps it.
#[derive(Clone, Debug)]
pub struct EdgeGrid {
    origin: Point,
    inv_cell: f64,
    nx: u32,
    ny: u32,
    cells: Vec<Vec<EntryId>>,
    /// Visit stamps to report an edge once per query.
    stamp: Vec<u32>,
    epoch: u32,
}

/// Cell range `[x0, x1] × [y0, y1]` an edge was filed under.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct CellRange {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl CellRange {
    /// No cells, the union with which is the other range.
    pub const NONE: CellRange = CellRange {
        x0: u32::MAX,
        y0: u32::MAX,
        x1: 0,
        y1: 0,
    };

    /// The smallest range holding both.
    #[inline]
    pub fn union(self, o: CellRange) -> CellRange {
        CellRange {
            x0: self.x0.min(o.x0),
            y0: self.y0.min(o.y0),
            x1: self.x1.max(o.x1),
            y1: self.y1.max(o.y1),
        }
    }

    /// Whether the two ranges share a cell.
    #[inline]
    pub fn meets(&self, o: &CellRange) -> bool {
        self.x0 <= o.x1 && o.x0 <= self.x1 && self.y0 <= o.y1 && o.y0 <= self.y1
    }
}

impl EdgeGrid {
    /// A grid over `bbox` with cells of about `cell` (capped to a few million cells).
    pub fn new(bbox: BBox, cell: f64, expected_edges: usize) -> Self {
        let w = bbox.width().max(1e-300);
        let h = bbox.height().max(1e-300);
        let max_cells = (expected_edges.max(16) * 4).min(1 << 22) as f64;
        let mut cell = cell.max(1e-300);
        if (w / cell) * (h / cell) > max_cells {
            cell = (w * h / max_cells).sqrt();
        }
        let nx = ((w / cell).ceil() as u32).clamp(1, 1 << 15);
        let ny = ((h / cell).ceil() as u32).clamp(1, 1 << 15);
        let cell = (w / nx as f64).max(h / ny as f64);
        EdgeGrid {
            origin: bbox.min,
            inv_cell: 1.0 / cell,
            nx,
            ny,
            cells: vec![Vec::new(); (nx * ny) as usize],
            stamp: Vec::new(),
            epoch: 0,
        }
    }

    #[inline]
    fn cell_of(&self, p: Point) -> (u32, u32) {
        // floor, clamped to the grid: for g ≥ 0 the cast truncates (= floor) and saturates,
        // below 0 (and for NaN) it is cell 0. (`f64::floor` is a libm call on this target,
        // once 3 % of the paving.)
        let cell = |g: f64, n: u32| if g >= 0.0 { (g as u32).min(n - 1) } else { 0 };
        (
            cell((p.x - self.origin.x) * self.inv_cell, self.nx),
            cell((p.y - self.origin.y) * self.inv_cell, self.ny),
        )
    }

    pub fn range_of(&self, a: Point, b: Point) -> CellRange {
        let (x0, y0) = self.cell_of(Point::new(a.x.min(b.x), a.y.min(b.y)));
        let (x1, y1) = self.cell_of(Point::new(a.x.max(b.x), a.y.max(b.y)));
        CellRange { x0, y0, x1, y1 }
    }

    pub fn insert(&mut self, e: EntryId, r: CellRange) {
        for y in r.y0..=r.y1 {
            for x in r.x0..=r.x1 {
                self.cells[(y * self.nx + x) as usize].push(e);
            }
        }
    }

    pub fn remove(&mut self, e: EntryId, r: CellRange) {
        for y in r.y0..=r.y1 {
            for x in r.x0..=r.x1 {
                let c = &mut self.cells[(y * self.nx + x) as usize];
                if let Some(i) = c.iter().position(|&v| v == e) {
                    c.swap_remove(i);
                }
            }
        }
    }

    /// Call `f` once for every edge filed in a cell overlapping the box `[lo, hi]`, until it
    /// returns `true`; returns whether it did (a query that has its answer stops there).
    pub fn any_in_box(
        &mut self,
        lo: Point,
        hi: Point,
        n_entries: usize,
        mut f: impl FnMut(EntryId) -> bool,
    ) -> bool {
        if self.stamp.len() < n_entries {
            self.stamp.resize(n_entries, 0);
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.epoch = 1;
        }
        let r = self.range_of(lo, hi);
        for y in r.y0..=r.y1 {
            for x in r.x0..=r.x1 {
                for &e in &self.cells[(y * self.nx + x) as usize] {
                    let s = &mut self.stamp[e.idx()];
                    if *s != self.epoch {
                        *s = self.epoch;
                        if f(e) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

/// A new segment `a-b` between mesh nodes `na`, `nb` (`None` for a node not yet created),
/// with its bounding box.
#[derive(Copy, Clone)]
struct Segment {
    a: Point,
    na: Option<NodeId>,
    b: Point,
    nb: Option<NodeId>,
    lo: Point,
    hi: Point,
}

impl Segment {
    fn new((a, na): (Point, Option<NodeId>), (b, nb): (Point, Option<NodeId>)) -> Self {
        Segment {
            a,
            na,
            b,
            nb,
            lo: Point::new(a.x.min(b.x), a.y.min(b.y)),
            hi: Point::new(a.x.max(b.x), a.y.max(b.y)),
        }
    }

    /// Whether the segment touches the front edge `u-v` (at `pu`, `pv`), other than an
    /// edge that merely shares an end node with it.
    #[inline]
    fn touches(&self, u: NodeId, v: NodeId, pu: Point, pv: Point) -> bool {
        let (lo, hi) = (self.lo, self.hi);
        let at_a = |x: NodeId| Some(x) == self.na;
        let at_b = |x: NodeId| Some(x) == self.nb;
        let shared_a = at_a(u) || at_a(v);
        let shared_b = at_b(u) || at_b(v);
        if shared_a && shared_b {
            return false; // the same edge (or its twin)
        }
        if shared_a || shared_b {
            // Two segments from one common end meet elsewhere only if they overlap.
            let (s, far) = if shared_a {
                (self.a, self.b)
            } else {
                (self.b, self.a)
            };
            let other = if (shared_a && at_a(u)) || (shared_b && at_b(u)) {
                pv
            } else {
                pu
            };
            orient(s, far, other) == 0.0 && (other - s).dot(far - s) > 0.0
        } else if pu.x.max(pv.x) < lo.x
            || pu.x.min(pv.x) > hi.x
            || pu.y.max(pv.y) < lo.y
            || pu.y.min(pv.y) > hi.y
        {
            // Disjoint bounding boxes (exact comparisons): closed segments cannot meet.
            false
        } else {
            segments_intersect(self.a, self.b, pu, pv)
        }
    }
}

/// Whether the new segment `a-b` (between mesh nodes `na`, `nb`; `None` for a node not yet
/// created) touches any front edge, other than edges that merely share an end node with it.
pub fn segment_hits_front(
    front: &mut Front,
    mesh: &Mesh,
    a: (Point, Option<NodeId>),
    b: (Point, Option<NodeId>),
) -> bool {
    let seg = Segment::new(a, b);
    let n = front.entry_slots();
    let (grid, entries) = front.grid_and_view();
    grid.any_in_box(seg.lo, seg.hi, n, |e| {
        let (u, v) = entries.edge_nodes(e);
        seg.touches(u, v, mesh.pos(u), mesh.pos(v))
    })
}

/// Whether the front node `x` at `p` lies strictly inside, or on the boundary of, the convex
/// CCW polygon `poly` without being one of its `corners`.
#[inline]
fn node_inside(x: NodeId, p: Point, poly: &[Point], corners: &[Option<NodeId>]) -> bool {
    !corners.contains(&Some(x))
        && (0..poly.len()).all(|i| orient(poly[i], poly[(i + 1) % poly.len()], p) >= 0.0)
}

/// Whether any front node lies strictly inside, or on the boundary of, the convex CCW
/// polygon `poly` without being one of its `corners`.
pub fn front_node_inside(
    front: &mut Front,
    mesh: &Mesh,
    poly: &[Point],
    corners: &[Option<NodeId>],
) -> bool {
    let bb = BBox::of(poly.iter().copied());
    // A strictly convex counter-clockwise polygon lies in its bounding box, so a node outside
    // the box (exact comparisons) is not inside; other polygons get the full test.
    let m = poly.len();
    let convex =
        m >= 3 && (0..m).all(|i| orient(poly[(i + m - 1) % m], poly[i], poly[(i + 1) % m]) > 0.0);
    let n = front.entry_slots();
    let (grid, entries) = front.grid_and_view();
    grid.any_in_box(bb.min, bb.max, n, |e| {
        let (u, v) = entries.edge_nodes(e);
        // A convex polygon's candidates lie in the box, so each is found as the first node
        // of its own entry (filed in the cell it lies in); others need both ends.
        let ends = if convex { &[u][..] } else { &[u, v][..] };
        ends.iter().any(|&x| {
            let p = mesh.pos(x);
            if convex && !bb.contains(p) {
                return false;
            }
            node_inside(x, p, poly, corners)
        })
    })
}

/// Whether a new element touches the front: one of the edges `k → k + 1` of the strictly
/// convex CCW `quad` (corner nodes `corners`) for which `new[k]` holds touches a front edge
/// as in [`segment_hits_front`], or a front node lies in it as in [`front_node_inside`]. The
/// answer is theirs, from one grid query over the quad's box instead of one per test: each
/// of their query boxes lies in it, and each test is exact wherever the edge lies. A corner
/// given as a node lies at that node.
pub fn quad_hits_front(
    front: &mut Front,
    mesh: &Mesh,
    quad: &[Point; 4],
    corners: &[Option<NodeId>; 4],
    new: [bool; 4],
) -> bool {
    debug_assert!(crate::geom::is_strictly_convex(quad));
    debug_assert!((0..4).all(|k| corners[k].is_none_or(|n| mesh.pos(n) == quad[k])));
    let segs = [0, 1, 2, 3].map(|k| {
        let k1 = (k + 1) % 4;
        new[k].then(|| Segment::new((quad[k], corners[k]), (quad[k1], corners[k1])))
    });
    let bb = BBox::of(quad.iter().copied());
    let n = front.entry_slots();
    let (grid, entries) = front.grid_and_view();
    grid.any_in_box(bb.min, bb.max, n, |e| {
        let (u, v) = entries.edge_nodes(e);
        let (pu, pv) = (mesh.pos(u), mesh.pos(v));
        // An edge whose box misses the quad's (exact comparisons) has no end at a corner,
        // meets no side and has no node in the quad: most edges in the cells.
        if pu.x.max(pv.x) < bb.min.x
            || pu.x.min(pv.x) > bb.max.x
            || pu.y.max(pv.y) < bb.min.y
            || pu.y.min(pv.y) > bb.max.y
        {
            return false;
        }
        segs.iter().flatten().any(|s| s.touches(u, v, pu, pv))
            // As in `front_node_inside` for a convex polygon: the first node, in the box.
            || (bb.contains(pu) && node_inside(u, pu, quad, corners))
    })
}

/// Whether `f` holds for a front entry whose node lies within `r` of `p` (stops at the first
/// one; `f` gets the entry, its node and the node's position).
fn any_entry_within(
    front: &mut Front,
    mesh: &Mesh,
    p: Point,
    r: f64,
    mut f: impl FnMut(EntryId, NodeId, Point) -> bool,
) -> bool {
    let lo = Point::new(p.x - r, p.y - r);
    let hi = Point::new(p.x + r, p.y + r);
    let n = front.entry_slots();
    let r2 = r * r;
    let (grid, entries) = front.grid_and_view();
    grid.any_in_box(lo, hi, n, |e| {
        let (u, _) = entries.edge_nodes(e);
        let q = mesh.pos(u);
        let d = q - p;
        d.dot(d) <= r2 && f(e, u, q)
    })
}

/// Front entries whose node lies within `r` of `p` (unordered).
pub fn entries_near(front: &mut Front, mesh: &Mesh, p: Point, r: f64, out: &mut Vec<EntryId>) {
    out.clear();
    any_entry_within(front, mesh, p, r, |e, _, _| {
        out.push(e);
        false
    });
}

/// Distance from `p` to the segment `a-b`.
#[inline]
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let d = b - a;
    let len2 = d.dot(d);
    if len2 == 0.0 {
        return p.dist(a);
    }
    let t = ((p - a).dot(d) / len2).clamp(0.0, 1.0);
    p.dist(a + d * t)
}

/// Whether a front node other than `exclude` lies closer than `tol` to the segment `a`–`b`
/// (a new edge or chord grazing it would cut off a sliver no element can fill).
pub fn front_node_near_segment(
    front: &mut Front,
    mesh: &Mesh,
    a: Point,
    b: Point,
    exclude: &[Option<NodeId>],
    tol: f64,
) -> bool {
    // The entries around the segment's middle, without collecting them.
    let (p, r) = (a.lerp(b, 0.5), 0.5 * a.dist(b) + tol);
    any_entry_within(front, mesh, p, r, |_, u, q| {
        !exclude.contains(&Some(u)) && point_segment_distance(q, a, b) < tol
    })
}

/// Whether `f` holds for a front edge passing within `r` of `p` (stops at the first one; `f`
/// gets the edge's entry, its distance from `p` and its end nodes).
fn any_edge_within(
    front: &mut Front,
    mesh: &Mesh,
    p: Point,
    r: f64,
    mut f: impl FnMut(EntryId, f64, NodeId, NodeId) -> bool,
) -> bool {
    let lo = Point::new(p.x - r, p.y - r);
    let hi = Point::new(p.x + r, p.y + r);
    let n = front.entry_slots();
    let (grid, entries) = front.grid_and_view();
    grid.any_in_box(lo, hi, n, |e| {
        let (u, v) = entries.edge_nodes(e);
        let d = point_segment_distance(p, mesh.pos(u), mesh.pos(v));
        d <= r && f(e, d, u, v)
    })
}

/// Front edges passing within `r` of `p`, as `(entry, distance)` (unordered).
pub fn edges_near(front: &mut Front, mesh: &Mesh, p: Point, r: f64, out: &mut Vec<(EntryId, f64)>) {
    out.clear();
    any_edge_within(front, mesh, p, r, |e, d, _, _| {
        out.push((e, d));
        false
    });
}

/// Whether some front edge passing within `r` of `p` (as [`edges_near`] finds them) has end
/// nodes `(u, v)` for which `pred` holds; stops at the first.
pub fn any_edge_near(
    front: &mut Front,
    mesh: &Mesh,
    p: Point,
    r: f64,
    mut pred: impl FnMut(NodeId, NodeId) -> bool,
) -> bool {
    any_edge_within(front, mesh, p, r, |_, _, u, v| pred(u, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A front of two loops (a wavy outer boundary and a square hole) on its mesh.
    fn setup() -> (Mesh, Front, usize) {
        let m = 48;
        let outer: Vec<Point> = (0..m)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / m as f64;
                let r = 1.0 + 0.25 * (5.0 * t).sin();
                Point::new(r * t.cos(), r * t.sin())
            })
            .collect();
        let hole = vec![
            Point::new(-0.2, -0.2),
            Point::new(-0.2, 0.2),
            Point::new(0.2, 0.2),
            Point::new(0.2, -0.2),
        ];
        let d = crate::Domain::from_loops("wavy", vec![outer, hole]);
        let mesh = Mesh::from_domain(&d);
        let front = Front::from_boundary(&mesh, &[m, 4]);
        (mesh, front, m + 4)
    }

    /// Every front edge, by a plain scan (no grid, no box filter).
    fn all_edges(front: &Front, n: usize) -> Vec<(NodeId, NodeId)> {
        (0..n as u32)
            .map(|i| (front.node(EntryId(i)), front.node(front.next(EntryId(i)))))
            .collect()
    }

    fn reference_hits(
        front: &Front,
        mesh: &Mesh,
        n: usize,
        (pa, na): (Point, Option<NodeId>),
        (pb, nb): (Point, Option<NodeId>),
    ) -> bool {
        all_edges(front, n).into_iter().any(|(u, v)| {
            let (pu, pv) = (mesh.pos(u), mesh.pos(v));
            let shared_a = Some(u) == na || Some(v) == na;
            let shared_b = Some(u) == nb || Some(v) == nb;
            if shared_a && shared_b {
                return false;
            }
            if shared_a || shared_b {
                let (s, far) = if shared_a { (pa, pb) } else { (pb, pa) };
                let other = if (shared_a && Some(u) == na) || (shared_b && Some(u) == nb) {
                    pv
                } else {
                    pu
                };
                return orient(s, far, other) == 0.0 && (other - s).dot(far - s) > 0.0;
            }
            segments_intersect(pa, pb, pu, pv)
        })
    }

    fn reference_inside(
        front: &Front,
        mesh: &Mesh,
        n: usize,
        poly: &[Point],
        corners: &[Option<NodeId>],
    ) -> bool {
        all_edges(front, n).into_iter().any(|(u, v)| {
            [u, v].into_iter().any(|x| {
                !corners.contains(&Some(x))
                    && (0..poly.len())
                        .all(|i| orient(poly[i], poly[(i + 1) % poly.len()], mesh.pos(x)) >= 0.0)
            })
        })
    }

    #[test]
    fn grid_queries_agree_with_a_plain_scan() {
        let (mesh, mut front, n) = setup();
        let mut rng = crate::testing::Rng::new(0x5851_f42d_4c95_7f2d);
        let mut rnd = || rng.f64();
        let mut counts = [0usize; 6];
        for k in 0..3000 {
            // Endpoints: a front node or a random point; lengths from tiny to across.
            let node = NodeId((rnd() * n as f64) as u32 % n as u32);
            let a = if k % 2 == 0 {
                (mesh.pos(node), Some(node))
            } else {
                (Point::new(2.6 * rnd() - 1.3, 2.6 * rnd() - 1.3), None)
            };
            let s = [0.02, 0.2, 1.5][k % 3];
            let b = if k % 7 == 0 {
                let o = front.node(front.next(EntryId(node.0)));
                (mesh.pos(o), Some(o))
            } else {
                (a.0 + Point::new(s * (rnd() - 0.5), s * (rnd() - 0.5)), None)
            };
            let got = segment_hits_front(&mut front, &mesh, a, b);
            assert_eq!(got, reference_hits(&front, &mesh, n, a, b), "segment {k}");
            counts[usize::from(got)] += 1;
            // A quad: convex (a rotated square) or, now and then, a clockwise or bent one.
            let c = Point::new(2.4 * rnd() - 1.2, 2.4 * rnd() - 1.2);
            let (r, t) = (s * rnd() + 0.01, rnd() * 6.3);
            let mut quad: Vec<Point> = (0..4)
                .map(|i| {
                    let u = t + i as f64 * std::f64::consts::FRAC_PI_2;
                    c + Point::new(r * u.cos(), r * u.sin())
                })
                .collect();
            if k % 5 == 0 {
                quad.reverse();
            } else if k % 5 == 1 {
                quad[2] = c;
            } else if k % 11 == 2 {
                // Collapsed onto a segment through a front node.
                let p = mesh.pos(node);
                quad = vec![p, p + Point::new(0.1, 0.0), p + Point::new(0.2, 0.0), p];
            }
            let corners = [Some(node), None, None, None];
            let got = front_node_inside(&mut front, &mesh, &quad, &corners);
            let want = reference_inside(&front, &mesh, n, &quad, &corners);
            if k % 5 >= 2 && k % 11 == 2 {
                // Degenerate: the grid only looks near the polygon's box, the plain scan
                // also finds collinear nodes far away; what the grid finds is real.
                assert!(!got || want, "quad {k}");
            } else {
                assert_eq!(got, want, "quad {k}");
            }
            counts[2 + usize::from(got)] += 1;
            if let Ok(quad) = <[Point; 4]>::try_from(&quad[..]) {
                // The one query of a new element answers as its separate tests do; its first
                // corner is the front node, as in an element (the quad moved there).
                let shift = mesh.pos(node) - quad[0];
                let mut quad = quad.map(|p| p + shift);
                quad[0] = mesh.pos(node);
                if crate::geom::is_strictly_convex(&quad) {
                    let new = [k % 2 == 0, k % 3 != 0, true, k % 4 < 2];
                    let corners = [Some(node), None, None, None];
                    let separate = (0..4).any(|i| {
                        let j = (i + 1) % 4;
                        new[i]
                            && segment_hits_front(
                                &mut front,
                                &mesh,
                                (quad[i], corners[i]),
                                (quad[j], corners[j]),
                            )
                    }) || front_node_inside(&mut front, &mesh, &quad, &corners);
                    let got = quad_hits_front(&mut front, &mesh, &quad, &corners, new);
                    assert_eq!(got, separate, "element {k}");
                    counts[4 + usize::from(got)] += 1;
                }
            }
        }
        assert!(counts.iter().all(|&c| c > 100), "{counts:?}");
    }
}
