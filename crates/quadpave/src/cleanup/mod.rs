//! Step 7: topological clean-up (§3.3 of the paper).
//!
//! Operations, each in its own module and each refused when it would leave its neighbourhood
//! with more invalid quads or a worse worst element:
//!
//! | operation | what it does | module |
//! |---|---|---|
//! | delete doublets ("isolated node") | an interior node with two quads: merge them | [`doublet`] |
//! | merge specific nodes (diamond, 3-3) | a quad whose opposite interior nodes are 3-valent: collapse its diagonal | [`collapse`] |
//! | merge specific nodes (quad-in-quad) | a quad of four 3-valent nodes inside four trapezoids: one quad instead of five | [`pillow`] |
//! | 4-2 transform / edge swap | re-split the hexagon of two quads along another diagonal | [`swap`] |
//! | insert an element at a 6-valent node | split the node in two, with a new quad between | [`split`] |
//! | tiny-quad collapse | a quad far smaller than the quads around it: merge the ends of a diagonal, kept only if its neighbourhood gets no worse | [`tiny`] |
//! | multi-step moves | up to four swaps / collapses / doublet deletions that carry a 3-5 pair to a partner and annihilate both | [`moves`] |
//!
//! All but the tiny-quad collapse reduce the *valence deviation*: `(quads − 4)²` summed over
//! interior nodes plus `(quads − ideal)²` over boundary nodes (squared, so that one 6-valent node counts worse
//! than two 5-valent ones: its quads cannot get better than 60° corners), where `ideal` is the boundary angle in right angles
//! (1 at a 90° corner, 2 on a straight boundary, 3 at a 270° re-entrant corner). After each
//! change the nodes around it get local smoothing ([`crate::smooth::smooth_nodes`]); the
//! change is then checked with exact predicates and rolled back if it failed. Boundary nodes
//! are never moved or removed and boundary edges never change. [`cleanup`] repeats the
//! operations until none applies (every operation lowers the deviation or the quad count, and
//! only the tiny-quad collapse, which lowers the count, can raise the deviation; a pass limit
//! guards the end).
//!
//! Cost: the first pass looks at the whole mesh; later passes only at what a change could
//! have made possible. Each commit stamps the nodes within `READ_RADIUS` (3) quads of what it
//! changed (everything a single operation reads), and each operation keeps a work list of
//! the candidates that failed, retrying one only when something near it was stamped since.
//! A multi-step move from a node is searched again only after a topological change within
//! its reach. So the work after the first pass follows the number of changes, not the mesh
//! size times the number of passes.

pub mod census;
pub mod collapse;
pub mod doublet;
pub mod moves;
pub mod pillow;
pub mod split;
pub mod swap;
pub mod tiny;

use crate::geom::{interior_angle, orient, Point};
use crate::mesh::{Mesh, NodeId, QuadId};
use crate::smooth::{badness_of_qeas, quad_badness, smooth_nodes, smooth_nodes_until};

/// Options of the clean-up.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct CleanupOptions {
    /// Most passes over the mesh.
    pub max_passes: usize,
    /// Constrained Laplacian sweeps of the local smoothing after each operation.
    pub local_smoothing: usize,
    /// An operation may leave its neighbourhood's worst QEAS higher than before only up to
    /// this value (the final smoothing improves it further).
    pub max_qeas: f64,
    /// Most steps of a multi-step move ([`moves`]); 0 turns them off.
    pub move_steps: usize,
}

impl Default for CleanupOptions {
    fn default() -> Self {
        CleanupOptions {
            max_passes: 8,
            local_smoothing: 4,
            max_qeas: 0.5,
            move_steps: 4,
        }
    }
}

/// What the clean-up did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CleanupStats {
    pub passes: usize,
    pub doublets: usize,
    pub collapses: usize,
    pub swaps: usize,
    pub splits: usize,
    pub pillows: usize,
    /// Multi-step moves ([`moves`]).
    pub moves: usize,
    /// Tiny quads collapsed ([`tiny`]).
    pub tiny: usize,
    /// Operations tried and rolled back because the result was invalid or worse.
    pub refused: usize,
    /// Valence deviation before and after.
    pub deviation_before: usize,
    pub deviation_after: usize,
    /// Quads still inverted or not convex after the initial untangling.
    pub invalid_before: usize,
}

impl CleanupStats {
    pub fn operations(&self) -> usize {
        self.doublets
            + self.collapses
            + self.swaps
            + self.splits
            + self.pillows
            + self.moves
            + self.tiny
    }
}

/// Improve the topology of a finished mesh with the default options.
pub fn cleanup(mesh: &mut Mesh) -> CleanupStats {
    cleanup_with(mesh, &CleanupOptions::default())
}

/// Improve the topology of a finished mesh.
pub fn cleanup_with(mesh: &mut Mesh, opts: &CleanupOptions) -> CleanupStats {
    let mut ctx = Ctx::new(mesh, opts);
    ctx.stats.deviation_before = ctx.total_deviation(mesh);
    // The operations are judged by the quality around them: untangle what the paver left
    // first, so that an inverted quad neither blocks nor excuses them.
    ctx.stats.invalid_before = crate::smooth::untangle(mesh);
    for _ in 0..opts.max_passes {
        ctx.stats.passes += 1;
        let before = ctx.stats.operations();
        doublet::run(mesh, &mut ctx);
        pillow::run(mesh, &mut ctx);
        collapse::run(mesh, &mut ctx);
        split::run(mesh, &mut ctx);
        swap::run(mesh, &mut ctx);
        doublet::run(mesh, &mut ctx);
        if ctx.stats.operations() == before && opts.move_steps > 0 {
            moves::run(mesh, &mut ctx);
        }
        // Last: the valence operations often remove a tiny quad in a better way.
        if ctx.stats.operations() == before {
            tiny::run(mesh, &mut ctx);
        }
        ctx.trim_change_log();
        if ctx.stats.operations() == before {
            break;
        }
    }
    ctx.stats.deviation_after = ctx.total_deviation(mesh);
    ctx.stats.clone()
}

/// Shared state of the clean-up: the ideal quad count of each boundary node and the stats.
pub(crate) struct Ctx {
    ideal: Vec<u8>,
    opts: CleanupOptions,
    pub(crate) stats: CleanupStats,
    /// Commits so far, and for each node the commit that last changed its quads: lets a
    /// search skip a start whose neighbourhood did not change since it last failed there.
    pub(crate) clock: u32,
    pub(crate) changed_at: Vec<u32>,
    /// For each node: one more than the clock when a multi-step move from it last failed.
    pub(crate) failed_at: Vec<u32>,
    /// For each node: the last commit that changed a quad or moved a node within
    /// [`READ_RADIUS`] quads of it, i.e. anything a single operation there looks at.
    near_change_at: Vec<u32>,
    /// The nodes stamped in `near_change_at`, in order (with repeats): what the
    /// [`Worklist`]s have to look at again.
    near_change_log: Vec<NodeId>,
    /// One work list per single operation, indexed by [`Op`].
    lists: [Worklist; 6],
    marks: Marks,
    quad_marks: Marks,
    /// For each quad judged by [`Txn::smooth_and_judge`]: when it is final.
    quad_when: Vec<u32>,
    /// The lowest gain bound the last swap run ended with (see `swap::run`).
    pub(crate) swap_floor: Option<i64>,
}

