//! The mesh model.
//!
//! [`Mesh`] is the working mesh the paver, the clean-up and the smoother edit: stable `u32`
//! ids, tombstones for deleted nodes and quads, node → quad adjacency. Nodes
//! `0..n_fixed` are the domain's boundary nodes in loop order and never move.
//! [`Mesh::compact`] turns it into a plain-array [`QuadMesh`], which is what users, writers
//! and the quality report see.

use crate::domain::{Domain, TagId};
use crate::geom::{orient, signed_area, Point};

/// Node handle.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);
/// Quad handle.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct QuadId(pub u32);

impl NodeId {
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}
impl QuadId {
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

const DEAD: u32 = u32::MAX;

/// Working mesh with adjacency and tombstones.
#[derive(Clone, Debug)]
pub struct Mesh {
    pos: Vec<Point>,
    node_alive: Vec<bool>,
    node_quads: Vec<Vec<QuadId>>,
    quads: Vec<[NodeId; 4]>,
    n_fixed: u32,
    /// For a boundary node: the next boundary node of its loop (domain on the left).
    boundary_next: Vec<NodeId>,
    /// Tag of the boundary edge starting at boundary node i.
    boundary_tags: Vec<TagId>,
    tag_names: Vec<String>,
    region: String,
    live_quads: usize,
}

impl Mesh {
    /// An empty mesh holding the domain's boundary nodes (ids in loop order).
    pub fn from_domain(domain: &Domain) -> Self {
        let n = domain.node_count();
        let mut pos = Vec::with_capacity(n * 4);
        let mut boundary_next = Vec::with_capacity(n);
        let mut boundary_tags = Vec::with_capacity(n);
        for l in &domain.loops {
            let base = pos.len() as u32;
            let m = l.len() as u32;
            for (i, p) in l.points.iter().enumerate() {
                pos.push(*p);
                boundary_next.push(NodeId(base + (i as u32 + 1) % m));
            }
            boundary_tags.extend_from_slice(&l.edge_tags);
        }
        Mesh {
            node_alive: vec![true; n],
            node_quads: vec![Vec::new(); n],
            pos,
            quads: Vec::new(),
            n_fixed: n as u32,
            boundary_next,
            boundary_tags,
            tag_names: domain.tags.clone(),
            region: domain.region.clone(),
            live_quads: 0,
        }
    }

    #[inline]
    pub fn pos(&self, n: NodeId) -> Point {
        self.pos[n.idx()]
    }
    /// Move a node. Boundary nodes never move.
    #[inline]
    pub fn set_pos(&mut self, n: NodeId, p: Point) {
        debug_assert!(!self.is_fixed(n), "boundary node {n:?} moved");
        self.pos[n.idx()] = p;
    }
    /// True for the domain's boundary nodes.
    #[inline]
    pub fn is_fixed(&self, n: NodeId) -> bool {
        n.0 < self.n_fixed
    }
    pub fn n_fixed(&self) -> usize {
        self.n_fixed as usize
    }
    /// Next boundary node along the loop (for a boundary node).
    #[inline]
    pub fn boundary_next(&self, n: NodeId) -> NodeId {
        self.boundary_next[n.idx()]
    }
    /// Whether `a → b` or `b → a` is an edge of the domain boundary.
    #[inline]
    pub fn is_boundary_edge(&self, a: NodeId, b: NodeId) -> bool {
        self.is_fixed(a)
            && self.is_fixed(b)
            && (self.boundary_next[a.idx()] == b || self.boundary_next[b.idx()] == a)
    }
    /// Number of node slots (live or dead).
    pub fn node_slots(&self) -> usize {
        self.pos.len()
    }
    /// Number of quad slots (live or dead).
    pub fn quad_slots(&self) -> usize {
        self.quads.len()
    }
    pub fn quad_count(&self) -> usize {
        self.live_quads
    }
    #[inline]
    pub fn node_alive(&self, n: NodeId) -> bool {
        self.node_alive[n.idx()]
    }
    #[inline]
    pub fn quad_alive(&self, q: QuadId) -> bool {
        self.quads[q.idx()][0].0 != DEAD
    }
    #[inline]
    pub fn quad(&self, q: QuadId) -> [NodeId; 4] {
        self.quads[q.idx()]
    }
    #[inline]
    pub fn quad_points(&self, q: QuadId) -> [Point; 4] {
        let [a, b, c, d] = self.quads[q.idx()];
        [self.pos(a), self.pos(b), self.pos(c), self.pos(d)]
    }
    /// Whether quad `q` is valid: strictly convex, decided exactly
    /// ([`crate::geom::is_strictly_convex`]).
    #[inline]
    pub fn quad_convex(&self, q: QuadId) -> bool {
        crate::geom::is_strictly_convex(&self.quad_points(q))
    }
    /// Quads using node `n`.
    #[inline]
    pub fn quads_of(&self, n: NodeId) -> &[QuadId] {
        &self.node_quads[n.idx()]
    }

