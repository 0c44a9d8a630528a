//! numpy arrays ↔ quadpave types. Shapes, index ranges and finiteness are checked here so
//! that bad arrays give a located `InvalidDomainError`, never a panic deeper down.

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadpave::{BoundaryLoop, Domain, Point, QuadMesh, TagId};

use crate::errors::invalid;

/// `(n, 2)` float array → points, every coordinate finite. `what` names the array in messages.
pub fn points(py: Python<'_>, a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<Point>> {
    let a = a.as_array();
    if a.ncols() != 2 {
        return Err(invalid(
            py,
            format!(
                "{what}: expected an (n, 2) array of x, y coordinates, got shape {:?}",
                a.shape()
            ),
        ));
    }
    let mut out = Vec::with_capacity(a.nrows());
    for (i, row) in a.rows().into_iter().enumerate() {
        let p = Point::new(row[0], row[1]);
        if !p.is_finite() {
            return Err(invalid(
                py,
                format!("{what}: point {i} ({}, {}) is not finite", p.x, p.y),
            ));
        }
        out.push(p);
    }
    Ok(out)
}

/// `(m, k)` integer array → index rows, each index in `0..n_points`.
fn index_rows<const K: usize>(
    py: Python<'_>,
    a: &PyReadonlyArray2<'_, i64>,
    n_points: usize,
    what: &str,
) -> PyResult<Vec<[u32; K]>> {
    let a = a.as_array();
    if a.ncols() != K {
        return Err(invalid(
            py,
            format!(
                "{what}: expected an (m, {K}) integer array, got shape {:?}",
                a.shape()
            ),
        ));
    }
    if n_points > u32::MAX as usize {
        return Err(invalid(py, format!("{what}: more than 2^32 nodes")));
    }
    let mut out = Vec::with_capacity(a.nrows());
    for (i, row) in a.rows().into_iter().enumerate() {
        let mut r = [0u32; K];
        for (k, &v) in row.iter().enumerate() {
            if v < 0 || v as u64 >= n_points as u64 {
                return Err(invalid(
                    py,
                    format!("{what}: row {i} uses node {v}, but there are {n_points} nodes (0..{n_points})"),
                ));
            }
            r[k] = v as u32;
        }
        out.push(r);
    }
    Ok(out)
}

pub fn quads(
    py: Python<'_>,
    a: &PyReadonlyArray2<'_, i64>,
    n_points: usize,
) -> PyResult<Vec<[u32; 4]>> {
    index_rows::<4>(py, a, n_points, "quads")
}

/// A domain from per-loop arrays: coordinates, per-edge tag ids (indices into `tag_names`).
/// The result is oriented (outer CCW, holes CW), not validated.
pub fn domain(
    py: Python<'_>,
    loops: &[PyReadonlyArray2<'_, f64>],
    edge_tags: &[PyReadonlyArray1<'_, i64>],
    tag_names: Vec<String>,
    region: String,
    name: String,
) -> PyResult<Domain> {
    if loops.len() != edge_tags.len() {
        return Err(invalid(
            py,
            format!(
                "{} loops but {} edge-tag arrays",
                loops.len(),
                edge_tags.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(loops.len());
    for (li, (l, t)) in loops.iter().zip(edge_tags).enumerate() {
        let pts = points(py, l, &format!("loop {li}"))?;
        let t = t.as_array();
        if t.len() != pts.len() {
            return Err(invalid(
                py,
                format!(
                    "loop {li}: {} points but {} edge tags (one per edge, edge i = point i → i+1)",
                    pts.len(),
                    t.len()
                ),
            ));
        }
        let mut tags = Vec::with_capacity(t.len());
        for (i, &v) in t.iter().enumerate() {
            if v < 0 || v as u64 >= tag_names.len() as u64 {
                return Err(invalid(
                    py,
                    format!(
                        "loop {li}, edge {i}: tag id {v} is not one of the {} tag names",
                        tag_names.len()
                    ),
                ));
            }
            tags.push(v as TagId);
        }
        out.push(BoundaryLoop {
            points: pts,
            edge_tags: tags,
        });
    }
    let mut d = Domain {
        name,
        region,
        loops: out,
        tags: tag_names,
    };
    d.orient();
    Ok(d)
}

fn points_array<'py>(py: Python<'py>, pts: &[Point]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| [p.x, p.y]).collect();
    Array2::from_shape_vec((pts.len(), 2), flat)
        .expect("2 values per point")
        .into_pyarray(py)
}

fn index_array<'py, const K: usize>(
    py: Python<'py>,
    rows: &[[u32; K]],
) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = rows.iter().flat_map(|r| r.map(i64::from)).collect();
    Array2::from_shape_vec((rows.len(), K), flat)
        .expect("K values per row")
        .into_pyarray(py)
}

/// A domain as a dict: `name`, `region`, `loops` (list of (n,2) float64), `edge_tags`
/// (list of (n,) int64), `tags` (names).
pub fn domain_to_py<'py>(py: Python<'py>, d: &Domain) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("name", &d.name)?;
    out.set_item("region", &d.region)?;
    let loops: Vec<_> = d
        .loops
        .iter()
        .map(|l| points_array(py, &l.points))
        .collect();
    let tags: Vec<Bound<'py, PyArray1<i64>>> = d
        .loops
        .iter()
        .map(|l| Array1::from_iter(l.edge_tags.iter().map(|&t| i64::from(t))).into_pyarray(py))
        .collect();
    out.set_item("loops", loops)?;
    out.set_item("edge_tags", tags)?;
    out.set_item("tags", &d.tags)?;
    Ok(out)
}

