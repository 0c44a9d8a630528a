//! Step 6: closure of loops (§2 step 6).
//!
//! Small loops are closed with templates, as in the original paving: 2 edges are sealed
//! (the two edges are one mesh edge), 4 edges make one element, 6 edges are closed by the
//! best of the template splittings (two elements across one of the three diagonals, three
//! around a centre node, or, for a tip narrower than one element, four around two nodes on
//! its axis). A loop that paving cannot advance any more is split by the
//! best chord into two even loops (a chord joining nodes an odd number of steps apart is
//! one edge; otherwise it gets an extra node), so the mesher never gives up on a valid
//! domain: repeated splitting ends in 4- and 6-loops. A stuck loop whose nodes are fixed
//! gets a row inside ([`ring`]); a small loop no template closes with convex elements is
//! closed by one whose elements can be untangled near it, or else its surrounding elements
//! are taken back and the larger region paved again ([`reopen`]).

use crate::front::{EntryId, Front, LoopId};
use crate::geom::{is_strictly_convex, orient, Point};
use crate::intersect::{front_node_inside, front_node_near_segment, segment_hits_front};
use crate::mesh::{Mesh, NodeId, QuadId};
use crate::quality::{quad_angles, quad_quality};

/// Worst QEAS accepted for a template closure when not forced.
const TEMPLATE_MAX_QEAS: f64 = 0.75;

/// How hard [`close_small`] tries.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum CloseMode {
    /// Templates with valid elements of acceptable quality only.
    Strict,
    /// Any valid elements; a non-convex 4-loop may first move one node. A 6-loop is left
    /// open rather than given a corner flatter than
    /// [`crate::geom::MAX_BOUNDARY_CORNER_DEG`] at a boundary node.
    Valid,
    /// Elements with positive area, kept only if moving the nodes near them untangles them.
    Untangled,
    /// Last resort: elements with positive area, untangled if that can be done, else left to
    /// the smoother.
    Tangled,
}

/// Score of a set of quads (worst QEAS), or `None` if one is not strictly convex or would
/// cover a front node.
fn score_quads(
    front: &mut Front,
    mesh: &Mesh,
    quads: &[[Option<NodeId>; 4]],
    pos: &[[Point; 4]],
) -> Option<f64> {
    let mut worst: f64 = 0.0;
    for (q, p) in quads.iter().zip(pos) {
        if !is_strictly_convex(p) {
            return None;
        }
        if front_node_inside(front, mesh, p, q) {
            return None;
        }
        worst = worst.max(quad_angles(*p).qeas);
    }
    Some(worst)
}

/// Lenient score for forced closures: every quad must have positive area and a movable
/// node, and cover no front node; non-convex ones are left for the smoother to untangle.
/// Lower is better.
fn score_quads_lenient(
    front: &mut Front,
    mesh: &Mesh,
    quads: &[[Option<NodeId>; 4]],
    pos: &[[Point; 4]],
) -> Option<f64> {
    let mut worst: f64 = 0.0;
    for (q, p) in quads.iter().zip(pos) {
        if crate::geom::signed_area(p) <= 0.0 {
            return None;
        }
        if q.iter().all(|n| n.is_some_and(|n| mesh.is_fixed(n))) && !is_strictly_convex(p) {
            return None;
        }
        if front_node_inside(front, mesh, p, q) {
            return None;
        }
        worst = worst.max(1.0 - quad_quality(*p).scaled_jacobian);
    }
    Some(worst + 1.0)
}

/// A corner of a planned quad: a node of the mesh, or the plan's `k`-th new node.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Slot {
    Node(NodeId),
    New(usize),
}

/// One way to close a small loop: quads over the loop's nodes and new nodes at `inner`.
struct Plan {
    quads: Vec<[Slot; 4]>,
    inner: Vec<Point>,
}

impl Plan {
    fn of(quads: Vec<[NodeId; 4]>) -> Self {
        Plan {
            quads: quads.into_iter().map(|q| q.map(Slot::Node)).collect(),
            inner: Vec::new(),
        }
    }

    /// The quads as [`score_quads`] takes them: nodes (`None` for new ones) and positions.
    fn corners(&self, mesh: &Mesh) -> (Vec<[Option<NodeId>; 4]>, Vec<[Point; 4]>) {
        let node = |s: Slot| match s {
            Slot::Node(n) => Some(n),
            Slot::New(_) => None,
        };
        let pos = |s: Slot| match s {
            Slot::Node(n) => mesh.pos(n),
            Slot::New(k) => self.inner[k],
        };
        (
            self.quads.iter().map(|q| q.map(node)).collect(),
            self.quads.iter().map(|q| q.map(pos)).collect(),
        )
    }
}

/// A plan's elements in the mesh, until they are kept or taken back.
#[derive(Default)]
struct Placed {
    /// The live new quads.
    quads: Vec<QuadId>,
    /// Quads that were there before and were merged away, with their nodes.
    removed: Vec<(QuadId, [NodeId; 4])>,
    /// The plan's new nodes.
    inner: Vec<NodeId>,
    /// Doublet nodes merged away: removed from the mesh once the loop is retired.
    dropped: Vec<NodeId>,
}

/// Put `plan`'s quads into the mesh; a lenient plan's doublets (a movable node that is not
/// `frozen` left with two quads on the same two edges, whose angles there add up to 360°,
/// so one is never convex) are merged into one quad each, which untangling can fix.
fn place(mesh: &mut Mesh, plan: &Plan, frozen: Option<&dyn Fn(NodeId) -> bool>) -> Placed {
    let mut placed = Placed {
        inner: plan.inner.iter().map(|&p| mesh.add_node(p)).collect(),
        ..Placed::default()
    };
    for q in &plan.quads {
        let q = q.map(|s| match s {
            Slot::Node(n) => n,
            Slot::New(k) => placed.inner[k],
        });
        placed.quads.push(mesh.add_quad(q));
    }
    let Some(frozen) = frozen else {
        return placed;
    };
    let mut k = 0;
    while k < placed.quads.len() {
        let q = placed.quads[k];
        k += 1;
        for n in mesh.quad(q) {
            let Some((q1, q2, merged)) = doublet(mesh, n).filter(|_| !frozen(n)) else {
                continue;
            };
            for old in [q1, q2] {
                match placed.quads.iter().position(|&x| x == old) {
                    Some(i) => {
                        placed.quads.remove(i);
                    }
                    None => placed.removed.push((old, mesh.quad(old))),
                }
                mesh.remove_quad(old);
            }
            placed.quads.push(mesh.add_quad(merged));
            placed.dropped.push(n);
            k = 0; // the list changed: look again from the start
            break;
        }
    }
    placed
}

/// The doublet at movable node `n`: its two quads `[n, a, x, b]` and `[n, b, y, a]` and their
/// union `[a, x, b, y]`, if that has positive area.
fn doublet(mesh: &Mesh, n: NodeId) -> Option<(QuadId, QuadId, [NodeId; 4])> {
    let qs = mesh.quads_of(n);
    if mesh.is_fixed(n) || qs.len() != 2 {
        return None;
    }
    let around = |q: QuadId| {
        let qn = mesh.quad(q);
        let i = qn.iter().position(|&m| m == n)?;
        Some([qn[(i + 1) % 4], qn[(i + 2) % 4], qn[(i + 3) % 4]])
    };
    let ([a, x, b], [b2, y, a2]) = (around(qs[0])?, around(qs[1])?);
    let merged = [a, x, b, y];
    let ok = a2 == a
        && b2 == b
        && x != y
        && crate::geom::signed_area(&merged.map(|m| mesh.pos(m))) > 0.0;
    ok.then_some((qs[0], qs[1], merged))
}

