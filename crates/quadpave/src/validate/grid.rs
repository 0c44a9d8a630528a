//! Uniform grid over line segments, for finding conflicting segment pairs without testing
//! all `n²` pairs.
//!
//! The grid is *conservative*: two segments that share a point always share a cell (cells are
//! padded against rounding), so it may propose extra candidates but never misses one. The final
//! decision about a candidate pair is always the caller's (with exact predicates).
//!
//! ```
//! use quadpave::geom::Point;
//! use quadpave::validate::grid::SegmentGrid;
//! let segs = [
//!     [Point::new(0.0, 0.0), Point::new(1.0, 1.0)],
//!     [Point::new(5.0, 5.0), Point::new(6.0, 5.0)],
//! ];
//! let grid = SegmentGrid::build(&segs);
//! let mut near = Vec::new();
//! grid.for_each_candidate(Point::new(0.0, 1.0), Point::new(1.0, 0.0), |s| near.push(s));
//! assert!(near.contains(&0));
//! ```

use crate::geom::{BBox, Point};

/// A segment as its two end points.
pub type Segment = [Point; 2];

/// Below this many segments, testing all pairs is cheaper than building a grid.
const BRUTE_FORCE_MAX: usize = 24;
/// Refinement levels for crowded cells before falling back to all pairs.
const MAX_DEPTH: usize = 8;
/// Cap on cells per axis (memory bound for very elongated domains).
const MAX_CELLS_PER_AXIS: usize = 4096;

/// Uniform grid of square cells; each cell lists the segments that may touch it.
#[derive(Clone, Debug)]
pub struct SegmentGrid {
    origin: Point,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Padding around each segment, absorbing rounding in the cell computation.
    pad: f64,
    /// CSR layout: the segments of cell `c` are `items[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl SegmentGrid {
    /// A grid over all `segs` (ids are indices into `segs`), with about one cell per segment.
    pub fn build(segs: &[Segment]) -> Self {
        let ids: Vec<u32> = (0..segs.len() as u32).collect();
        let bbox = BBox::of(segs.iter().flat_map(|s| s.iter().copied()));
        Self::build_in(segs, &ids, bbox, segs.len())
    }

    /// A grid over the segments `ids` of `segs`, covering `bbox`, with about `target_cells`
    /// cells. Segment parts outside `bbox` are not indexed.
    pub fn build_in(segs: &[Segment], ids: &[u32], bbox: BBox, target_cells: usize) -> Self {
        let mut grid = Self::empty_grid(bbox, target_cells.max(1));
        let ncells = grid.nx * grid.ny;
        let mut count = vec![0u32; ncells + 1];
        for &id in ids {
            let [a, b] = segs[id as usize];
            grid.for_each_cell(a, b, |c| count[c + 1] += 1);
        }
        for c in 0..ncells {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[ncells] as usize];
        for &id in ids {
            let [a, b] = segs[id as usize];
            grid.for_each_cell(a, b, |c| {
                items[fill[c] as usize] = id;
                fill[c] += 1;
            });
        }
        grid.start = count;
        grid.items = items;
        grid
    }

    fn empty_grid(bbox: BBox, target_cells: usize) -> Self {
        let (w, h) = (bbox.width().max(0.0), bbox.height().max(0.0));
        let extent = w.max(h);
        // Square cells with about `target_cells` of them over the box; a degenerate (flat)
        // box gets a single row or column.
        let mut cell = if w > 0.0 && h > 0.0 {
            (w * h / target_cells as f64).sqrt()
        } else {
            extent / target_cells as f64
        };
        if cell.is_nan() || cell <= 0.0 || !cell.is_finite() {
            cell = 1.0;
        }
        cell = cell
            .max(w / MAX_CELLS_PER_AXIS as f64)
            .max(h / MAX_CELLS_PER_AXIS as f64);
        let nx = ((w / cell).ceil() as usize).clamp(1, MAX_CELLS_PER_AXIS);
        let ny = ((h / cell).ceil() as usize).clamp(1, MAX_CELLS_PER_AXIS);
        let max_abs = [bbox.min.x, bbox.min.y, bbox.max.x, bbox.max.y]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let pad = cell * 1e-6 + max_abs * 1e-13;
        SegmentGrid {
            origin: bbox.min,
            cell,
            nx,
            ny,
            pad,
            start: vec![0; nx * ny + 1],
            items: Vec::new(),
        }
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.nx * self.ny
    }

