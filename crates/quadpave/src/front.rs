//! Step 2a: the paving front, as doubly linked loops over integer ids (the paper's
//! "pointer chain", FASTQ's LNODES).
//!
//! A front *entry* is one corner of a front loop: a mesh node with a previous and a next
//! entry. Edge `e` runs from `e`'s node to `next(e)`'s node, and the unmeshed region is on
//! its left. A mesh node may have several entries at once where a loop touches itself or
//! another loop (after a split or a merge through that node); each entry then owns its own
//! angular sector. Every edge is filed in the [`EdgeGrid`] so that crossing tests are local.

use crate::classify::NodeClass;
use crate::geom::{interior_angle, BBox, Point};
use crate::intersect::{CellRange, EdgeGrid};
use crate::mesh::{Mesh, NodeId};

/// Handle of a front entry.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EntryId(pub u32);
/// Handle of a front loop.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LoopId(pub u32);

impl EntryId {
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}
impl LoopId {
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

#[derive(Clone, Debug)]
struct Entry {
    node: NodeId,
    prev: EntryId,
    next: EntryId,
    lp: LoopId,
    alive: bool,
    /// Whether the entry is an end node ([`NodeClass::End`] from its node and its
    /// neighbours'), kept up to date by every edit that changes one of the three
    /// ([`Front::is_end`]).
    end: bool,
    /// Whether this edge is a side of an element that reached a far corner, as
    /// [`crate::generate::apply`] marks them ([`Front::is_far_side`]).
    far_side: bool,
    /// Row depth: 0 on the permanent boundary, +1 per row.
    row: u32,
    /// Bumped whenever this entry's edge or the angles at its ends change, so queued
    /// priorities can be recognised as stale; it keeps rising when the slot is reused, so
    /// that nothing queued for an earlier entry in the slot is taken for the new one.
    stamp: u32,
    /// The order in which entries were made (slots are reused: ids are not in that order).
    serial: u32,
    /// How often the paver let this edge wait (§3.1.2's pause).
    pauses: u8,
    cells: CellRange,
    /// This edge's length as filed ([`Front::edge_len`]).
    len: f64,
    /// This edge's term of its loop's doubled signed area as filed (`p × q`), and the sum
    /// of the magnitudes of its two products (for the rounding bound).
    cross: f64,
    cross_abs: f64,
}

/// Bookkeeping per loop: length and the element-size record of §3.1.2.
#[derive(Clone, Debug)]
pub struct LoopInfo {
    pub head: EntryId,
    pub len: usize,
    pub alive: bool,
    /// Sum and count of the edge lengths of the elements this loop produced (or, at the
    /// start, of its boundary edges): the "average size of all elements in each boundary".
    size_sum: f64,
    size_count: usize,
    /// Cached sign of the loop's area (0: not known); paving steps keep it, splits and
    /// merges reset it.
    pub orient: std::cell::Cell<i8>,
    /// The loop's doubled signed area, kept up to date edit by edit (the sum of its
    /// entries' `cross`), so that a split's orientation needs a walk of its shorter side
    /// only; `area_abs` sums the entries' `cross_abs`, `area_err` bounds the rounding the
    /// running sum has gathered. See [`Front::area2_bound`].
    area2: f64,
    area_abs: f64,
    area_err: f64,
    /// The grid cells of every edge filed on the loop since it was made (a range that
    /// grows, never shrinks), and the shortest of those edges: bounds that let the pause test
    /// of §3.1.2 pass by a loop far away without looking at its entries.
    extent: CellRange,
    shortest: f64,
    avg: f64,
}

impl LoopInfo {
    /// The average element size, `size_sum / size_count` (0 for none), kept by every change
    /// of the record ([`LoopInfo::record`]): the pause test asks it of every live loop.
    #[inline]
    pub fn avg_size(&self) -> f64 {
        self.avg
    }

    /// Work out the average after a change of the size record.
    fn record(&mut self) {
        self.avg = if self.size_count == 0 {
            0.0
        } else {
            self.size_sum / self.size_count as f64
        };
    }

    /// A lower bound of the length of the loop's every edge.
    pub fn shortest_edge_bound(&self) -> f64 {
        self.shortest
    }

    /// Whether a node of the loop may lie in the grid cells `cells` ([`Front::cells_near`]):
    /// `false` is certain.
    #[inline]
    pub fn may_reach(&self, cells: &CellRange) -> bool {
        self.extent.meets(cells)
    }
}

/// Read-only view of the entries (lets grid queries borrow entries while the grid is
/// mutably borrowed).
pub struct Entries {
    v: Vec<Entry>,
}

impl Entries {
    /// Mesh nodes at the two ends of edge `e`.
    #[inline]
    pub fn edge_nodes(&self, e: EntryId) -> (NodeId, NodeId) {
        let x = &self.v[e.idx()];
        (x.node, self.v[x.next.idx()].node)
    }
}

/// The last interior angle computed at an entry, with the three positions it came from
/// ([`Front::angle`] is asked for the same corner many times per paving step, and its
/// arctangent was a tenth of the paving). Keyed on the positions' bits, so a hit returns
/// exactly what the computation would.
#[derive(Copy, Clone, Debug)]
struct AngleMemo {
    key: [u64; 6],
    angle: f64,
}

impl AngleMemo {
    /// Not computed yet. Its key is a NaN six times over, whose angle is NaN: a match
    /// still returns what the computation would.
    const EMPTY: AngleMemo = AngleMemo {
        key: [u64::MAX; 6],
        angle: f64::NAN,
    };

