//! Merge specific nodes: the diamond (3-3) collapse. A quad `a,b,c,d` whose opposite
//! interior nodes `a` and `c` have few quads is removed by merging `a` and `c` into one node;
//! `b` and `d` lose a quad each. Done only when it lowers the valence deviation, e.g. a
//! 3-5-3-5 diamond becomes one regular node with two regular neighbours.

use super::{has_edge, quad_live, Corners, Ctx, Op, Txn};
use crate::mesh::{Mesh, NodeId, QuadId};

/// Collapse every diamond that lowers the valence deviation; returns how many were.
pub fn collapse_diamonds(mesh: &mut Mesh) -> usize {
    let mut ctx = Ctx::new(mesh, &super::CleanupOptions::default());
    run(mesh, &mut ctx)
}

pub(crate) fn run(mesh: &mut Mesh, ctx: &mut Ctx) -> usize {
    let mut done = 0;
    // Quads next to a 3-valent interior node, the only ones that can qualify.
    let cands = ctx.work(mesh, Op::Collapse, true, |mesh, q| {
        let q = QuadId(q);
        mesh.quad_alive(q)
            && mesh
                .quad(q)
                .iter()
                .any(|&n| !mesh.is_fixed(n) && mesh.quads_of(n).len() == 3)
    });
    for q in cands {
        if !quad_live(mesh, q) {
            continue;
        }
        if ctx.must_try(mesh, Op::Collapse, true, q) && try_quad(mesh, ctx, QuadId(q)) {
            done += 1;
        }
    }
    ctx.stats.collapses += done;
    done
}

/// Change of the valence deviation if quad `q` is collapsed along its diagonal `k`–`k+2`;
/// `None` if that would leave a doublet or an empty boundary corner.
fn gain(mesh: &Mesh, ctx: &Ctx, q: QuadId, k: usize) -> Option<i64> {
    gain_with(&ctx.corners(mesh, q), k, false)
}

/// [`gain`] of the quad with corners `c`, optionally allowing the collapse to leave doublets
/// at the other diagonal's ends (a multi-step move removes them next).
pub(crate) fn gain_with(c: &Corners, k: usize, doublets: bool) -> Option<i64> {
    let (a, b, cc, d) = (k, (k + 1) % 4, (k + 2) % 4, (k + 3) % 4);
    if c.fixed[a] || c.fixed[cc] {
        return None;
    }
    // b and d must keep at least two quads (interior) or one (boundary), otherwise the
    // collapse creates a doublet or an empty corner.
    let keeps = |i: usize| {
        c.quads[i]
            > if c.fixed[i] {
                1
            } else if doublets {
                2
            } else {
                3
            }
    };
    if !keeps(b) || !keeps(d) {
        return None;
    }
    // The merged node keeps the other quads of both; all three are interior nodes, which
    // want four.
    let dev = |quads: usize| (quads as i64 - 4).pow(2);
    let (qa, qc) = (c.quads[a], c.quads[cc]);
    Some(dev(qa + qc - 2) - dev(qa) - dev(qc) + c.lose[b] + c.lose[d])
}

/// Whether merging `a` and `c` keeps the mesh a manifold: their only common neighbours are
/// `b` and `d`, and no other quad holds both.
pub(crate) fn topologically_ok(mesh: &Mesh, a: NodeId, b: NodeId, c: NodeId, d: NodeId) -> bool {
    if has_edge(mesh, a, c) {
        return false;
    }
    // The neighbours of a node are the corners next to it in its quads (no vectors: this
    // runs at every collapse a move search tries).
    let beside = |n: NodeId, q: QuadId| {
        let v = mesh.quad(q);
        let k = v.iter().position(|&y| y == n).unwrap_or(0);
        [v[(k + 1) % 4], v[(k + 3) % 4]]
    };
    let neighbour =
        |n: NodeId, x: NodeId| mesh.quads_of(n).iter().any(|&q| beside(n, q).contains(&x));
    let common = mesh.quads_of(a).iter().any(|&q| {
        beside(a, q)
            .into_iter()
            .any(|x| x != b && x != d && neighbour(c, x))
    });
    if common {
        return false;
    }
    let shared = mesh
        .quads_of(a)
        .iter()
        .filter(|q| mesh.quads_of(c).contains(q))
        .count();
    shared == 1
}

/// Collapse quad `q` along the better diagonal if that lowers the valence deviation.
pub(crate) fn try_quad(mesh: &mut Mesh, ctx: &mut Ctx, q: QuadId) -> bool {
    let best = (0..2)
        .filter_map(|k| gain(mesh, ctx, q, k).map(|g| (g, k)))
        .min();
    let Some((g, k)) = best else { return false };
    if g >= 0 {
        return false;
    }
    let v = mesh.quad(q);
    let mut txn = Txn::begin(mesh, ctx, &v);
    match apply(mesh, &mut txn, q, k) {
        Some(seeds) => txn.finish(mesh, ctx, &seeds),
        None => false,
    }
}