    pub fn add_node(&mut self, p: Point) -> NodeId {
        let id = NodeId(self.pos.len() as u32);
        self.pos.push(p);
        self.node_alive.push(true);
        self.node_quads.push(Vec::new());
        id
    }

    /// Make room for `additional` more quads at node `n` (for a node about to get many).
    pub fn reserve_quads(&mut self, n: NodeId, additional: usize) {
        self.node_quads[n.idx()].reserve(additional);
    }

    /// Delete a node that no quad uses any more.
    pub fn remove_node(&mut self, n: NodeId) {
        debug_assert!(!self.is_fixed(n), "boundary node {n:?} removed");
        debug_assert!(self.node_quads[n.idx()].is_empty());
        self.node_alive[n.idx()] = false;
    }

    /// Add a quad given counter-clockwise.
    pub fn add_quad(&mut self, nodes: [NodeId; 4]) -> QuadId {
        let id = QuadId(self.quads.len() as u32);
        for n in nodes {
            debug_assert!(self.node_alive(n));
            self.node_quads[n.idx()].push(id);
        }
        self.quads.push(nodes);
        self.live_quads += 1;
        id
    }

    pub fn remove_quad(&mut self, q: QuadId) {
        let nodes = self.quads[q.idx()];
        debug_assert!(nodes[0].0 != DEAD);
        for n in nodes {
            let v = &mut self.node_quads[n.idx()];
            if let Some(i) = v.iter().position(|&x| x == q) {
                v.swap_remove(i);
            }
        }
        self.quads[q.idx()] = [NodeId(DEAD); 4];
        self.live_quads -= 1;
    }

    /// Bring back a removed quad under its old id (for undo logs: ids stay stable, also
    /// across [`Mesh::trim_dead_tail`]).
    pub fn restore_quad(&mut self, q: QuadId, nodes: [NodeId; 4]) {
        if self.quads.len() <= q.idx() {
            self.quads.resize(q.idx() + 1, [NodeId(DEAD); 4]);
        }
        debug_assert!(!self.quad_alive(q), "quad {q:?} is alive");
        for n in nodes {
            debug_assert!(self.node_alive(n));
            self.node_quads[n.idx()].push(q);
        }
        self.quads[q.idx()] = nodes;
        self.live_quads += 1;
    }

    /// Drop the removed quads and nodes at the end of the id ranges, so that adding and
    /// undoing the same edits again and again (a search) does not grow the mesh. Ids of live
    /// quads and nodes do not change.
    pub fn trim_dead_tail(&mut self) {
        while self.quads.last().is_some_and(|q| q[0].0 == DEAD) {
            self.quads.pop();
        }
        while self.pos.len() > self.n_fixed as usize
            && !self.node_alive[self.pos.len() - 1]
            && self.node_quads[self.pos.len() - 1].is_empty()
        {
            self.pos.pop();
            self.node_alive.pop();
            self.node_quads.pop();
        }
    }

