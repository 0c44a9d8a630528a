//! The progress bar on stderr for long runs (indicatif). It appears only after a delay
//! (short runs stay silent), only when enabled (not `--quiet`) and only on a terminal.
//!
//! The pipeline reports its stages and, where it can, the fraction of a stage done
//! ([`quadpave::Progress`]); the meshing thread only stores that in atomics, and a drawing
//! thread turns it into one bar for the whole run: each stage has a share of the bar, and
//! the paving share fills with the paving fraction when the paver reports one, otherwise
//! with the number of paving steps against an estimate from the domain's area and boundary
//! spacing (never past 95 % of the share until paving ends).

use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, AtomicU8, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quadpave::{Domain, Progress, ProgressFn, Stage};

/// How long a run goes before the bar shows.
const SHOW_AFTER: Duration = Duration::from_secs(1);
/// How often the bar is redrawn.
const REDRAW: Duration = Duration::from_millis(100);
/// Resolution of the bar.
const BAR_LEN: u64 = 1000;
/// Paving steps per [`Progress::Tick`] (one per [`quadpave::MeshOptions::checkpoint`]).
const STEPS_PER_TICK: f64 = 4096.0;

/// The stages in pipeline order with their share of the bar (about their share of the time
/// on the benchmark domains).
const STAGES: [(Stage, f64, &str); 5] = [
    (Stage::Validate, 0.01, "validating"),
    (Stage::Pave, 0.30, "paving"),
    (Stage::Cleanup, 0.09, "cleaning up"),
    (Stage::Smooth, 0.55, "smoothing"),
    (Stage::Check, 0.05, "checking"),
];

/// No fraction reported for the current stage yet.
const UNKNOWN: u64 = u64::MAX;

/// What the meshing thread reports, as atomics the drawing thread reads.
#[derive(Default)]
struct Shared {
    /// Index into [`STAGES`] + 1 (0: not started).
    stage: AtomicU8,
    /// `f64` bits of the current stage's fraction, or [`UNKNOWN`].
    fraction: AtomicU64,
    /// Ticks counted in the current stage.
    ticks: AtomicU64,
}

impl Shared {
    fn new() -> Self {
        let s = Shared::default();
        s.fraction.store(UNKNOWN, Ordering::Relaxed);
        s
    }