    #[inline]
    fn key(a: Point, b: Point, c: Point) -> [u64; 6] {
        [
            a.x.to_bits(),
            a.y.to_bits(),
            b.x.to_bits(),
            b.y.to_bits(),
            c.x.to_bits(),
            c.y.to_bits(),
        ]
    }
}

/// Side of the edge grid's cells, in mean boundary edges. An element's queries then look at
/// one to four cells, each with a few edges: measured on the paving of complex (same
/// meshes), 1 edge cost 59.7M instructions, 2 cost 53.7M, 3 52.9M, 4 52.9M (three_circles
/// 46.7M, 43.7M, 43.6M, 43.8M).
const GRID_CELL_EDGES: f64 = 3.0;

/// [`Front::parent`] of a node that was not projected.
const NO_PARENT: NodeId = NodeId(u32::MAX);

/// The cell range of an edge not in the grid: none, so that a loop's extent
/// ([`LoopInfo::may_reach`]) holds it whatever it is.
const NOT_FILED: CellRange = CellRange::NONE;

/// The paving front.
pub struct Front {
    entries: Entries,
    loops: Vec<LoopInfo>,
    grid: EdgeGrid,
    /// Live entries per mesh node (more than one at a pinch node).
    per_node: Vec<u8>,
    /// Per mesh node, the node it was projected from ([`NO_PARENT`] for the others).
    parent: Vec<NodeId>,
    /// Live loops of odd length (holes of odd count, until they merge).
    odd: std::collections::BTreeSet<LoopId>,
    /// Per entry, the last angle computed there ([`AngleMemo`]).
    angles: Vec<std::cell::Cell<AngleMemo>>,
    /// The live loops, in no particular order ([`Front::live_loops`]).
    live: Vec<LoopId>,
    /// Edges filed and unfiled so far ([`Front::edits`]).
    edits: u64,
    /// Entries made so far (the next [`Entry::serial`]).
    made: u32,
    /// Slots of dead entries, free for new ones ([`Front::recycle`]).
    free: Vec<EntryId>,
    /// Entries killed since the last [`Front::recycle`]: an edit may still hold them.
    dying: Vec<EntryId>,
}

impl Front {
    /// A front made of the domain boundary loops of `mesh` (its fixed nodes, loop by loop).
    pub fn from_boundary(mesh: &Mesh, loop_lens: &[usize]) -> Self {
        let n = mesh.n_fixed();
        let bbox = BBox::of((0..n as u32).map(|i| mesh.pos(NodeId(i))));
        let mut total_len = 0.0;
        for i in 0..n as u32 {
            let a = NodeId(i);
            total_len += mesh.pos(a).dist(mesh.pos(mesh.boundary_next(a)));
        }
        let mean = total_len / n.max(1) as f64;
        let mut front = Front {
            entries: Entries {
                v: Vec::with_capacity(n * 4),
            },
            loops: Vec::new(),
            grid: EdgeGrid::new(bbox, GRID_CELL_EDGES * mean, n * 8),
            per_node: vec![1; n],
            parent: Vec::new(),
            odd: Default::default(),
            angles: vec![std::cell::Cell::new(AngleMemo::EMPTY); n],
            live: Vec::new(),
            edits: 0,
            made: n as u32,
            free: Vec::new(),
            dying: Vec::new(),
        };
        let mut base = 0u32;
        for &m in loop_lens {
            let lp = LoopId(front.loops.len() as u32);
            let mut sum = 0.0;
            for k in 0..m as u32 {
                let id = base + k;
                front.entries.v.push(Entry {
                    node: NodeId(id),
                    prev: EntryId(base + (k + m as u32 - 1) % m as u32),
                    next: EntryId(base + (k + 1) % m as u32),
                    lp,
                    alive: true,
                    end: false,
                    far_side: false,
                    row: 0,
                    stamp: 0,
                    serial: id,
                    pauses: 0,
                    cells: CellRange::default(),
                    len: 0.0,
                    cross: 0.0,
                    cross_abs: 0.0,
                });
                sum += mesh
                    .pos(NodeId(id))
                    .dist(mesh.pos(mesh.boundary_next(NodeId(id))));
            }
            front.loops.push(LoopInfo {
                head: EntryId(base),
                len: m,
                alive: true,
                size_sum: sum,
                size_count: m,
                orient: std::cell::Cell::new(0),
                area2: 0.0,
                area_abs: 0.0,
                area_err: 0.0,
                extent: CellRange::NONE,
                shortest: f64::INFINITY,
                avg: 0.0,
            });
            front.loops[lp.idx()].record();
            front.live.push(lp);
            if m % 2 == 1 {
                front.odd.insert(lp);
            }
            base += m as u32;
        }
        for i in 0..n as u32 {
            front.file_edge(mesh, EntryId(i));
            front.classify(mesh, EntryId(i));
        }
        front
    }

    // ----- navigation -----
    #[inline]
    pub fn node(&self, e: EntryId) -> NodeId {
        self.entries.v[e.idx()].node
    }
    #[inline]
    pub fn next(&self, e: EntryId) -> EntryId {
        self.entries.v[e.idx()].next
    }
    #[inline]
    pub fn prev(&self, e: EntryId) -> EntryId {
        self.entries.v[e.idx()].prev
    }
    #[inline]
    pub fn loop_of(&self, e: EntryId) -> LoopId {
        self.entries.v[e.idx()].lp
    }

    /// The node `n` was projected from, if it is a paving node projected from another.
    #[inline]
    pub fn parent(&self, n: NodeId) -> Option<NodeId> {
        self.parent
            .get(n.idx())
            .copied()
            .filter(|&p| p != NO_PARENT)
    }

    /// Record that node `n` was projected from `from` (see [`Front::parent`]).
    pub fn set_parent(&mut self, n: NodeId, from: NodeId) {
        if self.parent.len() <= n.idx() {
            self.parent.resize(n.idx() + 1, NO_PARENT);
        }
        self.parent[n.idx()] = from;
    }

    pub fn row(&self, e: EntryId) -> u32 {
        self.entries.v[e.idx()].row
    }
    #[inline]
    pub fn alive(&self, e: EntryId) -> bool {
        self.entries.v[e.idx()].alive
    }
    #[inline]
    pub fn stamp(&self, e: EntryId) -> u32 {
        self.entries.v[e.idx()].stamp
    }
    /// Mark the entry's edge as changed (invalidates queued priorities).
    #[inline]
    pub fn touch(&mut self, e: EntryId) {
        let s = &mut self.entries.v[e.idx()].stamp;
        *s = s.wrapping_add(1);
    }
    /// Slots of entries, live or dead: every id is below it (slots of dead entries are reused,
    /// so it stays near the largest front, not the number of entries made).
    pub fn entry_slots(&self) -> usize {
        self.entries.v.len()
    }
    pub fn loop_info(&self, l: LoopId) -> &LoopInfo {
        &self.loops[l.idx()]
    }
    /// Record an element edge of length `w` made by loop `l` (§3.1.2's size record).
    pub fn add_size(&mut self, l: LoopId, w: f64) {
        let info = &mut self.loops[l.idx()];
        info.size_sum += w;
        info.size_count += 1;
        info.record();
    }

    /// The grid cells every node within `r` of `p` lies in, as a distance test finds them
    /// (its rounding and the box's are far under the margin).
    pub fn cells_near(&self, p: Point, r: f64) -> CellRange {
        let m = r + 1e-9 * (r + p.x.abs() + p.y.abs());
        self.grid
            .range_of(Point::new(p.x - m, p.y - m), Point::new(p.x + m, p.y + m))
    }

    /// The live loops, in no particular order (cheaper than [`Front::loop_ids`], which sorts
    /// them).
    pub fn live_loops(&self) -> impl Iterator<Item = LoopId> + '_ {
        self.live.iter().copied()
    }

    fn bury(&mut self, lp: LoopId) {
        self.loops[lp.idx()].alive = false;
        if let Some(i) = self.live.iter().position(|&l| l == lp) {
            self.live.swap_remove(i);
        }
    }
    pub fn loop_len(&self, l: LoopId) -> usize {
        self.loops[l.idx()].len
    }
    /// The live loops in id order (the order the paver's requeues and closure rounds
    /// depend on), from the live list rather than a pass over every loop ever made.
    pub fn loop_ids(&self) -> impl Iterator<Item = LoopId> {
        let mut ids = self.live.clone();
        ids.sort_unstable();
        ids.into_iter()
    }
    /// A count that grows with every edit of the front: each edge filed or unfiled, which
    /// every change of a link, an entry's node or a front node's position goes through.
    /// Equal counts mean the same front.
    #[inline]
    pub fn edits(&self) -> u64 {
        self.edits
    }
    pub fn grid_and_view(&mut self) -> (&mut EdgeGrid, &Entries) {
        (&mut self.grid, &self.entries)
    }

