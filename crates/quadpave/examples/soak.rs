//! Soak test: mesh many random domains ([`quadpave::testing::random_domain`]) and report
//! failures, invalid meshes, times and the worst quality.
//!
//! `cargo run --release -p quadpave --example soak -- [--n 10000] [--start SEED]
//!  [--timeout SECONDS] [--out DIR] [--quiet] [--keep] [--check] [--table FILE]`
//!
//! Every failing domain is written to `DIR/seed_N.json` (default `target/soak-failures`),
//! in the `shared/domains` format, so it can be replayed with the CLI or `pave_domains`; the
//! file of a seed that now meshes is removed, unless `--keep` asks for every domain (to look
//! at the worst-quality seeds the summary names).
//! `--table FILE` writes one tab-separated row of quality figures per meshed seed, for
//! `scripts/soak_compare.py`, which compares two such tables seed by seed (the quality gate
//! of a change that alters meshes: per-domain figures move by noise, means over a thousand
//! domains do not).
//! `--check` checks the front's invariants after every paving step
//! ([`MeshOptions::check_front`]); that needs a debug build (`cargo run` without
//! `--release`), about ten times slower.
//! Every mesh returned as `Ok` is re-checked with [`quadpave::mesh::check_mesh`]: an invalid
//! mesh returned as `Ok` is a bug and makes the exit status non-zero, like any failure.
use quadpave::geom::interior_angle;
use quadpave::testing::{
    domain_to_json, error_signature, random_domain, shape_kind, RandomDomainOptions,
};
use quadpave::{mesh::check_mesh, quality, Domain, Error, MeshOptions};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::{mpsc, Mutex};
use std::time::{Duration, Instant};

struct Args {
    n: u64,
    start: u64,
    timeout: Duration,
    out: PathBuf,
    quiet: bool,
    /// Write every domain to `out`, not only the failing ones.
    keep: bool,
    /// Check the front's invariants after every paving step (debug builds).
    check: bool,
    /// Per-seed quality figures, tab-separated.
    table: Option<PathBuf>,
}

fn usage() -> ! {
    eprintln!(
        "usage: soak [--n N] [--start SEED] [--timeout SECONDS] [--out DIR] [--quiet] [--keep] [--check] [--table FILE]"
    );
    std::process::exit(2)
}

fn parse_args() -> Args {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../target")));
    let mut a = Args {
        n: 10_000,
        start: 0,
        timeout: Duration::from_secs(10),
        out: target.join("soak-failures"),
        quiet: false,
        keep: false,
        check: false,
        table: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| usage());
        match flag.as_str() {
            "--n" => a.n = value().parse().unwrap_or_else(|_| usage()),
            "--start" => a.start = value().parse().unwrap_or_else(|_| usage()),
            "--timeout" => {
                let s: f64 = value().parse().unwrap_or_else(|_| usage());
                a.timeout = Duration::from_secs_f64(s);
            }
            "--out" => a.out = value().into(),
            "--quiet" => a.quiet = true,
            "--keep" => a.keep = true,
            "--check" => a.check = true,
            "--table" => a.table = Some(value().into()),
            _ => usage(),
        }
    }
    a
}

/// What became of one domain.
enum Outcome {
    /// Meshed and independently re-checked.
    Ok {
        /// Paving strategies the pipeline needed (`Stats::attempts`).
        attempts: u32,
        report: Box<quality::QualityReport>,
    },
    /// `Ok` from the mesher but `check_mesh` rejects it: a bug.
    Invalid(String),
    Failed(Error),
    /// The mesher panicked (a bug: it must return an error instead).
    Panicked(String),
    /// Neither a result nor the time-out error arrived in twice the time-out.
    Hung,
}

/// Mesh on a worker thread, so that a mesher that never polls its time-out is reported as
/// hung instead of stopping the soak (the stuck thread is left behind).
fn run_one(d: Domain, timeout: Duration, check: bool) -> (Outcome, Duration) {
    let (tx, rx) = mpsc::channel();
    let t = Instant::now();
    let worker = std::thread::spawn(move || {
        let mut opts = MeshOptions::default();
        opts.timeout = Some(timeout);
        opts.check_front = check;
        let r = quadpave::mesh_with_stats(&d, &opts).map(|(m, st)| {
            let recheck = check_mesh(&m.points, &m.quads, Some(&d));
            ((m, st.attempts), recheck)
        });
        let _ = tx.send(r);
    });
    let outcome = match rx.recv_timeout(timeout * 2 + Duration::from_secs(1)) {
        Ok(Ok(((m, attempts), Ok(())))) => Outcome::Ok {
            attempts,
            report: Box::new(quality::report(&m.points, &m.quads)),
        },
        Ok(Ok((_, Err(defects)))) => Outcome::Invalid(defects.to_string()),
        Ok(Err(e)) => Outcome::Failed(e),
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            let _ = worker.join();
            Outcome::Panicked(take_panic())
        }
        Err(mpsc::RecvTimeoutError::Timeout) => Outcome::Hung,
    };
    (outcome, t.elapsed())
}

/// The last panic's message and place, recorded by the hook [`quiet_panics`] installs.
static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

