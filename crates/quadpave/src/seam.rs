//! Step 5: pre-adjustment of the front (§3.3): seaming.
//!
//! Where the front folds to a small angle at an entry `x`, the two edges at `x` are sewn
//! together: the neighbours `a = prev(x)` and `b = next(x)` become one node (at their
//! midpoint, or at the one that is a boundary node), `x` leaves the front and the loop
//! shrinks by two. When the two edges differ much in length (the paper's transition seam),
//! the merged node is placed on the longer edge at the shorter edge's length from `x`, so
//! the element beside it keeps its size. A seam is refused when it would leave any element
//! non-convex or make the front cross itself.
//!
//! When one edge is over [`TRANSPLIT_RATIO`] times the other (the paper's transplit seam,
//! FASTQ's wedge before a pinch), the long edge is split first: the element behind it is
//! remeshed by the 3-to-1 template ([`crate::transition`]'s four quads), which puts two
//! nodes on the long edge, and the seam then joins the short edge to a third of the long
//! one. If that seam is refused the split is undone. Where the edges at a node differ that
//! much without a small angle, the driver splits the long edge alone after each element
//! ([`split_long_edge`]), so that a coarse edge next to a fine one does not become the side
//! of a stretched element.

use crate::front::{EntryId, Front};
use crate::geom::{is_strictly_convex, Point};
use crate::intersect::segment_hits_front;
use crate::mesh::{Mesh, NodeId, QuadId};
use crate::transition::template;

/// Seam below this angle at entries with few edges (FASTQ: 20°–30°).
pub const SEAM_ANGLE_DEG: f64 = 30.0;
/// Seam below this angle at entries with five or more mesh edges (FASTQ: 50°).
pub const SEAM_ANGLE_CROWDED_DEG: f64 = 55.0;
/// Length ratio above which the transition seam placement is used.
pub const TRANSITION_RATIO: f64 = 1.8;
/// Length ratio above which the long edge is split before seaming (FASTQ: 2.5).
pub const TRANSPLIT_RATIO: f64 = 2.5;
/// Largest aspect ratio of the quads a split on a length ratio alone may make.
pub const SPLIT_MAX_ASPECT: f64 = 4.0;
/// Loops up to this length get their orientation checked before a seam (a longer loop
/// holds far more area than the two thin triangles the merged node sweeps).
const SMALL_LOOP: usize = 12;
/// Smallest corner (degrees) of the quads of a transplit.
const TRANSPLIT_MIN_CORNER_DEG: f64 = 15.0;
/// Whether entry `x` wants a seam.
pub fn wants_seam(front: &Front, mesh: &Mesh, x: EntryId) -> bool {
    let at = |e: EntryId| mesh.pos(front.node(e));
    if clearly_wider_than_crowded(at(front.prev(x)), at(x), at(front.next(x))) {
        return false;
    }
    let deg = front.angle(mesh, x).to_degrees();
    if deg < SEAM_ANGLE_DEG {
        return true;
    }
    deg < SEAM_ANGLE_CROWDED_DEG && mesh.valence(front.node(x)) >= 5
}

/// Whether the interior angle at `b` of `a → b → c` is clearly over
/// [`SEAM_ANGLE_CROWDED_DEG`] (by about 0.01°), from the signs of the sine and cosine
/// [`interior_angle`](crate::geom::interior_angle) takes the arctangent of: at or past
/// 180° when the sine is not positive, else over 55° when the cotangent is under 0.7
/// (cot 55° = 0.7002). Most front corners are, and the arctangent there is mostly of a
/// corner that changes again before anything else asks for it.
#[inline]
fn clearly_wider_than_crowded(a: Point, b: Point, c: Point) -> bool {
    let (u, v) = (a - b, c - b);
    let (s, co) = (v.cross(u), v.dot(u));
    s <= 0.0 || co < 0.7 * s
}

fn quad_convex(
    mesh: &Mesh,
    q: QuadId,
    moved: NodeId,
    to: Point,
    drop: NodeId,
    keep: NodeId,
) -> bool {
    let n = mesh.quad(q).map(|v| if v == drop { keep } else { v });
    // A quad that would hold the merged node twice collapses.
    for i in 0..4 {
        if n[i] == n[(i + 1) % 4] || n[i] == n[(i + 2) % 4] {
            return false;
        }
    }
    let p = n.map(|v| if v == moved { to } else { mesh.pos(v) });
    is_strictly_convex(&p)
}

