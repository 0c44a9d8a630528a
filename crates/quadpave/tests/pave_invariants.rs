//! Paving with the front invariants checked after every step (debug builds).
use quadpave::testing::{random_domain, shared_domain, RandomDomainOptions};
use quadpave::{Domain, MeshOptions};

fn pave_checked(d: &Domain) {
    let mut o = MeshOptions::default();
    o.check_front = true;
    let m = quadpave::pave::pave(d, &o).unwrap_or_else(|e| panic!("{}: {e}", d.name));
    assert!(m.quad_count() > 0);
}

#[test]
fn front_stays_valid_on_pit() {
    pave_checked(&shared_domain("pit"));
}

#[test]
fn front_stays_valid_on_complex() {
    pave_checked(&shared_domain("complex"));
}

#[test]
fn front_stays_valid_on_transition() {
    pave_checked(&shared_domain("transition"));
}

/// Random domains where a hole's front touched a small loop at a node: the face parity
/// check took that node as inside the loop and reported an odd face that was not there.
#[test]
fn front_stays_valid_where_loops_touch_at_a_node() {
    for seed in [46, 195, 781, 2378] {
        pave_checked(&random_domain(seed, &RandomDomainOptions::default()));
    }
}

/// Random domains where stuck loops were reopened ([`quadpave::closure::reopen`]: the
/// elements around them taken back and the region paved again), some several times, and
/// in 6649 together with the loop across a chord.
#[test]
fn front_stays_valid_when_regions_are_reopened() {
    for seed in [1729, 5841, 5944, 6106, 6649, 7346] {
        pave_checked(&random_domain(seed, &RandomDomainOptions::default()));
    }
}