    /// Replace the nodes of a quad in place (same id).
    pub fn replace_quad(&mut self, q: QuadId, nodes: [NodeId; 4]) {
        let old = self.quads[q.idx()];
        for n in old {
            let v = &mut self.node_quads[n.idx()];
            if let Some(i) = v.iter().position(|&x| x == q) {
                v.swap_remove(i);
            }
        }
        for n in nodes {
            self.node_quads[n.idx()].push(q);
        }
        self.quads[q.idx()] = nodes;
    }

    pub fn live_quads(&self) -> impl Iterator<Item = QuadId> + '_ {
        (0..self.quads.len() as u32)
            .map(QuadId)
            .filter(|&q| self.quad_alive(q))
    }
    pub fn live_nodes(&self) -> impl Iterator<Item = NodeId> + '_ {
        (0..self.pos.len() as u32)
            .map(NodeId)
            .filter(|&n| self.node_alive(n))
    }

    /// Quads that have `a-b` as an edge (either direction).
    pub fn edge_quads(&self, a: NodeId, b: NodeId) -> impl Iterator<Item = QuadId> + '_ {
        self.node_quads[a.idx()].iter().copied().filter(move |&q| {
            let n = self.quads[q.idx()];
            (0..4).any(|i| (n[i] == a && n[(i + 1) % 4] == b) || (n[i] == b && n[(i + 1) % 4] == a))
        })
    }

    /// Nodes joined to `n` by a mesh edge, each once, in no particular order.
    pub fn neighbors(&self, n: NodeId) -> Vec<NodeId> {
        let mut out: Vec<NodeId> = Vec::with_capacity(6);
        self.extend_neighbors(n, &mut out);
        out
    }

    /// Append [`Mesh::neighbors`] of `n` to `out` (in the same order), without a new vector.
    pub fn extend_neighbors(&self, n: NodeId, out: &mut Vec<NodeId>) {
        let from = out.len();
        for &q in &self.node_quads[n.idx()] {
            let qn = self.quads[q.idx()];
            let i = qn.iter().position(|&x| x == n).unwrap();
            for m in [qn[(i + 1) % 4], qn[(i + 3) % 4]] {
                if !out[from..].contains(&m) {
                    out.push(m);
                }
            }
        }
    }

    /// Number of edges at the node (for interior nodes, the number of quads around it).
    pub fn valence(&self, n: NodeId) -> usize {
        self.neighbors(n).len()
    }

    /// Drop tombstones and renumber: boundary nodes keep ids `0..n_fixed`, then interior
    /// nodes in id order; quads in id order.
    pub fn compact(&self) -> QuadMesh {
        let mut map = vec![u32::MAX; self.pos.len()];
        let mut points = Vec::with_capacity(self.pos.len());
        for (i, slot) in map.iter_mut().enumerate() {
            let used = i < self.n_fixed as usize || !self.node_quads[i].is_empty();
            if self.node_alive[i] && used {
                *slot = points.len() as u32;
                points.push(self.pos[i]);
            }
        }
        let quads = self
            .live_quads()
            .map(|q| self.quads[q.idx()].map(|n| map[n.idx()]))
            .collect();
        let nb = self.n_fixed as usize;
        QuadMesh {
            points,
            quads,
            boundary_edges: (0..nb)
                .map(|i| [i as u32, self.boundary_next[i].0])
                .collect(),
            boundary_tags: self.boundary_tags.clone(),
            tag_names: self.tag_names.clone(),
            region: self.region.clone(),
            n_boundary_nodes: nb,
        }
    }

    /// Check every invariant of a finished mesh against its domain (see [`check_mesh`]).
    pub fn sanity_check(&self, domain: &Domain) -> Result<(), MeshDefects> {
        self.compact().sanity_check(domain)
    }
}

