//! The paving driver: steps 2–6 of the improved paving method.
//!
//! Front edges wait in a priority queue ordered by row (so rows are completed before the
//! next one starts, and stay parallel to the boundary), then by edge state (1-1 closes a
//! corner first, then 1-0/0-1 continue a row, then 0-0 start one), most recent first (so a
//! row runs on from the element just made). Each popped edge gets the best valid element
//! ([`generate`]); the edges around it are re-classified and re-queued, small angles seamed
//! ([`seam`]), loops of 2/4/6 edges closed ([`closure`]). A loop whose size exceeds the
//! opposing loop's by more than 1.5× waits while the other advances (§3.1.2). Loops that
//! cannot advance any more are split by chords until they close: the number of steps is
//! bounded, and a bound that is ever hit is reported, never looped on.

use std::time::Instant;

use crate::classify::EdgeState;
use crate::closure::{self, CloseMode};
use crate::front::{EntryId, Front, LoopId};
use crate::generate::{self, GenParams};
use crate::geom::Point;
use crate::intersect::entries_near;
use crate::mesh::Mesh;
use crate::seam;
use crate::size::{SizeField, RATIO_LIMIT};
use crate::trace::Trace;
use crate::transition;

/// How the driver paces the fronts. The paving of a domain is a long chain of local
/// decisions, so a different pacing gives a different, independent attempt: the pipeline
/// tries the next strategy when one fails (deterministically, in this order).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// An edge waits up to 8 times for a finer front, also one across its own loop.
    Patient,
    /// An edge waits up to 3 times, and only for the fronts of other loops (the paper's
    /// rule as written).
    Brisk,
}

impl Strategy {
    /// Every strategy, in the order the pipeline tries them.
    pub const ALL: [Strategy; 2] = [Strategy::Patient, Strategy::Brisk];

    /// Times one edge may wait for a finer front (§3.1.2) before it advances anyway.
    fn max_pauses(self) -> u8 {
        match self {
            Strategy::Patient => 8,
            Strategy::Brisk => 3,
        }
    }

    /// Whether another strategy follows this one when it fails.
    fn has_next(self) -> bool {
        Strategy::ALL.last() != Some(&self)
    }
}

/// An element whose shortest edge is under this fraction of the size field at its centre is
/// far finer than anything the boundary asks for there ...
const RUNAWAY_FRACTION: f64 = 0.005;
/// ... and this many of them mean the size control ran away (a ring or seam in a sliver
/// left edges a thousand times too short, and paving copied them along the front). The
/// finished meshes of 1000 random domains have at most 8 such elements; a run-away attempt
/// gives up so that the next strategy gets its turn, instead of splitting a loop of
/// hundreds of tiny edges for seconds.
const RUNAWAY_ELEMENTS: u32 = 64;
/// Regions a paving may take back around a stuck loop and pave again
/// ([`closure::reopen`]) before a closure is left tangled.
const MAX_REOPENS: u32 = 8;
/// Rows a stuck loop may be given by [`closure::ring`] before the lenient last resort.
const MAX_RINGS: u8 = 4;
/// Times one edge may wait because the size field ahead of it is finer (the fine front
/// needs a few rows and transitions to get there).
const FIELD_PAUSES: u8 = 32;
/// A transplit seam's split edges must stay at least the size field long (0.6 of it ran
/// `scale_1e6`'s paving into minutes of ever finer splits).
const SPLIT_FLOOR: f64 = 1.0;
use crate::{Domain, Error, MeshOptions, Result};

/// Priority queue of front edges with lazy invalidation by entry stamps: lowest level
/// (row plus delay) first, then lowest edge-state rank, then the most recently pushed. The
/// levels in use are few and small (rows plus short delays), so each level has a stack of
/// its edges per rank, indexed directly: a push or pop touches the end of one stack (a
/// binary heap of all queued edges spent a fifth of `scale_1e6`'s paving in cache misses,
/// and an ordered map of the stacks 5 % of three_circles' paving in its searches).
#[derive(Default)]
struct Queue {
    /// `levels[l][rank]`: the edges queued at level `l` with that edge-state rank.
    levels: Vec<[Vec<(EntryId, u32)>; 3]>,
    /// Every stack below this level is empty.
    lowest: usize,
    /// The stacks of levels left behind, kept for their capacity.
    spare: Vec<Vec<(EntryId, u32)>>,
}

impl Queue {
    fn push(&mut self, front: &Front, mesh: &Mesh, e: EntryId, delay: u32) {
        if !front.alive(e) {
            return;
        }
        let level = (front.row(e).max(front.row(front.next(e))) + delay) as usize;
        let rank = EdgeState::of(front, mesh, e).rank();
        if self.levels.len() <= level {
            self.levels.resize_with(level + 1, Default::default);
        }
        let stack = &mut self.levels[level][rank as usize];
        if stack.capacity() == 0 {
            *stack = self.spare.pop().unwrap_or_default();
        }
        stack.push((e, front.stamp(e)));
        self.lowest = self.lowest.min(level);
    }

