//! `quadpave`: the command-line front end of the quadpave all-quad mesher.
//!
//! Exit codes: 0 success, 1 internal error (a bug: please report it), 2 bad input (file,
//! domain or option: the message says what and where), 3 cancelled (time-out or Ctrl-C).

mod check;
mod mesh_cmd;
mod progress;
mod quality_cmd;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Parser, Subcommand};
use quadpave::Error;

const AFTER_HELP: &str = "\
Input formats (by extension): .toml / .json geometry files (curves with sizing and tags),
.json boundary nodes ({\"loops\": [[[x, y], ...], ...]}), Triangle .poly, Gmsh .msh (1D).
Output formats (by extension): .msh (Gmsh 4.1, or 2.2 with --msh22), .vtu, .inp (Abaqus),
.json, .svg.

Exit codes: 0 ok, 1 internal error (please report it with the input), 2 bad input or
option, 3 cancelled (time-out or Ctrl-C).

Examples:
  quadpave check plate.toml
  quadpave mesh plate.toml -o plate.msh -o plate.vtu --svg plate.svg --report
  quadpave quality other_mesher.msh --json";

/// All-quadrilateral 2D meshes by improved paving: boundary nodes kept exactly, boundary
/// tags carried into the output.
#[derive(Parser, Debug)]
#[command(name = "quadpave", version, after_help = AFTER_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Mesh a domain with quadrilaterals and write the mesh.
    Mesh(MeshArgs),
    /// Check a domain file without meshing: loops, node counts, orientation, parity,
    /// spacing, tags and area.
    Check(CheckArgs),
    /// Quality report of an existing quad mesh (.msh 2.2/4.1 or .vtu, from any mesher).
    Quality(QualityArgs),
}

#[derive(Args, Debug)]
struct MeshArgs {
    /// Domain file: .toml/.json geometry, .json boundary nodes, .poly or .msh (1D mesh).
    input: PathBuf,
    /// Output mesh file; the format follows the extension (.msh, .vtu, .inp, .json, .svg).
    /// Repeat for several formats. Nothing is written if meshing fails.
    #[arg(short, long = "output", value_name = "OUT")]
    output: Vec<PathBuf>,
    /// Also draw the mesh as an SVG picture to this file.
    #[arg(long, value_name = "PIC")]
    svg: Option<PathBuf>,
    /// Print the quality report (QEAS histogram, angles, irregular nodes) and stage timings.
    #[arg(long)]
    report: bool,
    /// Write .msh files in the legacy Gmsh 2.2 format instead of 4.1.
    #[arg(long)]
    msh22: bool,
    /// Skip the topological clean-up after paving.
    #[arg(long)]
    no_cleanup: bool,
    /// Skip the final smoothing.
    #[arg(long)]
    no_smooth: bool,
    /// Write the paving steps to this JSON-lines file: the elements each step makes and the
    /// front, at every step while it is small (for debugging the mesher).
    #[arg(long, value_name = "TRACE.json")]
    trace: Option<PathBuf>,
    /// Give up after this many seconds (exit code 3, nothing written). Ctrl-C also stops cleanly.
    #[arg(long, value_name = "SECS", value_parser = parse_seconds, allow_hyphen_values = true)]
    timeout: Option<Duration>,
    /// Print nothing but errors (and the report if asked for); no progress indicator.
    #[arg(short, long)]
    quiet: bool,
    /// Write the quality report and timings as JSON to this file.
    #[arg(long, value_name = "FILE")]
    json_report: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct CheckArgs {
    /// Domain file: .toml/.json geometry, .json boundary nodes, .poly or .msh (1D mesh).
    input: PathBuf,
    /// Print the description as JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct QualityArgs {
    /// Quad mesh file: Gmsh .msh (2.2 or 4.1, ASCII) or VTK .vtu.
    mesh: PathBuf,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// A positive, finite number of seconds.
fn parse_seconds(s: &str) -> Result<Duration, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of seconds"))?;
    if !(v.is_finite() && v > 0.0) {
        return Err(format!(
            "the time-out must be a positive number of seconds, not {s}"
        ));
    }
    Duration::try_from_secs_f64(v).map_err(|e| format!("time-out {s}: {e}"))
}

/// Process exit codes (see the module docs).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Exit {
    Ok = 0,
    Internal = 1,
    Input = 2,
    Cancelled = 3,
}

fn exit_for(e: &Error) -> Exit {
    if e.is_input_error() {
        Exit::Input
    } else if matches!(e, Error::Cancelled(_)) {
        Exit::Cancelled
    } else {
        Exit::Internal
    }
}

fn run(cli: Cli) -> quadpave::Result<()> {
    match cli.command {
        Command::Mesh(a) => mesh_cmd::run(&mesh_cmd::MeshJob {
            input: a.input,
            outputs: a.output,
            svg: a.svg,
            report: a.report,
            msh22: a.msh22,
            cleanup: !a.no_cleanup,
            smooth: !a.no_smooth,
            trace: a.trace,
            timeout: a.timeout,
            quiet: a.quiet,
            json_report: a.json_report,
        }),
        Command::Check(a) => check::run(&a.input, a.json),
        Command::Quality(a) => quality_cmd::run(&a.mesh, a.json),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // A panic is always our bug: report it like an internal error, not as a raw trace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal error (please report this with the input): {info}");
    }));
    let code = match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => Exit::Ok,
        Ok(Err(e)) => {
            eprintln!("error: {e}");
            exit_for(&e)
        }
        Err(_) => Exit::Internal,
    };
    ExitCode::from(code as u8)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn seconds_are_parsed_and_checked() {
        assert_eq!(parse_seconds("1.5"), Ok(Duration::from_millis(1500)));
        for bad in ["0", "-1", "nan", "inf", "abc", ""] {
            assert!(parse_seconds(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn exit_codes_follow_the_error_kind() {
        assert_eq!(exit_for(&Error::InvalidDomain("x".into())), Exit::Input);
        assert_eq!(exit_for(&Error::InvalidOption("x".into())), Exit::Input);
        assert_eq!(exit_for(&Error::Internal("x".into())), Exit::Internal);
        assert_eq!(exit_for(&Error::Cancelled("x".into())), Exit::Cancelled);
    }
}
