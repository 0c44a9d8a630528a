//! The mesh model.
//!
//! [`Mesh`] is the working mesh the paver, the clean-up and the smoother edit: stable `u32`
//! ids, tombstones for deleted nodes and quads, node → quad adjacency. Nodes
//! `0..n_fixed` are the domain's boundary nodes in loop order and never move.
//! [`Mesh::compact`] turns it into a plain-array [`QuadMesh`], which is what users, writers
//! and the quality report see.

use std::collections::HashMap;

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
        for &q in &self.node_quads[n.idx()] {
            let qn = self.quads[q.idx()];
            let i = qn.iter().position(|&x| x == n).unwrap();
            for m in [qn[(i + 1) % 4], qn[(i + 3) % 4]] {
                if !out.contains(&m) {
                    out.push(m);
                }
            }
        }
        out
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
        for i in 0..self.pos.len() {
            let used = i < self.n_fixed as usize || !self.node_quads[i].is_empty();
            if self.node_alive[i] && used {
                map[i] = points.len() as u32;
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

/// Independent validity check of a quad mesh:
/// - every quad strictly convex and counter-clockwise (positive Jacobian at all four
///   corners, decided with exact predicates);
/// - conforming: every edge used by at most two quads, in opposite directions; an edge used
///   once must be a domain boundary edge in the domain's direction, and every domain
///   boundary edge is used exactly once;
/// - the first nodes are the domain's boundary nodes, bit for bit;
/// - the quads' total area equals the domain area (relative 1e-9).
pub fn check_mesh(
    points: &[Point],
    quads: &[[u32; 4]],
    domain: Option<&Domain>,
) -> Result<(), MeshDefects> {
    let mut defects = Vec::new();
    let np = points.len() as u32;
    let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(quads.len() * 4);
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
        area += signed_area(&p);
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