    fn pop(&mut self, front: &Front) -> Option<EntryId> {
        while let Some(stacks) = self.levels.get_mut(self.lowest) {
            for stack in stacks.iter_mut() {
                while let Some((e, stamp)) = stack.pop() {
                    if front.alive(e) && front.stamp(e) == stamp {
                        return Some(e);
                    }
                }
            }
            for stack in stacks.iter_mut() {
                if stack.capacity() > 0 {
                    self.spare.push(std::mem::take(stack));
                }
            }
            self.lowest += 1;
        }
        None
    }
}

/// Requeue the edges at the given entries (both edges at each).
fn requeue(front: &mut Front, mesh: &Mesh, q: &mut Queue, entries: &[EntryId]) {
    for &x in entries {
        if !front.alive(x) {
            continue;
        }
        let p = front.prev(x);
        front.touch(x);
        front.touch(p);
    }
    for &x in entries {
        if !front.alive(x) {
            continue;
        }
        let p = front.prev(x);
        q.push(front, mesh, x, 0);
        q.push(front, mesh, p, 0);
    }
}

/// Requeue every edge of every live loop (after a closure round).
fn requeue_all(front: &mut Front, mesh: &Mesh, q: &mut Queue) {
    let all: Vec<EntryId> = front
        .loop_ids()
        .flat_map(|l| front.loop_entries(l))
        .collect();
    requeue(front, mesh, q, &all);
}

/// What the pause test of an edge compares: its loop, that loop's average element size, the
/// edge's length and its middle.
struct Pause {
    lp: LoopId,
    mine: f64,
    len: f64,
    mid: Point,
}

impl Pause {
    fn of(front: &Front, mesh: &Mesh, e: EntryId) -> Self {
        let lp = front.loop_of(e);
        Pause {
            lp,
            mine: front.loop_info(lp).avg_size(),
            len: front.edge_len(mesh, e),
            mid: front.edge_mid(mesh, e),
        }
    }
}

/// §3.1.2: whether edge `e` makes elements over 1.5× larger than a nearby front, so it
/// should wait while that front advances. Another loop is compared by its average element
/// size (the paper's rule); a far part of the same loop (one boundary of very different
/// spacing meeting itself across the domain) by its edge lengths.
fn paused(
    front: &mut Front,
    mesh: &Mesh,
    e: EntryId,
    same_loop: bool,
    near: &mut Vec<EntryId>,
) -> bool {
    let p = Pause::of(front, mesh, e);
    // The query is left out when no loop can be 1.5× finer (another loop by its average,
    // this one by its shortest edge), or none that can reaches that near: most steps, as
    // most loops are as fine as any or far from the finer ones (each loop's extent and
    // shortest edge bound its own).
    let finer = |l: LoopId| {
        let info = front.loop_info(l);
        if l != p.lp {
            RATIO_LIMIT * info.avg_size() < p.mine
        } else {
            same_loop && RATIO_LIMIT * info.shortest_edge_bound() < p.len
        }
    };
    if !front.live_loops().any(finer) {
        return false;
    }
    let cells = front.cells_near(p.mid, 3.0 * p.len);
    if !front
        .live_loops()
        .any(|l| finer(l) && front.loop_info(l).may_reach(&cells))
    {
        return false;
    }
    waits_for_near(front, mesh, e, &p, same_loop, near)
}

/// [`paused`] by looking at every entry near edge `e`, without its shortcuts.
fn waits_for_near(
    front: &mut Front,
    mesh: &Mesh,
    e: EntryId,
    &Pause { lp, mine, len, mid }: &Pause,
    same_loop: bool,
    near: &mut Vec<EntryId>,
) -> bool {
    entries_near(front, mesh, mid, 3.0 * len, near);
    // Built only when a finer edge of the same loop is near (this runs at every step).
    let mut near_along: Option<Vec<EntryId>> = None;
    near.iter().any(|&x| {
        let other = front.loop_of(x);
        if other != lp {
            RATIO_LIMIT * front.loop_info(other).avg_size() < mine
        } else {
            same_loop
                && RATIO_LIMIT * front.edge_len(mesh, x) < len
                && !near_along
                    .get_or_insert_with(|| neighbourhood(front, e, NEAR_ALONG))
                    .contains(&x)
        }
    })
}

/// The middle of an edge, its unit normal into the region and its length: what the points
/// ahead of it are measured from (worked out once per step, for up to three of them).
struct Ahead {
    mid: Point,
    normal: Point,
    len: f64,
}

impl Ahead {
    fn of(front: &Front, mesh: &Mesh, e: EntryId) -> Self {
        let (a, b) = (mesh.pos(front.node(e)), mesh.pos(front.node(front.next(e))));
        let len = a.dist(b);
        // The region lies to the left of every front edge.
        let normal = (b - a).perp() * (1.0 / len.max(f64::MIN_POSITIVE));
        Ahead {
            mid: a.lerp(b, 0.5),
            normal,
            len,
        }
    }

    /// The point `reach` edge lengths into the region from the edge's middle.
    fn at(&self, reach: f64) -> Point {
        self.mid + self.normal * (reach * self.len)
    }
}

/// Entries within this many steps along the loop are neighbours, not an opposing front.
const NEAR_ALONG: usize = 6;

/// The entries up to `k` steps before and after `e` on its loop.
fn neighbourhood(front: &Front, e: EntryId, k: usize) -> Vec<EntryId> {
    let mut out = vec![e];
    let (mut a, mut b) = (e, e);
    for _ in 0..k {
        a = front.prev(a);
        b = front.next(b);
        out.push(a);
        out.push(b);
    }
    out
}

