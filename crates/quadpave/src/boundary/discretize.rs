//! Geometry → boundary nodes: build the curve pieces of every loop, choose edge counts (size
//! smoothing at joins, even total), then place the nodes on the true curves.

use super::curves::{fmt_pt, ArcPath, Path, SplinePath};
use super::sizing::{SizeFn, SizeLine};
use super::{check_tag, ArcVia, Curve, CurveSpec, Geometry, GeometryLoop, Sizing};
use crate::domain::{BoundaryLoop, Domain, TagId};
use crate::geom::Point;
use crate::{Error, Result};

/// Curve ends closer than this (relative to the loop's extent) are taken as joined.
const JOIN_TOL: f64 = 1e-9;
/// Attempts at meeting `max_ratio`, each with a gentler gradation.
const SMOOTHING_ATTEMPTS: usize = 10;
/// Fraction of the allowed gradation used on the first attempt (room for count rounding).
const FIRST_SIGMA: f64 = 0.92;
/// More boundary edges than this on one curve is taken as a sizing mistake.
const MAX_EDGES: f64 = 1e8;

/// Discretize a geometry into a domain (oriented: outer loop first and counter-clockwise,
/// holes clockwise; not yet validated, see [`crate::validate::validate`]).
pub fn discretize(geom: &Geometry) -> Result<Domain> {
    discretize_located(geom).map_err(|(e, _)| e)
}

/// Which loop and curve (indices in [`Geometry::loops`] and [`GeometryLoop::curves`]) an
/// error of [`discretize_located`] is about, when it is about one.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct Location {
    pub loop_index: Option<usize>,
    pub curve: Option<usize>,
}

/// An error with its [`Location`].
pub type Located<T> = std::result::Result<T, (Error, Location)>;

fn nowhere(e: Error) -> (Error, Location) {
    (e, Location::default())
}

fn in_loop(li: usize, curve: Option<usize>) -> impl Fn(Error) -> (Error, Location) {
    move |e| {
        let at = Location {
            loop_index: Some(li),
            curve,
        };
        (e, at)
    }
}

/// [`discretize`], also saying where the error is (so that a file reader can point at the
/// line of the curve).
pub fn discretize_located(geom: &Geometry) -> Located<Domain> {
    check_geometry(geom).map_err(nowhere)?;
    let order = loop_order(geom).map_err(nowhere)?;
    let mut domain = Domain {
        name: geom.name.clone(),
        region: geom.region.clone(),
        loops: Vec::new(),
        tags: Vec::new(),
    };
    let mut plans = Vec::with_capacity(geom.loops.len());
    for (hole_no, &li) in order.iter().enumerate() {
        let lp = &geom.loops[li];
        let loop_tag = lp.tag.clone().unwrap_or_else(|| {
            if hole_no == 0 {
                "outer".into()
            } else {
                format!("hole{hole_no}")
            }
        });
        plans.push(plan_loop(geom, li, lp, loop_tag, &mut domain)?);
    }
    let counts = choose_counts(&mut plans, geom.max_ratio)?;
    check_total(&plans, &counts)?;
    for (plan, counts) in plans.iter().zip(&counts) {
        domain.loops.push(place_loop(plan, counts));
    }
    domain.orient();
    Ok(domain)
}

/// The whole boundary within [`MAX_EDGES`] too (each curve is, but many curves could still
/// ask for more memory than there is, and abort instead of giving an error).
fn check_total(plans: &[LoopPlan], counts: &[Vec<PieceCount>]) -> Located<()> {
    let total: f64 = counts.iter().flatten().map(|c| c.m as f64).sum();
    if total <= MAX_EDGES {
        return Ok(());
    }
    let mut biggest = (0, 0, 0);
    for (p, cs) in counts.iter().enumerate() {
        for (i, c) in cs.iter().enumerate() {
            if c.m > biggest.2 {
                biggest = (p, i, c.m);
            }
        }
    }
    let (p, i, m) = biggest;
    let plan = &plans[p];
    let curve = plan.pieces[i].curve;
    Err(in_loop(plan.index, Some(curve))(Error::InvalidDomain(
        format!(
            "the boundary would have {total:.3e} edges in total, more than the limit of \
         {MAX_EDGES:e}; the most ({m}) are on {}, curve {curve}; is a size too small or an `n` \
         too large?",
            plan.name()
        ),
    )))
}

fn check_geometry(geom: &Geometry) -> Result<()> {
    if !(geom.max_ratio.is_finite() && geom.max_ratio > 1.0) {
        return Err(Error::InvalidDomain(format!(
            "`max_ratio` must be a finite number greater than 1, got {}",
            geom.max_ratio
        )));
    }
    if let Some(h) = geom.size {
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::InvalidDomain(format!(
                "`size` must be a positive finite number, got {h}"
            )));
        }
    }
    if geom.loops.is_empty() {
        return Err(Error::InvalidDomain("the geometry has no loops".into()));
    }
    Ok(())
}

/// File indices of the loops, outer first.
fn loop_order(geom: &Geometry) -> Result<Vec<usize>> {
    let outers: Vec<usize> = (0..geom.loops.len())
        .filter(|&i| geom.loops[i].outer)
        .collect();
    if outers.len() > 1 {
        return Err(Error::InvalidDomain(format!(
            "loops {outers:?} all say `outer = true`; only one loop can be the outer boundary"
        )));
    }
    let outer = outers.first().copied().unwrap_or(0);
    Ok(std::iter::once(outer)
        .chain((0..geom.loops.len()).filter(|&i| i != outer))
        .collect())
}

/// How a piece's edge count and spacing are decided.
#[derive(Copy, Clone, Debug)]
enum PieceSizing {
    /// Count from the size function, linear from `a` to `b`; may be graded near joins.
    Free { a: f64, b: f64 },
    /// Geometric progression with exact ratio `q`; count near `ideal`.
    Progression { q: f64, ideal: f64 },
    /// Fixed count, spacing shaped like a size function linear from `a` to `b`.
    Fixed { m: usize, a: f64, b: f64 },
}

/// One stretch of boundary between two corner nodes.
#[derive(Debug)]
struct Piece {
    /// Curve index in its loop.
    curve: usize,
    path: Path,
    len: f64,
    sizing: PieceSizing,
    tag: TagId,
}

impl Piece {
    fn is_free(&self) -> bool {
        matches!(self.sizing, PieceSizing::Free { .. })
    }
}

struct LoopPlan {
    /// Index in the geometry (file order), for messages.
    index: usize,
    tag: String,
    pieces: Vec<Piece>,
    /// Fraction of the allowed gradation used (lowered when rounding breaks `max_ratio`).
    sigma: f64,
}

impl LoopPlan {
    fn name(&self) -> String {
        format!("loop {} ('{}')", self.index, self.tag)
    }
}

fn plan_loop(
    geom: &Geometry,
    li: usize,
    lp: &GeometryLoop,
    loop_tag: String,
    domain: &mut Domain,
) -> Located<LoopPlan> {
    let located = |ci: Option<usize>, msg: String| {
        in_loop(li, ci)(Error::InvalidDomain(format!(
            "loop {li} ('{loop_tag}'): {msg}"
        )))
    };
    let here = |msg: String| located(None, msg);
    check_tag(&loop_tag).map_err(here)?;
    if let Some(h) = lp.size {
        if !(h.is_finite() && h > 0.0) {
            return Err(here(format!(
                "`size` must be a positive finite number, got {h}"
            )));
        }
    }
    if lp.curves.is_empty() {
        return Err(here("the loop has no curves".into()));
    }
    let n = lp.curves.len();
    for (ci, c) in lp.curves.iter().enumerate() {
        let at = |msg: String| located(Some(ci), format!("curve {ci} ({}): {msg}", c.curve.kind()));
        c.check().map_err(at)?;
        if c.curve.is_closed() && n > 1 {
            return Err(at(format!(
                "a {} closes on itself and must be alone in its loop (this loop has {n} curves); \
                 put it in a [[loop]] of its own",
                c.curve.kind()
            )));
        }
    }
    let scale = loop_scale(lp);
    let default_size = lp.size.or(geom.size);
    let mut pieces = Vec::new();
    for ci in 0..n {
        let spec = &lp.curves[ci];
        let at = |msg: String| {
            located(
                Some(ci),
                format!("curve {ci} ({}): {msg}", spec.curve.kind()),
            )
        };
        let prev = if ci == 0 { n - 1 } else { ci - 1 };
        let prev_end = explicit_end(&lp.curves[prev].curve);
        let start = match (explicit_start(&spec.curve), prev_end) {
            (Some(s), Some(e)) => {
                let gap = s.dist(e);
                if gap > JOIN_TOL * scale {
                    return Err(located(Some(ci), gap_message(lp, prev, ci, e, s, gap)));
                }
                Some(s)
            }
            (Some(s), None) => Some(s),
            (None, e) => e,
        };
        let paths = build_paths(&spec.curve, start).map_err(at)?;
        let tag = domain.tag_id(spec.tag.as_deref().unwrap_or(&loop_tag));
        split_sizing(spec, &paths, default_size, tag, ci, &mut pieces).map_err(at)?;
    }
    Ok(LoopPlan {
        index: li,
        tag: loop_tag,
        pieces,
        sigma: FIRST_SIGMA,
    })
}

