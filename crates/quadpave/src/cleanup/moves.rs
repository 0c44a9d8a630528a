//! Multi-step moves: most irregular nodes the paver leaves come in 3-5 pairs that no single
//! operation removes, but a few deviation-neutral steps (a swap that carries a 3-5 pair one
//! edge further, a collapse that leaves a doublet) bring them next to a partner that the last
//! step annihilates. From each irregular node this searches sequences of up to
//! [`MAX_STEPS`] swaps, collapses and doublet deletions whose intermediate deviation never
//! rises more than [`SLACK`] above the start, and keeps the first sequence that lowers the
//! valence deviation and passes the quality check of [`Txn`] after local smoothing. The search
//! is purely topological (cheap valence counts); only a finished sequence is smoothed.

use super::{collapse, doublet, swap, Ctx, Txn};
use crate::mesh::{Mesh, NodeId, QuadId};

/// Most steps in a move.
pub const MAX_STEPS: usize = 3;
/// How far the deviation may rise above its starting value in the middle of a move.
const SLACK: i64 = 2;
/// Candidates tried at each step, best first.
const BRANCH: usize = 8;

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
    let starts: Vec<NodeId> = mesh.live_nodes().filter(|&n| irregular(mesh, ctx, n)).collect();
    let mut done = 0;
    for s in starts {
        if irregular(mesh, ctx, s) && try_from(mesh, ctx, s) {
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
pub(crate) fn try_from(mesh: &mut Mesh, ctx: &mut Ctx, s: NodeId) -> bool {
    // The quality before is judged over everything a move of MAX_STEPS steps can touch.
    let mut ring = vec![s];
    for _ in 0..MAX_STEPS {
        let mut next = ring.clone();
        for &n in &ring {
            next.extend(mesh.neighbors(n));
        }
        next.sort_unstable();
        next.dedup();
        ring = next;
    }
    let mut txn = Txn::begin(mesh, &ring);
    let mut seeds = Vec::new();
    if search(mesh, ctx, &mut txn, &[s], MAX_STEPS, 0, &mut seeds) {
        txn.commit(mesh);
        true
    } else {
        txn.abort(mesh);
        false
    }
}

/// Depth-first search of the steps after `acc` deviation change so far, next to `around`.
/// On success the mesh holds the accepted move (not yet committed).
fn search(
    mesh: &mut Mesh,
    ctx: &mut Ctx,
    txn: &mut Txn,
    around: &[NodeId],
    steps_left: usize,
    acc: i64,
    seeds: &mut Vec<NodeId>,
) -> bool {
    let first = steps_left == MAX_STEPS;
    for (g, step) in candidates(mesh, ctx, around).into_iter().take(BRANCH) {
        let total = acc + g;
        // A single improving step is the plain operations' job.
        let finishing = total < 0 && !first;
        if !finishing && (steps_left == 1 || total > SLACK) {
            continue;
        }
        let mark = txn.mark();
        let seeds_mark = seeds.len();
        let Some(changed) = apply(mesh, txn, step) else {
            txn.rollback_to(mesh, mark);
            continue;
        };
        seeds.extend_from_slice(&changed);
        if finishing {
            if txn.smooth_and_judge(mesh, ctx, seeds) {
                return true;
            }
            ctx.stats.refused += 1;
        } else if search(mesh, ctx, txn, &changed, steps_left - 1, total, seeds) {
            return true;
        }
        txn.rollback_to(mesh, mark);
        seeds.truncate(seeds_mark);
    }
    false
}

/// The steps possible at the quads of `around`, best (lowest deviation change) first.
fn candidates(mesh: &Mesh, ctx: &Ctx, around: &[NodeId]) -> Vec<(i64, Step)> {
    let mut quads: Vec<QuadId> = Vec::new();
    for &n in around {
        if mesh.node_alive(n) {
            quads.extend_from_slice(mesh.quads_of(n));
        }
    }
    quads.sort_unstable();
    quads.dedup();
    let mut edges: Vec<(NodeId, NodeId)> = Vec::new();
    let mut out = Vec::new();
    for &q in &quads {
        for k in 0..2 {
            if let Some(g) = collapse::gain_with(mesh, ctx, q, k, true) {
                out.push((g, Step::Collapse(mesh.quad(q), k)));
            }
        }
        let v = mesh.quad(q);
        for k in 0..4 {
            let (a, b) = (v[k], v[(k + 1) % 4]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    edges.dedup();
    for (u, v) in edges {
        for (g, quads) in swap::options(mesh, ctx, u, v) {
            out.push((g, Step::Swap(u, v, quads)));
        }
    }
    for &n in around {
        if let Some(g) = doublet::gain(mesh, ctx, n) {
            out.push((g, Step::Doublet(n)));
        }
    }
    out.sort_by_key(|c| c.0);
    out
}

/// Do one step; returns the nodes whose quads changed.
fn apply(mesh: &mut Mesh, txn: &mut Txn, step: Step) -> Option<Vec<NodeId>> {
    match step {
        Step::Swap(u, v, quads) => swap::apply(mesh, txn, u, v, quads).map(|s| s.to_vec()),
        Step::Collapse(nodes, k) => {
            let q = mesh
                .edge_quads(nodes[0], nodes[1])
                .find(|&q| mesh.quad(q) == nodes)?;
            let [m, b, d] = collapse::apply(mesh, txn, q, k)?;
            // The new doublets at b or d are what the next step removes.
            let mut out = vec![m, b, d];
            out.extend(mesh.neighbors(m));
            Some(out)
        }
        Step::Doublet(n) => doublet::apply(mesh, txn, n).map(|s| s.to_vec()),
    }
}
