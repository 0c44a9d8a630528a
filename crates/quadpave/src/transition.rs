//! Step 3c: the special transition element of §3.1.2 (Figure 4b), for a fine front that
//! meets a much coarser one at a short distance.
//!
//! Pausing the coarse front (§3.1.2) lets the fine one catch up, but a fine front reaching
//! a coarse one still has three or more edges facing each coarse edge, and the closure there
//! makes fans of bad elements. The transition element turns three fine front edges
//! `f0 → f1 → f2 → f3` into one coarse edge `t0 → t1` one and a half rows further in:
//!
//! ```text
//!   t0 ─────────────── t1
//!   │ ╲      D      ╱ │
//!   │  m1 ───────── m2  │
//!   │ A │     B     │ C │
//!   f0 ─ f1 ─────── f2 ─ f3
//! ```
//!
//! four quads `A = (f0, f1, m1, t0)`, `B = (f1, f2, m2, m1)`, `C = (f2, f3, t1, m2)`,
//! `D = (m1, m2, t1, t0)`. The front `… f0 f1 f2 f3 …` becomes `… f0 t0 t1 f3 …`: the loop
//! keeps its length (and parity), the row over it has a third of the edges. It is the
//! standard 3-to-1 transition: `m1`, `m2` become 3-valent, `t0`, `t1` 5-valent, so it is
//! only used where the size difference is large and near (the paper: "if it is less than
//! absolutely necessary, the special element will not be inserted"): the driver
//! ([`crate::pave`]) tries it on a fine edge when the size field ([`crate::size::SizeField`])
//! lets elements grow [`SIZE_RATIO`] times coarser just ahead of it *and* a paused coarse
//! front waits within [`NEAR_FACTOR`] of its own edge length there.
//!
//! The paper's figure is not in its text; the template here is our reading of it. The raw
//! corners are at worst about 45° (QEAS 0.5); `m1`, `m2` are interior at once and the
//! smoother relaxes them.

use crate::front::{EntryId, Front};
use crate::geom::{is_strictly_convex, Point};
use crate::intersect::{front_node_inside, segment_hits_front};
use crate::mesh::Mesh;
use crate::quality::quad_angles;

/// The size field must allow elements this many times longer than a fine front edge for a
/// transition element there.
pub const SIZE_RATIO: f64 = 2.5;
/// "Short distance": how many of its edge lengths away a paused coarse front marks the
/// region where transition elements may be inserted.
pub const NEAR_FACTOR: f64 = 3.0;
/// Height of the coarse edge above the fine front, in fine edge lengths.
const HEIGHT: f64 = 1.5;
/// Height of the inner nodes `m1`, `m2`, and their shift towards the middle, in fine edge
/// lengths (the min–max QEAS shape of the template on a straight front).
const INNER_HEIGHT: f64 = 0.4;
const INNER_SHIFT: f64 = 0.22;
/// Front angles (degrees) accepted at the two inner nodes `f1`, `f2` and at the ends.
const INNER_ANGLE: (f64, f64) = (155.0, 205.0);
const END_ANGLE: (f64, f64) = (145.0, 235.0);
/// Front angles (degrees) at `f0` / `f3` where a row in progress turns: the corner beyond
/// is used as `t0` / `t1`.
const CLOSED_ANGLE: (f64, f64) = (60.0, 120.0);
/// The three fine edges must have about the same length.
const EDGE_RATIO: f64 = 1.6;
/// Smallest corner of a template quad (degrees).
const MIN_CORNER_DEG: f64 = 25.0;

/// The four quads `A, B, C, D` of the template on the fine side `f = [f0, f1, f2, f3]`,
/// the inner nodes `m = [m1, m2]` and the coarse side `t = [t0, t1]`, counter-clockwise (for
/// positions or node ids alike; the transplit seam uses it too).
pub fn template<T: Copy>(f: [T; 4], m: [T; 2], t: [T; 2]) -> [[T; 4]; 4] {
    [
        [f[0], f[1], m[0], t[0]],
        [f[1], f[2], m[1], m[0]],
        [f[2], f[3], t[1], m[1]],
        [m[0], m[1], t[1], t[0]],
    ]
}