fn gap_message(
    lp: &GeometryLoop,
    prev: usize,
    ci: usize,
    end: Point,
    start: Point,
    gap: f64,
) -> String {
    let (pk, ck) = (lp.curves[prev].curve.kind(), lp.curves[ci].curve.kind());
    if ci == 0 {
        format!(
            "the loop does not close: its last curve {prev} ({pk}) ends at {} but its first \
             curve 0 ({ck}) starts at {} (gap {gap:e})",
            fmt_pt(end),
            fmt_pt(start)
        )
    } else {
        format!(
            "curve {prev} ({pk}) ends at {} but curve {ci} ({ck}) starts at {} (gap {gap:e}); \
             consecutive curves must join (omit `from` to start where the previous curve ends)",
            fmt_pt(end),
            fmt_pt(start)
        )
    }
}

/// Extent of the loop's explicit points, for the join tolerance.
fn loop_scale(lp: &GeometryLoop) -> f64 {
    let mut pts = Vec::new();
    for c in &lp.curves {
        match &c.curve {
            Curve::Line { from, to } | Curve::Arc { from, to, .. } => {
                pts.extend(from.iter().copied());
                pts.push(*to);
            }
            Curve::Circle { center, radius } => {
                pts.push(*center);
                pts.push(*center + Point::new(*radius, *radius));
            }
            Curve::Polyline { points } | Curve::Spline { points, .. } => {
                pts.extend(points.iter().copied())
            }
        }
    }
    let b = crate::geom::BBox::of(pts.iter().copied());
    b.width().max(b.height()).max(f64::MIN_POSITIVE)
}

fn explicit_start(c: &Curve) -> Option<Point> {
    match c {
        Curve::Line { from, .. } | Curve::Arc { from, .. } => *from,
        Curve::Polyline { points } | Curve::Spline { points, .. } => points.first().copied(),
        Curve::Circle { .. } => None,
    }
}

fn explicit_end(c: &Curve) -> Option<Point> {
    match c {
        Curve::Line { to, .. } | Curve::Arc { to, .. } => Some(*to),
        Curve::Spline {
            points,
            periodic: true,
        } => points.first().copied(),
        Curve::Polyline { points } | Curve::Spline { points, .. } => points.last().copied(),
        Curve::Circle { .. } => None,
    }
}

/// The geometric pieces of a curve (several for a polyline: its vertices stay nodes).
fn build_paths(curve: &Curve, start: Option<Point>) -> Result<Vec<Path>, String> {
    let need_start = || {
        start.ok_or_else(|| {
            "`from` is missing and there is no previous curve to start from".to_string()
        })
    };
    Ok(match curve {
        Curve::Line { to, .. } => {
            let a = need_start()?;
            if a == *to {
                return Err(format!("the line starts and ends at {}", fmt_pt(a)));
            }
            vec![Path::Segment { a, b: *to }]
        }
        Curve::Arc { to, via, .. } => {
            let a = need_start()?;
            let arc = match via {
                ArcVia::Center { center, direction } => {
                    ArcPath::from_center(a, *to, *center, *direction)?
                }
                ArcVia::Through(t) => ArcPath::through(a, *t, *to)?,
            };
            vec![Path::Arc(arc)]
        }
        Curve::Circle { center, radius } => vec![Path::Arc(ArcPath::circle(*center, *radius))],
        Curve::Polyline { points } => {
            let mut out = Vec::with_capacity(points.len() - 1);
            for (i, w) in points.windows(2).enumerate() {
                if w[0] == w[1] {
                    return Err(format!(
                        "points {i} and {} coincide at {}",
                        i + 1,
                        fmt_pt(w[0])
                    ));
                }
                out.push(Path::Segment { a: w[0], b: w[1] });
            }
            out
        }
        Curve::Spline { points, periodic } => {
            vec![Path::Spline(SplinePath::new(points, *periodic)?)]
        }
    })
}

/// The curve's sizing after defaults, over its whole length.
enum Resolved {
    Free { a: f64, b: f64 },
    Progression { q: f64, ideal: f64 },
    Fixed { m: usize, a: f64, b: f64 },
}

fn resolve(s: &Sizing, default: Option<f64>, len: f64) -> Result<Resolved, String> {
    const NO_SIZE: &str = "no size for this curve: give `size` or `n` on the curve, or `size` on its loop or the file";
    if let Some(m) = s.n.filter(|&m| m as f64 > MAX_EDGES) {
        return Err(format!(
            "`n` = {m} is more than the limit of {MAX_EDGES:e} edges"
        ));
    }
    if let Some(q) = s.ratio {
        if let Some(m) = s.n {
            return Ok(Resolved::Fixed {
                m,
                a: 1.0,
                b: q.powi(m as i32),
            });
        }
        let (first, r) = match (s.size_start, s.size_end) {
            (Some(h), None) => (h, q),
            (None, Some(h)) => (h, 1.0 / q),
            _ => return Err("`ratio` needs `n` or exactly one of `size_start`/`size_end`".into()),
        };
        let ideal = if (r - 1.0).abs() < 1e-12 {
            len / first
        } else {
            let arg = 1.0 + len * (r - 1.0) / first;
            if arg <= 0.0 {
                return Err(format!(
                    "edges shrinking by `ratio` {q} from {first} add up to at most {} < the curve \
                     length {len}; use a ratio closer to 1 or a larger size",
                    first / (1.0 - r)
                ));
            }
            arg.ln() / r.ln()
        };
        return Ok(Resolved::Progression { q, ideal });
    }
    if let Some(m) = s.n {
        if s.size_start.is_none() && s.size_end.is_none() {
            return Ok(Resolved::Fixed { m, a: 1.0, b: 1.0 });
        }
        let a = s.size_start.or(default);
        let b = s.size_end.or(default);
        return match (a, b) {
            (Some(a), Some(b)) => Ok(Resolved::Fixed { m, a, b }),
            _ => Err("grading with `n` needs both `size_start` and `size_end` (or a loop/file `size` for the missing one)".into()),
        };
    }
    let base = s.size.or(default);
    match (s.size_start.or(base), s.size_end.or(base)) {
        (Some(a), Some(b)) => Ok(Resolved::Free { a, b }),
        (Some(_), None) => Err(
            "`size_end` is missing (and there is no `size` on the curve, its loop or the file)"
                .into(),
        ),
        (None, Some(_)) => Err(
            "`size_start` is missing (and there is no `size` on the curve, its loop or the file)"
                .into(),
        ),
        (None, None) => Err(NO_SIZE.into()),
    }
}

/// Distribute the curve's sizing over its pieces and push them.
fn split_sizing(
    spec: &CurveSpec,
    paths: &[Path],
    default: Option<f64>,
    tag: TagId,
    ci: usize,
    out: &mut Vec<Piece>,
) -> Result<(), String> {
    let lens: Vec<f64> = paths.iter().map(Path::length).collect();
    let total: f64 = lens.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return Err(format!("the curve has no usable length ({total})"));
    }
    let resolved = resolve(&spec.sizing, default, total)?;
    // Linear size over the whole curve, sampled at the pieces' ends.
    let lin = |a: f64, b: f64, s: f64| a + (b - a) * s / total;
    let counts = match resolved {
        Resolved::Fixed { m, a, b } if paths.len() > 1 => Some(split_count(m, &lens, |s0, s1| {
            SizeFn::linear(s1 - s0, lin(a, b, s0), lin(a, b, s1)).integral()
        })?),
        _ => None,
    };
    let mut s0 = 0.0;
    for (k, (path, len)) in paths.iter().cloned().zip(lens.iter().copied()).enumerate() {
        let s1 = s0 + len;
        let sizing = match resolved {
            Resolved::Free { a, b } => PieceSizing::Free {
                a: lin(a, b, s0),
                b: lin(a, b, s1),
            },
            Resolved::Progression { q, ideal } => PieceSizing::Progression { q, ideal },
            Resolved::Fixed { m, a, b } => PieceSizing::Fixed {
                m: counts.as_ref().map_or(m, |c| c[k]),
                a: lin(a, b, s0),
                b: lin(a, b, s1),
            },
        };
        out.push(Piece {
            curve: ci,
            path,
            len,
            sizing,
            tag,
        });
        s0 = s1;
    }
    Ok(())
}

