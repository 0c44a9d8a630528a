//! Multi-step moves: most irregular nodes the paver leaves come in 3-5 pairs that no single
//! operation removes, but a few deviation-neutral steps (a swap that carries a 3-5 pair one
//! edge further, a collapse that leaves a doublet) bring them next to a partner that the last
//! step annihilates. From each irregular node this searches sequences of up to
//! [`CleanupOptions::move_steps`](super::CleanupOptions::move_steps) swaps, collapses and doublet deletions whose intermediate deviation never
//! rises more than [`SLACK`] above the start, and keeps the first sequence that lowers the
//! valence deviation and passes the quality check of [`Txn`] after local smoothing. The search
//! is purely topological (cheap valence counts); only a finished sequence is smoothed.

use super::{collapse, doublet, swap, Ctx, Txn};
use crate::mesh::{Mesh, NodeId, QuadId};

/// How far the deviation may rise above its starting value in the middle of a move.
const SLACK: i64 = 2;
/// Candidates tried at each step, best first.
const BRANCH: usize = 4;

/// One step of a move.
#[derive(Copy, Clone, Debug)]
enum Step {
    Swap(NodeId, NodeId, [[NodeId; 4]; 2]),
    /// The quad by its nodes (a rollback may have given it a new id) and the diagonal.
    Collapse([NodeId; 4], usize),
    Doublet(NodeId),
}

/// Do every multi-step move that lowers the valence deviation; returns how many were done.
pub fn multi_step_moves(mesh: &mut Mesh) -> usize {
    let mut ctx = Ctx::new(mesh, &super::CleanupOptions::default());
    run(mesh, &mut ctx)
}

pub(crate) fn run(mesh: &mut Mesh, ctx: &mut Ctx) -> usize {
    let starts: Vec<NodeId> = mesh
        .live_nodes()
        .filter(|&n| irregular(mesh, ctx, n))
        .collect();
    let mut done = 0;
    let mut scratch = Scratch::default();
    for s in starts {
        if irregular(mesh, ctx, s) && try_from(mesh, ctx, s, &mut scratch) {
            done += 1;
        }
    }
    ctx.stats.moves += done;
    done
}

fn irregular(mesh: &Mesh, ctx: &Ctx, n: NodeId) -> bool {
    mesh.node_alive(n)
        && !mesh.is_fixed(n)
        && !mesh.quads_of(n).is_empty()
        && ctx.dev(mesh, n, mesh.quads_of(n).len()) > 0
}

/// Search a move starting next to irregular node `s`; keep the first that works.
fn try_from(mesh: &mut Mesh, ctx: &mut Ctx, s: NodeId, scratch: &mut Scratch) -> bool {
    let steps = ctx.opts.move_steps;
    // The quality before is judged over everything a move of that many steps can touch: the
    // quads within one edge of the nodes `steps` edges from `s` (breadth first; the ring is
    // the nodes up to `steps` edges away).
    let (nodes, marks) = (&mut scratch.nodes, &mut scratch.marks);
    nodes.clear();
    marks.clear();
    nodes.push(s);
    marks.insert(s.idx());
    // Add the edge neighbours of `nodes[from..]`; returns where they start.
    let grow = |nodes: &mut Vec<NodeId>, marks: &mut super::Marks, from: usize| {
        let to = nodes.len();
        for i in from..to {
            for &q in mesh.quads_of(nodes[i]) {
                let v = mesh.quad(q);
                let k = v.iter().position(|&x| x == nodes[i]).unwrap_or(0);
                for m in [v[(k + 1) % 4], v[(k + 3) % 4]] {
                    if marks.insert(m.idx()) {
                        nodes.push(m);
                    }
                }
            }
        }
        to
    };
    let mut from = 0;
    for _ in 0..steps {
        from = grow(nodes, marks, from);
    }
    let ring = &nodes[..];
    // Nothing changed near a start that failed before: it fails again.
    if let Some(&failed) = ctx.failed_at.get(s.idx()) {
        let changed_at = |n: &NodeId| ctx.changed_at.get(n.idx()).copied().unwrap_or(0);
        if failed > 0 && ring.iter().all(|n| changed_at(n) < failed) {
            return false;
        }
    }
    // Every step keeps the sum of (4 - quads) over the interior nodes it touches, so the
    // deviation (the sum of squares) can only fall if the neighbourhood holds charges of both
    // signs, a charge of 2 or more (a doublet, a 6-valent node), or a boundary node off its
    // ideal count; a lone node, or a group of 5s, cannot improve.
    let charge = |n: NodeId| 4 - mesh.quads_of(n).len() as i64;
    let sign = charge(s).signum();
    let partner = charge(s).abs() >= 2
        || ring.iter().any(|&n| {
            if mesh.quads_of(n).is_empty() {
                false
            } else if mesh.is_fixed(n) {
                ctx.dev(mesh, n, mesh.quads_of(n).len()) > 0
            } else {
                charge(n).signum() == -sign || charge(n).abs() >= 2
            }
        });
    if !partner {
        return false;
    }
    grow(nodes, marks, from);
    let quad_marks = &mut scratch.quad_marks;
    quad_marks.clear();
    let mut region = Vec::new();
    for &n in nodes.iter() {
        for &q in mesh.quads_of(n) {
            if quad_marks.insert(q.idx()) {
                region.push(q);
            }
        }
    }
    let mut txn = Txn::begin_over(region);
    let mut seeds = vec![s];
    if search(mesh, ctx, &mut txn, 0..1, steps, 0, &mut seeds, scratch) {
        txn.commit(mesh, ctx);
        true
    } else {
        txn.abort(mesh);
        if ctx.failed_at.len() <= s.idx() {
            ctx.failed_at.resize(s.idx() + 1, 0);
        }
        // Stamped after the current clock, so that any later commit nearby clears it.
        ctx.failed_at[s.idx()] = ctx.clock + 1;
        false
    }
}

