//! Step 1: discretization of the permanent boundary (curves → boundary nodes).
//!
//! A [`Geometry`] is a list of closed [`GeometryLoop`]s, each a chain of [`CurveSpec`]s
//! (a [`Curve`] with its [`Sizing`] and tag). [`discretize`] turns it into a [`Domain`](crate::Domain):
//!
//! * nodes lie exactly on the curves (arcs and circles through the angle, splines through their
//!   cubic), and every curve end (corner) is a node;
//! * spacing follows each curve's size, count or grading; where neighbouring curves ask for
//!   different sizes, the free side is graded geometrically so that no two neighbouring edges
//!   differ by more than [`Geometry::max_ratio`] (unless both counts are fixed by the user);
//! * the total number of boundary edges is made even (an all-quad mesh needs it) by changing
//!   one free count where it changes the spacing least, or an error names the fixed counts.
//!
//! The geometry file format ([`crate::io::geometry`]) deserializes into these types; the
//! format is documented in `docs/geometry-format.md`.
//!
//! ```
//! use quadpave::boundary::{discretize, Curve, CurveSpec, Geometry, GeometryLoop};
//! use quadpave::Point;
//! let p = |x, y| Point::new(x, y);
//! let outer = GeometryLoop::new(vec![
//!     CurveSpec::new(Curve::line(p(0.0, 0.0), p(4.0, 0.0))).with_tag("bottom"),
//!     CurveSpec::new(Curve::line_to(p(4.0, 2.0))),
//!     CurveSpec::new(Curve::line_to(p(0.0, 2.0))).with_tag("top"),
//!     CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(5),
//! ])
//! .with_tag("wall");
//! let hole = GeometryLoop::new(vec![CurveSpec::new(Curve::circle(p(2.0, 1.0), 0.5)).with_size(0.1)]);
//! let domain = discretize(&Geometry::new(vec![outer, hole]).with_size(0.25))?;
//! assert_eq!(domain.node_count() % 2, 0);
//! # Ok::<(), quadpave::Error>(())
//! ```

mod curves;
mod discretize;
mod sizing;

pub use curves::Direction;
pub use discretize::{discretize, discretize_located, Located, Location};

use crate::geom::Point;

/// Default of [`Geometry::max_ratio`].
pub const DEFAULT_MAX_RATIO: f64 = 1.5;

/// How an arc is pinned down besides its two ends.
#[derive(Clone, Debug, PartialEq)]
pub enum ArcVia {
    /// Around this center, turning this way.
    Center { center: Point, direction: Direction },
    /// Through this point (between the ends).
    Through(Point),
}

/// One boundary curve. Curves of a loop join end to end.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Curve {
    /// Straight segment; `from: None` starts at the previous curve's end.
    Line { from: Option<Point>, to: Point },
    /// Circular arc; `from: None` starts at the previous curve's end.
    Arc {
        from: Option<Point>,
        to: Point,
        via: ArcVia,
    },
    /// Full circle, starting at angle 0 (the point `center + (radius, 0)`); a loop of its own.
    Circle { center: Point, radius: f64 },
    /// Straight segments through the points (all of them are kept as nodes).
    Polyline { points: Vec<Point> },
    /// Smooth centripetal Catmull-Rom spline through the points. `periodic`: the spline closes
    /// smoothly back to its first point and is a loop of its own.
    Spline { points: Vec<Point>, periodic: bool },
}

impl Curve {
    pub fn line(from: Point, to: Point) -> Self {
        Curve::Line {
            from: Some(from),
            to,
        }
    }
    /// A line from the previous curve's end.
    pub fn line_to(to: Point) -> Self {
        Curve::Line { from: None, to }
    }
    /// Arc around `center`; `from: None` starts at the previous curve's end.
    pub fn arc(from: Option<Point>, to: Point, center: Point, direction: Direction) -> Self {
        Curve::Arc {
            from,
            to,
            via: ArcVia::Center { center, direction },
        }
    }
    /// Arc through three points; `from: None` starts at the previous curve's end.
    pub fn arc_through(from: Option<Point>, through: Point, to: Point) -> Self {
        Curve::Arc {
            from,
            to,
            via: ArcVia::Through(through),
        }
    }
    pub fn circle(center: Point, radius: f64) -> Self {
        Curve::Circle { center, radius }
    }
    pub fn polyline(points: Vec<Point>) -> Self {
        Curve::Polyline { points }
    }
    pub fn spline(points: Vec<Point>) -> Self {
        Curve::Spline {
            points,
            periodic: false,
        }
    }
    pub fn periodic_spline(points: Vec<Point>) -> Self {
        Curve::Spline {
            points,
            periodic: true,
        }
    }

