//! JSON mesh writer.
use crate::QuadMesh;

pub fn write(_mesh: &QuadMesh) -> String {
    String::new()
}