/// How many quads away from its candidate (node, or any node of its quad) a single operation
/// reads the mesh: its seeds are within one quad, the nodes it smooths within two, and their
/// quads' corners, whose positions the smoothing and the judging read, within three.
const READ_RADIUS: usize = 3;

/// The single operations that keep work lists (see [`Ctx::work`]).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Op {
    Doublet,
    Pillow,
    Collapse,
    Split,
    Swap,
    Tiny,
}

/// What a single operation still has to look at. Its first run scans the whole mesh; a later
/// run looks only at the candidates near a change since its last run, and tries those near a
/// change since they were last tried: a try that reads nothing changed fails again.
///
/// Why the candidates away from every change need no look: each was looked at in an earlier
/// run ([`Ctx::must_try`]) and left with its last try stamped after every change near it
/// then. A later change near it stamps its nodes and logs them (`Ctx::mark_near`), so that
/// the next run finds it among the quads (or nodes) of the log; without one, `must_try`
/// would still refuse it. (Keeping the failed candidates and walking them every run, as
/// before, cost about 10 ms per pass on `scale_1e6`, all refused.)
#[derive(Default)]
struct Worklist {
    started: bool,
    /// How much of `Ctx::near_change_log` the last run took in.
    consumed: usize,
    /// For each candidate: one more than the clock when it was last tried (0: never).
    tried_at: Vec<u32>,
}

impl Ctx {
    pub(crate) fn new(mesh: &Mesh, opts: &CleanupOptions) -> Self {
        let nf = mesh.n_fixed();
        let mut prev = vec![NodeId(0); nf];
        for i in 0..nf as u32 {
            let nx = mesh.boundary_next(NodeId(i));
            prev[nx.idx()] = NodeId(i);
        }
        let ideal = (0..nf as u32)
            .map(|i| {
                let n = NodeId(i);
                let a = interior_angle(
                    mesh.pos(prev[i as usize]),
                    mesh.pos(n),
                    mesh.pos(mesh.boundary_next(n)),
                );
                (a / std::f64::consts::FRAC_PI_2).round().clamp(1.0, 4.0) as u8
            })
            .collect();
        Ctx {
            ideal,
            opts: opts.clone(),
            stats: CleanupStats::default(),
            clock: 0,
            changed_at: Vec::new(),
            failed_at: Vec::new(),
            near_change_at: Vec::new(),
            near_change_log: Vec::new(),
            lists: Default::default(),
            marks: Marks::default(),
            quad_marks: Marks::default(),
            quad_when: Vec::new(),
            swap_floor: None,
        }
    }

    /// The candidates (node ids, or quad ids for `quads`) that operation `op` has to look at
    /// now, in id order, each satisfying `wanted`: all of them on its first run, afterwards
    /// those near a change since (see [`Worklist`]). Go through them with [`Ctx::must_try`].
    pub(crate) fn work(
        &mut self,
        mesh: &Mesh,
        op: Op,
        quads: bool,
        wanted: impl Fn(&Mesh, u32) -> bool,
    ) -> Vec<u32> {
        let log_len = self.near_change_log.len();
        let list = &mut self.lists[op as usize];
        let out = if !list.started {
            list.started = true;
            let slots = if quads {
                mesh.quad_slots()
            } else {
                mesh.node_slots()
            };
            (0..slots as u32).filter(|&x| wanted(mesh, x)).collect()
        } else {
            // Each candidate once (the log repeats nodes), then in id order.
            let seen = &mut self.marks;
            seen.clear();
            let nodes = &mut self.quad_marks;
            nodes.clear();
            let mut near = Vec::new();
            for &n in &self.near_change_log[list.consumed..] {
                // A logged node may have been dropped since (see `Mesh::trim_dead_tail`).
                if !node_live(mesh, n.0) || !nodes.insert(n.idx()) {
                    continue;
                }
                if quads {
                    for &q in mesh.quads_of(n) {
                        if seen.insert(q.idx()) {
                            near.push(q.0);
                        }
                    }
                } else if seen.insert(n.idx()) {
                    near.push(n.0);
                }
            }
            near.retain(|&x| wanted(mesh, x));
            near.sort_unstable();
            near
        };
        list.consumed = log_len;
        out
    }

    /// The lowest change of deviation on gaining a quad over the live nodes changed since
    /// `op`'s last run listed its candidates (`i64::MAX` for none).
    pub(crate) fn lowest_logged_gain(&self, mesh: &Mesh, op: Op) -> i64 {
        self.near_change_log[self.lists[op as usize].consumed..]
            .iter()
            .filter(|&&n| node_live(mesh, n.0) && !mesh.quads_of(n).is_empty())
            .map(|&n| self.dev_change(mesh, n, 1))
            .min()
            .unwrap_or(i64::MAX)
    }

    /// Whether candidate `x` of `op` (from [`Ctx::work`]) has to be tried: on the first run
    /// always, later only if something it reads changed since its last try. Records the try.
    pub(crate) fn must_try(&mut self, mesh: &Mesh, op: Op, quads: bool, x: u32) -> bool {
        if !self.changed_since_try(mesh, op, quads, x) {
            return false;
        }
        let list = &mut self.lists[op as usize];
        let i = x as usize;
        if list.tried_at.len() <= i {
            list.tried_at.resize(i + 1, 0);
        }
        list.tried_at[i] = self.clock + 1;
        true
    }

    /// Whether candidate `x` of `op` was never tried, or something it reads changed since.
    fn changed_since_try(&self, mesh: &Mesh, op: Op, quads: bool, x: u32) -> bool {
        let changed = if quads {
            mesh.quad(QuadId(x))
                .iter()
                .map(|n| self.near_change_at.get(n.idx()).copied().unwrap_or(0))
                .max()
                .unwrap_or(0)
        } else {
            self.near_change_at.get(x as usize).copied().unwrap_or(0)
        };
        let last = self.lists[op as usize]
            .tried_at
            .get(x as usize)
            .copied()
            .unwrap_or(0);
        last == 0 || changed >= last
    }

    /// Stamp the nodes within [`READ_RADIUS`] quads of `touched` with the current clock.
    fn mark_near(&mut self, mesh: &Mesh, touched: &[NodeId]) {
        let clock = self.clock;
        let mut nodes: Vec<NodeId> = Vec::with_capacity(touched.len() * 16);
        self.marks.clear();
        for &n in touched {
            if mesh.node_alive(n) && self.marks.insert(n.idx()) {
                nodes.push(n);
            }
        }
        let mut from = 0;
        for _ in 0..READ_RADIUS {
            let to = nodes.len();
            for i in from..to {
                for &q in mesh.quads_of(nodes[i]) {
                    for m in mesh.quad(q) {
                        if self.marks.insert(m.idx()) {
                            nodes.push(m);
                        }
                    }
                }
            }
            from = to;
        }
        let len = mesh.node_slots();
        if self.near_change_at.len() < len {
            self.near_change_at.resize(len, 0);
        }
        for &n in &nodes {
            self.near_change_at[n.idx()] = clock;
        }
        self.near_change_log.extend_from_slice(&nodes);
    }