/// Split a fixed count over a polyline's segments in proportion to their ideal counts, at
/// least one edge each.
fn split_count(
    m: usize,
    lens: &[f64],
    ideal_of: impl Fn(f64, f64) -> f64,
) -> Result<Vec<usize>, String> {
    let p = lens.len();
    if m < p {
        return Err(format!(
            "`n` = {m} is less than the polyline's {p} segments (each needs an edge)"
        ));
    }
    let mut s0 = 0.0;
    let weights: Vec<f64> = lens
        .iter()
        .map(|&l| {
            let w = ideal_of(s0, s0 + l);
            s0 += l;
            w
        })
        .collect();
    let wsum: f64 = weights.iter().sum();
    let ideal: Vec<f64> = weights.iter().map(|w| m as f64 * w / wsum).collect();
    let mut c: Vec<usize> = ideal.iter().map(|&x| (x.floor() as usize).max(1)).collect();
    let mut sum: usize = c.iter().sum();
    // Largest remainder first when short, least-served-first removal when over.
    let mut by_rem: Vec<usize> = (0..p).collect();
    by_rem.sort_by(|&i, &j| (ideal[j] - c[j] as f64).total_cmp(&(ideal[i] - c[i] as f64)));
    let mut k = 0;
    while sum < m {
        c[by_rem[k % p]] += 1;
        sum += 1;
        k += 1;
    }
    while sum > m {
        let j = (0..p)
            .filter(|&j| c[j] > 1)
            .min_by(|&i, &j| (ideal[i] / c[i] as f64).total_cmp(&(ideal[j] / c[j] as f64)))
            .expect("m >= p leaves a segment with more than one edge");
        c[j] -= 1;
        sum -= 1;
    }
    Ok(c)
}

/// The chosen spacing of one piece: a size function and an edge count.
struct PieceCount {
    size: SizeFn,
    m: usize,
    /// Ideal (unrounded) count for free pieces, for the parity choice.
    ideal: Option<f64>,
}

/// Counts for every loop: smoothing at joins, at least 3 edges per loop, even total. Where
/// count rounding still breaks `max_ratio`, the loop is retried with a gentler gradation, as
/// long as that helps (a jump forced by fixed counts or short curves does not go away).
fn choose_counts(plans: &mut [LoopPlan], max_ratio: f64) -> Located<Vec<Vec<PieceCount>>> {
    let counts_of = |plans: &[LoopPlan]| -> Located<Vec<Vec<PieceCount>>> {
        let mut all = Vec::with_capacity(plans.len());
        for plan in plans {
            let mut counts = loop_counts(plan, max_ratio)?;
            ensure_min_edges(plan, &mut counts)?;
            all.push(counts);
        }
        fix_parity(plans, &mut all).map_err(nowhere)?;
        Ok(all)
    };
    // Per loop: best (score, sigma) so far, and for how many attempts it has not improved
    // (rounding is discrete: one gentler step may not help where the next one does).
    let mut best: Vec<(f64, f64)> = vec![(f64::INFINITY, FIRST_SIGMA); plans.len()];
    let mut stale = vec![0usize; plans.len()];
    let mut retried = false;
    for _ in 0..SMOOTHING_ATTEMPTS {
        let all = counts_of(plans)?;
        let mut again = false;
        for (li, (plan, counts)) in plans.iter_mut().zip(&all).enumerate() {
            let score = max_ratio_excess(plan, counts, max_ratio);
            if score < best[li].0 * (1.0 - 1e-9) {
                best[li] = (score, plan.sigma);
                stale[li] = 0;
            } else {
                stale[li] += 1;
            }
            if score > 0.0 && stale[li] < 3 {
                plan.sigma *= 0.8;
                again = true;
            }
        }
        if !again && !retried {
            return Ok(all);
        }
        if !again {
            break;
        }
        retried = true;
    }
    for (plan, b) in plans.iter_mut().zip(&best) {
        plan.sigma = b.1;
    }
    counts_of(plans)
}

/// First and last edge length of `m` edges spaced by `f` over `len`.
fn end_edges(f: &SizeFn, len: f64, m: usize) -> (f64, f64) {
    if m == 1 {
        return (len, len);
    }
    let mut first = Vec::with_capacity(1);
    // Cheap: only the first and last interior positions are needed, but `place` is linear in
    // `m`; the fixed and progression pieces where this is used have user-sized counts.
    f.place(m, &mut first);
    (first[0], len - first[first.len() - 1])
}

/// Counts of one loop before the global parity fix.
fn loop_counts(plan: &LoopPlan, max_ratio: f64) -> Located<Vec<PieceCount>> {
    let p = plan.pieces.len();
    // Gradation: slope g of the size function gives neighbouring edge ratio e^g =
    // max_ratio^sigma; a cone starting at rho * J next to an edge J gives a first edge of
    // about the same ratio times J. rho >= 1, so limits never shrink around a cycle.
    let g = plan.sigma * max_ratio.ln();
    let rho = (g.exp() * g / g.exp_m1()).max(1.0);
    let mut counts: Vec<Option<PieceCount>> = (0..p).map(|_| None).collect();
    let mut start = vec![0.0; p];
    let mut end = vec![0.0; p];
    for (i, pc) in plan.pieces.iter().enumerate() {
        match pc.sizing {
            PieceSizing::Free { a, b } => {
                start[i] = a.min(pc.len);
                end[i] = b.min(pc.len);
            }
            PieceSizing::Fixed { m, a, b } => {
                let f = SizeFn::linear(pc.len, a, b);
                (start[i], end[i]) = end_edges(&f, pc.len, m);
                counts[i] = Some(PieceCount {
                    size: f,
                    m,
                    ideal: None,
                });
            }
            PieceSizing::Progression { q, ideal } => {
                let m = round_count(plan, pc, ideal)?;
                let f = SizeFn::linear(pc.len, 1.0, q.powi(m as i32));
                (start[i], end[i]) = end_edges(&f, pc.len, m);
                counts[i] = Some(PieceCount {
                    size: f,
                    m,
                    ideal: Some(ideal),
                });
            }
        }
    }
    let lines = |i: usize, start: &[f64], end: &[f64]| -> Vec<SizeLine> {
        let pc = &plan.pieces[i];
        let PieceSizing::Free { a, b } = pc.sizing else {
            unreachable!("only free pieces are graded")
        };
        let (prev, next) = ((i + p - 1) % p, (i + 1) % p);
        vec![
            SizeLine {
                h0: a,
                slope: (b - a) / pc.len,
            },
            SizeLine {
                h0: pc.len,
                slope: 0.0,
            },
            SizeLine {
                h0: rho * end[prev],
                slope: g,
            },
            SizeLine {
                h0: rho * start[next] + g * pc.len,
                slope: -g,
            },
        ]
    };
    // Floors next to a coarser neighbour whose spacing the user fixed: that side cannot be
    // refined, so this one is coarsened towards it (a cone falling from about J / max_ratio).
    // (Those neighbours' end edges are final, so the floors are computed once.)
    let fall = g / g.exp_m1();
    let floors: Vec<Vec<SizeLine>> = (0..p)
        .map(|i| {
            let pc = &plan.pieces[i];
            let (prev, next) = ((i + p - 1) % p, (i + 1) % p);
            let mut out = Vec::new();
            if pc.is_free() && !plan.pieces[prev].is_free() {
                out.push(SizeLine {
                    h0: fall * end[prev],
                    slope: -g,
                });
            }
            if pc.is_free() && !plan.pieces[next].is_free() {
                out.push(SizeLine {
                    h0: fall * start[next] - g * pc.len,
                    slope: g,
                });
            }
            out
        })
        .collect();
    let floor_at = |i: usize, s: f64| floors[i].iter().map(|l| l.at(s)).fold(0.0, f64::max);
    for i in 0..p {
        if plan.pieces[i].is_free() {
            start[i] = start[i].max(floor_at(i, 0.0));
            end[i] = end[i].max(floor_at(i, plan.pieces[i].len));
        }
    }
    // Propagate the limits around the loop until nothing shrinks (monotone, so it ends).
    let free: Vec<usize> = (0..p).filter(|&i| plan.pieces[i].is_free()).collect();
    for _sweep in 0..(2 * p + 8) {
        let mut changed = false;
        for &i in free.iter().chain(free.iter().rev()) {
            let ls = lines(i, &start, &end);
            let len = plan.pieces[i].len;
            let s = ls
                .iter()
                .map(|l| l.at(0.0))
                .fold(f64::INFINITY, f64::min)
                .max(floor_at(i, 0.0));
            let e = ls
                .iter()
                .map(|l| l.at(len))
                .fold(f64::INFINITY, f64::min)
                .max(floor_at(i, len));
            if s < start[i] * (1.0 - 1e-12) || e < end[i] * (1.0 - 1e-12) {
                changed = true;
            }
            start[i] = s.min(start[i]);
            end[i] = e.min(end[i]);
        }
        if !changed {
            break;
        }
    }
    for &i in &free {
        let f = SizeFn::envelope(plan.pieces[i].len, &lines(i, &start, &end), &floors[i]);
        let ideal = f.integral();
        let m = round_count(plan, &plan.pieces[i], ideal)?;
        counts[i] = Some(PieceCount {
            size: f,
            m,
            ideal: Some(ideal),
        });
    }
    Ok(counts
        .into_iter()
        .map(|c| c.expect("every piece counted"))
        .collect())
}

