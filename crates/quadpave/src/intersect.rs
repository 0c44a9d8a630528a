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
        let fx = ((p.x - self.origin.x) * self.inv_cell).floor();
        let fy = ((p.y - self.origin.y) * self.inv_cell).floor();
        let cx = fx.clamp(0.0, (self.nx - 1) as f64) as u32;
        let cy = fy.clamp(0.0, (self.ny - 1) as f64) as u32;
        (cx, cy)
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

    /// Call `f` once for every edge filed in a cell overlapping the box `[lo, hi]`.
    pub fn for_each_in_box(
        &mut self,
        lo: Point,
        hi: Point,
        n_entries: usize,
        mut f: impl FnMut(EntryId),
    ) {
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
                        f(e);
                    }
                }
            }
        }
    }
}

/// Whether the new segment `a-b` (between mesh nodes `na`, `nb`; `None` for a node not yet
/// created) touches any front edge, other than edges that merely share an end node with it.
pub fn segment_hits_front(
    front: &mut Front,
    mesh: &Mesh,
    (pa, na): (Point, Option<NodeId>),
    (pb, nb): (Point, Option<NodeId>),
) -> bool {
    let lo = Point::new(pa.x.min(pb.x), pa.y.min(pb.y));
    let hi = Point::new(pa.x.max(pb.x), pa.y.max(pb.y));
    let mut hit = false;
    let n = front.entry_slots();
    let (grid, entries) = front.grid_and_view();
    grid.for_each_in_box(lo, hi, n, |e| {
        if hit {
            return;
        }
        let (u, v) = entries.edge_nodes(e);
        let (pu, pv) = (mesh.pos(u), mesh.pos(v));
        let at_a = |x: NodeId| Some(x) == na;
        let at_b = |x: NodeId| Some(x) == nb;
        let shared_a = at_a(u) || at_a(v);
        let shared_b = at_b(u) || at_b(v);
        if shared_a && shared_b {
            return; // the same edge (or its twin)
        }
        if shared_a || shared_b {
            // Two segments from one common end meet elsewhere only if they overlap.
            let (s, far) = if shared_a { (pa, pb) } else { (pb, pa) };
            let other = if (shared_a && at_a(u)) || (shared_b && at_b(u)) {
                pv
            } else {
                pu
            };
            if orient(s, far, other) == 0.0 && (other - s).dot(far - s) > 0.0 {
                hit = true;
            }
        } else if segments_intersect(pa, pb, pu, pv) {
            hit = true;
        }
    });
    hit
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
    let mut found = false;
    let n = front.entry_slots();
    let (grid, entries) = front.grid_and_view();
    grid.for_each_in_box(bb.min, bb.max, n, |e| {
        if found {
            return;
        }
        let (u, v) = entries.edge_nodes(e);
        for x in [u, v] {
            if corners.contains(&Some(x)) {
                continue;
            }
            let p = mesh.pos(x);
            if (0..poly.len()).all(|i| orient(poly[i], poly[(i + 1) % poly.len()], p) >= 0.0) {
                found = true;
                return;
            }
        }
    });
    found
}

/// Front entries whose node lies within `r` of `p` (unordered).
pub fn entries_near(front: &mut Front, mesh: &Mesh, p: Point, r: f64, out: &mut Vec<EntryId>) {
    out.clear();
    let lo = Point::new(p.x - r, p.y - r);
    let hi = Point::new(p.x + r, p.y + r);
    let n = front.entry_slots();
    let r2 = r * r;
    let (grid, entries) = front.grid_and_view();
    grid.for_each_in_box(lo, hi, n, |e| {
        let (u, _) = entries.edge_nodes(e);
        let d = mesh.pos(u) - p;
        if d.dot(d) <= r2 {
            out.push(e);
        }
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

/// Front edges passing within `r` of `p`, as `(entry, distance)` (unordered).
pub fn edges_near(front: &mut Front, mesh: &Mesh, p: Point, r: f64, out: &mut Vec<(EntryId, f64)>) {
    out.clear();
    let lo = Point::new(p.x - r, p.y - r);
    let hi = Point::new(p.x + r, p.y + r);
    let n = front.entry_slots();
    let (grid, entries) = front.grid_and_view();
    grid.for_each_in_box(lo, hi, n, |e| {
        let (u, v) = entries.edge_nodes(e);
        let d = point_segment_distance(p, mesh.pos(u), mesh.pos(v));
        if d <= r {
            out.push((e, d));
        }
    });
}