    /// Drop the part of the change log that every work list has taken in.
    fn trim_change_log(&mut self) {
        let done = self.lists.iter().map(|l| l.consumed).min().unwrap_or(0);
        self.near_change_log.drain(..done);
        for l in &mut self.lists {
            l.consumed -= done;
        }
    }

    /// The quad count node `n` should have: its ideal one on the boundary (`fixed`), else 4.
    #[inline]
    pub(crate) fn want(&self, n: NodeId, fixed: bool) -> i64 {
        if fixed {
            self.ideal[n.idx()] as i64
        } else {
            4
        }
    }

    /// Valence deviation of node `n` if it had `quads` quads.
    #[inline]
    pub(crate) fn dev(&self, mesh: &Mesh, n: NodeId, quads: usize) -> i64 {
        (quads as i64 - self.want(n, mesh.is_fixed(n))).pow(2)
    }

    /// The corners of quad `q` with their quad counts and deviation changes on losing and
    /// on gaining one.
    #[inline]
    pub(crate) fn corners(&self, mesh: &Mesh, q: QuadId) -> Corners {
        let nodes = mesh.quad(q);
        let mut c = Corners {
            nodes,
            quads: [0; 4],
            fixed: [false; 4],
            lose: [0; 4],
            gain: [0; 4],
        };
        for (i, &n) in nodes.iter().enumerate() {
            let quads = mesh.quads_of(n).len();
            let fixed = mesh.is_fixed(n);
            // Ctx::dev_change's values, with the ideal count looked up once: `(q ± 1 − w)² −
            // (q − w)²` is `1 ± 2 (q − w)`, and a node without quads cannot lose one.
            let excess = quads as i64 - self.want(n, fixed);
            c.quads[i] = quads;
            c.fixed[i] = fixed;
            c.lose[i] = if quads == 0 { 0 } else { 1 - 2 * excess };
            c.gain[i] = 1 + 2 * excess;
        }
        c
    }

    /// Change of node `n`'s deviation when its quad count changes by `delta`.
    #[inline]
    pub(crate) fn dev_change(&self, mesh: &Mesh, n: NodeId, delta: i64) -> i64 {
        let q = mesh.quads_of(n).len() as i64;
        self.dev(mesh, n, (q + delta).max(0) as usize) - self.dev(mesh, n, q as usize)
    }

    pub(crate) fn total_deviation(&self, mesh: &Mesh) -> usize {
        mesh.live_nodes()
            .filter(|&n| mesh.is_fixed(n) || !mesh.quads_of(n).is_empty())
            .map(|n| self.dev(mesh, n, mesh.quads_of(n).len()) as usize)
            .sum()
    }
}

/// What the steps on one quad are judged by, read once for all of them: its corners, their
/// quad counts, which are boundary nodes, and the change of their deviations on losing a
/// quad and on gaining one ([`Ctx::dev_change`] by −1 and by 1).
#[derive(Copy, Clone, Debug)]
pub(crate) struct Corners {
    pub(crate) nodes: [NodeId; 4],
    pub(crate) quads: [usize; 4],
    pub(crate) fixed: [bool; 4],
    pub(crate) lose: [i64; 4],
    pub(crate) gain: [i64; 4],
}

/// The quads around an interior node in counter-clockwise order, each as
/// `(quad, [a, b, c])` with the quad being `n, a, b, c`; consecutive entries share the edge
/// `n-c` = `n-a'`. `None` when the quads do not close into one fan (boundary node,
/// non-manifold, or too many quads).
pub(crate) fn fan(mesh: &Mesh, n: NodeId) -> Option<Vec<(QuadId, [NodeId; 3])>> {
    let qs = mesh.quads_of(n);
    if qs.len() < 2 || qs.len() > 16 {
        return None;
    }
    let rel: Vec<(QuadId, [NodeId; 3])> = qs
        .iter()
        .map(|&q| {
            let v = mesh.quad(q);
            let k = v.iter().position(|&x| x == n).unwrap_or(0);
            (q, [v[(k + 1) % 4], v[(k + 2) % 4], v[(k + 3) % 4]])
        })
        .collect();
    let mut out = Vec::with_capacity(rel.len());
    out.push(rel[0]);
    while out.len() < rel.len() {
        let c = out.last().unwrap().1[2];
        let next = rel.iter().find(|r| r.1[0] == c)?;
        if out.iter().any(|o| o.0 == next.0) {
            return None;
        }
        out.push(*next);
    }
    (out.last().unwrap().1[2] == out[0].1[0]).then_some(out)
}

/// Visit marks over node or quad ids, all cleared at once by starting a new generation.
#[derive(Default)]
pub(crate) struct Marks {
    generation: u32,
    at: Vec<u32>,
}

impl Marks {
    /// Forget every mark.
    pub(crate) fn clear(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.at.fill(0);
            self.generation = 1;
        }
    }
    /// Mark `i`; true if it was not marked yet.
    #[inline]
    pub(crate) fn insert(&mut self, i: usize) -> bool {
        if self.at.len() <= i {
            self.at.resize(i + 1, 0);
        }
        let fresh = self.at[i] != self.generation;
        self.at[i] = self.generation;
        fresh
    }
}

/// Whether quad id `q` names a live quad (ids past the end, dropped by
/// [`Mesh::trim_dead_tail`], do not).
pub(crate) fn quad_live(mesh: &Mesh, q: u32) -> bool {
    (q as usize) < mesh.quad_slots() && mesh.quad_alive(QuadId(q))
}

/// Whether node id `n` names a live node (see [`quad_live`]).
pub(crate) fn node_live(mesh: &Mesh, n: u32) -> bool {
    (n as usize) < mesh.node_slots() && mesh.node_alive(NodeId(n))
}

/// Whether `a-b` is an edge of the mesh.
pub(crate) fn has_edge(mesh: &Mesh, a: NodeId, b: NodeId) -> bool {
    mesh.edge_quads(a, b).next().is_some()
}

/// (invalid quads, worst corner of the valid ones) of a set of quads. The worst corner is
/// measured by its badness ([`crate::smooth::corner_badness`]: `cos²`, which orders convex
/// corners like QEAS does without its arc tangents, or the stretch of a corner whose edges
/// differ more than fourfold, the smoother's measure too).
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct RegionScore {
    invalid: usize,
    worst: f64,
}

/// Whether quad `q` has a corner at a boundary node that is too flat for one
/// ([`crate::geom::too_flat_for_boundary`]).
fn flat_boundary_corner(mesh: &Mesh, q: QuadId) -> bool {
    let n = mesh.quad(q);
    let p = mesh.quad_points(q);
    (0..4).any(|k| {
        mesh.is_fixed(n[k])
            && crate::geom::too_flat_for_boundary(p[(k + 3) % 4], p[k], p[(k + 1) % 4])
    })
}

pub(crate) fn quad_is_valid(p: [Point; 4]) -> bool {
    (0..4).all(|i| orient(p[(i + 3) % 4], p[i], p[(i + 1) % 4]) > 0.0)
}

