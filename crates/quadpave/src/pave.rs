//! The paving driver (steps 2–6).
use crate::{Domain, Mesh, MeshOptions, Result};

/// Pave the domain with quads.
pub fn pave(domain: &Domain, _opts: &MeshOptions) -> Result<Mesh> {
    Err(crate::Error::Internal(format!("paving of '{}' is not implemented yet", domain.name)))
}