    /// Interior angle (radians, in (0, 2π)) of the front at entry `e`, measured through the
    /// unmeshed region.
    #[inline]
    pub fn angle(&self, mesh: &Mesh, e: EntryId) -> f64 {
        let x = &self.entries.v[e.idx()];
        let a = mesh.pos(self.entries.v[x.prev.idx()].node);
        let b = mesh.pos(x.node);
        let c = mesh.pos(self.entries.v[x.next.idx()].node);
        let key = AngleMemo::key(a, b, c);
        let memo = &self.angles[e.idx()];
        let m = memo.get();
        // Bit for bit (the array's `==` was a memcmp call).
        if m.key.iter().zip(&key).fold(0, |d, (a, b)| d | (a ^ b)) == 0 {
            return m.angle;
        }
        let angle = interior_angle(a, b, c);
        memo.set(AngleMemo { key, angle });
        angle
    }

    /// The middle of edge `e`.
    #[inline]
    pub fn edge_mid(&self, mesh: &Mesh, e: EntryId) -> Point {
        let (u, v) = self.entries.edge_nodes(e);
        mesh.pos(u).lerp(mesh.pos(v), 0.5)
    }

    /// Length of edge `e`, kept by the edits that file it instead of worked out again (the
    /// walks of [`crate::size::reference_l`] sum up to 80 per element). Checked against the
    /// computation in debug builds.
    #[inline]
    pub fn edge_len(&self, mesh: &Mesh, e: EntryId) -> f64 {
        let len = self.entries.v[e.idx()].len;
        debug_assert_eq!(
            len.to_bits(),
            {
                let (u, v) = self.entries.edge_nodes(e);
                mesh.pos(u).dist(mesh.pos(v)).to_bits()
            },
            "stale length of edge {}",
            e.0
        );
        len
    }

    /// Entries of loop `l` in order, starting at its head.
    pub fn loop_entries(&self, l: LoopId) -> Vec<EntryId> {
        let info = &self.loops[l.idx()];
        let mut out = Vec::with_capacity(info.len);
        let mut e = info.head;
        for _ in 0..info.len {
            out.push(e);
            e = self.next(e);
        }
        out
    }

    // ----- edits; each keeps the grid and loop lengths in step -----

    fn file_edge(&mut self, mesh: &Mesh, e: EntryId) {
        self.edits += 1;
        let (u, v) = self.entries.edge_nodes(e);
        let (p, q) = (mesh.pos(u), mesh.pos(v));
        let r = self.grid.range_of(p, q);
        let (cross, cross_abs) = (p.cross(q), (p.x * q.y).abs() + (p.y * q.x).abs());
        let x = &mut self.entries.v[e.idx()];
        x.cells = r;
        x.len = p.dist(q);
        x.cross = cross;
        x.cross_abs = cross_abs;
        let len = x.len;
        let info = &mut self.loops[x.lp.idx()];
        info.extent = info.extent.union(r);
        if len < info.shortest {
            info.shortest = len;
        }
        info.area2 += cross;
        info.area_abs += cross_abs;
        info.area_err += ROUNDING * info.area2.abs();
        self.grid.insert(e, r);
    }

    /// Take edge `e` out of the grid and the loop's area record (an edge not filed, of a new
    /// or dead entry, has an empty cell range).
    fn unfile_edge(&mut self, e: EntryId) {
        self.edits += 1;
        let x = &mut self.entries.v[e.idx()];
        let r = x.cells;
        x.cells = NOT_FILED;
        let info = &mut self.loops[x.lp.idx()];
        info.area2 -= x.cross;
        info.area_abs -= x.cross_abs;
        info.area_err += ROUNDING * info.area2.abs();
        x.cross = 0.0;
        x.cross_abs = 0.0;
        self.grid.remove(e, r);
    }

    /// Re-file the edges at a node that moved (or that `e` now points at), and re-classify
    /// the entries whose class that may change: `e`, its neighbours, and at a node with
    /// more than one entry (a pinch) every entry there and their neighbours (found by a
    /// scan: pinch nodes rarely move).
    pub fn refile_around(&mut self, mesh: &Mesh, e: EntryId) {
        let p = self.prev(e);
        for x in [p, e] {
            self.unfile_edge(x);
            self.file_edge(mesh, x);
            self.touch(x);
        }
        let node = self.node(e);
        if self.entries_at(node) > 1 {
            for x in (0..self.entries.v.len() as u32).map(EntryId) {
                if self.alive(x) && self.node(x) == node {
                    if x != e {
                        // The node's edges on its other loops moved with it.
                        for y in [self.prev(x), x] {
                            self.unfile_edge(y);
                            self.file_edge(mesh, y);
                            self.touch(y);
                        }
                    }
                    self.classify_around(mesh, x);
                }
            }
        } else {
            self.classify_around(mesh, e);
        }
    }

    /// Make `b` follow `a` (both alive); re-files `a`'s edge.
    pub fn link(&mut self, mesh: &Mesh, a: EntryId, b: EntryId) {
        self.link_chain(mesh, &[a, b]);
    }

    /// Make each entry of `chain` follow the one before it, re-filing their edges in that
    /// order, and classify its entries when all are linked (an entry's class depends on
    /// both its links: classified at each link, the inner entries were done twice).
    pub fn link_chain(&mut self, mesh: &Mesh, chain: &[EntryId]) {
        for w in chain.windows(2) {
            let (a, b) = (w[0], w[1]);
            self.unfile_edge(a);
            self.entries.v[a.idx()].far_side = false;
            self.entries.v[a.idx()].next = b;
            self.entries.v[b.idx()].prev = a;
            self.file_edge(mesh, a);
            self.touch(a);
            self.touch(b);
        }
        for &e in chain {
            self.classify(mesh, e);
        }
    }

    /// Whether edge `e` is a side of an element that reached a far corner (from the paving
    /// edge's end to the far node), as [`Front::set_far_side`] marked it, since it was linked.
    #[inline]
    pub fn is_far_side(&self, e: EntryId) -> bool {
        self.entries.v[e.idx()].far_side
    }

    /// Mark edge `e` as a side of an element that reached a far corner.
    pub fn set_far_side(&mut self, e: EntryId) {
        self.entries.v[e.idx()].far_side = true;
    }

    /// Work out whether `e` is an end node now (see [`Front::is_end`]).
    #[inline]
    fn classify(&mut self, mesh: &Mesh, e: EntryId) {
        self.entries.v[e.idx()].end = NodeClass::of_entry(self, mesh, e) == NodeClass::End;
    }

    /// [`Front::classify`] `e` and its two neighbours (after `e`'s node moved).
    fn classify_around(&mut self, mesh: &Mesh, e: EntryId) {
        let (p, n) = (self.prev(e), self.next(e));
        for x in [p, e, n] {
            self.classify(mesh, x);
        }
    }