/// Depth-first search of the steps after `acc` deviation change so far, next to
/// `seeds[around]`. `seeds` holds the start, then the nodes each step so far changed (what
/// the judge smooths around). On success the mesh holds the accepted move (not yet
/// committed).
#[allow(clippy::too_many_arguments)] // the search's state, handed down the recursion
fn search(
    mesh: &mut Mesh,
    ctx: &mut Ctx,
    txn: &mut Txn,
    around: std::ops::Range<usize>,
    steps_left: usize,
    acc: i64,
    seeds: &mut Vec<NodeId>,
    scratch: &mut Scratch,
) -> bool {
    let first = steps_left == ctx.opts.move_steps;
    // The largest step gain still worth a look: a finishing one on the last step.
    let max_gain = if steps_left == 1 {
        -acc - 1
    } else {
        SLACK - acc
    };
    let best = candidates(mesh, ctx, &seeds[around], max_gain, scratch);
    for (g, step) in best.iter() {
        let total = acc + g;
        // A single improving step is the plain operations' job.
        let finishing = total < 0 && !first;
        if !finishing && (steps_left == 1 || total > SLACK) {
            continue;
        }
        let mark = txn.mark();
        let seeds_mark = seeds.len();
        if !apply(mesh, txn, step, seeds) {
            txn.rollback_to(mesh, mark);
            continue;
        }
        if finishing {
            if txn.smooth_and_judge(mesh, ctx, &seeds[1..]) {
                return true;
            }
            ctx.stats.refused += 1;
        } else if search(
            mesh,
            ctx,
            txn,
            seeds_mark..seeds.len(),
            steps_left - 1,
            total,
            seeds,
            scratch,
        ) {
            return true;
        }
        txn.rollback_to(mesh, mark);
        seeds.truncate(seeds_mark);
    }
    false
}

