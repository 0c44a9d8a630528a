//! Validation of a domain before meshing.
//!
//! [`validate`] checks everything the mesher relies on and reports the first problem as
//! [`Error::InvalidDomain`], naming the domain, the loop (`loop 0` is the outer loop, `loop k`
//! is hole `k`), point/edge indices (0-based; edge `i` joins point `i` to point `i + 1`) and
//! coordinates. In order:
//!
//! 1. there is a loop; tags are consistent (one per edge, each a known tag);
//! 2. coordinates are finite (and below [`MAX_COORDINATE`] in magnitude);
//! 3. every loop has at least 3 nodes;
//! 4. no zero-length edge (the same point twice in a row);
//! 5. no point appears twice anywhere;
//! 6. no loop has zero area (all its points on one line);
//! 7. no loop intersects itself, no two loops cross or touch (grid over all edges, exact
//!    predicates);
//! 8. the outer loop is counter-clockwise, holes clockwise (exact);
//! 9. every hole lies inside the outer loop, and no hole lies inside another hole;
//! 10. the total number of boundary nodes is even (an all-quad mesh needs an even number of
//!     boundary edges).
//!
//! The cost is `O(n log n)` in the number of boundary nodes (a uniform grid over the edges,
//! refined where crowded, see [`grid`]); a million nodes take a fraction of a second.
//!
//! Helpers others may use: [`locate_point`] / [`is_point_in_loop`] / [`locate_points`] /
//! [`points_inside_loops`] (exact point-in-polygon, one or many points and loops),
//! [`loop_orientation`] (exact orientation of a simple loop) and [`grid::SegmentGrid`].

pub mod grid;

use crate::geom::{line_intersection, orient, orient_sign, segments_intersect, BBox, Point};
use crate::{BoundaryLoop, Domain, Error, Result};

/// Where a point lies relative to a closed loop.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PointLocation {
    Inside,
    Outside,
    /// On an edge or a node of the loop.
    OnBoundary,
}

/// Exact location of `p` relative to the closed polygon `pts` (any orientation; for a
/// self-intersecting polygon "inside" means non-zero winding number).
pub fn locate_point(p: Point, pts: &[Point]) -> PointLocation {
    let n = pts.len();
    let mut winding = 0i64;
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        let o = orient_sign(a, b, p);
        if o == 0 && within_box(a, b, p) {
            return PointLocation::OnBoundary;
        }
        // Winding number by upward/downward crossings of the horizontal ray from p.
        if a.y <= p.y {
            if b.y > p.y && o > 0 {
                winding += 1;
            }
        } else if b.y <= p.y && o < 0 {
            winding -= 1;
        }
    }
    if winding != 0 {
        PointLocation::Inside
    } else {
        PointLocation::Outside
    }
}

/// Whether `p` is strictly inside the closed polygon `pts` (exact; on the boundary is not inside).
pub fn is_point_in_loop(p: Point, pts: &[Point]) -> bool {
    locate_point(p, pts) == PointLocation::Inside
}

/// [`locate_point`] for many points at once: `O((n + m) log m)` plus the number of
/// (edge, point) pairs whose y-ranges overlap, instead of `O(n m)`.
pub fn locate_points(queries: &[Point], pts: &[Point]) -> Vec<PointLocation> {
    let mut order: Vec<usize> = (0..queries.len()).collect();
    order.sort_unstable_by(|&i, &j| queries[i].y.total_cmp(&queries[j].y));
    let ys: Vec<f64> = order.iter().map(|&i| queries[i].y).collect();
    let mut winding = vec![0i64; queries.len()];
    let mut on_boundary = vec![false; queries.len()];
    let n = pts.len();
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        // Only points with y in the edge's closed y-range can be affected by it.
        let (ylo, yhi) = (a.y.min(b.y), a.y.max(b.y));
        let lo = ys.partition_point(|&y| y < ylo);
        let hi = ys.partition_point(|&y| y <= yhi);
        for &k in &order[lo..hi] {
            let p = queries[k];
            let o = orient_sign(a, b, p);
            if o == 0 && within_box(a, b, p) {
                on_boundary[k] = true;
            } else if a.y <= p.y {
                if b.y > p.y && o > 0 {
                    winding[k] += 1;
                }
            } else if b.y <= p.y && o < 0 {
                winding[k] -= 1;
            }
        }
    }
    (0..queries.len())
        .map(|k| {
            if on_boundary[k] {
                PointLocation::OnBoundary
            } else if winding[k] != 0 {
                PointLocation::Inside
            } else {
                PointLocation::Outside
            }
        })
        .collect()
}