/// Record panics instead of printing them with a backtrace (the soak reports them).
fn quiet_panics() {
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut p) = LAST_PANIC.lock() {
            *p = info.to_string().replace('\n', " ");
        }
    }));
}

fn take_panic() -> String {
    LAST_PANIC
        .lock()
        .map(|mut p| std::mem::take(&mut *p))
        .unwrap_or_default()
}

const TABLE_HEADER: &str =
    "seed\tquads\tbest_bin_pct\tmean_qeas\tmax_qeas\tmin_sj\tmax_aspect\tirregular_pct\tms";

/// One row of `--table`: the figures of [`TABLE_HEADER`].
fn table_row(seed: u64, r: &quality::QualityReport, time: Duration) -> String {
    format!(
        "{seed}\t{}\t{:.4}\t{:.6}\t{:.6}\t{:.6}\t{:.4}\t{:.4}\t{:.3}",
        r.elements,
        r.qeas_histogram[0].percent,
        r.mean_qeas,
        r.max_qeas,
        r.min_scaled_jacobian,
        r.max_aspect_ratio,
        r.irregular_percent,
        time.as_secs_f64() * 1e3
    )
}

/// QEAS from which the summary lists a mesh as poor (a corner under 9° or over 171°).
const POOR_QEAS: f64 = 0.9;

/// The QEAS a domain's boundary forces: a boundary corner of angle α shared by k quads gives
/// each a corner of about α / k, at best; the worst corner over the boundary of the best k.
fn forced_qeas(d: &Domain) -> f64 {
    let mut worst: f64 = 0.0;
    for l in &d.loops {
        let p = &l.points;
        let n = p.len();
        for i in 0..n {
            let a = interior_angle(p[(i + n - 1) % n], p[i], p[(i + 1) % n]).to_degrees();
            let best = (1..=4)
                .map(|k| (a / k as f64 - 90.0).abs() / 90.0)
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(best);
        }
    }
    worst
}

#[derive(Default)]
struct Tally {
    ok: usize,
    /// Seeds that needed a second paving strategy.
    retried: Vec<u64>,
    times: Vec<(Duration, u64)>,
    quads: Vec<usize>,
    worst_qeas: Option<(f64, u64, (f64, f64))>,
    worst_aspect: Option<(f64, u64)>,
    /// Seeds whose mesh has stretched quads.
    stretched: Vec<u64>,
    /// Seeds whose mesh has a quad of QEAS ≥ [`POOR_QEAS`] that the boundary does not force
    /// ([`forced_qeas`]).
    poor: Vec<u64>,
    invalid: Vec<(u64, String)>,
    hung: Vec<u64>,
    /// Shape family → (succeeded, tried).
    kinds: BTreeMap<&'static str, (usize, usize)>,
    /// Error signature → (kind, seeds, first message).
    failures: BTreeMap<String, (&'static str, Vec<u64>, String)>,
}

fn error_kind(e: &Error) -> &'static str {
    match e {
        Error::Internal(_) => "internal",
        Error::Invariant(_) => "invariant broken (check_front)",
        Error::Cancelled(_) => "time-out",
        Error::InvalidDomain(_) => "invalid domain (generator bug)",
        Error::InvalidOption(_) => "invalid option",
        _ => "other",
    }
}

fn save(args: &Args, seed: u64, d: &Domain, why: &str) {
    let path = args.out.join(format!("seed_{seed}.json"));
    let text = domain_to_json(
        d,
        &format!("quadpave::testing::random_domain({seed}) — soak: {why}"),
    );
    if let Err(e) = std::fs::create_dir_all(&args.out).and_then(|_| std::fs::write(&path, text)) {
        eprintln!("cannot write {}: {e}", path.display());
    }
}