/// The [`BRANCH`] best steps possible at the quads of `around` (lowest deviation change first,
/// ties in enumeration order: collapses quad by quad in id order, then swaps edge by edge,
/// then doublet deletions). Steps that change the deviation by more than `max_gain` are left
/// out. Once [`BRANCH`] steps are held, a later one can only enter with a strictly lower
/// change, so the limit tightens as they are found and most edges are dismissed on a bound
/// ([`swap_bound`], which is not exact: it can leave out a swap onto a doublet).
///
/// The limit never rises, so whatever is over `max_gain` is dropped as it is found, before the
/// sorting that fixes the order: most of the time (near the end of a move, where only a step
/// that lowers the deviation is wanted) nearly nothing is left to sort.
fn candidates(
    mesh: &Mesh,
    ctx: &Ctx,
    around: &[NodeId],
    max_gain: i64,
    scratch: &mut Scratch,
) -> Best {
    let Scratch {
        quads,
        corners,
        collapses,
        edges,
        candidate_marks,
        ..
    } = scratch;
    // Each quad once (the nodes of `around` share most of theirs).
    quads.clear();
    candidate_marks.clear();
    for &n in around {
        if mesh.node_alive(n) {
            for &q in mesh.quads_of(n) {
                if candidate_marks.insert(q.idx()) {
                    quads.push(q);
                }
            }
        }
    }
    collapses.clear();
    corners.clear();
    for &q in quads.iter() {
        // When only a lowering step is wanted (the last step of a move), most quads hold none.
        if max_gain < 0 && !may_lower(mesh, ctx, mesh.quad(q), max_gain) {
            continue;
        }
        let c = ctx.corners(mesh, q);
        for k in 0..2 {
            if let Some(g) = collapse::gain_with(&c, k, true) {
                if g <= max_gain {
                    // (quad, diagonal) as one key: sorts like the pair.
                    collapses.push(((q.0 as u64) << 1 | k as u64, g));
                }
            }
        }
        corners.push(c);
    }
    // A doublet's quads are never left out: with none of them, nothing is left to find.
    if corners.is_empty() {
        return Best::new(max_gain);
    }
    collapses.sort_unstable_by_key(|&(key, _)| key);
    let mut best = Best::new(max_gain);
    for &(key, g) in collapses.iter() {
        let q = QuadId((key >> 1) as u32);
        best.offer(g, || Step::Collapse(mesh.quad(q), (key & 1) as usize));
    }
    // The collapses, offered first, have tightened the limit: an edge over it now stays
    // over it (the limit never rises), so it is not even listed.
    let limit = best.limit();
    edges.clear();
    for c in corners.iter() {
        for k in 0..4 {
            let lose = c.lose[k] + c.lose[(k + 1) % 4];
            if swap_bound(lose) <= limit {
                let (a, b) = (c.nodes[k], c.nodes[(k + 1) % 4]);
                // Each new diagonal has one end among this quad's other two corners.
                let far = c.gain[(k + 2) % 4].min(c.gain[(k + 3) % 4]);
                // (lower id, higher id) as one key: sorts like the pair.
                edges.push(((a.min(b).0 as u64) << 32 | a.max(b).0 as u64, lose, far));
            }
        }
    }
    // An edge is listed once per quad of the list that holds it, with the same ends' loss:
    // sorted, its entries are next to each other, in edge order (in either order, which
    // the bound below does not depend on).
    edges.sort_unstable_by_key(|e| e.0);
    let mut i = 0;
    while i < edges.len() {
        let (key, lose, far) = edges[i];
        let same = edges[i..].iter().take_while(|e| e.0 == key).count();
        // Seen from both of its quads, each with one end of either new diagonal: no swap of
        // the edge changes the deviation by less than the loss plus both sides' lowest
        // gains, an exact bound (unlike swap_bound) that spares the hexagon.
        let exact = (same == 2).then(|| lose + far + edges[i + 1].2);
        i += same;
        if swap_bound(lose) > best.limit() || exact.is_some_and(|e| e > best.limit()) {
            continue;
        }
        let (u, v) = (NodeId((key >> 32) as u32), NodeId(key as u32));
        swap::options_within(mesh, ctx, u, v, best.limit(), &mut |g, quads| {
            best.offer(g, || Step::Swap(u, v, quads));
            best.limit()
        });
    }
    for &n in around {
        if let Some(g) = doublet::gain(mesh, ctx, n) {
            best.offer(g, || Step::Doublet(n));
        }
    }
    best
}