fn take_back(mesh: &mut Mesh, placed: Placed) {
    for &q in placed.quads.iter().rev() {
        mesh.remove_quad(q);
    }
    for &(q, nodes) in placed.removed.iter().rev() {
        mesh.restore_quad(q, nodes);
    }
    for &n in &placed.inner {
        mesh.remove_node(n);
    }
}

/// Close loop `lp` by `plans[0]`; in the lenient modes by the first of `plans` whose
/// elements can be untangled near them ([`crate::smooth::untangle_near`]) until every one is
/// strictly convex, and when none can, in [`CloseMode::Tangled`] by `plans[0]` as it is, in
/// [`CloseMode::Untangled`] not at all. Returns whether the loop was closed.
fn close_by(
    front: &mut Front,
    mesh: &mut Mesh,
    lp: LoopId,
    plans: &[Plan],
    mode: CloseMode,
) -> bool {
    let ents = front.loop_entries(lp);
    let on_loop: Vec<NodeId> = ents.iter().map(|&e| front.node(e)).collect();
    let placed = match mode {
        CloseMode::Strict | CloseMode::Valid => place(mesh, &plans[0], None),
        CloseMode::Untangled | CloseMode::Tangled => {
            // The loop's nodes leave the front with it; nodes on other loops must stay.
            let frozen = |n: NodeId| {
                usize::from(front.entries_at(n)) > on_loop.iter().filter(|&&m| m == n).count()
            };
            let mut chosen = None;
            for plan in plans {
                let placed = place(mesh, plan, Some(&frozen));
                if crate::smooth::untangle_near(mesh, &placed.quads, frozen) {
                    chosen = Some(placed);
                    break;
                }
                take_back(mesh, placed);
            }
            match chosen {
                Some(placed) => placed,
                None if mode == CloseMode::Tangled => place(mesh, &plans[0], Some(&frozen)),
                None => return false,
            }
        }
    };
    front.retire_loop(lp);
    for &n in &placed.dropped {
        mesh.remove_node(n);
    }
    true
}

/// Close loop `lp` if it has 2, 4 or 6 edges and a template fits (always for 2; for 4 and
/// 6 as `mode` allows). Returns whether the loop was closed; a lenient closure's elements
/// may be left not convex, for the smoother.
pub fn close_small(front: &mut Front, mesh: &mut Mesh, lp: LoopId, mode: CloseMode) -> bool {
    let force = mode != CloseMode::Strict;
    let lenient = matches!(mode, CloseMode::Untangled | CloseMode::Tangled);
    let ents = front.loop_entries(lp);
    let nodes: Vec<NodeId> = ents.iter().map(|&e| front.node(e)).collect();
    let p: Vec<Point> = nodes.iter().map(|&n| mesh.pos(n)).collect();
    let distinct = (0..nodes.len()).all(|a| (a + 1..nodes.len()).all(|b| nodes[a] != nodes[b]));
    let mut plans: Vec<(f64, Plan)> = Vec::new();
    match ents.len() {
        2 => {
            front.retire_loop(lp);
            return true;
        }
        4 if distinct => {
            let four: [NodeId; 4] = nodes[..].try_into().expect("a loop of four nodes");
            let q = four.map(Some);
            if score_quads(front, mesh, &[q], &[four.map(|n| mesh.pos(n))]).is_none() && force {
                convexify_four(front, mesh, &ents, &nodes);
            }
            let pos = four.map(|n| mesh.pos(n));
            match score_quads(front, mesh, &[q], &[pos]) {
                Some(s) if force || s <= TEMPLATE_MAX_QEAS => plans.push((s, Plan::of(vec![four]))),
                None if lenient
                    && crate::geom::signed_area(&pos) > 0.0
                    && !front_node_inside(front, mesh, &pos, &q)
                    && four.iter().any(|&n| !mesh.is_fixed(n)) =>
                {
                    plans.push((1.0, Plan::of(vec![four])));
                }
                _ => {}
            }
        }
        6 if distinct => {
            let score = |front: &mut Front, qs: &[[Option<NodeId>; 4]], ps: &[[Point; 4]]| {
                score_quads(front, mesh, qs, ps).or_else(|| {
                    lenient
                        .then(|| score_quads_lenient(front, mesh, qs, ps))
                        .flatten()
                })
            };
            let mut flat_best: Option<(f64, bool)> = None;
            for (plan, ladder) in six_plans(&nodes, &p) {
                let (qs, ps) = plan.corners(mesh);
                // A ladder is for tips only: never forced into a shape it was not made for.
                let s = if ladder {
                    score_quads(front, mesh, &qs, &ps)
                } else {
                    score(front, &qs, &ps)
                };
                let Some(s) = s else { continue };
                // Each new node is an irregular node: more of them only when clearly better.
                let flat = flat_fixed_corner(mesh, &qs, &ps);
                let s = s + 0.1 * plan.inner.len() as f64 + if flat { FLAT_PENALTY } else { 0.0 };
                if flat_best.is_none_or(|b| s < b.0) {
                    flat_best = Some((s, flat));
                }
                plans.push((s, plan));
            }
            // A flat corner at a boundary node is final: short of the last resort, a row
            // inside the loop ([`ring`]), whose nodes can move, does better.
            if !lenient && flat_best.is_some_and(|b| b.1) {
                plans.clear();
            }
            // Kept in the order found among equal scores (the first best wins).
            plans.sort_by(|a, b| a.0.total_cmp(&b.0));
            if !force && plans.first().is_some_and(|b| b.0 > TEMPLATE_MAX_QEAS) {
                plans.clear();
            }
        }
        _ => {}
    }
    if plans.is_empty() {
        return false;
    }
    let plans: Vec<Plan> = plans.into_iter().map(|(_, plan)| plan).collect();
    close_by(front, mesh, lp, &plans, mode)
}

/// Try to make a non-convex 4-loop convex by moving its offending movable node across the
/// diagonal of its neighbours, keeping every element at that node strictly convex.
fn convexify_four(front: &mut Front, mesh: &mut Mesh, ents: &[EntryId], nodes: &[NodeId]) {
    let nodes = [nodes[0], nodes[1], nodes[2], nodes[3]];
    if let Some((d, p)) = four_loop_fix(front, mesh, nodes, nodes.map(|n| mesh.pos(n))) {
        mesh.set_pos(d, p);
        // The loop may stay open: its edges at d are filed anew.
        let k = nodes
            .iter()
            .position(|&n| n == d)
            .expect("moved node is on the loop");
        front.refile_around(mesh, ents[k]);
    }
}

/// A move of one node of a non-convex 4-loop that makes the loop strictly convex while every
/// element at that node stays strictly convex: a concave movable node (on the front once)
/// reflected across the diagonal of its neighbours.
fn four_loop_fix(
    front: &Front,
    mesh: &Mesh,
    nodes: [NodeId; 4],
    pts: [Point; 4],
) -> Option<(NodeId, Point)> {
    for k in 0..4 {
        let d = nodes[k];
        let (pa, pd, pc, pb) = (pts[(k + 3) % 4], pts[k], pts[(k + 1) % 4], pts[(k + 2) % 4]);
        if orient(pa, pd, pc) > 0.0 || mesh.is_fixed(d) || front.entries_at(d) != 1 {
            continue;
        }
        let m = pa.lerp(pc, 0.5);
        for t in [0.5, 0.3, 0.8, 0.15] {
            let p = m + (m - pb) * t;
            let quad = [pc, pb, pa, p]; // the loop's quad seen from d: c, b, a, d
            let good = is_strictly_convex(&quad)
                && mesh.quads_of(d).iter().all(|&q| {
                    is_strictly_convex(&mesh.quad(q).map(|n| if n == d { p } else { mesh.pos(n) }))
                });
            if good {
                return Some((d, p));
            }
        }
    }
    None
}