    /// Whether entry `e` is an end node: `NodeClass::of_entry(front, mesh, e) ==
    /// NodeClass::End`, kept by the edits instead of worked out again (the walks of
    /// [`crate::size::reference_l`] ask it of up to 80 entries per element). Checked
    /// against the computation in debug builds.
    #[inline]
    pub fn is_end(&self, mesh: &Mesh, e: EntryId) -> bool {
        let end = self.entries.v[e.idx()].end;
        debug_assert_eq!(
            end,
            NodeClass::of_entry(self, mesh, e) == NodeClass::End,
            "stale end-node class at entry {}",
            e.0
        );
        end
    }

    /// A new entry for `node` in loop `lp` (not linked yet: link it right after), in the slot
    /// of a dead entry if one is free.
    pub fn new_entry(&mut self, node: NodeId, lp: LoopId, row: u32) -> EntryId {
        if self.per_node.len() <= node.idx() {
            self.per_node.resize(node.idx() + 1, 0);
        }
        self.per_node[node.idx()] += 1;
        let reused = self.free.pop();
        let id = reused.unwrap_or(EntryId(self.entries.v.len() as u32));
        let stamp = reused.map_or(0, |r| self.entries.v[r.idx()].stamp.wrapping_add(1));
        let entry = Entry {
            node,
            prev: id,
            next: id,
            lp,
            alive: true,
            end: false,
            far_side: false,
            row,
            stamp,
            serial: self.made,
            pauses: 0,
            // A self-loop edge of zero length is filed nowhere until linked.
            cells: NOT_FILED,
            len: 0.0,
            cross: 0.0,
            cross_abs: 0.0,
        };
        if reused.is_some() {
            self.entries.v[id.idx()] = entry;
            self.angles[id.idx()].set(AngleMemo::EMPTY);
        } else {
            self.entries.v.push(entry);
            self.angles.push(std::cell::Cell::new(AngleMemo::EMPTY));
        }
        self.made += 1;
        id
    }

    /// Make the slots of the entries killed since the last call free for new entries. Call
    /// it only where no edit is under way (the paver does before taking the next edge): an
    /// edit may still read the entries it killed, and what the queue holds of a dead entry
    /// is told stale by its stamp, which a reused slot keeps raising.
    pub fn recycle(&mut self) {
        self.free.append(&mut self.dying);
    }

    /// The order in which entry `e` was made among all entries (ids of reused slots are not
    /// in that order): what ties between entries are broken by, so that they do not depend
    /// on which slots were free.
    #[inline]
    pub fn serial(&self, e: EntryId) -> u32 {
        self.entries.v[e.idx()].serial
    }

    /// How often the paver let edge `e` wait.
    #[inline]
    pub fn pauses(&self, e: EntryId) -> u8 {
        self.entries.v[e.idx()].pauses
    }

    /// Count one more wait of edge `e`.
    #[inline]
    pub fn add_pause(&mut self, e: EntryId) {
        let p = &mut self.entries.v[e.idx()].pauses;
        *p = p.saturating_add(1);
    }

    /// Unlink and kill an entry whose neighbours are relinked by the caller.
    pub fn kill(&mut self, e: EntryId) {
        debug_assert!(self.alive(e), "entry {} killed twice", e.0);
        self.unfile_edge(e);
        let node = self.entries.v[e.idx()].node;
        self.per_node[node.idx()] -= 1;
        let x = &mut self.entries.v[e.idx()];
        x.alive = false;
        x.stamp = x.stamp.wrapping_add(1);
        self.dying.push(e);
    }

    /// Number of live front entries at a mesh node (0 for nodes off the front).
    pub fn entries_at(&self, n: NodeId) -> u8 {
        self.per_node.get(n.idx()).copied().unwrap_or(0)
    }

    /// Point an entry at another mesh node (used by seams); re-files its edge and the one
    /// before it.
    pub fn set_node(&mut self, mesh: &Mesh, e: EntryId, node: NodeId) {
        let old = self.entries.v[e.idx()].node;
        self.per_node[old.idx()] -= 1;
        if self.per_node.len() <= node.idx() {
            self.per_node.resize(node.idx() + 1, 0);
        }
        self.per_node[node.idx()] += 1;
        self.entries.v[e.idx()].node = node;
        self.refile_around(mesh, e);
    }

    pub fn set_row(&mut self, e: EntryId, row: u32) {
        self.entries.v[e.idx()].row = row;
    }

    /// Steps forward from `a` to `b` on their common loop, walking from both ends at once
    /// so the cost is the shorter of the two ways round.
    pub fn steps_between(&self, a: EntryId, b: EntryId) -> usize {
        let n = self.loop_len(self.loop_of(a));
        let (mut x, mut y) = (a, b);
        for k in 0..=n {
            if x == b {
                return k;
            }
            if y == a {
                return n - k;
            }
            x = self.next(x);
            y = self.next(y);
        }
        unreachable!("entries {a:?} and {b:?} are not on one loop")
    }

    /// Recount the loop through `start` and give it id `lp` (used after splits/merges),
    /// moving its entries' area terms from their old loop to `lp`.
    fn claim_loop(&mut self, start: EntryId, lp: LoopId) -> usize {
        let mut e = start;
        let mut n = 0;
        let (mut area2, mut area_abs) = (0.0, 0.0);
        loop {
            let x = &mut self.entries.v[e.idx()];
            let old = x.lp;
            x.lp = lp;
            let (c, a) = (x.cross, x.cross_abs);
            area2 += c;
            area_abs += a;
            let info = &mut self.loops[old.idx()];
            info.area2 -= c;
            info.area_abs -= a;
            info.area_err += ROUNDING * info.area2.abs();
            n += 1;
            e = self.next(e);
            if e == start {
                break;
            }
            debug_assert!(n <= self.entries.v.len(), "broken front loop");
        }
        let info = &mut self.loops[lp.idx()];
        debug_assert!(info.alive, "loop {} claimed dead", lp.0);
        info.head = start;
        info.area2 += area2;
        info.area_abs += area_abs;
        info.area_err += (n + 1) as f64 * ROUNDING * area_abs;
        self.set_loop_len(lp, n);
        n
    }

    /// After an edit that may have split loop `lp` into the loops through `a` and `b`
    /// (or left it whole): fix loop ids and lengths. `len_a` is the known length of the
    /// loop through `a` when the caller counted it.
    pub fn resolve_split(
        &mut self,
        lp: LoopId,
        a: EntryId,
        b: EntryId,
        len_a: usize,
        total: usize,
    ) {
        // Walk the smaller side only.
        let len_b = total - len_a;
        let (small, big, small_len) = if len_a <= len_b {
            (a, b, len_a)
        } else {
            (b, a, len_b)
        };
        let size = self.loops[lp.idx()].clone();
        let nl = LoopId(self.loops.len() as u32);
        self.loops.push(LoopInfo {
            head: small,
            len: small_len,
            alive: true,
            size_sum: size.avg_size(),
            size_count: 1,
            orient: std::cell::Cell::new(0),
            area2: 0.0,
            area_abs: 0.0,
            area_err: 0.0,
            // Its nodes and edges are the old loop's.
            extent: size.extent,
            shortest: size.shortest,
            avg: 0.0,
        });
        self.loops[nl.idx()].record();
        self.live.push(nl);
        self.loops[lp.idx()].orient.set(0);
        let got = self.claim_loop(small, nl);
        debug_assert_eq!(got, small_len, "split sizes miscounted");
        self.loops[lp.idx()].head = big;
        self.set_loop_len(lp, total - got);
    }

