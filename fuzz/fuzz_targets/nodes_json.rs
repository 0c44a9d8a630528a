//! Boundary-nodes JSON (`{"name", "loops": [[[x, y], ...], ...]}`): parse, then validate.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = common::text(data);
    // `looks_like_nodes` decides between this parser and the geometry one for `.json`.
    let _ = quadpave::io::nodes_json::looks_like_nodes(&text);
    common::check_parse(&text, quadpave::io::nodes_json::parse(&text, "fuzz.json"));
});
