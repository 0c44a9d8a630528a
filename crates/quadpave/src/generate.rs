//! Step 3b: element generation (§2 step 3, Figure 2) and the single-element resolution of
//! intersections (§3.2.2, Figures 6 and 8).
//!
//! Every element is built on one front edge `i → j` as the quad `(i, j, R, L)`:
//! - `L` is the front node before `i` when `i` is an end node (edge state 1 at `i`), or a
//!   new node projected from `i` (state 0), or — when the projection lands near another
//!   part of the front — an existing front node there ("far");
//! - `R` likewise at `j`.
//!
//! A far node on the same loop splits it, on another loop merges the two: the merge or
//! split is done by this one element, as in the paper. The parity of the loops a split
//! would leave is computed first; an odd split is refused, so the alternative position is
//! taken and the better-quality element wins (Figures 8c/8d). Every candidate is checked
//! before it is applied: strictly convex, inside the front's sector at each corner, its new
//! edges crossing no front edge, no front node inside (exact predicates, grid-local).

use crate::classify::{EndState, NodeClass};
use crate::front::{EntryId, Front};
use crate::geom::{interior_angle, is_strictly_convex, Point};
use crate::intersect::{any_edge_near, edges_near, front_node_near_segment, quad_hits_front};
use crate::mesh::{Mesh, NodeId};
use crate::quality::quad_angles;
use crate::size;

/// One corner of a candidate element opposite the paving edge.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Corner {
    /// The neighbouring front node (`prev(i)` for L, `next(j)` for R).
    Adjacent,
    /// A new node at this position.
    New(Point),
    /// An existing node of another part of the front (this entry owns the sector used).
    Far(EntryId),
}

/// A candidate element on edge `e`.
#[derive(Copy, Clone, Debug)]
pub struct Candidate {
    pub e: EntryId,
    pub left: Corner,
    pub right: Corner,
    /// Lower is better.
    pub score: f64,
}

/// Hard lower bound on element angles (degrees); anything worse is refused outright.
const MIN_ANGLE_DEG: f64 = 8.0;

/// Element sizes (the larger of the paving edge and the L0 at that end, at most the size cap
/// of [`best_candidate`]) within which a far corner is free; beyond, an element's score grows
/// by [`FAN_PENALTY`] per extra reach.
/// (Unbounded, the meeting zones of `scale_1e4`, three_circles and complex grew fans of
/// quads with sides up to ten boundary edges long.)
const FAR_REACH: f64 = 2.0;
const FAN_PENALTY: f64 = 0.5;

/// Tuning of element generation.
#[derive(Copy, Clone, Debug)]
pub struct GenParams {
    /// Row-height multiplier (1 keeps the boundary size; > 1 grows elements inward).
    pub growth: f64,
}

impl Default for GenParams {
    fn default() -> Self {
        GenParams { growth: 1.0 }
    }
}

/// Position of a new node projected from entry `x` (an end of the paving edge), `left`
/// telling whether `x` is the left end (`i`) or the right end (`j`); `l` is the edge's
/// reference length L of eq. (1) ([`size::reference_l`], the same for both ends). A side
/// node deep in a paved row goes along its row's averaged normal by its row's averaged L0
/// ([`row_average`]) instead of its own bisector and edges. `cap` bounds the projection's
/// length, which it is given as (`f64::INFINITY`: none).
pub fn project(
    front: &Front,
    mesh: &Mesh,
    l: Option<f64>,
    x: EntryId,
    left: bool,
    params: &GenParams,
    cap: f64,
) -> Point {
    let alpha = front.angle(mesh, x);
    let class = NodeClass::of_angle(alpha);
    let k = class.divisions().max(2) as f64;
    let theta = alpha / k;
    let px = mesh.pos(front.node(x));
    let averaged = match class {
        NodeClass::Side => row_average(front, mesh, x),
        _ => None,
    };
    let (dir, l0) = averaged.unwrap_or_else(|| {
        // Direction along the paving edge, away from x, rotated into the region:
        // counter-clockwise from i→j at the left end, clockwise from j→i at the right end.
        let other = if left { front.next(x) } else { front.prev(x) };
        let u = (mesh.pos(front.node(other)) - px).normalized();
        (
            u.rotated(if left { theta } else { -theta }.sin_cos()),
            size::reference_l0(front, mesh, x),
        )
    });
    let mut h = size::combine(l, l0) * params.growth;
    if h > cap {
        h = cap;
    }
    let dist = if theta < std::f64::consts::FRAC_PI_2 {
        h / theta.sin().max(0.5)
    } else {
        h
    };
    px + dir * dist
}

/// Nodes on each side of a row node whose tangents and edges its projection averages.
const ROW_WINDOW: usize = 8;
/// Rows from which projections are averaged along the row ([`row_average`]). The first rows
/// keep the paper's local rule, which follows the boundary's grading node by node; a ripple
/// from rounding needs far more rows than this to grow visible. (Averaging from the first
/// row on moved the paper domains' QEAS<0.1 by −6 to +4.5 points, depending on the window.)
const FIRST_AVERAGED_ROW: u32 = 8;

/// Whether the front runs on nearly straight from edge vector `u` to the next one `v`, of
/// lengths `lu` and `lv` (turning by less than 45°: a side node, without an arctangent).
#[inline]
fn runs_on(u: Point, v: Point, lu: f64, lv: f64) -> bool {
    u.dot(v) > std::f64::consts::FRAC_1_SQRT_2 * lu * lv
}

/// The positions of the row of `x` beyond it in one direction (`forward`: along the loop),
/// `out[0]` being `x` itself; returns how many were found (up to `ROW_WINDOW + 1`). Where
/// the next row has already been built beside `x`, the front there runs along the new
/// row's nodes: each stands for the node it was projected from.
fn row_beyond(
    front: &Front,
    mesh: &Mesh,
    x: EntryId,
    forward: bool,
    out: &mut [Point; ROW_WINDOW + 2],
) -> usize {
    let row = front.row(x);
    out[0] = mesh.pos(front.node(x));
    let (mut e, mut last, mut n) = (x, front.node(x), 0);
    for _ in 0..2 * ROW_WINDOW + 4 {
        e = if forward {
            front.next(e)
        } else {
            front.prev(e)
        };
        if e == x {
            break;
        }
        let node = if front.row(e) == row {
            front.node(e)
        } else if front.row(e) == row + 1 {
            match front.parent(front.node(e)) {
                Some(p) => p,
                None => break,
            }
        } else {
            break;
        };
        if node == last {
            continue;
        }
        n += 1;
        out[n] = mesh.pos(node);
        last = node;
        if n == ROW_WINDOW + 1 {
            break;
        }
    }
    n
}

