//! # quadpave — all-quadrilateral 2D meshing by improved paving
//!
//! An implementation of the improved paving method of Zhao et al. (2013), after Blacker &
//! Stephenson's paving (1991). The pipeline, and where each step lives:
//!
//! | # | step | module |
//! |---|------|--------|
//! | 0 | read and validate the input (geometry file, boundary nodes, `.poly`, Gmsh 1D mesh) | [`io`], [`validate`] |
//! | 1 | discretize the permanent boundary (even node count, graded spacing) | [`boundary`] |
//! | 2 | paving front as linked loops; node classes (end/side/corner/reversal) and edge states (1-1, 1-0, 0-1, 0-0) | [`front`], [`classify`] |
//! | 3 | size control on the current and the other loops (eq. 1, the 1.5 rules, pausing) | [`size`], [`pave`] |
//! | 3 | the special transition element (Fig. 4b) where a fine front nears a coarse one | [`transition`] |
//! | 3 | element generation from the chosen paving edge | [`generate`] |
//! | 4 | local intersection detection and single-element resolution | [`intersect`] |
//! | 5 | pre-adjustment: seam, transition seam, transplit seam | [`seam`] |
//! | 6 | closure of small loops (2/4/6 templates, general even-loop closure) | [`closure`] |
//! |   | the paving driver that runs steps 2–6 | [`pave`] |
//! | 7 | topological clean-up | [`cleanup`] |
//! | 8 | Laplacian + optimization-based smoothing | [`smooth`] |
//! | 9 | quality report (QEAS, Table 1 histogram) and validity check | [`quality`], [`mesh::check_mesh`] |
//! | 10 | writers (MSH 4.1/2.2, VTU, Abaqus INP, JSON, SVG) | [`io`] |
//!
//! The mesh model is [`mesh::Mesh`] (working, with adjacency) and [`mesh::QuadMesh`]
//! (plain arrays). Every sidedness or crossing decision uses exact predicates ([`geom`]).
//!
//! ```no_run
//! let domain = quadpave::io::read_domain("examples/three_circles.toml".as_ref())?;
//! let mesh = quadpave::mesh(&domain, &quadpave::MeshOptions::default())?;
//! println!("{} quads", mesh.quads.len());
//! # Ok::<(), quadpave::Error>(())
//! ```

pub mod boundary;
pub mod classify;
pub mod cleanup;
pub mod closure;
pub mod domain;
pub mod error;
pub mod front;
pub mod generate;
pub mod geom;
pub mod intersect;
pub mod io;
pub mod mesh;
pub mod pave;
pub mod quality;
pub mod seam;
pub mod size;
pub mod smooth;
pub mod testing;
pub mod trace;
pub mod transition;
pub mod validate;

pub use domain::{BoundaryLoop, Domain, TagId};
pub use error::{Error, Result};
pub use geom::Point;
pub use mesh::{Mesh, QuadMesh};

use std::time::{Duration, Instant};

/// Options of the whole meshing pipeline.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct MeshOptions {
    /// Run the topological clean-up (step 7).
    pub cleanup: bool,
    /// Run the final smoothing (step 8).
    pub smooth: bool,
    /// Write the paving steps as a JSON event log (debug trace, [`trace`]).
    pub trace: Option<std::path::PathBuf>,
    /// Give up with [`Error::Cancelled`] after this long.
    pub timeout: Option<Duration>,
    /// Set to `true` from another thread to stop with [`Error::Cancelled`] (Ctrl-C in the
    /// Python bindings and the CLI). Polled with [`MeshOptions::checkpoint`].
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Check the paving front's invariants after every step (debug builds only; slow).
    pub check_front: bool,
    /// Called as the pipeline advances (see [`Progress`]); for progress bars. Cheap calls
    /// from the meshing thread: the callback should only store what it is given.
    pub progress: Option<ProgressFn>,
}

/// A stage of the pipeline, as reported to [`MeshOptions::progress`].
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Stage {
    Validate,
    Pave,
    Cleanup,
    Smooth,
    Check,
}

/// What the pipeline reports to [`MeshOptions::progress`].
#[derive(Copy, Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Progress {
    /// A stage starts.
    Start(Stage),
    /// Fraction (0 to 1) of the current stage done, where the stage can tell.
    Fraction(Stage, f64),
    /// Another [`MeshOptions::checkpoint`] passed: a unit of work (a few thousand paving
    /// steps) in a stage that cannot tell its fraction.
    Tick,
    /// The run is over (done or failed).
    Finished,
}

/// A progress callback (shared, thread-safe).
#[derive(Clone)]
pub struct ProgressFn(pub std::sync::Arc<dyn Fn(Progress) + Send + Sync>);

impl ProgressFn {
    pub fn new(f: impl Fn(Progress) + Send + Sync + 'static) -> Self {
        ProgressFn(std::sync::Arc::new(f))
    }
}

impl std::fmt::Debug for ProgressFn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ProgressFn(..)")
    }
}

