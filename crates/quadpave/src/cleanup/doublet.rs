//! Delete doublets (the paper's "isolated node"): an interior node used by exactly two quads
//! `n,a,b,c` and `n,c,d,a` is removed and the two quads become `a,b,c,d`. A doublet can
//! never be valid (its two angles at `n` add up to 360°), so this is always wanted.

use super::{fan, node_live, Ctx, Op, Txn};
use crate::mesh::{Mesh, NodeId, QuadId};

/// Delete every doublet that can be removed validly; returns how many were.
pub fn delete_doublets(mesh: &mut Mesh) -> usize {
    let mut ctx = Ctx::new(mesh, &super::CleanupOptions::default());
    run(mesh, &mut ctx)
}

pub(crate) fn run(mesh: &mut Mesh, ctx: &mut Ctx) -> usize {
    let mut done = 0;
    // Removing one doublet can create another next to it: repeat (each removal deletes a
    // quad, so this ends).
    loop {
        let cands = ctx.work(mesh, Op::Doublet, false, |mesh, n| {
            let n = NodeId(n);
            mesh.node_alive(n) && !mesh.is_fixed(n) && mesh.quads_of(n).len() == 2
        });
        let before = done;
        for n in cands {
            if !node_live(mesh, n) {
                continue;
            }
            if ctx.must_try(mesh, Op::Doublet, false, n) && try_at(mesh, ctx, NodeId(n)) {
                done += 1;
            }
        }
        if done == before {
            break;
        }
    }
    ctx.stats.doublets += done;
    done
}

/// Remove the doublet at `n` if `n` is one and the merged quad can be made valid.
pub(crate) fn try_at(mesh: &mut Mesh, ctx: &mut Ctx, n: NodeId) -> bool {
    if pattern(mesh, n).is_none() {
        return false;
    }
    let mut seeds = mesh.neighbors(n);
    seeds.push(n);
    let mut txn = Txn::begin(mesh, ctx, &seeds);
    match apply(mesh, &mut txn, n) {
        Some(seeds) => txn.finish(mesh, ctx, &seeds),
        None => false,
    }
}

/// The doublet at `n` as its two quads and the nodes `a, b, c, d` of the merged quad
/// (`a` and `c` are `n`'s edge neighbours, which lose a quad).
#[inline] // most nodes asked are no doublet: the move search asks at every node it changed
fn pattern(mesh: &Mesh, n: NodeId) -> Option<(QuadId, QuadId, [NodeId; 4])> {
    if !mesh.node_alive(n) || mesh.is_fixed(n) || mesh.quads_of(n).len() != 2 {
        return None;
    }
    let f = fan(mesh, n)?;
    let (q1, [a, b, c]) = f[0];
    let (q2, [c2, d, a2]) = f[1];
    (c2 == c && a2 == a && b != d).then_some((q1, q2, [a, b, c, d]))
}

/// Change of the valence deviation if the doublet at `n` is removed (`None` if `n` is none).
#[inline]
pub(crate) fn gain(mesh: &Mesh, ctx: &Ctx, n: NodeId) -> Option<i64> {
    let (_, _, [a, _, c, _]) = pattern(mesh, n)?;
    Some(ctx.dev_change(mesh, a, -1) + ctx.dev_change(mesh, c, -1) - ctx.dev(mesh, n, 2))
}

/// Merge the doublet's two quads; returns the merged quad's nodes.
pub(crate) fn apply(mesh: &mut Mesh, txn: &mut Txn, n: NodeId) -> Option<[NodeId; 4]> {
    let (q1, q2, quad) = pattern(mesh, n)?;
    txn.remove_quad(mesh, q1);
    txn.remove_quad(mesh, q2);
    txn.add_quad(mesh, quad);
    txn.doom(n);
    Some(quad)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{assert_valid, interior_valences};
    use super::*;
    use crate::geom::Point;
    use crate::smooth::test_meshes::grid;

    #[test]
    fn doublet_inside_a_grid_is_removed() {
        // 3x3 grid; the centre quad (1,1)-(2,1)-(2,2)-(1,2) is cut into two quads through a
        // new node n just off its diagonal (1,1)-(2,2):
        //   (1,2)----(2,2)
        //     |   n ' |       n has two quads: a doublet; one of them is not convex.
        //     | '     |
        //   (1,1)----(2,1)
        let (mut mesh, domain, id) = grid(3, 3);
        let centre = mesh
            .live_quads()
            .find(|&q| mesh.quad(q)[0] == id[1][1])
            .unwrap();
        let n = mesh.add_node(Point::new(1.45, 1.55));
        mesh.remove_quad(centre);
        mesh.add_quad([id[1][1], id[2][1], id[2][2], n]);
        mesh.add_quad([id[1][1], n, id[2][2], id[1][2]]);
        assert_eq!(mesh.quad_count(), 10);
        assert_eq!(interior_valences(&mesh), vec![2, 4, 4, 5, 5]);
        assert_eq!(delete_doublets(&mut mesh), 1);
        assert!(!mesh.node_alive(n));
        assert_eq!(mesh.quad_count(), 9);
        assert_eq!(interior_valences(&mesh), vec![4, 4, 4, 4]);
        assert_valid(&mesh, &domain);
        // Nothing left to do.
        assert_eq!(delete_doublets(&mut mesh), 0);
    }

    #[test]
    fn regular_nodes_are_left_alone() {
        let (mut mesh, domain, _) = grid(3, 3);
        assert_eq!(delete_doublets(&mut mesh), 0);
        assert_eq!(mesh.quad_count(), 9);
        assert_valid(&mesh, &domain);
    }

    #[test]
    fn a_doublet_whose_merged_quad_would_be_a_dart_is_kept() {
        // Boundary a b c d with a reflex corner at d; the doublet node n cuts it into two
        // quads. Merging them would leave the dart a b c d, which no smoothing can fix (all
        // four are boundary nodes), so the operation must be refused.
        //
        //              c
        //            / |
        //      d   n   |
        //    /         |
        //   a----------b
        let (mut mesh, domain) = super::super::tests::build(
            &[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (1.5, 0.5)],
            &[(1.2, 0.6)],
            &[[4, 0, 1, 2], [4, 2, 3, 0]],
        );
        assert_eq!(mesh.quad_count(), 2);
        let ctx_refused = {
            let mut ctx = Ctx::new(&mesh, &super::super::CleanupOptions::default());
            assert!(!try_at(&mut mesh, &mut ctx, NodeId(4)));
            ctx.stats.refused
        };
        assert_eq!(ctx_refused, 1);
        assert_eq!(mesh.quad_count(), 2);
        assert!(mesh.node_alive(NodeId(4)));
        assert_eq!(mesh.pos(NodeId(3)), Point::new(1.5, 0.5));
        let _ = domain;
    }
}
