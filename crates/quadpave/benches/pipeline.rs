//! Per-stage benchmarks of the meshing pipeline on named domains.
//!
//! `cargo bench -p quadpave --bench pipeline` (a few minutes); `-- stage/pave` for one group
//! and stage, `-- three_circles` for one domain. `QUADPAVE_BENCH_DOMAINS=scale_1e5,pit` picks
//! other domains of `shared/domains/` (beside the repository).
//!
//! Each stage runs on the real output of the stage before it (paved once, then cloned), so the
//! numbers are those of `quadpave::mesh` broken down, not of synthetic inputs:
//! - `boundary/<example>`: discretization of an example geometry file (`examples/*.toml`,
//!   parsed once);
//! - `stage/validate`, `stage/pave`, `stage/cleanup`, `stage/smooth`, `stage/quality`,
//!   `stage/check` (compaction and the final validity check);
//! - `intersect/<domain>`: the paver's local queries against the initial front, one of each
//!   per boundary edge: a new side edge against the front (`segment_hits_front`), front nodes
//!   inside the new element (`front_node_inside`), front nodes near it (`entries_near`);
//! - `mesh/<domain>`: the whole pipeline.

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use quadpave::front::{EntryId, Front};
use quadpave::intersect::{entries_near, front_node_inside, segment_hits_front};
use quadpave::io::geometry::{parse_geometry, Syntax};
use quadpave::mesh::Mesh;
use quadpave::{boundary, cleanup, pave, quality, smooth, validate, Domain, MeshOptions, Point};

/// Default domains: a small one with a graded boundary, three holes, and the 1e4-quad member
/// of the scale series.
const DOMAINS: &[&str] = &["pit", "three_circles", "scale_1e4"];
/// Example geometry files whose boundary discretization is timed.
const EXAMPLES: &[&str] = &[
    "three_circles",
    "airfoil_spline",
    "graded_channel",
    "plate_with_holes",
];

fn domains() -> Vec<String> {
    match std::env::var("QUADPAVE_BENCH_DOMAINS") {
        Ok(list) if !list.trim().is_empty() => list
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect(),
        _ => DOMAINS.iter().map(|s| s.to_string()).collect(),
    }
}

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

/// Small samples keep the whole run to minutes on a shared 2-core machine.
fn configure(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
}

fn boundary_discretization(c: &mut Criterion) {
    let mut g = c.benchmark_group("boundary");
    configure(&mut g);
    for &name in EXAMPLES {
        let path = format!("{}/../../examples/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("skipping {name}: {e}");
                continue;
            }
        };
        let geom = match parse_geometry(&text, Syntax::Toml, &path) {
            Ok(g) => g,
            Err(e) => {
                eprintln!("skipping {name}: {e}");
                continue;
            }
        };
        if let Err(e) = boundary::discretize(&geom) {
            eprintln!("skipping {name}: {e}");
            continue;
        }
        g.bench_with_input(BenchmarkId::from_parameter(name), &geom, |b, geom| {
            b.iter(|| boundary::discretize(geom).expect("discretized once already"))
        });
    }
    g.finish();
}

fn stages(c: &mut Criterion) {
    let opts = MeshOptions::default();
    let mut g = c.benchmark_group("stage");
    configure(&mut g);
    for name in domains() {
        let name = name.as_str();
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
        g.bench_with_input(BenchmarkId::new("check", name), &smoothed, |b, m| {
            b.iter(|| {
                let out = m.compact();
                out.sanity_check(&domain).expect("a finished mesh is valid");
                out
            })
        });
    }
    g.finish();
}

/// One query of each kind per boundary edge, as the paver makes them when it projects a
/// new element inward from that edge.
fn front_queries(front: &mut Front, mesh: &Mesh, n: usize, near: &mut Vec<EntryId>) -> usize {
    let mut hits = 0;
    for i in 0..n as u32 {
        let e = EntryId(i);
        let (a, b) = (front.node(e), front.node(front.next(e)));
        let (pa, pb) = (mesh.pos(a), mesh.pos(b));
        let d = pb - pa;
        // Inward (the region is on the left of a front edge): a near-square element.
        let (qa, qb): (Point, Point) = (pa + d.perp(), pb + d.perp());
        hits += usize::from(segment_hits_front(front, mesh, (pb, Some(b)), (qb, None)));
        let quad = [pa, pb, qb, qa];
        hits += usize::from(front_node_inside(
            front,
            mesh,
            &quad,
            &[Some(a), Some(b), None, None],
        ));
        entries_near(front, mesh, pa.lerp(qb, 0.5), 3.0 * d.norm(), near);
        hits += near.len();
    }
    hits
}

fn intersections(c: &mut Criterion) {
    let mut g = c.benchmark_group("intersect");
    configure(&mut g);
    for name in domains() {
        let name = name.as_str();
        let Some(domain) = load(name) else { continue };
        let mesh = Mesh::from_domain(&domain);
        let lens: Vec<usize> = domain.loops.iter().map(|l| l.len()).collect();
        let mut front = Front::from_boundary(&mesh, &lens);
        let n = mesh.n_fixed();
        let mut near = Vec::new();
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| front_queries(&mut front, &mesh, n, &mut near))
        });
    }
    g.finish();
}

fn whole(c: &mut Criterion) {
    let opts = MeshOptions::default();
    let mut g = c.benchmark_group("mesh");
    configure(&mut g);
    for name in domains() {
        let name = name.as_str();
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

criterion_group!(
    benches,
    boundary_discretization,
    stages,
    intersections,
    whole
);
criterion_main!(benches);
