//! `quadpave mesh`: read a domain, mesh it, write every requested output (all or none).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use quadpave::io::{mesh_to_string, write_atomically, OutputFormat};
use quadpave::quality::{report, QualityReport};
use quadpave::{Error, MeshOptions, QuadMesh, Result, Stats};
use serde::Serialize;

use crate::progress::{expected_ticks, Bar};

/// Everything `quadpave mesh` was asked to do.
#[derive(Debug)]
pub struct MeshJob {
    pub input: PathBuf,
    pub outputs: Vec<PathBuf>,
    pub svg: Option<PathBuf>,
    pub report: bool,
    pub msh22: bool,
    pub cleanup: bool,
    pub smooth: bool,
    pub trace: Option<PathBuf>,
    pub timeout: Option<Duration>,
    pub quiet: bool,
    pub json_report: Option<PathBuf>,
}

/// What one output file will hold.
#[derive(Copy, Clone, Debug, PartialEq)]
enum Content {
    Mesh(OutputFormat),
    JsonReport,
}

/// Stage timings in seconds, for the JSON report: `total` is the meshing pipeline (the
/// stages before it), `quality` the evaluation of the quality report after it.
#[derive(Serialize)]
struct Timings {
    validate: f64,
    pave: f64,
    cleanup: f64,
    smooth: f64,
    check: f64,
    total: f64,
    quality: f64,
}

impl Timings {
    fn new(s: &Stats, quality: Duration) -> Self {
        Timings {
            validate: s.validate.as_secs_f64(),
            pave: s.pave.as_secs_f64(),
            cleanup: s.cleanup.as_secs_f64(),
            smooth: s.smooth.as_secs_f64(),
            check: s.check.as_secs_f64(),
            total: s.total.as_secs_f64(),
            quality: quality.as_secs_f64(),
        }
    }
}

#[derive(Serialize)]
struct JsonReport<'a> {
    input: String,
    domain: &'a str,
    cleanup: bool,
    smooth: bool,
    timings_s: Timings,
    quality: &'a QualityReport,
}

/// Resolve and check every output path before any work, so that a typo fails fast.
fn plan_outputs(job: &MeshJob) -> Result<Vec<(PathBuf, Content)>> {
    let mut plan = Vec::new();
    for p in &job.outputs {
        plan.push((
            p.clone(),
            Content::Mesh(OutputFormat::from_path(p, job.msh22)?),
        ));
    }
    if let Some(p) = &job.svg {
        plan.push((p.clone(), Content::Mesh(OutputFormat::Svg)));
    }
    if let Some(p) = &job.json_report {
        plan.push((p.clone(), Content::JsonReport));
    }
    if plan.is_empty() && !job.report {
        return Err(Error::InvalidOption(
            "nothing to do: give an output file (-o OUT), --svg PIC, --report or --json-report FILE"
                .into(),
        ));
    }
    let input = std::fs::canonicalize(&job.input).ok();
    for (i, (p, _)) in plan.iter().enumerate() {
        if plan[..i].iter().any(|(q, _)| q == p) {
            return Err(Error::InvalidOption(format!(
                "{}: output file given twice",
                p.display()
            )));
        }
        let dir = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return Err(Error::InvalidOption(format!(
                "{}: the output folder '{}' does not exist",
                p.display(),
                dir.display()
            )));
        }
        if input.is_some() && std::fs::canonicalize(p).ok() == input {
            return Err(Error::InvalidOption(format!(
                "{}: the output would overwrite the input file",
                p.display()
            )));
        }
    }
    Ok(plan)
}

/// Write all outputs; if one fails, remove those already written so that a failed run
/// leaves nothing behind.
fn write_all(files: &[(PathBuf, String)]) -> Result<()> {
    for (i, (path, text)) in files.iter().enumerate() {
        if let Err(e) = write_atomically(path, text.as_bytes()) {
            for (done, _) in &files[..i] {
                let _ = std::fs::remove_file(done);
            }
            return Err(e);
        }
    }
    Ok(())
}

fn timings_line(s: &Stats, quality: Duration) -> String {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    format!(
        "timings (ms): validate {:.1}, pave {:.1}, cleanup {:.1}, smooth {:.1}, check {:.1}, total {:.1}; quality report {:.1}",
        ms(s.validate),
        ms(s.pave),
        ms(s.cleanup),
        ms(s.smooth),
        ms(s.check),
        ms(s.total),
        ms(quality)
    )
}