/// Unit direction at entry `x` into the region, splitting its front angle in half.
fn bisector(front: &Front, mesh: &Mesh, x: EntryId) -> Point {
    let p = mesh.pos(front.node(x));
    let u = (mesh.pos(front.node(front.next(x))) - p).normalized();
    u.rotated((0.5 * front.angle(mesh, x)).sin_cos())
}

/// An outer corner `t0` / `t1` of the template.
#[derive(Copy, Clone, Debug)]
enum End {
    /// A new node at this position, above `f0` / `f3` (which stay on the front).
    New(Point),
    /// `f0` / `f3` is an end node (a row in progress turns there): the front node beyond it
    /// is the corner, and `f0` / `f3` leaves the front.
    Existing(EntryId),
}

/// The template on the fine edges `f0 → f1 → f2 → f3`, where `f1` is the entry `mid`.
struct Layout {
    f: [EntryId; 4],
    m: [Point; 2],
    t0: End,
    t1: End,
}

/// Lay the template out at `mid`, or `None` when the front there does not suit it.
fn layout(front: &Front, mesh: &Mesh, mid: EntryId) -> Option<Layout> {
    let f1 = mid;
    let f0 = front.prev(f1);
    let f2 = front.next(f1);
    let f3 = front.next(f2);
    if front.loop_len(front.loop_of(mid)) < 10 {
        return None; // leave small loops to closure
    }
    let deg = |x: EntryId| front.angle(mesh, x).to_degrees();
    let within = |d: f64, (lo, hi): (f64, f64)| d >= lo && d <= hi;
    if !(within(deg(f1), INNER_ANGLE) && within(deg(f2), INNER_ANGLE)) {
        return None;
    }
    let lens = [f0, f1, f2].map(|x| front.edge_len(mesh, x));
    let (lo, hi) = lens.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| {
        (lo.min(l), hi.max(l))
    });
    if !(lo > 0.0 && hi <= EDGE_RATIO * lo) {
        return None;
    }
    let s = (lens[0] + lens[1] + lens[2]) / 3.0;
    let pos = |x: EntryId| mesh.pos(front.node(x));
    // `side` is the front edge from `x` to `beyond` (the last element's side, when a row
    // turns at `x`).
    let end = |x: EntryId, beyond: EntryId, side: EntryId| {
        let d = deg(x);
        if within(d, END_ANGLE) {
            Some(End::New(pos(x) + bisector(front, mesh, x) * (HEIGHT * s)))
        } else if within(d, CLOSED_ANGLE) && front.edge_len(mesh, side) <= EDGE_RATIO * HEIGHT * s {
            Some(End::Existing(beyond))
        } else {
            None
        }
    };
    let t0 = end(f0, front.prev(f0), front.prev(f0))?;
    let t1 = end(f3, front.next(f3), f3)?;
    if matches!((t0, t1), (End::Existing(a), End::Existing(b)) if front.next(b) == a || a == b) {
        return None;
    }
    let u = (pos(f3) - pos(f0)).normalized();
    let m1 = pos(f1) + bisector(front, mesh, f1) * (INNER_HEIGHT * s) + u * (INNER_SHIFT * s);
    let m2 = pos(f2) + bisector(front, mesh, f2) * (INNER_HEIGHT * s) - u * (INNER_SHIFT * s);
    Some(Layout {
        f: [f0, f1, f2, f3],
        m: [m1, m2],
        t0,
        t1,
    })
}