/// Offset of the ring's inner nodes, in units of the shorter edge at each node; halved
/// until the ring is valid.
const RING_OFFSETS: [f64; 4] = [0.35, 0.18, 0.09, 0.045];

/// Pave one full row inside loop `lp`: a ring of one element per loop edge, each front node
/// joined to a new inner node. Every angle below 2π splits into two convex corners, so a
/// loop that no template or chord can close (flat or reflex corners made of fixed nodes)
/// becomes one of the same parity whose nodes are all movable. The inner nodes go along
/// the angle bisectors (the inner loop keeps the loop's shape), or, for loops of up to six
/// edges or when that fails, on a small circle around an interior centre (the inner loop
/// is convex, so the templates close it: a 4-loop in five elements, the fewest any
/// non-convex 4-loop allows). Returns false (and changes nothing) when no placement gives valid elements.
pub fn ring(front: &mut Front, mesh: &mut Mesh, lp: LoopId) -> bool {
    let ents = front.loop_entries(lp);
    let n = ents.len();
    if !(4..=400).contains(&n) {
        return false;
    }
    let p: Vec<Point> = ents.iter().map(|&e| mesh.pos(front.node(e))).collect();
    // Unit bisector and the shorter adjacent edge at each node.
    let dirs: Vec<(Point, f64, bool)> = (0..n)
        .map(|k| {
            let (prev, cur, next) = (p[(k + n - 1) % n], p[k], p[(k + 1) % n]);
            let angle = crate::geom::interior_angle(prev, cur, next);
            let d = (next - cur).normalized();
            let (s, c) = (0.5 * angle).sin_cos();
            let dir = Point::new(d.x * c - d.y * s, d.x * s + d.y * c);
            let h = cur.dist(prev).min(cur.dist(next));
            (dir, h / s.max(0.5), angle > std::f64::consts::PI)
        })
        .collect();
    let mut placements: Vec<Vec<Point>> = Vec::new();
    let bisector = |f: f64| (0..n).map(|k| p[k] + dirs[k].0 * (f * dirs[k].1)).collect();
    // Small loops close by templates, which want a convex inner loop: circle first.
    let convex_first = n <= 6;
    if !convex_first {
        placements.extend(RING_OFFSETS.iter().map(|&f| bisector(f)));
    }
    // Centres: the centroid, the sampled point farthest from the loop's edges, and a point
    // inside each reflex corner; the circle keeps clear of the edges (a sliver's centroid
    // is far from its corners but close to its sides).
    let edge_dist = |c: Point| {
        (0..n)
            .map(|k| crate::intersect::point_segment_distance(c, p[k], p[(k + 1) % n]))
            .fold(f64::INFINITY, f64::min)
    };
    let mut centres = Vec::new();
    let area = crate::geom::signed_area(&p);
    if area > 0.0 {
        let (mut cx, mut cy) = (0.0, 0.0);
        for k in 0..n {
            let (a, b) = (p[k], p[(k + 1) % n]);
            let w = a.cross(b);
            cx += (a.x + b.x) * w;
            cy += (a.y + b.y) * w;
        }
        centres.push(Point::new(cx / (6.0 * area), cy / (6.0 * area)));
    }
    centres.extend(farthest_inside(&p, edge_dist));
    for k in (0..n).filter(|&k| dirs[k].2) {
        for f in [0.5, 0.25] {
            centres.push(p[k] + dirs[k].0 * (f * dirs[k].1));
        }
    }
    for c in centres {
        if !crate::geom::point_in_polygon(c, &p) {
            continue;
        }
        let r = edge_dist(c);
        for s in [0.5, 0.25] {
            placements.push(
                p.iter()
                    .map(|&x| c + (x - c).normalized() * (s * r))
                    .collect(),
            );
        }
    }
    if convex_first {
        placements.extend(RING_OFFSETS.iter().map(|&f| bisector(f)));
    }
    let Some(q) = placements
        .into_iter()
        .find(|q| ring_valid(front, mesh, &ents, &p, q))
    else {
        return false;
    };
    let row = ents.iter().map(|&e| front.row(e)).max().unwrap_or(0) + 1;
    let inner: Vec<NodeId> = q.iter().map(|&x| mesh.add_node(x)).collect();
    for k in 0..n {
        let k1 = (k + 1) % n;
        mesh.add_quad([
            front.node(ents[k]),
            front.node(ents[k1]),
            inner[k1],
            inner[k],
        ]);
    }
    for k in 0..n {
        front.set_node(mesh, ents[k], inner[k]);
        front.set_row(ents[k], row);
    }
    true
}

/// At most this many loops are taken into one [`reopen`]ed region ...
pub const REOPEN_LOOPS: usize = 4;
/// ... with at most this many front entries in all: a region to pave again, not the domain.
pub const REOPEN_ENTRIES: usize = 64;

