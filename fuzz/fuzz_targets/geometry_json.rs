//! Geometry file (Json syntax): parse and discretize arbitrary text, then validate.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use quadpave::io::geometry::{parse, Syntax};

fuzz_target!(|data: &[u8]| {
    let text = common::text(data);
    common::check_parse(&text, parse(&text, Syntax::Json, "fuzz.json"));
});