/// Whether the quad with corners `nodes` can hold a step (a swap of one of its edges, a
/// collapse of a diagonal) that changes the deviation by at most `max_gain` (negative). A
/// corner's excess is its quad count over its ideal one. Without an interior corner of at most
/// two quads or a corner of excess 2 or more:
/// - a swap's edge loses `1 − 2 excess` at each end ([`Ctx::corners`]), so its [`swap_bound`]
///   is at least 0 unless an end is in excess, and at least −2 unless both are;
/// - a collapse merges two interior corners of `qa` and `qc` quads, which changes their
///   deviation by `2 (qa − 2) (qc − 2) − 4`: at least −2 for 3 or 4 quads each, at least 2 if
///   one of them is in excess; the other two corners lose at least 1 each unless in excess.
///
/// So a step of −1 or less needs a corner in excess, and one of −3 or less (what is left to
/// win after a move has risen by its slack) needs two.
fn may_lower(mesh: &Mesh, ctx: &Ctx, nodes: [NodeId; 4], max_gain: i64) -> bool {
    let mut over = 0;
    for n in nodes {
        let quads = mesh.quads_of(n).len() as i64;
        let fixed = mesh.is_fixed(n);
        let excess = quads - ctx.want(n, fixed);
        if excess >= 2 || (!fixed && quads <= 2) {
            return true;
        }
        over += i64::from(excess == 1);
    }
    over >= if max_gain <= -3 { 2 } else { 1 }
}

/// The lowest deviation change [`candidates`] expects of a swap of an edge whose ends'
/// deviations change by `lose` in all on losing a quad each: each end of the new diagonal
/// is taken to lower it by at most 1 (a 3-valent node gaining a quad), 2 for both. But a
/// doublet end lowers it by 3, and a boundary node two or more quads under its ideal count
/// by 3 or more, so a swap onto such ends may be left out although it is within the limit.
fn swap_bound(lose: i64) -> i64 {
    lose - 2
}

/// Reused buffers of a search.
#[derive(Default)]
struct Scratch {
    quads: Vec<QuadId>,
    /// The [`Ctx::corners`] of the quads in `quads` that may hold a step.
    corners: Vec<super::Corners>,
    /// The collapses within the limit, as (quad id and diagonal, deviation change).
    collapses: Vec<(u64, i64)>,
    /// The edges whose swaps may be within the limit ([`swap_bound`]), once per quad of the
    /// list that holds them, as (edge, change of its ends' deviations on losing a quad, the
    /// lowest change of the quad's other two corners' on gaining one).
    edges: Vec<(u64, i64, i64)>,
    nodes: Vec<NodeId>,
    marks: super::Marks,
    quad_marks: super::Marks,
    /// The quads already in `quads` while [`candidates`] gathers them.
    candidate_marks: super::Marks,
}

/// The [`BRANCH`] lowest deviation changes offered, earliest first among equals, at most
/// `max_gain`, sorted.
struct Best {
    len: usize,
    items: [(i64, Step); BRANCH],
    max_gain: i64,
}

impl Best {
    fn new(max_gain: i64) -> Self {
        Best {
            len: 0,
            items: [(0, Step::Doublet(NodeId(0))); BRANCH],
            max_gain,
        }
    }
    /// The highest change that can still enter.
    fn limit(&self) -> i64 {
        if self.len < BRANCH {
            self.max_gain
        } else {
            self.items[BRANCH - 1].0 - 1
        }
    }
    /// Offer a step with change `g` (made only if it enters); offers come in enumeration
    /// order, so a later one never displaces an equal earlier one.
    fn offer(&mut self, g: i64, step: impl FnOnce() -> Step) {
        if g > self.limit() {
            return;
        }
        let mut i = self.len.min(BRANCH - 1);
        self.len = (self.len + 1).min(BRANCH);
        while i > 0 && self.items[i - 1].0 > g {
            self.items[i] = self.items[i - 1];
            i -= 1;
        }
        self.items[i] = (g, step());
    }
    fn iter(&self) -> impl Iterator<Item = (i64, Step)> + '_ {
        self.items[..self.len].iter().copied()
    }
}