/// With `check_front` in debug builds: the front's invariants, and every element strictly
/// convex but those of the lenient closures (the last resort) that could not be untangled
/// where they are, because nodes on other loops or the boundary are in the way; they are
/// given as quad-slot ranges `lenient`, the smoother untangles them and the pipeline's final
/// check covers them.
fn check_front(
    opts: &MeshOptions,
    front: &mut Front,
    mesh: &Mesh,
    lenient: &[(u32, u32)],
    when: impl Fn() -> String,
) -> Result<()> {
    if cfg!(debug_assertions) && opts.check_front {
        front
            .sanity_check(mesh)
            .map_err(|m| Error::Invariant(format!("after {}: front: {m}", when())))?;
        // No element so far may be inverted or non-convex (O(n) per step: debug only).
        for q in (0..mesh.quad_slots() as u32).map(crate::mesh::QuadId) {
            if mesh.quad_alive(q)
                && !lenient.iter().any(|&(a, b)| (a..b).contains(&q.0))
                && !crate::geom::is_strictly_convex(&mesh.quad(q).map(|n| mesh.pos(n)))
            {
                return Err(Error::Invariant(format!(
                    "after {}: element {} {:?} is not strictly convex",
                    when(),
                    q.0,
                    mesh.quad(q)
                )));
            }
        }
    }
    Ok(())
}

/// [`closure::close_small`] of loop `lp` in strict mode, which fails without changing
/// anything and reads only the front: with the front as it was when it last failed on `lp`
/// (`failed[lp]` holds [`Front::edits`] + 1 then), it fails again and is not tried. (A
/// small loop's edges are popped again and again while it waits.)
fn close_strict(front: &mut Front, mesh: &mut Mesh, lp: LoopId, failed: &mut Vec<u64>) -> bool {
    let now = front.edits() + 1;
    if failed.get(lp.idx()) == Some(&now) {
        debug_assert!(
            !closure::close_small(front, mesh, lp, CloseMode::Strict),
            "loop {} closed on an unchanged front",
            lp.0
        );
        return false;
    }
    if closure::close_small(front, mesh, lp, CloseMode::Strict) {
        return true;
    }
    if failed.len() <= lp.idx() {
        failed.resize(lp.idx() + 1, 0);
    }
    failed[lp.idx()] = now;
    false
}

/// What a closure round did to a loop that paving could not advance.
#[derive(Copy, Clone, Debug)]
enum Unstuck {
    /// Closed by a template with valid elements.
    Closed,
    /// Split by a chord into two even loops.
    Split,
    /// Given one row inside ([`closure::ring`]).
    Ring,
    /// Closed by elements that may need untangling (last resort; see [`closure::close_small`]).
    ClosedLeniently,
    /// Split by a chord that nearly grazes the front (last resort).
    SplitDesperately,
}

/// One step of the closure round on stuck loop `lp`, from the best remedy to the last
/// resort (a closure left `tangled`, if allowed); `None` when nothing applies.
fn unstick(
    front: &mut Front,
    mesh: &mut Mesh,
    lp: LoopId,
    minimal: bool,
    rings: &mut Vec<u8>,
    tangled: bool,
) -> Option<Unstuck> {
    let small = front.loop_len(lp) <= 6;
    if small && closure::close_small(front, mesh, lp, CloseMode::Valid) {
        return Some(Unstuck::Closed);
    }
    if !small && closure::split_by_chord(front, mesh, lp, minimal, false) {
        return Some(Unstuck::Split);
    }
    // Neither: pave one row inside (its nodes can move), a bounded number of times.
    if rings.len() <= lp.idx() {
        rings.resize(lp.idx() + 1, 0);
    }
    // A 4-loop still stuck after a ring is closed and untangled before a second ring: more
    // rings copy its bad shape inwards in ever thinner rows that the clean-up cannot mend
    // (a 3° corner in random gear 5208).
    if rings[lp.idx()] > 0
        && front.loop_len(lp) == 4
        && closure::close_small(front, mesh, lp, CloseMode::Untangled)
    {
        return Some(Unstuck::ClosedLeniently);
    }
    if rings[lp.idx()] < MAX_RINGS && closure::ring(front, mesh, lp) {
        rings[lp.idx()] += 1;
        return Some(Unstuck::Ring);
    }
    let mode = if tangled {
        CloseMode::Tangled
    } else {
        CloseMode::Untangled
    };
    if small && closure::close_small(front, mesh, lp, mode) {
        return Some(Unstuck::ClosedLeniently);
    }
    if !small && closure::split_by_chord(front, mesh, lp, minimal, true) {
        return Some(Unstuck::SplitDesperately);
    }
    None
}

/// Pave the domain with quads; the result is complete (every loop closed) or an error.
pub fn pave(domain: &Domain, opts: &MeshOptions) -> Result<Mesh> {
    pave_with(domain, opts, Strategy::Patient, Instant::now())
}

