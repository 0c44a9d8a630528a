//! Step 3a: element size control on the current paving boundary (§3.1.1).
//!
//! The length of a new side edge is decided from two references:
//! - L0, the traditional one: the mean length of the two front edges at the node;
//! - L, eq. (1): the lengths L1, L2 of the nearest front edges upstream and downstream that
//!   contain an end node, weighted by the distances d1, d2 to them,
//!   `L = L1·d2/(d1+d2) + L2·d1/(d1+d2)`, so the nearer one weighs more.
//!
//! When L/L0 or L0/L exceeds 1.5 the mean of the two is used, otherwise L0. With no such edge
//! found (a loop without end nodes) L0 alone decides.
//!
//! Across the domain, [`SizeField`] says how large elements may grow where boundaries of
//! very different spacing face each other: the boundary spacing spread inward at a bounded
//! rate and never above the coarsest boundary edge. The driver uses it for the pause of
//! §3.1.2 and for the transition element ([`crate::transition`]).

use crate::front::{EntryId, Front};
use crate::geom::Point;
use crate::mesh::Mesh;

/// The ratio beyond which L and L0 are averaged (the paper's 1.5).
pub const RATIO_LIMIT: f64 = 1.5;
/// How far (in edges) the upstream/downstream search goes before giving up.
pub const SEARCH_LIMIT: usize = 40;

/// The nearest edge, walking from `start` in one direction, with an end node at either end:
/// its length and the front distance to it.
///
/// The walk reads the end-node class each entry keeps ([`Front::is_end`]), and only when it
/// finds one walks again to sum the lengths up to it (in the same order, so the distance is
/// that of one walk classifying both ends of every edge with [`crate::classify::NodeClass::of_entry`]): most
/// walks along a row find no end node within reach and need no length at all.
fn nearest_end_edge(
    front: &Front,
    mesh: &Mesh,
    start: EntryId,
    upstream: bool,
) -> Option<(f64, f64)> {
    let n = front.loop_len(front.loop_of(start));
    let steps = SEARCH_LIMIT.min(n / 2);
    if steps == 0 {
        return None;
    }
    let step = |e: EntryId| {
        if upstream {
            front.prev(e)
        } else {
            front.next(e)
        }
    };
    let end = |e: EntryId| front.is_end(mesh, e);
    // Edge k runs from entry e_k (e_0 = start, e_{k+1} = step(e_k)) to next(e_k); beyond
    // edge 0, whose both ends count, the walk newly reaches e_k going upstream and
    // next(e_k) going downstream: `reached`, stepped along by itself.
    let mut reached = if upstream { start } else { front.next(start) };
    let mut k = 0;
    let mut found = end(start) || end(front.next(start));
    while !found {
        k += 1;
        if k == steps {
            return None;
        }
        reached = step(reached);
        found = end(reached);
    }
    let len_of = |x: EntryId| front.edge_len(mesh, x);
    let mut dist = 0.0;
    let mut x = start;
    for _ in 0..k {
        dist += len_of(x);
        x = step(x);
    }
    let len = len_of(x);
    Some((len, dist + 0.5 * len))
}

/// Eq. (1): the reference length from the end-node edges around edge `e`.
pub fn reference_l(front: &Front, mesh: &Mesh, e: EntryId) -> Option<f64> {
    let up = nearest_end_edge(front, mesh, front.prev(e), true);
    let down = nearest_end_edge(front, mesh, front.next(e), false);
    match (up, down) {
        (Some((l1, d1)), Some((l2, d2))) => {
            let s = d1 + d2;
            if s <= 0.0 {
                Some(0.5 * (l1 + l2))
            } else {
                Some(l1 * d2 / s + l2 * d1 / s)
            }
        }
        (Some((l, _)), None) | (None, Some((l, _))) => Some(l),
        (None, None) => None,
    }
}

/// The traditional reference L0 at entry `x`: mean of its two front edges.
pub fn reference_l0(front: &Front, mesh: &Mesh, x: EntryId) -> f64 {
    0.5 * (front.edge_len(mesh, front.prev(x)) + front.edge_len(mesh, x))
}

/// Combine L and L0 by the 1.5 rule.
pub fn combine(l: Option<f64>, l0: f64) -> f64 {
    match l {
        Some(l) if l > 0.0 && l0 > 0.0 && (l / l0 > RATIO_LIMIT || l0 / l > RATIO_LIMIT) => {
            0.5 * (l + l0)
        }
        _ => l0,
    }
}