/// The quads within one edge of the seed nodes, each once, in no particular order (what is
/// read of them, a [`RegionScore`], does not depend on it). Leaves them marked in
/// `ctx.quad_marks`.
pub(crate) fn region_quads(mesh: &Mesh, ctx: &mut Ctx, seeds: &[NodeId]) -> Vec<QuadId> {
    let (seen, quads_seen) = (&mut ctx.marks, &mut ctx.quad_marks);
    seen.clear();
    quads_seen.clear();
    let mut out = Vec::new();
    let mut around = Vec::new();
    // Each seed once (a move's seeds repeat nodes that several of its steps changed).
    for &s in seeds {
        if !mesh.node_alive(s) || !seen.insert(s.idx()) {
            continue;
        }
        around.clear();
        around.push(s);
        mesh.extend_neighbors(s, &mut around);
        for &t in &around {
            for &q in mesh.quads_of(t) {
                if quads_seen.insert(q.idx()) {
                    out.push(q);
                }
            }
        }
    }
    out
}

impl RegionScore {
    const EMPTY: RegionScore = RegionScore {
        invalid: 0,
        worst: 0.0,
    };
    /// Count the quad with corners `p`.
    fn add(&mut self, p: [Point; 4]) {
        let (bad, valid) = quad_badness(p);
        if valid {
            self.worst = self.worst.max(bad);
        } else {
            self.invalid += 1;
        }
    }
}

pub(crate) fn region_score(mesh: &Mesh, quads: &[QuadId]) -> RegionScore {
    let mut s = RegionScore::EMPTY;
    for &q in quads {
        if mesh.quad_alive(q) {
            s.add(mesh.quad_points(q));
        }
    }
    s
}

/// The verdict of [`Txn::smooth_and_judge`] over the quads judged so far.
struct Verdict {
    before: RegionScore,
    /// The worst corner the change may leave.
    allowed: f64,
    /// The [`region_score`] of the judged quads so far.
    after: RegionScore,
    /// Whether every quad the operation made is strictly convex, without a nearly flat corner
    /// at a boundary node (which no smoothing can change), whatever was around it.
    made_valid: bool,
}

impl Verdict {
    /// Judge quad `q` where it is: one of the region, or one the operation made.
    fn add(&mut self, mesh: &Mesh, q: QuadId, made: bool) {
        if made {
            self.made_valid &= quad_is_valid(mesh.quad_points(q)) && !flat_boundary_corner(mesh, q);
        } else {
            self.after.add(mesh.quad_points(q));
        }
    }
    /// Whether the change is refused: a made quad is not valid, or there are more invalid
    /// quads than before, or as many and a worse worst corner than allowed. Judging more
    /// quads only adds invalid quads and raises the worst corner: a refusal stays one.
    fn refused(&self) -> bool {
        let (after, before) = (&self.after, &self.before);
        !self.made_valid
            || after.invalid > before.invalid
            || (after.invalid >= before.invalid && after.worst > self.allowed)
    }
}

/// One recorded edit of a [`Txn`].
#[derive(Copy, Clone, Debug)]
enum Edit {
    Added(QuadId),
    Removed(QuadId, [NodeId; 4]),
    Replaced(QuadId, [NodeId; 4]),
    NewNode(NodeId),
    Moved(NodeId, Point),
    Doomed(NodeId),
}

/// A reversible batch of mesh edits, kept as an ordered log so that a search can undo its
/// last steps ([`Txn::mark`], [`Txn::rollback_to`]) and try others.
#[derive(Default)]
pub(crate) struct Txn {
    log: Vec<Edit>,
    /// The score of the region before the change, taken when first needed
    /// ([`Txn::score_before`]): most move searches never judge.
    before: Option<RegionScore>,
    /// The quads the score is taken over (those within one edge of the seeds at the start);
    /// the score after the change is taken over what is left of them and the new quads.
    region: Vec<QuadId>,
    /// Keep the change only if the worst element gets no worse ([`Txn::no_worse`]).
    no_worse: bool,
    /// Scratch for [`collapse::apply`]: the quads of a merged node.
    pub(crate) relinked: Vec<QuadId>,
}

impl Txn {
    /// Start a change around `seeds` (the nodes whose quads it edits).
    pub(crate) fn begin(mesh: &Mesh, ctx: &mut Ctx, seeds: &[NodeId]) -> Self {
        Txn::begin_over(region_quads(mesh, ctx, seeds))
    }
    /// Start a change judged over the quads `region` (the [`region_quads`] of its seeds).
    pub(crate) fn begin_over(region: Vec<QuadId>) -> Self {
        Txn {
            before: None,
            region,
            log: Vec::new(),
            no_worse: false,
            relinked: Vec::new(),
        }
    }
    /// Judge strictly: the neighbourhood's worst element must not get worse at all, instead of
    /// only staying below [`CleanupOptions::max_qeas`] (for an operation that raises the
    /// valence deviation).
    pub(crate) fn no_worse(mut self) -> Self {
        self.no_worse = true;
        self
    }
    pub(crate) fn remove_quad(&mut self, mesh: &mut Mesh, q: QuadId) {
        self.log.push(Edit::Removed(q, mesh.quad(q)));
        mesh.remove_quad(q);
    }
    pub(crate) fn add_quad(&mut self, mesh: &mut Mesh, nodes: [NodeId; 4]) -> QuadId {
        let q = mesh.add_quad(nodes);
        self.log.push(Edit::Added(q));
        q
    }
    pub(crate) fn replace_quad(&mut self, mesh: &mut Mesh, q: QuadId, nodes: [NodeId; 4]) {
        self.log.push(Edit::Replaced(q, mesh.quad(q)));
        mesh.replace_quad(q, nodes);
    }
    pub(crate) fn add_node(&mut self, mesh: &mut Mesh, p: Point) -> NodeId {
        let n = mesh.add_node(p);
        self.log.push(Edit::NewNode(n));
        n
    }
    /// Delete `n` on commit (it must have lost all its quads by then).
    pub(crate) fn doom(&mut self, n: NodeId) {
        self.log.push(Edit::Doomed(n));
    }

    /// The [`region_score`] of the region before the change: each quad as it was (the log
    /// keeps what a changed one was) where its nodes are, which only the judge's smoothing
    /// moves, and a refused judgement moves back.
    fn score_before(&mut self, mesh: &Mesh) -> RegionScore {
        if let Some(before) = self.before {
            return before;
        }
        let mut s = RegionScore::EMPTY;
        for &q in &self.region {
            let nodes = self
                .log
                .iter()
                .find_map(|e| match *e {
                    Edit::Removed(r, nodes) | Edit::Replaced(r, nodes) if r == q => Some(nodes),
                    _ => None,
                })
                .unwrap_or_else(|| mesh.quad(q));
            s.add(nodes.map(|n| mesh.pos(n)));
        }
        self.before = Some(s);
        s
    }

    /// A point to come back to with [`Txn::rollback_to`].
    pub(crate) fn mark(&self) -> usize {
        self.log.len()
    }

