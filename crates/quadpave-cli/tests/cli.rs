//! End-to-end tests of the `quadpave` binary: exit codes, messages, outputs on disk.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_quadpave");

fn domains_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/domains")
}

fn domain(name: &str) -> PathBuf {
    domains_dir().join(format!("{name}.json"))
}

/// Run the binary. `mesh` runs get a time-out so that a mesher that loops fails the test
/// (exit code 3) instead of hanging the suite.
fn run(args: &[&str]) -> Output {
    let mut cmd = Command::new(BIN);
    cmd.args(args);
    if args.first() == Some(&"mesh") && !args.contains(&"--timeout") {
        cmd.args(["--timeout", "120"]);
    }
    cmd.output().expect("the quadpave binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh empty folder for one test's files.
fn scratch(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadpave-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A user mistake: exit code 2, one located `error:` line, no panic trace.
fn assert_input_error(o: &Output, must_mention: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    for m in must_mention {
        assert!(
            err.to_lowercase().contains(&m.to_lowercase()),
            "'{m}' not in: {err}"
        );
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn loop_sizes(file: &Path) -> Vec<usize> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    v["loops"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_array().unwrap().len())
        .collect()
}

#[test]
fn check_describes_every_benchmark_domain() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(domains_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "benchmark domains missing: {files:?}");
    for f in files {
        let o = run(&["check", "--json", s(&f)]);
        let is_odd = f.file_stem().unwrap() == "odd";
        let info: serde_json::Value = serde_json::from_slice(&o.stdout)
            .unwrap_or_else(|e| panic!("{}: no JSON ({e}); stderr: {}", f.display(), stderr(&o)));
        let sizes = loop_sizes(&f);
        let got: Vec<usize> = info["loops"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["nodes"].as_u64().unwrap() as usize)
            .collect();
        assert_eq!(got, sizes, "{}", f.display());
        assert_eq!(
            info["nodes"].as_u64().unwrap() as usize,
            sizes.iter().sum::<usize>()
        );
        assert_eq!(info["loops"][0]["orientation"], "ccw", "{}", f.display());
        for l in &info["loops"].as_array().unwrap()[1..] {
            assert_eq!(
                l["orientation"],
                "cw",
                "{}: holes are clockwise",
                f.display()
            );
        }
        assert!(info["area"].as_f64().unwrap() > 0.0);
        if is_odd {
            assert_eq!(info["parity"], "odd");
            assert_eq!(info["valid"], false);
            assert_input_error(&o, &["odd number of boundary nodes: 81"]);
        } else {
            assert_eq!(info["parity"], "even", "{}", f.display());
            assert_eq!(o.status.code(), Some(0), "{}: {}", f.display(), stderr(&o));
            assert_eq!(info["valid"], true);
        }
    }
}

#[test]
fn check_prints_a_readable_table() {
    let o = run(&["check", s(&domain("three_circles"))]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        out.contains("4 loop(s), 378 boundary nodes (even)"),
        "{out}"
    );
    assert!(
        out.contains("outer") && out.contains("hole") && out.contains("OK"),
        "{out}"
    );

    let o = run(&["check", s(&domain("odd"))]);
    assert!(
        stdout(&o).contains("81 boundary nodes (odd)"),
        "{}",
        stdout(&o)
    );
    assert_input_error(&o, &["odd"]);
}

#[test]
fn every_example_geometry_checks_out() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let examples: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    assert!(!examples.is_empty(), "no examples/*.toml");
    for f in examples {
        let o = run(&["check", "--json", s(&f)]);
        assert_eq!(o.status.code(), Some(0), "{}: {}", f.display(), stderr(&o));
        let info: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(info["parity"], "even", "{}", f.display());
        assert!(info["nodes"].as_u64().unwrap() >= 4);
    }
}

#[test]
fn missing_and_unknown_inputs_are_input_errors() {
    let dir = scratch("missing");
    let out = dir.join("m.msh");
    let o = run(&["mesh", "/no/such/domain.json", "-o", s(&out)]);
    assert_input_error(&o, &["/no/such/domain.json"]);
    let o = run(&["check", s(&dir.join("domain.stl"))]);
    assert_input_error(&o, &["domain.stl"]);
    let o = run(&["quality", s(&domain("pit"))]);
    assert_input_error(&o, &[".json"]);
    assert!(!out.exists());
}

#[test]
fn malformed_json_is_located() {
    let dir = scratch("malformed");
    let bad = dir.join("bad.json");
    // A missing colon on line 2: a syntax error whatever the file was meant to be.
    std::fs::write(
        &bad,
        "{\"name\": \"bad\",\n \"loops\" [[[0, 0], [1, 0], [1, 1], [0, 1]]]}\n",
    )
    .unwrap();
    let out = dir.join("bad.msh");
    let o = run(&["mesh", s(&bad), "-o", s(&out)]);
    // file:line:column of the mistake.
    assert_input_error(&o, &[&format!("{}:2:", bad.display())]);
    assert!(!out.exists(), "no output after an input error");
}

#[test]
fn odd_domain_fails_clearly_and_writes_nothing() {
    let dir = scratch("odd");
    let out = dir.join("odd.msh");
    let pic = dir.join("odd.svg");
    let o = run(&["mesh", s(&domain("odd")), "-o", s(&out), "--svg", s(&pic)]);
    assert_input_error(&o, &["odd"]);
    assert!(!out.exists() && !pic.exists());
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "no temporary files left"
    );
}

#[test]
fn bad_options_fail_before_meshing() {
    let dir = scratch("options");
    let good = dir.join("a.msh");
    let o = run(&[
        "mesh",
        s(&domain("pit")),
        "-o",
        s(&good),
        "-o",
        s(&dir.join("a.stl")),
    ]);
    assert_input_error(&o, &["a.stl", "unknown output format"]);
    let o = run(&["mesh", s(&domain("pit")), "-o", s(&dir.join("nope/a.msh"))]);
    assert_input_error(&o, &["does not exist"]);
    let o = run(&["mesh", s(&domain("pit"))]);
    assert_input_error(&o, &["nothing to do"]);
    let o = run(&["mesh", s(&domain("pit")), "-o", s(&good), "--timeout", "-3"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("positive"), "{}", stderr(&o));
    assert!(!good.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn help_is_there_for_every_command() {
    for cmd in [
        &["--help"][..],
        &["mesh", "--help"],
        &["check", "--help"],
        &["quality", "--help"],
    ] {
        let o = run(cmd);
        assert_eq!(o.status.code(), Some(0));
        assert!(stdout(&o).contains("Usage: quadpave"), "{}", stdout(&o));
    }
    let o = run(&["mesh"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a missing argument is a usage error"
    );
}

// ---- meshing: these need the paver ------------------------------------------------------

#[test]
fn mesh_writes_every_output_and_the_report() {
    let dir = scratch("mesh");
    let (msh, vtu, pic, rep) = (
        dir.join("pit.msh"),
        dir.join("pit.vtu"),
        dir.join("pit.svg"),
        dir.join("pit-report.json"),
    );
    let o = run(&[
        "mesh",
        s(&domain("pit")),
        "-o",
        s(&msh),
        "-o",
        s(&vtu),
        "--svg",
        s(&pic),
        "--json-report",
        s(&rep),
        "--report",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "--quiet: {}", stderr(&o));
    for f in [&msh, &vtu, &pic, &rep] {
        assert!(
            std::fs::metadata(f).map(|m| m.len() > 0).unwrap_or(false),
            "{}",
            f.display()
        );
    }
    assert!(std::fs::read_to_string(&msh)
        .unwrap()
        .contains("$MeshFormat\n4.1"));
    assert!(std::fs::read_to_string(&pic).unwrap().contains("<svg"));
    let report = stdout(&o);
    assert!(
        report.contains("QEAS") && report.contains("timings"),
        "{report}"
    );

    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap();
    let quads = r["quality"]["elements"].as_u64().unwrap();
    assert!(quads > 0);
    assert!(r["timings_s"]["total"].as_f64().unwrap() > 0.0);
    assert!(r["timings_s"]["quality"].as_f64().unwrap() > 0.0);
    assert_eq!(r["quality"]["invalid_elements"], 0);
    // The whole boundary is kept: 146 boundary nodes.
    assert_eq!(r["quality"]["boundary_nodes"], 146);

    // Reading our own outputs back gives the same report.
    for f in [&msh, &vtu] {
        let q = run(&["quality", "--json", s(f)]);
        assert_eq!(q.status.code(), Some(0), "{}: {}", f.display(), stderr(&q));
        let back: serde_json::Value = serde_json::from_slice(&q.stdout).unwrap();
        assert_eq!(back["elements"].as_u64(), Some(quads), "{}", f.display());
        assert_eq!(
            back["irregular_interior_nodes"],
            r["quality"]["irregular_interior_nodes"]
        );
        let (a, b) = (
            back["max_qeas"].as_f64().unwrap(),
            r["quality"]["max_qeas"].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-6, "{}: QEAS max {a} vs {b}", f.display());
    }
}

/// Every shared domain (`odd` gets its error, `scale_1e6` is left to the benchmark command:
/// a minute in a debug build) and every example meshes through the command line: exit 0
/// means the pipeline's final check passed (all-quad, conforming, no inverted element,
/// boundary nodes identical, area kept); the report confirms it and counts the boundary.
#[test]
fn every_shared_domain_and_example_meshes() {
    let dir = scratch("every");
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(domains_dir())
        .unwrap()
        .chain(std::fs::read_dir(&examples).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json" || e == "toml"))
        .filter(|p| !["odd", "scale_1e6"].contains(&p.file_stem().unwrap().to_str().unwrap()))
        .collect();
    inputs.sort();
    assert!(inputs.len() >= 17, "{inputs:?}");
    for f in inputs {
        let (out, rep) = (dir.join("m.msh"), dir.join("r.json"));
        let o = run(&[
            "mesh",
            s(&f),
            "-o",
            s(&out),
            "--json-report",
            s(&rep),
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}: {}", f.display(), stderr(&o));
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap();
        assert_eq!(r["quality"]["invalid_elements"], 0, "{}", f.display());
        assert!(r["quality"]["elements"].as_u64().unwrap() > 0);
        if f.extension().is_some_and(|e| e == "json") {
            let nodes: usize = loop_sizes(&f).iter().sum();
            assert_eq!(r["quality"]["boundary_nodes"], nodes, "{}", f.display());
        }
    }
}

#[test]
fn msh22_flag_writes_the_legacy_format() {
    let dir = scratch("msh22");
    let msh = dir.join("sliver.msh");
    let o = run(&[
        "mesh",
        s(&domain("sliver")),
        "-o",
        s(&msh),
        "--msh22",
        "--no-cleanup",
        "--no-smooth",
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&msh).unwrap();
    assert!(
        text.starts_with("$MeshFormat\n2.2"),
        "{}",
        &text[..text.len().min(80)]
    );
    let q = run(&["quality", s(&msh)]);
    assert_eq!(q.status.code(), Some(0), "{}", stderr(&q));
    assert!(stdout(&q).contains("QEAS"), "{}", stdout(&q));
}

#[test]
fn timeout_cancels_and_writes_nothing() {
    let dir = scratch("timeout");
    let out = dir.join("big.msh");
    let o = run(&[
        "mesh",
        s(&domain("scale_1e6")),
        "-o",
        s(&out),
        "--timeout",
        "0.001",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("error: cancelled"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[cfg(unix)]
#[test]
fn ctrl_c_cancels_cleanly_and_writes_nothing() {
    let dir = scratch("ctrlc");
    let out = dir.join("big.msh");
    let child = Command::new(BIN)
        .args([
            "mesh",
            s(&domain("scale_1e6")),
            "-o",
            s(&out),
            "--timeout",
            "120",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("error: cancelled: interrupted"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}