    /// After an edit that joined loops `keep` and `other` through entry `any`: relabel.
    pub fn resolve_merge(&mut self, keep: LoopId, other: LoopId, new_total: usize) {
        // Relabel the smaller loop into the larger one.
        let (small, big) = if self.loops[keep.idx()].len <= self.loops[other.idx()].len {
            (keep, other)
        } else {
            (other, keep)
        };
        let start = self.loops[small.idx()].head;
        let start = if self.alive(start) {
            start
        } else {
            self.loops[big.idx()].head
        };
        let s = self.loops[small.idx()].clone();
        {
            let mut e = start;
            let mut guard = 0;
            loop {
                self.entries.v[e.idx()].lp = big;
                e = self.next(e);
                guard += 1;
                if e == start || guard > new_total {
                    break;
                }
            }
        }
        let b = &mut self.loops[big.idx()];
        b.size_sum += s.size_sum;
        b.size_count += s.size_count;
        b.record();
        b.head = start;
        b.orient.set(0);
        b.area2 += s.area2;
        b.area_abs += s.area_abs;
        b.area_err += s.area_err + ROUNDING * b.area2.abs();
        b.extent = b.extent.union(s.extent);
        b.shortest = b.shortest.min(s.shortest);
        self.set_loop_len(big, new_total);
        self.bury(small);
        let sm = &mut self.loops[small.idx()];
        (sm.area2, sm.area_abs, sm.area_err) = (0.0, 0.0, 0.0);
        self.set_loop_len(small, 0);
    }

    /// Record a loop's length (the one place lengths change, so the odd set stays right).
    pub fn set_loop_len(&mut self, lp: LoopId, len: usize) {
        self.loops[lp.idx()].len = len;
        if len % 2 == 1 && self.loops[lp.idx()].alive {
            self.odd.insert(lp);
        } else {
            self.odd.remove(&lp);
        }
    }

