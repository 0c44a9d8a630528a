//! VTK XML unstructured grid (`.vtu`): writer and quad reader.
use crate::io::ReadMesh;
use crate::{Error, QuadMesh, Result};

pub fn write(_mesh: &QuadMesh) -> String {
    String::new()
}

pub fn read_quads(_text: &str, file: &str) -> Result<ReadMesh> {
    Err(Error::Internal(format!("{file}: not supported yet")))
}
