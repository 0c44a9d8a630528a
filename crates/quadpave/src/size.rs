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

use crate::classify::NodeClass;
use crate::front::{EntryId, Front};
use crate::mesh::Mesh;

/// The ratio beyond which L and L0 are averaged (the paper's 1.5).
pub const RATIO_LIMIT: f64 = 1.5;
/// How far (in edges) the upstream/downstream search goes before giving up.
pub const SEARCH_LIMIT: usize = 40;

/// The nearest edge, walking from `start` in one direction, with an end node at either end:
/// its length and the front distance to it.
///
/// Consecutive edges share a node, so each step classifies only the node it newly reaches
/// (algebraically, [`NodeClass::at`], no trigonometry), and the walk keeps the positions of
/// the three nodes around it: one entry and one position loaded per edge walked. The result
/// is that of classifying both ends of every edge with [`NodeClass::of_entry`].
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
    let pos = |x: EntryId| mesh.pos(front.node(x));
    let end = |a, b, c| NodeClass::at(a, b, c) == NodeClass::End;
    let mut dist = 0.0;
    if upstream {
        // Edge e runs from e to next(e); walking to prev(e), the node newly reached is e
        // (classified from prev(e), e, next(e)).
        let mut e = start;
        let nx = front.next(e);
        let (mut p_prev, mut p_cur, mut p_next) = (pos(front.prev(e)), pos(e), pos(nx));
        let mut found = end(p_prev, p_cur, p_next) || end(p_cur, p_next, pos(front.next(nx)));
        for k in 0..steps {
            let len = p_cur.dist(p_next);
            if k > 0 {
                found = end(p_prev, p_cur, p_next);
            }
            if found {
                return Some((len, dist + 0.5 * len));
            }
            dist += len;
            e = front.prev(e);
            (p_next, p_cur) = (p_cur, p_prev);
            p_prev = pos(front.prev(e));
        }
    } else {
        // Walking to next(e), the node newly reached is next(e) (classified from e,
        // next(e), next(next(e))).
        let mut nn = front.next(front.next(start));
        let (mut p_cur, mut p_next, mut p_nn) = (pos(start), pos(front.next(start)), pos(nn));
        let mut found = end(pos(front.prev(start)), p_cur, p_next) || end(p_cur, p_next, p_nn);
        for k in 0..steps {
            let len = p_cur.dist(p_next);
            if k > 0 {
                found = end(p_cur, p_next, p_nn);
            }
            if found {
                return Some((len, dist + 0.5 * len));
            }
            dist += len;
            nn = front.next(nn);
            (p_cur, p_next) = (p_next, p_nn);
            p_nn = pos(nn);
        }
    }
    None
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point;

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
        let mut seed = 0x0123_4567_89ab_cdefu64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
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
    fn the_ratio_rule() {
        assert_eq!(combine(Some(1.2), 1.0), 1.0);
        assert_eq!(combine(Some(2.0), 1.0), 1.5);
        assert_eq!(combine(Some(0.5), 1.0), 0.75);
        assert_eq!(combine(None, 1.0), 1.0);
    }
}