fn main() {
    let args = parse_args();
    quiet_panics();
    let opts = RandomDomainOptions::default();
    let mut t = Tally::default();
    let mut table = args.table.as_ref().map(|p| {
        let mut f = std::fs::File::create(p)
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", p.display()));
        writeln!(f, "{TABLE_HEADER}").expect("write the table");
        f
    });
    for seed in args.start..args.start + args.n {
        let d = random_domain(seed, &opts);
        let (outcome, time) = run_one(d.clone(), args.timeout, args.check);
        t.times.push((time, seed));
        let kind = t.kinds.entry(shape_kind(seed, &opts).name()).or_default();
        kind.1 += 1;
        if matches!(outcome, Outcome::Ok { .. }) {
            kind.0 += 1;
        }
        match outcome {
            Outcome::Ok { attempts, report } => {
                if let Some(f) = &mut table {
                    writeln!(f, "{}", table_row(seed, &report, time)).expect("write the table");
                }
                let (max_qeas, max_aspect) = (report.max_qeas, report.max_aspect_ratio);
                if attempts > 1 {
                    t.retried.push(seed);
                }
                if args.keep {
                    save(&args, seed, &d, "meshed (kept by --keep)");
                } else {
                    // A file left by an earlier soak for a seed that now meshes would mislead.
                    let _ = std::fs::remove_file(args.out.join(format!("seed_{seed}.json")));
                }
                t.ok += 1;
                t.quads.push(report.elements);
                if t.worst_qeas.is_none_or(|(q, _, _)| max_qeas > q) {
                    t.worst_qeas = Some((max_qeas, seed, (report.min_angle, report.max_angle)));
                }
                if t.worst_aspect.is_none_or(|(a, _)| max_aspect > a) {
                    t.worst_aspect = Some((max_aspect, seed));
                }
                if report.stretched_elements > 0 {
                    t.stretched.push(seed);
                }
                if max_qeas >= POOR_QEAS && max_qeas > forced_qeas(&d) + 0.05 {
                    t.poor.push(seed);
                }
            }
            Outcome::Invalid(msg) => {
                println!("seed {seed}: INVALID MESH returned as Ok: {msg}");
                save(
                    &args,
                    seed,
                    &d,
                    &format!("invalid mesh returned as Ok: {msg}"),
                );
                t.invalid.push((seed, msg));
            }
            Outcome::Failed(e) => {
                let msg = e.to_string();
                if !args.quiet {
                    println!("seed {seed} ({}): {msg}", d.name);
                }
                save(&args, seed, &d, &msg);
                let entry = t
                    .failures
                    .entry(error_signature(&msg))
                    .or_insert_with(|| (error_kind(&e), Vec::new(), msg.clone()));
                entry.1.push(seed);
            }
            Outcome::Panicked(msg) => {
                println!("seed {seed} ({}): PANIC {msg}", d.name);
                save(&args, seed, &d, &format!("panic: {msg}"));
                let entry = t
                    .failures
                    .entry(error_signature(&format!("panic: {msg}")))
                    .or_insert_with(|| ("panic", Vec::new(), msg.clone()));
                entry.1.push(seed);
            }
            Outcome::Hung => {
                println!("seed {seed}: HUNG (no answer in twice the time-out)");
                save(&args, seed, &d, "hung: the time-out was not honoured");
                t.hung.push(seed);
            }
        }
        if !args.quiet && (seed - args.start + 1) % 500 == 0 {
            eprintln!("... {} domains", seed - args.start + 1);
        }
    }
    let bad = print_summary(&args, &mut t);
    std::process::exit(if bad { 1 } else { 0 });
}

/// Print the summary; true when anything failed.
fn print_summary(args: &Args, t: &mut Tally) -> bool {
    let failed: usize = t.failures.values().map(|f| f.1.len()).sum();
    println!("\nsoak: seeds {}..{}", args.start, args.start + args.n);
    println!("  succeeded      {}", t.ok);
    println!(
        "  of which       {} with a second paving strategy{}",
        t.retried.len(),
        seed_list(&t.retried)
    );
    println!("  failed         {failed}");
    println!("  invalid meshes {} (must be 0)", t.invalid.len());
    println!("  hung           {}", t.hung.len());
    t.times.sort();
    if let (Some(max), Some(med)) = (t.times.last(), t.times.get(t.times.len() / 2)) {
        println!(
            "  time           median {:.1?}, max {:.1?} (seed {})",
            med.0, max.0, max.1
        );
    }
    t.quads.sort_unstable();
    if let (Some(lo), Some(hi)) = (t.quads.first(), t.quads.last()) {
        println!(
            "  quads          {lo}..{hi}, median {}",
            t.quads[t.quads.len() / 2]
        );
    }
    if let Some((q, s, (lo, hi))) = t.worst_qeas {
        println!("  worst QEAS     {q:.3} (seed {s}: angles {lo:.2}°..{hi:.2}°)");
    }
    println!(
        "  poor           {} meshes with a quad of QEAS ≥ {POOR_QEAS} the boundary does not force{}",
        t.poor.len(),
        seed_list(&t.poor)
    );
    if let Some((a, s)) = t.worst_aspect {
        println!("  worst aspect   {a:.1} (seed {s})");
    }
    println!(
        "  stretched      {} meshes with quads of aspect ratio above {}{}",
        t.stretched.len(),
        quality::STRETCHED_ASPECT,
        seed_list(&t.stretched)
    );
    let kinds: Vec<String> = t
        .kinds
        .iter()
        .map(|(k, (ok, n))| format!("{k} {ok}/{n}"))
        .collect();
    println!("  by shape       {}", kinds.join(", "));
    for (sig, (kind, seeds, first)) in &t.failures {
        println!(
            "  [{kind}] x{}: {sig}\n      seeds{}\n      e.g. {first}",
            seeds.len(),
            seed_list(seeds)
        );
    }
    if failed + t.invalid.len() + t.hung.len() > 0 {
        println!("  failing domains written to {}", args.out.display());
    }
    failed + t.invalid.len() + t.hung.len() > 0
}

/// " a, b, c" (the first 20 seeds), or nothing for none.
fn seed_list(seeds: &[u64]) -> String {
    let shown: Vec<String> = seeds.iter().take(20).map(|s| s.to_string()).collect();
    let more = if seeds.len() > 20 { ", ..." } else { "" };
    if shown.is_empty() {
        String::new()
    } else {
        format!(" {}{more}", shown.join(", "))
    }
}
