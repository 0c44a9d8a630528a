//! Per-stage benchmarks of the meshing pipeline on shared domains.
//!
//! `cargo bench -p quadpave` (a few minutes); `cargo bench -p quadpave -- pit` for one domain.
//! Each stage runs on the real output of the stage before it (paved once, then cloned), so the
//! numbers are those of `quadpave::mesh` broken down, not of synthetic inputs.

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use quadpave::{cleanup, pave, quality, smooth, validate, Domain, MeshOptions};

/// Domains from `shared/domains/` (beside the repository): a small one with a graded
/// boundary, three holes, and the 1e4-quad member of the scale series.
const DOMAINS: &[&str] = &["pit", "three_circles", "scale_1e4"];

fn load(name: &str) -> Option<Domain> {
    let path = format!(
        "{}/../../../shared/domains/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    match quadpave::io::read_domain(Path::new(&path)) {
        Ok(d) => Some(d),
        Err(e) => {
            // A missing checkout of shared/ should not abort the other benchmarks.
            eprintln!("skipping {name}: {e}");
            None
        }
    }
}

fn stages(c: &mut Criterion) {
    let opts = MeshOptions::default();
    let mut g = c.benchmark_group("stage");
    // Small samples keep the whole run to minutes on a shared 2-core machine.
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for &name in DOMAINS {
        let Some(domain) = load(name) else { continue };
        let paved = match pave::pave(&domain, &opts) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("skipping {name}: paving failed: {e}");
                continue;
            }
        };
        let mut cleaned = paved.clone();
        cleanup::cleanup(&mut cleaned);
        let mut smoothed = cleaned.clone();
        smooth::smooth(&mut smoothed, &smooth::SmoothOptions::default());
        let finished = smoothed.compact();

        g.bench_with_input(BenchmarkId::new("validate", name), &domain, |b, d| {
            b.iter(|| validate::validate(d).expect("the shared domains are valid"))
        });
        g.bench_with_input(BenchmarkId::new("pave", name), &domain, |b, d| {
            b.iter(|| pave::pave(d, &opts).expect("paved once already"))
        });
        g.bench_function(BenchmarkId::new("cleanup", name), |b| {
            b.iter_batched(
                || paved.clone(),
                |mut m| cleanup::cleanup(&mut m),
                BatchSize::LargeInput,
            )
        });
        g.bench_function(BenchmarkId::new("smooth", name), |b| {
            b.iter_batched(
                || cleaned.clone(),
                |mut m| smooth::smooth(&mut m, &smooth::SmoothOptions::default()),
                BatchSize::LargeInput,
            )
        });
        g.bench_with_input(BenchmarkId::new("quality", name), &finished, |b, m| {
            b.iter(|| quality::report(&m.points, &m.quads))
        });
    }
    g.finish();
}

fn whole(c: &mut Criterion) {
    let opts = MeshOptions::default();
    let mut g = c.benchmark_group("mesh");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for &name in DOMAINS {
        let Some(domain) = load(name) else { continue };
        if let Err(e) = quadpave::mesh(&domain, &opts) {
            eprintln!("skipping {name}: {e}");
            continue;
        }
        g.bench_with_input(BenchmarkId::from_parameter(name), &domain, |b, d| {
            b.iter(|| quadpave::mesh(d, &opts).expect("meshed once already"))
        });
    }
    g.finish();
}

criterion_group!(benches, stages, whole);
criterion_main!(benches);