    /// Smooth around the changed nodes, then keep the change if the neighbourhood has no more
    /// invalid quads than before and its worst QEAS did not grow past `max(before, max_qeas)`;
    /// otherwise undo everything. Returns whether it was kept.
    pub(crate) fn finish(mut self, mesh: &mut Mesh, ctx: &mut Ctx, seeds: &[NodeId]) -> bool {
        let ok = self.smooth_and_judge(mesh, ctx, seeds);
        if ok {
            self.commit(mesh, ctx);
        } else {
            ctx.stats.refused += 1;
            self.rollback_to(mesh, 0);
        }
        ok
    }

    /// Undo everything without counting a refusal (a search that found nothing).
    pub(crate) fn abort(mut self, mesh: &mut Mesh) {
        self.rollback_to(mesh, 0);
    }

    /// The movable nodes within one edge of `seeds`, to be smoothed in this order: the seeds
    /// first, so that their neighbours adapt to them (each part in id order). Their positions
    /// are logged, so that a rollback restores them.
    fn nodes_to_smooth(&mut self, mesh: &Mesh, seeds: &[NodeId]) -> Vec<NodeId> {
        let mut around: Vec<NodeId> = Vec::new();
        for &s in seeds {
            if mesh.node_alive(s) && !mesh.quads_of(s).is_empty() {
                around.push(s);
                mesh.extend_neighbors(s, &mut around);
            }
        }
        around.sort_unstable();
        around.dedup();
        around.retain(|&n| !mesh.is_fixed(n));
        let (mut nodes, rest): (Vec<NodeId>, Vec<NodeId>) =
            around.into_iter().partition(|n| seeds.contains(n));
        nodes.extend_from_slice(&rest);
        for &n in &nodes {
            self.log.push(Edit::Moved(n, mesh.pos(n)));
        }
        nodes
    }

    /// Smooth around `seeds` before changing anything and judge the change against that: for
    /// an operation that a smoothing alone might make unnecessary ([`tiny`]).
    pub(crate) fn smooth_first(&mut self, mesh: &mut Mesh, ctx: &Ctx, seeds: &[NodeId]) {
        let nodes = self.nodes_to_smooth(mesh, seeds);
        smooth_nodes(mesh, &nodes, ctx.opts.local_smoothing);
        self.before = Some(region_score(mesh, &self.region));
    }

    /// Local smoothing around `seeds` ([`Txn::nodes_to_smooth`]), then whether the change is
    /// acceptable (see [`Txn::finish`]). The node moves are logged, so a refusal can be rolled
    /// back.
    ///
    /// A quad is judged once it is final: once the last of its corners that the smoothing
    /// moves has made its last move (the smoothing's min–max pass visits each node once, in
    /// order; see [`smooth_nodes_until`]), or at once if none of them moves. What the final
    /// quads count only adds invalid quads and raises the worst corner, so the smoothing stops
    /// as soon as that refuses the change, which is rolled back anyway: a refusal costs only
    /// the smoothing up to the quad that decides it. A change that is kept has been judged
    /// on every quad, where the smoothing left them.
    pub(crate) fn smooth_and_judge(
        &mut self,
        mesh: &mut Mesh,
        ctx: &mut Ctx,
        seeds: &[NodeId],
    ) -> bool {
        let before = self.score_before(mesh);
        let nodes = self.nodes_to_smooth(mesh, seeds);
        let allowed = if self.no_worse {
            before.worst
        } else {
            before.worst.max(badness_of_qeas(ctx.opts.max_qeas))
        };
        let mut quads = region_quads(mesh, ctx, seeds);
        for &q in &self.region {
            if mesh.quad_alive(q) && ctx.quad_marks.insert(q.idx()) {
                quads.push(q);
            }
        }
        let made: Vec<QuadId> = self
            .log
            .iter()
            .filter_map(|e| match *e {
                Edit::Added(q) | Edit::Replaced(q, _) if mesh.quad_alive(q) => Some(q),
                _ => None,
            })
            .collect();
        // When each judged or made quad is final: 0 from the start, i + 1 after the last
        // visit of `nodes[i]`, the last of its corners in `nodes`. The quads of `nodes` are
        // all judged (they are within one edge of the seeds).
        let when = &mut ctx.quad_when;
        if when.len() < mesh.quad_slots() {
            when.resize(mesh.quad_slots(), 0);
        }
        for &q in quads.iter().chain(&made) {
            when[q.idx()] = 0;
        }
        for (&n, i) in nodes.iter().zip(1..) {
            for &q in mesh.quads_of(n) {
                when[q.idx()] = i;
            }
        }
        let mut verdict = Verdict {
            before,
            allowed,
            after: RegionScore::EMPTY,
            made_valid: true,
        };
        for &q in &quads {
            if when[q.idx()] == 0 {
                verdict.add(mesh, q, false);
            }
        }
        for &q in &made {
            if when[q.idx()] == 0 {
                verdict.add(mesh, q, true);
            }
        }
        if verdict.refused() {
            return false;
        }
        let when = &ctx.quad_when;
        smooth_nodes_until(mesh, &nodes, ctx.opts.local_smoothing, &mut |mesh, i| {
            for &q in mesh.quads_of(nodes[i]) {
                if when[q.idx()] == i as u32 + 1 {
                    verdict.add(mesh, q, false);
                    if made.contains(&q) {
                        verdict.add(mesh, q, true);
                    }
                }
            }
            !verdict.refused()
        });
        !verdict.refused()
    }

    pub(crate) fn commit(self, mesh: &mut Mesh, ctx: &mut Ctx) {
        ctx.clock += 1;
        let mut touched: Vec<NodeId> = Vec::new();
        let mut touch = |n: NodeId| {
            if ctx.changed_at.len() <= n.idx() {
                ctx.changed_at.resize(n.idx() + 1, 0);
            }
            ctx.changed_at[n.idx()] = ctx.clock;
            touched.push(n);
        };
        for e in &self.log {
            match *e {
                Edit::Added(q) | Edit::Replaced(q, _) if mesh.quad_alive(q) => {
                    mesh.quad(q).into_iter().for_each(&mut touch)
                }
                Edit::Removed(_, nodes) | Edit::Replaced(_, nodes) => {
                    nodes.into_iter().for_each(&mut touch)
                }
                _ => {}
            }
        }
        for e in &self.log {
            match *e {
                Edit::Doomed(n) if mesh.node_alive(n) && mesh.quads_of(n).is_empty() => {
                    mesh.remove_node(n)
                }
                Edit::Moved(n, _) => touched.push(n),
                _ => {}
            }
        }
        ctx.mark_near(mesh, &touched);
    }

