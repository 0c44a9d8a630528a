//! SVG picture of a mesh.
use crate::QuadMesh;

/// Options of the picture.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct SvgOptions {}

pub fn write(_mesh: &QuadMesh, _opts: &SvgOptions) -> String {
    String::new()
}
