//! Paving with the front invariants checked after every step (debug builds).
use quadpave::{io, MeshOptions};

fn domain(name: &str) -> quadpave::Domain {
    let p = format!(
        "{}/../../../shared/domains/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    io::read_domain(p.as_ref()).unwrap()
}

fn pave_checked(name: &str) {
    let d = domain(name);
    let mut o = MeshOptions::default();
    o.check_front = true;
    let m = quadpave::pave::pave(&d, &o).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(m.quad_count() > 0);
}

#[test]
fn front_stays_valid_on_pit() {
    pave_checked("pit");
}

#[test]
fn front_stays_valid_on_complex() {
    pave_checked("complex");
}

#[test]
fn front_stays_valid_on_transition() {
    pave_checked("transition");
}