    /// Undo the edits after `mark`, newest first. Removed quads come back under their ids;
    /// after a full rollback the slots of undone additions are dropped, so the many searches
    /// of a clean-up do not grow the mesh.
    pub(crate) fn rollback_to(&mut self, mesh: &mut Mesh, mark: usize) {
        while self.log.len() > mark {
            match self.log.pop().expect("log is longer than mark") {
                Edit::Added(q) => mesh.remove_quad(q),
                Edit::Removed(q, nodes) => mesh.restore_quad(q, nodes),
                Edit::Replaced(q, old) => mesh.replace_quad(q, old),
                Edit::NewNode(n) => mesh.remove_node(n),
                Edit::Moved(n, p) => mesh.set_pos(n, p),
                Edit::Doomed(_) => {}
            }
        }
        // Only once nothing is left to undo: older edits of the log may still name the slots.
        if mark == 0 {
            mesh.trim_dead_tail();
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::mesh::check_mesh;

    /// A mesh from explicit points: `boundary` is the outer loop (counter-clockwise), then
    /// the `interior` points; quads index boundary points first, then interior ones.
    pub fn build(
        boundary: &[(f64, f64)],
        interior: &[(f64, f64)],
        quads: &[[usize; 4]],
    ) -> (Mesh, Domain) {
        let pts = boundary.iter().map(|&(x, y)| Point::new(x, y)).collect();
        let domain = Domain::from_loops("test", vec![pts]);
        let mut mesh = Mesh::from_domain(&domain);
        for &(x, y) in interior {
            mesh.add_node(Point::new(x, y));
        }
        for q in quads {
            mesh.add_quad(q.map(|i| NodeId(i as u32)));
        }
        (mesh, domain)
    }

    /// The paver's mesh of shared domain `name`, before clean-up.
    pub fn paved(name: &str) -> Mesh {
        crate::pave::pave(
            &crate::testing::shared_domain(name),
            &crate::MeshOptions::default(),
        )
        .unwrap()
    }

    pub fn assert_valid(mesh: &Mesh, domain: &Domain) {
        let qm = mesh.compact();
        if let Err(e) = check_mesh(&qm.points, &qm.quads, Some(domain)) {
            panic!("invalid mesh: {e}");
        }
    }

    #[test]
    fn a_later_run_lists_every_candidate_that_must_be_tried() {
        // The clean-up passes of a paved domain with many operations, and before each later
        // run of the swap and the split, their lists: every candidate left out (any live quad
        // for the swap, any node of five or more quads for the split) must be one that
        // `must_try` refuses (tried before, nothing changed near it since), or the shorter
        // lists would change the meshes.
        let mut mesh = paved("transition");
        let mut ctx = Ctx::new(&mesh, &CleanupOptions::default());
        crate::smooth::untangle(&mut mesh);
        let swap_wanted = |m: &Mesh, q: u32| m.quad_alive(QuadId(q));
        let split_wanted = |m: &Mesh, n: u32| {
            let n = NodeId(n);
            m.node_alive(n) && !m.is_fixed(n) && m.quads_of(n).len() >= 5
        };
        let (mut listed, mut left_out) = ([0usize; 2], [0usize; 2]);
        for pass in 0..4 {
            if pass > 0 {
                let swaps = ctx.work(&mesh, Op::Swap, true, swap_wanted);
                let splits = ctx.work(&mesh, Op::Split, false, split_wanted);
                assert!(swaps.is_sorted() && splits.is_sorted());
                for q in (0..mesh.quad_slots() as u32).filter(|&q| swap_wanted(&mesh, q)) {
                    if swaps.binary_search(&q).is_err() {
                        left_out[0] += 1;
                        assert!(!ctx.changed_since_try(&mesh, Op::Swap, true, q), "quad {q}");
                    }
                }
                for n in (0..mesh.node_slots() as u32).filter(|&n| split_wanted(&mesh, n)) {
                    if splits.binary_search(&n).is_err() {
                        left_out[1] += 1;
                        assert!(
                            !ctx.changed_since_try(&mesh, Op::Split, false, n),
                            "node {n}"
                        );
                    }
                }
                listed[0] += swaps.len();
                listed[1] += splits.len();
                // Rewound, so that the operations' own runs get the same lists.
                ctx.lists[Op::Swap as usize].consumed = 0;
                ctx.lists[Op::Split as usize].consumed = 0;
            }
            doublet::run(&mut mesh, &mut ctx);
            collapse::run(&mut mesh, &mut ctx);
            split::run(&mut mesh, &mut ctx);
            swap::run(&mut mesh, &mut ctx);
            moves::run(&mut mesh, &mut ctx);
        }
        // Both lists saw changes and left out candidates that could not gain.
        assert!(ctx.stats.operations() > 20, "{:?}", ctx.stats);
        assert!(listed.iter().all(|&l| l > 0), "{listed:?}");
        assert!(left_out.iter().all(|&l| l > 0), "{listed:?} {left_out:?}");
    }

    #[test]
    fn an_operation_leaving_a_flat_boundary_corner_is_refused() {
        // 4×3 grid with the bottom node x = (2, 0) nudged below the line (boundary 176.6°
        // there) and the interior node (1, 1) pushed past (2, 1), folding its quads: the
        // operation's local smoothing unfolds them, and fewer invalid quads alone would let
        // it through. The operation re-splits the two quads at x along (1,0)-(3,1), which
        // leaves x in one quad with its 176.6° corner.
        let boundary = [
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, -0.03),
            (3.0, 0.0),
            (4.0, 0.0),
            (4.0, 1.0),
            (4.0, 2.0),
            (4.0, 3.0),
            (3.0, 3.0),
            (2.0, 3.0),
            (1.0, 3.0),
            (0.0, 3.0),
            (0.0, 2.0),
            (0.0, 1.0),
        ];
        // Interior nodes 14.. : (1,1) (pushed to (2.3, 1)), (2,1), (3,1), (1,2), (2,2), (3,2).
        let interior = [
            (2.3, 1.0),
            (2.0, 1.0),
            (3.0, 1.0),
            (1.0, 2.0),
            (2.0, 2.0),
            (3.0, 2.0),
        ];
        let quads = [
            [0, 1, 14, 13],
            [1, 2, 15, 14],
            [2, 3, 16, 15],
            [3, 4, 5, 16],
            [13, 14, 17, 12],
            [14, 15, 18, 17],
            [15, 16, 19, 18],
            [16, 5, 6, 19],
            [12, 17, 10, 11],
            [17, 18, 9, 10],
            [18, 19, 8, 9],
            [19, 6, 7, 8],
        ];
        let (mut mesh, _) = build(&boundary, &interior, &quads);
        let n = |i: u32| NodeId(i);
        let x = n(2);
        let mut ctx = Ctx::new(&mesh, &CleanupOptions::default());
        let seeds = [x, n(15), n(1), n(3), n(14), n(16)];
        let mut txn = Txn::begin(&mesh, &mut ctx, &seeds);
        assert!(region_score(&mesh, &txn.region).invalid > 0);
        for q in mesh.edge_quads(x, n(15)).collect::<Vec<_>>() {
            txn.remove_quad(&mut mesh, q);
        }
        let flat = txn.add_quad(&mut mesh, [n(1), x, n(3), n(16)]);
        txn.add_quad(&mut mesh, [n(16), n(15), n(14), n(1)]);
        assert!(flat_boundary_corner(&mesh, flat));
        assert!(!txn.finish(&mut mesh, &mut ctx, &seeds));
        assert_eq!(mesh.quads_of(x).len(), 2);
    }

    /// The judge as it was before it stopped early: the whole local smoothing, then every quad.
    fn judged_in_full(txn: &mut Txn, mesh: &mut Mesh, ctx: &mut Ctx, seeds: &[NodeId]) -> bool {
        let before = txn.score_before(mesh);
        let nodes = txn.nodes_to_smooth(mesh, seeds);
        smooth_nodes(mesh, &nodes, ctx.opts.local_smoothing);
        let mut quads = region_quads(mesh, ctx, seeds);
        quads.extend(txn.region.iter().copied().filter(|&q| mesh.quad_alive(q)));
        quads.sort_unstable();
        quads.dedup();
        let after = region_score(mesh, &quads);
        let made_valid = txn.log.iter().all(|e| match *e {
            Edit::Added(q) | Edit::Replaced(q, _) => {
                !mesh.quad_alive(q)
                    || (quad_is_valid(mesh.quad_points(q)) && !flat_boundary_corner(mesh, q))
            }
            _ => true,
        });
        let allowed = if txn.no_worse {
            before.worst
        } else {
            before.worst.max(badness_of_qeas(ctx.opts.max_qeas))
        };
        made_valid
            && (after.invalid < before.invalid
                || (after.invalid == before.invalid && after.worst <= allowed))
    }

    #[test]
    fn the_judge_stops_early_only_where_it_refuses_anyway() {
        // A paved mesh, shaken so that many collapses are refused (and some kept). Each is
        // judged against the region as it was (Txn::score_before, taken at the judgement).
        let mut mesh = paved("pit");
        let mut rng = crate::testing::Rng::new(11);
        for n in mesh.live_nodes().collect::<Vec<_>>() {
            if !mesh.is_fixed(n) && rng.below(2) == 0 {
                let h = mesh.pos(mesh.neighbors(n)[0]).dist(mesh.pos(n));
                let p = mesh.pos(n);
                mesh.set_pos(
                    n,
                    Point::new(
                        p.x + rng.range(-0.3, 0.3) * h,
                        p.y + rng.range(-0.3, 0.3) * h,
                    ),
                );
            }
        }
        let opts = CleanupOptions::default();
        let (mut kept, mut refused, mut early) = (0, 0, 0);
        for q in mesh.live_quads().step_by(5).collect::<Vec<_>>() {
            for (k, strict) in [(0, false), (1, true)] {
                // The same collapse judged both ways; the positions the smoothing leaves.
                let judge = |in_full: bool| {
                    let mut m = mesh.clone();
                    let mut ctx = Ctx::new(&m, &opts);
                    let mut txn = Txn::begin(&m, &mut ctx, &m.quad(q));
                    if strict {
                        txn = txn.no_worse();
                    }
                    let before = region_score(&m, &txn.region);
                    let seeds = collapse::apply(&mut m, &mut txn, q, k)?;
                    // Taken after the change, from what the log keeps.
                    assert_eq!(txn.score_before(&m), before);
                    let verdict = if in_full {
                        judged_in_full(&mut txn, &mut m, &mut ctx, &seeds)
                    } else {
                        txn.smooth_and_judge(&mut m, &mut ctx, &seeds)
                    };
                    Some((verdict, m.compact().points))
                };
                let (Some((verdict, left)), Some((want, full))) = (judge(false), judge(true))
                else {
                    continue;
                };
                assert_eq!(verdict, want, "quad {q:?}, diagonal {k}");
                if verdict {
                    kept += 1;
                    assert_eq!(left, full, "a kept change is smoothed in full");
                } else {
                    refused += 1;
                    early += usize::from(left != full);
                }
            }
        }
        // Most refusals are known before the smoothing ends (73 of 74 here).
        assert!(
            kept > 0 && 2 * early > refused,
            "{kept} kept, {refused} refused, {early} early"
        );
    }

    /// Interior valences (quad counts), sorted.
    pub fn interior_valences(mesh: &Mesh) -> Vec<usize> {
        let mut v: Vec<usize> = mesh
            .live_nodes()
            .filter(|&n| !mesh.is_fixed(n) && !mesh.quads_of(n).is_empty())
            .map(|n| mesh.quads_of(n).len())
            .collect();
        v.sort_unstable();
        v
    }

    #[test]
    fn fan_orders_quads_counter_clockwise() {
        let (mesh, _, id) = crate::smooth::test_meshes::grid(2, 2);
        let f = fan(&mesh, id[1][1]).unwrap();
        assert_eq!(f.len(), 4);
        for w in 0..4 {
            assert_eq!(f[w].1[2], f[(w + 1) % 4].1[0]);
        }
        assert!(
            fan(&mesh, id[0][1]).is_none(),
            "boundary node has an open fan"
        );
    }

    /// Found by the random domains: a move whose first step added a quad and removed it
    /// again, then tried and undid a deeper step, had that quad's slot dropped while the log
    /// still named it (index out of bounds when judging).
    #[test]
    fn txn_partial_and_full_rollbacks_restore_the_mesh() {
        let (mut mesh, domain, id) = crate::smooth::test_meshes::grid(3, 3);
        let original = mesh.compact();
        let slots = mesh.quad_slots();
        let mut ctx = Ctx::new(&mesh, &CleanupOptions::default());
        let mut txn = Txn::begin(&mesh, &mut ctx, &[id[1][1], id[2][2]]);
        let q = mesh.quads_of(id[1][1])[0];
        let nodes = mesh.quad(q);
        txn.remove_quad(&mut mesh, q);
        let added = txn.add_quad(&mut mesh, nodes);
        txn.replace_quad(&mut mesh, added, [nodes[1], nodes[2], nodes[3], nodes[0]]);
        txn.remove_quad(&mut mesh, added);
        let mark = txn.mark();
        txn.add_quad(&mut mesh, nodes);
        txn.add_node(&mut mesh, Point::new(0.5, 0.5));
        txn.rollback_to(&mut mesh, mark);
        assert!(!mesh.quad_alive(q) && !mesh.quad_alive(added));
        // The log still names `added`: judging must not trip over it.
        let _ = txn.smooth_and_judge(&mut mesh, &mut ctx, &[id[1][1]]);
        txn.rollback_to(&mut mesh, 0);
        assert_eq!(mesh.compact(), original);
        assert_eq!(mesh.quad_slots(), slots);
        assert_valid(&mesh, &domain);
    }

    /// Ctx::corners' losses are the deviation changes Ctx::dev_change gives, at interior
    /// and boundary corners of every ideal count: on a paved domain and on an L of three
    /// squares (its re-entrant corner wants three quads).
    /// An L of three unit squares, counter-clockwise from the origin; (1, 1) is re-entrant.
    const L_SHAPE: [(f64, f64); 8] = [
        (0., 0.),
        (1., 0.),
        (2., 0.),
        (2., 1.),
        (1., 1.),
        (1., 2.),
        (0., 2.),
        (0., 1.),
    ];

    #[test]
    fn corner_losses_and_gains_are_the_deviation_changes_on_losing_and_gaining_a_quad() {
        let paved = paved("pit");
        let (l_mesh, _) = build(&L_SHAPE, &[], &[[0, 1, 4, 7], [1, 2, 3, 4], [7, 4, 5, 6]]);
        let mut ideals = [false; 5];
        for mesh in [paved, l_mesh] {
            let ctx = Ctx::new(&mesh, &CleanupOptions::default());
            for q in mesh.live_quads() {
                let c = ctx.corners(&mesh, q);
                for k in 0..4 {
                    let n = c.nodes[k];
                    assert_eq!(c.lose[k], ctx.dev_change(&mesh, n, -1), "{q:?} {k}");
                    assert_eq!(c.gain[k], ctx.dev_change(&mesh, n, 1), "{q:?} {k}");
                    ideals[if c.fixed[k] {
                        ctx.ideal[n.idx()] as usize
                    } else {
                        0
                    }] = true;
                }
            }
        }
        assert_eq!(ideals, [true, true, true, true, false]);
    }

    #[test]
    fn boundary_ideal_counts_follow_the_angles() {
        // The re-entrant corner wants 3 quads, convex corners 1, sides 2.
        let (mesh, _) = build(&L_SHAPE, &[], &[]);
        let ctx = Ctx::new(&mesh, &CleanupOptions::default());
        assert_eq!(ctx.ideal, vec![1, 2, 1, 1, 3, 1, 1, 2]);
    }

    /// The triangle-split mesh: a structured triangulation of a square with every triangle cut
    /// into three quads (valences 3 and 6 everywhere) — a worst case for clean-up.
    pub fn tri_split_mesh(n: usize) -> (Mesh, Domain) {
        use std::collections::HashMap;
        let h = 1.0 / n as f64;
        // Vertices of the triangulation and their edge midpoints, triangles alternate
        // diagonals.
        let mut tris = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let v = |a: usize, b: usize| (a, b);
                if (i + j) % 2 == 0 {
                    tris.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                    tris.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
                } else {
                    tris.push([v(i, j), v(i + 1, j), v(i, j + 1)]);
                    tris.push([v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)]);
                }
            }
        }
        // Points in doubled integer coordinates so that midpoints are exact keys;
        // centroids in sextupled coordinates get their own keys.
        let mut boundary = Vec::new();
        for i in 0..2 * n {
            boundary.push((i, 0));
        }
        for j in 0..2 * n {
            boundary.push((2 * n, j));
        }
        for i in (1..=2 * n).rev() {
            boundary.push((i, 2 * n));
        }
        for j in (1..=2 * n).rev() {
            boundary.push((0, j));
        }
        let mut ids: HashMap<(usize, usize, bool), usize> = HashMap::new();
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for &(i, j) in &boundary {
            ids.insert((3 * i, 3 * j, false), pts.len());
            pts.push((i as f64 * h / 2.0, j as f64 * h / 2.0));
        }
        let nb = pts.len();
        let mut get =
            |key: (usize, usize, bool), p: (f64, f64), pts: &mut Vec<(f64, f64)>| -> usize {
                *ids.entry(key).or_insert_with(|| {
                    pts.push(p);
                    pts.len() - 1
                })
            };
        let mut quads = Vec::new();
        for t in &tris {
            let c6 = (
                2 * (t[0].0 + t[1].0 + t[2].0),
                2 * (t[0].1 + t[1].1 + t[2].1),
            );
            let cp = (c6.0 as f64 * h / 6.0, c6.1 as f64 * h / 6.0);
            let c = get((c6.0, c6.1, true), cp, &mut pts);
            let vid: Vec<usize> = t
                .iter()
                .map(|&(a, b)| {
                    get(
                        (6 * a, 6 * b, false),
                        (a as f64 * h, b as f64 * h),
                        &mut pts,
                    )
                })
                .collect();
            let mid: Vec<usize> = (0..3)
                .map(|k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    let key = (3 * (a.0 + b.0), 3 * (a.1 + b.1), false);
                    let p = ((a.0 + b.0) as f64 * h / 2.0, (a.1 + b.1) as f64 * h / 2.0);
                    get(key, p, &mut pts)
                })
                .collect();
            for k in 0..3 {
                quads.push([vid[k], mid[k], c, mid[(k + 2) % 3]]);
            }
        }
        build(&pts[..nb], &pts[nb..], &quads)
    }

    #[test]
    fn cleanup_of_the_triangle_split_mesh_reduces_irregularity_and_stays_valid() {
        let (mut mesh, domain) = tri_split_mesh(6);
        assert_valid(&mesh, &domain);
        let before = crate::smooth::test_meshes::report(&mesh);
        let stats = cleanup(&mut mesh);
        assert_valid(&mesh, &domain);
        let after = crate::smooth::test_meshes::report(&mesh);
        eprintln!(
            "{stats:?}\nbefore: {}\nafter:  {}",
            before.summary(),
            after.summary()
        );
        assert!(stats.deviation_after < stats.deviation_before, "{stats:?}");
        assert!(
            after.irregular_interior_nodes < before.irregular_interior_nodes,
            "{stats:?}\n{before}\n{after}"
        );
        // Idempotent: a second run finds nothing to do.
        let again = cleanup(&mut mesh);
        assert_eq!(again.operations(), 0, "{again:?}");
        assert_valid(&mesh, &domain);
    }
}

