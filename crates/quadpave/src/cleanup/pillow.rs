//! Remove a quad-in-quad ("merge specific nodes" for four nodes at once): a quad whose four
//! corners are interior 3-valent nodes, each with its third edge to an outer node `o_i`, sits
//! inside a ring of four trapezoids `in_i, o_i, o_{i+1}, in_{i+1}`. The five quads are replaced
//! by the single quad `o_0 o_1 o_2 o_3`: four 3-valent nodes disappear and every outer node
//! loses one quad. Loop closures leave this pattern behind (a ring of elements around a last
//! small loop), with 5-valent outer nodes, so it usually removes eight irregular nodes.

use super::{quad_live, Ctx, Op, Txn};
use crate::mesh::{Mesh, NodeId, QuadId};

/// Remove every quad-in-quad that lowers the valence deviation; returns how many.
pub fn remove_pillows(mesh: &mut Mesh) -> usize {
    let mut ctx = Ctx::new(mesh, &super::CleanupOptions::default());
    run(mesh, &mut ctx)
}

pub(crate) fn run(mesh: &mut Mesh, ctx: &mut Ctx) -> usize {
    let cands = ctx.work(mesh, Op::Pillow, true, |mesh, q| {
        let q = QuadId(q);
        mesh.quad_alive(q) && mesh.quad(q).iter().all(|&n| is_inner(mesh, n))
    });
    let mut done = 0;
    for q in cands {
        if !quad_live(mesh, q) {
            continue;
        }
        if ctx.must_try(mesh, Op::Pillow, true, q) && try_quad(mesh, ctx, QuadId(q)) {
            done += 1;
        }
    }
    ctx.stats.pillows += done;
    done
}

fn is_inner(mesh: &Mesh, n: NodeId) -> bool {
    !mesh.is_fixed(n) && mesh.quads_of(n).len() == 3
}

/// The pattern around inner quad `q`: the four trapezoids (the one on edge `in_i-in_{i+1}`
/// first) and the outer nodes, in the inner quad's order.
fn pattern(mesh: &Mesh, q: QuadId) -> Option<([QuadId; 4], [NodeId; 4])> {
    let inner = mesh.quad(q);
    let mut traps = [q; 4];
    let mut outer = [inner[0]; 4];
    for i in 0..4 {
        let (a, b) = (inner[i], inner[(i + 1) % 4]);
        // The quad across edge a-b runs b → a, so it reads [b, a, o_a, o_b] from b.
        let t = mesh.edge_quads(a, b).find(|&t| t != q)?;
        let v = mesh.quad(t);
        let k = v.iter().position(|&x| x == b)?;
        if v[(k + 1) % 4] != a {
            return None;
        }
        let (oa, ob) = (v[(k + 2) % 4], v[(k + 3) % 4]);
        if i > 0 && outer[i] != oa {
            return None;
        }
        outer[i] = oa;
        outer[(i + 1) % 4] = ob;
        traps[i] = t;
    }
    // The last trapezoid must close the ring at o_0.
    let v = mesh.quad(traps[3]);
    let k = v.iter().position(|&x| x == inner[0])?;
    if v[(k + 3) % 4] != outer[0] {
        return None;
    }
    let mut all = [
        inner[0], inner[1], inner[2], inner[3], outer[0], outer[1], outer[2], outer[3],
    ];
    all.sort_unstable();
    if all.windows(2).any(|w| w[0] == w[1]) {
        return None;
    }
    Some((traps, outer))
}

/// Replace the quad-in-quad at `q` by one quad if that lowers the valence deviation.
pub(crate) fn try_quad(mesh: &mut Mesh, ctx: &mut Ctx, q: QuadId) -> bool {
    let inner = mesh.quad(q);
    if !inner.iter().all(|&n| is_inner(mesh, n)) {
        return false;
    }
    let Some((traps, outer)) = pattern(mesh, q) else {
        return false;
    };
    // An interior outer node must keep three quads, a boundary one at least one.
    if outer
        .iter()
        .any(|&o| !mesh.is_fixed(o) && mesh.quads_of(o).len() < 4)
    {
        return false;
    }
    let gain: i64 = outer
        .iter()
        .map(|&o| ctx.dev_change(mesh, o, -1))
        .sum::<i64>()
        - inner.iter().map(|&n| ctx.dev(mesh, n, 3)).sum::<i64>();
    if gain >= 0 {
        return false;
    }
    let mut txn = Txn::begin(mesh, ctx, &outer);
    txn.remove_quad(mesh, q);
    for t in traps {
        txn.remove_quad(mesh, t);
    }
    txn.add_quad(mesh, outer);
    for n in inner {
        txn.doom(n);
    }
    txn.finish(mesh, ctx, &outer)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{assert_valid, interior_valences};
    use super::*;
    use crate::geom::Point;
    use crate::smooth::test_meshes::grid;

    /// 3x3 grid whose centre quad is replaced by a small inner quad and four trapezoids:
    ///
    /// ```text
    ///   (1,2)-----------(2,2)
    ///     |  \         /  |
    ///     |   i3-----i2   |      i0..i3 get 3 quads, the corners 5
    ///     |   |       |   |
    ///     |   i0-----i1   |
    ///     |  /         \  |
    ///   (1,1)-----------(2,1)
    /// ```
    fn pillow_mesh() -> (Mesh, crate::Domain, [NodeId; 4]) {
        let (mut mesh, domain, id) = grid(3, 3);
        let c = [id[1][1], id[2][1], id[2][2], id[1][2]];
        let centre = mesh.live_quads().find(|&q| mesh.quad(q) == c).unwrap();
        mesh.remove_quad(centre);
        let i = [(1.3, 1.3), (1.7, 1.3), (1.7, 1.7), (1.3, 1.7)]
            .map(|(x, y)| mesh.add_node(Point::new(x, y)));
        mesh.add_quad(i);
        for k in 0..4 {
            let l = (k + 1) % 4;
            mesh.add_quad([c[k], c[l], i[l], i[k]]);
        }
        (mesh, domain, i)
    }

    #[test]
    fn quad_in_quad_becomes_one_quad() {
        let (mut mesh, domain, inner) = pillow_mesh();
        assert_valid(&mesh, &domain);
        assert_eq!(mesh.quad_count(), 13);
        assert_eq!(interior_valences(&mesh), vec![3, 3, 3, 3, 5, 5, 5, 5]);
        assert_eq!(remove_pillows(&mut mesh), 1);
        assert!(inner.iter().all(|&n| !mesh.node_alive(n)));
        assert_eq!(mesh.quad_count(), 9);
        assert_eq!(interior_valences(&mesh), vec![4; 4]);
        assert_valid(&mesh, &domain);
        assert_eq!(remove_pillows(&mut mesh), 0);
    }

    #[test]
    fn a_regular_grid_and_other_three_valent_quads_are_kept() {
        let (mut mesh, domain, _) = grid(4, 4);
        assert_eq!(remove_pillows(&mut mesh), 0);
        // The diamond mesh has 3-valent nodes, but no quad with four of them.
        let (mut mesh2, domain2, _, _) = super::super::collapse::tests::diamond_mesh();
        let before = interior_valences(&mesh2);
        assert_eq!(remove_pillows(&mut mesh2), 0);
        assert_eq!(interior_valences(&mesh2), before);
        assert_valid(&mesh, &domain);
        assert_valid(&mesh2, &domain2);
    }
}