/// The nearest count (at least 1), refusing absurd ones.
fn round_count(plan: &LoopPlan, piece: &Piece, ideal: f64) -> Located<usize> {
    if ideal.is_nan() || ideal > MAX_EDGES {
        let at = in_loop(plan.index, Some(piece.curve));
        return Err(at(Error::InvalidDomain(format!(
            "{}, curve {}: its sizes ask for about {ideal:.3e} edges on a length of {} (more than \
             {MAX_EDGES:e}); is a size too small?",
            plan.name(),
            piece.curve,
            piece.len
        ))));
    }
    Ok((ideal.round() as usize).max(1))
}

/// How far from ideal a free piece's spacing would be with `m` edges.
fn deviation(ideal: f64, m: usize) -> f64 {
    (m as f64 / ideal.max(f64::MIN_POSITIVE)).ln().abs()
}

/// A loop needs at least 3 edges; add them where the spacing suffers least.
fn ensure_min_edges(plan: &LoopPlan, counts: &mut [PieceCount]) -> Located<()> {
    loop {
        let total: usize = counts.iter().map(|c| c.m).sum();
        if total >= 3 {
            return Ok(());
        }
        let best = (0..counts.len())
            .filter_map(|i| {
                counts[i]
                    .ideal
                    .map(|id| (i, deviation(id, counts[i].m + 1)))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((i, _)) => counts[i].m += 1,
            None => {
                let at = in_loop(plan.index, None);
                return Err(at(Error::InvalidDomain(format!(
                    "{} has only {total} boundary edges, all fixed by `n`; a loop needs at least 3",
                    plan.name()
                ))));
            }
        }
    }
}

/// Make the total edge count even by moving one free count by one, where the spacing
/// changes least; if every count is fixed, say which loops and curves to change.
fn fix_parity(plans: &[LoopPlan], all: &mut [Vec<PieceCount>]) -> Result<()> {
    let total: usize = all.iter().flatten().map(|c| c.m).sum();
    if total % 2 == 0 {
        return Ok(());
    }
    let mut best: Option<(f64, usize, usize, usize)> = None;
    for (li, counts) in all.iter().enumerate() {
        let loop_total: usize = counts.iter().map(|c| c.m).sum();
        for (pi, c) in counts.iter().enumerate() {
            let Some(ideal) = c.ideal else { continue };
            let mut options = vec![c.m + 1];
            if c.m > 1 && loop_total > 3 {
                options.push(c.m - 1);
            }
            for m in options {
                let d = deviation(ideal, m);
                if best.is_none_or(|b| d < b.0) {
                    best = Some((d, li, pi, m));
                }
            }
        }
    }
    match best {
        Some((_, li, pi, m)) => {
            all[li][pi].m = m;
            Ok(())
        }
        None => Err(odd_fixed_error(plans, all, total)),
    }
}

fn odd_fixed_error(plans: &[LoopPlan], all: &[Vec<PieceCount>], total: usize) -> Error {
    let per_loop: Vec<String> = plans
        .iter()
        .zip(all)
        .map(|(p, c)| format!("{} has {}", p.name(), c.iter().map(|c| c.m).sum::<usize>()))
        .collect();
    const LIST: usize = 12;
    let mut curves = Vec::new();
    for (plan, counts) in plans.iter().zip(all) {
        let mut ci_seen = None;
        for (piece, _) in plan.pieces.iter().zip(counts) {
            if ci_seen == Some(piece.curve) {
                continue;
            }
            ci_seen = Some(piece.curve);
            let m: usize = plan
                .pieces
                .iter()
                .zip(counts)
                .filter(|(p, _)| p.curve == piece.curve)
                .map(|(_, c)| c.m)
                .sum();
            curves.push(format!("{} curve {} (n = {m})", plan.name(), piece.curve));
        }
    }
    let more = curves.len().saturating_sub(LIST);
    curves.truncate(LIST);
    let mut list = curves.join(", ");
    if more > 0 {
        list.push_str(&format!(" and {more} more"));
    }
    Error::InvalidDomain(format!(
        "the boundary has {total} edges in total, an odd number, and every edge count is fixed by \
         `n`; an all-quad mesh needs an even number of boundary edges ({}). Give one more (or one \
         less) edge to one of: {list}; or replace an `n` by a `size`",
        per_loop.join(", ")
    ))
}

/// Arclength positions of every piece's nodes, both ends included.
fn positions(plan: &LoopPlan, counts: &[PieceCount]) -> Vec<Vec<f64>> {
    plan.pieces
        .iter()
        .zip(counts)
        .map(|(pc, c)| {
            let mut s = Vec::with_capacity(c.m + 1);
            s.push(0.0);
            c.size.place(c.m, &mut s);
            s.push(pc.len);
            s
        })
        .collect()
}

/// How much joins with a free side, and cone-graded stretches, jump beyond `max_ratio`:
/// the sum of `ln(ratio / max_ratio)` over the offending pairs (0 when none).
fn max_ratio_excess(plan: &LoopPlan, counts: &[PieceCount], max_ratio: f64) -> f64 {
    let limit = max_ratio * (1.0 + 1e-9);
    let pos = positions(plan, counts);
    let p = plan.pieces.len();
    let ratio = |a: f64, b: f64| (a / b).max(b / a);
    let mut excess = 0.0;
    for i in 0..p {
        let s = &pos[i];
        let piece = &plan.pieces[i];
        if let PieceSizing::Free { a, b } = piece.sizing {
            // The user's own grading may be steeper than max_ratio; only the added one counts.
            let c = counts[i].size.integral() / counts[i].m as f64;
            let own = ((b - a).abs() / piece.len * c).exp() * (1.0 + 1e-6);
            for w in s.windows(3) {
                let r = ratio(w[1] - w[0], w[2] - w[1]);
                if r > limit && r > own {
                    excess += (r / max_ratio).ln();
                }
            }
        }
        let next = (i + 1) % p;
        let last = s[s.len() - 1] - s[s.len() - 2];
        let first = pos[next][1];
        let r = ratio(last, first);
        if (piece.is_free() || plan.pieces[next].is_free()) && r > limit {
            excess += (r / max_ratio).ln();
        }
    }
    excess
}

/// The nodes and edge tags of one loop.
fn place_loop(plan: &LoopPlan, counts: &[PieceCount]) -> BoundaryLoop {
    let total: usize = counts.iter().map(|c| c.m).sum();
    let mut points = Vec::with_capacity(total);
    let mut edge_tags = Vec::with_capacity(total);
    let mut s = Vec::new();
    for (pc, c) in plan.pieces.iter().zip(counts) {
        s.clear();
        c.size.place(c.m, &mut s);
        points.push(pc.path.start());
        points.extend(s.iter().map(|&x| pc.path.point_at(x)));
        edge_tags.extend(std::iter::repeat_n(pc.tag, c.m));
    }
    BoundaryLoop { points, edge_tags }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::Direction;

    fn p(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }

    fn rect(w: f64, h: f64) -> Vec<CurveSpec> {
        vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(w, 0.0))).with_tag("bottom"),
            CurveSpec::new(Curve::line_to(p(w, h))).with_tag("right"),
            CurveSpec::new(Curve::line_to(p(0.0, h))).with_tag("top"),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_tag("left"),
        ]
    }

    fn one_loop(curves: Vec<CurveSpec>) -> Geometry {
        Geometry::new(vec![GeometryLoop::new(curves)])
    }

    fn edge_lengths(l: &BoundaryLoop) -> Vec<f64> {
        let n = l.len();
        (0..n)
            .map(|i| l.points[i].dist(l.points[(i + 1) % n]))
            .collect()
    }

    /// Edges of the loop carrying tag `t`, in loop order, starting after a change of tag.
    fn runs(d: &Domain, li: usize, tag: &str) -> Vec<f64> {
        let l = &d.loops[li];
        let t = d.tags.iter().position(|x| x == tag).unwrap() as TagId;
        let e = edge_lengths(l);
        let n = l.len();
        let start = (0..n)
            .find(|&i| l.edge_tags[i] == t && l.edge_tags[(i + n - 1) % n] != t)
            .unwrap_or(0);
        (0..n)
            .map(|k| (start + k) % n)
            .filter(|&i| l.edge_tags[i] == t)
            .map(|i| e[i])
            .collect()
    }

    fn max_neighbour_ratio(l: &BoundaryLoop) -> f64 {
        let e = edge_lengths(l);
        let n = e.len();
        (0..n)
            .map(|i| (e[i] / e[(i + 1) % n]).max(e[(i + 1) % n] / e[i]))
            .fold(1.0, f64::max)
    }

    #[test]
    fn lines_uniform_size_nodes_on_the_lines_and_corners_kept() {
        let d = discretize(&one_loop(rect(4.0, 2.0)).with_size(0.25)).unwrap();
        let l = &d.loops[0];
        assert_eq!(l.len(), 48);
        for c in [p(0.0, 0.0), p(4.0, 0.0), p(4.0, 2.0), p(0.0, 2.0)] {
            assert!(l.points.contains(&c), "corner {c:?} must be a node");
        }
        for q in &l.points {
            let on_side = q.y.abs() < 1e-12
                || (q.y - 2.0).abs() < 1e-12
                || q.x.abs() < 1e-12
                || (q.x - 4.0).abs() < 1e-12;
            assert!(on_side, "{q:?}");
        }
        for e in edge_lengths(l) {
            assert!((e - 0.25).abs() < 1e-12);
        }
        assert!(l.signed_area() > 0.0);
    }

    #[test]
    fn arcs_by_center_and_through_lie_on_their_circle() {
        // Half disk: bottom line and a counter-clockwise half circle on top.
        let c = p(1.0, 0.5);
        for via in [
            ArcVia::Center {
                center: c,
                direction: Direction::Ccw,
            },
            ArcVia::Through(p(1.0, 1.5)),
        ] {
            let g = one_loop(vec![
                CurveSpec::new(Curve::line(p(0.0, 0.5), p(2.0, 0.5))),
                CurveSpec::new(Curve::Arc {
                    from: None,
                    to: p(0.0, 0.5),
                    via,
                })
                .with_tag("arc"),
            ])
            .with_size(0.1);
            let d = discretize(&g).unwrap();
            let l = &d.loops[0];
            let arc_tag = d.tags.iter().position(|t| t == "arc").unwrap() as TagId;
            let mut on_arc = 0usize;
            for i in 0..l.len() {
                if l.edge_tags[i] == arc_tag {
                    let q = l.points[(i + 1) % l.len()];
                    assert!((q.dist(c) - 1.0).abs() < 1e-12, "{q:?}");
                    assert!(q.y >= 0.5 - 1e-15);
                    on_arc += 1;
                }
            }
            let expect = (std::f64::consts::PI / 0.1).round() as usize;
            assert!(on_arc.abs_diff(expect) <= 1, "{on_arc} vs {expect}");
            assert!(l.points.contains(&p(2.0, 0.5)) && l.points.contains(&p(0.0, 0.5)));
        }
        // Clockwise from the same ends goes below.
        let g = one_loop(vec![
            CurveSpec::new(Curve::line(p(0.0, 0.5), p(2.0, 0.5))),
            CurveSpec::new(Curve::arc(None, p(0.0, 0.5), c, Direction::Cw)),
        ])
        .with_size(0.1);
        let d = discretize(&g).unwrap();
        assert!(d.loops[0].points.iter().all(|q| q.y <= 0.5 + 1e-15));
        assert!(d.loops[0].points.iter().any(|q| q.y < -0.49));
    }

    #[test]
    fn circle_with_fixed_count_and_size() {
        let g = one_loop(vec![
            CurveSpec::new(Curve::circle(p(3.0, -1.0), 2.0)).with_n(40)
        ]);
        let d = discretize(&g).unwrap();
        let l = &d.loops[0];
        assert_eq!(l.len(), 40);
        assert!(l.points.contains(&p(5.0, -1.0)));
        for q in &l.points {
            assert!((q.dist(p(3.0, -1.0)) - 2.0).abs() < 1e-12);
        }
        let e = edge_lengths(l);
        assert!(e.iter().all(|x| (x - e[0]).abs() < 1e-12));
        let g = one_loop(vec![
            CurveSpec::new(Curve::circle(p(0.0, 0.0), 1.0)).with_size(0.1)
        ]);
        assert_eq!(
            discretize(&g).unwrap().node_count(),
            62,
            "2 pi / 0.1 = 62.8: 63 is odd, 62 is closer than 64"
        );
    }

    #[test]
    fn polyline_keeps_vertices_and_splits_a_fixed_count() {
        let pts = vec![p(0.0, 0.0), p(3.0, 0.0), p(3.0, 1.0), p(0.0, 1.0)];
        let g = one_loop(vec![
            CurveSpec::new(Curve::polyline(pts.clone()))
                .with_n(14)
                .with_tag("u"),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(2),
        ]);
        let d = discretize(&g).unwrap();
        let l = &d.loops[0];
        assert_eq!(l.len(), 16);
        for v in &pts {
            assert!(l.points.contains(v));
        }
        // 14 edges over lengths 3, 1, 3: 6, 2, 6.
        let e = edge_lengths(l);
        assert!(e.iter().all(|x| (x - 0.5).abs() < 1e-12), "{e:?}");
        let g = one_loop(vec![
            CurveSpec::new(Curve::polyline(pts)).with_n(2),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(2),
        ]);
        let e = discretize(&g).unwrap_err().to_string();
        assert!(
            e.contains("less than the polyline's 3 segments") && e.contains("curve 0 (polyline)"),
            "{e}"
        );
    }

    #[test]
    fn spline_nodes_and_ends() {
        let pts = vec![p(0.0, 0.0), p(1.0, 0.4), p(2.0, 0.3), p(3.0, 0.0)];
        let g = one_loop(vec![
            CurveSpec::new(Curve::spline(pts.clone()))
                .with_size(0.05)
                .with_tag("s"),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_size(0.05),
        ]);
        let d = discretize(&g).unwrap();
        let l = &d.loops[0];
        assert!(l.points.contains(&p(0.0, 0.0)) && l.points.contains(&p(3.0, 0.0)));
        let sp = SplinePath::new(&pts, false).unwrap();
        // Every spline node is an evaluation of the spline: project it back onto the curve.
        let t = d.tags.iter().position(|x| x == "s").unwrap() as TagId;
        let n = l.len();
        let mut checked = 0;
        for i in 0..n {
            if l.edge_tags[i] == t && l.edge_tags[(i + n - 1) % n] == t {
                assert!(distance_to_spline(&sp, l.points[i]) < 1e-12);
                checked += 1;
            }
        }
        assert!(checked > 50);
        let e = runs(&d, 0, "s");
        let (lo, hi) = e
            .iter()
            .fold((f64::MAX, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(
            hi / lo < 1.0 + 1e-3,
            "spacing along the spline arclength is uniform: {lo} {hi}"
        );
    }

    #[test]
    fn periodic_spline_alone_in_its_loop() {
        let pts: Vec<Point> = (0..12)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 12.0;
                p(3.0 * a.cos(), 2.0 * a.sin() + 0.3 * (3.0 * a).sin())
            })
            .collect();
        let g = one_loop(vec![
            CurveSpec::new(Curve::periodic_spline(pts.clone())).with_size(0.1)
        ]);
        let d = discretize(&g).unwrap();
        let l = &d.loops[0];
        assert!(l.points.contains(&pts[0]));
        let sp = SplinePath::new(&pts, true).unwrap();
        for q in &l.points {
            assert!(distance_to_spline(&sp, *q) < 1e-12);
        }
        // Smooth everywhere, also across the start: no spacing jump there.
        assert!(max_neighbour_ratio(l) < 1.01);
        let g = one_loop(vec![
            CurveSpec::new(Curve::periodic_spline(pts)),
            CurveSpec::new(Curve::line(p(3.0, 0.0), p(0.0, 0.0))),
        ]);
        let e = discretize(&g.with_size(0.1)).unwrap_err().to_string();
        assert!(
            e.contains("curve 0 (spline)") && e.contains("alone in its loop"),
            "{e}"
        );
    }

    fn distance_to_spline(sp: &SplinePath, q: Point) -> f64 {
        let mut best = f64::MAX;
        for seg in 0..sp.segment_count() {
            let (mut u, mut d) = (0.0, f64::MAX);
            for k in 0..=400 {
                let uu = k as f64 / 400.0;
                let dd = sp.eval(seg, uu).dist(q);
                if dd < d {
                    (u, d) = (uu, dd);
                }
            }
            // Golden-section refinement around the best sample.
            let (mut a, mut b) = ((u - 0.0025).max(0.0), (u + 0.0025).min(1.0));
            for _ in 0..200 {
                let m1 = a + (b - a) * 0.382;
                let m2 = a + (b - a) * 0.618;
                if sp.eval(seg, m1).dist(q) < sp.eval(seg, m2).dist(q) {
                    b = m2;
                } else {
                    a = m1;
                }
            }
            best = best.min(sp.eval(seg, 0.5 * (a + b)).dist(q)).min(d);
        }
        best
    }

    #[test]
    fn grading_by_sizes_and_by_ratio() {
        // size_start/size_end: a geometric progression from about 0.1 to about 1.
        let g = one_loop(vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0)))
                .with_grading(0.1, 1.0)
                .with_tag("g"),
            CurveSpec::new(Curve::line_to(p(10.0, 5.0))).with_n(5),
            CurveSpec::new(Curve::line_to(p(0.0, 5.0))).with_n(10),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(50),
        ]);
        let d = discretize(&g).unwrap();
        let e = runs(&d, 0, "g");
        let q = e[1] / e[0];
        for w in e.windows(2) {
            assert!((w[1] / w[0] - q).abs() < 1e-9);
        }
        assert!(
            (e[0] - 0.1).abs() < 0.02 && (e[e.len() - 1] - 1.0).abs() < 0.15,
            "{e:?}"
        );
        // ratio with n: exact.
        let g = one_loop(vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0)))
                .with_n(10)
                .with_ratio(1.2)
                .with_tag("g"),
            CurveSpec::new(Curve::line_to(p(10.0, 5.0))).with_n(6),
            CurveSpec::new(Curve::line_to(p(0.0, 5.0))).with_n(10),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(2),
        ]);
        let d = discretize(&g).unwrap();
        let e = runs(&d, 0, "g");
        assert_eq!(e.len(), 10);
        for w in e.windows(2) {
            assert!((w[1] / w[0] - 1.2).abs() < 1e-9);
        }
        let first = 10.0 * 0.2 / (1.2f64.powi(10) - 1.0);
        assert!((e[0] - first).abs() < 1e-9);
        // n with sizes: the count is kept, the spacing graded in that proportion.
        let g = one_loop(vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0)))
                .with_n(10)
                .with_grading(0.5, 2.0)
                .with_tag("g"),
            CurveSpec::new(Curve::line_to(p(10.0, 5.0))).with_n(5),
            CurveSpec::new(Curve::line_to(p(0.0, 5.0))).with_n(10),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(5),
        ]);
        let d = discretize(&g).unwrap();
        let e = runs(&d, 0, "g");
        assert_eq!(e.len(), 10);
        let q = e[1] / e[0];
        assert!(q > 1.1);
        for w in e.windows(2) {
            assert!((w[1] / w[0] - q).abs() < 1e-9);
        }
        // ratio with size_end: the count follows, the ratio stays exact.
        let g = one_loop(vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0)))
                .with_size_end(0.2)
                .with_ratio(0.9)
                .with_tag("g"),
            CurveSpec::new(Curve::line_to(p(10.0, 5.0))).with_n(20),
            CurveSpec::new(Curve::line_to(p(0.0, 5.0))).with_n(10),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(2),
        ]);
        let d = discretize(&g).unwrap();
        let e = runs(&d, 0, "g");
        for w in e.windows(2) {
            assert!((w[1] / w[0] - 0.9).abs() < 1e-9);
        }
        assert!((e[e.len() - 1] - 0.2).abs() < 0.03, "{e:?}");
        // A shrinking progression that cannot cover the curve.
        let g = one_loop(vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0)))
                .with_size_start(1.0)
                .with_ratio(0.5),
            CurveSpec::new(Curve::line_to(p(0.0, 1.0))).with_size(1.0),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_size(1.0),
        ]);
        let e = discretize(&g).unwrap_err().to_string();
        assert!(e.contains("add up to at most 2"), "{e}");
    }

    #[test]
    fn sizes_are_smoothed_where_curves_meet() {
        // A long coarse side (1.0) meets a fine one (0.05).
        let mut curves = rect(20.0, 2.0);
        curves[0] = curves[0].clone().with_size(1.0);
        curves[1] = curves[1].clone().with_size(0.05);
        let g = one_loop(curves).with_size(1.0);
        let d = discretize(&g).unwrap();
        let r = max_neighbour_ratio(&d.loops[0]);
        assert!(r <= 1.5 * (1.0 + 1e-9), "max ratio {r}");
        let bottom = runs(&d, 0, "bottom");
        // Graded near the fine side only: the first edges are still about 1.
        assert!(
            (bottom[0] - 1.0).abs() < 0.15 && bottom[bottom.len() - 1] < 0.1,
            "{bottom:?}"
        );
        // A larger max_ratio grades less.
        let d2 = discretize(&g.clone().with_max_ratio(3.0)).unwrap();
        assert!(d2.node_count() < d.node_count());
        assert!(max_neighbour_ratio(&d2.loops[0]) <= 3.0 * (1.0 + 1e-9));
    }

    #[test]
    fn fixed_counts_on_both_sides_are_not_smoothed_but_a_free_side_is() {
        let g = one_loop(vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0)))
                .with_n(10)
                .with_tag("a"),
            CurveSpec::new(Curve::line_to(p(10.0, 1.0)))
                .with_n(20)
                .with_tag("b"),
            CurveSpec::new(Curve::line_to(p(0.0, 1.0))).with_n(10),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(20),
        ]);
        let d = discretize(&g).unwrap();
        assert_eq!(runs(&d, 0, "a"), vec![1.0; 10]);
        let g = one_loop(vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0)))
                .with_size(1.0)
                .with_tag("a"),
            CurveSpec::new(Curve::line_to(p(10.0, 1.0)))
                .with_n(20)
                .with_tag("b"),
            CurveSpec::new(Curve::line_to(p(0.0, 1.0))).with_size(1.0),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(20),
        ]);
        let d = discretize(&g).unwrap();
        // The fixed side keeps its uniform 0.05 edges; the free sides are graded down to it.
        assert!(runs(&d, 0, "b").iter().all(|e| (e - 0.05).abs() < 1e-12));
        let a = runs(&d, 0, "a");
        let mid = a[a.len() / 2];
        assert!(
            (mid - 1.0).abs() < 0.1 && a[0] < 0.08 && a[a.len() - 1] < 0.08,
            "{a:?}"
        );
        assert!(max_neighbour_ratio(&d.loops[0]) <= 1.5 * (1.0 + 1e-9));
    }

    /// Deterministic pseudo-random numbers in [0, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut rng = crate::testing::Rng::new(seed);
        move || rng.f64()
    }

    /// Random star-shaped polygon, `max_ratio`, and per-side sizing (`fixed_side`: which side,
    /// if any, gets a fixed count).
    fn random_loop(
        rnd: &mut impl FnMut() -> f64,
        fixed_side: bool,
    ) -> (Vec<Point>, f64, Vec<CurveSpec>) {
        let k = 3 + (rnd() * 6.0) as usize;
        let pts: Vec<Point> = (0..k)
            .map(|i| {
                let a = std::f64::consts::TAU * (i as f64 + 0.3 * rnd()) / k as f64;
                let r = 1.0 + 9.0 * rnd();
                p(r * a.cos(), r * a.sin())
            })
            .collect();
        let max_ratio = 1.2 + 1.8 * rnd();
        let fixed = if fixed_side {
            Some((rnd() * k as f64) as usize)
        } else {
            None
        };
        let curves = (0..k)
            .map(|i| {
                let c = CurveSpec::new(Curve::line(pts[i], pts[(i + 1) % k]));
                if fixed == Some(i) {
                    return c.with_n(1 + (rnd() * 20.0) as usize);
                }
                match (rnd() * 4.0) as usize {
                    0 => c.with_grading(0.01 + rnd(), 0.01 + rnd()),
                    _ => c.with_size(0.005 + 2.0 * rnd() * rnd()),
                }
            })
            .collect();
        (pts, max_ratio, curves)
    }

    /// Ratio of the two edges at each corner (curve join) of a one-loop domain, by corner.
    fn corner_ratios(d: &Domain, corners: &[Point]) -> Vec<(usize, f64)> {
        let l = &d.loops[0];
        let e = edge_lengths(l);
        let n = l.len();
        (0..n)
            .filter_map(|i| {
                let j = (i + 1) % n;
                let c = corners.iter().position(|&q| q == l.points[j])?;
                Some((c, (e[i] / e[j]).max(e[j] / e[i])))
            })
            .collect()
    }

    #[test]
    fn smoothing_holds_at_every_join_of_random_free_loops() {
        let mut rnd = uniform(0x2545_f491_4f6c_dd1d);
        for case in 0..400 {
            let (pts, max_ratio, curves) = random_loop(&mut rnd, false);
            let d = discretize(&one_loop(curves.clone()).with_max_ratio(max_ratio)).unwrap();
            assert_eq!(d.node_count() % 2, 0);
            for (c, r) in corner_ratios(&d, &pts) {
                assert!(
                    r <= max_ratio * (1.0 + 1e-9),
                    "case {case}: ratio {r} > {max_ratio} at corner {c}: {curves:?}"
                );
            }
        }
    }

    #[test]
    fn smoothing_next_to_a_fixed_count_grades_the_free_side() {
        let mut rnd = uniform(0x9e37_79b9_7f4a_7c15);
        let mut checked = 0;
        for case in 0..400 {
            let (pts, max_ratio, curves) = random_loop(&mut rnd, true);
            let d = discretize(&one_loop(curves.clone()).with_max_ratio(max_ratio)).unwrap();
            let k = pts.len();
            let f = (0..k).find(|&i| curves[i].sizing.n.is_some()).unwrap();
            // The fixed curve keeps its count and uniform spacing.
            let e = edge_lengths(&d.loops[0]);
            let want = pts[f].dist(pts[(f + 1) % k]) / curves[f].sizing.n.unwrap() as f64;
            let on_f = e
                .iter()
                .filter(|&&x| (x - want).abs() < 1e-9 * want)
                .count();
            assert!(on_f >= curves[f].sizing.n.unwrap(), "case {case}");
            // Both of its joins are graded (the ones between free curves are too, unless a short
            // curve is squeezed between the fixed spacing and a different free one).
            let free_len = |c: usize| {
                let i = if c == f { (f + k - 1) % k } else { (f + 1) % k };
                pts[i].dist(pts[(i + 1) % k])
            };
            for (c, r) in corner_ratios(&d, &pts) {
                // (A free curve too short to grade from the fixed edge is left out.)
                let room = want * (1.0 + 2.0 / max_ratio.ln());
                if (c == f || c == (f + 1) % k) && free_len(c) > room {
                    checked += 1;
                    assert!(
                        r <= max_ratio * (1.0 + 1e-9),
                        "case {case}: ratio {r} > {max_ratio} at corner {c}: {curves:?}"
                    );
                }
            }
        }
        assert!(checked > 200, "only {checked} joins checked");
    }

    #[test]
    fn parity_is_fixed_on_the_least_sensitive_free_curve() {
        // 40 + 3 + 40 + 3 edges outside, a fixed 3 on the hole: 89. The fix goes to a long side
        // (relative change 1/40), not to the short one (1/3) or the fixed hole.
        let g = Geometry::new(vec![
            GeometryLoop::new(vec![
                CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0)))
                    .with_size(0.25)
                    .with_tag("a"),
                CurveSpec::new(Curve::line_to(p(10.0, 0.75)))
                    .with_size(0.25)
                    .with_tag("b"),
                CurveSpec::new(Curve::line_to(p(0.0, 0.75)))
                    .with_size(0.25)
                    .with_tag("c"),
                CurveSpec::new(Curve::line_to(p(0.0, 0.0)))
                    .with_n(3)
                    .with_tag("d"),
            ]),
            GeometryLoop::new(vec![
                CurveSpec::new(Curve::circle(p(5.0, 0.375), 0.2)).with_n(3)
            ]),
        ]);
        let d = discretize(&g).unwrap();
        assert_eq!(d.node_count(), 90);
        assert_eq!(d.loops[1].len(), 3);
        assert_eq!(runs(&d, 0, "b").len(), 3);
        assert_eq!(runs(&d, 0, "d").len(), 3);
        assert_eq!(runs(&d, 0, "a").len() + runs(&d, 0, "c").len(), 81);
    }

    #[test]
    fn odd_total_with_every_count_fixed_is_an_error_naming_loops_and_curves() {
        let g = Geometry::new(vec![
            GeometryLoop::new(vec![
                CurveSpec::new(Curve::line(p(0.0, 0.0), p(10.0, 0.0))).with_n(10),
                CurveSpec::new(Curve::line_to(p(10.0, 10.0))).with_n(10),
                CurveSpec::new(Curve::line_to(p(0.0, 10.0))).with_n(10),
                CurveSpec::new(Curve::line_to(p(0.0, 0.0))).with_n(10),
            ]),
            GeometryLoop::new(vec![
                CurveSpec::new(Curve::circle(p(5.0, 5.0), 1.0)).with_n(21)
            ])
            .with_tag("pin"),
        ]);
        let e = discretize(&g).unwrap_err();
        assert!(matches!(e, Error::InvalidDomain(_)));
        let m = e.to_string();
        for part in [
            "61 edges",
            "odd",
            "loop 0 ('outer') has 40",
            "loop 1 ('pin') has 21",
            "loop 0 ('outer') curve 3 (n = 10)",
            "loop 1 ('pin') curve 0 (n = 21)",
        ] {
            assert!(m.contains(part), "missing '{part}' in: {m}");
        }
    }

    #[test]
    fn tags_follow_their_curves_through_orientation_fixes() {
        // The outer loop is given clockwise and the hole counter-clockwise: both are reversed.
        let outer = vec![
            CurveSpec::new(Curve::line(p(0.0, 0.0), p(0.0, 4.0))).with_tag("left"),
            CurveSpec::new(Curve::line_to(p(6.0, 4.0))).with_tag("top"),
            CurveSpec::new(Curve::line_to(p(6.0, 0.0))).with_tag("right"),
            CurveSpec::new(Curve::line_to(p(0.0, 0.0))),
        ];
        let hole = vec![
            CurveSpec::new(Curve::line(p(2.0, 1.0), p(4.0, 1.0))).with_tag("h_bottom"),
            CurveSpec::new(Curve::line_to(p(3.0, 3.0))),
            CurveSpec::new(Curve::line_to(p(2.0, 1.0))),
        ];
        let g = Geometry::new(vec![
            GeometryLoop::new(outer).with_tag("wall"),
            GeometryLoop::new(hole),
        ])
        .with_size(0.5);
        let d = discretize(&g).unwrap();
        assert!(d.loops[0].signed_area() > 0.0 && d.loops[1].signed_area() < 0.0);
        let check = |li: usize, tag: &str, on: &dyn Fn(Point) -> bool| {
            let t = d
                .tags
                .iter()
                .position(|x| x == tag)
                .unwrap_or_else(|| panic!("no tag {tag}")) as TagId;
            let l = &d.loops[li];
            let n = l.len();
            let mut count = 0;
            for i in 0..n {
                let mid = l.points[i].lerp(l.points[(i + 1) % n], 0.5);
                assert_eq!(
                    l.edge_tags[i] == t,
                    on(mid),
                    "loop {li} edge {i} tag {}",
                    d.tags[l.edge_tags[i] as usize]
                );
                count += (l.edge_tags[i] == t) as usize;
            }
            assert!(count > 0);
        };
        check(0, "left", &|m| m.x == 0.0);
        check(0, "top", &|m| m.y == 4.0);
        check(0, "right", &|m| m.x == 6.0);
        check(0, "wall", &|m| m.y == 0.0);
        check(1, "h_bottom", &|m| m.y == 1.0);
        check(1, "hole1", &|m| m.y != 1.0);
    }

    #[test]
    fn outer_flag_puts_that_loop_first() {
        let g = Geometry::new(vec![
            GeometryLoop::new(vec![CurveSpec::new(Curve::circle(p(5.0, 5.0), 1.0))]),
            GeometryLoop::new(rect(10.0, 10.0)).outer().with_tag("box"),
        ])
        .with_size(0.5);
        let d = discretize(&g).unwrap();
        assert!(d.loops[0].points.contains(&p(10.0, 10.0)));
        assert_eq!(d.tags[d.loops[1].edge_tags[0] as usize], "hole1");
        let mut g2 = g.clone();
        g2.loops[0].outer = true;
        let e = discretize(&g2).unwrap_err().to_string();
        assert!(e.contains("loops [0, 1]") && e.contains("outer"), "{e}");
    }

    #[test]
    fn bad_input_is_a_located_error() {
        let cases: Vec<(Geometry, &[&str])> = vec![
            (
                one_loop(vec![
                    CurveSpec::new(Curve::line(p(0.0, 0.0), p(1.0, 0.0))),
                    CurveSpec::new(Curve::line(p(1.0, 0.01), p(0.0, 1.0))),
                    CurveSpec::new(Curve::line_to(p(0.0, 0.0))),
                ])
                .with_size(0.1),
                &[
                    "loop 0",
                    "curve 0 (line) ends at (1, 0)",
                    "curve 1 (line) starts at (1, 0.01)",
                    "gap 1e-2",
                ],
            ),
            (
                one_loop(vec![
                    CurveSpec::new(Curve::line(p(0.0, 0.0), p(1.0, 0.0))),
                    CurveSpec::new(Curve::line_to(p(0.0, 1.0))),
                    CurveSpec::new(Curve::line_to(p(0.0, 0.5))),
                ])
                .with_size(0.1),
                &[
                    "does not close",
                    "curve 2 (line) ends at (0, 0.5)",
                    "gap 5e-1",
                ],
            ),
            (
                one_loop(vec![CurveSpec::new(Curve::circle(p(0.0, 0.0), 0.0))]).with_size(0.1),
                &[
                    "loop 0",
                    "curve 0 (circle)",
                    "radius must be a positive number, got 0",
                ],
            ),
            (
                one_loop(vec![CurveSpec::new(Curve::circle(p(f64::NAN, 0.0), 1.0))]).with_size(0.1),
                &[
                    "curve 0 (circle)",
                    "`center` (NaN, 0) is not a finite point",
                ],
            ),
            (
                one_loop(rect(1.0, 1.0)).with_size(-0.1),
                &["`size` must be a positive finite number, got -0.1"],
            ),
            (
                one_loop(vec![
                    CurveSpec::new(Curve::circle(p(0.0, 0.0), 1.0)).with_size(f64::INFINITY)
                ]),
                &[
                    "curve 0 (circle)",
                    "`size` must be a positive finite number, got inf",
                ],
            ),
            (
                one_loop(rect(1.0, 1.0)),
                &["curve 0 (line)", "no size for this curve"],
            ),
            (
                one_loop(rect(1.0, 1.0)).with_size(0.1).with_max_ratio(0.9),
                &["`max_ratio` must be a finite number greater than 1, got 0.9"],
            ),
            (
                one_loop(vec![
                    CurveSpec::new(Curve::circle(p(0.0, 0.0), 1.0)),
                    CurveSpec::new(Curve::line(p(0.0, 0.0), p(1.0, 0.0))),
                ])
                .with_size(0.1),
                &["curve 0 (circle)", "must be alone in its loop"],
            ),
            (
                one_loop(vec![
                    CurveSpec::new(Curve::line(p(0.0, 0.0), p(1.0, 0.0))),
                    CurveSpec::new(Curve::arc(None, p(0.0, 2.0), p(0.0, 0.0), Direction::Ccw)),
                    CurveSpec::new(Curve::line_to(p(0.0, 0.0))),
                ])
                .with_size(0.1),
                &["curve 1 (arc)", "both ends must lie on one circle"],
            ),
            (
                one_loop(vec![
                    CurveSpec::new(Curve::circle(p(0.0, 0.0), 1.0)).with_n(2)
                ]),
                &["loop 0 ('outer') has only 2 boundary edges"],
            ),
            (
                one_loop(vec![CurveSpec::new(Curve::circle(p(0.0, 0.0), 1.0))
                    .with_n(4)
                    .with_size(0.1)]),
                &["either `n`", "not both"],
            ),
            (Geometry::new(vec![]), &["no loops"]),
            (
                one_loop(rect(1.0, 1.0)).with_size(1e-12),
                &[
                    "loop 0 ('outer'), curve 0",
                    "about 1.000e12 edges",
                    "is a size too small?",
                ],
            ),
            (
                Geometry::new(vec![GeometryLoop::new(vec![])]),
                &["loop 0 ('outer'): the loop has no curves"],
            ),
        ];
        for (g, parts) in cases {
            let e = discretize(&g).unwrap_err();
            assert!(matches!(e, Error::InvalidDomain(_)), "{e}");
            let m = e.to_string();
            for part in parts {
                assert!(m.contains(part), "missing '{part}' in: {m}");
            }
        }
    }

    #[test]
    fn errors_say_which_loop_and_curve() {
        let gap = Geometry::new(vec![
            GeometryLoop::new(rect(4.0, 4.0)),
            GeometryLoop::new(vec![
                CurveSpec::new(Curve::line(p(1.0, 1.0), p(2.0, 1.0))),
                CurveSpec::new(Curve::line(p(2.0, 1.5), p(1.0, 2.0))),
                CurveSpec::new(Curve::line_to(p(1.0, 1.0))),
            ]),
        ])
        .with_size(0.5);
        let (_, at) = discretize_located(&gap).unwrap_err();
        assert_eq!(
            at,
            Location {
                loop_index: Some(1),
                curve: Some(1)
            }
        );
        let few = one_loop(vec![
            CurveSpec::new(Curve::circle(p(0.0, 0.0), 1.0)).with_n(2)
        ]);
        let (_, at) = discretize_located(&few).unwrap_err();
        assert_eq!(
            at,
            Location {
                loop_index: Some(0),
                curve: None
            }
        );
        let odd = one_loop(vec![
            CurveSpec::new(Curve::circle(p(0.0, 0.0), 1.0)).with_n(5)
        ]);
        let (e, at) = discretize_located(&odd).unwrap_err();
        assert_eq!(at, Location::default());
        assert_eq!(e.to_string(), discretize(&odd).unwrap_err().to_string());
    }

    #[test]
    fn small_curves_get_at_least_three_edges_per_loop() {
        let d = discretize(
            &one_loop(vec![CurveSpec::new(Curve::circle(p(0.0, 0.0), 1.0))]).with_size(100.0),
        )
        .unwrap();
        assert_eq!(d.node_count(), 4);
    }

    #[test]
    fn a_million_nodes_are_fast() {
        let g = Geometry::new(vec![
            GeometryLoop::new(rect(1000.0, 1000.0)).with_size(0.008),
            GeometryLoop::new(vec![
                CurveSpec::new(Curve::circle(p(500.0, 500.0), 100.0)).with_size(0.004)
            ]),
        ]);
        let t = std::time::Instant::now();
        let d = discretize(&g).unwrap();
        let dt = t.elapsed();
        assert!(d.node_count() > 600_000, "{}", d.node_count());
        assert!(dt.as_secs_f64() < 1.0, "took {dt:?}");
    }
}