/// Serialize every planned output (before writing any, so a failure leaves no file).
fn render(
    job: &MeshJob,
    mesh: &QuadMesh,
    stats: &Stats,
    domain: &str,
    quality: Option<&QualityReport>,
    quality_time: Duration,
    plan: &[(PathBuf, Content)],
) -> Result<Vec<(PathBuf, String)>> {
    let mut files = Vec::with_capacity(plan.len());
    for (path, content) in plan {
        let text = match (content, quality) {
            (Content::Mesh(format), _) => mesh_to_string(mesh, *format),
            (Content::JsonReport, Some(quality)) => serde_json::to_string_pretty(&JsonReport {
                input: job.input.display().to_string(),
                domain,
                cleanup: job.cleanup,
                smooth: job.smooth,
                timings_s: Timings::new(stats, quality_time),
                quality,
            })
            .map_err(|e| Error::Internal(format!("JSON report: {e}")))?,
            (Content::JsonReport, None) => {
                return Err(Error::Internal(
                    "JSON report without a quality report".into(),
                ))
            }
        };
        files.push((path.clone(), text));
    }
    Ok(files)
}

/// A flag that Ctrl-C sets, so that the mesher stops at its next checkpoint and nothing
/// is written; a second Ctrl-C ends the process at once.
fn cancel_on_ctrl_c() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // Failing to install the handler only loses the clean Ctrl-C exit: not worth an error.
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
    });
    flag
}

/// Run `quadpave mesh`.
pub fn run(job: &MeshJob) -> Result<()> {
    let plan = plan_outputs(job)?;
    let domain = quadpave::io::read_domain(&job.input)?;

    let mut opts = MeshOptions::default();
    opts.cleanup = job.cleanup;
    opts.smooth = job.smooth;
    opts.trace = job.trace.clone();
    opts.timeout = job.timeout;
    opts.cancel = Some(cancel_on_ctrl_c());
    let bar = Bar::start(
        format!(
            "meshing '{}' ({} boundary nodes)",
            domain.name,
            domain.node_count()
        ),
        Bar::wanted(job.quiet),
        expected_ticks(&domain),
    );
    opts.progress = bar.hook();
    let result = quadpave::mesh_with_stats(&domain, &opts);
    drop(bar);
    let (mesh, stats) = result?;

    let wants_quality = job.report || job.json_report.is_some();
    let started = Instant::now();
    let quality = wants_quality.then(|| report(&mesh.points, &mesh.quads));
    let quality_time = started.elapsed();
    let files = render(
        job,
        &mesh,
        &stats,
        &domain.name,
        quality.as_ref(),
        quality_time,
        &plan,
    )?;
    write_all(&files)?;

    if !job.quiet {
        eprintln!(
            "{}: {} quads, {} nodes in {:.3} s",
            domain.name,
            mesh.quads.len(),
            mesh.points.len(),
            stats.total.as_secs_f64()
        );
        for (p, _) in &files {
            eprintln!("wrote {}", p.display());
        }
    }
    if job.report {
        if let Some(q) = &quality {
            print!("{q}");
        }
        println!("{}", timings_line(&stats, quality_time));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(outputs: &[&str]) -> MeshJob {
        MeshJob {
            input: PathBuf::from("in.json"),
            outputs: outputs.iter().map(PathBuf::from).collect(),
            svg: None,
            report: false,
            msh22: false,
            cleanup: true,
            smooth: true,
            trace: None,
            timeout: None,
            quiet: true,
            json_report: None,
        }
    }

    #[test]
    fn outputs_are_checked_before_meshing() {
        let plan = plan_outputs(&job(&["a.msh", "a.vtu"])).unwrap();
        assert_eq!(plan[0].1, Content::Mesh(OutputFormat::Msh41));
        assert_eq!(plan[1].1, Content::Mesh(OutputFormat::Vtu));

        let mut j = job(&["a.msh"]);
        j.msh22 = true;
        j.svg = Some("pic.png".into());
        let plan = plan_outputs(&j).unwrap();
        assert_eq!(plan[0].1, Content::Mesh(OutputFormat::Msh22));
        assert_eq!(
            plan[1].1,
            Content::Mesh(OutputFormat::Svg),
            "--svg ignores the extension"
        );

        let e = plan_outputs(&job(&["a.stl"])).unwrap_err();
        assert!(e.is_input_error() && e.to_string().contains("a.stl"), "{e}");
        let e = plan_outputs(&job(&["a.msh", "a.msh"])).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
        let e = plan_outputs(&job(&["/no/such/folder/a.msh"])).unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        let e = plan_outputs(&job(&[])).unwrap_err();
        assert!(e.to_string().contains("nothing to do"), "{e}");
    }

    #[test]
    fn a_failed_write_removes_the_earlier_outputs() {
        let dir = std::env::temp_dir().join(format!("quadpave-cli-write-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ok = dir.join("first.txt");
        let bad = dir.join("missing-folder").join("second.txt");
        let e = write_all(&[(ok.clone(), "x".into()), (bad, "y".into())]).unwrap_err();
        assert!(e.is_input_error(), "{e}");
        assert!(!ok.exists(), "the first output must be removed again");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