/// Whether the corner at node `at` of quad `q` (which holds `at`) is too flat for a boundary
/// node ([`crate::geom::too_flat_for_boundary`]) with the seam's merged node (`keep`, moved
/// to `to`) in place of `drop`.
fn too_flat_after(
    mesh: &Mesh,
    q: QuadId,
    at: NodeId,
    keep: NodeId,
    to: Point,
    drop: NodeId,
) -> bool {
    let n = mesh.quad(q).map(|v| if v == drop { keep } else { v });
    let p = n.map(|v| if v == keep { to } else { mesh.pos(v) });
    let i = n.iter().position(|&v| v == at).unwrap_or(0);
    crate::geom::too_flat_for_boundary(p[(i + 3) % 4], p[i], p[(i + 1) % 4])
}

/// Try to seam at entry `x` (splitting a much longer edge first: the transplit seam, when
/// its thirds stay at least `split_floor` long — the driver passes a fraction of the size
/// field there, so that splits never carry a fine size into a coarse region without end;
/// `f64::INFINITY` for no split). Returns the entries to re-queue, or `None` if refused
/// (nothing changed).
pub fn try_seam(
    front: &mut Front,
    mesh: &mut Mesh,
    x: EntryId,
    split_floor: f64,
) -> Option<Vec<EntryId>> {
    let lp = front.loop_of(x);
    if front.loop_len(lp) <= 4 {
        return None; // closure's job
    }
    if let Some(before) = wants_split(front, mesh, x, || split_floor) {
        if let Some(out) = transplit(front, mesh, x, before) {
            return Some(out);
        }
    }
    seam_at(front, mesh, x)
}

/// The transplit seam at `x`: split the long front edge at `x` (the one before `x` when
/// `before`) into three, then seam; undone if the seam is refused.
fn transplit(front: &mut Front, mesh: &mut Mesh, x: EntryId, before: bool) -> Option<Vec<EntryId>> {
    let split = split_long_edge(front, mesh, x, before, f64::INFINITY)?;
    if let Some(mut out) = seam_at(front, mesh, x) {
        out.extend(split.entries().into_iter().filter(|&y| front.alive(y)));
        return Some(out);
    }
    split.undo(front, mesh);
    None
}

/// A long front edge split in three by [`split_long_edge`], with what it takes to undo it.
pub struct Split {
    /// The front entries p → e2 → e1 → q along the old edge p → q.
    ents: [EntryId; 4],
    len: usize,
    quad: QuadId,
    old: [NodeId; 4],
    added: [QuadId; 3],
    nodes: [NodeId; 4],
}

impl Split {
    /// The entries along the old edge, to re-queue.
    pub fn entries(&self) -> Vec<EntryId> {
        self.ents.to_vec()
    }

    fn undo(self, front: &mut Front, mesh: &mut Mesh) {
        // The front first (its edges are filed by position), then the mesh.
        let [p, e2, e1, q] = self.ents;
        let lp = front.loop_of(p);
        front.kill(e1);
        front.kill(e2);
        front.link(mesh, p, q);
        front.set_loop_len(lp, self.len);
        for qd in self.added.into_iter().rev() {
            mesh.remove_quad(qd);
        }
        mesh.replace_quad(self.quad, self.old);
        for n in self.nodes.into_iter().rev() {
            mesh.remove_node(n);
        }
        mesh.trim_dead_tail();
    }
}

