//! The bad input catalogue through the binary: `quadpave mesh FILE -o out.msh --svg pic.svg`
//! on every bad file must exit with code 2, print the library's message on one `error:` line
//! (no panic, no backtrace), and leave no output or temporary file behind; `quadpave check`
//! gives the same message and exit code.

#[path = "../../quadpave/tests/bad_input_cases/mod.rs"]
mod bad_input_cases;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use bad_input_cases::{cases, repo};

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "quadpave-bad-input-cli-{test}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `quadpave mesh <input> -o out.msh --svg pic.svg`, run in `dir`.
fn mesh(dir: &Path, input: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadpave"))
        .current_dir(dir)
        .args([
            "mesh",
            input,
            "-o",
            "out.msh",
            "--svg",
            "pic.svg",
            "--timeout",
            "60",
        ])
        .output()
        .expect("run quadpave")
}

/// Names of the files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn every_bad_file_exits_2_with_the_message_and_writes_nothing() {
    let mut failures = Vec::new();
    for case in cases() {
        let dir = scratch(case.name);
        std::fs::write(dir.join(&case.file), &case.bytes).unwrap();
        // The message the library gives for the same file (its folder removed: the CLI is
        // given the bare file name).
        let expected = match quadpave::io::read_domain(&dir.join(&case.file)) {
            Ok(_) => panic!("{}: the library reads it as a valid domain", case.name),
            Err(e) => e.to_string().replace(&format!("{}/", dir.display()), ""),
        };
        let o = mesh(&dir, &case.file);
        let err = String::from_utf8_lossy(&o.stderr);
        if o.status.code() != Some(2) {
            failures.push(format!(
                "{}: exit code {:?}: {err}",
                case.name,
                o.status.code()
            ));
        }
        if err != format!("error: {expected}\n") {
            failures.push(format!(
                "{}: stderr {err:?}, expected the message {expected:?}",
                case.name
            ));
        }
        // `quadpave check` gives the same message (the same point numbers) and exit code.
        let c = Command::new(env!("CARGO_BIN_EXE_quadpave"))
            .current_dir(&dir)
            .args(["check", &case.file])
            .output()
            .expect("run quadpave");
        let cerr = String::from_utf8_lossy(&c.stderr);
        if c.status.code() != Some(2) || cerr != format!("error: {expected}\n") {
            failures.push(format!(
                "{}: check exits {:?} with {cerr:?}, expected {expected:?}",
                case.name,
                c.status.code()
            ));
        }
        let left = listing(&dir);
        if left != [case.file.clone()] {
            failures.push(format!("{}: files left behind: {left:?}", case.name));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_missing_input_file_is_an_input_error() {
    let dir = scratch("missing");
    let o = mesh(&dir, "no_such_file.json");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: no_such_file.json: "), "{err}");
    assert!(err.contains("No such file"), "{err}");
    assert!(listing(&dir).is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A valid domain that the mesher fails on (an internal error, exit code 1) leaves nothing
/// behind either. The input is a saved mesher failure; if the mesher learns to mesh it, the
/// run must succeed and write both files instead.
#[test]
fn a_mesher_failure_writes_nothing() {
    let dir = scratch("internal");
    let src = repo().join("crates/quadpave/tests/fixtures/fuzz/pit_offset_1e8.json");
    std::fs::copy(&src, dir.join("far.json")).unwrap();
    let o = mesh(&dir, "far.json");
    let err = String::from_utf8_lossy(&o.stderr);
    match o.status.code() {
        Some(1) => {
            assert!(err.starts_with("error: internal error"), "{err}");
            assert_eq!(listing(&dir), ["far.json"], "{err}");
        }
        Some(0) => assert_eq!(listing(&dir), ["far.json", "out.msh", "pic.svg"]),
        other => panic!("exit code {other:?}: {err}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