    /// The curve kind as written in geometry files (`line`, `arc`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Curve::Line { .. } => "line",
            Curve::Arc { .. } => "arc",
            Curve::Circle { .. } => "circle",
            Curve::Polyline { .. } => "polyline",
            Curve::Spline { .. } => "spline",
        }
    }

    /// Whether the curve closes on itself (and so must be alone in its loop).
    pub fn is_closed(&self) -> bool {
        matches!(
            self,
            Curve::Circle { .. } | Curve::Spline { periodic: true, .. }
        )
    }

    /// Checks that need no neighbour: finite coordinates, positive radius, enough points.
    pub fn check(&self) -> Result<(), String> {
        let finite = |what: &str, p: Point| {
            if p.is_finite() {
                Ok(())
            } else {
                Err(format!("{what} ({}, {}) is not a finite point", p.x, p.y))
            }
        };
        match self {
            Curve::Line { from, to } => {
                if let Some(f) = from {
                    finite("`from`", *f)?;
                }
                finite("`to`", *to)?;
                if *from == Some(*to) {
                    return Err(format!("the line starts and ends at ({}, {})", to.x, to.y));
                }
            }
            Curve::Arc { from, to, via } => {
                if let Some(f) = from {
                    finite("`from`", *f)?;
                }
                finite("`to`", *to)?;
                match via {
                    ArcVia::Center { center, .. } => finite("`center`", *center)?,
                    ArcVia::Through(t) => finite("`through`", *t)?,
                }
            }
            Curve::Circle { center, radius } => {
                finite("`center`", *center)?;
                if !(radius.is_finite() && *radius > 0.0) {
                    return Err(format!(
                        "the circle's radius must be a positive number, got {radius}"
                    ));
                }
            }
            Curve::Polyline { points } | Curve::Spline { points, .. } => {
                if points.len() < 2 {
                    return Err(format!(
                        "a {} needs at least 2 points, got {}",
                        self.kind(),
                        points.len()
                    ));
                }
                for (i, p) in points.iter().enumerate() {
                    finite(&format!("point {i}"), *p)?;
                }
            }
        }
        Ok(())
    }
}

/// How a curve is divided into edges. Unset values fall back to the loop's and then the
/// geometry's `size`.
///
/// * `size`: target edge length (uniform);
/// * `n`: fixed number of edges (uniform unless graded);
/// * `size_start` / `size_end`: edge length at the curve's start / end, graded geometrically
///   in between (a missing one defaults to the curve's, loop's or geometry's size);
/// * `ratio`: each edge is `ratio` times the previous one (with `n`, or with one of
///   `size_start` / `size_end` giving the first / last edge).
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct Sizing {
    pub size: Option<f64>,
    pub n: Option<usize>,
    pub size_start: Option<f64>,
    pub size_end: Option<f64>,
    pub ratio: Option<f64>,
}

impl Sizing {
    /// Values and combinations that are wrong whatever the context.
    pub fn check(&self) -> Result<(), String> {
        let positive = |key: &str, v: Option<f64>| match v {
            Some(v) if !(v.is_finite() && v > 0.0) => {
                Err(format!("`{key}` must be a positive finite number, got {v}"))
            }
            _ => Ok(()),
        };
        positive("size", self.size)?;
        positive("size_start", self.size_start)?;
        positive("size_end", self.size_end)?;
        positive("ratio", self.ratio)?;
        if self.n == Some(0) {
            return Err("`n` (the number of edges) must be at least 1".into());
        }
        if self.n.is_some() && self.size.is_some() {
            return Err("give either `n` (edge count) or `size` (edge length), not both".into());
        }
        if self.ratio.is_some() {
            if self.size.is_some() {
                return Err(
                    "`ratio` and `size` conflict: give the first edge length with \
                            `size_start` (or the last with `size_end`)"
                        .into(),
                );
            }
            let ends = self.size_start.is_some() as u8 + self.size_end.is_some() as u8;
            match (self.n.is_some(), ends) {
                (true, 0) | (false, 1) => {}
                (true, _) => {
                    return Err(
                        "with `n` and `ratio` the edge lengths are determined: drop \
                                `size_start`/`size_end`"
                            .into(),
                    )
                }
                (false, 0) => {
                    return Err(
                        "`ratio` needs `n` (edge count) or one of `size_start`/`size_end` \
                                (first/last edge length)"
                            .into(),
                    )
                }
                (false, _) => {
                    return Err("with `ratio`, give `size_start` or `size_end`, not both".into())
                }
            }
        }
        Ok(())
    }
}

