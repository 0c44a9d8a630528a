//! Triangle `.poly` files (PSLG).
use crate::{Domain, Error, Result};

/// Parse a `.poly` file into a domain; segment markers become tags.
pub fn parse(_text: &str, file: &str) -> Result<Domain> {
    Err(Error::Internal(format!("{file}: not supported yet")))
}
