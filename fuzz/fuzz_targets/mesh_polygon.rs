//! The mesher on small arbitrary polygons (see `polygon.rs` for the decoding): `validate`,
//! then `quadpave::mesh` with a time-out. The result must be a mesh that passes the
//! independent `check_mesh`, or a typed error; never a panic, never a hang (libFuzzer's
//! `-timeout` catches a mesher that ignores its time-out).
#![no_main]

#[path = "polygon.rs"]
mod polygon;

use std::time::Duration;

use libfuzzer_sys::fuzz_target;
use quadpave::{mesh::check_mesh, Error, MeshOptions};

/// Time-out given to the mesher; run libFuzzer with `-timeout` well above it.
const MESH_TIMEOUT: Duration = Duration::from_secs(5);

fuzz_target!(|data: &[u8]| {
    let domain = polygon::decode(data);
    match quadpave::validate::validate(&domain) {
        Ok(()) => {}
        Err(Error::InvalidDomain(m)) => {
            assert!(m.contains("loop"), "an invalid domain's message names no loop: {m}");
            return;
        }
        Err(e) => panic!("validate returned {e:?}"),
    }
    let mut opts = MeshOptions::default();
    opts.timeout = Some(MESH_TIMEOUT);
    match quadpave::mesh(&domain, &opts) {
        Ok(m) => {
            if let Err(d) = check_mesh(&m.points, &m.quads, Some(&domain)) {
                panic!("quadpave::mesh returned an invalid mesh: {d}");
            }
        }
        // A valid domain must not be refused as invalid input.
        Err(e @ Error::InvalidDomain(_)) | Err(e @ Error::Parse { .. }) => {
            panic!("validate accepted the domain but mesh refused it: {e}")
        }
        // Internal (a mesher failure on valid input, reported to the lead) and Cancelled
        // (time-out) are typed errors: allowed here, counted by the soak.
        Err(_) => {}
    }
});