/// Take back the elements around a small stuck loop `lp` that no template closes untangled:
/// every quad within `depth` rings of its nodes goes, and the loop becomes the front of the
/// larger region they leave, to be paved again (a needle of nearly straight corners and two
/// tips of 2° cannot be closed by moving nodes, but the region around it can be paved
/// afresh). Other loops that share a node with those quads or with `lp` (the far side of a
/// chord that split a region in two, say) are taken in with theirs, so that the region is
/// bounded by no front but its own. Only for a counter-clockwise loop of up to 6 edges, at
/// most [`REOPEN_LOOPS`] loops of [`REOPEN_ENTRIES`] entries in all, and only when the region
/// left is bounded by one simple loop with no boundary node inside. Returns false (and
/// changes nothing) otherwise.
pub fn reopen(front: &mut Front, mesh: &mut Mesh, lp: LoopId, depth: usize) -> bool {
    if front.loop_len(lp) > 6 || front.loop_sign(mesh, lp) <= 0 {
        return false;
    }
    let mut group = vec![lp];
    let (on_loop, loop_edges, taken) = loop {
        let mut on_loop: Vec<NodeId> = Vec::new();
        let mut loop_edges: Vec<(NodeId, NodeId)> = Vec::new();
        for &l in &group {
            let nodes: Vec<NodeId> = front
                .loop_entries(l)
                .iter()
                .map(|&e| front.node(e))
                .collect();
            loop_edges.extend((0..nodes.len()).map(|k| (nodes[k], nodes[(k + 1) % nodes.len()])));
            on_loop.extend(nodes);
        }
        // The quads within `depth` rings of the loops' nodes (not spreading past boundary
        // nodes).
        let mut seeds = on_loop.clone();
        seeds.sort();
        seeds.dedup();
        let mut taken: Vec<QuadId> = Vec::new();
        for _ in 0..depth {
            taken.extend(seeds.iter().flat_map(|&n| mesh.quads_of(n).iter().copied()));
            taken.sort();
            taken.dedup();
            seeds = taken
                .iter()
                .flat_map(|&q| mesh.quad(q))
                .filter(|&n| !mesh.is_fixed(n))
                .collect();
            seeds.sort();
            seeds.dedup();
        }
        if taken.is_empty() {
            return false;
        }
        let mut touched: Vec<NodeId> = taken
            .iter()
            .flat_map(|&q| mesh.quad(q))
            .chain(on_loop.iter().copied())
            .filter(|&n| front.entries_at(n) > 0)
            .collect();
        touched.sort();
        touched.dedup();
        let own = |n: NodeId| on_loop.iter().filter(|&&m| m == n).count();
        if touched
            .iter()
            .all(|&n| usize::from(front.entries_at(n)) == own(n))
        {
            break (on_loop, loop_edges, taken);
        }
        let more: Vec<LoopId> = front
            .loop_ids()
            .filter(|l| !group.contains(l))
            .filter(|&l| {
                front
                    .loop_entries(l)
                    .iter()
                    .any(|&e| touched.binary_search(&front.node(e)).is_ok())
            })
            .collect();
        if more.is_empty() {
            return false;
        }
        group.extend(more);
        let entries: usize = group.iter().map(|&l| front.loop_len(l)).sum();
        if group.len() > REOPEN_LOOPS || entries > REOPEN_ENTRIES {
            return false;
        }
    };
    // The region's boundary, with the region on its left: the loops' edges that neither a
    // quad nor another loop backs (boundary edges still on the front; a chord between two
    // of the loops is inside), and the taken quads' edges (quads are counter-clockwise)
    // backed neither by another taken quad nor by a loop.
    let quad_edges: Vec<(NodeId, NodeId)> = taken
        .iter()
        .flat_map(|&q| {
            let v = mesh.quad(q);
            (0..4).map(move |k| (v[k], v[(k + 1) % 4]))
        })
        .collect();
    let mut rim: Vec<(NodeId, NodeId)> = loop_edges
        .iter()
        .filter(|&&(a, b)| !quad_edges.contains(&(b, a)) && !loop_edges.contains(&(b, a)))
        .chain(
            quad_edges
                .iter()
                .filter(|&&(a, b)| !quad_edges.contains(&(b, a)) && !loop_edges.contains(&(b, a))),
        )
        .copied()
        .collect();
    rim.sort();
    // One simple cycle through every rim edge: each node starts exactly one of them.
    if rim.len() < 4 || rim.len() % 2 != 0 || rim.windows(2).any(|w| w[0].0 == w[1].0) {
        return false;
    }
    let next = |a: NodeId| {
        rim.binary_search_by_key(&a, |&(x, _)| x)
            .ok()
            .map(|i| rim[i].1)
    };
    let mut cycle = vec![rim[0].0];
    let mut at = rim[0].1;
    while at != cycle[0] && cycle.len() < rim.len() {
        cycle.push(at);
        match next(at) {
            Some(b) => at = b,
            None => return false,
        }
    }
    if at != cycle[0] || cycle.len() != rim.len() {
        return false;
    }
    // Nodes left inside the region go with its quads; boundary nodes never do.
    let mut inside: Vec<NodeId> = quad_edges
        .iter()
        .map(|&(a, _)| a)
        .chain(on_loop.iter().copied())
        .filter(|n| !cycle.contains(n))
        .collect();
    inside.sort();
    inside.dedup();
    if inside.iter().any(|&n| mesh.is_fixed(n)) {
        return false;
    }
    // The rim is about `depth` rows behind the loops.
    let row = group
        .iter()
        .flat_map(|&l| front.loop_entries(l))
        .map(|e| front.row(e))
        .min()
        .unwrap_or(0)
        .saturating_sub(depth as u32);
    for &l in &group[1..] {
        front.retire_loop(l);
    }
    for &q in &taken {
        mesh.remove_quad(q);
    }
    for &n in &inside {
        mesh.remove_node(n);
    }
    front.replace_loop(mesh, lp, &cycle, row);
    true
}

/// The point of a 12 × 12 sample of the polygon's bounding box that lies inside it and
/// farthest from its edges (a cheap pole of inaccessibility), if any sample is inside.
fn farthest_inside(p: &[Point], edge_dist: impl Fn(Point) -> f64) -> Option<Point> {
    let bb = crate::geom::BBox::of(p.iter().copied());
    const N: usize = 12;
    let mut best: Option<(f64, Point)> = None;
    for i in 0..N {
        for j in 0..N {
            let c = Point::new(
                bb.min.x + bb.width() * (i as f64 + 0.5) / N as f64,
                bb.min.y + bb.height() * (j as f64 + 0.5) / N as f64,
            );
            if crate::geom::point_in_polygon(c, p) {
                let d = edge_dist(c);
                if best.is_none_or(|(b, _)| d > b) {
                    best = Some((d, c));
                }
            }
        }
    }
    best.map(|(_, c)| c)
}

/// Whether the ring with outer nodes `p` and inner nodes `q` is made of strictly convex
/// elements, crosses no front edge and no edge of its own, and covers no front node.
fn ring_valid(front: &mut Front, mesh: &Mesh, ents: &[EntryId], p: &[Point], q: &[Point]) -> bool {
    let n = p.len();
    for k in 0..n {
        let k1 = (k + 1) % n;
        let quad = [p[k], p[k1], q[k1], q[k]];
        let nodes = [
            Some(front.node(ents[k])),
            Some(front.node(ents[k1])),
            None,
            None,
        ];
        if !is_strictly_convex(&quad) || front_node_inside(front, mesh, &quad, &nodes) {
            return false;
        }
        if segment_hits_front(front, mesh, (p[k], nodes[0]), (q[k], None))
            || segment_hits_front(front, mesh, (q[k], None), (q[k1], None))
        {
            return false;
        }
    }
    // The inner loop must be simple (the spokes are inside their own elements).
    (0..n).all(|a| {
        (a + 2..n).all(|b| {
            (a == 0 && b == n - 1)
                || !crate::geom::segments_intersect(q[a], q[(a + 1) % n], q[b], q[(b + 1) % n])
        })
    })
}

/// Added to a 6-loop template's score when it leaves a boundary node a single corner
/// flatter than [`crate::geom::MAX_BOUNDARY_CORNER_DEG`]: such a corner stays as it is (the
/// node never moves), so any template without one is preferred.
const FLAT_PENALTY: f64 = 1.0;

/// Every template of the 6-loop of `nodes` at `p`, with whether it is a ladder: the three
/// splits, the two centred ones and, for each tip, the best-shaped ladder
/// ([`ladder_place`]), if any.
fn six_plans(nodes: &[NodeId], p: &[Point]) -> Vec<(Plan, bool)> {
    let at = |q: [usize; 4]| {
        q.map(|j| {
            if j < 6 {
                Slot::Node(nodes[j])
            } else {
                Slot::New(j - 6)
            }
        })
    };
    let mut out = Vec::new();
    for k in 0..3 {
        let i = |d: usize| (k + d) % 6;
        let quads = vec![at([i(0), i(1), i(2), i(3)]), at([i(3), i(4), i(5), i(0)])];
        out.push((
            Plan {
                quads,
                inner: Vec::new(),
            },
            false,
        ));
    }
    for k in 0..2 {
        let i = |d: usize| (k + d) % 6;
        let c = centre(&[p[i(0)], p[i(2)], p[i(4)]], &[p[i(1)], p[i(3)], p[i(5)]]);
        let quads = [0, 2, 4]
            .map(|d| at([i(d), i(d + 1), i(d + 2), 6]))
            .to_vec();
        out.push((
            Plan {
                quads,
                inner: vec![c],
            },
            false,
        ));
    }
    for t in 0..6 {
        if let Some((_, x, y)) = ladder_place(p, t) {
            let quads = ladder_quads(t).map(at).to_vec();
            out.push((
                Plan {
                    quads,
                    inner: vec![x, y],
                },
                true,
            ));
        }
    }
    out
}