/// A mesh as a dict of arrays (see `QuadMesh` in `quadpave/__init__.py`).
pub fn mesh_to_py<'py>(py: Python<'py>, m: &QuadMesh) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("points", points_array(py, &m.points))?;
    out.set_item("quads", index_array(py, &m.quads))?;
    out.set_item("boundary_edges", index_array(py, &m.boundary_edges))?;
    let bt = Array1::from_iter(m.boundary_tags.iter().map(|&t| i64::from(t)));
    out.set_item("boundary_tags", bt.into_pyarray(py))?;
    out.set_item("tag_names", &m.tag_names)?;
    out.set_item("region", &m.region)?;
    out.set_item("n_boundary_nodes", m.n_boundary_nodes)?;
    Ok(out)
}

/// The parts of a mesh, as a Python `QuadMesh` holds them.
pub struct MeshArrays<'a, 'py> {
    pub points: &'a PyReadonlyArray2<'py, f64>,
    pub quads: &'a PyReadonlyArray2<'py, i64>,
    pub boundary_edges: &'a PyReadonlyArray2<'py, i64>,
    pub boundary_tags: &'a PyReadonlyArray1<'py, i64>,
    pub tag_names: Vec<String>,
    pub region: String,
    pub n_boundary_nodes: usize,
}

/// Rebuild a Rust mesh (for the writers) from the Python arrays, checking every index.
pub fn mesh_from_py(py: Python<'_>, a: MeshArrays<'_, '_>) -> PyResult<QuadMesh> {
    let points = points(py, a.points, "points")?;
    let n = points.len();
    let quads = quads(py, a.quads, n)?;
    let boundary_edges = index_rows::<2>(py, a.boundary_edges, n, "boundary_edges")?;
    let bt = a.boundary_tags.as_array();
    if bt.len() != boundary_edges.len() {
        return Err(invalid(
            py,
            format!(
                "{} boundary edges but {} boundary tags",
                boundary_edges.len(),
                bt.len()
            ),
        ));
    }
    let mut boundary_tags = Vec::with_capacity(bt.len());
    for (i, &t) in bt.iter().enumerate() {
        if t < 0 || t as u64 >= a.tag_names.len() as u64 {
            return Err(invalid(
                py,
                format!(
                    "boundary edge {i}: tag id {t} is not one of the {} tag names",
                    a.tag_names.len()
                ),
            ));
        }
        boundary_tags.push(t as TagId);
    }
    if a.n_boundary_nodes > n {
        return Err(invalid(
            py,
            format!(
                "n_boundary_nodes {} exceeds the {n} points",
                a.n_boundary_nodes
            ),
        ));
    }
    Ok(QuadMesh {
        points,
        quads,
        boundary_edges,
        boundary_tags,
        tag_names: a.tag_names,
        region: a.region,
        n_boundary_nodes: a.n_boundary_nodes,
    })
}
