//! Edge swap (our reading of the paper's "4-2 transform"): the two quads `u,v,p1,p2` and
//! `v,u,p3,p4` on an interior edge `u-v` form a hexagon; it is re-split along `p1-p3` or
//! `p2-p4`. `u` and `v` lose a quad, the new diagonal's ends gain one. Done only when it
//! lowers the valence deviation (e.g. a 5-5 edge between two 3-valent corners).

use super::{has_edge, quad_live, Ctx, Op, Txn};
use crate::mesh::{Mesh, NodeId, QuadId};

/// Do every edge swap that lowers the valence deviation; returns how many were done.
pub fn swap_edges(mesh: &mut Mesh) -> usize {
    let mut ctx = Ctx::new(mesh, &super::CleanupOptions::default());
    run(mesh, &mut ctx)
}

pub(crate) fn run(mesh: &mut Mesh, ctx: &mut Ctx) -> usize {
    let mut done = 0;
    // No new diagonal end lowers the deviation by more than the floor: an edge whose ends'
    // losses are not outweighed by two such gains has no swap worth looking at (most edges
    // between two regular nodes, unless a doublet or a boundary node far under its ideal
    // count is somewhere). A swap lowers only the gains of its edge's ends, which lose a
    // quad: the floor is lowered to theirs after each. It may then lie below the lowest
    // gain, which only lets edges without a lowering swap be looked at.
    //
    // A later run starts from the last run's floor, lowered to the gains of the nodes
    // changed since (a node not changed since still has its gain from then): a bound, not
    // a scan of every node, unless it is under −1, where it would let every edge at a
    // regular node be looked at and the scan finds the lowest gain itself.
    let bound = ctx
        .swap_floor
        .map(|f| f.min(ctx.lowest_logged_gain(mesh, Op::Swap)));
    let cands = ctx.work(mesh, Op::Swap, true, |mesh, q| mesh.quad_alive(QuadId(q)));
    let mut floor = match bound {
        Some(b) if b >= -1 => b,
        _ => lowest_gain(mesh, ctx),
    };
    debug_assert!(floor <= lowest_gain(mesh, ctx));
    for q in cands {
        if !quad_live(mesh, q) {
            continue;
        }
        let q = QuadId(q);
        if !ctx.must_try(mesh, Op::Swap, true, q.0) {
            continue;
        }
        for k in 0..4 {
            if !quad_live(mesh, q.0) {
                break;
            }
            let v = mesh.quad(q);
            let (u, w) = (v[k], v[(k + 1) % 4]);
            // Each interior edge is seen from both of its quads; take it once.
            if u < w
                && ctx.dev_change(mesh, u, -1) + ctx.dev_change(mesh, w, -1) + 2 * floor < 0
                && try_edge(mesh, ctx, u, w)
            {
                done += 1;
                floor = floor
                    .min(ctx.dev_change(mesh, u, 1))
                    .min(ctx.dev_change(mesh, w, 1));
                debug_assert!(floor <= lowest_gain(mesh, ctx));
                break;
            }
        }
    }
    ctx.swap_floor = Some(floor);
    ctx.stats.swaps += done;
    done
}

/// The lowest change of a node's deviation on gaining a quad, over the mesh.
fn lowest_gain(mesh: &Mesh, ctx: &Ctx) -> i64 {
    mesh.live_nodes()
        .filter(|&n| !mesh.quads_of(n).is_empty())
        .map(|n| ctx.dev_change(mesh, n, 1))
        .min()
        .unwrap_or(0)
}

/// The hexagon around edge `u-v`: quads `u,v,p1,p2` and `v,u,p3,p4`. `None` unless exactly two
/// quads share the edge, one on each side, and the six nodes differ.
fn hexagon(mesh: &Mesh, u: NodeId, v: NodeId) -> Option<(QuadId, QuadId, [NodeId; 4])> {
    let (mut left, mut right, mut count) = (None, None, 0);
    for &q in mesh.quads_of(u) {
        let n = mesh.quad(q);
        // Most of u's quads do not hold v: dismissed before u's place is looked for.
        if !n.contains(&v) {
            continue;
        }
        let k = n.iter().position(|&x| x == u)?;
        let (next, far, prev) = (n[(k + 1) % 4], n[(k + 2) % 4], n[(k + 3) % 4]);
        if next == v {
            // u, v, p1, p2
            count += 1;
            left = left.or(Some((q, [far, prev])));
        } else if prev == v {
            // v, u, p3, p4
            count += 1;
            right = right.or(Some((q, [next, far])));
        }
    }
    let (Some((q1, [p1, p2])), Some((q2, [p3, p4])), 2) = (left, right, count) else {
        return None;
    };
    // u, v, p1, p2 are the corners of one quad, u, v, p3, p4 of the other.
    let first = [u, v, p1, p2];
    if p1 == p2
        || p3 == p4
        || p1 == u
        || p1 == v
        || p2 == u
        || p2 == v
        || first.contains(&p3)
        || first.contains(&p4)
    {
        return None;
    }
    Some((q1, q2, [p1, p2, p3, p4]))
}