    /// Live loops of odd length.
    pub fn odd_loops(&self) -> impl Iterator<Item = LoopId> + '_ {
        self.odd.iter().copied()
    }

    /// Whether [`Front::odd_holes_inside`] has any hole to look at besides `lp`.
    pub fn has_odd_holes_besides(&self, mesh: &Mesh, lp: LoopId) -> bool {
        self.odd
            .iter()
            .any(|&o| o != lp && self.loop_sign(mesh, o) < 0)
    }

    /// Signed area enclosed by a loop (positive: the loop bounds a region from outside).
    pub fn loop_area(&self, mesh: &Mesh, lp: LoopId) -> f64 {
        let pts: Vec<Point> = self
            .loop_entries(lp)
            .iter()
            .map(|&e| mesh.pos(self.node(e)))
            .collect();
        crate::geom::signed_area(&pts)
    }

    /// Parity bookkeeping for a split of loop `lp` that leaves `part` (the counter-clockwise
    /// polygon of one of the two new loops) on one side: the number of odd-length hole loops
    /// inside `part`. The new loop's face is even when its length plus this is even.
    pub fn odd_holes_inside(&self, mesh: &Mesh, lp: LoopId, part: &[Point]) -> usize {
        self.odd_hole_points(mesh, lp)
            .filter(|&p| crate::geom::point_in_polygon(p, part))
            .count()
    }

    /// One point of each odd-length hole loop but `lp`, to locate the hole by.
    pub fn odd_hole_points<'a>(
        &'a self,
        mesh: &'a Mesh,
        lp: LoopId,
    ) -> impl Iterator<Item = Point> + 'a {
        self.odd.iter().filter_map(move |&o| {
            if o == lp || self.loop_sign(mesh, o) >= 0 {
                return None;
            }
            // A node the hole loop shares with another loop (a pinch) may be a corner of
            // the part tested itself; any node of the hole's own lies strictly inside or
            // outside.
            let head = self.loops[o.idx()].head;
            let mut e = head;
            while self.entries_at(self.node(e)) > 1 {
                e = self.next(e);
                if e == head {
                    break;
                }
            }
            Some(mesh.pos(self.node(e)))
        })
    }

    /// [`point_in_polygon`](crate::geom::point_in_polygon) of `p` and the polygon of loop
    /// `lp`, from the grid: only the edges filed in the cells right of `p` on its row can
    /// cross the ray the test casts, and each is tested exactly as there.
    pub fn point_in_loop(&mut self, mesh: &Mesh, lp: LoopId, p: Point) -> bool {
        let n = self.entries.v.len();
        let far = Point::new(f64::INFINITY, p.y);
        let (grid, entries) = (&mut self.grid, &self.entries);
        let mut inside = false;
        grid.any_in_box(p, far, n, |e| {
            if entries.v[e.idx()].lp == lp {
                let (u, v) = entries.edge_nodes(e);
                inside ^= crate::geom::ray_crosses(p, mesh.pos(u), mesh.pos(v));
            }
            false
        });
        inside
    }

    /// Sign of a loop's area (cached). The running area decides unless it is within its
    /// rounding bound of zero; then the loop is walked.
    pub fn loop_sign(&self, mesh: &Mesh, lp: LoopId) -> i8 {
        let info = &self.loops[lp.idx()];
        let c = &info.orient;
        if c.get() == 0 {
            let walk_bound = info.len as f64 * ROUNDING * info.area_abs;
            let a = if info.area2.abs() > 2.0 * (self.area2_bound(lp) + walk_bound) {
                info.area2
            } else {
                self.loop_area(mesh, lp)
            };
            c.set(if a > 0.0 {
                1
            } else if a < 0.0 {
                -1
            } else {
                2
            });
        }
        match c.get() {
            2 => 0,
            v => v,
        }
    }

    /// Bound on the error of [`Front::loop_area2`] against the exact doubled area of the
    /// loop's current polygon: the rounding of the running sum plus that of every term.
    pub fn area2_bound(&self, lp: LoopId) -> f64 {
        let info = &self.loops[lp.idx()];
        info.area_err + 3.0 * ROUNDING * info.area_abs
    }

    /// Whether the polygon of the `k` entries `a → … → b` (forward on their loop, closed by
    /// the chord `b → a`) has positive area, from the loop's running area minus the other
    /// side's (walked: call it when that side is the shorter). `None` when the difference is
    /// within the bound of its own error plus that of summing the polygon's terms in
    /// order, so that a `Some` is the sign [`geom::signed_area`](crate::geom::signed_area)
    /// of the polygon gives.
    pub fn path_positive_by_rest(
        &self,
        mesh: &Mesh,
        a: EntryId,
        b: EntryId,
        k: usize,
    ) -> Option<bool> {
        let lp = self.loop_of(a);
        let info = &self.loops[lp.idx()];
        let m = info.len + 2 - k;
        let (rest, rest_abs) = self.path_area2(mesh, b, a);
        let mine = info.area2 - rest;
        let (pa, pb) = (mesh.pos(self.node(a)), mesh.pos(self.node(b)));
        let chord_abs = (pa.x * pb.y).abs() + (pa.y * pb.x).abs();
        let bound = self.area2_bound(lp)
            + (m + 2) as f64 * ROUNDING * rest_abs
            + (k + 3) as f64 * ROUNDING * (info.area_abs + chord_abs);
        (mine.abs() > 2.0 * bound).then_some(mine > 0.0)
    }

    /// The doubled signed area of the polygon `a → … → b` (forward on their loop, closed by
    /// the chord `b → a`) from the filed terms, walked, and the magnitude sum of its terms.
    fn path_area2(&self, mesh: &Mesh, a: EntryId, b: EntryId) -> (f64, f64) {
        let (pa, pb) = (mesh.pos(self.node(a)), mesh.pos(self.node(b)));
        let mut s = pb.cross(pa);
        let mut abs = (pb.x * pa.y).abs() + (pb.y * pa.x).abs();
        let mut e = a;
        while e != b {
            let x = &self.entries.v[e.idx()];
            s += x.cross;
            abs += x.cross_abs;
            e = x.next;
        }
        (s, abs)
    }

    /// Mesh nodes of the entries from `a` forward to `b` inclusive.
    pub fn path_nodes(&self, a: EntryId, b: EntryId) -> Vec<NodeId> {
        let mut out = vec![self.node(a)];
        let mut e = a;
        while e != b {
            e = self.next(e);
            out.push(self.node(e));
        }
        out
    }

    /// Positions of the entries from `a` forward to `b` inclusive.
    pub fn path_points(&self, mesh: &Mesh, a: EntryId, b: EntryId) -> Vec<Point> {
        let mut out = vec![mesh.pos(self.node(a))];
        let mut e = a;
        while e != b {
            e = self.next(e);
            out.push(mesh.pos(self.node(e)));
        }
        out
    }
    pub fn set_head(&mut self, lp: LoopId, e: EntryId) {
        self.loops[lp.idx()].head = e;
    }
    /// Give loop `lp` the nodes `nodes` (a simple cycle, in front order) in place of its
    /// entries, all in row `row`: the front of a region whose elements were taken back.
    pub fn replace_loop(&mut self, mesh: &Mesh, lp: LoopId, nodes: &[NodeId], row: u32) {
        for e in self.loop_entries(lp) {
            self.kill(e);
        }
        let info = &mut self.loops[lp.idx()];
        (info.area2, info.area_abs, info.area_err) = (0.0, 0.0, 0.0);
        info.orient.set(0);
        let ents: Vec<EntryId> = nodes.iter().map(|&n| self.new_entry(n, lp, row)).collect();
        let ring: Vec<EntryId> = ents.iter().chain(ents.first()).copied().collect();
        self.link_chain(mesh, &ring);
        self.loops[lp.idx()].head = ents[0];
        self.set_loop_len(lp, ents.len());
    }

    pub fn retire_loop(&mut self, lp: LoopId) {
        for e in self.loop_entries(lp) {
            self.kill(e);
        }
        self.bury(lp);
        self.set_loop_len(lp, 0);
    }

    /// Check the front's invariants: linked loops of the recorded length, even, every
    /// entry in the loop it claims, and no two front edges crossing (exact test). O(n·k).
    pub fn sanity_check(&mut self, mesh: &Mesh) -> Result<(), String> {
        let ids: Vec<LoopId> = self.loop_ids().collect();
        let alive = (0..self.loops.len() as u32)
            .map(LoopId)
            .filter(|l| self.loops[l.idx()].alive);
        if !ids.iter().copied().eq(alive) {
            return Err(format!(
                "the live-loop list {:?} is not the set of live loops",
                self.live
            ));
        }
        for &l in &ids {
            let info = self.loops[l.idx()].clone();
            let mut e = info.head;
            for _ in 0..info.len {
                if !self.alive(e) || self.loop_of(e) != l {
                    return Err(format!(
                        "entry {} in loop {} is dead or mislabelled",
                        e.0, l.0
                    ));
                }
                if self.prev(self.next(e)) != e {
                    return Err(format!("entry {} has a broken link", e.0));
                }
                if self.entries.v[e.idx()].end
                    != (NodeClass::of_entry(self, mesh, e) == NodeClass::End)
                {
                    return Err(format!("entry {} has a stale end-node class", e.0));
                }
                let (u, v) = self.entries.edge_nodes(e);
                if self.entries.v[e.idx()].cells != self.grid.range_of(mesh.pos(u), mesh.pos(v)) {
                    return Err(format!(
                        "front edge {}-{} is filed in the grid cells of an old position",
                        u.0, v.0
                    ));
                }
                e = self.next(e);
            }
            if e != info.head {
                return Err(format!(
                    "front loop {} does not close after {} entries",
                    l.0, info.len
                ));
            }
            let walked = 2.0 * self.loop_area(mesh, l);
            let tol = self.area2_bound(l) + (info.len + 1) as f64 * ROUNDING * info.area_abs;
            if (walked - info.area2).abs() > tol {
                return Err(format!(
                    "front loop {}: running doubled area {} but {} walked (bound {tol})",
                    l.0, info.area2, walked
                ));
            }
        }
        if self.odd.len() % 2 != 0 {
            return Err(format!(
                "an odd number of loops have odd length: {:?}",
                self.odd
            ));
        }
        // Every dead slot waits for reuse exactly once, and no live one does: a slot handed out
        // twice would make two entries one.
        let mut waiting = vec![0u8; self.entries.v.len()];
        for &e in self.free.iter().chain(&self.dying) {
            waiting[e.idx()] = waiting[e.idx()].saturating_add(1);
        }
        if let Some(i) =
            (0..waiting.len()).find(|&i| waiting[i] != u8::from(!self.entries.v[i].alive))
        {
            return Err(format!(
                "entry slot {i} ({}) is waiting for reuse {} times",
                if self.entries.v[i].alive {
                    "live"
                } else {
                    "dead"
                },
                waiting[i]
            ));
        }
        // The bounds of the shortcut in `crate::pave`'s pause test hold.
        if let Some(x) = self.entries.v.iter().find(|x| {
            let info = &self.loops[x.lp.idx()];
            x.alive && (x.len < info.shortest || info.extent.union(x.cells) != info.extent)
        }) {
            return Err(format!(
                "node {} of loop {} (edge length {}) lies outside its extent {:?} or below its shortest edge {}",
                x.node.0,
                x.lp.0,
                x.len,
                self.loops[x.lp.idx()].extent,
                self.loops[x.lp.idx()].shortest
            ));
        }
        // Every face (a counter-clockwise loop and the clockwise loops inside it) is even.
        if !self.odd.is_empty() {
            for &l in &ids {
                if self.loop_sign(mesh, l) <= 0 {
                    continue;
                }
                let pts: Vec<Point> = self
                    .loop_entries(l)
                    .iter()
                    .map(|&e| mesh.pos(self.node(e)))
                    .collect();
                let mut parity = self.loop_len(l) % 2;
                for &o in &self.odd {
                    if o != l && self.loop_sign(mesh, o) < 0 {
                        // An edge's midpoint, not a node: the loops may touch at a node.
                        let (u, v) = self.entries.edge_nodes(self.loops[o.idx()].head);
                        let p = (mesh.pos(u) + mesh.pos(v)) * 0.5;
                        if crate::geom::point_in_polygon(p, &pts) {
                            parity ^= 1;
                        }
                    }
                }
                if parity != 0 {
                    return Err(format!(
                        "face of loop {} ({} edges) has odd parity; odd loops {:?}",
                        l.0,
                        self.loop_len(l),
                        self.odd
                    ));
                }
            }
        }
        // Crossings: every live edge against the grid.
        let live: Vec<EntryId> = (0..self.entries.v.len() as u32)
            .map(EntryId)
            .filter(|&e| self.alive(e))
            .collect();
        self.check_no_fold(mesh, &live)?;
        for e in live {
            let (u, v) = self.entries.edge_nodes(e);
            if crate::intersect::segment_hits_front(
                self,
                mesh,
                (mesh.pos(u), Some(u)),
                (mesh.pos(v), Some(v)),
            ) {
                return Err(format!(
                    "front edge {}-{} at ({}, {}) crosses another front edge",
                    u.0,
                    v.0,
                    mesh.pos(u).x,
                    mesh.pos(u).y
                ));
            }
        }
        Ok(())
    }
}

