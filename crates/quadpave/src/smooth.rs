//! Step 8: smoothing.
use crate::Mesh;

/// Options of the smoother.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct SmoothOptions {}

/// Smooth all interior nodes.
pub fn smooth(_mesh: &mut Mesh, _opts: &SmoothOptions) {}