/// Whether a node keeps enough quads after losing one.
fn can_lose(mesh: &Mesh, n: NodeId) -> bool {
    mesh.quads_of(n).len() > if mesh.is_fixed(n) { 1 } else { 3 }
}

/// The swaps of edge `u-v` that are possible (at most two), as (change of the valence
/// deviation, the two new quads), best first.
#[cfg(test)]
pub(crate) fn options(
    mesh: &Mesh,
    ctx: &Ctx,
    u: NodeId,
    v: NodeId,
) -> impl Iterator<Item = (i64, [[NodeId; 4]; 2])> {
    let mut out = Vec::with_capacity(2);
    options_within(mesh, ctx, u, v, i64::MAX, &mut |g, quads| {
        out.push((g, quads));
        i64::MAX
    });
    out.into_iter()
}

/// [`options`] handed to `take` best first, leaving out those that change the deviation by
/// more than `limit`, then more than what `take` returned (the diagonal's check, the
/// dearest part, is skipped for the options over the limit).
pub(crate) fn options_within(
    mesh: &Mesh,
    ctx: &Ctx,
    u: NodeId,
    v: NodeId,
    mut limit: i64,
    take: &mut impl FnMut(i64, [[NodeId; 4]; 2]) -> i64,
) {
    if mesh.is_boundary_edge(u, v) || !can_lose(mesh, u) || !can_lose(mesh, v) {
        return;
    }
    let Some((_, _, [p1, p2, p3, p4])) = hexagon(mesh, u, v) else {
        return;
    };
    let base = ctx.dev_change(mesh, u, -1) + ctx.dev_change(mesh, v, -1);
    // Option A: diagonal p1-p3; option B: diagonal p2-p4. The first wins a tie.
    let ga = base + ctx.dev_change(mesh, p1, 1) + ctx.dev_change(mesh, p3, 1);
    let gb = base + ctx.dev_change(mesh, p2, 1) + ctx.dev_change(mesh, p4, 1);
    let a = (ga, p1, p3, [[p1, p2, u, p3], [p3, p4, v, p1]]);
    let b = (gb, p2, p4, [[p2, u, p3, p4], [p4, v, p1, p2]]);
    let order = if gb < ga { [b, a] } else { [a, b] };
    for (g, x, y, quads) in order {
        if g <= limit && !has_edge(mesh, x, y) {
            limit = take(g, quads);
        }
    }
}

/// Re-split the hexagon around `u-v` into `quads` (one of [`options`]); returns the
/// hexagon's nodes (the ones whose quads changed).
pub(crate) fn apply(
    mesh: &mut Mesh,
    txn: &mut Txn,
    u: NodeId,
    v: NodeId,
    quads: [[NodeId; 4]; 2],
) -> Option<[NodeId; 6]> {
    let (q1, q2, [p1, p2, p3, p4]) = hexagon(mesh, u, v)?;
    txn.remove_quad(mesh, q1);
    txn.remove_quad(mesh, q2);
    txn.add_quad(mesh, quads[0]);
    txn.add_quad(mesh, quads[1]);
    Some([u, v, p1, p2, p3, p4])
}

