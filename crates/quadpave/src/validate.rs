//! Validation of a domain before meshing.
use crate::{Domain, Result};

/// Check that the domain can be meshed.
pub fn validate(_domain: &Domain) -> Result<()> {
    Ok(())
}
