//! Property test: the mesher on 500 random hard-but-valid domains
//! ([`quadpave::testing::random_domain`], seeds 0..500). Every domain must mesh, with the
//! front's invariants checked after every paving step (debug builds); the finished mesh has
//! passed `sanity_check` inside the pipeline, and is re-checked here independently.
//! All failures are collected and reported together with their seeds and messages, grouped
//! by kind. `cargo test -p quadpave --test random_domains -- --nocapture`.
//!
//! Seeds that failed once are kept as domain files in
//! `tests/fixtures/regressions/seed_N.json` (see `docs/robustness.md`); they must all mesh.
use quadpave::testing::{error_signature, random_domain, shape_kind, RandomDomainOptions};
use quadpave::{mesh::check_mesh, Domain, MeshOptions};
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

const SEEDS: std::ops::Range<u64> = 0..500;

/// Generous next to the ~0.1 s a domain takes, so that only a hang trips it.
const TIMEOUT: Duration = Duration::from_secs(10);

/// Mesh and re-check one domain; `Err` carries the message (error, defects or panic).
fn mesh_checked(d: &Domain) -> Result<usize, String> {
    let mut opts = MeshOptions::default();
    opts.timeout = Some(TIMEOUT);
    // The front's invariants after every paving step, as the issue asks of tests. A broken
    // one is `Error::Invariant`, which the pipeline does not retry with the next strategy:
    // a break under the first strategy fails here even when the second would mesh.
    opts.check_front = true;
    let m = match catch_unwind(AssertUnwindSafe(|| quadpave::mesh(d, &opts))) {
        Ok(Ok(m)) => m,
        Ok(Err(e)) => return Err(e.to_string()),
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            return Err(format!("panic: {msg}"));
        }
    };
    check_mesh(&m.points, &m.quads, Some(d))
        .map_err(|e| format!("mesh returned as Ok is invalid: {e}"))?;
    if m.quads.is_empty() {
        return Err("empty mesh returned as Ok".into());
    }
    Ok(m.quads.len())
}

/// Mesh every seed; print a summary; the failures as (seed, shape, message).
fn run(seeds: impl Iterator<Item = u64>) -> (usize, Vec<(u64, String)>) {
    let opts = RandomDomainOptions::default();
    let t0 = Instant::now();
    let (mut ok, mut quads, mut failures) = (0, 0, Vec::new());
    for seed in seeds {
        let d = random_domain(seed, &opts);
        match mesh_checked(&d) {
            Ok(q) => {
                ok += 1;
                quads += q;
            }
            Err(msg) => failures.push((seed, msg)),
        }
    }
    println!(
        "random domains: {ok} meshed ({quads} quads), {} failed, in {:.1?}",
        failures.len(),
        t0.elapsed()
    );
    (ok, failures)
}

/// Failures grouped by message kind, each with its seeds and one full message.
fn report(failures: &[(u64, String)]) -> String {
    let opts = RandomDomainOptions::default();
    let mut groups: BTreeMap<String, (Vec<String>, &str)> = BTreeMap::new();
    for (seed, msg) in failures {
        let g = groups
            .entry(error_signature(msg))
            .or_insert((Vec::new(), msg));
        g.0.push(format!("{seed} ({})", shape_kind(*seed, &opts).name()));
    }
    let mut out = String::new();
    for (sig, (seeds, first)) in &groups {
        out += &format!(
            "\n- x{}: {sig}\n  seeds: {}\n  e.g.: {first}",
            seeds.len(),
            seeds.join(", ")
        );
    }
    out
}

#[test]
fn five_hundred_random_domains_mesh() {
    let (ok, failures) = run(SEEDS);
    assert!(
        failures.is_empty(),
        "{} of {} random domains failed:{}",
        failures.len(),
        ok + failures.len(),
        report(&failures)
    );
}

fn regression_dir() -> std::path::PathBuf {
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/regressions").into()
}

/// The saved regression domains, as (seed, domain).
fn regressions() -> Vec<(u64, Domain)> {
    let mut out: Vec<(u64, Domain)> = std::fs::read_dir(regression_dir())
        .expect("tests/fixtures/regressions")
        .filter_map(|e| {
            let path = e.ok()?.path();
            let seed = path
                .file_stem()?
                .to_str()?
                .strip_prefix("seed_")?
                .parse()
                .ok()?;
            let d = quadpave::io::read_domain(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            Some((seed, d))
        })
        .collect();
    out.sort_by_key(|(s, _)| *s);
    out
}

/// The fixtures are what the generator makes for their seed (so a seed number in a report
/// stays meaningful), and they are valid domains.
#[test]
fn regression_fixtures_match_the_generator() {
    let saved = regressions();
    assert!(!saved.is_empty(), "no regression fixtures");
    for (seed, d) in saved {
        let fresh = random_domain(seed, &RandomDomainOptions::default());
        let pts = |d: &Domain| d.loops.iter().map(|l| l.points.clone()).collect::<Vec<_>>();
        assert_eq!(pts(&d), pts(&fresh), "seed {seed}: the generator changed");
        quadpave::validate::validate(&d).unwrap();
    }
}

/// Every saved domain that once failed meshes now.
#[test]
fn regression_fixtures_mesh() {
    let saved = regressions();
    assert!(saved.len() >= 18, "regression fixtures missing");
    let failures: Vec<(u64, String)> = saved
        .into_iter()
        .filter_map(|(seed, d)| mesh_checked(&d).err().map(|e| (seed, e)))
        .collect();
    assert!(
        failures.is_empty(),
        "{} regression domain(s) fail:{}",
        failures.len(),
        report(&failures)
    );
}