impl Front {
    /// No front folds over its own elements. Around a front node the front's angles through
    /// the unmeshed region and its elements' angles add up to 360° (an interior node) or to
    /// the boundary's angle (a boundary node, less); a front that has folded back over
    /// elements at the node adds another 360° (the case where the original paving's angles
    /// go negative). Nodes at a quad that is not strictly convex (a lenient closure's,
    /// reported by the convexity check) are left out: their angles mean nothing.
    fn check_no_fold(&self, mesh: &Mesh, live: &[EntryId]) -> Result<(), String> {
        let mut at: Vec<(NodeId, f64)> = live
            .iter()
            .map(|&e| {
                let x = &self.entries.v[e.idx()];
                let a = mesh.pos(self.entries.v[x.prev.idx()].node);
                let c = mesh.pos(self.entries.v[x.next.idx()].node);
                (x.node, interior_angle(a, mesh.pos(x.node), c))
            })
            .collect();
        at.sort_by_key(|&(n, _)| n);
        for run in at.chunk_by(|a, b| a.0 == b.0) {
            let n = run[0].0;
            let mut total: f64 = run.iter().map(|&(_, a)| a).sum();
            for &q in mesh.quads_of(n) {
                let p = mesh.quad_points(q);
                if !crate::geom::is_strictly_convex(&p) {
                    total = f64::NAN;
                    break;
                }
                let k = mesh.quad(q).iter().position(|&m| m == n).unwrap_or(0);
                total += interior_angle(p[(k + 3) % 4], p[k], p[(k + 1) % 4]);
            }
            if total > std::f64::consts::TAU + 1e-6 {
                let p = mesh.pos(n);
                return Err(format!(
                    "the front folds over the elements at node {} ({}, {}): angles around it add up to {:.3}°",
                    n.0,
                    p.x,
                    p.y,
                    total.to_degrees()
                ));
            }
        }
        Ok(())
    }
}

/// Relative rounding of one floating-point operation (half an ulp), for error bounds.
pub const ROUNDING: f64 = f64::EPSILON * 0.5;