/// Rate at which the size field may grow with distance from the boundary (size per length).
pub const GRADATION: f64 = 0.2;
/// Fewest and most cells along the longer side of the size field's grid.
const FIELD_CELLS_MIN: usize = 128;
const FIELD_CELLS_MAX: usize = 2048;

/// The element size the boundary allows across the domain, on a uniform grid of cell
/// centres over the boundary's box: `min over boundary edges b of (len(b) + GRADATION ·
/// dist(p, b))`, capped at the longest boundary edge. The cells near each edge get that
/// formula exactly; a Dijkstra sweep spreads it to the rest; a query interpolates the four
/// centres around it (bilinear), so the field is continuous. The grid is centred on the box
/// and symmetric, so that a rotation of the domain by a multiple of 90° gives the same
/// field (to rounding), which keeps meshes invariant under such rotations.
#[derive(Clone, Debug)]
pub struct SizeField {
    /// Centre of cell (0, 0).
    origin: Point,
    cell: f64,
    nx: usize,
    ny: usize,
    h: Vec<f64>,
    /// Cells a paused coarse front is near ([`SizeField::mark_coarse`]).
    coarse: Vec<bool>,
}

impl SizeField {
    /// The field of the boundary loops `loops` (each a closed polygon).
    pub fn from_loops(loops: &[Vec<Point>]) -> Self {
        let (mut f, cap) = Self::stamped(loops);
        // Capped before the spread, not after: the same field (a path's sum from a capped
        // cell stays at or above the cap, every step adds), but the cells far from the
        // boundary hold the cap from the start and the sweeps pass them by.
        for v in &mut f.h {
            *v = v.min(cap);
        }
        f.spread();
        f
    }

    /// The grid with the exact formula at the cells near each boundary edge (infinite
    /// elsewhere), and the cap (the longest boundary edge).
    fn stamped(loops: &[Vec<Point>]) -> (Self, f64) {
        let bb = crate::geom::BBox::of(loops.iter().flatten().copied());
        let side = bb.width().max(bb.height()).max(f64::MIN_POSITIVE);
        // Cells of about the finest boundary edge resolve the growth from it, between
        // FIELD_CELLS_MIN and FIELD_CELLS_MAX along the longer side.
        let finest = loops
            .iter()
            .flat_map(|l| (0..l.len()).map(move |i| l[i].dist(l[(i + 1) % l.len()])))
            .fold(f64::INFINITY, f64::min);
        let cells = (side / finest).clamp(FIELD_CELLS_MIN as f64, FIELD_CELLS_MAX as f64);
        let cell = side / cells.round();
        // An even number of cells each way, one cell of margin: symmetric about the centre.
        let count = |w: f64| 2 * ((0.5 * w / cell).ceil() as usize).max(1) + 2;
        let (nx, ny) = (count(bb.width()), count(bb.height()));
        let centre = bb.min.lerp(bb.max, 0.5);
        let origin = Point::new(
            centre.x - (0.5 * nx as f64 - 0.5) * cell,
            centre.y - (0.5 * ny as f64 - 0.5) * cell,
        );
        let mut f = SizeField {
            origin,
            cell,
            nx,
            ny,
            h: vec![f64::INFINITY; nx * ny],
            coarse: vec![false; nx * ny],
        };
        let mut cap = 0.0f64;
        for pts in loops {
            for i in 0..pts.len() {
                let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
                let len = a.dist(b);
                cap = cap.max(len);
                // The exact formula at the centres within two cells of the edge.
                let (x0, y0) = f.index_floor(Point::new(a.x.min(b.x), a.y.min(b.y)));
                let (x1, y1) = f.index_floor(Point::new(a.x.max(b.x), a.y.max(b.y)));
                for y in y0.saturating_sub(1)..=(y1 + 2).min(ny - 1) {
                    for x in x0.saturating_sub(1)..=(x1 + 2).min(nx - 1) {
                        let c = f.centre(x, y);
                        let v = len + GRADATION * crate::intersect::point_segment_distance(c, a, b);
                        let k = y * nx + x;
                        f.h[k] = f.h[k].min(v);
                    }
                }
            }
        }
        (f, cap)
    }