/// Every `(point, loop)` pair, as indices, with the point strictly inside the loop, sorted.
/// Points are picked per loop by bounding box (through an x-sorted copy), then located in one
/// batch ([`locate_points`]): cheap even for thousands of points and loops.
pub fn points_inside_loops(points: &[Point], loops: &[&[Point]]) -> Vec<(usize, usize)> {
    let mut by_x: Vec<usize> = (0..points.len()).collect();
    by_x.sort_unstable_by(|&i, &j| points[i].x.total_cmp(&points[j].x));
    let xs: Vec<f64> = by_x.iter().map(|&i| points[i].x).collect();
    let mut pairs = Vec::new();
    for (l, pts) in loops.iter().enumerate() {
        let b = BBox::of(pts.iter().copied());
        let lo = xs.partition_point(|&x| x < b.min.x);
        let hi = xs.partition_point(|&x| x <= b.max.x);
        let cand: Vec<usize> = by_x[lo..hi]
            .iter()
            .copied()
            .filter(|&k| within_box(b.min, b.max, points[k]))
            .collect();
        if cand.is_empty() {
            continue;
        }
        let q: Vec<Point> = cand.iter().map(|&k| points[k]).collect();
        for (i, loc) in locate_points(&q, pts).into_iter().enumerate() {
            if loc == PointLocation::Inside {
                pairs.push((cand[i], l));
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

/// Exact orientation of a *simple* polygon: `1` counter-clockwise, `-1` clockwise, `0` when
/// degenerate. Decided at the lexicographically lowest vertex, which is always convex.
pub fn loop_orientation(pts: &[Point]) -> i8 {
    let n = pts.len();
    if n < 3 {
        return 0;
    }
    let lowest = (0..n)
        .min_by(|&i, &j| {
            let (p, q) = (pts[i], pts[j]);
            p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y))
        })
        .unwrap_or(0);
    orient_sign(
        pts[(lowest + n - 1) % n],
        pts[lowest],
        pts[(lowest + 1) % n],
    )
}

/// Check that the domain can be meshed; see the module documentation for what is checked.
pub fn validate(domain: &Domain) -> Result<()> {
    let v = Validator { domain };
    v.check_structure()?;
    v.check_finite()?;
    v.check_loop_sizes()?;
    v.check_zero_length_edges()?;
    v.check_duplicate_points()?;
    v.check_collinear_loops()?;
    v.check_intersections()?;
    v.check_orientation()?;
    v.check_nesting()?;
    v.check_even_count()
}

/// [`validate`] without the orientation check (step 8), for a domain as read from a file
/// before [`Domain::orient`](crate::Domain::orient): the point and edge numbers in its
/// messages are then the file's, not those of a reversed loop. Follow it with
/// [`validate_orientation`] once the domain is oriented.
pub fn validate_as_given(domain: &Domain) -> Result<()> {
    let v = Validator { domain };
    v.check_structure()?;
    v.check_finite()?;
    v.check_loop_sizes()?;
    v.check_zero_length_edges()?;
    v.check_duplicate_points()?;
    v.check_collinear_loops()?;
    v.check_intersections()?;
    v.check_nesting()?;
    v.check_even_count()
}

/// Step 8 of [`validate`] alone: the outer loop counter-clockwise, holes clockwise (exact).
/// Meaningful once the loops are simple (after [`validate_as_given`]).
pub fn validate_orientation(domain: &Domain) -> Result<()> {
    Validator { domain }.check_orientation()
}

/// Largest coordinate magnitude accepted: products of coordinate differences in the
/// orientation predicate must stay far from overflow.
pub const MAX_COORDINATE: f64 = 1e100;

struct Validator<'a> {
    domain: &'a Domain,
}

/// "loop 0 (outer loop)" / "loop 3 (hole 3)".
fn loop_name(l: usize) -> String {
    if l == 0 {
        "loop 0 (outer loop)".to_string()
    } else {
        format!("loop {l} (hole {l})")
    }
}

/// `(x, y)`, each coordinate exactly (shortest round-trip form), in scientific notation when
/// it is very large or very small (so that 1e200 is not printed with 201 digits).
fn fmt_point(p: Point) -> String {
    fn num(v: f64) -> String {
        if v != 0.0 && v.is_finite() && !(1e-5..1e16).contains(&v.abs()) {
            format!("{v:e}")
        } else {
            format!("{v}")
        }
    }
    format!("({}, {})", num(p.x), num(p.y))
}

/// For `p` collinear with `a-b`: whether it lies on the closed segment.
fn within_box(a: Point, b: Point, p: Point) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

fn on_segment(a: Point, b: Point, p: Point) -> bool {
    orient(a, b, p) == 0.0 && within_box(a, b, p)
}

/// A point common to two intersecting segments, for the message.
fn intersection_witness(a: Point, b: Point, c: Point, d: Point) -> Point {
    for (s0, s1, p) in [(a, b, c), (a, b, d), (c, d, a), (c, d, b)] {
        if on_segment(s0, s1, p) {
            return p;
        }
    }
    line_intersection(a, b, c, d).unwrap_or(a)
}

impl Validator<'_> {
    fn err(&self, msg: String) -> Error {
        if self.domain.name.is_empty() {
            Error::InvalidDomain(msg)
        } else {
            Error::InvalidDomain(format!("'{}': {msg}", self.domain.name))
        }
    }

    fn loops(&self) -> &[BoundaryLoop] {
        &self.domain.loops
    }

    fn check_structure(&self) -> Result<()> {
        if self.loops().is_empty() {
            return Err(self.err("the domain has no boundary loop".into()));
        }
        let ntags = self.domain.tags.len();
        for (l, lp) in self.loops().iter().enumerate() {
            if lp.edge_tags.len() != lp.points.len() {
                return Err(self.err(format!(
                    "{} has {} points but {} edge tags (one tag per edge is needed)",
                    loop_name(l),
                    lp.points.len(),
                    lp.edge_tags.len()
                )));
            }
            if let Some(e) = lp.edge_tags.iter().position(|&t| t as usize >= ntags) {
                return Err(self.err(format!(
                    "{} edge {e} has tag id {} but the domain has only {ntags} tag name(s)",
                    loop_name(l),
                    lp.edge_tags[e]
                )));
            }
        }
        Ok(())
    }

    fn check_finite(&self) -> Result<()> {
        for (l, lp) in self.loops().iter().enumerate() {
            if let Some(i) = lp.points.iter().position(|p| !p.is_finite()) {
                return Err(self.err(format!(
                    "{} point {i} has a non-finite coordinate {}",
                    loop_name(l),
                    fmt_point(lp.points[i])
                )));
            }
            let too_big = |v: f64| v.abs() > MAX_COORDINATE;
            if let Some(i) = lp.points.iter().position(|p| too_big(p.x) || too_big(p.y)) {
                return Err(self.err(format!(
                    "{} point {i} at {} has a coordinate beyond ±{MAX_COORDINATE:e}, where the \
                     exact geometric predicates overflow; rescale the model",
                    loop_name(l),
                    fmt_point(lp.points[i])
                )));
            }
        }
        Ok(())
    }

    fn check_loop_sizes(&self) -> Result<()> {
        for (l, lp) in self.loops().iter().enumerate() {
            if lp.len() < 3 {
                let pts: Vec<String> = lp.points.iter().map(|&p| fmt_point(p)).collect();
                return Err(self.err(format!(
                    "{} has {} node(s) [{}]; a closed loop needs at least 3",
                    loop_name(l),
                    lp.len(),
                    pts.join(", ")
                )));
            }
        }
        Ok(())
    }

    fn check_zero_length_edges(&self) -> Result<()> {
        for (l, lp) in self.loops().iter().enumerate() {
            let n = lp.len();
            for i in 0..n {
                let j = (i + 1) % n;
                if lp.points[i] == lp.points[j] {
                    return Err(self.err(format!(
                        "{} edge {i} has zero length: points {i} and {j} are both at {} \
                         (remove the duplicate point)",
                        loop_name(l),
                        fmt_point(lp.points[i])
                    )));
                }
            }
        }
        Ok(())
    }

    fn check_duplicate_points(&self) -> Result<()> {
        // Sort the bit patterns and compare neighbours: O(n log n), no hashing; the places
        // are looked up only when there is a duplicate. `+ 0.0` maps -0.0 to 0.0 so that
        // both compare equal, as they do geometrically.
        let key = |p: Point| ((p.x + 0.0).to_bits() as u128) << 64 | (p.y + 0.0).to_bits() as u128;
        let mut keys: Vec<u128> = self.domain.boundary_points().map(key).collect();
        keys.sort_unstable();
        let Some(dup) = keys.windows(2).find(|w| w[0] == w[1]).map(|w| w[0]) else {
            return Ok(());
        };
        let mut places = self.loops().iter().enumerate().flat_map(|(l, lp)| {
            lp.points
                .iter()
                .enumerate()
                .filter(move |&(_, &p)| key(p) == dup)
                .map(move |(i, &p)| (l, i, p))
        });
        let (Some((l0, i0, p)), Some((l1, i1, _))) = (places.next(), places.next()) else {
            return Err(Error::Internal("duplicate point not found again".into()));
        };
        let where1 = if l0 == l1 {
            format!("point {i1}")
        } else {
            format!("{} point {i1}", loop_name(l1))
        };
        Err(self.err(format!(
            "the point {} appears twice: {} point {i0} and {where1} \
             (boundary loops may not touch themselves or each other)",
            fmt_point(p),
            loop_name(l0)
        )))
    }

    fn check_collinear_loops(&self) -> Result<()> {
        for (l, lp) in self.loops().iter().enumerate() {
            let (a, b) = (lp.points[0], lp.points[1]);
            if lp.points[2..].iter().all(|&p| orient(a, b, p) == 0.0) {
                return Err(self.err(format!(
                    "{} has zero area: all its {} points lie on one line through {} and {}",
                    loop_name(l),
                    lp.len(),
                    fmt_point(a),
                    fmt_point(b)
                )));
            }
        }
        Ok(())
    }

    fn check_intersections(&self) -> Result<()> {
        let loops = self.loops();
        // Global edge id → (loop, edge index); offsets[l] is the first id of loop l.
        let mut offsets = Vec::with_capacity(loops.len() + 1);
        let mut segs = Vec::with_capacity(self.domain.node_count());
        offsets.push(0usize);
        for lp in loops {
            let n = lp.len();
            segs.extend((0..n).map(|i| [lp.points[i], lp.points[(i + 1) % n]]));
            offsets.push(segs.len());
        }
        let locate = |e: u32| {
            let l = offsets.partition_point(|&o| o <= e as usize) - 1;
            (l, e as usize - offsets[l])
        };
        let conflict = |e: u32, f: u32| {
            let ((l0, i0), (l1, i1)) = (locate(e), locate(f));
            let [a, b] = segs[e as usize];
            let [c, d] = segs[f as usize];
            if l0 == l1 {
                let n = loops[l0].len();
                if (i0 + 1) % n == i1 {
                    return folds_back(a, b, d);
                }
                if (i1 + 1) % n == i0 {
                    return folds_back(c, d, b);
                }
            }
            segments_intersect(a, b, c, d)
        };
        let Some((e, f)) = grid::first_conflict(&segs, conflict) else {
            return Ok(());
        };
        let ((l0, i0), (l1, i1)) = (locate(e), locate(f));
        let [a, b] = segs[e as usize];
        let [c, d] = segs[f as usize];
        let at = fmt_point(intersection_witness(a, b, c, d));
        let edge = |l: usize, i: usize| {
            let n = loops[l].len();
            let [p, q] = segs[offsets[l] + i];
            format!(
                "edge {i} (points {i}-{}: {} to {})",
                (i + 1) % n,
                fmt_point(p),
                fmt_point(q)
            )
        };
        let n0 = loops[l0].len();
        let adjacent = l0 == l1 && ((i0 + 1) % n0 == i1 || (i1 + 1) % n0 == i0);
        Err(self.err(if adjacent {
            // Order the pair along the loop: `first` ends where `second` starts.
            let (first, second) = if (i0 + 1) % n0 == i1 {
                (i0, i1)
            } else {
                (i1, i0)
            };
            format!(
                "{} folds back on itself: {} runs back over {} (the loop turns by 180° at {})",
                loop_name(l0),
                edge(l0, second),
                edge(l0, first),
                fmt_point(loops[l0].points[(first + 1) % n0])
            )
        } else if l0 == l1 {
            format!(
                "{} intersects itself at {at}: {} and {} meet there",
                loop_name(l0),
                edge(l0, i0),
                edge(l1, i1)
            )
        } else {
            format!(
                "{} and {} cross or touch at {at}: {} of loop {l0} meets {} of loop {l1}",
                loop_name(l0),
                loop_name(l1),
                edge(l0, i0),
                edge(l1, i1)
            )
        }))
    }

    fn check_orientation(&self) -> Result<()> {
        for (l, lp) in self.loops().iter().enumerate() {
            let o = loop_orientation(&lp.points);
            let (want, word) = if l == 0 {
                (1, "counter-clockwise")
            } else {
                (-1, "clockwise")
            };
            if o != want {
                return Err(self.err(format!(
                    "{} must be {word} (the domain on the left of every edge); \
                     Domain::orient fixes this",
                    loop_name(l)
                )));
            }
        }
        Ok(())
    }

    /// Loops are simple and disjoint here, so one point per loop decides containment. The
    /// hole points are located in batches ([`locate_points`]), so many holes cost
    /// `O(n log h)`, not `O(n h)`.
    fn check_nesting(&self) -> Result<()> {
        let loops = self.loops();
        let outer = &loops[0].points;
        let probes: Vec<Point> = loops.iter().skip(1).map(|lp| lp.points[0]).collect();
        let in_outer = locate_points(&probes, outer);
        if let Some(k) = in_outer.iter().position(|&l| l != PointLocation::Inside) {
            let h = k + 1;
            let why = if is_point_in_loop(outer[0], &loops[h].points) {
                "it encloses the outer loop (is loop 0 really the outer boundary?)"
            } else {
                "it lies outside the outer loop"
            };
            return Err(self.err(format!(
                "{} is not inside the outer loop: {why}; its point 0 is at {}",
                loop_name(h),
                fmt_point(probes[k])
            )));
        }
        let holes: Vec<&[Point]> = loops
            .iter()
            .skip(1)
            .map(|lp| lp.points.as_slice())
            .collect();
        let nested = points_inside_loops(&probes, &holes);
        if let Some(&(k, g)) = nested.iter().find(|&&(k, g)| k != g) {
            let (h, g) = (k + 1, g + 1);
            return Err(self.err(format!(
                "{} lies inside {} (its point 0 at {} is inside); nested holes are \
                 not a valid domain: remove the inner one or mesh it separately",
                loop_name(h),
                loop_name(g),
                fmt_point(probes[k])
            )));
        }
        Ok(())
    }

    fn check_even_count(&self) -> Result<()> {
        let total = self.domain.node_count();
        if total % 2 == 0 {
            return Ok(());
        }
        const SHOWN: usize = 20;
        let mut counts: Vec<String> = self
            .loops()
            .iter()
            .enumerate()
            .take(SHOWN)
            .map(|(l, lp)| format!("{}: {}", loop_name(l), lp.len()))
            .collect();
        if self.loops().len() > SHOWN {
            counts.push(format!("... ({} loops in all)", self.loops().len()));
        }
        Err(self.err(format!(
            "odd number of boundary nodes: {total} in total ({}). Every quad has four edges, \
             so the number of boundary edges of an all-quad mesh is even: an all-quad mesh with \
             exactly these boundary edges does not exist. Add one node on some loop (e.g. split \
             its longest edge) to make the total even",
            counts.join(", ")
        )))
    }
}