/// For a side node `x` deep in a paved row (from [`FIRST_AVERAGED_ROW`] on): the inward
/// unit normal and the reference length L0, each averaged over the nodes of its row around
/// it with triangular weights (up to [`ROW_WINDOW`] on each side, the same number on both,
/// as far as the row runs on straight with even spacing).
///
/// Why: projecting along the node's own bisector by the mean of its own two edges is
/// unstable from row to row. A node whose neighbours are pulled apart goes further out, a
/// node whose neighbours sit at different heights goes sideways, and together they double a
/// four-node ripple every row: rounding becomes a broken row after about 40 rows. The
/// averages leave smooth rows as they are and damp short ripples.
fn row_average(front: &Front, mesh: &Mesh, x: EntryId) -> Option<(Point, f64)> {
    if front.row(x) < FIRST_AVERAGED_ROW {
        return None;
    }
    let mut back = [Point::default(); ROW_WINDOW + 2];
    let mut ahead = [Point::default(); ROW_WINDOW + 2];
    let nb = row_beyond(front, mesh, x, false, &mut back);
    let na = row_beyond(front, mesh, x, true, &mut ahead);
    if nb < 3 || na < 3 {
        return None;
    }
    // lb[k], la[k]: the length of the row's k-th edge out from x, back and ahead (each
    // worked out once, where it is first needed: the tests and the averages share them).
    let (mut lb, mut la) = ([0.0; ROW_WINDOW + 2], [0.0; ROW_WINDOW + 2]);
    lb[0] = back[0].dist(back[1]);
    la[0] = ahead[0].dist(ahead[1]);
    let gap = 0.5 * (lb[0] + la[0]);
    let even = |g: f64| g < 1.5 * gap && 1.5 * g > gap;
    // reach: nodes on each side that run on straight, evenly spaced, with a node beyond.
    let mut reach = 0;
    while reach < ROW_WINDOW && reach + 2 <= nb.min(na) {
        let s = reach + 1;
        lb[s] = back[s].dist(back[s + 1]);
        la[s] = ahead[s].dist(ahead[s + 1]);
        if !runs_on(
            back[s] - back[s + 1],
            back[s - 1] - back[s],
            lb[s],
            lb[s - 1],
        ) || !runs_on(
            ahead[s] - ahead[s - 1],
            ahead[s + 1] - ahead[s],
            la[s - 1],
            la[s],
        ) || !even(lb[s])
            || !even(la[s])
        {
            break;
        }
        reach = s;
    }
    if reach < 2 {
        return None;
    }
    // Node j (−reach..=reach) has weight reach + 1 − |j|, tangent p(j+1) − p(j−1) and L0
    // the mean of its edges, summed from j = −reach up. The nodes back and ahead are read
    // on either side of x, so that the sums run without a branch per node.
    let (mut tangent, mut len) = (Point::default(), 0.0);
    let mut add = |w: usize, before: Point, after: Point, l0: f64, l1: f64| {
        let w = w as f64;
        tangent = tangent + (after - before) * w;
        len += w * 0.5 * (l0 + l1);
    };
    // j = −k: p(j+1) = back[k − 1], p(j−1) = back[k + 1]; its edges lb[k] and lb[k − 1].
    for k in (1..=reach).rev() {
        add(reach + 1 - k, back[k + 1], back[k - 1], lb[k], lb[k - 1]);
    }
    add(reach + 1, back[1], ahead[1], lb[0], la[0]);
    for k in 1..=reach {
        add(reach + 1 - k, ahead[k - 1], ahead[k + 1], la[k - 1], la[k]);
    }
    // The weights sum to (reach + 1)², exactly as the float sum of small integers did.
    let wsum = ((reach + 1) * (reach + 1)) as f64;
    let normal = tangent.perp().normalized();
    Some((normal, len / wsum)).filter(|(n, _)| n.norm() > 0.5)
}

/// Preferred state at entry `x` with the optimized closure of §3.1.3: an end node of
/// 100°–135° is closed directly unless that would make the next paving edge 0-0.
fn preferred_state(front: &Front, mesh: &Mesh, x: EntryId, left: bool, far_new: Point) -> EndState {
    let alpha = front.angle(mesh, x);
    let st = EndState::of_angle(alpha);
    let deg = alpha.to_degrees();
    if st == EndState::Closed && deg >= 100.0 {
        // Closing at x makes its neighbour n the new front node, joined to the new node
        // on the other side: look at the two angles of that next edge.
        let n = if left { front.prev(x) } else { front.next(x) };
        let nn = if left { front.prev(n) } else { front.next(n) };
        let (pn, pnn) = (mesh.pos(front.node(n)), mesh.pos(front.node(nn)));
        let (a_n, a_new) = if left {
            (
                interior_angle(pnn, pn, far_new),
                interior_angle(pn, far_new, mesh.pos(front.node(front.next(x)))),
            )
        } else {
            (
                interior_angle(far_new, pn, pnn),
                interior_angle(mesh.pos(front.node(front.prev(x))), far_new, pn),
            )
        };
        let open = |a: f64| NodeClass::of_angle(a) != NodeClass::End;
        if open(a_n) && open(a_new) {
            return EndState::Open;
        }
    }
    st
}

/// Everything needed to check and score candidates of one edge.
struct Ctx {
    ei: EntryId,
    ej: EntryId,
    pi: EntryId,
    nj: EntryId,
    p_i: Point,
    p_j: Point,
}

impl Ctx {
    /// The paving edge `e` (from `i` to `j = next(i)`) and its neighbours.
    fn of(front: &Front, mesh: &Mesh, e: EntryId) -> Self {
        let ej = front.next(e);
        Ctx {
            ei: e,
            ej,
            pi: front.prev(e),
            nj: front.next(ej),
            p_i: mesh.pos(front.node(e)),
            p_j: mesh.pos(front.node(ej)),
        }
    }
}

fn corner_pos(front: &Front, mesh: &Mesh, c: &Ctx, corner: Corner, left: bool) -> Point {
    match corner {
        Corner::Adjacent => mesh.pos(front.node(if left { c.pi } else { c.nj })),
        Corner::New(p) => p,
        Corner::Far(f) => mesh.pos(front.node(f)),
    }
}

fn corner_node(front: &Front, c: &Ctx, corner: Corner, left: bool) -> Option<NodeId> {
    match corner {
        Corner::Adjacent => Some(front.node(if left { c.pi } else { c.nj })),
        Corner::New(_) => None,
        Corner::Far(f) => Some(front.node(f)),
    }
}

/// Counter-clockwise angle from direction `a` to direction `b`, in [0, 2π).
#[inline]
fn ccw(a: Point, b: Point) -> f64 {
    let t = a.cross(b).atan2(a.dot(b));
    if t < 0.0 {
        t + std::f64::consts::TAU
    } else {
        t
    }
}

/// Whether the angle from direction `a` counter-clockwise to `b` is under 135° and the one
/// from `c` to `d` over it, each by a clear margin (the signs of sin ± cos, as in
/// [`NodeClass::at`]): then `ccw(a, b)` is below the angle from `c` to `d` as [`ccw`] or
/// [`interior_angle`] computes it, both arctangents being within rounding of their angles.
/// Decides most sector tests without an arctangent (a row's corner is near 90°, the front's
/// angle there near 180°).
#[inline]
fn clearly_below(a: Point, b: Point, c: Point, d: Point) -> bool {
    let (s1, c1) = (a.cross(b), a.dot(b));
    let (s2, c2) = (c.cross(d), c.dot(d));
    // Under 135°: sin > 0 and cos + sin > 0. Over: sin ≤ 0 (180° to 360°) or cos + sin < 0.
    s1 > 0.0 && c1 + s1 > 1e-9 * (s1 + c1.abs()) && (s2 <= 0.0 || c2 + s2 < -1e-9 * (s2 + c2.abs()))
}