/// Collapse quad `q` along its diagonal `k`–`k+2` if that keeps the mesh a manifold; returns
/// the merged node and the other diagonal's ends. Two interior nodes merge at their midpoint;
/// an interior node merges onto a boundary node, which stays where it is; two boundary nodes
/// never merge.
pub(crate) fn apply(mesh: &mut Mesh, txn: &mut Txn, q: QuadId, k: usize) -> Option<[NodeId; 3]> {
    let v = mesh.quad(q);
    let (a, b, c, d) = (v[k], v[(k + 1) % 4], v[(k + 2) % 4], v[(k + 3) % 4]);
    if (mesh.is_fixed(a) && mesh.is_fixed(c)) || !topologically_ok(mesh, a, b, c, d) {
        return None;
    }
    let (m, gone): (NodeId, &[NodeId]) = if mesh.is_fixed(a) {
        (a, &[c])
    } else if mesh.is_fixed(c) {
        (c, &[a])
    } else {
        let m = txn.add_node(mesh, mesh.pos(a).lerp(mesh.pos(c), 0.5));
        // Room for the other quads of both at once (a move search makes and undoes many).
        mesh.reserve_quads(m, mesh.quads_of(a).len() + mesh.quads_of(c).len() - 2);
        (m, &[a, c])
    };
    txn.remove_quad(mesh, q);
    // The quads of `old` are gone through as they were (its list shrinks as they leave), in
    // a buffer the transaction keeps for the next collapse.
    let mut qs = std::mem::take(&mut txn.relinked);
    for &old in gone {
        qs.clear();
        qs.extend_from_slice(mesh.quads_of(old));
        for &oq in &qs {
            let nodes = mesh.quad(oq).map(|x| if x == old { m } else { x });
            txn.replace_quad(mesh, oq, nodes);
        }
        txn.doom(old);
    }
    txn.relinked = qs;
    Some([m, b, d])
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::tests::{assert_valid, interior_valences};
    use super::*;
    use crate::geom::Point;
    use crate::smooth::test_meshes::grid;

    /// 4x4 grid whose centre node (2,2) is split into two 3-valent nodes n1 (north) and n2
    /// (south) with a diamond quad between (1,2), n2, (3,2), n1:
    ///
    /// ```text
    ///   (1,3)--(2,3)--(3,3)
    ///     |      |      |
    ///   (1,2)   n1    (3,2)       (1,2) and (3,2) get 5 quads
    ///     |  \  /  \  / |
    ///     |   n2        |
    ///   (1,1)--(2,1)--(3,1)
    /// ```
    pub(crate) fn diamond_mesh() -> (Mesh, crate::Domain, NodeId, NodeId) {
        let (mut mesh, domain, id) = grid(4, 4);
        let c = id[2][2];
        let n1 = mesh.add_node(Point::new(2.0, 2.3));
        let n2 = mesh.add_node(Point::new(2.0, 1.7));
        let qs: Vec<QuadId> = mesh.quads_of(c).to_vec();
        for q in qs {
            let v = mesh.quad(q);
            // Quads above the centre go to n1, below to n2.
            let above = v.iter().any(|&x| mesh.pos(x).y > 2.5);
            let r = if above { n1 } else { n2 };
            mesh.replace_quad(q, v.map(|x| if x == c { r } else { x }));
        }
        mesh.add_quad([id[1][2], n2, id[3][2], n1]);
        mesh.remove_node(c);
        (mesh, domain, n1, n2)
    }

    #[test]
    fn three_three_diamond_collapses_to_a_regular_grid() {
        let (mut mesh, domain, n1, n2) = diamond_mesh();
        assert_valid(&mesh, &domain);
        assert_eq!(mesh.quad_count(), 17);
        assert_eq!(interior_valences(&mesh), vec![3, 3, 4, 4, 4, 4, 4, 4, 5, 5]);
        assert_eq!(collapse_diamonds(&mut mesh), 1);
        assert!(!mesh.node_alive(n1) && !mesh.node_alive(n2));
        assert_eq!(mesh.quad_count(), 16);
        assert_eq!(interior_valences(&mesh), vec![4; 9]);
        assert_valid(&mesh, &domain);
        assert_eq!(collapse_diamonds(&mut mesh), 0);
    }

    #[test]
    fn a_collapse_that_does_not_lower_the_deviation_is_not_done() {
        // A regular grid has no candidate.
        let (mut mesh, _, _) = grid(4, 4);
        assert_eq!(collapse_diamonds(&mut mesh), 0);
        // The diamond's other diagonal joins its two 5-valent nodes: merging them would
        // leave n1 and n2 as doublets, so it is not even a candidate.
        let (mesh, _, n1, _) = diamond_mesh();
        let q = mesh.live_quads().last().unwrap();
        let ctx = Ctx::new(&mesh, &super::super::CleanupOptions::default());
        let k = mesh.quad(q).iter().position(|&x| x == n1).unwrap();
        assert!(gain(&mesh, &ctx, q, (k + 1) % 4).is_none());
        assert!(gain(&mesh, &ctx, q, k).unwrap() < 0);
    }
}
