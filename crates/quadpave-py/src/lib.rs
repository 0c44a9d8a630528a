//! `quadpave._quadpave`: the compiled core of the Python package `quadpave`.
//!
//! Thin functions over the Rust crate; the Python layer (`python/quadpave/__init__.py`)
//! gives them the user-facing shape. Domains and meshes cross the boundary as dicts of
//! numpy arrays (`domain_to_py` / `mesh_to_py` layouts), so the Python objects stay plain,
//! picklable and easy to build by hand. Every entry point turns Rust errors into the
//! `quadpave` exceptions and panics into `MeshingError`.

mod convert;
mod errors;
mod geometry;
mod run;

use std::path::PathBuf;
use std::time::Duration;

use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadpave::io::{self, geometry as geometry_file};
use quadpave::{Domain, MeshOptions, QuadMesh};

use convert::MeshArrays;
use errors::{guard, invalid, to_py};

/// Fetch a required key of a dict made by the Python layer.
fn item<'py, T: FromPyObjectOwned<'py>>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<T> {
    match d.get_item(key)? {
        Some(v) => v.extract::<T>().map_err(Into::into),
        None => Err(invalid(d.py(), format!("missing '{key}'"))),
    }
}

/// Rebuild a Rust `Domain` from a `domain_to_py` dict.
fn domain_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Domain> {
    let py = d.py();
    let loops: Vec<PyReadonlyArray2<f64>> = item(d, "loops")?;
    let tags: Vec<PyReadonlyArray1<i64>> = item(d, "edge_tags")?;
    convert::domain(
        py,
        &loops,
        &tags,
        item(d, "tags")?,
        item(d, "region")?,
        item(d, "name")?,
    )
}

/// Rebuild a Rust `QuadMesh` from a `mesh_to_py` dict.
fn mesh_from_dict(d: &Bound<'_, PyDict>) -> PyResult<QuadMesh> {
    let points: PyReadonlyArray2<f64> = item(d, "points")?;
    let quads: PyReadonlyArray2<i64> = item(d, "quads")?;
    let boundary_edges: PyReadonlyArray2<i64> = item(d, "boundary_edges")?;
    let boundary_tags: PyReadonlyArray1<i64> = item(d, "boundary_tags")?;
    convert::mesh_from_py(
        d.py(),
        MeshArrays {
            points: &points,
            quads: &quads,
            boundary_edges: &boundary_edges,
            boundary_tags: &boundary_tags,
            tag_names: item(d, "tag_names")?,
            region: item(d, "region")?,
            n_boundary_nodes: item(d, "n_boundary_nodes")?,
        },
    )
}

/// Normalize a domain dict: check the arrays, orient the loops (outer CCW, holes CW) and,
/// if `validate`, run the full domain validation. Returns the normalized dict.
#[pyfunction]
#[pyo3(signature = (domain, validate = true))]
fn normalize_domain<'py>(
    domain: &Bound<'py, PyDict>,
    validate: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let py = domain.py();
    guard(py, || {
        let d = domain_from_dict(domain)?;
        if validate {
            py.detach(|| quadpave::validate::validate(&d))
                .map_err(|e| to_py(py, e))?;
        }
        convert::domain_to_py(py, &d)
    })
}

/// Read a domain from any supported input file (geometry TOML/JSON, boundary-node JSON,
/// `.poly`, Gmsh `.msh` 1D mesh); validated unless `validate` is false.
#[pyfunction]
#[pyo3(signature = (path, validate = true))]
fn read_domain(py: Python<'_>, path: PathBuf, validate: bool) -> PyResult<Bound<'_, PyDict>> {
    guard(py, || {
        let d = py
            .detach(|| {
                if validate {
                    io::read_domain(&path)
                } else {
                    io::read_domain_unvalidated(&path)
                }
            })
            .map_err(|e| to_py(py, e))?;
        convert::domain_to_py(py, &d)
    })
}

/// Parse and discretize a geometry description (`syntax` "json" or "toml"); `label` names
/// it in error messages. Not validated (call `normalize_domain`).
#[pyfunction]
#[pyo3(signature = (text, syntax = "json", label = "<python>"))]
fn parse_geometry<'py>(
    py: Python<'py>,
    text: &str,
    syntax: &str,
    label: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let syntax = match syntax {
        "json" => geometry_file::Syntax::Json,
        "toml" => geometry_file::Syntax::Toml,
        other => {
            return Err(invalid(
                py,
                format!("unknown geometry syntax '{other}' (expected 'json' or 'toml')"),
            ))
        }
    };
    guard(py, || {
        let d = geometry_file::parse(text, syntax, label).map_err(|e| to_py(py, e))?;
        convert::domain_to_py(py, &d)
    })
}