/// Whether the quad corner at a far entry `f` (sector from direction `first` CCW to `second`)
/// fits in `f`'s front sector.
fn fits_sector(front: &Front, mesh: &Mesh, f: EntryId, first: Point, second: Point) -> bool {
    let m = mesh.pos(front.node(f));
    let start = mesh.pos(front.node(front.next(f))) - m;
    let wedge = front.angle(mesh, f);
    let a1 = ccw(start, first - m);
    let a2 = ccw(start, second - m);
    let eps = 1e-12;
    (a1 <= eps || a1 < a2) && a2 <= wedge + eps && a1 < wedge
}

/// Check a candidate; returns its score (lower is better) or `None` when invalid, or when
/// `cannot_win` says of the quad's QEAS (a lower bound of the score: the rest only adds
/// penalties) that the caller would not take it. The bound is checked before the front
/// queries, which are most of the cost.
fn evaluate(
    front: &mut Front,
    mesh: &Mesh,
    c: &Ctx,
    left: Corner,
    right: Corner,
    h: f64,
    cannot_win: impl Fn(f64) -> bool,
) -> Option<f64> {
    let pl = corner_pos(front, mesh, c, left, true);
    let pr = corner_pos(front, mesh, c, right, false);
    let nl = corner_node(front, c, left, true);
    let nr = corner_node(front, c, right, false);
    let ni = front.node(c.ei);
    let nj = front.node(c.ej);
    // Four distinct nodes.
    if let (Some(a), Some(b)) = (nl, nr) {
        if a == b {
            return None;
        }
    }
    for n in [nl, nr].into_iter().flatten() {
        if n == ni || n == nj {
            return None;
        }
    }
    let quad = [c.p_i, c.p_j, pr, pl];
    if !is_strictly_convex(&quad) {
        return None;
    }
    let q = quad_angles(quad);
    if q.min_angle < MIN_ANGLE_DEG || cannot_win(q.qeas) {
        return None;
    }
    // A nearly flat corner at a boundary node stays flat: the node never moves.
    if q.max_angle > crate::geom::MAX_BOUNDARY_CORNER_DEG {
        let nodes = [Some(ni), Some(nj), nr, nl];
        let flat_fixed = (0..4).any(|k| {
            nodes[k].is_some_and(|n| mesh.is_fixed(n))
                && crate::geom::too_flat_for_boundary(quad[(k + 3) % 4], quad[k], quad[(k + 1) % 4])
        });
        if flat_fixed {
            return None;
        }
    }
    // Sectors at i and j: the element must not reach past the front's neighbours.
    // (The front's angle at i runs from i → j to i → prev(i), at j from j → next(j) to
    // j → i.)
    if !matches!(left, Corner::Adjacent) {
        let (along, corner) = (c.p_j - c.p_i, pl - c.p_i);
        let prev = mesh.pos(front.node(c.pi)) - c.p_i;
        if !clearly_below(along, corner, along, prev)
            && ccw(along, corner) >= front.angle(mesh, c.ei)
        {
            return None;
        }
    }
    if !matches!(right, Corner::Adjacent) {
        let (corner, back) = (pr - c.p_j, c.p_i - c.p_j);
        let next = mesh.pos(front.node(c.nj)) - c.p_j;
        if !clearly_below(corner, back, next, back) && ccw(corner, back) >= front.angle(mesh, c.ej)
        {
            return None;
        }
    }
    let far_pair =
        matches!((left, right), (Corner::Far(fl), Corner::Far(fr)) if front.next(fr) == fl);
    if let Corner::Far(f) = right {
        if !fits_sector(front, mesh, f, pl, c.p_j) {
            return None;
        }
    }
    if let Corner::Far(f) = left {
        if !fits_sector(front, mesh, f, c.p_i, pr) {
            return None;
        }
    }
    // New edges must not touch the front, nor front nodes lie in the element.
    let corners = [Some(ni), Some(nj), nr, nl];
    let new_sides = [
        false,
        !matches!(right, Corner::Adjacent),
        !far_pair,
        !matches!(left, Corner::Adjacent),
    ];
    if quad_hits_front(front, mesh, &quad, &corners, new_sides) {
        return None;
    }
    // An edge to a far node that grazes other front nodes would cut off a sliver loop no
    // element can ever fill (nearly collinear nodes along a straight row).
    let new_edges = [
        (!matches!(left, Corner::Adjacent), pl, c.p_i),
        (!far_pair, pr, pl),
        (!matches!(right, Corner::Adjacent), c.p_j, pr),
    ];
    let far = matches!(left, Corner::Far(_)) || matches!(right, Corner::Far(_));
    if far
        && new_edges.iter().any(|&(new, a, b)| {
            let tol = (0.1 * h).min(0.1 * a.dist(b));
            new && front_node_near_segment(front, mesh, a, b, &corners, tol)
        })
    {
        return None;
    }
    if !leaves_closable_four(front, mesh, c, left, right) {
        return None;
    }
    // A far corner on the same loop splits it: both parts must stay even.
    if !split_parity_ok(front, mesh, c, left, right) {
        return None;
    }
    let mut score = q.qeas;
    // A new node crowding another part of the front makes slivers later: prefer joining
    // the front there (the far candidates) when the gap is under a third of the size.
    for (corner, p) in [(left, pl), (right, pr)] {
        if let Corner::New(_) = corner {
            let ours = |n: NodeId| n == ni || n == nj || Some(n) == nl || Some(n) == nr;
            if any_edge_near(front, mesh, p, 0.35 * h, |u, v| !ours(u) && !ours(v)) {
                score += 0.6;
            }
        }
    }
    Some(score)
}

/// An end element (both corners adjacent) on a 6-loop leaves a 4-loop of existing nodes:
/// it must be closable, or the element only moves the dead end along.
fn leaves_closable_four(front: &Front, mesh: &Mesh, c: &Ctx, left: Corner, right: Corner) -> bool {
    if !(left == Corner::Adjacent && right == Corner::Adjacent)
        || front.loop_len(front.loop_of(c.ei)) != 6
    {
        return true;
    }
    let rest = [c.pi, c.nj, front.next(c.nj), front.prev(c.pi)];
    let pts: Vec<Point> = rest.iter().map(|&x| mesh.pos(front.node(x))).collect();
    let nodes: Vec<Option<NodeId>> = rest.iter().map(|&x| Some(front.node(x))).collect();
    crate::closure::four_loop_closable(mesh, &pts, &nodes)
}