/// For adjacent edges `a-b` and `b-c`: whether the second folds back onto the first
/// (they overlap beyond the shared point `b`).
fn folds_back(a: Point, b: Point, c: Point) -> bool {
    orient(a, b, c) == 0.0 && (a - b).dot(c - b) > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point;

    fn p(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }
    fn square(o: Point, s: f64, n_per_side: usize) -> Vec<Point> {
        let mut v = Vec::new();
        let corners = [o, p(o.x + s, o.y), p(o.x + s, o.y + s), p(o.x, o.y + s)];
        for k in 0..4 {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            for i in 0..n_per_side {
                v.push(a.lerp(b, i as f64 / n_per_side as f64));
            }
        }
        v
    }
    fn circle(c: Point, r: f64, n: usize) -> Vec<Point> {
        (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                p(c.x + r * t.cos(), c.y + r * t.sin())
            })
            .collect()
    }
    fn message(d: &Domain) -> String {
        match validate(d) {
            Err(Error::InvalidDomain(m)) => m,
            other => panic!("expected InvalidDomain, got {other:?}"),
        }
    }
    fn assert_mentions(msg: &str, parts: &[&str]) {
        for part in parts {
            assert!(msg.contains(part), "message {msg:?} lacks {part:?}");
        }
    }
    fn domain(loops: Vec<Vec<Point>>) -> Domain {
        Domain::from_loops("t", loops)
    }

    #[test]
    fn valid_domain_with_holes_passes() {
        let d = domain(vec![
            square(p(0.0, 0.0), 10.0, 5),
            circle(p(3.0, 3.0), 1.0, 12),
            circle(p(7.0, 7.0), 1.0, 16),
        ]);
        validate(&d).unwrap();
    }

    #[test]
    fn non_finite_coordinate_is_located() {
        let mut pts = square(p(0.0, 0.0), 1.0, 2);
        pts[3] = p(f64::NAN, 0.5);
        let msg = message(&domain(vec![pts]));
        assert_mentions(&msg, &["'t'", "loop 0", "point 3", "non-finite", "NaN"]);
        let mut pts = square(p(0.0, 0.0), 1.0, 2);
        pts[5].y = -1e200;
        let msg = message(&domain(vec![pts]));
        assert_mentions(
            &msg,
            &["loop 0 (outer loop) point", "beyond ±1e100", "rescale"],
        );
    }

    #[test]
    fn too_few_nodes() {
        let d = domain(vec![
            square(p(0.0, 0.0), 10.0, 2),
            vec![p(1.0, 1.0), p(2.0, 1.0)],
        ]);
        assert_mentions(
            &message(&d),
            &["loop 1 (hole 1)", "2 node(s)", "at least 3", "(1, 1)"],
        );
    }

    #[test]
    fn zero_length_edge() {
        let mut pts = square(p(0.0, 0.0), 4.0, 2);
        pts.insert(3, pts[2]);
        let d = domain(vec![pts]);
        assert_mentions(
            &message(&d),
            &[
                "loop 0",
                "edge 2",
                "zero length",
                "points 2 and 3",
                "(4, 0)",
            ],
        );
        // The wrap-around edge too.
        let mut pts = square(p(0.0, 0.0), 4.0, 2);
        pts.push(pts[0]);
        assert_mentions(
            &message(&domain(vec![pts])),
            &["edge 8", "points 8 and 0", "(0, 0)"],
        );
    }

    #[test]
    fn duplicate_point_in_two_places() {
        // A figure touching itself at (2, 2): the point appears twice, not consecutively.
        let pts = vec![
            p(0.0, 0.0),
            p(2.0, 2.0),
            p(4.0, 0.0),
            p(4.0, 4.0),
            p(2.0, 2.0),
            p(0.0, 4.0),
        ];
        let d = domain(vec![pts]);
        assert_mentions(
            &message(&d),
            &["(2, 2)", "appears twice", "point 1", "point 4"],
        );
        // Across loops, and -0.0 equals 0.0.
        let d = domain(vec![
            square(p(0.0, 0.0), 4.0, 2),
            vec![p(1.0, 1.0), p(-0.0, 0.0), p(1.0, 2.0)],
        ]);
        assert_mentions(
            &message(&d),
            &[
                "(0, 0)",
                "loop 0 (outer loop) point 0",
                "loop 1 (hole 1) point",
            ],
        );
    }

    #[test]
    fn self_intersection_names_edges_and_point() {
        // Bow tie: edges 0 (0,0)-(2,2) and 2 (2,0)-(0,2) cross at (1,1).
        let pts = vec![p(0.0, 0.0), p(2.0, 2.0), p(2.0, 0.0), p(0.0, 2.0)];
        let d = Domain {
            name: "t".into(),
            region: "domain".into(),
            loops: vec![BoundaryLoop::new(pts, 0)],
            tags: vec!["outer".into()],
        };
        assert_mentions(
            &message(&d),
            &[
                "loop 0",
                "intersects itself",
                "edge 0",
                "edge 2",
                "at (1, 1)",
            ],
        );
    }

    #[test]
    fn fold_back_of_adjacent_edges() {
        // (0,0) -> (4,0) -> (2,0): the second edge runs back over the first.
        let pts = vec![p(0.0, 0.0), p(4.0, 0.0), p(2.0, 0.0), p(2.0, 3.0)];
        let msg = message(&domain(vec![pts]));
        assert_mentions(
            &msg,
            &[
                "folds back",
                "edge 1 (points 1-2: (4, 0) to (2, 0)) runs back over edge 0",
                "at (4, 0)",
            ],
        );
    }

    #[test]
    fn loops_crossing_or_touching() {
        let outer = square(p(0.0, 0.0), 10.0, 4);
        // Hole poking out through the right side.
        let msg = message(&domain(vec![outer.clone(), square(p(8.0, 4.0), 4.0, 1)]));
        assert_mentions(
            &msg,
            &[
                "loop 0 (outer loop) and loop 1 (hole 1) cross or touch",
                "at (10, ",
            ],
        );
        // Two holes overlapping.
        let msg = message(&domain(vec![
            outer.clone(),
            square(p(2.0, 2.0), 3.0, 1),
            square(p(4.0, 4.0), 3.0, 1),
        ]));
        assert_mentions(
            &msg,
            &["loop 1 (hole 1) and loop 2 (hole 2) cross or touch"],
        );
        // A hole touching the outer loop with a vertex on an outer edge.
        let msg = message(&domain(vec![
            outer,
            vec![p(10.0, 6.0), p(7.0, 7.0), p(7.0, 5.0)],
        ]));
        assert_mentions(&msg, &["cross or touch", "at (10, 6)"]);
    }

    #[test]
    fn hole_outside_and_enclosing() {
        let msg = message(&domain(vec![
            square(p(0.0, 0.0), 10.0, 2),
            square(p(20.0, 0.0), 2.0, 1),
        ]));
        assert_mentions(
            &msg,
            &[
                "loop 1 (hole 1) is not inside the outer loop",
                "outside",
                "(20, 2)",
            ],
        );
        let msg = message(&domain(vec![
            square(p(0.0, 0.0), 2.0, 1),
            square(p(-5.0, -5.0), 20.0, 1),
        ]));
        assert_mentions(&msg, &["loop 1", "encloses the outer loop"]);
    }

    #[test]
    fn nested_holes() {
        let d = domain(vec![
            square(p(0.0, 0.0), 10.0, 2),
            square(p(2.0, 2.0), 6.0, 1),
            square(p(4.0, 4.0), 2.0, 1),
        ]);
        assert_mentions(
            &message(&d),
            &[
                "loop 2 (hole 2) lies inside loop 1 (hole 1)",
                "nested",
                "(4, 6)",
            ],
        );
    }

    #[test]
    fn zero_area_loop() {
        let d = domain(vec![
            square(p(0.0, 0.0), 10.0, 2),
            vec![p(1.0, 1.0), p(3.0, 1.0), p(2.0, 1.0)],
        ]);
        assert_mentions(
            &message(&d),
            &["loop 1 (hole 1) has zero area", "3 points", "one line"],
        );
    }

    #[test]
    fn wrong_orientation_of_a_hand_made_domain() {
        let mut d = domain(vec![
            square(p(0.0, 0.0), 10.0, 2),
            square(p(2.0, 2.0), 2.0, 1),
        ]);
        d.loops[1].reverse();
        assert_mentions(&message(&d), &["loop 1 (hole 1) must be clockwise"]);
    }

    #[test]
    fn inconsistent_tags() {
        let mut d = domain(vec![square(p(0.0, 0.0), 10.0, 2)]);
        d.loops[0].edge_tags[5] = 9;
        assert_mentions(&message(&d), &["loop 0", "edge 5", "tag id 9"]);
        d.loops[0].edge_tags.pop();
        assert_mentions(&message(&d), &["8 points but 7 edge tags"]);
        d.loops.clear();
        assert_mentions(&message(&d), &["no boundary loop"]);
    }

    #[test]
    fn odd_count_lists_loops_and_total() {
        let d = domain(vec![
            square(p(0.0, 0.0), 10.0, 3),
            circle(p(5.0, 5.0), 2.0, 7),
        ]);
        assert_mentions(
            &message(&d),
            &[
                "odd number of boundary nodes: 19 in total",
                "loop 0 (outer loop): 12",
                "loop 1 (hole 1): 7",
                "does not exist",
                "Add one node",
            ],
        );
    }

    #[test]
    fn point_location_is_exact() {
        let sq = square(p(0.0, 0.0), 1.0, 1);
        assert_eq!(locate_point(p(0.5, 0.5), &sq), PointLocation::Inside);
        assert_eq!(locate_point(p(1.0, 0.5), &sq), PointLocation::OnBoundary);
        assert_eq!(locate_point(p(1.0, 1.0), &sq), PointLocation::OnBoundary);
        assert_eq!(
            locate_point(p(1.0 + f64::EPSILON, 0.5), &sq),
            PointLocation::Outside
        );
        assert_eq!(
            locate_point(p(1.0 - f64::EPSILON / 2.0, 0.5), &sq),
            PointLocation::Inside
        );
        let mut cw = sq.clone();
        cw.reverse();
        assert!(is_point_in_loop(p(0.25, 0.75), &cw));
        assert_eq!(loop_orientation(&sq), 1);
        assert_eq!(loop_orientation(&cw), -1);
    }

    #[test]
    fn points_inside_many_loops() {
        let a = square(p(0.0, 0.0), 2.0, 1);
        let b = square(p(1.0, 1.0), 2.0, 2); // overlaps a
        let c = square(p(10.0, 0.0), 1.0, 1);
        let q = [
            p(0.5, 0.5),
            p(1.5, 1.5),
            p(10.5, 0.5),
            p(2.0, 2.5),
            p(5.0, 5.0),
            p(2.0, 0.0),
        ];
        let pairs = points_inside_loops(&q, &[&a, &b, &c]);
        assert_eq!(pairs, vec![(0, 0), (1, 0), (1, 1), (2, 2), (3, 1)]);
    }

    #[test]
    fn batch_location_matches_single() {
        let star: Vec<Point> = (0..40)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / 40.0;
                let r = if i % 2 == 0 { 3.0 } else { 1.0 };
                p(r * t.cos(), r * t.sin())
            })
            .collect();
        let mut q: Vec<Point> = star.clone(); // on the boundary
        for i in 0..30 {
            for j in 0..30 {
                q.push(p(-3.5 + i as f64 * 0.25, -3.5 + j as f64 * 0.25));
            }
        }
        let batch = locate_points(&q, &star);
        for (k, &pt) in q.iter().enumerate() {
            assert_eq!(batch[k], locate_point(pt, &star), "{pt:?}");
        }
        assert!(batch.contains(&PointLocation::Inside) && batch.contains(&PointLocation::Outside));
    }

    /// Random polygons, some self-intersecting: validate reports a self-intersection exactly
    /// when an all-pairs check finds one (the grid never misses a pair).
    #[test]
    fn self_intersection_matches_all_pairs_check() {
        let mut rng = crate::testing::Rng::new(12345);
        let mut rnd = || rng.f64();
        let (mut crossing, mut simple) = (0, 0);
        for case in 0..300 {
            let n = 6 + (case % 7) * 9;
            // Star-shaped (simple) with occasional angular jitter that can fold it over.
            let jitter = if case % 3 == 0 { 0.0 } else { 0.9 };
            let pts: Vec<Point> = (0..n)
                .map(|i| {
                    let t = std::f64::consts::TAU * (i as f64 + jitter * (rnd() - 0.5) * 2.0)
                        / n as f64;
                    let r = 1.0 + 2.0 * rnd();
                    p(r * t.cos(), r * t.sin())
                })
                .collect();
            let brute = (0..n).any(|i| {
                (i + 2..n).any(|j| {
                    if i == 0 && j == n - 1 {
                        return false; // adjacent through the wrap-around
                    }
                    let (a, b, c, d) = (pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n]);
                    segments_intersect(a, b, c, d)
                }) || folds_back(pts[i], pts[(i + 1) % n], pts[(i + 2) % n])
            });
            let d = Domain {
                name: "r".into(),
                region: "domain".into(),
                loops: vec![BoundaryLoop::new(pts, 0)],
                tags: vec!["outer".into()],
            };
            let res = validate(&d);
            let says_crossing = matches!(&res, Err(Error::InvalidDomain(m)) if m.contains("intersects itself") || m.contains("folds back"));
            assert_eq!(says_crossing, brute, "case {case}: {res:?}");
            if brute {
                crossing += 1;
            } else {
                simple += 1;
            }
        }
        assert!(
            crossing > 30 && simple > 30,
            "{crossing} crossing, {simple} simple cases"
        );
    }

    #[test]
    fn large_boundary_is_fast() {
        // 1e6 nodes: outer circle and 99 holes. Loose bound for debug builds on a shared
        // machine; release is far faster (see the timing printed with --nocapture).
        let mut loops = vec![circle(p(0.0, 0.0), 100.0, 500_000)];
        for k in 0..100usize {
            let (i, j) = ((k % 10) as f64, (k / 10) as f64);
            loops.push(circle(p(-60.0 + 13.0 * i, -60.0 + 13.0 * j), 5.0, 5_000));
        }
        let d = domain(loops);
        let t = std::time::Instant::now();
        validate(&d).unwrap();
        let dt = t.elapsed();
        println!("validate 1e6 nodes: {dt:?}");
        assert!(dt.as_secs_f64() < 20.0, "validation took {dt:?}");
    }

    fn shared(name: &str) -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/domains")
            .join(name)
    }

    #[test]
    fn shared_domains_validate_except_odd() {
        let dir = shared("");
        let mut seen = 0;
        for entry in std::fs::read_dir(&dir).expect("shared/domains beside the checkout") {
            let path = entry.unwrap().path();
            if path.extension().and_then(|e| e.to_str()) != Some("json") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let d = crate::io::nodes_json::parse(&text, &path.display().to_string()).unwrap();
            let res = validate(&d);
            if path.file_stem().unwrap() == "odd" {
                let msg = match res {
                    Err(Error::InvalidDomain(m)) => m,
                    other => panic!("odd.json: expected the odd-count error, got {other:?}"),
                };
                assert_mentions(
                    &msg,
                    &[
                        "odd number of boundary nodes: 81 in total",
                        "loop 0 (outer loop): 81",
                    ],
                );
            } else {
                res.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            }
            seen += 1;
        }
        assert!(seen >= 11, "only {seen} domains found in {}", dir.display());
    }
}