/// Do one step and append the nodes whose quads changed to `changed`; false if it could
/// not be done (then `changed` is as it was).
fn apply(mesh: &mut Mesh, txn: &mut Txn, step: Step, changed: &mut Vec<NodeId>) -> bool {
    match step {
        Step::Swap(u, v, quads) => swap::apply(mesh, txn, u, v, quads)
            .map(|s| changed.extend_from_slice(&s))
            .is_some(),
        Step::Collapse(nodes, k) => {
            let Some(q) = mesh
                .edge_quads(nodes[0], nodes[1])
                .find(|&q| mesh.quad(q) == nodes)
            else {
                return false;
            };
            let Some([m, b, d]) = collapse::apply(mesh, txn, q, k) else {
                return false;
            };
            // The new doublets at b or d are what the next step removes.
            changed.extend_from_slice(&[m, b, d]);
            mesh.extend_neighbors(m, changed);
            true
        }
        Step::Doublet(n) => doublet::apply(mesh, txn, n)
            .map(|s| changed.extend_from_slice(&s))
            .is_some(),
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{assert_valid, interior_valences};
    use super::super::{cleanup_with, CleanupOptions};
    use super::*;
    use crate::smooth::{smooth, SmoothOptions};

    /// The 3-3 diamond of `collapse::tests::diamond_mesh` (a 4x4 grid whose centre node is
    /// split in two 3-valent nodes, with 5-valent nodes left and right), pulled apart by a
    /// deviation-neutral swap next to it, then smoothed valid:
    ///
    /// ```text
    ///   +----+----+----+----+          irregular nodes afterwards: two 3s and two 5s,
    ///   |    |    |    |    |          no longer around one quad — no single collapse,
    ///   +----+---n1----+----+          swap, split or doublet deletion lowers the
    ///   |    |  /   \  |    |          deviation, so only a multi-step move (swap back,
    ///   +---(5)      (5)----+          then collapse) removes them
    ///   |    |  \   /  \    |
    ///   +----+---n2-----+---+
    /// ```
    /// The edges of `quads`, each once as (smaller node, larger node), sorted.
    fn edges_of(mesh: &Mesh, quads: impl Iterator<Item = QuadId>) -> Vec<(NodeId, NodeId)> {
        let mut edges: Vec<(NodeId, NodeId)> = quads
            .flat_map(|q| {
                let v = mesh.quad(q);
                (0..4).map(move |k| (v[k].min(v[(k + 1) % 4]), v[k].max(v[(k + 1) % 4])))
            })
            .collect();
        edges.sort_unstable();
        edges.dedup();
        edges
    }

    fn pulled_apart_diamond() -> (Mesh, crate::Domain) {
        let (mut mesh, domain, n1, n2) = super::super::collapse::tests::diamond_mesh();
        let mut ctx = Ctx::new(&mesh, &CleanupOptions::default());
        let edges = edges_of(
            &mesh,
            mesh.live_quads()
                .filter(|&q| mesh.quad(q).iter().any(|&x| x == n1 || x == n2)),
        );
        for (u, v) in edges {
            for (g, quads) in swap::options(&mesh, &ctx, u, v) {
                if g != 0 {
                    continue;
                }
                let mut txn = Txn::begin(&mesh, &mut ctx, &[u, v]);
                swap::apply(&mut mesh, &mut txn, u, v, quads);
                smooth(&mut mesh, &SmoothOptions::default());
                let mut plain = mesh.clone();
                let opts = CleanupOptions {
                    move_steps: 0,
                    ..CleanupOptions::default()
                };
                if cleanup_with(&mut plain, &opts).operations() == 0
                    && crate::smooth::test_meshes::report(&mesh).invalid_elements == 0
                {
                    txn.commit(&mut mesh, &mut ctx);
                    return (mesh, domain);
                }
                txn.abort(&mut mesh);
            }
        }
        panic!("no neutral swap separates the diamond");
    }

    #[test]
    fn a_pulled_apart_diamond_needs_a_multi_step_move() {
        let (mut mesh, domain) = pulled_apart_diamond();
        assert_valid(&mesh, &domain);
        let before = interior_valences(&mesh);
        assert_ne!(before, vec![4; before.len()]);
        assert_eq!(mesh.quad_count(), 17);
        assert_eq!(multi_step_moves(&mut mesh), 1);
        assert_eq!(mesh.quad_count(), 16);
        assert_eq!(interior_valences(&mesh), vec![4; 9]);
        assert_valid(&mesh, &domain);
        assert_eq!(multi_step_moves(&mut mesh), 0);
    }

    /// Every possible step around, in the documented enumeration order (collapses by quad
    /// id, swaps by edge, doublet deletions), the [`BRANCH`] lowest changes within `max_gain`,
    /// earliest first among equals: what [`candidates`] must return, found without its bounds.
    fn all_steps_best(mesh: &Mesh, ctx: &Ctx, around: &[NodeId], max_gain: i64) -> String {
        let mut quads: Vec<QuadId> = around
            .iter()
            .flat_map(|&n| mesh.quads_of(n).to_vec())
            .collect();
        quads.sort_unstable();
        quads.dedup();
        let mut steps = Vec::new();
        for &q in &quads {
            for k in 0..2 {
                if let Some(g) = collapse::gain_with(&ctx.corners(mesh, q), k, true) {
                    steps.push((g, Step::Collapse(mesh.quad(q), k)));
                }
            }
        }
        for (u, v) in edges_of(mesh, quads.iter().copied()) {
            for (g, quads) in swap::options(mesh, ctx, u, v) {
                steps.push((g, Step::Swap(u, v, quads)));
            }
        }
        for &n in around {
            if let Some(g) = doublet::gain(mesh, ctx, n) {
                steps.push((g, Step::Doublet(n)));
            }
        }
        steps.retain(|&(g, _)| g <= max_gain);
        steps.sort_by_key(|&(g, _)| g);
        steps.truncate(BRANCH);
        format!("{steps:?}")
    }

    #[test]
    fn candidates_are_the_best_steps_around_in_enumeration_order() {
        // The paver's 3-5 pairs offer collapses and swaps of equal changes; the diamonds offer
        // the lowering steps that end a move (a collapse between two 5s: −4).
        let meshes = [
            super::super::tests::paved("pit"),
            super::super::collapse::tests::diamond_mesh().0,
            pulled_apart_diamond().0,
        ];
        let (mut collapses, mut lowering) = (0, 0);
        for mesh in &meshes {
            let ctx = Ctx::new(mesh, &CleanupOptions::default());
            let mut scratch = Scratch::default();
            // Newest first, so that the quads are not met in id order.
            // The irregular nodes, and regular ones too, where the best steps can be neutral.
            let mut starts: Vec<NodeId> = mesh
                .live_nodes()
                .filter(|&n| !mesh.is_fixed(n) && !mesh.quads_of(n).is_empty())
                .collect();
            starts.reverse();
            for &s in &starts {
                let mut around = mesh.neighbors(s);
                around.push(s);
                around.reverse();
                // −1 and −3: what the last step of a move may change after rising by 0 or by
                // the slack (see `may_lower`).
                for max_gain in [SLACK, 0, -1, -3] {
                    let got: Vec<(i64, Step)> =
                        candidates(mesh, &ctx, &around, max_gain, &mut scratch)
                            .iter()
                            .collect();
                    collapses += got
                        .iter()
                        .filter(|(_, s)| matches!(s, Step::Collapse(..)))
                        .count();
                    if max_gain == -3 {
                        lowering += got.len();
                    }
                    assert_eq!(
                        format!("{got:?}"),
                        all_steps_best(mesh, &ctx, &around, max_gain),
                        "around {around:?}, max_gain {max_gain}"
                    );
                }
            }
        }
        assert!(collapses > 0 && lowering > 0);
    }

    #[test]
    fn a_regular_grid_is_left_alone() {
        let (mut mesh, domain, _) = crate::smooth::test_meshes::grid(5, 5);
        let before = mesh.clone();
        assert_eq!(multi_step_moves(&mut mesh), 0);
        assert_eq!(mesh.compact(), before.compact());
        assert_valid(&mesh, &domain);
    }

    #[test]
    fn moves_keep_the_triangle_split_mesh_valid_and_never_raise_the_deviation() {
        for n in [3, 4, 6] {
            let (mut mesh, domain) = super::super::tests::tri_split_mesh(n);
            let mut ctx = Ctx::new(&mesh, &CleanupOptions::default());
            let before = ctx.total_deviation(&mesh);
            let done = run(&mut mesh, &mut ctx);
            assert_valid(&mesh, &domain);
            assert!(ctx.total_deviation(&mesh) <= before);
            assert!(
                done == 0 || ctx.total_deviation(&mesh) < before,
                "{n}: {done} moves"
            );
        }
    }
}
