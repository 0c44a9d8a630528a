//! `quadpave quality MESH`: the quality report ([`quadpave::quality::report`]) of a quad mesh
//! written by any mesher.

use std::path::Path;

use quadpave::quality::report;
use quadpave::{Error, Result};

/// `quadpave quality MESH [--json]`.
pub fn run(path: &Path, json: bool) -> Result<()> {
    let m = quadpave::io::read_quad_mesh(path)?;
    if m.quads.is_empty() {
        let others = if m.other_elements > 0 {
            format!(" (only {} other 2D elements)", m.other_elements)
        } else {
            String::new()
        };
        return Err(Error::InvalidDomain(format!(
            "{}: the file has no quadrilateral elements{others}",
            path.display()
        )));
    }
    if m.other_elements > 0 {
        eprintln!(
            "warning: {}: {} non-quad 2D elements skipped; the report covers the {} quads only",
            path.display(),
            m.other_elements,
            m.quads.len()
        );
    }
    let r = report(&m.points, &m.quads);
    if json {
        println!("{}", r.to_json());
    } else {
        print!("{}\n{r}", path.display());
    }
    Ok(())
}
