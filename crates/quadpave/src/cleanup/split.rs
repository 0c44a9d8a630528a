//! Insert an element at a high-valence node: an interior node with six (or more) quads is
//! split into two nodes `n1`, `n2` along two of its edges `n-e_i`, `n-e_j` that divide its
//! quads in half, and a new quad `e_i, n1, e_j, n2` fills the gap. A 6-valent node becomes two
//! regular ones; `e_i` and `e_j` gain a quad, so the best pair has 3-valent ends.

use super::{fan, node_live, Ctx, Op, Txn};
use crate::geom::Point;
use crate::mesh::{Mesh, NodeId, QuadId};

/// Split every high-valence node where that lowers the valence deviation; returns how many.
pub fn split_high_valence(mesh: &mut Mesh) -> usize {
    let mut ctx = Ctx::new(mesh, &super::CleanupOptions::default());
    run(mesh, &mut ctx)
}

pub(crate) fn run(mesh: &mut Mesh, ctx: &mut Ctx) -> usize {
    let mut done = 0;
    let cands = ctx.work(mesh, Op::Split, false, |mesh, n| {
        let n = NodeId(n);
        mesh.node_alive(n) && !mesh.is_fixed(n) && mesh.quads_of(n).len() >= 5
    });
    for n in cands {
        if !node_live(mesh, n) {
            continue;
        }
        if ctx.must_try(mesh, Op::Split, false, n) && try_at(mesh, ctx, NodeId(n)) {
            done += 1;
        }
    }
    ctx.stats.splits += done;
    done
}

fn centroid(mesh: &Mesh, qs: &[QuadId]) -> Point {
    let mut s = Point::new(0.0, 0.0);
    for &q in qs {
        for p in mesh.quad_points(q) {
            s = s + p;
        }
    }
    s * (0.25 / qs.len() as f64)
}

/// Split node `n` along the pair of edges that lowers the deviation most, if any does.
pub(crate) fn try_at(mesh: &mut Mesh, ctx: &mut Ctx, n: NodeId) -> bool {
    if !mesh.node_alive(n) || mesh.is_fixed(n) {
        return false;
    }
    let Some(f) = fan(mesh, n) else { return false };
    let k = f.len();
    if k < 5 {
        return false;
    }
    let e: Vec<NodeId> = f.iter().map(|x| x.1[0]).collect();
    let half = k / 2;
    let mut options: Vec<(i64, usize)> = (0..k)
        .filter_map(|i| {
            let j = (i + half) % k;
            if e[i] == e[j] {
                return None;
            }
            let (s1, s2) = (half, k - half);
            let change = ctx.dev(mesh, n, s1 + 1) + ctx.dev(mesh, n, s2 + 1) - ctx.dev(mesh, n, k)
                + ctx.dev_change(mesh, e[i], 1)
                + ctx.dev_change(mesh, e[j], 1);
            (change < 0).then_some((change, i))
        })
        .collect();
    options.sort_unstable();
    for &(_, i) in options.iter().take(3) {
        let j = (i + half) % k;
        let side1: Vec<QuadId> = (0..half).map(|t| f[(i + t) % k].0).collect();
        let side2: Vec<QuadId> = (half..k).map(|t| f[(i + t) % k].0).collect();
        let pn = mesh.pos(n);
        let mut seeds = vec![n];
        seeds.extend_from_slice(&e);
        let mut txn = Txn::begin(mesh, ctx, &seeds);
        let n1 = txn.add_node(mesh, pn.lerp(centroid(mesh, &side1), 0.5));
        let n2 = txn.add_node(mesh, pn.lerp(centroid(mesh, &side2), 0.5));
        for (side, m) in [(&side1, n1), (&side2, n2)] {
            for &q in side.iter() {
                let nodes = mesh.quad(q).map(|x| if x == n { m } else { x });
                txn.replace_quad(mesh, q, nodes);
            }
        }
        txn.add_quad(mesh, [e[i], n1, e[j], n2]);
        txn.doom(n);
        let mut seeds_after = vec![n1, n2];
        seeds_after.extend_from_slice(&e);
        if txn.finish(mesh, ctx, &seeds_after) {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::super::tests::{assert_valid, build, interior_valences};
    use super::*;

    /// A six-valent centre node n with spokes e0..e5 (60° apart). Spokes e0 and e3 have one
    /// quad outside the hexagon (3-valent), the others two (4-valent); everything outside
    /// the spokes is boundary.
    fn six_valent_mesh() -> (Mesh, crate::Domain) {
        let pol = |r: f64, deg: f64| {
            let a = deg.to_radians();
            (r * a.cos(), r * a.sin())
        };
        // Boundary loop, counter-clockwise: f_{i-1}, outer nodes of spoke i, f_i, ...
        let mut boundary = Vec::new();
        let mut f_id = [0usize; 6];
        let mut outer: Vec<Vec<usize>> = vec![Vec::new(); 6];
        for i in 0..6 {
            let th = 60.0 * i as f64;
            if i == 0 || i == 3 {
                outer[i].push(boundary.len());
                boundary.push(pol(2.0, th));
            } else {
                for (r, d) in [(2.0, -18.0), (1.9, 0.0), (2.0, 18.0)] {
                    outer[i].push(boundary.len());
                    boundary.push(pol(r, th + d));
                }
            }
            f_id[i] = boundary.len();
            boundary.push(pol(1.5, th + 30.0));
        }
        let nb = boundary.len();
        let mut interior = vec![(0.0, 0.0)];
        let centre = nb;
        let mut e_id = [0usize; 6];
        for (i, e) in e_id.iter_mut().enumerate() {
            *e = nb + interior.len();
            interior.push(pol(1.0, 60.0 * i as f64));
        }
        let mut quads = Vec::new();
        for i in 0..6 {
            let (e, e1, f, fp) = (e_id[i], e_id[(i + 1) % 6], f_id[i], f_id[(i + 5) % 6]);
            quads.push([centre, e, f, e1]);
            let o = &outer[i];
            if o.len() == 1 {
                quads.push([e, fp, o[0], f]);
            } else {
                quads.push([e, fp, o[0], o[1]]);
                quads.push([e, o[1], o[2], f]);
            }
        }
        build(&boundary, &interior, &quads)
    }

    #[test]
    fn six_valent_node_is_split_into_two_regular_nodes() {
        let (mut mesh, domain) = six_valent_mesh();
        assert_valid(&mesh, &domain);
        assert_eq!(mesh.quad_count(), 16);
        assert_eq!(interior_valences(&mesh), vec![3, 3, 4, 4, 4, 4, 6]);
        assert_eq!(split_high_valence(&mut mesh), 1);
        assert_eq!(mesh.quad_count(), 17);
        assert_eq!(interior_valences(&mesh), vec![4; 8]);
        assert_valid(&mesh, &domain);
        assert_eq!(split_high_valence(&mut mesh), 0);
    }

    #[test]
    fn five_valent_nodes_without_three_valent_ends_are_kept() {
        // The diamond mesh's 5-valent nodes have 3- and 4-valent neighbours; splitting one
        // would trade its 5 for a 3 and turn a 4 into a 5: no gain.
        let (mut mesh, domain, _, _) = super::super::collapse::tests::diamond_mesh();
        let before = interior_valences(&mesh);
        assert_eq!(split_high_valence(&mut mesh), 0);
        assert_eq!(interior_valences(&mesh), before);
        assert_valid(&mesh, &domain);
    }
}