/// Position helper used by the generators.
#[inline]
pub fn pos(front: &Front, mesh: &Mesh, e: EntryId) -> Point {
    mesh.pos(front.node(e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The live-loop list, which `loop_ids` sorts, is checked against the loops' own flags:
    /// a loop buried without leaving the list, or alive without being on it, is reported.
    #[test]
    fn the_live_loop_list_is_checked_against_the_loops() {
        let p = Point::new;
        let outer = vec![p(0., 0.), p(4., 0.), p(4., 4.), p(0., 4.)];
        let hole = vec![p(1., 1.), p(1., 2.), p(2., 2.), p(2., 1.)];
        let d = crate::Domain::from_loops("holed", vec![outer, hole]);
        let mesh = Mesh::from_domain(&d);
        let fresh = || Front::from_boundary(&mesh, &[4, 4]);
        let mut front = fresh();
        assert_eq!(front.loop_ids().collect::<Vec<_>>(), [LoopId(0), LoopId(1)]);
        assert_eq!(front.sanity_check(&mesh), Ok(()));
        // The live list is in no order; loop_ids still gives id order.
        front.live.reverse();
        assert_eq!(front.loop_ids().collect::<Vec<_>>(), [LoopId(0), LoopId(1)]);
        assert_eq!(front.sanity_check(&mesh), Ok(()));
        front.live.pop();
        assert!(front
            .sanity_check(&mesh)
            .unwrap_err()
            .contains("live-loop list"));
        let mut front = fresh();
        front.loops[1].alive = false;
        assert!(front
            .sanity_check(&mesh)
            .unwrap_err()
            .contains("live-loop list"));
    }

    /// A front that folds over elements at a node is reported: the unit square's corner
    /// (0, 0) keeps its 90° front angle while three quads of 100° each at it overlap the
    /// region (390° around the node). Two such quads (290°) are not a fold.
    #[test]
    fn a_front_folded_over_its_elements_is_reported() {
        let p = Point::new;
        let square = vec![p(0., 0.), p(1., 0.), p(1., 1.), p(0., 1.)];
        let fan = |count: usize| {
            let d = crate::Domain::from_loops("square", vec![square.clone()]);
            let mut mesh = Mesh::from_domain(&d);
            let mut front = Front::from_boundary(&mesh, &[4]);
            let b = front.node(EntryId(0));
            assert_eq!(mesh.pos(b), p(0., 0.));
            // Quads at b from 100° to 200°, 200° to 300°, ...: outside the square.
            let ray = |deg: f64, r: f64| {
                let t = deg.to_radians();
                p(r * t.cos(), r * t.sin())
            };
            for k in 0..count {
                let a0 = 100.0 + 100.0 * k as f64;
                let ns = [ray(a0, 1.0), ray(a0 + 50.0, 1.2), ray(a0 + 100.0, 1.0)]
                    .map(|x| mesh.add_node(x));
                mesh.add_quad([b, ns[0], ns[1], ns[2]]);
            }
            front.sanity_check(&mesh)
        };
        assert_eq!(fan(2), Ok(()));
        let err = fan(3).unwrap_err();
        assert!(
            err.contains("folds over") && err.contains("390.000°"),
            "{err}"
        );
    }

    /// A front node that two loops share (a pinch) moves: the edges at it on both loops are
    /// re-filed in the grid, and both loops' running areas follow. The loops are two squares
    /// of edges 0.1 touching at the corner (4, 4); the pinch moves by more than a grid cell,
    /// and both loops keep their own sectors at it (each turns into a thin spike).
    #[test]
    fn moving_a_pinch_node_refiles_its_edges_on_every_loop() {
        let square = |x0: f64, y0: f64| {
            let t = |i: usize| 4.0 * i as f64 / 40.0;
            (0..40)
                .map(|i| Point::new(x0 + t(i), y0))
                .chain((0..40).map(|i| Point::new(x0 + 4.0, y0 + t(i))))
                .chain((0..40).map(|i| Point::new(x0 + 4.0 - t(i), y0 + 4.0)))
                .chain((0..40).map(|i| Point::new(x0, y0 + 4.0 - t(i))))
                .collect::<Vec<Point>>()
        };
        let mut d = crate::Domain::from_loops("pinch", vec![square(0.0, 0.0), square(4.0, 4.0)]);
        // Two regions side by side, both counter-clockwise (not an outer loop and a hole).
        d.loops[1].reverse();
        let mut mesh = Mesh::from_domain(&d);
        let lens: Vec<usize> = d.loops.iter().map(|l| l.len()).collect();
        let mut front = Front::from_boundary(&mesh, &lens);
        let corner = Point::new(4.0, 4.0);
        let at_corner: Vec<EntryId> = (0..front.entry_slots() as u32)
            .map(EntryId)
            .filter(|&e| mesh.pos(front.node(e)) == corner)
            .collect();
        assert_eq!(at_corner.len(), 2);
        assert_ne!(front.loop_of(at_corner[0]), front.loop_of(at_corner[1]));
        let pinch = mesh.add_node(corner);
        for &e in &at_corner {
            front.set_node(&mesh, e, pinch);
        }
        front.sanity_check(&mesh).unwrap();
        mesh.set_pos(pinch, Point::new(4.25, 3.8));
        front.refile_around(&mesh, at_corner[0]);
        front.sanity_check(&mesh).unwrap();
    }

    /// The slots of killed entries are taken by new ones only after [`Front::recycle`] (an
    /// edit may still read what it killed), with a stamp above the dead entry's (a queued
    /// priority of the dead entry stays stale), a fresh pause count and the next serial.
    #[test]
    fn dead_slots_are_reused_after_recycling_with_rising_stamps() {
        use crate::generate::{apply, best_candidate, GenParams};
        let d = crate::testing::shared_domain("pit");
        let mut mesh = Mesh::from_domain(&d);
        let lens: Vec<usize> = d.loops.iter().map(|l| l.len()).collect();
        let mut front = Front::from_boundary(&mesh, &lens);
        let mut touched = Vec::new();
        let mut dead = Vec::new();
        // Elements along the front until one kills entries.
        for e in (0..lens[0] as u32).map(EntryId) {
            if !front.alive(e) {
                continue;
            }
            let c = best_candidate(&mut front, &mesh, e, &GenParams::default(), || {
                f64::INFINITY
            });
            apply(&mut front, &mut mesh, &c.unwrap(), &mut touched);
            dead = (0..front.entry_slots() as u32)
                .map(EntryId)
                .filter(|&x| !front.alive(x))
                .map(|x| (x, front.stamp(x)))
                .collect();
            if !dead.is_empty() {
                break;
            }
        }
        assert!(!dead.is_empty(), "no element killed an entry");
        let lp = front.loop_of(*touched.iter().find(|&&x| front.alive(x)).unwrap());
        let slots = front.entry_slots();
        let fresh = front.new_entry(NodeId(0), lp, 1);
        assert_eq!((fresh.idx(), front.entry_slots()), (slots, slots + 1));
        front.add_pause(fresh);
        front.recycle();
        let reused = front.new_entry(NodeId(0), lp, 1);
        let &(_, stamp) = dead
            .iter()
            .find(|&&(x, _)| x == reused)
            .expect("a dead slot");
        assert_eq!(front.entry_slots(), slots + 1);
        assert!(front.alive(reused) && front.stamp(reused) > stamp);
        assert_eq!(front.serial(reused), front.serial(fresh) + 1);
        assert_eq!((front.pauses(fresh), front.pauses(reused)), (1, 0));
        // A slot waiting twice, or a live one waiting, is reported.
        front.kill(fresh);
        front.free.push(fresh);
        let err = front.sanity_check(&mesh).unwrap_err();
        assert!(err.contains("(dead) is waiting for reuse 2 times"), "{err}");
        front.free.pop();
        front.free.push(reused);
        let err = front.sanity_check(&mesh).unwrap_err();
        assert!(err.contains("(live) is waiting for reuse 1 times"), "{err}");
    }

    /// Every kind of edit the paving makes changes [`Front::edits`] (the driver skips a
    /// strict closure that failed on a front with the same count): an element, a new node
    /// moved and refiled, an entry pointed at another node, a loop retired.
    #[test]
    fn every_edit_changes_the_edit_count() {
        use crate::generate::{apply, best_candidate, GenParams};
        let d = crate::testing::shared_domain("pit");
        let mut mesh = Mesh::from_domain(&d);
        let lens: Vec<usize> = d.loops.iter().map(|l| l.len()).collect();
        let mut front = Front::from_boundary(&mesh, &lens);
        let mut last = front.edits();
        let mut changed = |front: &Front| std::mem::replace(&mut last, front.edits()) != last;
        let e = EntryId(0);
        let c = best_candidate(&mut front, &mesh, e, &GenParams::default(), || {
            f64::INFINITY
        });
        let mut touched = Vec::new();
        apply(&mut front, &mut mesh, &c.unwrap(), &mut touched);
        assert!(changed(&front), "element");
        let x = *touched
            .iter()
            .find(|&&x| !mesh.is_fixed(front.node(x)))
            .expect("a new node");
        let n = front.node(x);
        assert_eq!(front.entries_at(n), 1);
        mesh.set_pos(n, mesh.pos(n) + Point::new(1e-3, 0.0));
        front.refile_around(&mesh, x);
        assert!(changed(&front), "move");
        let twin = mesh.add_node(mesh.pos(n));
        front.set_node(&mesh, x, twin);
        assert!(changed(&front), "node");
        front.retire_loop(front.loop_of(x));
        assert!(changed(&front), "retired loop");
    }

    #[test]
    fn point_in_loop_from_the_grid_is_point_in_polygon() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/domains");
        for name in ["three_circles", "perforated", "complex"] {
            let d = crate::io::read_domain(&dir.join(format!("{name}.json"))).unwrap();
            let mesh = Mesh::from_domain(&d);
            let lens: Vec<usize> = d.loops.iter().map(|l| l.len()).collect();
            let mut front = Front::from_boundary(&mesh, &lens);
            let bb = BBox::of(d.boundary_points());
            // A lattice over the box, and every boundary node (rays through nodes).
            let mut probes: Vec<Point> = (0..=40)
                .flat_map(|i| (0..=40).map(move |j| (i, j)))
                .map(|(i, j)| {
                    Point::new(
                        bb.min.x + bb.width() * i as f64 / 40.0,
                        bb.min.y + bb.height() * j as f64 / 40.0,
                    )
                })
                .collect();
            probes.extend(d.boundary_points());
            let loops: Vec<LoopId> = front.loop_ids().collect();
            for lp in loops {
                let poly: Vec<Point> = front
                    .loop_entries(lp)
                    .iter()
                    .map(|&e| mesh.pos(front.node(e)))
                    .collect();
                for &p in &probes {
                    assert_eq!(
                        front.point_in_loop(&mesh, lp, p),
                        crate::geom::point_in_polygon(p, &poly),
                        "{name}: loop {} at {p:?}",
                        lp.0
                    );
                }
            }
        }
    }
}