/// The loop parity rule for splits (§3.2.2): every face the split leaves must have an even
/// number of front edges (its loop plus the odd holes inside it).
///
/// One of the new loops, `part`, is made of existing entries only: the path `a → … → b`
/// of the old loop, closed by the element. Only the shorter side of the old loop is
/// walked: when `part` is the longer one, its orientation is the old loop's running area
/// minus the other side's (decided only when the difference clears both that bound and the
/// rounding of summing `part` itself, so the decision is the walk's), walked only when that
/// is too close to call; and a hole is inside it when it is inside exactly one of the old
/// loop ([`Front::point_in_loop`], from the grid) and the other side (the ray-crossing
/// parity adds up, the closing chord counting in both).
fn split_parity_ok(front: &mut Front, mesh: &Mesh, c: &Ctx, left: Corner, right: Corner) -> bool {
    let lp = front.loop_of(c.ei);
    // `first`: the entry `part`'s polygon starts at (its closing node for the right case).
    let (a, b, first) = match (left, right) {
        // Loop through fl after: fl → … → ei → fl.
        (Corner::Far(fl), Corner::Far(_)) => (fl, c.ei, fl),
        // Loop through f after: f → ej → … → prev(f) → f.
        (_, Corner::Far(f)) => (c.ej, f, f),
        // Loop through the new copy of f: copy → next(f) → … → ei → copy.
        (Corner::Far(f), _) => (f, c.ei, f),
        _ => return true,
    };
    if front.loop_of(a) != lp || front.loop_of(b) != lp {
        return true;
    }
    let n = front.loop_len(lp);
    let k = front.steps_between(a, b) + 1;
    if k < 2 {
        return false;
    }
    let points = |front: &Front| {
        let mut pts = front.path_points(mesh, a, b);
        if first == b {
            pts.rotate_right(1);
        }
        pts
    };
    let mut part: Option<Vec<Point>> = None;
    // The other side b → … → a has n + 2 - k entries.
    const WALK_BELOW: usize = 64;
    let by_rest = if k <= WALK_BELOW || k <= n + 2 - k {
        None
    } else {
        front.path_positive_by_rest(mesh, a, b, k)
    };
    let positive = match by_rest {
        Some(p) => p,
        None => crate::geom::signed_area(part.insert(points(front))) > 0.0,
    };
    // A split-off loop bounds its region on the left: a clockwise one would enclose
    // nothing of the unmeshed region (the element reached outside it).
    if !positive {
        return false;
    }
    // A 4- or 6-loop of boundary nodes that its templates cannot close without a flat or
    // reflex corner must not be cut off.
    if k == 4 || k == 6 {
        let pts = part.get_or_insert_with(|| points(front));
        let mut nodes: Vec<Option<NodeId>> = front.path_nodes(a, b).into_iter().map(Some).collect();
        if first == b {
            nodes.rotate_right(1);
        }
        if !crate::closure::small_loop_closable(mesh, pts, &nodes) {
            return false;
        }
    }
    if !other_side_closable(front, mesh, c, left, right, k) {
        return false;
    }
    let odd_inside = if !front.has_odd_holes_besides(mesh, lp) {
        0
    } else if let Some(pts) = &part {
        front.odd_holes_inside(mesh, lp, pts)
    } else {
        let rest = front.path_points(mesh, b, a);
        let holes: Vec<Point> = front.odd_hole_points(mesh, lp).collect();
        holes
            .into_iter()
            .filter(|&p| {
                crate::geom::point_in_polygon(p, &rest) != front.point_in_loop(mesh, lp, p)
            })
            .count()
    };
    (k + odd_inside) % 2 == 0
}

/// The loop on the other side of a split, when it has four entries all made of existing
/// nodes, must be closable too.
fn other_side_closable(
    front: &Front,
    mesh: &Mesh,
    c: &Ctx,
    left: Corner,
    right: Corner,
    k: usize,
) -> bool {
    let old = front.loop_len(front.loop_of(c.ei));
    let (total, walk) = match (left, right) {
        (Corner::Far(_), Corner::Far(fr)) => (old, Some((fr, c.ej, front.prev(fr)))),
        (l, Corner::Far(f)) => {
            let adj = matches!(l, Corner::Adjacent);
            (
                old + 1 + !adj as usize - adj as usize,
                adj.then(|| (f, front.next(f), c.pi)),
            )
        }
        (Corner::Far(f), r) => {
            let adj = matches!(r, Corner::Adjacent);
            (
                old + 1 + !adj as usize - adj as usize,
                adj.then(|| (f, c.nj, front.prev(f))),
            )
        }
        _ => return true,
    };
    if total < k || (total - k != 4 && total - k != 6) {
        return true;
    }
    let Some((first, from, to)) = walk else {
        return true; // holds a new node, which the smoother may move
    };
    let mut nodes = vec![front.node(first)];
    nodes.extend(front.path_nodes(from, to));
    if nodes.len() != total - k {
        return true;
    }
    let pts: Vec<Point> = nodes.iter().map(|&n| mesh.pos(n)).collect();
    let nodes: Vec<Option<NodeId>> = nodes.into_iter().map(Some).collect();
    crate::closure::small_loop_closable(mesh, &pts, &nodes)
}

/// A bridging element for a stuck hole loop (§3.2.2, Figure 8b): the best single quad
/// joining edge `e` of one loop to an opposing edge of another loop, searched in widening
/// circles. Merging loops always keeps the parity.
pub fn bridge_candidate(
    front: &mut Front,
    mesh: &Mesh,
    e: EntryId,
    max_radius: f64,
) -> Option<Candidate> {
    let c = Ctx::of(front, mesh, e);
    let lp = front.loop_of(e);
    let len = c.p_i.dist(c.p_j);
    let mid = c.p_i.lerp(c.p_j, 0.5);
    let mut near = Vec::new();
    let mut r = 2.0 * len;
    while r <= 2.0 * max_radius {
        edges_near(front, mesh, mid, r, &mut near);
        let others: Vec<EntryId> = near
            .iter()
            .map(|&(x, _)| x)
            .filter(|&x| front.loop_of(x) != lp)
            .collect();
        let mut best: Option<Candidate> = None;
        for fr in others {
            let fl = front.next(fr);
            let score = evaluate(
                front,
                mesh,
                &c,
                Corner::Far(fl),
                Corner::Far(fr),
                len,
                |_| false,
            );
            if let Some(s) = score {
                if best.is_none_or(|b| s < b.score) {
                    best = Some(Candidate {
                        e,
                        left: Corner::Far(fl),
                        right: Corner::Far(fr),
                        score: s,
                    });
                }
            }
        }
        if best.is_some() {
            return best;
        }
        r *= 2.0;
    }
    None
}

