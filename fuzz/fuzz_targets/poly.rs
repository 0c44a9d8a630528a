//! Triangle `.poly` (PSLG): parse, then validate.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = common::text(data);
    common::check_parse(&text, quadpave::io::poly::parse(&text, "fuzz.poly"));
});
