//! Census of the irregular configurations of a mesh: what the clean-up left and why.
//!
//! Interior nodes whose quad count is not 4 are grouped into clusters (connected through
//! mesh edges); a cluster is classified by its members (an isolated 3 or 5, a 3-5 pair, a
//! longer chain, ...) and by whether it touches the boundary. Boundary nodes whose quad
//! count differs from their ideal one (from the boundary angle, see [`super::Ctx`]) are
//! counted apart. Read it with `pave_domains --census`.

use super::{CleanupOptions, Ctx};
use crate::mesh::{Mesh, NodeId};

/// Counts of irregular configurations.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct Census {
    /// Interior nodes by quad count: 2 (doublets), 3, 5, 6 and more.
    pub doublets: usize,
    pub valence3: usize,
    pub valence5: usize,
    pub valence6_plus: usize,
    /// Clusters of one node: a lone 3-valent or 5-valent node.
    pub isolated3: usize,
    pub isolated5: usize,
    /// Clusters of two nodes: 3-5, 3-3, 5-5.
    pub pairs35: usize,
    pub pairs33: usize,
    pub pairs55: usize,
    /// Clusters of three or more nodes.
    pub chains: usize,
    /// Nodes in those larger clusters.
    pub chain_nodes: usize,
    /// Clusters with a node joined to a boundary node.
    pub near_boundary: usize,
    /// Boundary nodes with fewer / more quads than their angle asks for.
    pub boundary_under: usize,
    pub boundary_over: usize,
}

impl Census {
    pub fn of(mesh: &Mesh) -> Self {
        let ctx = Ctx::new(mesh, &CleanupOptions::default());
        let mut c = Census::default();
        let irregular = |n: NodeId| {
            mesh.node_alive(n)
                && !mesh.is_fixed(n)
                && !mesh.quads_of(n).is_empty()
                && mesh.quads_of(n).len() != 4
        };
        let mut seen = vec![false; mesh.node_slots()];
        for n in mesh.live_nodes() {
            let q = mesh.quads_of(n).len();
            if mesh.is_fixed(n) {
                let want = ctx.ideal[n.idx()] as usize;
                c.boundary_under += usize::from(q < want);
                c.boundary_over += usize::from(q > want);
                continue;
            }
            if !irregular(n) || seen[n.idx()] {
                continue;
            }
            // Flood the cluster.
            let mut stack = vec![n];
            let mut members = Vec::new();
            seen[n.idx()] = true;
            let mut touches = false;
            while let Some(m) = stack.pop() {
                members.push(mesh.quads_of(m).len());
                for t in mesh.neighbors(m) {
                    touches |= mesh.is_fixed(t);
                    if irregular(t) && !seen[t.idx()] {
                        seen[t.idx()] = true;
                        stack.push(t);
                    }
                }
            }
            members.sort_unstable();
            for &v in &members {
                match v {
                    2 => c.doublets += 1,
                    3 => c.valence3 += 1,
                    5 => c.valence5 += 1,
                    _ if v >= 6 => c.valence6_plus += 1,
                    _ => {}
                }
            }
            c.near_boundary += usize::from(touches);
            match members.as_slice() {
                [3] => c.isolated3 += 1,
                [5] => c.isolated5 += 1,
                [3, 5] => c.pairs35 += 1,
                [3, 3] => c.pairs33 += 1,
                [5, 5] => c.pairs55 += 1,
                [_] | [_, _] => {}
                m => {
                    c.chains += 1;
                    c.chain_nodes += m.len();
                }
            }
        }
        c
    }
}

impl std::fmt::Display for Census {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "interior valence 2/3/5/6+: {}/{}/{}/{}; clusters: lone 3 {}, lone 5 {}, 3-5 {}, 3-3 {}, \
             5-5 {}, chains {} ({} nodes), {} near the boundary; boundary nodes under/over ideal: {}/{}",
            self.doublets,
            self.valence3,
            self.valence5,
            self.valence6_plus,
            self.isolated3,
            self.isolated5,
            self.pairs35,
            self.pairs33,
            self.pairs55,
            self.chains,
            self.chain_nodes,
            self.near_boundary,
            self.boundary_under,
            self.boundary_over
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn census_of_a_grid_and_of_a_diamond() {
        let (mesh, _, _) = crate::smooth::test_meshes::grid(4, 4);
        assert_eq!(Census::of(&mesh), Census::default());
        // Two 3-valent nodes (n1, n2, joined) and two 5-valent ones: one cluster of four.
        let (mesh, _, _, _) = super::super::collapse::tests::diamond_mesh();
        let c = Census::of(&mesh);
        assert_eq!(
            (c.valence3, c.valence5, c.chains, c.chain_nodes),
            (2, 2, 1, 4)
        );
        // (1,2) is joined to the boundary node (0,2).
        assert_eq!(
            (c.boundary_under, c.boundary_over, c.near_boundary),
            (0, 0, 1),
            "{c}"
        );
    }
}