impl MeshOptions {
    /// `Err(Error::Cancelled)` once the cancel flag is set or `timeout` has passed since
    /// `started`; long-running steps call this now and then (cheap: one atomic load).
    pub fn checkpoint(&self, started: Instant) -> Result<()> {
        self.report(Progress::Tick);
        if let Some(c) = &self.cancel {
            if c.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(Error::Cancelled("interrupted".into()));
            }
        }
        match self.timeout {
            Some(t) if started.elapsed() > t => Err(Error::Cancelled(format!(
                "time-out after {:.3} s",
                t.as_secs_f64()
            ))),
            _ => Ok(()),
        }
    }

    /// Pass `p` to the progress callback, if there is one.
    #[inline]
    pub fn report(&self, p: Progress) {
        if let Some(f) = &self.progress {
            (f.0)(p);
        }
    }
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions {
            cleanup: true,
            smooth: true,
            trace: None,
            timeout: None,
            cancel: None,
            check_front: false,
            progress: None,
        }
    }
}

/// Wall-clock time of each pipeline stage.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    pub validate: Duration,
    pub pave: Duration,
    pub cleanup: Duration,
    pub smooth: Duration,
    pub check: Duration,
    pub total: Duration,
    /// Paving strategies tried (1 unless the first failed; see `pave::Strategy`).
    pub attempts: u32,
}

/// Mesh a domain: validate, pave, clean up, smooth, check. The result has passed
/// [`mesh::check_mesh`]; a mesh that fails it is reported as [`Error::Internal`], never returned.
pub fn mesh(domain: &Domain, opts: &MeshOptions) -> Result<QuadMesh> {
    mesh_with_stats(domain, opts).map(|(m, _)| m)
}

/// [`mesh`], also returning the time of each stage.
pub fn mesh_with_stats(domain: &Domain, opts: &MeshOptions) -> Result<(QuadMesh, Stats)> {
    let r = run_pipeline(domain, opts);
    opts.report(Progress::Finished);
    r
}

fn run_pipeline(domain: &Domain, opts: &MeshOptions) -> Result<(QuadMesh, Stats)> {
    let t0 = Instant::now();
    let mut stats = Stats::default();
    opts.report(Progress::Start(Stage::Validate));
    validate::validate(domain)?;
    stats.validate = t0.elapsed();
    // Far from the origin the domain is meshed moved near it (exactly) and moved back.
    let shift = domain.origin_shift();
    let moved = (shift != Point::new(0.0, 0.0)).then(|| domain.translated(shift));
    let local = moved.as_ref().unwrap_or(domain);
    // An internal failure of one paving strategy is retried with the next (see
    // `pave::Strategy`); input errors, time-outs and cancellation end the run.
    let mut attempt = 0;
    loop {
        let strategy = pave::Strategy::ALL[attempt];
        attempt += 1;
        stats.attempts = attempt as u32;
        match pave_to_mesh(local, opts, strategy, t0, &mut stats)
            .and_then(|m| moved_back(m, domain, shift))
        {
            Err(Error::Internal(_)) if attempt < pave::Strategy::ALL.len() => continue,
            r => {
                stats.total = t0.elapsed();
                return r.map(|m| (m, stats));
            }
        }
    }
}

/// A mesh of `domain` moved by `-shift`, moved back; its boundary nodes are set to the
/// domain's own (the same bits: the move is exact) and the mesh is checked again where it
/// now lies (rounding the interior nodes back could flatten an element of a mesh whose
/// elements are near the coordinates' precision).
fn moved_back(mut mesh: QuadMesh, domain: &Domain, shift: Point) -> Result<QuadMesh> {
    if shift == Point::new(0.0, 0.0) {
        return Ok(mesh);
    }
    for p in &mut mesh.points {
        *p = *p + shift;
    }
    for (p, q) in mesh.points.iter_mut().zip(domain.boundary_points()) {
        debug_assert_eq!(*p, q, "the origin shift is exact");
        *p = q;
    }
    mesh.sanity_check(domain).map_err(|d| {
        Error::Internal(format!(
            "the mesh of '{}', meshed near the origin, is invalid moved back by ({}, {}): {d}",
            domain.name, shift.x, shift.y
        ))
    })?;
    Ok(mesh)
}

/// Steps 2–9 with one paving strategy.
fn pave_to_mesh(
    domain: &Domain,
    opts: &MeshOptions,
    strategy: pave::Strategy,
    t0: Instant,
    stats: &mut Stats,
) -> Result<QuadMesh> {
    let t = Instant::now();
    opts.report(Progress::Start(Stage::Pave));
    let mut work = pave::pave_with(domain, opts, strategy, t0)?;
    stats.pave = t.elapsed();

    if opts.cleanup {
        let t = Instant::now();
        opts.report(Progress::Start(Stage::Cleanup));
        cleanup::cleanup(&mut work);
        stats.cleanup = t.elapsed();
    }
    if opts.smooth {
        let t = Instant::now();
        opts.report(Progress::Start(Stage::Smooth));
        smooth::smooth(&mut work, &smooth::SmoothOptions::default());
        stats.smooth = t.elapsed();
    }

    let t = Instant::now();
    opts.report(Progress::Start(Stage::Check));
    let out = work.compact();
    out.sanity_check(domain).map_err(|d| {
        Error::Internal(format!(
            "the finished mesh of '{}' is invalid: {d}",
            domain.name
        ))
    })?;
    stats.check = t.elapsed();
    Ok(out)
}