#[cfg(test)]
thread_local! {
    /// Set by tests to evaluate every candidate of [`best_candidate`] in full.
    static EXHAUSTIVE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether [`best_candidate`] must evaluate every candidate in full (tests of its bound).
#[inline]
fn exhaustive() -> bool {
    #[cfg(test)]
    return EXHAUSTIVE.with(|e| e.get());
    #[cfg(not(test))]
    false
}

/// Find the best element for edge `e`, or `None` when no valid element exists there now.
/// `size_cap` gives the largest element size the domain's sizes allow at the edge (the size
/// field, 1.5× for the ratio rule; `f64::INFINITY`: none): a far corner's free reach is
/// measured by it as well as by the edges around, and so is a projection beside the side
/// of an earlier element that reached a far corner. It is asked only where one of them
/// needs it.
pub fn best_candidate(
    front: &mut Front,
    mesh: &Mesh,
    e: EntryId,
    params: &GenParams,
    size_cap: impl Fn() -> f64,
) -> Option<Candidate> {
    let c = Ctx::of(front, mesh, e);
    let (ei, ej) = (c.ei, c.ej);
    let l = size::reference_l(front, mesh, e);
    // Asked at most once, and only where needed.
    let known = std::cell::OnceCell::new();
    let size_cap = || *known.get_or_init(&size_cap);
    // Beside the side of an element that reached a far corner (as long as the gap it
    // spanned) and longer than the size field allows, L0 and eq. (1)'s L measure that
    // side: a new node projected by them lands across the opposing front, and the next
    // element reaches further still (fronts meeting at an acute angle zipped up with ever
    // longer blades). There the projection is capped by the size field, or by the other
    // edge there, 1.5× as the ratio rule allows, where the rows run larger than the field.
    let cap_at = |x: EntryId| {
        let sides = [front.prev(x), x];
        if !sides.iter().any(|&s| front.is_far_side(s)) {
            return f64::INFINITY;
        }
        let len = sides.map(|s| front.edge_len(mesh, s));
        let far = [0, 1].map(|k| {
            front.is_far_side(sides[k]) && len[k] > FAR_REACH * len[1 - k] && len[k] > size_cap()
        });
        match far {
            [false, false] => f64::INFINITY,
            [true, true] => size_cap(),
            _ => size_cap().max(size::RATIO_LIMIT * len[usize::from(far[0])]),
        }
    };
    let (cap_l, cap_r) = (cap_at(ei), cap_at(ej));
    let new_l = project(front, mesh, l, ei, true, params, cap_l);
    let new_r = project(front, mesh, l, ej, false, params, cap_r);
    let h = 0.5 * (new_l.dist(c.p_i) + new_r.dist(c.p_j));
    let want_l = preferred_state(front, mesh, ei, true, new_r);
    let want_r = preferred_state(front, mesh, ej, false, new_l);
    let pref_l = if want_l == EndState::Closed {
        Corner::Adjacent
    } else {
        Corner::New(new_l)
    };
    let pref_r = if want_r == EndState::Closed {
        Corner::Adjacent
    } else {
        Corner::New(new_r)
    };
    let preferred = evaluate(front, mesh, &c, pref_l, pref_r, h, |_| false);
    if let Some(s) = preferred {
        if s < 0.55 {
            return Some(Candidate {
                e,
                left: pref_l,
                right: pref_r,
                score: s,
            });
        }
    }
    // Alternatives: every combination of adjacent / new / far corners.
    let skip = [
        front.node(ei),
        front.node(ej),
        front.node(c.pi),
        front.node(c.nj),
    ];
    let mut near_edges = Vec::new();
    let mut near: Vec<(f64, EntryId)> = Vec::new();
    let mut far = [[ei; FAR_CORNERS]; 2];
    let mut n_far = [0; 2];
    for (side, p) in [new_l, new_r].into_iter().enumerate() {
        // Far corners: the ends of front edges passing near the projected node, nearest
        // first (each distance worked out once, not at every comparison of the sort).
        edges_near(front, mesh, p, 0.9 * h, &mut near_edges);
        near.clear();
        for &(x, _) in &near_edges {
            for y in [x, front.next(x)] {
                if !skip.contains(&front.node(y)) && !near.iter().any(|&(_, z)| z == y) {
                    near.push((mesh.pos(front.node(y)).dist(p), y));
                }
            }
        }
        let order = |e: EntryId| front.serial(e);
        near.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(order(a.1).cmp(&order(b.1))));
        n_far[side] = near.len().min(FAR_CORNERS);
        for (slot, &(_, y)) in far[side].iter_mut().zip(&near) {
            *slot = y;
        }
    }
    let (far_l, far_r) = (&far[0][..n_far[0]], &far[1][..n_far[1]]);
    let mut best: Option<Candidate> = None;
    // A far corner more than FAR_REACH element sizes from its end makes a fan blade: its
    // long side becomes the next element's edge, feeds eq. (1)'s L and reaches further
    // still. Such corners stay allowed (they may be the only way to resolve a crossing)
    // but pay for their reach.
    // The sizes are capped by the size field: once a blade is made, the front's edges near
    // it are its long sides, and measured by them the next blade would be free.
    let edge = c.p_i.dist(c.p_j);
    let size_cap = size_cap();
    let reach_l = FAR_REACH * edge.max(size::reference_l0(front, mesh, ei)).min(size_cap);
    let reach_r = FAR_REACH * edge.max(size::reference_l0(front, mesh, ej)).min(size_cap);
    let fan = |front: &Front, corner: Corner, base: Point, reach: f64| match corner {
        Corner::Far(f) => FAN_PENALTY * (mesh.pos(front.node(f)).dist(base) / reach - 1.0).max(0.0),
        _ => 0.0,
    };
    let mut consider = |l: Corner, r: Corner, front: &mut Front, extra: f64| {
        let (fan_l, fan_r) = (fan(front, l, c.p_i, reach_l), fan(front, r, c.p_j, reach_r));
        // The preferred pair was evaluated already (evaluation has no effect on the front).
        let score = if (l, r) == (pref_l, pref_r) {
            preferred
        } else {
            // Taken below only if it beats `best`: a QEAS that cannot, summed the same way
            // (rounding is monotone and the score is at least the QEAS), is not pursued.
            let best = best.map(|b| b.score).filter(|_| !exhaustive());
            evaluate(front, mesh, &c, l, r, h, |qeas| {
                best.is_some_and(|b| qeas + extra + fan_l + fan_r >= b)
            })
        };
        if let Some(s) = score {
            let s = s + extra + fan_l + fan_r;
            if best.is_none_or(|b| s < b.score) {
                best = Some(Candidate {
                    e,
                    left: l,
                    right: r,
                    score: s,
                });
            }
        }
    };
    for l in corner_choices(new_l, far_l) {
        for r in corner_choices(new_r, far_r) {
            if matches!((l, r), (Corner::Far(_), Corner::Far(_))) {
                continue;
            }
            let pref = (l == pref_l) as u8 + (r == pref_r) as u8;
            consider(l, r, front, 0.1 * (2 - pref) as f64);
        }
    }
    // Figure 8b: the element spans to an opposing front edge fr → fl.
    for &fr in far_r {
        let fl = front.next(fr);
        consider(Corner::Far(fl), Corner::Far(fr), front, 0.0);
    }
    for &fl in far_l {
        let fr = front.prev(fl);
        consider(Corner::Far(fl), Corner::Far(fr), front, 0.0);
    }
    best
}

/// Far corners tried on each side of an element.
const FAR_CORNERS: usize = 6;

/// A side's corners to try: the adjacent front node, a new node at `new`, the far ones.
fn corner_choices(new: Point, far: &[EntryId]) -> impl Iterator<Item = Corner> + '_ {
    [Corner::Adjacent, Corner::New(new)]
        .into_iter()
        .chain(far.iter().map(|&f| Corner::Far(f)))
}

