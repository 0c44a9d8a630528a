//! Geometry files (TOML or JSON): loops of curves with sizing and tags.
use crate::{Domain, Error, Result};

/// Surface syntax of a geometry file.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Syntax {
    Toml,
    Json,
}

/// Parse and discretize a geometry file.
pub fn parse(_text: &str, _syntax: Syntax, file: &str) -> Result<Domain> {
    Err(Error::Internal(format!("{file}: geometry files are not supported yet")))
}