    /// Growth steps to an edge and to a diagonal neighbour.
    fn steps(&self) -> [f64; 2] {
        [
            self.cell * GRADATION,
            self.cell * GRADATION * std::f64::consts::SQRT_2,
        ]
    }

    /// Spread the stamped values over the 8-neighbour grid: the fixed point of
    /// `h = min(h, neighbour + step)`, by raster sweeps forward and back until a pair of
    /// sweeps changes nothing (a few pairs). Each step adds, so the fixed point is unique:
    /// the values are bit for bit those of Dijkstra's algorithm from the stamped cells,
    /// which on `scale_1e6`'s 1.7M cells took a tenth of the paving.
    ///
    /// A sweep skips a row when neither it nor the row its stencil reads (above going
    /// forward, below going back) changed since the row was last swept that way: the
    /// sweep would leave it as it is. Later sweeps then touch only the few rows still
    /// settling (in the shadows of holes), not the whole grid again. Rows holding only the
    /// grid's largest value count as unchanged from the start: two such rows leave each
    /// other as they are.
    fn spread(&mut self) {
        let (nx, ny) = (self.nx, self.ny);
        let [side, diag] = self.steps();
        let h = &mut self.h;
        let top = h
            .iter()
            .fold(f64::NEG_INFINITY, |t, &v| if v > t { v } else { t });
        // Clock ticks per row swept; when each row last changed and was last swept each way.
        let mut clock = 1u64;
        let mut changed: Vec<u64> = h
            .chunks_exact(nx)
            .map(|row| row.iter().any(|&v| v < top) as u64)
            .collect();
        let (mut fwd, mut bwd) = (vec![0u64; ny], vec![0u64; ny]);
        loop {
            let mut any = false;
            for y in 0..ny {
                if changed[y] <= fwd[y] && (y == 0 || changed[y - 1] <= fwd[y]) {
                    continue;
                }
                clock += 1;
                let (before, rest) = h.split_at_mut(y * nx);
                let row = &mut rest[..nx];
                let above = (y > 0).then(|| &before[(y - 1) * nx..]);
                if sweep_row(row, above, side, diag, false) {
                    changed[y] = clock;
                    any = true;
                }
                fwd[y] = clock;
            }
            for y in (0..ny).rev() {
                if changed[y] <= bwd[y] && (y + 1 == ny || changed[y + 1] <= bwd[y]) {
                    continue;
                }
                clock += 1;
                let (upto, after) = h.split_at_mut((y + 1) * nx);
                let row = &mut upto[y * nx..];
                let below = (y + 1 < ny).then(|| &after[..nx]);
                if sweep_row(row, below, side, diag, true) {
                    changed[y] = clock;
                    any = true;
                }
                bwd[y] = clock;
            }
            if !any {
                break;
            }
        }
    }

    fn centre(&self, x: usize, y: usize) -> Point {
        Point::new(
            self.origin.x + x as f64 * self.cell,
            self.origin.y + y as f64 * self.cell,
        )
    }

    /// Grid coordinates of `p` relative to the cell centres (clamped to the grid).
    fn coords(&self, p: Point) -> (f64, f64) {
        let gx = (p.x - self.origin.x) / self.cell;
        let gy = (p.y - self.origin.y) / self.cell;
        let clamp = |g: f64, n: usize| {
            if g.is_finite() {
                g.clamp(0.0, (n - 1) as f64)
            } else {
                0.0
            }
        };
        (clamp(gx, self.nx), clamp(gy, self.ny))
    }

    fn index_floor(&self, p: Point) -> (usize, usize) {
        let (gx, gy) = self.coords(p);
        (gx as usize, gy as usize)
    }

    /// Record that a coarse front waits within `r` of `p` (a square around it).
    pub fn mark_coarse(&mut self, p: Point, r: f64) {
        let (x0, y0) = self.index_floor(Point::new(p.x - r, p.y - r));
        let (x1, y1) = self.index_floor(Point::new(p.x + r, p.y + r));
        for y in y0..=(y1 + 1).min(self.ny - 1) {
            self.coarse[y * self.nx + x0..=y * self.nx + (x1 + 1).min(self.nx - 1)].fill(true);
        }
    }

