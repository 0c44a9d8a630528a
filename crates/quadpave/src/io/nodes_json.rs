//! Pre-discretized boundary nodes in JSON: `{"name","description","loops":[[[x,y],...],...]}`.
use crate::{Domain, Error, Result};

/// Whether a JSON text is a boundary-node file (loops of coordinate pairs).
pub fn looks_like_nodes(text: &str) -> bool {
    let Ok(v) = serde_json::from_str::<serde_json::Value>(text) else {
        return false;
    };
    v.get("loops")
        .and_then(|l| l.get(0))
        .and_then(|l| l.get(0))
        .map(|p| p.is_array())
        .unwrap_or(false)
}

/// Parse boundary nodes; they are kept exactly.
pub fn parse(_text: &str, file: &str) -> Result<Domain> {
    Err(Error::Internal(format!("{file}: not supported yet")))
}