/// The ladder closure of a 6-loop with its tip at position `t`: new nodes X (6) near the
/// tip and Y (7) beyond it, as quads [t−1, t, t+1, X], [t+1, t+2, Y, X], [t−2, t−1, X, Y]
/// and [t+2, t+3, t−2, Y]. Only the tip and the node opposite hold a single quad; the
/// other four get two. A tip narrower than one element leaves a 6-loop of boundary nodes
/// on two nearly straight sides, where every split or centred template gives one of them
/// a single flat quad (180°): the ladder gives each two corners of about 90°.
fn ladder_quads(t: usize) -> [[usize; 4]; 4] {
    let i = |d: usize| (t + d) % 6;
    [
        [i(5), i(0), i(1), 6],
        [i(1), i(2), 7, 6],
        [i(4), i(5), 6, 7],
        [i(2), i(3), i(4), 7],
    ]
}

/// Places of the ladder's X and Y tried: fractions of the way from the midpoint of the
/// tip's neighbours to the midpoint of the next two nodes.
const LADDER_PLACES: [(f64, f64); 4] =
    [(1.0 / 3.0, 2.0 / 3.0), (0.25, 0.5), (0.5, 0.75), (0.2, 0.8)];

/// The best placement of the ladder with tip `t` ([`ladder_quads`]) whose quads are all
/// strictly convex: their worst QEAS, X and Y. It is a template for tips: no quad may be
/// worse than [`TEMPLATE_MAX_QEAS`] or than the tip's own corner (which its quad keeps).
fn ladder_place(p: &[Point], t: usize) -> Option<(f64, Point, Point)> {
    let i = |d: usize| p[(t + d) % 6];
    let tip = crate::geom::interior_angle(i(5), i(0), i(1)).to_degrees();
    let limit = TEMPLATE_MAX_QEAS.max((tip - 90.0).abs() / 90.0);
    let (m1, m2) = (i(5).lerp(i(1), 0.5), i(4).lerp(i(2), 0.5));
    let mut best: Option<(f64, Point, Point)> = None;
    for (s, u) in LADDER_PLACES {
        let (x, y) = (m1.lerp(m2, s), m1.lerp(m2, u));
        let pos = |k: usize| match k {
            6 => x,
            7 => y,
            k => p[k],
        };
        // Whether a placement whose worst QEAS is (so far) `w` is still wanted: the worst
        // only grows, so the first quad that fails it settles the placement.
        let wanted = |w: f64| w <= limit && best.is_none_or(|b| w < b.0);
        let mut worst: f64 = 0.0;
        for q in ladder_quads(t) {
            let qp = q.map(pos);
            if !is_strictly_convex(&qp) {
                worst = f64::INFINITY;
                break;
            }
            worst = worst.max(quad_angles(qp).qeas);
            if !wanted(worst) {
                break;
            }
        }
        if wanted(worst) {
            best = Some((worst, x, y));
        }
    }
    best
}

/// Whether one of the quads has a corner at a boundary node flatter than
/// [`crate::geom::MAX_BOUNDARY_CORNER_DEG`].
fn flat_fixed_corner(mesh: &Mesh, quads: &[[Option<NodeId>; 4]], pos: &[[Point; 4]]) -> bool {
    quads.iter().zip(pos).any(|(q, p)| {
        (0..4).any(|k| {
            q[k].is_some_and(|n| mesh.is_fixed(n))
                && crate::geom::too_flat_for_boundary(p[(k + 3) % 4], p[k], p[(k + 1) % 4])
        })
    })
}

/// Centre node of a 6-loop closed around the corners `a` (the three the centre joins):
/// the centroid of those corners pulled slightly toward the other three, so the three
/// elements are as square as can be before smoothing.
fn centre(a: &[Point; 3], b: &[Point; 3]) -> Point {
    let ca = (a[0] + a[1] + a[2]) * (1.0 / 3.0);
    let cb = (b[0] + b[1] + b[2]) * (1.0 / 3.0);
    ca.lerp(cb, 0.25)
}

/// Whether a loop of four nodes could be closed by one element later: strictly convex, or
/// with a node the smoother may move, and in either case without a corner between three
/// boundary nodes that is too flat for a boundary node. (Requiring the move to be found now, as
/// [`four_loop_fix`] would, rejects too many elements that later closures handle: measured
/// 450 against 474 of 500 random domains meshed.)
pub fn four_loop_closable(mesh: &Mesh, pts: &[Point], nodes: &[Option<NodeId>]) -> bool {
    if pts.len() != 4 {
        return true;
    }
    let p = [pts[0], pts[1], pts[2], pts[3]];
    // A loop turned inside out bounds nothing: no quad, and no smoothing, closes it.
    if crate::geom::signed_area(&p) <= 0.0 {
        return false;
    }
    let fixed = |k: usize| nodes[k % 4].is_some_and(|n| mesh.is_fixed(n));
    // A corner between three boundary nodes is final as it stands: a nearly flat one (a
    // boundary node on a straight part cut off with its neighbours) would stay flat.
    let flat = (0..4).any(|k| {
        fixed(k + 3)
            && fixed(k)
            && fixed(k + 1)
            && crate::geom::too_flat_for_boundary(p[(k + 3) % 4], p[k], p[(k + 1) % 4])
    });
    if flat {
        return false;
    }
    (0..4).any(|k| !fixed(k)) || is_strictly_convex(&p)
}

/// Whether a loop of four or six nodes could be closed by its templates later without a
/// nearly flat corner at a boundary node ([`four_loop_closable`]; for six boundary nodes:
/// one of the two-quad splits, centred templates or ladders leaves every node it gives a
/// single quad a corner of at most 165°). Other lengths: true.
pub fn small_loop_closable(mesh: &Mesh, pts: &[Point], nodes: &[Option<NodeId>]) -> bool {
    match pts.len() {
        4 => four_loop_closable(mesh, pts, nodes),
        6 if nodes.iter().all(|n| n.is_some_and(|n| mesh.is_fixed(n))) => {
            let flat: [bool; 6] = std::array::from_fn(|j| {
                crate::geom::too_flat_for_boundary(pts[(j + 5) % 6], pts[j], pts[(j + 1) % 6])
            });
            // Split along k - k+3: the other four nodes are held by one quad each.
            let split = (0..3).any(|k| {
                [1, 2, 4, 5].iter().all(|&d| !flat[(k + d) % 6])
                    && [0, 3].iter().all(|&d| {
                        let q = [0, 1, 2, 3].map(|t| pts[(k + d + t) % 6]);
                        is_strictly_convex(&q)
                    })
            });
            // Centred templates: the nodes k+1, k+3, k+5 are held by one quad each.
            let centred = (0..2).any(|k| [1, 3, 5].iter().all(|&d| !flat[(k + d) % 6]));
            // Ladders: the tip t and the node t+3 are.
            let ladder =
                (0..6).any(|t| !flat[t] && !flat[(t + 3) % 6] && ladder_place(pts, t).is_some());
            split || centred || ladder
        }
        _ => true,
    }
}