/// Swap edge `u-v` to the better of its two other diagonals if that lowers the deviation.
pub(crate) fn try_edge(mesh: &mut Mesh, ctx: &mut Ctx, u: NodeId, v: NodeId) -> bool {
    // The options that lower the deviation, best first.
    let mut found = [None, None];
    options_within(mesh, ctx, u, v, -1, &mut |_, quads| {
        found[usize::from(found[0].is_some())] = Some(quads);
        -1
    });
    for quads in found.into_iter().flatten() {
        let Some((_, _, p)) = hexagon(mesh, u, v) else {
            return false;
        };
        let seeds = [u, v, p[0], p[1], p[2], p[3]];
        let mut txn = Txn::begin(mesh, ctx, &seeds);
        apply(mesh, &mut txn, u, v, quads);
        if txn.finish(mesh, ctx, &seeds) {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::super::tests::{assert_valid, interior_valences};
    use super::*;
    use crate::smooth::{smooth, test_meshes::grid, SmoothOptions};

    #[test]
    fn a_bad_swap_on_a_grid_is_undone() {
        // 4x4 grid; re-split the two quads on the vertical edge (2,1)-(2,2) along the
        // diagonal (1,2)-(3,1): the edge ends drop to 3 quads, the diagonal's ends rise to 5.
        //
        //   (1,2)--(2,2)--(3,2)          (1,2)--(2,2)--(3,2)
        //     |      |      |              |  \          |
        //     |      |      |     ==>      |     \       |
        //   (1,1)--(2,1)--(3,1)          (1,1)--(2,1)--(3,1)
        let (mut mesh, domain, id) = grid(4, 4);
        let (u, v) = (id[2][1], id[2][2]);
        let qs: Vec<QuadId> = mesh.edge_quads(u, v).collect();
        for q in qs {
            mesh.remove_quad(q);
        }
        mesh.add_quad([id[1][2], id[1][1], u, id[3][1]]);
        mesh.add_quad([id[3][1], id[3][2], v, id[1][2]]);
        // Make it valid first, as a paver's output would be.
        smooth(&mut mesh, &SmoothOptions::default());
        assert_valid(&mesh, &domain);
        assert_eq!(interior_valences(&mesh), vec![3, 3, 4, 4, 4, 4, 4, 5, 5]);
        assert_eq!(swap_edges(&mut mesh), 1);
        assert_eq!(interior_valences(&mesh), vec![4; 9]);
        assert_eq!(mesh.quad_count(), 16);
        assert_valid(&mesh, &domain);
        assert_eq!(swap_edges(&mut mesh), 0);
    }

    #[test]
    fn the_lowest_gain_never_dismisses_an_edge_with_a_swap_that_lowers_the_deviation() {
        // The paver's mesh of a real domain, with doublets made by collapses (their nodes gain
        // the most from a new diagonal end).
        let mut mesh = super::super::tests::paved("pit");
        let mut ctx = Ctx::new(&mesh, &super::super::CleanupOptions::default());
        let mut txn = Txn::begin(&mesh, &mut ctx, &[]);
        let interior = |mesh: &Mesh, n: NodeId, quads: usize| {
            !mesh.is_fixed(n) && mesh.quads_of(n).len() == quads
        };
        let mut made = 0;
        for q in mesh.live_quads().collect::<Vec<_>>() {
            let v = mesh.quad(q);
            // b or d 3-valent: the collapse leaves a doublet there.
            if made < 3
                && mesh.quad_alive(q)
                && v.iter().all(|&n| !mesh.is_fixed(n))
                && (interior(&mesh, v[1], 3) || interior(&mesh, v[3], 3))
                && super::super::collapse::apply(&mut mesh, &mut txn, q, 0).is_some()
            {
                made += 1;
            }
        }
        let floor = lowest_gain(&mesh, &ctx);
        assert!(made > 0);
        let (mut kept, mut dismissed) = (0, 0);
        for q in mesh.live_quads().collect::<Vec<_>>() {
            let v = mesh.quad(q);
            for k in 0..4 {
                let (u, w) = (v[k], v[(k + 1) % 4]);
                let bound = ctx.dev_change(&mesh, u, -1) + ctx.dev_change(&mesh, w, -1);
                let best = options(&mesh, &ctx, u, w).map(|(g, _)| g).min();
                if bound + 2 * floor < 0 {
                    kept += 1;
                } else {
                    dismissed += 1;
                }
                assert!(best.is_none_or(|g| g >= bound + 2 * floor), "{u:?}-{w:?}");
            }
        }
        assert!(kept > 0 && dismissed > 0, "{kept} {dismissed}");
    }

    #[test]
    fn boundary_edges_and_regular_grids_are_not_swapped() {
        let (mut mesh, domain, id) = grid(3, 3);
        assert_eq!(swap_edges(&mut mesh), 0);
        let mut ctx = Ctx::new(&mesh, &super::super::CleanupOptions::default());
        assert!(!try_edge(&mut mesh, &mut ctx, id[0][0], id[1][0]));
        assert_valid(&mesh, &domain);
    }
}