    /// Whether a coarse front waits near `p` (see [`SizeField::mark_coarse`]).
    pub fn coarse_near(&self, p: Point) -> bool {
        let (gx, gy) = self.coords(p);
        let (x, y) = (gx.round() as usize, gy.round() as usize);
        self.coarse[y * self.nx + x]
    }

    /// The size allowed at `p`.
    pub fn at(&self, p: Point) -> f64 {
        let (gx, gy) = self.coords(p);
        let (x0, y0) = (
            (gx as usize).min(self.nx - 2),
            (gy as usize).min(self.ny - 2),
        );
        let (tx, ty) = (gx - x0 as f64, gy - y0 as f64);
        let v = |x: usize, y: usize| self.h[y * self.nx + x];
        let bottom = v(x0, y0) * (1.0 - tx) + v(x0 + 1, y0) * tx;
        let top = v(x0, y0 + 1) * (1.0 - tx) + v(x0 + 1, y0 + 1) * tx;
        bottom * (1.0 - ty) + top * ty
    }
}

/// One row of a raster sweep of [`SizeField::spread`]: each cell takes the minimum of itself
/// and, from its stencil, the cell before it in the row (`back`: after it) plus `side` and
/// the three cells of row `other` (the row swept just before) around it plus `side` or
/// `diag`. Returns whether any cell changed.
///
/// The minimum is taken in two passes, the other row's terms first, then along the row
/// (the minimum of the same terms, so the same values), and by comparison: `f64::min`'s NaN
/// handling cost a third of the sweep, and the field holds no NaN.
fn sweep_row(row: &mut [f64], other: Option<&[f64]>, side: f64, diag: f64, back: bool) -> bool {
    let nx = row.len();
    let mut changed = false;
    let mut lower = |cell: &mut f64, v: f64| {
        if v < *cell {
            *cell = v;
            changed = true;
        }
    };
    if let Some(o) = other {
        for x in 0..nx {
            let mut v = o[x] + side;
            if x > 0 && o[x - 1] + diag < v {
                v = o[x - 1] + diag;
            }
            if x + 1 < nx && o[x + 1] + diag < v {
                v = o[x + 1] + diag;
            }
            lower(&mut row[x], v);
        }
    }
    if back {
        for x in (1..nx).rev() {
            let v = row[x] + side;
            lower(&mut row[x - 1], v);
        }
    } else {
        for x in 1..nx {
            let v = row[x - 1] + side;
            lower(&mut row[x], v);
        }
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::classify::NodeClass;

    /// The spreading as first written: Dijkstra from the stamped cells.
    fn spread_by_dijkstra(f: &mut SizeField) {
        use std::cmp::Reverse;
        #[derive(PartialEq)]
        struct Key(f64);
        impl Eq for Key {}
        impl Ord for Key {
            fn cmp(&self, o: &Self) -> std::cmp::Ordering {
                self.0.total_cmp(&o.0)
            }
        }
        impl PartialOrd for Key {
            fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(o))
            }
        }
        let (nx, ny) = (f.nx, f.ny);
        let mut heap: std::collections::BinaryHeap<(Reverse<Key>, usize)> =
            f.h.iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(i, &v)| (Reverse(Key(v)), i))
                .collect();
        let step = f.steps();
        while let Some((Reverse(Key(v)), i)) = heap.pop() {
            if v > f.h[i] {
                continue;
            }
            let (x, y) = ((i % nx) as isize, (i / nx) as isize);
            for dy in -1isize..=1 {
                for dx in -1isize..=1 {
                    let (u, w) = (x + dx, y + dy);
                    if (dx, dy) == (0, 0) || u < 0 || w < 0 || u >= nx as isize || w >= ny as isize
                    {
                        continue;
                    }
                    let j = w as usize * nx + u as usize;
                    let nv = v + step[(dx != 0 && dy != 0) as usize];
                    if nv < f.h[j] {
                        f.h[j] = nv;
                        heap.push((Reverse(Key(nv)), j));
                    }
                }
            }
        }
    }

    #[test]
    fn sweeps_spread_the_field_exactly_as_dijkstra() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/domains");
        let mut domains: Vec<crate::Domain> = [
            "pit",
            "transition",
            "three_circles",
            "complex",
            "perforated",
            "sliver",
        ]
        .iter()
        .map(|n| crate::io::read_domain(&dir.join(format!("{n}.json"))).unwrap())
        .collect();
        let opts = crate::testing::RandomDomainOptions::default();
        domains.extend((0..12).map(|seed| crate::testing::random_domain(seed, &opts)));
        for d in &domains {
            let loops: Vec<Vec<Point>> = d.loops.iter().map(|l| l.points.clone()).collect();
            let (mut sweeps, cap) = SizeField::stamped(&loops);
            let mut dijkstra = sweeps.clone();
            sweeps.spread();
            spread_by_dijkstra(&mut dijkstra);
            let bits = |f: &SizeField| f.h.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert!(
                bits(&sweeps) == bits(&dijkstra),
                "{}: fields differ",
                d.name
            );
            // The field, capped before its sweeps, is Dijkstra's capped after.
            for v in &mut dijkstra.h {
                *v = v.min(cap);
            }
            assert!(
                bits(&SizeField::from_loops(&loops)) == bits(&dijkstra),
                "{}: capped fields differ",
                d.name
            );
        }
    }

    /// The walk as first written: both ends of every edge classified by `atan2`.
    fn reference_nearest(
        front: &Front,
        mesh: &Mesh,
        start: EntryId,
        upstream: bool,
    ) -> Option<(f64, f64)> {
        let mut dist = 0.0;
        let mut e = start;
        let n = front.loop_len(front.loop_of(start));
        for _ in 0..SEARCH_LIMIT.min(n / 2) {
            let len = front.edge_len(mesh, e);
            if [e, front.next(e)]
                .iter()
                .any(|&x| NodeClass::of_angle(front.angle(mesh, x)) == NodeClass::End)
            {
                return Some((len, dist + 0.5 * len));
            }
            dist += len;
            e = if upstream {
                front.prev(e)
            } else {
                front.next(e)
            };
        }
        None
    }

    #[test]
    fn the_one_classification_per_edge_walk_matches_the_reference() {
        // Star-shaped loops with random radii: every node class occurs, and long runs of
        // side nodes on the straight stretches (a regular polygon part) make long walks.
        let mut rng = crate::testing::Rng::new(0x0123_4567_89ab_cdef);
        let mut rnd = || rng.f64();
        let mut found = [0usize; 2];
        for m in [6usize, 20, 64, 200] {
            let pts: Vec<Point> = (0..m)
                .map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / m as f64;
                    let r = if k < m / 2 { 1.0 } else { 0.6 + 0.8 * rnd() };
                    Point::new(r * t.cos(), r * t.sin())
                })
                .collect();
            let d = crate::Domain::from_loops("star", vec![pts]);
            let mesh = Mesh::from_domain(&d);
            let front = Front::from_boundary(&mesh, &[m]);
            for i in 0..m as u32 {
                let e = EntryId(i);
                for up in [true, false] {
                    let got = nearest_end_edge(&front, &mesh, e, up);
                    assert_eq!(got, reference_nearest(&front, &mesh, e, up), "{m} {i} {up}");
                    found[usize::from(got.is_some())] += 1;
                }
            }
        }
        assert!(found[0] > 0 && found[1] > 0, "{found:?}");
    }

    #[test]
    fn the_size_field_grows_from_the_fine_side_and_stops_at_the_coarsest_edge() {
        // A 10 × 10 square: bottom spacing 0.1, the other sides 1.
        let mut pts: Vec<Point> = (0..100).map(|i| Point::new(0.1 * i as f64, 0.0)).collect();
        pts.extend((0..10).map(|i| Point::new(10.0, i as f64)));
        pts.extend((0..10).map(|i| Point::new(10.0 - i as f64, 10.0)));
        pts.extend((0..10).map(|i| Point::new(0.0, 10.0 - i as f64)));
        let f = SizeField::from_loops(&[pts]);
        let near = f.at(Point::new(5.0, 0.02));
        assert!((near - 0.1).abs() < 0.02, "{near}");
        // Two units up: 0.1 + 0.2·2 within a cell's worth of error.
        let mid = f.at(Point::new(5.0, 2.0));
        assert!((mid - 0.5).abs() < 0.05, "{mid}");
        // Far up it is capped by the coarse sides.
        let top = f.at(Point::new(5.0, 8.0));
        assert!((top - 1.0).abs() < 1e-9, "{top}");
        // A uniform boundary gives a uniform field.
        let sq: Vec<Point> = (0..40)
            .map(|i| {
                let t = i as f64 * 0.5;
                match i / 10 {
                    0 => Point::new(t, 0.0),
                    1 => Point::new(5.0, t - 5.0),
                    2 => Point::new(15.0 - t, 5.0),
                    _ => Point::new(0.0, 20.0 - t),
                }
            })
            .collect();
        let mut u = SizeField::from_loops(&[sq]);
        // Marks of a waiting coarse front cover a square around it, nothing else.
        assert!(!u.coarse_near(Point::new(1.0, 1.0)));
        u.mark_coarse(Point::new(1.0, 1.0), 0.5);
        assert!(u.coarse_near(Point::new(1.0, 1.0)) && u.coarse_near(Point::new(1.4, 0.6)));
        assert!(!u.coarse_near(Point::new(3.0, 3.0)));
        assert!((u.at(Point::new(2.5, 2.5)) - 0.5).abs() < 1e-9);
        // Rotated by 90°, the field is the same (to rounding) at the rotated points.
        let rot = |p: Point| Point::new(-p.y, p.x);
        let pts: Vec<Point> = (0..100)
            .map(|i| Point::new(0.1 * i as f64, 0.0))
            .chain((0..10).map(|i| Point::new(10.0, i as f64)))
            .chain((0..10).map(|i| Point::new(10.0 - i as f64, 10.0)))
            .chain((0..10).map(|i| Point::new(0.0, 10.0 - i as f64)))
            .collect();
        let r = SizeField::from_loops(&[pts.iter().map(|&p| rot(p)).collect()]);
        for k in 0..50 {
            let p = Point::new(0.37 + 0.19 * k as f64, 0.11 + 0.2 * k as f64);
            let (a, b) = (f.at(p), r.at(rot(p)));
            assert!((a - b).abs() <= 1e-12 * a.abs(), "{p:?}: {a} vs {b}");
        }
    }

    /// Eq. (1) on a rectangle whose bottom side has edges of 0.5, 1, 1, 1, 1, 1 and 2 from
    /// left to right: the edge from x = 2.5 to 3.5 finds the end-node edges 0.5 long at
    /// front distance d1 = 1 + 1 + 0.25 upstream and 2 long at d2 = 1 + 1 + 1 downstream,
    /// and the nearer one weighs more: L = L1·d2/(d1+d2) + L2·d1/(d1+d2), not the other way.
    #[test]
    fn eq_1_weighs_the_nearer_end_node_edge_more() {
        let xs = [0.0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 7.5];
        let mut pts: Vec<Point> = xs.iter().map(|&x| Point::new(x, 0.0)).collect();
        pts.extend([Point::new(7.5, 4.0), Point::new(0.0, 4.0)]);
        let d = crate::Domain::from_loops("rectangle", vec![pts]);
        let mesh = Mesh::from_domain(&d);
        let front = Front::from_boundary(&mesh, &[d.loops[0].len()]);
        let e = (0..front.entry_slots() as u32)
            .map(EntryId)
            .find(|&e| mesh.pos(front.node(e)) == Point::new(2.5, 0.0))
            .unwrap();
        assert_eq!(
            nearest_end_edge(&front, &mesh, front.prev(e), true),
            Some((0.5, 2.25))
        );
        assert_eq!(
            nearest_end_edge(&front, &mesh, front.next(e), false),
            Some((2.0, 3.0))
        );
        let (l1, d1, l2, d2) = (0.5, 2.25, 2.0, 3.0);
        let want = l1 * d2 / (d1 + d2) + l2 * d1 / (d1 + d2);
        let got = reference_l(&front, &mesh, e).unwrap();
        assert!(
            (got - want).abs() < 1e-12,
            "L = {got}, eq. (1) gives {want}"
        );
        // L0 at x = 2.5 is 1 and L ≈ 1.14 is within 1.5× of it: L0 decides.
        assert_eq!(combine(Some(got), reference_l0(&front, &mesh, e)), 1.0);
    }

    #[test]
    fn the_ratio_rule() {
        assert_eq!(combine(Some(1.2), 1.0), 1.0);
        assert_eq!(combine(Some(2.0), 1.0), 1.5);
        assert_eq!(combine(Some(0.5), 1.0), 0.75);
        assert_eq!(combine(None, 1.0), 1.0);
    }
}