/// A finished all-quad mesh as plain arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadMesh {
    /// Node coordinates; the first `n_boundary_nodes` are the domain's boundary nodes,
    /// exactly as given, in loop order.
    pub points: Vec<Point>,
    /// Quads as counter-clockwise node indices.
    pub quads: Vec<[u32; 4]>,
    /// Boundary edges, domain on the left.
    pub boundary_edges: Vec<[u32; 2]>,
    /// Tag of each boundary edge (index into `tag_names`).
    pub boundary_tags: Vec<TagId>,
    pub tag_names: Vec<String>,
    /// Name of the meshed region.
    pub region: String,
    pub n_boundary_nodes: usize,
}

impl QuadMesh {
    /// Check every invariant against the domain it was made for.
    pub fn sanity_check(&self, domain: &Domain) -> Result<(), MeshDefects> {
        check_mesh(&self.points, &self.quads, Some(domain))
    }
}

/// What [`check_mesh`] found wrong; empty means valid.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshDefects(pub Vec<String>);

impl std::fmt::Display for MeshDefects {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let shown = self.0.len().min(10);
        write!(
            f,
            "{} defect(s): {}",
            self.0.len(),
            self.0[..shown].join("; ")
        )?;
        if self.0.len() > shown {
            write!(f, "; ...")?;
        }
        Ok(())
    }
}
impl std::error::Error for MeshDefects {}

/// Edges of a quad mesh grouped by a node (compressed rows): `of(a)` lists, sorted, the other
/// node of every quad edge filed under `a`, repeated once per quad using it. Built in O(n)
/// without hashing; used by [`check_mesh`] and the quality report.
pub(crate) struct EdgeLists {
    start: Vec<usize>,
    to: Vec<u32>,
}

impl EdgeLists {
    /// Directed edges `a → b` (filed under `a`) or, with `undirected`, each edge filed under
    /// its smaller node. Quads for which `skip` is true are left out. Panics on a node index
    /// `>= n_points` in a quad not skipped.
    pub(crate) fn build(
        n_points: usize,
        quads: &[[u32; 4]],
        undirected: bool,
        skip: impl Fn(&[u32; 4]) -> bool,
    ) -> Self {
        let key = |a: u32, b: u32| {
            if undirected {
                (a.min(b), a.max(b))
            } else {
                (a, b)
            }
        };
        let mut start = vec![0usize; n_points + 1];
        for q in quads {
            if skip(q) {
                continue;
            }
            for i in 0..4 {
                start[key(q[i], q[(i + 1) % 4]).0 as usize + 1] += 1;
            }
        }
        for i in 0..n_points {
            start[i + 1] += start[i];
        }
        let mut fill = start[..n_points].to_vec();
        let mut to = vec![0u32; start[n_points]];
        for q in quads {
            if skip(q) {
                continue;
            }
            for i in 0..4 {
                let (a, b) = key(q[i], q[(i + 1) % 4]);
                let f = &mut fill[a as usize];
                to[*f] = b;
                *f += 1;
            }
        }
        for a in 0..n_points {
            sort_short(&mut to[start[a]..start[a + 1]]);
        }
        EdgeLists { start, to }
    }

    /// The sorted list filed under node `a` (empty for an index out of range).
    #[inline]
    pub(crate) fn of(&self, a: u32) -> &[u32] {
        let a = a as usize;
        if a + 1 >= self.start.len() {
            return &[];
        }
        &self.to[self.start[a]..self.start[a + 1]]
    }

    /// How many times `b` is filed under `a`.
    #[inline]
    pub(crate) fn count(&self, a: u32, b: u32) -> usize {
        let l = self.of(a);
        let lo = l.partition_point(|&x| x < b);
        l[lo..].iter().take_while(|&&x| x == b).count()
    }