/// A chord candidate: from entry `a` forward `k` steps to entry `b`.
#[derive(Copy, Clone, Debug)]
struct Chord {
    a: EntryId,
    b: EntryId,
    k: usize,
    score: f64,
}

fn ccw(a: Point, b: Point) -> f64 {
    let t = a.cross(b).atan2(a.dot(b));
    if t < 0.0 {
        t + std::f64::consts::TAU
    } else {
        t
    }
}

/// Whether the open segment from entry `a`'s node to `b`'s node lies in the unmeshed region
/// (inside both sectors, crossing no front edge), at least `min_angle` (radians) away from
/// the front edges at both ends and `clear` chord lengths away from every other front node.
/// A chord nearly along a front edge cuts off a sliver that no element can fill.
fn chord_ok(
    front: &mut Front,
    mesh: &Mesh,
    a: EntryId,
    b: EntryId,
    (clear, min_angle): (f64, f64),
) -> bool {
    let (na, nb) = (front.node(a), front.node(b));
    if na == nb {
        return false;
    }
    let (pa, pb) = (mesh.pos(na), mesh.pos(nb));
    for (x, px, py) in [(a, pa, pb), (b, pb, pa)] {
        let start = mesh.pos(front.node(front.next(x))) - px;
        let t = ccw(start, py - px);
        if t <= min_angle || t >= front.angle(mesh, x) - min_angle {
            return false;
        }
    }
    if segment_hits_front(front, mesh, (pa, Some(na)), (pb, Some(nb))) {
        return false;
    }
    // Keep clear of other front nodes: a chord grazing one leaves a sliver no element fits.
    let clearance = clear * pa.dist(pb);
    !front_node_near_segment(front, mesh, pa, pb, &[Some(na), Some(nb)], clearance)
}

/// A direct chord (odd `k`) that cuts off three or five edges leaves a 4- or 6-loop: it must
/// be closable ([`small_loop_closable`]).
fn chord_leaves_closable(
    front: &Front,
    mesh: &Mesh,
    ents: &[EntryId],
    ai: usize,
    k: usize,
) -> bool {
    let n = ents.len();
    let check = |start: usize, len: usize| {
        let idx: Vec<usize> = (0..=len).map(|t| (start + t) % n).collect();
        let pts: Vec<Point> = idx.iter().map(|&i| mesh.pos(front.node(ents[i]))).collect();
        let nodes: Vec<Option<NodeId>> = idx.iter().map(|&i| Some(front.node(ents[i]))).collect();
        small_loop_closable(mesh, &pts, &nodes)
    };
    let small = |len: usize| len == 3 || len == 5;
    (!small(k) || check(ai, k)) && (!small(n - k) || check((ai + k) % n, n - k))
}

/// Split loop `lp` along its best chord. `minimal` uses the fewest chord nodes (so the two
/// loops are strictly smaller, which guarantees termination); otherwise the chord gets
/// nodes at about the loop's mean spacing. `desperate` accepts chords that nearly graze
/// the front (they may leave slivers). Returns false if no chord exists.
pub fn split_by_chord(
    front: &mut Front,
    mesh: &mut Mesh,
    lp: LoopId,
    minimal: bool,
    desperate: bool,
) -> bool {
    let ents = front.loop_entries(lp);
    let n = ents.len();
    if n < 8 {
        return false;
    }
    let mean = ents.iter().map(|&e| front.edge_len(mesh, e)).sum::<f64>() / n as f64;
    // Consider every pair on small loops; on large ones, a spread of start entries.
    let stride = (n / 120).max(1);
    let mut best: Option<Chord> = None;
    // Strict first; looser only when no chord passes (clearance in chord lengths, end angle).
    let limits: &[(f64, f64)] = if desperate {
        &[(1e-3, 1e-9)]
    } else {
        &[(0.1, 20f64.to_radians()), (0.02, 5f64.to_radians())]
    };
    for &limits in limits {
        if best.is_some() {
            break;
        }
        for ai in (0..n).step_by(stride) {
            for k in 3..=n - 3 {
                let bi = (ai + k) % n;
                let (a, b) = (ents[ai], ents[bi]);
                let len = mesh.pos(front.node(a)).dist(mesh.pos(front.node(b)));
                let span = k.min(n - k) as f64;
                let score = len / (span * mean);
                if best.is_some_and(|c| score >= c.score) {
                    continue;
                }
                if chord_ok(front, mesh, a, b, limits)
                    && chord_leaves_closable(front, mesh, &ents, ai, k)
                    && crate::geom::signed_area(&front.path_points(mesh, a, b)) > 0.0
                {
                    best = Some(Chord { a, b, k, score });
                }
            }
        }
    }
    let Some(ch) = best else {
        return false;
    };
    apply_chord(front, mesh, lp, ch, mean, minimal, n);
    true
}