/// [`pave`] with the given strategy; `started` is when the time-out clock started.
pub fn pave_with(
    domain: &Domain,
    opts: &MeshOptions,
    strategy: Strategy,
    started: Instant,
) -> Result<Mesh> {
    let mut mesh = Mesh::from_domain(domain);
    let lens: Vec<usize> = domain.loops.iter().map(|l| l.len()).collect();
    let mut front = Front::from_boundary(&mesh, &lens);
    let mut trace = Trace::open(opts.trace.as_deref(), strategy != Strategy::ALL[0])?;
    trace.front(&format!("start ({strategy:?})"), &front, &mesh);
    let params = GenParams::default();
    let mut field = SizeField::from_loops(
        &domain
            .loops
            .iter()
            .map(|l| l.points.clone())
            .collect::<Vec<_>>(),
    );
    let mut q = Queue::default();
    let n0 = mesh.n_fixed();
    for i in 0..front.entry_slots() as u32 {
        q.push(&front, &mesh, EntryId(i), 0);
    }

    // Bound on the work: far above what any mesh of this boundary needs.
    let min_len = domain
        .loops
        .iter()
        .flat_map(|l| (0..l.len()).map(move |i| l.points[i].dist(l.points[(i + 1) % l.len()])))
        .fold(f64::INFINITY, f64::min);
    let domain_area = domain.area().abs();
    let est_quads = (domain_area / (min_len * min_len)).min(1e8) as u64;
    let max_steps = 40 * (n0 as u64 + est_quads) + 100_000;
    // More elements than twice a mesh at the finest boundary spacing everywhere means the
    // size control ran away (elements shrinking without end, seen in sharp tips): give up
    // early so the next strategy gets its turn.
    let max_quads = 2 * (n0 as u64 + est_quads) + 1000;

    let mut steps: u64 = 0;
    let mut unclosed: Vec<u64> = Vec::new();
    let mut near = Vec::new();
    // Buffers of each element's step: the entries it touched and their loops.
    let (mut touched, mut loops) = (Vec::new(), Vec::<LoopId>::new());
    let mut rounds = 0u32;
    let mut rings: Vec<u8> = Vec::new();
    let mut lenient: Vec<(u32, u32)> = Vec::new();
    let mut tiny = 0u32;
    let mut reopened = 0u32;
    loop {
        // Between two steps no edit holds a dead entry: their slots can be reused.
        while let Some(e) = {
            front.recycle();
            q.pop(&front)
        } {
            steps += 1;
            if steps > max_steps {
                return Err(Error::Internal(format!(
                    "paving of '{}' did not finish within {max_steps} steps",
                    domain.name
                )));
            }
            if steps % 4096 == 0 {
                opts.checkpoint(started)?;
                if mesh.quad_count() as u64 > max_quads {
                    return Err(Error::Internal(format!(
                        "paving of '{}' made over {max_quads} elements: the element size ran away",
                        domain.name
                    )));
                }
                if opts.progress.is_some() {
                    // The unmeshed area: every live loop's signed area (holes negative).
                    let left: f64 = front.loop_ids().map(|l| front.loop_area(&mesh, l)).sum();
                    let done = (1.0 - left / domain_area).clamp(0.0, 1.0);
                    opts.report(crate::Progress::Fraction(crate::Stage::Pave, done));
                }
            }
            let lp = front.loop_of(e);
            if front.loop_len(lp) <= 6 && close_strict(&mut front, &mut mesh, lp, &mut unclosed) {
                trace.event("close", serde_json::json!({"loop": lp.0}), &front, &mesh);
                continue;
            }
            let ahead = Ahead::of(&front, &mesh, e);
            let len = ahead.len;
            // The size field's pause (§3.1.2 with the boundary's sizes): an edge 1.5×
            // coarser than the field allows ahead of it waits for the finer front.
            if strategy == Strategy::Patient && front.pauses(e) < FIELD_PAUSES {
                let p = ahead.at(1.0);
                if len > RATIO_LIMIT * field.at(p) {
                    if front.pauses(e) == 0 {
                        field.mark_coarse(p, transition::NEAR_FACTOR * len);
                    }
                    // Each wait is one row longer: the finer front's rows are thinner.
                    front.add_pause(e);
                    q.push(&front, &mesh, e, u32::from(front.pauses(e)));
                    continue;
                }
            }
            if front.pauses(e) < strategy.max_pauses()
                && paused(
                    &mut front,
                    &mesh,
                    e,
                    strategy == Strategy::Patient,
                    &mut near,
                )
            {
                if front.pauses(e) == 0 {
                    field.mark_coarse(ahead.at(0.5), transition::NEAR_FACTOR * len);
                }
                front.add_pause(e);
                q.push(&front, &mesh, e, 1);
                continue;
            }
            // A fine front near a waiting coarse one, where the size field lets it grow
            // 2.5× coarser: the transition element ("only when absolutely necessary"), with
            // the edge as the middle, last or first of the template's three.
            let p = ahead.at(1.5);
            if field.coarse_near(p) && field.at(p) >= transition::SIZE_RATIO * len {
                let mids = [e, front.prev(e), front.next(e)];
                if let Some(touched) = mids
                    .into_iter()
                    .find_map(|m| transition::try_transition(&mut front, &mut mesh, m))
                {
                    trace.event(
                        "transition",
                        serde_json::json!({"edge": e.0}),
                        &front,
                        &mesh,
                    );
                    requeue(&mut front, &mesh, &mut q, &touched);
                    check_front(opts, &mut front, &mesh, &lenient, || {
                        format!("transition at step {steps} of '{}'", domain.name)
                    })?;
                    continue;
                }
            }
            // The size field caps a far corner's free reach (two fronts meeting at an acute
            // angle otherwise zip up with ever longer blades).
            let mid = front.edge_mid(&mesh, e);
            let Some(cand) = generate::best_candidate(&mut front, &mesh, e, &params, || {
                RATIO_LIMIT * field.at(mid)
            }) else {
                continue; // stuck for now: re-queued when its neighbourhood changes
            };
            generate::apply(&mut front, &mut mesh, &cand, &mut touched);
            if strategy.has_next() {
                let p = mesh.quad_points(crate::mesh::QuadId(mesh.quad_slots() as u32 - 1));
                let shortest = (0..4)
                    .map(|i| p[i].dist(p[(i + 1) % 4]))
                    .fold(f64::INFINITY, f64::min);
                if shortest < RUNAWAY_FRACTION * field.at((p[0] + p[1] + p[2] + p[3]) * 0.25) {
                    tiny += 1;
                    if tiny > RUNAWAY_ELEMENTS {
                        return Err(Error::Internal(format!(
                            "paving of '{}' made over {RUNAWAY_ELEMENTS} elements {}x finer than the size field: the element size ran away",
                            domain.name,
                            1.0 / RUNAWAY_FRACTION
                        )));
                    }
                }
            }
            if trace.enabled() {
                let quad = mesh.quad(crate::mesh::QuadId(mesh.quad_slots() as u32 - 1));
                let payload = serde_json::json!({
                    "edge": e.0,
                    "left": format!("{:?}", cand.left),
                    "right": format!("{:?}", cand.right),
                    "score": cand.score,
                    "quad": quad.map(|n| n.0),
                });
                trace.event("element", payload, &front, &mesh);
            }
            // Pre-adjustment: seam small angles around the new element.
            let mut k = 0;
            while k < touched.len() && k < 64 {
                let x = touched[k];
                k += 1;
                if !front.alive(x) {
                    continue;
                }
                // A split's thirds stay above a fraction of the size field there.
                let split_floor =
                    |front: &Front, mesh: &Mesh| SPLIT_FLOOR * field.at(mesh.pos(front.node(x)));
                if seam::wants_seam(&front, &mesh, x) {
                    let floor = split_floor(&front, &mesh);
                    if let Some(more) = seam::try_seam(&mut front, &mut mesh, x, floor) {
                        trace.event("seam", serde_json::json!({"entry": x.0}), &front, &mesh);
                        touched.extend(more);
                    }
                } else if let Some(before) =
                    seam::wants_split(&front, &mesh, x, || split_floor(&front, &mesh))
                {
                    if let Some(split) = seam::split_long_edge(
                        &mut front,
                        &mut mesh,
                        x,
                        before,
                        seam::SPLIT_MAX_ASPECT,
                    ) {
                        trace.event("split", serde_json::json!({"entry": x.0}), &front, &mesh);
                        touched.extend(split.entries());
                    }
                }
            }
            touched.retain(|&x| front.alive(x));
            // Close small loops the element left.
            loops.clear();
            loops.extend(touched.iter().map(|&x| front.loop_of(x)));
            loops.sort();
            loops.dedup();
            for &l in &loops {
                if front.loop_info(l).alive
                    && front.loop_len(l) <= 6
                    && close_strict(&mut front, &mut mesh, l, &mut unclosed)
                {
                    trace.event("close", serde_json::json!({"loop": l.0}), &front, &mesh);
                }
            }
            touched.retain(|&x| front.alive(x));
            requeue(&mut front, &mesh, &mut q, &touched);
            check_front(opts, &mut front, &mesh, &lenient, || {
                format!("step {steps} of '{}'", domain.name)
            })?;
        }
        // Nothing can advance: close or split what is left.
        let left: Vec<LoopId> = front.loop_ids().collect();
        if left.is_empty() {
            break;
        }
        rounds += 1;
        if rounds > 10_000 {
            return Err(Error::Internal(format!(
                "closure of '{}' did not converge",
                domain.name
            )));
        }
        trace.front("stuck", &front, &mesh);
        let minimal = rounds > 4;
        // Hole loops first: a stuck hole is joined to the loop around it by one element.
        let diag = {
            let b = crate::geom::BBox::of(domain.boundary_points());
            b.width().hypot(b.height())
        };
        let mut bridged = false;
        for &lp in &left {
            if !front.loop_info(lp).alive || front.loop_sign(&mesh, lp) >= 0 {
                continue;
            }
            let mut best: Option<generate::Candidate> = None;
            for e in front.loop_entries(lp) {
                if let Some(c) = generate::bridge_candidate(&mut front, &mesh, e, diag) {
                    if best.is_none_or(|b| c.score < b.score) {
                        best = Some(c);
                    }
                }
            }
            if let Some(c) = best {
                generate::apply(&mut front, &mut mesh, &c, &mut Vec::new());
                trace.event("bridge", serde_json::json!({"loop": lp.0}), &front, &mesh);
                bridged = true;
            }
        }
        // Slivers: sew up every small angle left on the stuck loops.
        for &lp in &left {
            if !front.loop_info(lp).alive {
                continue;
            }
            for e in front.loop_entries(lp) {
                if front.alive(e)
                    && front.loop_len(front.loop_of(e)) > 4
                    && seam::wants_seam(&front, &mesh, e)
                    && seam::try_seam(&mut front, &mut mesh, e, f64::INFINITY).is_some()
                {
                    trace.event("seam", serde_json::json!({"entry": e.0}), &front, &mesh);
                    bridged = true;
                }
            }
        }
        if bridged {
            requeue_all(&mut front, &mesh, &mut q);
            continue;
        }
        // A lenient closure that cannot be untangled (nodes on other loops in the way) waits
        // while any other loop can be unstuck: closing those frees their nodes. Only when
        // none can is one closed tangled, for the smoother.
        let mut waiting: Vec<LoopId> = Vec::new();
        let mut tried = 0;
        for lp in left {
            if !front.loop_info(lp).alive {
                continue;
            }
            tried += 1;
            match unstick(&mut front, &mut mesh, lp, minimal, &mut rings, false) {
                Some(op) => {
                    trace.event(
                        "unstick",
                        serde_json::json!({"loop": lp.0, "op": format!("{op:?}")}),
                        &front,
                        &mesh,
                    );
                    check_front(opts, &mut front, &mesh, &lenient, || {
                        format!(
                            "{op:?} of loop {} in closure round {rounds} of '{}'",
                            lp.0, domain.name
                        )
                    })?;
                }
                None => waiting.push(lp),
            }
        }
        if !waiting.is_empty() && waiting.len() == tried {
            // Before a closure is left tangled: take back the elements around a waiting
            // loop and pave the larger region again, a bounded number of times, each time
            // one ring of elements wider (paving the same region again may well end in the
            // same loop).
            if reopened < MAX_REOPENS {
                if let Some(&lp) = waiting
                    .iter()
                    .find(|&&lp| closure::reopen(&mut front, &mut mesh, lp, 1 + reopened as usize))
                {
                    reopened += 1;
                    rings[lp.idx()] = 0;
                    trace.event("reopen", serde_json::json!({"loop": lp.0}), &front, &mesh);
                    trace.front("reopened", &front, &mesh);
                    check_front(opts, &mut front, &mesh, &lenient, || {
                        format!(
                            "reopen of loop {} in closure round {rounds} of '{}'",
                            lp.0, domain.name
                        )
                    })?;
                    requeue_all(&mut front, &mesh, &mut q);
                    continue;
                }
            }
            let before = mesh.quad_slots() as u32;
            let unstuck = waiting.iter().find_map(|&lp| {
                unstick(&mut front, &mut mesh, lp, minimal, &mut rings, true).map(|op| (lp, op))
            });
            let Some((lp, op)) = unstuck else {
                let lp = waiting[0];
                trace.front("failed", &front, &mesh);
                let pts: Vec<String> = front
                    .loop_entries(lp)
                    .iter()
                    .take(12)
                    .map(|&e| {
                        let n = front.node(e);
                        let p = mesh.pos(n);
                        format!("{}:({:.6}, {:.6})", n.0, p.x, p.y)
                    })
                    .collect();
                return Err(Error::Internal(format!(
                    "paving of '{}' left a loop of {} edges that no element or chord can close: {}",
                    domain.name,
                    front.loop_len(lp),
                    pts.join(" ")
                )));
            };
            let range = (before, mesh.quad_slots() as u32);
            let tangled = (range.0..range.1)
                .map(crate::mesh::QuadId)
                .any(|q| mesh.quad_alive(q) && !mesh.quad_convex(q));
            if tangled {
                lenient.push(range);
            }
            trace.event(
                "unstick",
                serde_json::json!({"loop": lp.0, "op": format!("{op:?}"), "tangled": tangled}),
                &front,
                &mesh,
            );
        }
        check_front(opts, &mut front, &mesh, &lenient, || {
            format!("closure round {rounds} of '{}'", domain.name)
        })?;
        requeue_all(&mut front, &mesh, &mut q);
    }
    trace.front("done", &front, &mesh);
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The queue pops the lowest (level, rank) first, the latest pushed first within one,
    /// and skips edges touched or killed since: checked against a plain list, with pushes
    /// and pops interleaved, delays that leave levels behind and come back to them.
    #[test]
    fn the_queue_pops_lowest_level_then_rank_then_latest() {
        // An 11 × 1 rectangle, 24 nodes: its edges have every rank (1-1 at the short sides,
        // 1-0 and 0-1 beside them, 0-0 along the long ones).
        let pts: Vec<Point> = (0..12)
            .map(|x| Point::new(x as f64, 0.0))
            .chain((0..12).rev().map(|x| Point::new(x as f64, 1.0)))
            .collect();
        let d = Domain::from_loops("strip", vec![pts]);
        let mesh = Mesh::from_domain(&d);
        let mut front = Front::from_boundary(&mesh, &[24]);
        let mut q = Queue::default();
        // The plain list: (level, rank, push order, entry, stamp).
        let mut list: Vec<(u32, u8, usize, EntryId, u32)> = Vec::new();
        let mut ranks = [0usize; 3];
        let mut rng = crate::testing::Rng::new(0x9e37_79b9_7f4a_7c15);
        let mut rnd = |n: u64| rng.below(n as usize) as u64;
        for k in 0..4000 {
            // Phases of mostly pushes and mostly pops: the queue drains, then refills.
            let pushing = if (k / 100) % 2 == 0 {
                rnd(4) > 0
            } else {
                rnd(4) == 0
            };
            if pushing {
                let e = EntryId(rnd(24) as u32);
                let delay = rnd(5) as u32 * rnd(2) as u32;
                let rank = EdgeState::of(&front, &mesh, e).rank();
                ranks[rank as usize] += 1;
                q.push(&front, &mesh, e, delay);
                list.push((delay, rank, k, e, front.stamp(e)));
            } else if rnd(4) == 0 {
                front.touch(EntryId(rnd(24) as u32));
            } else {
                list.retain(|&(_, _, _, e, s)| front.stamp(e) == s);
                let want = list
                    .iter()
                    .enumerate()
                    .min_by_key(|(_, &(l, r, order, _, _))| (l, r, usize::MAX - order))
                    .map(|(i, _)| i);
                let want = want.map(|i| list.remove(i).3);
                assert_eq!(q.pop(&front), want, "pop at step {k}");
            }
        }
        assert!(ranks.iter().all(|&n| n > 50), "{ranks:?}");
    }

    /// The raw paving of `d` and its quads that are not strictly convex.
    fn tangled_quads(d: &Domain) -> Vec<[crate::mesh::NodeId; 4]> {
        let mesh = pave(d, &MeshOptions::default()).unwrap();
        mesh.live_quads()
            .filter(|&q| !mesh.quad_convex(q))
            .map(|q| mesh.quad(q))
            .collect()
    }

    /// Random domains `seeds` whose raw paving must have no tangled element.
    fn assert_untangled(seeds: &[u64]) {
        let opts = crate::testing::RandomDomainOptions::default();
        for &seed in seeds {
            let tangled = tangled_quads(&crate::testing::random_domain(seed, &opts));
            assert!(
                tangled.is_empty(),
                "seed {seed}: tangled raw quads {tangled:?}"
            );
        }
    }

    /// `transition`'s paving got stuck at a 4-loop whose only closing quad made a doublet:
    /// a node with two quads on the same two edges, one of them never convex. Closed by the
    /// merged quad and untangled near it, the raw paving has no tangled element.
    #[test]
    fn lenient_closures_leave_no_tangled_element_in_transition() {
        let tangled = tangled_quads(&crate::testing::shared_domain("transition"));
        assert!(tangled.is_empty(), "tangled raw quads {tangled:?}");
    }

    /// Random domain 5208 (a gear) had a 4-loop that stayed stuck after a ring; more rings
    /// copied its bad shape inwards in ever thinner rows, which the clean-up could not
    /// mend: a 3° corner in the finished mesh. Closed and untangled after the first ring,
    /// the mesh has no corner under 20° or over 160°.
    #[test]
    fn a_ringed_four_loop_is_untangled_before_a_second_ring() {
        let d =
            crate::testing::random_domain(5208, &crate::testing::RandomDomainOptions::default());
        let m = crate::mesh(&d, &MeshOptions::default()).unwrap();
        let r = crate::quality::report(&m.points, &m.quads);
        assert!(r.min_angle > 20.0 && r.max_angle < 160.0, "{}", r.summary());
    }

    /// In random star 5372 a ring in a sliver left edges a thousand times shorter than the
    /// size field, and the patient strategy paved a loop of 500 such edges, then split it
    /// chord by chord for seconds before it failed. It now gives up as soon as the size
    /// runs away, and the brisk strategy meshes the domain.
    #[test]
    fn a_run_away_element_size_hands_over_to_the_next_strategy() {
        let d =
            crate::testing::random_domain(5372, &crate::testing::RandomDomainOptions::default());
        let opts = MeshOptions::default();
        match pave_with(&d, &opts, Strategy::Patient, Instant::now()) {
            Err(Error::Internal(why)) => {
                assert!(why.contains("finer than the size field"), "{why}")
            }
            r => panic!(
                "expected the patient strategy to run away: {:?}",
                r.map(|m| m.quad_count())
            ),
        }
        let (m, stats) = crate::mesh_with_stats(&d, &opts).unwrap();
        assert_eq!(stats.attempts, 2);
        assert_eq!(
            crate::quality::report(&m.points, &m.quads).invalid_elements,
            0
        );
    }

    /// Random passage 1729 ended with a 6-loop that is a needle (four nearly straight
    /// corners, tips of 2° and 3°) which no template closes untangled, even moving nodes 14
    /// edges away. Its elements around are taken back and the region paved again. In 5944,
    /// 6106 and 7346 the same region paved again ended in the same loop: each reopening
    /// takes one ring of elements more.
    #[test]
    fn a_needle_loop_is_reopened_and_paved_again_not_closed_tangled() {
        assert_untangled(&[1729, 5944, 6106, 7346]);
    }

    /// §3.1.2 on a 10 × 10 square of edges 2 long with a hole 1.5 above its bottom side: a
    /// bottom edge near a hole of edges 0.5 (1.5 × 0.5 < 2) waits, the top edge (no other
    /// front within three edge lengths) does not, and neither waits for a hole of edges 1.5
    /// or 2.
    #[test]
    fn an_edge_waits_for_a_nearby_loop_of_elements_over_one_and_a_half_times_finer() {
        let p = Point::new;
        let outer: Vec<Point> = (0..20)
            .map(|k| {
                let t = 2.0 * (k % 5) as f64;
                match k / 5 {
                    0 => p(t, 0.0),
                    1 => p(10.0, t),
                    2 => p(10.0 - t, 10.0),
                    _ => p(0.0, 10.0 - t),
                }
            })
            .collect();
        let square = |x0: f64, y0: f64, side: f64, per_side: usize| -> Vec<Point> {
            let h = side / per_side as f64;
            (0..4 * per_side)
                .map(|k| {
                    let t = h * (k % per_side) as f64;
                    match k / per_side {
                        0 => p(x0 + t, y0),
                        1 => p(x0 + side, y0 + t),
                        2 => p(x0 + side - t, y0 + side),
                        _ => p(x0, y0 + side - t),
                    }
                })
                .collect()
        };
        let waits = |hole: Vec<Point>| {
            let d = Domain::from_loops("square", vec![outer.clone(), hole]);
            let mesh = Mesh::from_domain(&d);
            let lens: Vec<usize> = d.loops.iter().map(|l| l.len()).collect();
            let mut front = Front::from_boundary(&mesh, &lens);
            let edge_at = |front: &Front, a: Point| {
                (0..front.entry_slots() as u32)
                    .map(EntryId)
                    .find(|&e| mesh.pos(front.node(e)) == a)
                    .unwrap()
            };
            let (bottom, top) = (edge_at(&front, p(4.0, 0.0)), edge_at(&front, p(6.0, 10.0)));
            let mut near = Vec::new();
            [bottom, top].map(|e| paused(&mut front, &mesh, e, true, &mut near))
        };
        assert_eq!(waits(square(4.5, 1.5, 1.0, 2)), [true, false]);
        // The shortcuts change no answer, at any edge of these fronts or the shared domains'.
        let mut fronts: Vec<Domain> = ["three_circles", "transition", "complex", "perforated"]
            .map(crate::testing::shared_domain)
            .into();
        fronts.push(Domain::from_loops(
            "square",
            vec![outer.clone(), square(4.5, 1.5, 1.0, 2)],
        ));
        let mut waited = 0;
        for d in fronts {
            let mesh = Mesh::from_domain(&d);
            let lens: Vec<usize> = d.loops.iter().map(|l| l.len()).collect();
            let mut front = Front::from_boundary(&mesh, &lens);
            let mut near = Vec::new();
            for e in (0..front.entry_slots() as u32).map(EntryId) {
                for same_loop in [false, true] {
                    let got = paused(&mut front, &mesh, e, same_loop, &mut near);
                    let p = Pause::of(&front, &mesh, e);
                    let want = waits_for_near(&mut front, &mesh, e, &p, same_loop, &mut near);
                    assert_eq!(got, want, "'{}' edge {} same_loop {same_loop}", d.name, e.0);
                    waited += usize::from(got);
                }
            }
        }
        assert!(waited > 10, "{waited}");
        // Edges of 1.5: finer, but not 1.5× finer.
        assert_eq!(waits(square(4.0, 1.5, 3.0, 2)), [false, false]);
        assert_eq!(waits(square(4.0, 1.5, 2.0, 1)), [false, false]);
    }

    /// The special transition element (Figure 4b) only where sizes differ greatly at short
    /// distance: dozens in the paper's large-transition domain (Figure 10), none where the
    /// boundaries' spacings are alike (three circles, a perforated plate).
    #[test]
    fn transition_elements_go_only_where_sizes_differ_greatly_nearby() {
        let count = |name: &str| {
            crate::testing::paving_trace(&crate::testing::shared_domain(name))
                .1
                .iter()
                .filter(|e| e["op"] == "transition")
                .count()
        };
        assert!(count("transition") >= 20, "{}", count("transition"));
        assert_eq!(count("three_circles"), 0);
        assert_eq!(count("perforated"), 0);
    }

    /// Random passage 6649 was left with a stuck 6-loop that no template closes untangled,
    /// on one side of a chord that had split a stuck region in two; the loop on the other
    /// side shared its nodes, so the elements around it could not be taken back alone. Both
    /// loops are reopened as one region now, and no closure is left tangled, not even for a
    /// moment (the trace records each last-resort closure and whether it was tangled).
    #[test]
    fn loops_on_both_sides_of_a_chord_are_reopened_together() {
        let d = crate::testing::random_domain(6649, &Default::default());
        let (mesh, events) = crate::testing::paving_trace(&d);
        let op = |e: &serde_json::Value| e["op"].as_str().unwrap_or("").to_string();
        assert!(
            events.iter().any(|e| op(e) == "reopen"),
            "no region was reopened"
        );
        let tangled: Vec<&serde_json::Value> = events
            .iter()
            .filter(|e| op(e) == "unstick" && e["data"]["tangled"] == true)
            .collect();
        assert!(tangled.is_empty(), "closures left tangled: {tangled:?}");
        assert!(mesh
            .live_quads()
            .all(|q| crate::geom::is_strictly_convex(&mesh.quad_points(q))));
    }

    /// Random domains whose stuck loops were closed tangled because a node on another
    /// stuck loop was in the way of the untangling: with those loops closed first, none is.
    #[test]
    fn a_tangled_closure_waits_for_the_loops_in_its_way() {
        assert_untangled(&[4552, 4631, 4906]);
    }
}
