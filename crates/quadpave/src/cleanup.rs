//! Step 7: topological clean-up.
use crate::Mesh;

/// Improve the topology of a finished mesh.
pub fn cleanup(_mesh: &mut Mesh) {}