    /// Call `f(a, b, multiplicity)` for every distinct filed pair, in order of `a` then `b`.
    pub(crate) fn for_each_run(&self, mut f: impl FnMut(u32, u32, usize)) {
        for a in 0..self.start.len().saturating_sub(1) {
            let l = &self.to[self.start[a]..self.start[a + 1]];
            let mut i = 0;
            while i < l.len() {
                let mut j = i + 1;
                while j < l.len() && l[j] == l[i] {
                    j += 1;
                }
                f(a as u32, l[i], j - i);
                i = j;
            }
        }
    }
}

/// Sort a node's edge list: an insertion sort in place for the few entries a node files
/// (two to five), the library's sort beyond (a call per node was a third of the lists' cost).
#[inline]
fn sort_short(l: &mut [u32]) {
    if l.len() > 8 {
        l.sort_unstable();
        return;
    }
    for i in 1..l.len() {
        let x = l[i];
        let mut j = i;
        while j > 0 && l[j - 1] > x {
            l[j] = l[j - 1];
            j -= 1;
        }
        l[j] = x;
    }
}

/// Quads per parallel task: below a few such chunks the work stays on the calling thread.
pub(crate) const PAR_CHUNK: usize = 4096;

/// Signed area of a quad from its first corner (as [`crate::BoundaryLoop::signed_area`]),
/// so that the mesh and domain areas compare far from the origin too.
fn local_area(p: [Point; 4]) -> f64 {
    signed_area(&p.map(|x| x - p[0]))
}