    /// The segments listed in cell `c`.
    pub fn cell_items(&self, c: usize) -> &[u32] {
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// The box of cell `c`, padded like the segments.
    pub fn cell_bbox(&self, c: usize) -> BBox {
        let (i, j) = ((c % self.nx) as f64, (c / self.nx) as f64);
        let p = self.pad;
        BBox {
            min: Point::new(
                self.origin.x + i * self.cell - p,
                self.origin.y + j * self.cell - p,
            ),
            max: Point::new(
                self.origin.x + (i + 1.0) * self.cell + p,
                self.origin.y + (j + 1.0) * self.cell + p,
            ),
        }
    }

    /// Call `f` with every indexed segment that shares a cell with the segment `a-b`
    /// (a superset of those that touch it; a segment may be reported more than once).
    pub fn for_each_candidate(&self, a: Point, b: Point, mut f: impl FnMut(u32)) {
        self.for_each_cell(a, b, |c| {
            for &s in self.cell_items(c) {
                f(s);
            }
        });
    }

    /// Call `f` with every cell the (padded) segment `a-b` may touch, each once.
    fn for_each_cell(&self, a: Point, b: Point, mut f: impl FnMut(usize)) {
        let (xmin, xmax) = (a.x.min(b.x), a.x.max(b.x));
        let (ymin, ymax) = (a.y.min(b.y), a.y.max(b.y));
        let Some((c0, c1)) = self.index_range(xmin, xmax, self.origin.x, self.nx) else {
            return;
        };
        let dx = b.x - a.x;
        for c in c0..=c1 {
            // The part of the segment inside column c, as a y-range.
            let (ylo, yhi) = if dx == 0.0 {
                (ymin, ymax)
            } else {
                let col0 = self.origin.x + c as f64 * self.cell;
                let x0 = col0.clamp(xmin, xmax);
                let x1 = (col0 + self.cell).clamp(xmin, xmax);
                let y0 = a.y + (b.y - a.y) * ((x0 - a.x) / dx);
                let y1 = a.y + (b.y - a.y) * ((x1 - a.x) / dx);
                (y0.min(y1).clamp(ymin, ymax), y0.max(y1).clamp(ymin, ymax))
            };
            if let Some((r0, r1)) = self.index_range(ylo, yhi, self.origin.y, self.ny) {
                for r in r0..=r1 {
                    f(r * self.nx + c);
                }
            }
        }
    }

    /// The cell indices along one axis covered by `[lo, hi]` (padded), or `None` when the
    /// range misses the grid.
    fn index_range(&self, lo: f64, hi: f64, origin: f64, n: usize) -> Option<(usize, usize)> {
        let lo = ((lo - self.pad - origin) / self.cell).floor();
        let hi = ((hi + self.pad - origin) / self.cell).floor();
        if hi < 0.0 || lo >= n as f64 || lo.is_nan() || hi.is_nan() {
            return None;
        }
        Some((lo.max(0.0) as usize, (hi as usize).min(n - 1)))
    }
}

/// The first pair of segments `(i, j)`, `i != j`, for which `conflict(i, j)` holds, testing
/// only pairs that share a grid cell. `conflict` must be symmetric and may only be true for
/// segments that share a point (the grid guarantees those meet in some cell). Crowded cells
/// are refined recursively, so that small dense clusters do not cost `k²` tests.
pub fn first_conflict(
    segs: &[Segment],
    mut conflict: impl FnMut(u32, u32) -> bool,
) -> Option<(u32, u32)> {
    let ids: Vec<u32> = (0..segs.len() as u32).collect();
    let bbox = BBox::of(segs.iter().flat_map(|s| s.iter().copied()));
    search(segs, &ids, bbox, 0, &mut conflict)
}

fn search(
    segs: &[Segment],
    ids: &[u32],
    bbox: BBox,
    depth: usize,
    conflict: &mut impl FnMut(u32, u32) -> bool,
) -> Option<(u32, u32)> {
    if ids.len() <= BRUTE_FORCE_MAX || depth >= MAX_DEPTH {
        return all_pairs(segs, ids, conflict);
    }
    let grid = SegmentGrid::build_in(segs, ids, bbox, ids.len());
    for c in 0..grid.cell_count() {
        let items = grid.cell_items(c);
        let found = if items.len() < 2 {
            None
        } else if items.len() <= BRUTE_FORCE_MAX {
            all_pairs(segs, items, conflict)
        } else {
            search(segs, items, grid.cell_bbox(c), depth + 1, conflict)
        };
        if found.is_some() {
            return found;
        }
    }
    None
}

fn all_pairs(
    segs: &[Segment],
    ids: &[u32],
    conflict: &mut impl FnMut(u32, u32) -> bool,
) -> Option<(u32, u32)> {
    for (k, &i) in ids.iter().enumerate() {
        let si = &segs[i as usize];
        for &j in &ids[k + 1..] {
            // Segments that share a point have overlapping boxes: an exact, cheap filter.
            if i != j && boxes_overlap(si, &segs[j as usize]) && conflict(i, j) {
                return Some((i.min(j), i.max(j)));
            }
        }
    }
    None
}

/// Whether the closed bounding boxes of two segments overlap (exact comparisons).
#[inline]
fn boxes_overlap(s: &Segment, t: &Segment) -> bool {
    let [a, b] = *s;
    let [c, d] = *t;
    a.x.max(b.x) >= c.x.min(d.x)
        && c.x.max(d.x) >= a.x.min(b.x)
        && a.y.max(b.y) >= c.y.min(d.y)
        && c.y.max(d.y) >= a.y.min(b.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::segments_intersect;

    fn brute(segs: &[Segment]) -> Vec<(u32, u32)> {
        let mut v = Vec::new();
        for i in 0..segs.len() {
            for j in i + 1..segs.len() {
                if segments_intersect(segs[i][0], segs[i][1], segs[j][0], segs[j][1]) {
                    v.push((i as u32, j as u32));
                }
            }
        }
        v
    }

    #[test]
    fn grid_candidates_include_every_touching_segment() {
        let mut s = crate::testing::Rng::new(7);
        let mut segs = Vec::new();
        for _ in 0..400 {
            let a = Point::new(s.f64() * 100.0, s.f64() * 100.0);
            let d = Point::new(s.f64() - 0.5, s.f64() - 0.5) * 6.0;
            segs.push([a, a + d]);
        }
        // Shared end points and axis-parallel segments on cell boundaries.
        segs.push([Point::new(0.0, 50.0), Point::new(100.0, 50.0)]);
        segs.push([Point::new(50.0, 0.0), Point::new(50.0, 100.0)]);
        segs.push([Point::new(50.0, 50.0), Point::new(51.0, 52.0)]);
        let grid = SegmentGrid::build(&segs);
        for (i, j) in brute(&segs) {
            let mut found = false;
            let [a, b] = segs[i as usize];
            grid.for_each_candidate(a, b, |k| found |= k == j);
            assert!(found, "segments {i} and {j} touch but share no cell");
        }
    }

    #[test]
    fn first_conflict_matches_brute_force_on_dense_clusters() {
        // A dense cluster of short segments in a tiny region of a large box, plus long
        // segments: exercises the recursive refinement.
        let mut s = crate::testing::Rng::new(11);
        let mut segs = vec![
            [Point::new(0.0, 0.0), Point::new(1000.0, 0.0)],
            [Point::new(1000.0, 0.0), Point::new(1000.0, 1000.0)],
        ];
        for _ in 0..300 {
            let a = Point::new(500.0 + s.f64(), 500.0 + s.f64());
            let d = Point::new(s.f64() - 0.5, s.f64() - 0.5) * 0.02;
            segs.push([a, a + d]);
        }
        let expected = brute(&segs);
        let got = first_conflict(&segs, |i, j| {
            let (a, b) = (segs[i as usize], segs[j as usize]);
            segments_intersect(a[0], a[1], b[0], b[1])
        });
        match got {
            Some(p) => assert!(expected.contains(&p), "{p:?} is not a real crossing"),
            None => assert!(expected.is_empty(), "missed {:?}", expected),
        }
        // Remove all conflicting segments: then none may be found.
        let bad: std::collections::HashSet<u32> =
            expected.iter().flat_map(|&(i, j)| [i, j]).collect();
        let clean: Vec<Segment> = segs
            .iter()
            .enumerate()
            .filter(|(i, _)| !bad.contains(&(*i as u32)))
            .map(|(_, s)| *s)
            .collect();
        assert!(clean.len() > 100);
        let got = first_conflict(&clean, |i, j| {
            let (a, b) = (clean[i as usize], clean[j as usize]);
            segments_intersect(a[0], a[1], b[0], b[1])
        });
        assert_eq!(got, None);
    }
}