/// Apply a candidate: create its nodes and quad and update the front (splitting or merging
/// loops as needed). Puts in `touched` (a buffer the caller reuses) the live entries whose
/// angle or edge changed, to re-queue.
pub fn apply(front: &mut Front, mesh: &mut Mesh, cand: &Candidate, touched: &mut Vec<EntryId>) {
    let ei = cand.e;
    let ej = front.next(ei);
    let pi = front.prev(ei);
    let nj = front.next(ej);
    let lp = front.loop_of(ei);
    let row = front.row(ei).max(front.row(ej)) + 1;
    let old_len = front.loop_len(lp);
    let node_l = match cand.left {
        Corner::Adjacent => front.node(pi),
        Corner::New(p) => mesh.add_node(p),
        Corner::Far(f) => front.node(f),
    };
    let node_r = match cand.right {
        Corner::Adjacent => front.node(nj),
        Corner::New(p) => mesh.add_node(p),
        Corner::Far(f) => front.node(f),
    };
    mesh.add_quad([front.node(ei), front.node(ej), node_r, node_l]);
    if let Corner::New(_) = cand.left {
        front.set_parent(node_l, front.node(ei));
    }
    if let Corner::New(_) = cand.right {
        front.set_parent(node_r, front.node(ej));
    }

    // Size record of §3.1.2: the new element's edge lengths go to this loop.
    front.add_size(lp, mesh.pos(node_l).dist(mesh.pos(node_r)));

    touched.clear();
    touched.extend([pi, ei, ej, nj]);
    match (cand.left, cand.right) {
        (Corner::Far(fl), Corner::Far(fr)) => {
            let other = front.loop_of(fl);
            let len_a = if other == lp {
                front.steps_between(fl, ei) + 1
            } else {
                0
            };
            front.link(mesh, ei, fl);
            front.link(mesh, fr, ej);
            front.set_far_side(ei);
            front.set_far_side(fr);
            touched.extend([fl, fr]);
            if other == lp {
                front.resolve_split(lp, fl, fr, len_a, old_len);
            } else {
                let total = old_len + front.loop_len(other);
                front.resolve_merge(lp, other, total);
            }
        }
        (l, Corner::Far(f)) => {
            let other = front.loop_of(f);
            let len_b = if other == lp {
                front.steps_between(ej, f) + 1
            } else {
                0
            };
            let nf = front.next(f);
            let copy = front.new_entry(node_r, lp, front.row(f));
            let start = match l {
                Corner::Adjacent => pi,
                _ => {
                    let le = front.new_entry(node_l, lp, row);
                    front.link(mesh, ei, le);
                    touched.push(le);
                    le
                }
            };
            front.link(mesh, f, ej);
            front.link(mesh, start, copy);
            front.link(mesh, copy, nf);
            // Its side f → j is not marked as a far side ([`Front::set_far_side`]): capping
            // projections beside it too changed three_circles (max aspect ratio 5.4 → 6.3)
            // for less than the rest gains at scale.
            if matches!(l, Corner::Adjacent) {
                front.kill(ei);
            }
            touched.extend([copy, f, nf]);
            let added = 1 + !matches!(l, Corner::Adjacent) as usize;
            let removed = matches!(l, Corner::Adjacent) as usize;
            if other == lp {
                let total = old_len + added - removed;
                front.resolve_split(lp, f, copy, len_b, total);
            } else {
                let total = old_len + front.loop_len(other) + added - removed;
                front.resolve_merge(lp, other, total);
            }
        }
        (Corner::Far(f), r) => {
            let other = front.loop_of(f);
            let len_a = if other == lp {
                front.steps_between(front.next(f), ei) + 2
            } else {
                0
            };
            let nf = front.next(f);
            let copy = front.new_entry(node_l, lp, front.row(f));
            let end = match r {
                Corner::Adjacent => nj,
                _ => {
                    let re = front.new_entry(node_r, lp, row);
                    front.link(mesh, re, ej);
                    touched.push(re);
                    re
                }
            };
            front.link(mesh, ei, copy);
            front.link(mesh, copy, nf);
            front.link(mesh, f, end);
            front.set_far_side(ei);
            if matches!(r, Corner::Adjacent) {
                front.kill(ej);
            }
            touched.extend([copy, f, nf]);
            let added = 1 + !matches!(r, Corner::Adjacent) as usize;
            let removed = matches!(r, Corner::Adjacent) as usize;
            if other == lp {
                let total = old_len + added - removed;
                front.resolve_split(lp, copy, f, len_a, total);
            } else {
                let total = old_len + front.loop_len(other) + added - removed;
                front.resolve_merge(lp, other, total);
            }
        }
        (l, r) => {
            // The plain cases: 1-1, 1-0, 0-1, 0-0.
            let (mut seq, mut n) = ([ei; 4], 0);
            let mut push = |x: EntryId| {
                seq[n] = x;
                n += 1;
            };
            push(if matches!(l, Corner::Adjacent) {
                pi
            } else {
                ei
            });
            if !matches!(l, Corner::Adjacent) {
                let le = front.new_entry(node_l, lp, row);
                push(le);
                touched.push(le);
            }
            if !matches!(r, Corner::Adjacent) {
                let re = front.new_entry(node_r, lp, row);
                push(re);
                touched.push(re);
            }
            push(if matches!(r, Corner::Adjacent) {
                nj
            } else {
                ej
            });
            let seq = &seq[..n];
            front.link_chain(mesh, seq);
            let mut len = old_len + seq.len() - 2;
            if matches!(l, Corner::Adjacent) {
                front.kill(ei);
                len -= 1;
            }
            if matches!(r, Corner::Adjacent) {
                front.kill(ej);
                len -= 1;
            }
            front.set_loop_len(lp, len);
            let head = seq[0];
            front.set_head(lp, head);
        }
    }
    touched.retain(|&x| front.alive(x));
    // Keep every loop's head on a live entry.
    for &x in touched.iter() {
        let l = front.loop_of(x);
        if !front.alive(front.loop_info(l).head) {
            front.set_head(l, x);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::geom::Point;
    use crate::{Domain, MeshOptions};

    /// `clearly_below` claims an order only where the arctangents give it (against `ccw` and
    /// the front's `interior_angle`), also with both angles within 1e-12 of 135°, and it
    /// claims it for most pairs that are not near the threshold.
    #[test]
    fn clearly_below_agrees_with_the_arctangents() {
        let mut rng = crate::testing::Rng::new(135);
        let o = Point::new(0.0, 0.0);
        let (mut claimed, mut below) = (0, 0);
        for k in 0..200_000 {
            let near = k % 4 == 0;
            let angle = |rng: &mut crate::testing::Rng| {
                if near {
                    135f64.to_radians() + rng.range(-0.5e-12, 0.5e-12)
                } else {
                    rng.range(0.0, std::f64::consts::TAU)
                }
            };
            let (t1, t2) = (angle(&mut rng), angle(&mut rng));
            let mut pair = |t: f64| {
                let base = rng.range(0.0, std::f64::consts::TAU);
                let (r1, r2) = (rng.range(0.1, 1.1), rng.range(0.1, 1.1));
                (
                    Point::new(base.cos(), base.sin()) * r1,
                    Point::new((base + t).cos(), (base + t).sin()) * r2,
                )
            };
            let ((a, b), (c, d)) = (pair(t1), pair(t2));
            let exact = super::ccw(a, b) < crate::geom::interior_angle(d, o, c);
            if super::clearly_below(a, b, c, d) {
                claimed += 1;
                assert!(exact, "{a:?} {b:?} {c:?} {d:?}");
            } else if !near && t1 < 2.3 && t2 > 2.4 {
                // Clear of 135° both: must have been claimed.
                below += 1;
            }
        }
        // About 3/8 × 5/8 of the far pairs are claimed, every one clear of 135°.
        assert!(claimed > 30_000 && below == 0, "{claimed} {below}");
    }

    /// Figure 2 on an L-shaped domain of unit edges (a reflex corner at (2, 2)): the end
    /// node (0, 0) (90°) gets no new node, the element on its edge uses its neighbour; a
    /// side node (180°) projects one L0 along its bisector; the corner node (270°) projects
    /// at α/3 from whichever edge is paved, one L0 away, so the corner is turned by three
    /// elements.
    #[test]
    fn figure_2_end_side_and_corner_nodes() {
        use super::{best_candidate, project, Corner, GenParams};
        use crate::front::{EntryId, Front};
        use crate::mesh::Mesh;
        let p = Point::new;
        let mut pts = Vec::new();
        let mut walk = |from: Point, to: Point| {
            let n = from.dist(to).round() as usize;
            for k in 0..n {
                pts.push(from.lerp(to, k as f64 / n as f64));
            }
        };
        let corners = [
            p(0., 0.),
            p(4., 0.),
            p(4., 2.),
            p(2., 2.),
            p(2., 4.),
            p(0., 4.),
        ];
        for k in 0..6 {
            walk(corners[k], corners[(k + 1) % 6]);
        }
        let d = Domain::from_loops("L", vec![pts]);
        let mesh = Mesh::from_domain(&d);
        let mut front = Front::from_boundary(&mesh, &[16]);
        let at = |front: &Front, q: Point| {
            (0..16)
                .map(EntryId)
                .find(|&e| mesh.pos(front.node(e)) == q)
                .unwrap()
        };
        let near = |a: Point, b: Point| a.dist(b) < 1e-9;
        let params = GenParams::default();
        let proj = |front: &Front, x: Point, left: bool| {
            let e = at(front, x);
            let edge = if left { e } else { front.prev(e) };
            let l = crate::size::reference_l(front, &mesh, edge);
            project(front, &mesh, l, e, left, &params, f64::INFINITY)
        };
        // Side node: along the bisector, one edge length.
        assert!(near(proj(&front, p(1., 0.), true), p(1., 1.)));
        assert!(near(proj(&front, p(3., 0.), false), p(3., 1.)));
        // Corner node: 90° (= 270° / 3) from the paved edge, on either side.
        assert!(near(proj(&front, p(2., 2.), true), p(1., 2.)));
        assert!(near(proj(&front, p(2., 2.), false), p(2., 1.)));
        // End node: the element on its edge takes the neighbour (0, 1), no new node there.
        let corner = at(&front, p(0., 0.));
        let c = best_candidate(&mut front, &mesh, corner, &params, || f64::INFINITY).unwrap();
        assert!(matches!(c.left, Corner::Adjacent), "{c:?}");
        assert!(
            matches!(c.right, Corner::New(q) if near(q, p(1., 1.))),
            "{c:?}"
        );
        assert!(c.score < 1e-9, "{c:?}");
    }

    /// Figures 8b–8d in a channel 1 high with unit spacing, whose ends have two edges each
    /// (24 edges in all): the element on a bottom edge reaches the two top nodes above it
    /// and splits the loop by itself, but that square would leave two odd loops, so the
    /// element goes to the other position (one top node along) and both loops stay even.
    #[test]
    fn a_split_that_would_leave_odd_loops_takes_the_other_position() {
        use super::{apply, best_candidate, Corner, GenParams};
        use crate::front::{EntryId, Front};
        use crate::mesh::Mesh;
        let p = Point::new;
        let mut pts: Vec<Point> = (0..10).map(|i| p(i as f64, 0.0)).collect();
        pts.extend([p(10.0, 0.0), p(10.0, 0.5)]);
        pts.extend((0..10).map(|i| p(10.0 - i as f64, 1.0)));
        pts.extend([p(0.0, 1.0), p(0.0, 0.5)]);
        let d = Domain::from_loops("channel", vec![pts]);
        let mut mesh = Mesh::from_domain(&d);
        let mut front = Front::from_boundary(&mesh, &[24]);
        let e = (0..24)
            .map(EntryId)
            .find(|&e| mesh.pos(front.node(e)) == p(4.0, 0.0))
            .unwrap();
        let c = best_candidate(&mut front, &mesh, e, &GenParams::default(), || {
            f64::INFINITY
        })
        .unwrap();
        let far = |k: Corner| match k {
            Corner::Far(f) => Some(mesh.pos(front.node(f))),
            _ => None,
        };
        let (l, r) = (far(c.left), far(c.right));
        assert!(l.is_some() || r.is_some(), "no far corner: {c:?}");
        assert_ne!((l, r), (Some(p(4.0, 1.0)), Some(p(5.0, 1.0))), "{c:?}");
        apply(&mut front, &mut mesh, &c, &mut Vec::new());
        let lens: Vec<usize> = front.loop_ids().map(|l| front.loop_len(l)).collect();
        assert_eq!(lens.len(), 2, "{lens:?}");
        assert!(lens.iter().all(|n| n % 2 == 0), "{lens:?}");
        front.sanity_check(&mesh).unwrap();
    }

    /// The channel of the test above scaled by 3, in a size field that allows elements of 1:
    /// a corner three away is a blade by the field's measure, though not by the channel's own
    /// edges, and pays for its reach (a chain of blades otherwise measures each next one by
    /// the last one's long side; scale_1e6 grew them ten edges long).
    #[test]
    fn a_far_corner_reach_is_measured_by_the_size_field() {
        use super::{best_candidate, Corner, GenParams, FAN_PENALTY, FAR_REACH};
        use crate::front::{EntryId, Front};
        use crate::mesh::Mesh;
        let p = Point::new;
        let mut pts: Vec<Point> = (0..10).map(|i| p(3.0 * i as f64, 0.0)).collect();
        pts.extend([p(30.0, 0.0), p(30.0, 1.5)]);
        pts.extend((0..10).map(|i| p(30.0 - 3.0 * i as f64, 3.0)));
        pts.extend([p(0.0, 3.0), p(0.0, 1.5)]);
        let d = Domain::from_loops("channel", vec![pts]);
        let mesh = Mesh::from_domain(&d);
        let mut front = Front::from_boundary(&mesh, &[24]);
        let e = (0..24)
            .map(EntryId)
            .find(|&e| mesh.pos(front.node(e)) == p(12.0, 0.0))
            .unwrap();
        let params = GenParams::default();
        let free = best_candidate(&mut front, &mesh, e, &params, || f64::INFINITY).unwrap();
        let capped = best_candidate(&mut front, &mesh, e, &params, || 1.0).unwrap();
        // The same element either way; its far corners are 3√2 from their ends, within the
        // reach of the channel's edges (FAR_REACH · 3) but not of the field's.
        assert_eq!((free.left, free.right), (capped.left, capped.right));
        let (Corner::Far(fl), Corner::Far(fr)) = (free.left, free.right) else {
            panic!("no blade: {free:?}");
        };
        let (pi, pj) = (mesh.pos(front.node(e)), mesh.pos(front.node(front.next(e))));
        let penalty = |f: EntryId, base: Point| {
            let d = mesh.pos(front.node(f)).dist(base);
            assert!(d < FAR_REACH * 3.0 && d > FAR_REACH);
            FAN_PENALTY * (d / FAR_REACH - 1.0)
        };
        let paid = penalty(fl, pi) + penalty(fr, pj);
        assert!(
            (capped.score - free.score - paid).abs() < 1e-9,
            "free {free:?}, capped {capped:?}, penalty {paid}"
        );
    }

    /// A box whose bottom side has unit edges up to (5, 0), then one edge 7 long: the node
    /// (5, 0) is a side node between a unit edge and that long one. Projected from there,
    /// the element on the edge from (4, 0) goes as high as its L0 and L say (over 2), unless
    /// the long edge is the side of an element that reached a far corner: then at most
    /// 1.5× the other edge (the size cap asked being smaller), as the ratio rule allows.
    #[test]
    fn a_projection_beside_a_long_far_corner_side_is_capped() {
        use super::{best_candidate, Corner, GenParams};
        use crate::front::{EntryId, Front};
        use crate::mesh::Mesh;
        let p = Point::new;
        let mut pts: Vec<Point> = (0..6).map(|i| p(i as f64, 0.0)).collect();
        pts.extend((0..12).map(|k| p(12.0, k as f64)));
        pts.extend((0..12).map(|k| p(12.0 - k as f64, 12.0)));
        pts.extend((0..12).map(|k| p(0.0, 12.0 - k as f64)));
        assert_eq!(pts.len() % 2, 0);
        let d = Domain::from_loops("box", vec![pts]);
        let mesh = Mesh::from_domain(&d);
        let mut front = Front::from_boundary(&mesh, &[d.loops[0].len()]);
        let e = (0..front.entry_slots() as u32)
            .map(EntryId)
            .find(|&e| mesh.pos(front.node(e)) == p(4.0, 0.0))
            .unwrap();
        let j = front.next(e);
        let height = |front: &mut Front| {
            let c = best_candidate(front, &mesh, e, &GenParams::default(), || 1.0).unwrap();
            let Corner::New(r) = c.right else {
                panic!("no new node at (5, 0): {c:?}")
            };
            r.dist(p(5.0, 0.0))
        };
        let free = height(&mut front);
        front.set_far_side(j);
        let capped = height(&mut front);
        assert!(free > 2.0 && (capped - 1.5).abs() < 1e-9, "{free} {capped}");
    }

    /// §3.1.3 on the paving edge from x = (0, 0) to (1, 0), whose new node on the right
    /// goes to (1, 1). Closing the end node x with its upstream neighbour n makes n → new node
    /// the next paving edge. With x at 120° and n at 180° that edge gets an end node at n:
    /// x is closed directly. With n reflex (260°) the edge would be 0-0: x is treated as a
    /// side node instead. With x at 90° (below 100°) it is closed whatever follows.
    #[test]
    fn an_end_node_of_100_to_135_degrees_is_closed_only_if_the_next_edge_gets_an_end_node() {
        use crate::classify::EndState;
        use crate::front::{EntryId, Front};
        use crate::mesh::Mesh;
        let p = Point::new;
        let state = |n: Point, nn: Point, d: Point, x_deg: f64| {
            let pts = vec![
                d,
                nn,
                n,
                p(0.0, 0.0),
                p(1.0, 0.0),
                p(3.0, 0.0),
                p(3.0, 3.0),
                p(-3.0, 3.0),
            ];
            let dom = Domain::from_loops("corner", vec![pts]);
            let mesh = Mesh::from_domain(&dom);
            let front = Front::from_boundary(&mesh, &[8]);
            let x = (0..8)
                .map(EntryId)
                .find(|&e| mesh.pos(front.node(e)) == p(0.0, 0.0))
                .unwrap();
            assert_eq!(mesh.pos(front.node(front.prev(x))), n);
            let alpha = front.angle(&mesh, x).to_degrees();
            assert!((alpha - x_deg).abs() < 0.01, "x at {alpha}°");
            super::preferred_state(&front, &mesh, x, true, p(1.0, 1.0))
        };
        let n120 = p(-0.5, 0.75f64.sqrt());
        // n on the straight line from nn to x: 180°.
        let straight = state(n120, n120 * 2.0, p(-3.0, 2.0 * 0.75f64.sqrt()), 120.0);
        assert_eq!(straight, EndState::Closed);
        // nn → n heading 20°, n → x heading −60°: a right turn of 80°, 260° inside.
        let in20 = p(20f64.to_radians().cos(), 20f64.to_radians().sin());
        let reflex = state(n120, n120 - in20, p(-3.0, (n120 - in20).y), 120.0);
        assert_eq!(reflex, EndState::Open);
        // x at 90°, n again reflex by 80°.
        let n90 = p(0.0, 1.0);
        let in_10 = p((-10f64).to_radians().cos(), (-10f64).to_radians().sin());
        let right_angle = state(n90, n90 - in_10, p(-3.0, (n90 - in_10).y), 90.0);
        assert_eq!(right_angle, EndState::Closed);
    }

    /// `best_candidate` skips the front checks of a candidate whose QEAS cannot beat the
    /// best so far: the paving must be the same, bit for bit, as with every candidate
    /// evaluated in full.
    #[test]
    fn the_candidate_bound_changes_no_element() {
        for name in ["pit", "three_circles"] {
            let d = crate::testing::shared_domain(name);
            let opts = MeshOptions::default();
            let pave = |full: bool| {
                super::EXHAUSTIVE.with(|e| e.set(full));
                let m = crate::pave::pave(&d, &opts).unwrap().compact();
                super::EXHAUSTIVE.with(|e| e.set(false));
                m
            };
            assert_eq!(pave(false), pave(true), "{name}");
        }
    }

    /// A rectangle of unit spacing, 80 × 60, turned by 30° (so that every coordinate
    /// rounds), whose bottom side carries a four-node ripple of 1e-7 in height.
    fn rippled_rectangle(amplitude: f64) -> Domain {
        let (w, h) = (80, 60);
        let ripple = [0.0, 1.0, 0.0, -1.0];
        let mut pts = Vec::new();
        pts.extend((0..w).map(|i| {
            let y = if i == 0 {
                0.0
            } else {
                amplitude * ripple[i % 4]
            };
            (i as f64, y)
        }));
        pts.extend((0..h).map(|j| (w as f64, j as f64)));
        pts.extend((1..=w).rev().map(|i| (i as f64, h as f64)));
        pts.extend((1..=h).rev().map(|j| (0.0, j as f64)));
        let (s, c) = 30f64.to_radians().sin_cos();
        let pts = pts
            .into_iter()
            .map(|(x, y)| Point::new(x * c - y * s, x * s + y * c))
            .collect();
        Domain::from_loops("rippled", vec![pts])
    }

    /// Where fronts met, a far corner several element sizes away made a quad with a long
    /// side, whose length fed the next element's size: fans of ever longer quads, with
    /// sides up to 7.6 times the longest boundary edge in three_circles' raw paving (38
    /// edges above 3 times). With far corners paying for their reach, none above 3 times.
    #[test]
    fn meeting_fronts_build_no_fans() {
        let d = crate::testing::shared_domain("three_circles");
        let m = crate::pave::pave(&d, &MeshOptions::default())
            .unwrap()
            .compact();
        let len = |a: u32, b: u32| m.points[a as usize].dist(m.points[b as usize]);
        let boundary = m
            .boundary_edges
            .iter()
            .map(|&[a, b]| len(a, b))
            .fold(0.0, f64::max);
        let longest = m
            .quads
            .iter()
            .flat_map(|q| (0..4).map(move |k| (q[k], q[(k + 1) % 4])))
            .map(|(a, b)| len(a, b))
            .fold(0.0, f64::max);
        assert!(
            longest < 3.0 * boundary,
            "a quad edge of {longest} against boundary edges up to {boundary}"
        );
    }

    /// Projecting each node along its own bisector by the mean of its own two edges doubled
    /// the ripple every row: 30 rows up from the bottom it had grown to a broken row, with
    /// 6 % of the raw quads skewed and one inverted. Averaged along the row it stays as
    /// small as it started (checked on the raw paving, before any clean-up or smoothing).
    #[test]
    fn a_ripple_on_the_boundary_does_not_grow_row_by_row() {
        for amplitude in [0.0, 1e-7] {
            let d = rippled_rectangle(amplitude);
            let m = crate::pave::pave(&d, &MeshOptions::default())
                .unwrap()
                .compact();
            let r = crate::quality::report(&m.points, &m.quads);
            assert_eq!(r.invalid_elements, 0, "amplitude {amplitude}");
            assert!(
                r.percent_in_bin(0) > 99.5,
                "amplitude {amplitude}: {}",
                r.summary()
            );
        }
    }
}
