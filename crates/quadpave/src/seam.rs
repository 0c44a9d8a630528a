//! Step 5: pre-adjustment of the front (§3.3): seaming.
//!
//! Where the front folds to a small angle at an entry `x`, the two edges at `x` are sewn
//! together: the neighbours `a = prev(x)` and `b = next(x)` become one node (at their
//! midpoint, or at the one that is a boundary node), `x` leaves the front and the loop
//! shrinks by two. When the two edges differ much in length (the paper's transition seam),
//! the merged node is placed on the longer edge at the shorter edge's length from `x`, so
//! the element beside it keeps its size. A seam is refused when it would leave any element
//! non-convex or make the front cross itself.

use crate::front::{EntryId, Front};
use crate::geom::{is_strictly_convex, Point};
use crate::intersect::segment_hits_front;
use crate::mesh::{Mesh, NodeId, QuadId};

/// Seam below this angle at entries with few edges (FASTQ: 20°–30°).
pub const SEAM_ANGLE_DEG: f64 = 30.0;
/// Seam below this angle at entries with five or more mesh edges (FASTQ: 50°).
pub const SEAM_ANGLE_CROWDED_DEG: f64 = 55.0;
/// Length ratio above which the transition seam placement is used.
pub const TRANSITION_RATIO: f64 = 1.8;

/// Whether entry `x` wants a seam.
pub fn wants_seam(front: &Front, mesh: &Mesh, x: EntryId) -> bool {
    let deg = front.angle(mesh, x).to_degrees();
    if deg < SEAM_ANGLE_DEG {
        return true;
    }
    deg < SEAM_ANGLE_CROWDED_DEG && mesh.valence(front.node(x)) >= 5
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

/// Try to seam at entry `x`. Returns the entries to re-queue, or `None` if refused.
pub fn try_seam(front: &mut Front, mesh: &mut Mesh, x: EntryId) -> Option<Vec<EntryId>> {
    let lp = front.loop_of(x);
    if front.loop_len(lp) <= 4 {
        return None; // closure's job
    }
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
    // A seam that leaves four edges must leave a loop one element can close.
    if front.loop_len(lp) == 6 {
        let (e_before, e_after) = (front.prev(ea), front.next(eb));
        let mut nodes = vec![keep];
        nodes.extend(front.path_nodes(e_after, e_before));
        let pts: Vec<Point> = nodes
            .iter()
            .map(|&n| if n == keep { to } else { mesh.pos(n) })
            .collect();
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