/// A curve with its sizing and tag.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct CurveSpec {
    pub curve: Curve,
    pub sizing: Sizing,
    /// Tag of the curve's boundary edges; `None`: the loop's tag.
    pub tag: Option<String>,
}

impl CurveSpec {
    pub fn new(curve: Curve) -> Self {
        CurveSpec {
            curve,
            sizing: Sizing::default(),
            tag: None,
        }
    }
    pub fn with_size(mut self, size: f64) -> Self {
        self.sizing.size = Some(size);
        self
    }
    pub fn with_n(mut self, n: usize) -> Self {
        self.sizing.n = Some(n);
        self
    }
    /// Edge length `start` at the curve's start, `end` at its end, graded geometrically.
    pub fn with_grading(mut self, start: f64, end: f64) -> Self {
        self.sizing.size_start = Some(start);
        self.sizing.size_end = Some(end);
        self
    }
    pub fn with_size_start(mut self, start: f64) -> Self {
        self.sizing.size_start = Some(start);
        self
    }
    pub fn with_size_end(mut self, end: f64) -> Self {
        self.sizing.size_end = Some(end);
        self
    }
    pub fn with_ratio(mut self, ratio: f64) -> Self {
        self.sizing.ratio = Some(ratio);
        self
    }
    pub fn with_sizing(mut self, sizing: Sizing) -> Self {
        self.sizing = sizing;
        self
    }
    pub fn with_tag(mut self, tag: impl Into<String>) -> Self {
        self.tag = Some(tag.into());
        self
    }

    /// [`Curve::check`] and [`Sizing::check`], plus the combinations of the two.
    pub fn check(&self) -> Result<(), String> {
        self.curve.check()?;
        self.sizing.check()?;
        if matches!(self.curve, Curve::Polyline { .. }) && self.sizing.ratio.is_some() {
            return Err(
                "`ratio` is not supported on a polyline (its vertices stay nodes); \
                        split it into lines or use `size_start`/`size_end`"
                    .into(),
            );
        }
        if let Some(tag) = &self.tag {
            check_tag(tag)?;
        }
        Ok(())
    }
}

pub(crate) fn check_tag(tag: &str) -> Result<(), String> {
    if tag.trim().is_empty() {
        return Err("a tag must not be empty".into());
    }
    Ok(())
}

/// One closed loop of curves.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct GeometryLoop {
    pub curves: Vec<CurveSpec>,
    /// Default tag of the loop's curves; `None`: `outer` for the outer loop, `hole1`,
    /// `hole2`, ... for the others.
    pub tag: Option<String>,
    /// Default edge length of the loop's curves.
    pub size: Option<f64>,
    /// This loop is the outer boundary (at most one loop; default: the first).
    pub outer: bool,
}

impl GeometryLoop {
    pub fn new(curves: Vec<CurveSpec>) -> Self {
        GeometryLoop {
            curves,
            ..Default::default()
        }
    }
    pub fn with_tag(mut self, tag: impl Into<String>) -> Self {
        self.tag = Some(tag.into());
        self
    }
    pub fn with_size(mut self, size: f64) -> Self {
        self.size = Some(size);
        self
    }
    pub fn outer(mut self) -> Self {
        self.outer = true;
        self
    }
}

/// A domain described by curves, before discretization.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Geometry {
    /// Domain name (empty: the reader uses the file name).
    pub name: String,
    /// Name of the meshed region.
    pub region: String,
    /// Default edge length of every curve.
    pub size: Option<f64>,
    /// Largest length ratio of neighbouring boundary edges where curves of different sizes
    /// meet (> 1).
    pub max_ratio: f64,
    pub loops: Vec<GeometryLoop>,
}

impl Default for Geometry {
    fn default() -> Self {
        Geometry {
            name: String::new(),
            region: "domain".into(),
            size: None,
            max_ratio: DEFAULT_MAX_RATIO,
            loops: Vec::new(),
        }
    }
}

impl Geometry {
    pub fn new(loops: Vec<GeometryLoop>) -> Self {
        Geometry {
            loops,
            ..Default::default()
        }
    }
    pub fn with_size(mut self, size: f64) -> Self {
        self.size = Some(size);
        self
    }
    pub fn with_max_ratio(mut self, max_ratio: f64) -> Self {
        self.max_ratio = max_ratio;
        self
    }
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }
    pub fn with_region(mut self, region: impl Into<String>) -> Self {
        self.region = region.into();
        self
    }
}
