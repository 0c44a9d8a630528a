//! Gmsh MSH writer (4.1 and 2.2 ASCII).
use crate::QuadMesh;

/// MSH format version.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Version {
    V41,
    V22,
}

pub fn write(_mesh: &QuadMesh, _version: Version) -> String {
    String::new()
}