/// Discretize a `quadpave.Geometry` dict (curves with sizing and tags) with the Rust
/// boundary discretizer. Not validated (call `normalize_domain`).
#[pyfunction]
fn discretize_geometry<'py>(
    py: Python<'py>,
    geometry: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(py, || {
        let g: geometry::GeometryDict = geometry
            .extract()
            .map_err(|e| invalid(py, format!("geometry: malformed builder data: {e}")))?;
        let d = geometry::discretize(py, &g)?;
        convert::domain_to_py(py, &d)
    })
}

/// Seconds (Python float) → Duration, refusing negative or non-finite values.
fn duration(py: Python<'_>, what: &str, secs: Option<f64>) -> PyResult<Option<Duration>> {
    match secs {
        None => Ok(None),
        Some(s) if s.is_finite() && s > 0.0 => Ok(Some(Duration::from_secs_f64(s))),
        Some(s) => Err(invalid(
            py,
            format!("{what} must be a positive number of seconds, got {s}"),
        )),
    }
}

/// Mesh a domain dict. The GIL is released while meshing; Ctrl-C interrupts.
/// Returns the mesh dict plus `stats` (seconds per pipeline stage).
#[pyfunction]
#[pyo3(signature = (domain, cleanup = true, smooth = true, timeout = None, cancel = None))]
fn mesh<'py>(
    domain: &Bound<'py, PyDict>,
    cleanup: bool,
    smooth: bool,
    timeout: Option<f64>,
    cancel: Option<&Bound<'py, run::CancelToken>>,
) -> PyResult<Bound<'py, PyDict>> {
    let py = domain.py();
    let d = guard(py, || domain_from_dict(domain))?;
    let mut opts = MeshOptions::default();
    opts.cleanup = cleanup;
    opts.smooth = smooth;
    opts.timeout = duration(py, "timeout", timeout)?;
    let limit = opts.timeout;
    let token = cancel.map(|t| t.get().0.clone());
    let (m, stats) = run::interruptible(py, limit, token, move |cancel| {
        opts.cancel = Some(cancel);
        quadpave::mesh_with_stats(&d, &opts)
    })?;
    guard(py, || {
        let out = convert::mesh_to_py(py, &m)?;
        let s = PyDict::new(py);
        for (k, v) in [
            ("validate", stats.validate),
            ("pave", stats.pave),
            ("cleanup", stats.cleanup),
            ("smooth", stats.smooth),
            ("check", stats.check),
            ("total", stats.total),
        ] {
            s.set_item(k, v.as_secs_f64())?;
        }
        out.set_item("stats", s)?;
        Ok(out)
    })
}

/// Quality of any quad mesh: a dict of per-element arrays (`qeas`, `min_angle`,
/// `max_angle`, `scaled_jacobian`, `aspect_ratio`), the report as JSON (`report_json`, the
/// fields of Rust `quality::QualityReport`) and as text (`report_text`).
#[pyfunction]
fn quality<'py>(
    points: PyReadonlyArray2<'py, f64>,
    quads: PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let py = points.py();
    guard(py, || {
        let pts = convert::points(py, &points, "points")?;
        let qs = convert::quads(py, &quads, pts.len())?;
        let (per, report) = py.detach(|| {
            (
                quadpave::quality::per_element(&pts, &qs),
                quadpave::quality::report(&pts, &qs),
            )
        });
        let out = PyDict::new(py);
        let col = |f: fn(&quadpave::quality::QuadQuality) -> f64| {
            Array1::from_iter(per.iter().map(f)).into_pyarray(py)
        };
        out.set_item("qeas", col(|q| q.qeas))?;
        out.set_item("min_angle", col(|q| q.min_angle))?;
        out.set_item("max_angle", col(|q| q.max_angle))?;
        out.set_item("scaled_jacobian", col(|q| q.scaled_jacobian))?;
        out.set_item("aspect_ratio", col(|q| q.aspect_ratio))?;
        out.set_item("report_json", report.to_json())?;
        out.set_item("report_text", report.to_string())?;
        out.set_item("report_summary", report.summary())?;
        Ok(out)
    })
}

