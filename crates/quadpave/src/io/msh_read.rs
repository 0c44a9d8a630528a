//! Reading Gmsh `.msh` files (2.2 and 4.1 ASCII): 1D boundary meshes and quad meshes.
use crate::io::ReadMesh;
use crate::{Domain, Error, Result};

/// A domain from a 1D boundary mesh; physical names become tags.
pub fn read_boundary(_text: &str, file: &str) -> Result<Domain> {
    Err(Error::Internal(format!("{file}: not supported yet")))
}

/// The quads of a 2D mesh.
pub fn read_quads(_text: &str, file: &str) -> Result<ReadMesh> {
    Err(Error::Internal(format!("{file}: not supported yet")))
}