/// Try the transition template with `mid` as the entry of `f1`. Returns the entries whose
/// neighbourhood changed, or `None` (nothing changed) when it does not fit.
pub fn try_transition(front: &mut Front, mesh: &mut Mesh, mid: EntryId) -> Option<Vec<EntryId>> {
    let lay = layout(front, mesh, mid)?;
    let [f0, f1, f2, f3] = lay.f;
    let [m1, m2] = lay.m;
    let [p0, p1, p2, p3] = lay.f.map(|x| mesh.pos(front.node(x)));
    let [n0, n1, n2, n3] = lay.f.map(|x| front.node(x));
    let corner = |t: End| match t {
        End::New(p) => (p, None),
        End::Existing(x) => (mesh.pos(front.node(x)), Some(front.node(x))),
    };
    let ((t0, nt0), (t1, nt1)) = (corner(lay.t0), corner(lay.t1));
    let quads = template([p0, p1, p2, p3], [m1, m2], [t0, t1]);
    for q in &quads {
        if !is_strictly_convex(q) || quad_angles(*q).min_angle < MIN_CORNER_DEG {
            return None;
        }
    }
    // The new front edges must not touch the front, and no front node may lie inside.
    let mut new_edges = vec![((t0, nt0), (t1, nt1))];
    if nt0.is_none() {
        new_edges.push(((p0, Some(n0)), (t0, None)));
    }
    if nt1.is_none() {
        new_edges.push(((t1, None), (p3, Some(n3))));
    }
    if new_edges
        .iter()
        .any(|&(a, b)| segment_hits_front(front, mesh, a, b))
    {
        return None;
    }
    let corners = [Some(n0), Some(n1), Some(n2), Some(n3), nt0, nt1];
    if quads
        .iter()
        .any(|q| front_node_inside(front, mesh, q, &corners))
    {
        return None;
    }

    // Build: nodes, quads, then the front `… t0 → t1 …`.
    let (a, b) = (mesh.add_node(m1), mesh.add_node(m2));
    let c = nt0.unwrap_or_else(|| mesh.add_node(t0));
    let d = nt1.unwrap_or_else(|| mesh.add_node(t1));
    for q in template([n0, n1, n2, n3], [a, b], [c, d]) {
        mesh.add_quad(q);
    }
    let lp = front.loop_of(mid);
    let row = front.row(f1).max(front.row(f2)) + 1;
    let mut seq = Vec::with_capacity(4);
    match lay.t0 {
        End::New(_) => {
            seq.push(f0);
            seq.push(front.new_entry(c, lp, row));
        }
        End::Existing(x) => seq.push(x),
    }
    match lay.t1 {
        End::New(_) => {
            seq.push(front.new_entry(d, lp, row));
            seq.push(f3);
        }
        End::Existing(x) => seq.push(x),
    }
    let mut len = front.loop_len(lp) + seq.len() - 2;
    for (x, gone) in [
        (f0, matches!(lay.t0, End::Existing(_))),
        (f1, true),
        (f2, true),
        (f3, matches!(lay.t1, End::Existing(_))),
    ] {
        if gone {
            front.kill(x);
            len -= 1;
        }
    }
    front.link_chain(mesh, &seq);
    front.set_loop_len(lp, len);
    front.set_head(lp, seq[0]);
    front.add_size(lp, t0.dist(t1));
    let (first, last) = (seq[0], seq[seq.len() - 1]);
    let mut touched = vec![front.prev(first)];
    touched.extend(&seq);
    touched.push(front.next(last));
    Some(touched)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Domain;

    /// A long rectangle, fine along the bottom: the template on three bottom edges.
    #[test]
    fn three_fine_edges_become_one_coarse_edge() {
        let mut pts = Vec::new();
        for i in 0..=10 {
            pts.push(Point::new(i as f64, 0.0));
        }
        for i in 1..=4 {
            pts.push(Point::new(10.0, i as f64));
        }
        for i in (0..10).rev() {
            pts.push(Point::new(i as f64, 4.0));
        }
        for i in (1..4).rev() {
            pts.push(Point::new(0.0, i as f64));
        }
        let n = pts.len();
        let d = Domain::from_loops("strip", vec![pts]);
        let mut mesh = Mesh::from_domain(&d);
        let mut front = Front::from_boundary(&mesh, &[n]);
        // f1 = node (4, 0): f0 … f3 = (3,0) … (6,0).
        let mid = EntryId(4);
        let touched = try_transition(&mut front, &mut mesh, mid).expect("template fits");
        assert_eq!(mesh.quad_count(), 4);
        let lp = front.loop_of(touched[1]);
        assert_eq!(front.loop_len(lp), n, "the loop keeps its length");
        front.sanity_check(&mesh).unwrap();
        // The coarse edge spans the three fine ones.
        let e_t0 = front.next(EntryId(3));
        let w = front.edge_len(&mesh, e_t0);
        assert!((w - 3.0).abs() < 1e-9, "{w}");
        for q in mesh.live_quads() {
            let p = mesh.quad(q).map(|v| mesh.pos(v));
            assert!(is_strictly_convex(&p));
        }
        // On a corner of the rectangle (angle 90°) it is refused.
        assert!(try_transition(&mut front, &mut mesh, EntryId(10)).is_none());
    }
}