/// Split the long front edge at `x` (the one before `x` when `before`) into three by
/// remeshing the element behind it with the 3-to-1 template ([`crate::transition`]'s four
/// quads), which puts two nodes on the edge; `None` (nothing changed) when the edge has no
/// element behind it or the template's quads would be poor: a corner under
/// `TRANSPLIT_MIN_CORNER_DEG` or an aspect ratio over `max_aspect` (a thin element behind
/// the edge, along the boundary say, would become thinner slivers).
pub fn split_long_edge(
    front: &mut Front,
    mesh: &mut Mesh,
    x: EntryId,
    before: bool,
    max_aspect: f64,
) -> Option<Split> {
    // The long edge runs p → q on the front; its element runs q → p.
    let (p, q) = if before {
        (front.prev(x), x)
    } else {
        (x, front.next(x))
    };
    let (np, nq) = (front.node(p), front.node(q));
    let behind: Vec<QuadId> = mesh.edge_quads(np, nq).collect();
    let &[quad] = behind.as_slice() else {
        return None;
    };
    let old = mesh.quad(quad);
    let i = (0..4).find(|&i| old[i] == nq && old[(i + 1) % 4] == np)?;
    let u = [0, 1, 2, 3].map(|k| old[(i + k) % 4]);
    let c = u.map(|n| mesh.pos(n));
    // Bilinear map of the element, u0 → u1 along the long edge, u3 → u2 opposite.
    let at = |s: f64, t: f64| {
        c[0] * ((1.0 - s) * (1.0 - t))
            + c[1] * (s * (1.0 - t))
            + c[2] * (s * t)
            + c[3] * ((1.0 - s) * t)
    };
    let (w1, w2) = (c[0].lerp(c[1], 1.0 / 3.0), c[0].lerp(c[1], 2.0 / 3.0));
    let (m1, m2) = (at(0.4, 0.3), at(0.6, 0.3));
    let quads = template([c[0], w1, w2, c[1]], [m1, m2], [c[3], c[2]]);
    if !quads.iter().all(|q| {
        let quality = crate::quality::quad_quality(*q);
        is_strictly_convex(q)
            && quality.min_angle >= TRANSPLIT_MIN_CORNER_DEG
            && quality.aspect_ratio <= max_aspect
    }) {
        return None;
    }
    let [a1, a2, b1, b2] = [w1, w2, m1, m2].map(|pt| mesh.add_node(pt));
    let [first, rest @ ..] = template([u[0], a1, a2, u[1]], [b1, b2], [u[3], u[2]]);
    mesh.replace_quad(quad, first);
    let added = rest.map(|q| mesh.add_quad(q));
    let lp = front.loop_of(x);
    let len = front.loop_len(lp);
    let row = front.row(p).max(front.row(q));
    let e2 = front.new_entry(a2, lp, row);
    let e1 = front.new_entry(a1, lp, row);
    front.link(mesh, p, e2);
    front.link(mesh, e2, e1);
    front.link(mesh, e1, q);
    front.set_loop_len(lp, len + 2);
    Some(Split {
        ents: [p, e2, e1, q],
        len,
        quad,
        old,
        added,
        nodes: [a1, a2, b1, b2],
    })
}

/// Whether the two front edges at entry `x` differ in length by more than
/// [`TRANSPLIT_RATIO`] (§3.3's bad length ratio), a third of the long one staying at least
/// `floor()` long (asked only then), and which is the long one (`Some(true)`: the one before
/// `x`). With a small angle it makes the seam a transplit seam; alone, the driver splits the
/// long edge.
pub fn wants_split(
    front: &Front,
    mesh: &Mesh,
    x: EntryId,
    floor: impl FnOnce() -> f64,
) -> Option<bool> {
    let (la, lb) = (front.edge_len(mesh, front.prev(x)), front.edge_len(mesh, x));
    let long = la.max(lb);
    ((la > TRANSPLIT_RATIO * lb || lb > TRANSPLIT_RATIO * la) && long / 3.0 >= floor())
        .then_some(la > lb)
}