fn apply_chord(
    front: &mut Front,
    mesh: &mut Mesh,
    lp: LoopId,
    ch: Chord,
    mean: f64,
    minimal: bool,
    n: usize,
) {
    let (pa, pb) = (mesh.pos(front.node(ch.a)), mesh.pos(front.node(ch.b)));
    let len = pa.dist(pb);
    // The loop a → … → b (counter-clockwise: checked when the chord was chosen) gets k + s
    // entries; with the odd holes it encloses that must be even.
    let part = front.path_points(mesh, ch.a, ch.b);
    let want = (ch.k + front.odd_holes_inside(mesh, lp, &part)) % 2; // parity s must have
    let mut s = if minimal {
        1
    } else {
        ((len / mean).round() as usize).max(1)
    };
    if s % 2 != want {
        s += 1;
    }
    if minimal && s > 2 {
        s = if want == 1 { 1 } else { 2 };
    }
    let row = front.row(ch.a).max(front.row(ch.b)) + 1;
    let inner: Vec<NodeId> = (1..s)
        .map(|t| mesh.add_node(pa.lerp(pb, t as f64 / s as f64)))
        .collect();
    let prev_a = front.prev(ch.a);
    let next_b = front.next(ch.b);
    let a2 = front.new_entry(front.node(ch.a), lp, front.row(ch.a));
    let b2 = front.new_entry(front.node(ch.b), lp, front.row(ch.b));
    // Loop P: a → … → b, then back along the chord to a.
    let mut last = ch.b;
    for &m in inner.iter().rev() {
        let e = front.new_entry(m, lp, row);
        front.link(mesh, last, e);
        last = e;
    }
    front.link(mesh, last, ch.a);
    // Loop Q: b2 → next(b) → … → prev(a) → a2, then along the chord to b2.
    front.link(mesh, b2, next_b);
    front.link(mesh, prev_a, a2);
    let mut last = a2;
    for &m in &inner {
        let e = front.new_entry(m, lp, row);
        front.link(mesh, last, e);
        last = e;
    }
    front.link(mesh, last, b2);
    let len_p = ch.k + 1 + (s - 1);
    let total = n + 2 + 2 * (s - 1);
    front.resolve_split(lp, ch.a, b2, len_p, total);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Domain, MeshOptions};

    /// The four-loop a seam left in `scale_1e6` (its merged node moved past the rest):
    /// clockwise, so it bounds nothing, and no quad or node move can close it.
    #[test]
    fn a_four_loop_turned_inside_out_is_not_closable() {
        let pts = vec![
            Point::new(13.159297467822586, 3.376525306408075),
            Point::new(13.27553535040061, 3.4754205096556667),
            Point::new(13.211955276941751, 3.419503763170094),
            Point::new(13.184736844501835, 3.3857831835206804),
        ];
        let mesh = Mesh::from_domain(&Domain::from_loops("frame", vec![pts.clone()]));
        let free = [None, Some(NodeId(1)), None, Some(NodeId(3))];
        assert!(!four_loop_closable(&mesh, &pts, &free));
        let reversed: Vec<Point> = pts.iter().rev().copied().collect();
        assert!(four_loop_closable(&mesh, &reversed, &free));
    }

    #[test]
    fn four_boundary_nodes_with_a_flat_corner_are_not_closable() {
        // A tooth of four boundary nodes whose node 2 lies almost on the line 1-3 (178.9°),
        // and the same with node 2 lifted to a 150° corner.
        let tooth = |y: f64| {
            vec![
                Point::new(0.0, 1.0),
                Point::new(0.0, 0.0),
                Point::new(1.0, y),
                Point::new(2.0, 0.0),
            ]
        };
        for (y, closable) in [(-0.01, false), (-0.27, true)] {
            let pts = tooth(y);
            let mesh = Mesh::from_domain(&Domain::from_loops("tooth", vec![pts.clone()]));
            let nodes: Vec<Option<NodeId>> = (0..4).map(|i| Some(NodeId(i))).collect();
            assert_eq!(four_loop_closable(&mesh, &pts, &nodes), closable, "y = {y}");
            // With a node the smoother may move, any such loop can be closed later.
            let free = [nodes[0], nodes[1], None, nodes[3]];
            assert!(four_loop_closable(&mesh, &pts, &free));
        }
    }

    #[test]
    fn six_boundary_nodes_closable_only_without_a_flat_lone_corner() {
        let closable = |pts: Vec<Point>| {
            let mesh = Mesh::from_domain(&Domain::from_loops("six", vec![pts.clone()]));
            let nodes: Vec<Option<NodeId>> = (0..6).map(|i| Some(NodeId(i))).collect();
            small_loop_closable(&mesh, &pts, &nodes)
        };
        let hexagon: Vec<Point> = (0..6)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / 6.0;
                Point::new(t.cos(), t.sin())
            })
            .collect();
        assert!(closable(hexagon));
        // A tip whose lower side holds two nodes on a straight line (179.x°), counter-
        // clockwise: every split or centred template holds one of them by a single quad, a
        // ladder with its tip at node 0 holds both by two.
        let mut tip = vec![
            Point::new(0.0, 0.0),
            Point::new(1.0, -0.103),
            Point::new(2.0, -0.203),
            Point::new(3.0, -0.3),
            Point::new(3.0, 0.5),
            Point::new(1.5, 0.6),
        ];
        assert!(closable(tip.clone()));
        assert!(ladder_place(&tip, 0).is_some());
        // With the second bent to 149° a centred template holds the flat first one (175°)
        // by two quads and every lone corner is below 165°.
        tip[1].y = -0.35;
        tip[2].y = -0.6;
        assert!(closable(tip));
        // Three flat nodes in a row (a triangle with four edges on one side): every
        // template holds one of them by a single quad.
        let triangle = vec![
            Point::new(1.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(3.0, 0.0),
            Point::new(4.0, 0.0),
            Point::new(2.0, 2.0),
            Point::new(0.0, 0.0),
        ];
        assert!(!closable(triangle));
    }

    fn front_of(d: &Domain) -> (Front, Mesh) {
        let mesh = Mesh::from_domain(d);
        let lens: Vec<usize> = d.loops.iter().map(|l| l.len()).collect();
        (Front::from_boundary(&mesh, &lens), mesh)
    }

    /// A triangle with a node on one side: four fixed nodes, one at 180°, so no single
    /// element closes it; a ring of four elements leaves a movable 4-loop that can be.
    fn flat_four() -> Domain {
        let p = |x, y| Point::new(x, y);
        Domain::from_loops(
            "flat4",
            vec![vec![p(0.0, 0.0), p(1.0, 0.0), p(2.0, 0.0), p(1.0, 1.0)]],
        )
    }

    #[test]
    fn a_flat_four_loop_is_not_closed_by_a_template() {
        let d = flat_four();
        let (mut front, mut mesh) = front_of(&d);
        let lp = front.loop_ids().next().unwrap();
        assert!(!close_small(&mut front, &mut mesh, lp, CloseMode::Valid));
        assert_eq!(mesh.quad_count(), 0);
    }

    #[test]
    fn ring_makes_valid_elements_and_keeps_the_loop_even() {
        let d = flat_four();
        let (mut front, mut mesh) = front_of(&d);
        let lp = front.loop_ids().next().unwrap();
        assert!(ring(&mut front, &mut mesh, lp));
        assert_eq!(mesh.quad_count(), 4);
        assert_eq!(front.loop_len(lp), 4);
        front.sanity_check(&mesh).unwrap();
        for e in front.loop_entries(lp) {
            assert!(!mesh.is_fixed(front.node(e)), "the inner loop is movable");
        }
        for q in 0..mesh.quad_slots() as u32 {
            let pts = mesh.quad(crate::mesh::QuadId(q)).map(|n| mesh.pos(n));
            assert!(is_strictly_convex(&pts), "ring element {q} is convex");
        }
        // The inner loop keeps the 180° corner; moving that node makes it closable.
        assert!(close_small(&mut front, &mut mesh, lp, CloseMode::Valid));
    }

    #[test]
    fn a_lenient_closure_merges_the_doublet_it_would_leave_and_can_be_taken_back() {
        // A 3x3 grid whose centre cell (1,1)-(2,1)-(2,2)-(1,2) is half filled: the quad
        // [(1,1), (2,1), (2,2), n] leaves the 4-loop [(1,1), n, (2,2), (1,2)] open. Its own
        // quad would make n a doublet (non-convex, as every doublet is): the closure merges
        // the two into the centre cell and drops n.
        let (mut mesh, _, id) = crate::smooth::test_meshes::grid(3, 3);
        let centre = mesh
            .live_quads()
            .find(|&q| mesh.quad(q)[0] == id[1][1])
            .unwrap();
        mesh.remove_quad(centre);
        let n = mesh.add_node(Point::new(1.45, 1.55));
        let half = mesh.add_quad([id[1][1], id[2][1], id[2][2], n]);
        let plan = Plan::of(vec![[id[1][1], n, id[2][2], id[1][2]]]);
        let placed = place(&mut mesh, &plan, Some(&|_| false));
        assert_eq!(placed.dropped, vec![n]);
        assert_eq!(
            placed.removed,
            vec![(half, [id[1][1], id[2][1], id[2][2], n])]
        );
        assert_eq!(placed.quads.len(), 1);
        let merged = mesh.quad(placed.quads[0]);
        assert_eq!(merged, [id[1][1], id[2][1], id[2][2], id[1][2]]);
        assert!(mesh.quads_of(n).is_empty());
        // Taken back, the mesh is as it was.
        take_back(&mut mesh, placed);
        assert_eq!(mesh.quads_of(n), &[half]);
        assert_eq!(mesh.quad(half), [id[1][1], id[2][1], id[2][2], n]);
        assert_eq!(mesh.quad_count(), 9);
        // A node the closure must not move is not merged away either.
        let placed = place(&mut mesh, &plan, Some(&|m| m == n));
        assert!(placed.dropped.is_empty());
        assert_eq!(mesh.quads_of(n).len(), 2);
    }

    #[test]
    fn the_whole_pipeline_meshes_the_flat_four_loop() {
        let m = crate::mesh(&flat_four(), &MeshOptions::default()).unwrap();
        assert_eq!(m.quads.len(), 5);
    }

    /// The tip of random domain 4534 (sharp-tip, 19°, sides of about 0.25 and 13 nodes,
    /// narrower than one element down to its base) and a straight base of three nodes.
    fn tip_4534() -> Domain {
        let pts = [
            (92.94625734282268, 92.85961078760978),
            (92.91969241764326, 92.61561526198065),
            (92.89283044321107, 92.36889137600113),
            (92.86566809791843, 92.11940862111912),
            (92.83820202301548, 91.86713614763563),
            (92.81042882219474, 91.61204276089002),
            (92.78234506117118, 91.35409691740261),
            (92.75394726725762, 91.0932667209743),
            (92.72523192893517, 90.82951991874232),
            (92.69619549541918, 90.56282389719208),
            (92.66683437622004, 90.29314567812436),
            (92.63714494069929, 90.02045191457742),
            (92.60712351762061, 89.74470888670342),
            (92.88414313048483, 89.68501108364477),
            (93.16116274334905, 89.62531328058611),
            (93.43818235621328, 89.56561547752744),
            (93.7152019690775, 89.50591767446879),
            (93.64213889673488, 89.8245766704147),
            (93.57084459406536, 90.13552131285726),
            (93.5012762412688, 90.43893835707637),
            (93.43339205516122, 90.73501003722973),
            (93.36715126407962, 91.02391417580388),
            (93.30251408339423, 91.30582429041546),
            (93.23944169161362, 91.58090969802691),
            (93.1778962070683, 91.8493356166394),
            (93.1178406651587, 92.11126326452367),
            (93.05923899615405, 92.36684995704883),
            (93.00205600352866, 92.61624920116682),
        ];
        let pts = pts.iter().map(|&(x, y)| Point::new(x, y)).collect();
        Domain::from_loops("tip_4534", vec![pts])
    }

    /// 6-loops that paving left in thin tips of random domains: the tip, two nodes down one
    /// side and three down the other (the row's last element joined the third node of one
    /// side to the second of the other), all boundary nodes on nearly straight sides. Each
    /// split or centred template gives one of the side nodes a single quad with a flat
    /// corner (180° in domain 4534; 165°–180° in 4568, where such a split's worst QEAS is
    /// below the ladder's, set by the tip's 16° corner); the ladder gives every side node
    /// two quads.
    #[test]
    fn a_thin_tips_six_loop_is_closed_by_a_ladder() {
        let tip = tip_4534().loops[0].points.clone();
        let loop_4534: Vec<Point> = [26, 27, 0, 1, 2, 3].iter().map(|&i| tip[i]).collect();
        let loop_4568 = [
            (4911.637013512347, -482.7418292631854),
            (4932.663402719603, -482.76011596428987),
            (4945.556041548805, -470.4153001238907),
            (4957.951237462343, -458.54679027998543),
            (4942.89982156043, -466.4098086670002),
            (4927.465002375529, -474.47312097210386),
        ]
        .map(|(x, y)| Point::new(x, y));
        for (name, pts, tip) in [(4534, loop_4534, 2), (4568, loop_4568.to_vec(), 3)] {
            let (mut front, mut mesh) = front_of(&Domain::from_loops("tip6", vec![pts.clone()]));
            let nodes: Vec<Option<NodeId>> = (0..6).map(|i| Some(NodeId(i))).collect();
            assert!(small_loop_closable(&mesh, &pts, &nodes), "{name}");
            let lp = front.loop_ids().next().unwrap();
            assert!(
                close_small(&mut front, &mut mesh, lp, CloseMode::Valid),
                "{name}"
            );
            let new = mesh.live_nodes().filter(|&n| !mesh.is_fixed(n)).count();
            assert_eq!((new, mesh.quad_count()), (2, 4), "{name}");
            for q in 0..4 {
                let q = mesh.quad(crate::mesh::QuadId(q));
                let p = q.map(|n| mesh.pos(n));
                assert!(is_strictly_convex(&p), "{name}: {q:?}");
                for k in 0..4 {
                    assert!(
                        !mesh.is_fixed(q[k])
                            || !crate::geom::too_flat_for_boundary(
                                p[(k + 3) % 4],
                                p[k],
                                p[(k + 1) % 4]
                            ),
                        "{name}: {q:?} leaves boundary node {} a flat corner",
                        q[k].0
                    );
                }
            }
            // Only the tip and the node across the loop from it hold a single quad.
            let single: Vec<u32> = (0..6)
                .filter(|&n| mesh.quads_of(NodeId(n)).len() == 1)
                .collect();
            let (a, b) = (tip, (tip + 3) % 6);
            assert_eq!(single, [a.min(b), a.max(b)], "{name}");
        }
    }

    /// Before the ladder, the tip of domain 4534 was meshed with a 180° corner at the first
    /// node down its side (QEAS 1).
    #[test]
    fn the_whole_pipeline_meshes_a_thin_tip_without_flat_corners() {
        let m = crate::mesh(&tip_4534(), &MeshOptions::default()).unwrap();
        let r = crate::quality::report(&m.points, &m.quads);
        assert_eq!(r.invalid_elements, 0);
        assert!(
            r.max_angle < crate::geom::MAX_BOUNDARY_CORNER_DEG,
            "{}",
            r.summary()
        );
    }

    /// The 6-loop left at the end of the paving of random domain 4704 (sliver: a curved
    /// channel about one element wide): one interior node and five boundary nodes down one
    /// side, three of them on a straight run (179°). Every template gives one of the three a
    /// single quad with that corner; a row inside the loop first lets the loop's nodes move.
    fn flat_six_4704() -> Domain {
        let pts = [
            (0.5572854907863096, 0.12113195417682807),
            (0.569941972118029, 0.11761634262841),
            (0.565705608287123, 0.12672514371125296),
            (0.5613476186076509, 0.1357763846001158),
            (0.5568687849680292, 0.14476844136724107),
            (0.5522699109378855, 0.15369970070338598),
        ];
        let pts = pts.iter().map(|&(x, y)| Point::new(x, y)).collect();
        Domain::from_loops("flat_six_4704", vec![pts])
    }

    #[test]
    fn a_six_loop_with_three_flat_boundary_nodes_gets_a_ring_first() {
        let (mut front, mut mesh) = front_of(&flat_six_4704());
        let lp = front.loop_ids().next().unwrap();
        assert!(!close_small(&mut front, &mut mesh, lp, CloseMode::Valid));
        assert_eq!(mesh.quad_count(), 0);
        assert!(close_small(&mut front, &mut mesh, lp, CloseMode::Tangled));
        // The whole pipeline gives every boundary node corners below 165°.
        let m = crate::mesh(&flat_six_4704(), &MeshOptions::default()).unwrap();
        for q in &m.quads {
            let p = q.map(|n| m.points[n as usize]);
            for k in (0..4).filter(|&k| (q[k] as usize) < m.n_boundary_nodes) {
                let a = crate::geom::interior_angle(p[(k + 3) % 4], p[k], p[(k + 1) % 4]);
                assert!(
                    a.to_degrees() < crate::geom::MAX_BOUNDARY_CORNER_DEG,
                    "quad {q:?}: {:.1}° at boundary node {}",
                    a.to_degrees(),
                    q[k]
                );
            }
        }
    }
}
