//! Python `quadpave.Geometry` (a dict, see `python/quadpave/_geometry.py`) → Rust
//! [`quadpave::boundary::Geometry`], discretized by the Rust code: one implementation of the
//! boundary discretization for files, the CLI and Python.

use pyo3::prelude::*;
use quadpave::boundary::{self, Curve, CurveSpec, Direction, GeometryLoop, Sizing};
use quadpave::Point;

use crate::errors::invalid;

type Xy = [f64; 2];

fn pt(p: Xy) -> Point {
    Point::new(p[0], p[1])
}

/// One curve as the Python builder stores it.
#[derive(FromPyObject)]
struct CurveDict {
    #[pyo3(item)]
    kind: String,
    #[pyo3(item("from"), default)]
    from: Option<Xy>,
    #[pyo3(item, default)]
    to: Option<Xy>,
    #[pyo3(item, default)]
    center: Option<Xy>,
    #[pyo3(item, default)]
    through: Option<Xy>,
    #[pyo3(item, default)]
    direction: Option<String>,
    #[pyo3(item, default)]
    radius: Option<f64>,
    #[pyo3(item, default)]
    points: Option<Vec<Xy>>,
    #[pyo3(item, default)]
    periodic: Option<bool>,
    #[pyo3(item, default)]
    size: Option<f64>,
    #[pyo3(item, default)]
    n: Option<usize>,
    #[pyo3(item, default)]
    size_start: Option<f64>,
    #[pyo3(item, default)]
    size_end: Option<f64>,
    #[pyo3(item, default)]
    ratio: Option<f64>,
    #[pyo3(item, default)]
    tag: Option<String>,
}

#[derive(FromPyObject)]
struct LoopDict {
    #[pyo3(item)]
    curves: Vec<CurveDict>,
    #[pyo3(item, default)]
    tag: Option<String>,
    #[pyo3(item, default)]
    size: Option<f64>,
    #[pyo3(item, default)]
    outer: Option<bool>,
}

#[derive(FromPyObject)]
pub struct GeometryDict {
    #[pyo3(item)]
    loops: Vec<LoopDict>,
    #[pyo3(item, default)]
    name: Option<String>,
    #[pyo3(item, default)]
    region: Option<String>,
    #[pyo3(item, default)]
    size: Option<f64>,
    #[pyo3(item, default)]
    max_ratio: Option<f64>,
}

/// A required field of curve `c`, or a message naming the curve.
fn need<T>(v: Option<T>, key: &str, c: &CurveDict, at: &str) -> Result<T, String> {
    v.ok_or_else(|| format!("{at}: a {} needs `{key}`", c.kind))
}

fn curve(c: &CurveDict, at: &str) -> Result<Curve, String> {
    let from = c.from.map(pt);
    Ok(match c.kind.as_str() {
        "line" => Curve::Line {
            from,
            to: pt(need(c.to, "to", c, at)?),
        },
        "arc" => {
            let to = pt(need(c.to, "to", c, at)?);
            match (c.center, c.through) {
                (Some(center), None) => {
                    let direction = match c.direction.as_deref().unwrap_or("ccw") {
                        "ccw" => Direction::Ccw,
                        "cw" => Direction::Cw,
                        other => {
                            return Err(format!(
                                "{at}: direction must be 'ccw' or 'cw', got '{other}'"
                            ))
                        }
                    };
                    Curve::arc(from, to, pt(center), direction)
                }
                (None, Some(through)) => Curve::arc_through(from, pt(through), to),
                _ => {
                    return Err(format!(
                        "{at}: an arc needs either `center` or `through` (not both)"
                    ))
                }
            }
        }
        "circle" => Curve::circle(
            pt(need(c.center, "center", c, at)?),
            need(c.radius, "radius", c, at)?,
        ),
        "polyline" => Curve::polyline(
            need(c.points.clone(), "points", c, at)?
                .into_iter()
                .map(pt)
                .collect(),
        ),
        "spline" => {
            let pts = need(c.points.clone(), "points", c, at)?
                .into_iter()
                .map(pt)
                .collect();
            if c.periodic.unwrap_or(false) {
                Curve::periodic_spline(pts)
            } else {
                Curve::spline(pts)
            }
        }
        other => {
            return Err(format!(
            "{at}: unknown curve kind '{other}' (expected line, arc, circle, polyline or spline)"
        ))
        }
    })
}

fn curve_spec(c: &CurveDict, at: &str) -> Result<CurveSpec, String> {
    let mut sizing = Sizing::default();
    sizing.size = c.size;
    sizing.n = c.n;
    sizing.size_start = c.size_start;
    sizing.size_end = c.size_end;
    sizing.ratio = c.ratio;
    let mut spec = CurveSpec::new(curve(c, at)?).with_sizing(sizing);
    if let Some(t) = &c.tag {
        spec = spec.with_tag(t.clone());
    }
    Ok(spec)
}

fn to_rust(g: &GeometryDict) -> Result<boundary::Geometry, String> {
    let mut loops = Vec::with_capacity(g.loops.len());
    for (li, l) in g.loops.iter().enumerate() {
        let curves = l
            .curves
            .iter()
            .enumerate()
            .map(|(ci, c)| curve_spec(c, &format!("loop {li}, curve {ci} ({})", c.kind)))
            .collect::<Result<Vec<_>, _>>()?;
        let mut gl = GeometryLoop::new(curves);
        gl.tag = l.tag.clone();
        gl.size = l.size;
        gl.outer = l.outer.unwrap_or(false);
        loops.push(gl);
    }
    let mut geo = boundary::Geometry::new(loops);
    if let Some(n) = &g.name {
        geo.name = n.clone();
    }
    if let Some(r) = &g.region {
        geo.region = r.clone();
    }
    geo.size = g.size;
    if let Some(r) = g.max_ratio {
        geo.max_ratio = r;
    }
    Ok(geo)
}

/// Build and discretize; errors are `InvalidDomainError` (malformed builder data) or the
/// discretizer's own located errors.
pub fn discretize(py: Python<'_>, g: &GeometryDict) -> PyResult<quadpave::Domain> {
    let geo = to_rust(g).map_err(|m| invalid(py, format!("geometry: {m}")))?;
    py.detach(|| boundary::discretize(&geo))
        .map_err(|e| crate::errors::to_py(py, e))
}