/// Independent validity check of a quad mesh:
/// - every quad strictly convex and counter-clockwise (positive Jacobian at all four
///   corners, decided with exact predicates);
/// - conforming: every edge used by at most two quads, in opposite directions; an edge used
///   once must be a domain boundary edge in the domain's direction, and every domain
///   boundary edge is used exactly once;
/// - the first nodes are the domain's boundary nodes, bit for bit;
/// - the quads' total area equals the domain area (relative 1e-9).
///
/// The per-quad geometry runs on the rayon pool for large meshes; the result (the sorted
/// defect list, the area sum taken in quad order) does not depend on the thread count.
pub fn check_mesh(
    points: &[Point],
    quads: &[[u32; 4]],
    domain: Option<&Domain>,
) -> Result<(), MeshDefects> {
    use rayon::prelude::*;
    let mut defects = Vec::new();
    let np = points.len() as u32;
    let out_of_range = |q: &[u32; 4]| q.iter().any(|&n| n >= np);
    // Per quad: its signed area and the first corner that is not strictly convex (4: none).
    let geometry = |q: &[u32; 4]| -> (f64, u8) {
        if out_of_range(q) {
            return (0.0, 4);
        }
        let p = q.map(|n| points[n as usize]);
        let bad = (0..4)
            .find(|&i| orient(p[(i + 3) % 4], p[i], p[(i + 1) % 4]) <= 0.0)
            .unwrap_or(4) as u8;
        (local_area(p), bad)
    };
    let (geo, edges): (Vec<(f64, u8)>, EdgeLists) = if quads.len() >= 2 * PAR_CHUNK {
        rayon::join(
            || {
                quads
                    .par_iter()
                    .with_min_len(PAR_CHUNK)
                    .map(geometry)
                    .collect()
            },
            || EdgeLists::build(points.len(), quads, false, out_of_range),
        )
    } else {
        (
            quads.iter().map(geometry).collect(),
            EdgeLists::build(points.len(), quads, false, out_of_range),
        )
    };
    let mut area = 0.0;
    for (qi, (q, &(a, bad))) in quads.iter().zip(&geo).enumerate() {
        if out_of_range(q) {
            defects.push(format!("quad {qi} uses a node index out of range"));
            continue;
        }
        if bad < 4 {
            let i = bad as usize;
            let p = points[q[i] as usize];
            defects.push(format!(
                "quad {qi} is inverted or not convex at node {} ({}, {})",
                q[i], p.x, p.y
            ));
        }
        area += a;
        for i in 0..4 {
            if q[i] == q[(i + 1) % 4] {
                defects.push(format!("quad {qi} repeats node {}", q[i]));
            }
        }
    }
    // Domain boundary edges: start node -> next node of its loop (ids 0..n_boundary).
    let mut boundary_next: Vec<u32> = Vec::new();
    if let Some(d) = domain {
        let mut base = 0u32;
        for (li, l) in d.loops.iter().enumerate() {
            let m = l.len() as u32;
            for (i, p) in l.points.iter().enumerate() {
                let id = base + i as u32;
                if id >= np || points[id as usize] != *p {
                    defects.push(format!(
                        "boundary node {i} of loop {li} ({}, {}) is not kept as node {id}",
                        p.x, p.y
                    ));
                }
                boundary_next.push(base + (i as u32 + 1) % m);
            }
            base += m;
        }
        for (a, &b) in boundary_next.iter().enumerate() {
            if edges.count(a as u32, b) != 1 {
                defects.push(format!(
                    "boundary edge {a}-{b} is not used by exactly one quad"
                ));
            }
        }
        let want = d.area();
        if (area - want).abs() > 1e-9 * want.abs().max(1e-300) {
            defects.push(format!("mesh area {area} differs from domain area {want}"));
        }
    }
    let is_boundary = |a: u32, b: u32| boundary_next.get(a as usize) == Some(&b);
    edges.for_each_run(|a, b, c| {
        if c > 1 {
            defects.push(format!(
                "edge {a}-{b} is used {c} times in the same direction"
            ));
        }
        let twin = edges.count(b, a) > 0;
        if !twin && domain.is_some() && !is_boundary(a, b) {
            defects.push(format!(
                "edge {a}-{b} has a quad on one side only but is not a domain boundary edge"
            ));
        }
    });
    defects.truncate(1000);
    if defects.is_empty() {
        Ok(())
    } else {
        defects.sort();
        Err(MeshDefects(defects))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_square_domain() -> Domain {
        Domain::from_loops(
            "sq",
            vec![vec![
                Point::new(0.0, 0.0),
                Point::new(1.0, 0.0),
                Point::new(2.0, 0.0),
                Point::new(2.0, 1.0),
                Point::new(1.0, 1.0),
                Point::new(0.0, 1.0),
            ]],
        )
    }

    #[test]
    fn short_edge_lists_sort_as_the_library_sorts() {
        let mut rng = crate::testing::Rng::new(5);
        for len in 0..14 {
            for _ in 0..200 {
                let mut l: Vec<u32> = (0..len).map(|_| rng.below(6) as u32).collect();
                let mut want = l.clone();
                want.sort_unstable();
                sort_short(&mut l);
                assert_eq!(l, want);
            }
        }
    }

    #[test]
    fn two_quads_pass_and_defects_are_found() {
        let d = unit_square_domain();
        let mut m = Mesh::from_domain(&d);
        let n = |i| NodeId(i);
        let q0 = m.add_quad([n(0), n(1), n(4), n(5)]);
        m.add_quad([n(1), n(2), n(3), n(4)]);
        assert_eq!(m.sanity_check(&d), Ok(()));
        assert_eq!(m.valence(n(1)), 3);
        assert_eq!(m.edge_quads(n(1), n(4)).count(), 2);
        assert!(m.is_boundary_edge(n(0), n(1)));
        assert!(!m.is_boundary_edge(n(1), n(4)));

        // Remove a quad: boundary edges uncovered and area short.
        m.remove_quad(q0);
        let err = m.sanity_check(&d).unwrap_err();
        assert!(err.0.iter().any(|s| s.contains("area")), "{err}");
        assert!(err.0.iter().any(|s| s.contains("boundary edge")), "{err}");

        // Clockwise quad is reported as inverted.
        let mut m = Mesh::from_domain(&d);
        m.add_quad([n(0), n(5), n(4), n(1)]);
        m.add_quad([n(1), n(2), n(3), n(4)]);
        let err = m.sanity_check(&d).unwrap_err();
        assert!(err.0.iter().any(|s| s.contains("inverted")), "{err}");
    }

    /// The hash-map formulation `check_mesh` had before it was made linear: kept as the
    /// reference the fast version must agree with, defect for defect.
    fn reference_check(
        points: &[Point],
        quads: &[[u32; 4]],
        domain: Option<&Domain>,
    ) -> Result<(), MeshDefects> {
        use std::collections::HashMap;
        let mut defects = Vec::new();
        let np = points.len() as u32;
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        let mut area = 0.0;
        for (qi, q) in quads.iter().enumerate() {
            if q.iter().any(|&n| n >= np) {
                defects.push(format!("quad {qi} uses a node index out of range"));
                continue;
            }
            let p = q.map(|n| points[n as usize]);
            for i in 0..4 {
                if orient(p[(i + 3) % 4], p[i], p[(i + 1) % 4]) <= 0.0 {
                    defects.push(format!(
                        "quad {qi} is inverted or not convex at node {} ({}, {})",
                        q[i], p[i].x, p[i].y
                    ));
                    break;
                }
            }
            area += local_area(p);
            for i in 0..4 {
                let e = (q[i], q[(i + 1) % 4]);
                if e.0 == e.1 {
                    defects.push(format!("quad {qi} repeats node {}", e.0));
                }
                *edges.entry(e).or_insert(0) += 1;
            }
        }
        let mut boundary: HashMap<(u32, u32), ()> = HashMap::new();
        if let Some(d) = domain {
            let mut base = 0u32;
            for (li, l) in d.loops.iter().enumerate() {
                let m = l.len() as u32;
                for (i, p) in l.points.iter().enumerate() {
                    let id = base + i as u32;
                    if id >= np || points[id as usize] != *p {
                        defects.push(format!(
                            "boundary node {i} of loop {li} ({}, {}) is not kept as node {id}",
                            p.x, p.y
                        ));
                    }
                    boundary.insert((id, base + (i as u32 + 1) % m), ());
                }
                base += m;
            }
            for e in boundary.keys() {
                if edges.get(e).copied().unwrap_or(0) != 1 {
                    defects.push(format!(
                        "boundary edge {}-{} is not used by exactly one quad",
                        e.0, e.1
                    ));
                }
            }
            let want = d.area();
            if (area - want).abs() > 1e-9 * want.abs().max(1e-300) {
                defects.push(format!("mesh area {area} differs from domain area {want}"));
            }
        }
        for (&(a, b), &c) in &edges {
            if c > 1 {
                defects.push(format!(
                    "edge {a}-{b} is used {c} times in the same direction"
                ));
            }
            let twin = edges.contains_key(&(b, a));
            if !twin && domain.is_some() && !boundary.contains_key(&(a, b)) {
                defects.push(format!(
                    "edge {a}-{b} has a quad on one side only but is not a domain boundary edge"
                ));
            }
        }
        if defects.is_empty() {
            Ok(())
        } else {
            defects.sort();
            Err(MeshDefects(defects))
        }
    }

    /// A structured nx × ny grid on [0, nx] × [0, ny] and its domain (boundary first).
    fn grid_mesh(nx: u32, ny: u32) -> (Domain, Vec<Point>, Vec<[u32; 4]>) {
        let mut ring = Vec::new();
        for i in 0..nx {
            ring.push((i, 0));
        }
        for j in 0..ny {
            ring.push((nx, j));
        }
        for i in (1..=nx).rev() {
            ring.push((i, ny));
        }
        for j in (1..=ny).rev() {
            ring.push((0, j));
        }
        let mut id = vec![u32::MAX; ((nx + 1) * (ny + 1)) as usize];
        let at = |i: u32, j: u32| (j * (nx + 1) + i) as usize;
        let mut points = Vec::new();
        for &(i, j) in &ring {
            id[at(i, j)] = points.len() as u32;
            points.push(Point::new(i as f64, j as f64));
        }
        for j in 1..ny {
            for i in 1..nx {
                id[at(i, j)] = points.len() as u32;
                points.push(Point::new(i as f64, j as f64));
            }
        }
        let mut quads = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                quads.push([
                    id[at(i, j)],
                    id[at(i + 1, j)],
                    id[at(i + 1, j + 1)],
                    id[at(i, j + 1)],
                ]);
            }
        }
        let d = Domain::from_loops("grid", vec![points[..ring.len()].to_vec()]);
        (d, points, quads)
    }

    #[test]
    fn linear_check_agrees_with_the_hash_map_reference() {
        let (d, points, quads) = grid_mesh(7, 5);
        assert_eq!(check_mesh(&points, &quads, Some(&d)), Ok(()));
        let mut rng = crate::testing::Rng::new(0x2545_f491_4f6c_dd1d);
        let mut rnd = |n: usize| rng.below(n);
        let mut failing = 0;
        for round in 0..400 {
            let (mut pts, mut qs) = (points.clone(), quads.clone());
            for _ in 0..1 + round % 4 {
                match rnd(7) {
                    0 => {
                        qs.remove(rnd(qs.len()));
                    }
                    1 => {
                        let k = rnd(qs.len());
                        qs.push(qs[k]);
                    }
                    2 => {
                        let k = rnd(qs.len());
                        qs[k].reverse();
                    }
                    3 => {
                        let k = rnd(qs.len());
                        qs[k][rnd(4)] = rnd(pts.len()) as u32;
                    }
                    4 => {
                        let k = rnd(qs.len());
                        qs[k][rnd(4)] = pts.len() as u32 + 3;
                    }
                    5 => {
                        let k = rnd(pts.len());
                        pts[k].x += 0.25;
                    }
                    _ => {
                        let k = rnd(qs.len());
                        qs[k].rotate_left(1 + rnd(3));
                    }
                }
            }
            for dom in [Some(&d), None] {
                let got = check_mesh(&pts, &qs, dom);
                assert_eq!(got, reference_check(&pts, &qs, dom), "round {round}");
                failing += usize::from(got.is_err());
            }
        }
        assert!(
            failing > 300,
            "the corruptions must mostly be caught: {failing}"
        );
    }

    #[test]
    fn check_is_identical_on_one_and_two_threads() {
        // Large enough for the parallel path; one broken quad so there is output to compare.
        let (d, points, mut quads) = grid_mesh(150, 120);
        assert!(quads.len() >= 2 * PAR_CHUNK);
        quads[9000].reverse();
        quads[17000][2] = quads[17000][0];
        let run = |k: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .unwrap()
                .install(|| check_mesh(&points, &quads, Some(&d)))
        };
        let one = run(1);
        assert!(one.as_ref().is_err_and(|e| e.0.len() > 3), "{one:?}");
        assert_eq!(one, run(2));
        assert_eq!(one, reference_check(&points, &quads, Some(&d)));
    }

    #[test]
    fn compact_drops_dead_nodes_and_keeps_boundary_first() {
        let d = unit_square_domain();
        let mut m = Mesh::from_domain(&d);
        let extra = m.add_node(Point::new(5.0, 5.0));
        m.remove_node(extra);
        m.add_quad([NodeId(0), NodeId(1), NodeId(4), NodeId(5)]);
        m.add_quad([NodeId(1), NodeId(2), NodeId(3), NodeId(4)]);
        let qm = m.compact();
        assert_eq!(qm.points.len(), 6);
        assert_eq!(qm.n_boundary_nodes, 6);
        assert_eq!(qm.boundary_edges[5], [5, 0]);
        assert_eq!(qm.quads.len(), 2);
    }
}