    fn record(&self, p: Progress) {
        match p {
            Progress::Start(stage) => {
                if let Some(i) = STAGES.iter().position(|s| s.0 == stage) {
                    self.fraction.store(UNKNOWN, Ordering::Relaxed);
                    self.ticks.store(0, Ordering::Relaxed);
                    self.stage.store(i as u8 + 1, Ordering::Relaxed);
                }
            }
            Progress::Fraction(stage, f) => {
                let current = self.stage.load(Ordering::Relaxed) as usize;
                if current > 0 && STAGES[current - 1].0 == stage && f.is_finite() {
                    self.fraction
                        .store(f.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
                }
            }
            Progress::Tick => {
                self.ticks.fetch_add(1, Ordering::Relaxed);
            }
            // The owner removes the bar; later reports are harmless.
            _ => {}
        }
    }

    /// `(position in 0..=1 of the whole bar, stage label)`.
    fn position(&self, expected_ticks: f64) -> (f64, &'static str) {
        let stage = self.stage.load(Ordering::Relaxed) as usize;
        if stage == 0 {
            return (0.0, "starting");
        }
        let done: f64 = STAGES[..stage - 1].iter().map(|s| s.1).sum();
        let (kind, share, label) = STAGES[stage - 1];
        let bits = self.fraction.load(Ordering::Relaxed);
        let within = if bits != UNKNOWN {
            f64::from_bits(bits)
        } else if kind == Stage::Pave && expected_ticks > 0.0 {
            (self.ticks.load(Ordering::Relaxed) as f64 / expected_ticks).min(0.95)
        } else {
            0.0
        };
        ((done + share * within).clamp(0.0, 1.0), label)
    }
}

/// Expected number of [`Progress::Tick`]s while paving `domain`: about 0.7 quads per
/// square of the mean boundary spacing over the area (measured on the benchmark domains),
/// about 1.3 paving steps per quad.
pub fn expected_ticks(domain: &Domain) -> f64 {
    let (mut perimeter, mut n) = (0.0, 0usize);
    for l in &domain.loops {
        let m = l.len();
        for i in 0..m {
            perimeter += l.points[i].dist(l.points[(i + 1) % m]);
        }
        n += m;
    }
    if n == 0 || perimeter <= 0.0 {
        return 0.0;
    }
    let h = perimeter / n as f64;
    let quads = 0.7 * domain.area().abs() / (h * h);
    1.3 * quads / STEPS_PER_TICK
}

/// The (delayed) progress bar of one run; dropping it removes the bar.
pub struct Bar {
    shared: Option<Arc<Shared>>,
    stop: Option<Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl Bar {
    /// Whether a bar may be drawn: not `--quiet` and stderr is a terminal.
    pub fn wanted(quiet: bool) -> bool {
        !quiet && std::io::stderr().is_terminal()
    }

    /// Start a bar for a run labelled `message`; a no-op (no thread, no hook) when
    /// `enabled` is false.
    pub fn start(message: String, enabled: bool, expected_ticks: f64) -> Bar {
        if !enabled {
            return Bar {
                shared: None,
                stop: None,
                thread: None,
            };
        }
        let shared = Arc::new(Shared::new());
        let (tx, rx) = channel::<()>();
        let started = Instant::now();
        let state = shared.clone();
        let thread = std::thread::spawn(move || {
            // Disconnection (the handle dropped) before the delay: the run was short.
            if rx.recv_timeout(SHOW_AFTER) != Err(RecvTimeoutError::Timeout) {
                return;
            }
            let pb = ProgressBar::with_draw_target(Some(BAR_LEN), ProgressDrawTarget::stderr())
                .with_elapsed(started.elapsed());
            pb.set_style(
                ProgressStyle::with_template(
                    "{spinner} {prefix} {msg:<11} [{wide_bar}] {percent:>3}% ({elapsed})",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            pb.set_prefix(message);
            loop {
                let (pos, label) = state.position(expected_ticks);
                // Never backwards (an estimate may overshoot before the real fraction).
                pb.set_position(pb.position().max((pos * BAR_LEN as f64) as u64));
                pb.set_message(label);
                pb.tick();
                match rx.recv_timeout(REDRAW) {
                    Err(RecvTimeoutError::Timeout) => continue,
                    _ => break,
                }
            }
            pb.finish_and_clear();
        });
        Bar {
            shared: Some(shared),
            stop: Some(tx),
            thread: Some(thread),
        }
    }

    /// The callback to put in [`quadpave::MeshOptions::progress`] (`None` when disabled).
    pub fn hook(&self) -> Option<ProgressFn> {
        let s = self.shared.clone()?;
        Some(ProgressFn::new(move |p| s.record(p)))
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disabled_bar_has_no_thread_and_no_hook() {
        let b = Bar::start("quiet".into(), false, 10.0);
        assert!(b.hook().is_none() && b.thread.is_none());
    }

    #[test]
    fn stage_shares_fill_the_bar_in_order() {
        let total: f64 = STAGES.iter().map(|s| s.1).sum();
        assert!((total - 1.0).abs() < 1e-12);
        let s = Shared::new();
        assert_eq!(s.position(10.0), (0.0, "starting"));
        let mut last = 0.0;
        for (stage, share, label) in STAGES {
            s.record(Progress::Start(stage));
            let (start, l) = s.position(10.0);
            assert_eq!(l, label);
            assert!(start >= last, "{label}: {start} < {last}");
            s.record(Progress::Fraction(stage, 0.5));
            let (mid, _) = s.position(10.0);
            assert!((mid - (start + 0.5 * share)).abs() < 1e-12, "{label}");
            // A fraction for another stage is ignored.
            s.record(Progress::Fraction(Stage::Validate, 0.9));
            if stage != Stage::Validate {
                assert_eq!(s.position(10.0).0, mid);
            }
            s.record(Progress::Fraction(stage, 1.0));
            last = s.position(10.0).0;
            assert!((last - (start + share)).abs() < 1e-12);
        }
        assert!((last - 1.0).abs() < 1e-12);
    }

    #[test]
    fn paving_ticks_advance_against_the_estimate_but_stop_short() {
        let s = Shared::new();
        s.record(Progress::Start(Stage::Pave));
        let start = s.position(4.0).0;
        s.record(Progress::Tick);
        let one = s.position(4.0).0;
        assert!((one - (start + 0.30 * 0.25)).abs() < 1e-12, "{one}");
        for _ in 0..100 {
            s.record(Progress::Tick);
        }
        let capped = s.position(4.0).0;
        assert!((capped - (start + 0.30 * 0.95)).abs() < 1e-12, "{capped}");
        // A real fraction wins over the estimate; ticks elsewhere move nothing.
        s.record(Progress::Fraction(Stage::Pave, 0.5));
        assert!((s.position(4.0).0 - (start + 0.30 * 0.5)).abs() < 1e-12);
        s.record(Progress::Start(Stage::Smooth));
        let sm = s.position(4.0).0;
        s.record(Progress::Tick);
        assert_eq!(s.position(4.0).0, sm);
        // Bad fractions are ignored or clamped.
        s.record(Progress::Fraction(Stage::Smooth, f64::NAN));
        assert_eq!(s.position(4.0).0, sm);
        s.record(Progress::Fraction(Stage::Smooth, 7.0));
        assert!((s.position(4.0).0 - (sm + 0.55)).abs() < 1e-12);
    }

    #[test]
    fn the_estimate_grows_with_the_area_over_the_spacing_squared() {
        let square = |n: usize, side: f64| {
            let mut pts = Vec::new();
            for k in 0..4 * n {
                let (s, t) = (k / n, (k % n) as f64 / n as f64 * side);
                pts.push(match s {
                    0 => quadpave::Point::new(t, 0.0),
                    1 => quadpave::Point::new(side, t),
                    2 => quadpave::Point::new(side - t, side),
                    _ => quadpave::Point::new(0.0, side - t),
                });
            }
            Domain::from_loops("sq", vec![pts])
        };
        // n segments per side: about n² quads.
        let a = expected_ticks(&square(100, 1.0));
        let b = expected_ticks(&square(200, 3.0));
        assert!(a > 0.0 && (b / a - 4.0).abs() < 1e-9, "{a} {b}");
        assert!((a * STEPS_PER_TICK / 1.3 / 0.7 - 10_000.0).abs() < 1e-6);
        assert_eq!(expected_ticks(&Domain::from_loops("empty", vec![])), 0.0);
    }

    #[test]
    fn the_hook_records_and_drop_joins_the_thread() {
        // Enabled even off a terminal: indicatif's stderr target draws nothing there.
        let b = Bar::start("test".into(), true, 2.0);
        let hook = b.hook().expect("enabled");
        (hook.0)(Progress::Start(Stage::Pave));
        (hook.0)(Progress::Tick);
        let s = b.shared.clone().unwrap();
        assert_eq!(s.ticks.load(Ordering::Relaxed), 1);
        assert_eq!(s.position(2.0).1, "paving");
        drop(b);
        // The hook outlives the bar harmlessly.
        (hook.0)(Progress::Finished);
    }
}
