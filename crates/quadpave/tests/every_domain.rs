//! Every shared domain and every example meshes through the library, checked independently
//! of the pipeline's own final check: all-quad, conforming, no inverted element, the
//! boundary nodes identical, the area kept ([`quadpave::mesh::check_mesh`]). `odd` must be
//! refused with its clear error; `scale_1e6` is left to the benchmark command
//! (`pave_domains`, `scripts/bench.sh`): it takes about a minute in a debug build.
use quadpave::mesh::check_mesh;
use quadpave::{Error, MeshOptions};
use std::path::{Path, PathBuf};

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

#[test]
fn every_shared_domain_and_example_meshes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = files(&root.join("../../../shared/domains"), "json");
    let examples = files(&root.join("../../examples"), "toml");
    assert!(shared.len() >= 11 && examples.len() >= 8);
    for f in shared.iter().chain(&examples) {
        let name = f.file_stem().unwrap().to_str().unwrap();
        if name == "scale_1e6" {
            continue;
        }
        let read = quadpave::io::read_domain(f);
        if name == "odd" {
            let e = read.expect_err("odd.json must be refused");
            assert!(matches!(e, Error::InvalidDomain(_)), "{e}");
            assert!(
                e.to_string().contains("odd number of boundary nodes"),
                "{e}"
            );
            continue;
        }
        let d = read.unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let m = quadpave::mesh(&d, &MeshOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        check_mesh(&m.points, &m.quads, Some(&d)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.n_boundary_nodes, d.node_count(), "{name}");
        assert!(!m.quads.is_empty());
    }
}