/// Table 1 of the paper on its four domains, with and without clean-up and smoothing:
/// `cargo test -p quadpave --release paper_domains -- --ignored --nocapture`.
#[cfg(test)]
mod paper_domains {
    use crate::quality::report;
    use crate::MeshOptions;

    use crate::testing::shared_domain as domain;

    /// Prints one line per domain and variant; fails if clean-up + smoothing breaks a
    /// domain that smoothing alone meshes, or is worse than it on the worst element.
    #[test]
    #[ignore = "meshes the four paper domains; run in release with --nocapture"]
    fn paper_domains() {
        for name in ["pit", "transition", "three_circles", "complex"] {
            let d = domain(name);
            let mut worst = Vec::new();
            for (cleanup, smooth) in [(false, false), (false, true), (true, true)] {
                let o = MeshOptions {
                    cleanup,
                    smooth,
                    ..MeshOptions::default()
                };
                let t = std::time::Instant::now();
                match crate::mesh_with_stats(&d, &o) {
                    Ok((m, st)) => {
                        let r = report(&m.points, &m.quads);
                        let bins: Vec<String> = r
                            .qeas_histogram
                            .iter()
                            .map(|b| format!("{:.1}", b.percent))
                            .collect();
                        println!(
                            "{name:14} cleanup={cleanup:5} smooth={smooth:5} {:5} quads  bins% [{}]  max {:.3}  \
                             irregular {:.2}% ({})  cleanup {:?} smooth {:?} total {:?}",
                            r.elements,
                            bins.join(" "),
                            r.max_qeas,
                            r.irregular_percent,
                            r.irregular_interior_nodes,
                            st.cleanup,
                            st.smooth,
                            t.elapsed()
                        );
                        assert_eq!(r.invalid_elements, 0);
                        worst.push(Some(r.max_qeas));
                    }
                    Err(e) => {
                        println!("{name:14} cleanup={cleanup} smooth={smooth}: {e}");
                        worst.push(None);
                    }
                }
            }
            if let Some(alone) = worst[1] {
                let both = worst[2].unwrap_or_else(|| {
                    panic!("{name}: clean-up broke a mesh that smoothing alone makes")
                });
                assert!(
                    both <= alone + 0.05,
                    "{name}: clean-up made the worst quad worse ({alone} -> {both})"
                );
            }
        }
    }
}