/// The seam itself at `x` (see the module docs).
fn seam_at(front: &mut Front, mesh: &mut Mesh, x: EntryId) -> Option<Vec<EntryId>> {
    let lp = front.loop_of(x);
    let ea = front.prev(x);
    let eb = front.next(x);
    let (na, nb, nx) = (front.node(ea), front.node(eb), front.node(x));
    if na == nb
        || front.entries_at(na) != 1
        || front.entries_at(nb) != 1
        || front.entries_at(nx) != 1
    {
        return None;
    }
    if mesh.is_fixed(na) && mesh.is_fixed(nb) {
        return None;
    }
    // Already joined in the mesh: merging would collapse an element.
    if mesh
        .quads_of(na)
        .iter()
        .any(|q| mesh.quad(*q).contains(&nb))
    {
        return None;
    }
    let (pa, pb, px) = (mesh.pos(na), mesh.pos(nb), mesh.pos(nx));
    // The sliver being sewn shut must be empty of other front parts.
    if crate::intersect::front_node_inside(
        front,
        mesh,
        &[px, pb, pa],
        &[Some(nx), Some(nb), Some(na)],
    ) {
        return None;
    }
    let (la, lb) = (pa.dist(px), pb.dist(px));
    // Which node survives and where it goes.
    let (keep, drop, to) = if mesh.is_fixed(na) {
        (na, nb, pa)
    } else if mesh.is_fixed(nb) {
        (nb, na, pb)
    } else if la > TRANSITION_RATIO * lb {
        // Transition seam: put the node on the long edge, at the short edge's length.
        (na, nb, px.lerp(pa, (lb / la).max(0.5)))
    } else if lb > TRANSITION_RATIO * la {
        (nb, na, px.lerp(pb, (la / lb).max(0.5)))
    } else {
        (na, nb, pa.lerp(pb, 0.5))
    };
    // A small loop must keep its orientation (with the merged node moved, the rest of a
    // small loop can end up on the other side of it, turning the loop inside out without
    // any crossing); one left with four edges must be closable by one element.
    if front.loop_len(lp) <= SMALL_LOOP {
        let (e_before, e_after) = (front.prev(ea), front.next(eb));
        let mut nodes = vec![keep];
        nodes.extend(front.path_nodes(e_after, e_before));
        let pts: Vec<Point> = nodes
            .iter()
            .map(|&n| if n == keep { to } else { mesh.pos(n) })
            .collect();
        if crate::geom::signed_area(&pts) <= 0.0 {
            return None;
        }
        let nodes: Vec<Option<NodeId>> = nodes.into_iter().map(Some).collect();
        if !crate::closure::four_loop_closable(mesh, &pts, &nodes) {
            return None;
        }
    }
    // Every element at either node must stay strictly convex.
    let quads: Vec<QuadId> = mesh
        .quads_of(na)
        .iter()
        .chain(mesh.quads_of(nb))
        .copied()
        .collect();
    if !quads
        .iter()
        .all(|&q| quad_convex(mesh, q, keep, to, drop, keep))
    {
        return None;
    }
    // A boundary node held by one element keeps it for good: a seam there must not flatten
    // its corner (at a flat boundary node it would become 180°).
    if let &[lone] = mesh.quads_of(nx) {
        if mesh.is_fixed(nx) && too_flat_after(mesh, lone, nx, keep, to, drop) {
            return None;
        }
    }
    // The front edges at the merged node must not cross the front.
    let (e_before, e_after) = (front.prev(ea), front.next(eb));
    let (pbefore, pafter) = (
        mesh.pos(front.node(e_before)),
        mesh.pos(front.node(e_after)),
    );
    let old = mesh.pos(keep);
    if !mesh.is_fixed(keep) {
        mesh.set_pos(keep, to);
    }
    let crossing = segment_hits_front(
        front,
        mesh,
        (pbefore, Some(front.node(e_before))),
        (to, Some(keep)),
    ) || segment_hits_front(
        front,
        mesh,
        (to, Some(keep)),
        (pafter, Some(front.node(e_after))),
    );
    // (Stale edges at x are still filed, so this may refuse a good seam, never pass a bad one.)
    if crossing {
        if !mesh.is_fixed(keep) {
            mesh.set_pos(keep, old);
        }
        return None;
    }
    // Rewire the mesh: every quad of `drop` now uses `keep`.
    for q in mesh.quads_of(drop).to_vec() {
        let n = mesh.quad(q).map(|v| if v == drop { keep } else { v });
        mesh.replace_quad(q, n);
    }
    mesh.remove_node(drop);
    // Rewire the front: … e_before → (keep) → e_after …, x and the second entry leave.
    let (stay, gone) = if keep == na { (ea, eb) } else { (eb, ea) };
    front.kill(x);
    front.kill(gone);
    if keep == na {
        front.link(mesh, ea, e_after);
    } else {
        front.link(mesh, e_before, eb);
    }
    front.refile_around(mesh, stay);
    let len = front.loop_len(lp) - 2;
    front.set_loop_len(lp, len);
    front.set_head(lp, stay);
    Some(vec![e_before, stay, e_after])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{apply, Candidate, Corner};
    use crate::Domain;

    /// `clearly_wider_than_crowded` claims a corner only where the arctangent puts it at
    /// 55° or more (also within 0.02° of 55° and at 0°, 180° and 360°), and it claims every
    /// corner from 55.1° on.
    #[test]
    fn a_corner_clearly_wider_than_the_seam_angles_is_wide_by_the_arctangent() {
        let mut rng = crate::testing::Rng::new(55);
        let b = Point::new(0.3, -0.7);
        let mut claimed = 0;
        for k in 0..200_000 {
            let deg = match k % 4 {
                0 => SEAM_ANGLE_CROWDED_DEG + rng.range(-0.02, 0.02),
                1 => [0.0, 180.0, 360.0][k % 3],
                _ => rng.range(0.0, 360.0),
            };
            let base = rng.range(0.0, std::f64::consts::TAU);
            let (r1, r2) = (rng.range(0.1, 10.0), rng.range(0.1, 10.0));
            let c = b + Point::new(base.cos(), base.sin()) * r1;
            let t = base + deg.to_radians();
            let a = b + Point::new(t.cos(), t.sin()) * r2;
            let exact = crate::geom::interior_angle(a, b, c).to_degrees();
            if clearly_wider_than_crowded(a, b, c) {
                claimed += 1;
                assert!(exact >= SEAM_ANGLE_CROWDED_DEG, "{deg}° measured {exact}°");
            } else {
                assert!(exact < 55.1, "{deg}° measured {exact}° not claimed");
            }
        }
        assert!(claimed > 100_000, "{claimed}");
    }

    /// A boundary corner of 100° at `j` with a short boundary edge after it; an element
    /// on the edge before `j` leaves 20° at `j` between its side (three times longer) and
    /// that short edge: the side is split in three, then seamed.
    /// A 20° tip x with free neighbours a (10 away, along 20°) and b (along 0°): a plain
    /// seam merges a and b at their midpoint when the edges are alike, a transition seam
    /// keeps the merged node on the longer edge when b is only 4 away; either way x leaves
    /// the front and the loop loses two edges.
    #[test]
    fn a_small_angle_is_seamed_plainly_or_as_a_transition() {
        let (s20, c20) = 20f64.to_radians().sin_cos();
        let seam = |lb: f64| {
            let a = Point::new(10.0 * c20, 10.0 * s20);
            let b = Point::new(lb, 0.0);
            let pts = vec![
                Point::new(0.0, 0.0),
                b,
                Point::new(14.0, 0.0),
                Point::new(14.0, 8.0),
                Point::new(8.0, 8.0),
                a,
            ];
            let d = Domain::from_loops("tip", vec![pts]);
            let mut mesh = Mesh::from_domain(&d);
            let mut front = Front::from_boundary(&mesh, &[6]);
            let x = EntryId(0);
            assert!(wants_seam(&front, &mesh, x));
            // Free nodes in place of the neighbours (boundary nodes never move).
            for e in [front.prev(x), front.next(x)] {
                let free = mesh.add_node(mesh.pos(front.node(e)));
                front.set_node(&mesh, e, free);
            }
            let ea = front.prev(x);
            try_seam(&mut front, &mut mesh, x, f64::INFINITY).expect("seam");
            assert!(!front.alive(x));
            assert_eq!(front.loop_len(front.loop_of(ea)), 4);
            front.sanity_check(&mesh).unwrap();
            mesh.pos(front.node(ea))
        };
        let mid = Point::new(0.5 * (10.0 * c20 + 10.0), 5.0 * s20);
        assert!(seam(10.0).dist(mid) < 1e-12, "{:?}", seam(10.0));
        // 10 / 4 = 2.5 > 1.8: on the long edge, half way (its length clamped to half).
        let on_long = Point::new(5.0 * c20, 5.0 * s20);
        assert!(seam(4.0).dist(on_long) < 1e-12, "{:?}", seam(4.0));
    }

    /// A domain with one element on its bottom edge, whose side from (4, 0) is 3 long and
    /// meets the boundary edge of length 1 at a 20° corner (entry 1).
    fn element_beside_a_short_edge() -> (Front, Mesh, usize) {
        let (s80, c80) = 80f64.to_radians().sin_cos();
        let pts = vec![
            Point::new(0.0, 0.0),
            Point::new(4.0, 0.0),
            Point::new(4.0 + c80, s80),
            Point::new(6.0, 5.0),
            Point::new(6.0, 9.0),
            Point::new(-2.0, 9.0),
            Point::new(-2.0, 4.0),
            Point::new(-1.0, 1.0),
        ];
        let n = pts.len();
        let d = Domain::from_loops("corner", vec![pts]);
        let mut mesh = Mesh::from_domain(&d);
        let mut front = Front::from_boundary(&mesh, &[n]);
        let cand = Candidate {
            e: EntryId(0),
            left: Corner::New(Point::new(3.0 * c80, 3.0 * s80)),
            right: Corner::New(Point::new(4.0 - 3.0 * c80, 3.0 * s80)),
            score: 0.0,
        };
        apply(&mut front, &mut mesh, &cand, &mut Vec::new());
        (front, mesh, n)
    }

    /// §3.3's bad length ratio: the 3-long edge before entry 1 (beside a 1-long edge) is
    /// split in three by the element behind it, and the ratio is gone.
    #[test]
    fn a_long_edge_beside_a_short_one_is_split_in_three() {
        let (mut front, mut mesh, n) = element_beside_a_short_edge();
        let x = EntryId(1);
        assert_eq!(wants_split(&front, &mesh, x, || 0.5), Some(true));
        assert_eq!(
            wants_split(&front, &mesh, x, || 1.5),
            None,
            "a third under the floor"
        );
        // The element behind is 4 × 3: its template quads are too thin for a split on the
        // ratio alone (the transplit seam allows them), and a refusal changes nothing.
        assert!(split_long_edge(&mut front, &mut mesh, x, true, SPLIT_MAX_ASPECT).is_none());
        assert_eq!(
            (front.loop_len(front.loop_of(x)), mesh.quad_count()),
            (n + 2, 1)
        );
        let split = split_long_edge(&mut front, &mut mesh, x, true, f64::INFINITY).expect("split");
        assert_eq!(split.entries().len(), 4);
        assert_eq!(front.loop_len(front.loop_of(x)), n + 4);
        assert_eq!(mesh.quad_count(), 4);
        assert!((front.edge_len(&mesh, front.prev(x)) - 1.0).abs() < 1e-9);
        assert_eq!(wants_split(&front, &mesh, x, || 0.0), None);
        front.sanity_check(&mesh).unwrap();
        for q in mesh.live_quads() {
            assert!(is_strictly_convex(&mesh.quad_points(q)), "{q:?}");
        }
    }

    #[test]
    fn a_long_edge_is_split_before_the_seam() {
        let (mut front, mut mesh, n) = element_beside_a_short_edge();
        let x = EntryId(1);
        let deg = front.angle(&mesh, x).to_degrees();
        assert!(
            (deg - 20.0).abs() < 1e-9 && wants_seam(&front, &mesh, x),
            "{deg}"
        );
        let lp = front.loop_of(x);
        assert_eq!(front.loop_len(lp), n + 2);
        let before = mesh.pos(front.node(front.prev(x)));
        try_seam(&mut front, &mut mesh, x, 0.0).expect("transplit seam");
        // Split into the template's four quads (two more front edges), then two edges sewn.
        assert_eq!(mesh.quad_count(), 4);
        assert_eq!(front.loop_len(lp), n + 2);
        front.sanity_check(&mesh).unwrap();
        for q in mesh.live_quads() {
            assert!(is_strictly_convex(&mesh.quad_points(q)), "{q:?}");
        }
        // The far node of the long edge stayed where it was (the seam used a third of it).
        assert!(mesh.live_nodes().any(|v| mesh.pos(v) == before));
    }
}
