//! Gmsh `.msh` (2.2 and 4.1, ASCII): read as a 1D boundary mesh (then validate) and as a
//! quad mesh (for `quadpave quality`).
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use quadpave::io::msh_read;

fuzz_target!(|data: &[u8]| {
    let text = common::text(data);
    common::check_parse(&text, msh_read::read_boundary(&text, "fuzz.msh"));
    match msh_read::read_quads(&text, "fuzz.msh") {
        Ok(m) => {
            for q in &m.quads {
                for &v in q {
                    assert!((v as usize) < m.points.len(), "quad refers to a missing node");
                }
            }
        }
        Err(e) => common::check_error(&text, &e),
    }
});