/// Independent validity check (`quadpave::mesh::check_mesh`): the list of defects found,
/// empty for a valid mesh. With a domain, also checks boundary nodes, edges and area.
#[pyfunction]
#[pyo3(signature = (points, quads, domain = None))]
fn check_mesh<'py>(
    points: PyReadonlyArray2<'py, f64>,
    quads: PyReadonlyArray2<'py, i64>,
    domain: Option<&Bound<'py, PyDict>>,
) -> PyResult<Vec<String>> {
    let py = points.py();
    guard(py, || {
        let pts = convert::points(py, &points, "points")?;
        let qs = convert::quads(py, &quads, pts.len())?;
        let d = domain.map(domain_from_dict).transpose()?;
        Ok(py
            .detach(|| quadpave::mesh::check_mesh(&pts, &qs, d.as_ref()))
            .err()
            .map(|d| d.0)
            .unwrap_or_default())
    })
}

/// Write a mesh dict with the native writer chosen by the extension (.msh, .vtu, .inp,
/// .json, .svg); `msh22` picks MSH 2.2 for `.msh`.
#[pyfunction]
#[pyo3(signature = (mesh, path, msh22 = false))]
fn write_mesh(mesh: &Bound<'_, PyDict>, path: PathBuf, msh22: bool) -> PyResult<()> {
    let py = mesh.py();
    guard(py, || {
        let m = mesh_from_dict(mesh)?;
        py.detach(|| io::write_mesh(&m, &path, msh22))
            .map_err(|e| to_py(py, e))
    })
}

/// A mesh dict serialized in a native format: "msh" (4.1), "msh22", "vtu", "inp", "json",
/// "svg".
#[pyfunction]
fn mesh_to_string(mesh: &Bound<'_, PyDict>, format: &str) -> PyResult<String> {
    let py = mesh.py();
    let format = match format {
        "msh" | "msh41" => io::OutputFormat::Msh41,
        "msh22" => io::OutputFormat::Msh22,
        "vtu" => io::OutputFormat::Vtu,
        "inp" => io::OutputFormat::Inp,
        "json" => io::OutputFormat::Json,
        "svg" => io::OutputFormat::Svg,
        other => {
            return Err(invalid(
                py,
                format!("unknown format '{other}' (expected msh, msh22, vtu, inp, json or svg)"),
            ))
        }
    };
    guard(py, || {
        let m = mesh_from_dict(mesh)?;
        Ok(py.detach(|| io::mesh_to_string(&m, format)))
    })
}

/// Read the quads of a mesh made by any mesher (.msh 2.2/4.1 ASCII, .vtu): (points, quads).
#[pyfunction]
fn read_quad_mesh(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    guard(py, || {
        let m = py
            .detach(|| io::read_quad_mesh(&path))
            .map_err(|e| to_py(py, e))?;
        let qm = QuadMesh {
            points: m.points,
            quads: m.quads,
            boundary_edges: Vec::new(),
            boundary_tags: Vec::new(),
            tag_names: Vec::new(),
            region: String::new(),
            n_boundary_nodes: 0,
        };
        let out = convert::mesh_to_py(py, &qm)?;
        out.set_item("other_elements", m.other_elements)?;
        Ok(out)
    })
}

/// Panic on purpose, on the calling thread or on the meshing worker thread: lets the tests
/// check that a bug in the core surfaces as `MeshingError`, never as a crash.
#[pyfunction]
fn _test_panic(py: Python<'_>, in_worker: bool) -> PyResult<()> {
    if in_worker {
        run::interruptible(py, None, None, |_| -> quadpave::Result<()> {
            panic!("test panic in the worker")
        })
    } else {
        guard(py, || -> PyResult<()> {
            panic!("test panic on the calling thread")
        })
    }
}

#[pymodule]
fn _quadpave(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<run::CancelToken>()?;
    m.add_function(wrap_pyfunction!(normalize_domain, m)?)?;
    m.add_function(wrap_pyfunction!(read_domain, m)?)?;
    m.add_function(wrap_pyfunction!(parse_geometry, m)?)?;
    m.add_function(wrap_pyfunction!(discretize_geometry, m)?)?;
    m.add_function(wrap_pyfunction!(mesh, m)?)?;
    m.add_function(wrap_pyfunction!(quality, m)?)?;
    m.add_function(wrap_pyfunction!(check_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(write_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(mesh_to_string, m)?)?;
    m.add_function(wrap_pyfunction!(read_quad_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(_test_panic, m)?)?;
    Ok(())
}
