//! Random domains for tests, soak and fuzzing.
//!
//! [`random_domain`] turns a seed into a hard but *valid* meshing domain (it always passes
//! [`crate::validate::validate`]): star-shaped polygons with random radii, spikes with tips
//! down to ~15°, gears with deep reflex notches, two lobes joined by a passage about one
//! element wide, long thin (straight or bent) slivers; spacing graded along the edges; up
//! to three holes strictly inside, apart from each other and from the outer loop, with a
//! spacing up to ~5× finer or coarser than the outer loop's; an even total node count.
//!
//! The generator has its own PRNG ([`Rng`], splitmix64), so a seed gives the same domain on
//! every run of the same build (the shapes use `sin`/`cos`/`exp`, so another platform's
//! libm may differ in the last bits). Failing seeds can be saved with [`domain_to_json`]
//! in the `shared/domains` JSON format and read back with [`crate::io::read_domain`].

use crate::domain::Domain;
use crate::geom::{interior_angle, point_in_polygon, signed_area, BBox, Point};
use std::f64::consts::{PI, TAU};

/// A tiny deterministic PRNG (splitmix64): no time-based seed, no dependency.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }

    /// Log-uniform in [lo, hi) (both > 0): every factor of 2 is as likely.
    pub fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (self.range(lo.ln(), hi.ln())).exp()
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// The families of outer boundaries [`random_domain`] draws from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ShapeKind {
    /// Star-shaped polygon with random radii (reflex corners where a radius dips).
    Star,
    /// Star-shaped polygon with one long spike whose tip angle is down to
    /// [`RandomDomainOptions::min_tip_angle_deg`].
    SharpTip,
    /// Gear: alternating long and short radii, i.e. deep reflex notches.
    Gear,
    /// Two lobes joined by a channel about one element wide.
    Passage,
    /// Long thin strip, 2–4 elements across, straight or bent into an annular sector.
    Sliver,
}

impl ShapeKind {
    pub const ALL: [ShapeKind; 5] = [
        ShapeKind::Star,
        ShapeKind::SharpTip,
        ShapeKind::Gear,
        ShapeKind::Passage,
        ShapeKind::Sliver,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ShapeKind::Star => "star",
            ShapeKind::SharpTip => "sharp-tip",
            ShapeKind::Gear => "gear",
            ShapeKind::Passage => "passage",
            ShapeKind::Sliver => "sliver",
        }
    }
}

/// What [`random_domain`] may generate.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct RandomDomainOptions {
    /// At most this many holes (0 to `max_holes`, fewer when they do not fit).
    pub max_holes: usize,
    /// Aimed-at number of quads (area / spacing²), drawn log-uniformly from this range; the
    /// mesh a paver makes is within a factor of ~2 of it.
    pub quads: (f64, f64),
    /// Largest ratio between the spacings at two corners of the outer loop.
    pub max_grading: f64,
    /// Largest ratio between a hole's spacing and the outer loop's (either way).
    pub max_hole_ratio: f64,
    /// Smallest tip angle of [`ShapeKind::SharpTip`], degrees.
    pub min_tip_angle_deg: f64,
    /// Size of the domain (bounding-box scale), drawn log-uniformly from this range.
    pub scale: (f64, f64),
    /// The shape families to draw from (uniformly); empty means all.
    pub kinds: Vec<ShapeKind>,
}

impl Default for RandomDomainOptions {
    fn default() -> Self {
        RandomDomainOptions {
            max_holes: 3,
            quads: (200.0, 2000.0),
            max_grading: 3.0,
            max_hole_ratio: 5.0,
            min_tip_angle_deg: 15.0,
            scale: (1e-2, 1e3),
            kinds: Vec::new(),
        }
    }
}

/// The shape family `seed` draws with `opts` (also in the domain's name).
pub fn shape_kind(seed: u64, opts: &RandomDomainOptions) -> ShapeKind {
    let kinds: &[ShapeKind] = if opts.kinds.is_empty() {
        &ShapeKind::ALL
    } else {
        &opts.kinds
    };
    // A separate stream so that the kind does not shift the shape's random numbers.
    let mut r = Rng::new(seed ^ 0x005E_ED0F_5A4E);
    kinds[r.below(kinds.len())]
}

/// A deterministic, hard but valid meshing domain for `seed`; its name is
/// `random-<seed>-<kind>`. See the module documentation for what it contains.
pub fn random_domain(seed: u64, opts: &RandomDomainOptions) -> Domain {
    let kind = shape_kind(seed, opts);
    let mut rng = Rng::new(seed);
    let quads = rng.log_range(opts.quads.0, opts.quads.1.max(opts.quads.0 * (1.0 + 1e-9)));
    let outer = match kind {
        ShapeKind::Star => star(&mut rng, opts, quads),
        ShapeKind::SharpTip => sharp_tip(&mut rng, opts, quads),
        ShapeKind::Gear => gear(&mut rng, opts, quads),
        ShapeKind::Passage => passage(&mut rng, quads),
        ShapeKind::Sliver => sliver(&mut rng, quads),
    };
    let mut outlines = vec![outer];
    place_holes(&mut rng, opts, &mut outlines);

    let mut counts: Vec<Vec<usize>> = outlines.iter().map(Outline::segment_counts).collect();
    make_total_even(&outlines[0], &mut counts);

    let s = rng.log_range(opts.scale.0, opts.scale.1.max(opts.scale.0 * (1.0 + 1e-9)));
    let offset = Point::new(rng.range(-10.0, 10.0), rng.range(-10.0, 10.0)) * s;
    let loops = outlines
        .iter()
        .zip(&counts)
        .map(|(o, c)| {
            o.discretize(c)
                .into_iter()
                .map(|p| p * s + offset)
                .collect()
        })
        .collect();
    Domain::from_loops(format!("random-{seed}-{}", kind.name()), loops)
}

/// A domain of `shared/domains` (beside the checkout) by name, for tests; panics with the
/// name when it cannot be read.
pub fn shared_domain(name: &str) -> Domain {
    let path = format!(
        "{}/../../../shared/domains/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    crate::io::read_domain(path.as_ref()).unwrap_or_else(|e| panic!("shared domain {name}: {e}"))
}

/// The raw paving of `d` with its debug trace ([`crate::trace`]): the mesh and the trace's
/// lines, one JSON value each.
pub fn paving_trace(d: &Domain) -> (crate::mesh::Mesh, Vec<serde_json::Value>) {
    let path = std::env::temp_dir().join(format!(
        "quadpave-trace-{}-{}-{:?}.jsonl",
        d.name,
        std::process::id(),
        std::thread::current().id()
    ));
    let opts = crate::MeshOptions {
        trace: Some(path.clone()),
        ..Default::default()
    };
    let mesh = crate::pave::pave(d, &opts).unwrap_or_else(|e| panic!("{}: {e}", d.name));
    let log = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let lines = log
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    (mesh, lines)
}

/// The domain as JSON in the `shared/domains` format (`{"name", "description", "loops"}`),
/// coordinates written so that they read back bit for bit.
pub fn domain_to_json(d: &Domain, description: &str) -> String {
    let loops: Vec<Vec<[f64; 2]>> = d
        .loops
        .iter()
        .map(|l| l.points.iter().map(|p| [p.x, p.y]).collect())
        .collect();
    let v = serde_json::json!({ "name": d.name, "description": description, "loops": loops });
    v.to_string()
}

/// A failure message with its numbers, coordinates and quoted names blanked out, so that
/// failures of the same kind group together (`paving of '#' left a loop of # edges ...`).
pub fn error_signature(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut chars = message.chars().peekable();
    let mut in_quote = false;
    while let Some(c) = chars.next() {
        if in_quote {
            if c == '\'' {
                in_quote = false;
                out.push_str("#'");
            }
            continue;
        }
        match c {
            '\'' => {
                in_quote = true;
                out.push('\'');
            }
            c if c.is_ascii_digit()
                || (c == '-' && chars.peek().is_some_and(|d| d.is_ascii_digit())) =>
            {
                while chars
                    .peek()
                    .is_some_and(|d| d.is_ascii_alphanumeric() || matches!(d, '.' | '-' | '+'))
                {
                    chars.next();
                }
                out.push('#');
            }
            c => out.push(c),
        }
    }
    // Lists of numbers ("#:(#, #) #:(#, #)") collapse to one.
    let mut collapsed = out;
    for pat in ["#:(#, #)", "(#, #)"] {
        for sep in [" ", ", "] {
            let twice = format!("{pat}{sep}{pat}");
            while collapsed.contains(&twice) {
                collapsed = collapsed.replace(&twice, pat);
            }
        }
    }
    // Cut at 160 characters (on a char boundary).
    match collapsed.char_indices().nth(160) {
        Some((i, _)) => format!("{}...", &collapsed[..i]),
        None => collapsed,
    }
}

/// A closed polygon of corners with the wanted spacing at each corner; the edges between
/// corners are subdivided with the spacing graded linearly from one end to the other.
#[derive(Clone, Debug)]
struct Outline {
    corners: Vec<Point>,
    spacing: Vec<f64>,
}

impl Outline {
    fn edge(&self, i: usize) -> (Point, Point, f64, f64) {
        let j = (i + 1) % self.corners.len();
        (
            self.corners[i],
            self.corners[j],
            self.spacing[i],
            self.spacing[j],
        )
    }

    /// Number of segments of each edge: the integral of 1/h along it, at least one.
    fn segment_counts(&self) -> Vec<usize> {
        (0..self.corners.len())
            .map(|i| {
                let (a, b, ha, hb) = self.edge(i);
                let n = a.dist(b) * mean_inverse(ha, hb);
                (n.round() as usize).max(1)
            })
            .collect()
    }

    /// The loop's nodes: each corner exactly, then the inner nodes of its edge, placed so
    /// that the integral of 1/h between neighbours is the same.
    fn discretize(&self, counts: &[usize]) -> Vec<Point> {
        let mut pts = Vec::with_capacity(counts.iter().sum());
        for (i, &n) in counts.iter().enumerate() {
            let (a, b, ha, hb) = self.edge(i);
            pts.push(a);
            for k in 1..n {
                pts.push(a.lerp(b, graded_fraction(ha, hb, k as f64 / n as f64)));
            }
        }
        pts
    }

    fn area(&self) -> f64 {
        signed_area(&self.corners).abs()
    }

    fn max_spacing(&self) -> f64 {
        self.spacing.iter().copied().fold(0.0, f64::max)
    }
}

/// Mean of 1/h over an edge whose spacing goes linearly from `ha` to `hb`.
fn mean_inverse(ha: f64, hb: f64) -> f64 {
    if (hb - ha).abs() < 1e-9 * ha {
        1.0 / ha
    } else {
        (hb / ha).ln() / (hb - ha)
    }
}

/// Where (as a fraction of the edge) the share `f` of the integral of 1/h is reached, for
/// h linear from `ha` to `hb`: h(t) = ha + (hb - ha) t gives t = (exp(f ln(hb/ha)) - 1) ha / (hb - ha).
fn graded_fraction(ha: f64, hb: f64, f: f64) -> f64 {
    if (hb - ha).abs() < 1e-9 * ha {
        f
    } else {
        ((f * (hb / ha).ln()).exp() - 1.0) * ha / (hb - ha)
    }
}

/// An all-quad mesh needs an even number of boundary edges: when the total is odd, give one
/// more segment to the outer loop's coarsest edge (a single loop may stay odd).
fn make_total_even(outer: &Outline, counts: &mut [Vec<usize>]) {
    let total: usize = counts.iter().flatten().sum();
    if total % 2 == 0 {
        return;
    }
    let coarsest = (0..outer.corners.len())
        .max_by(|&i, &j| {
            let seg = |k: usize| {
                let (a, b, _, _) = outer.edge(k);
                a.dist(b) / counts[0][k] as f64
            };
            seg(i).total_cmp(&seg(j))
        })
        .unwrap_or(0);
    counts[0][coarsest] += 1;
}

fn polar(r: f64, theta: f64) -> Point {
    Point::new(r * theta.cos(), r * theta.sin())
}

/// Random spacing at every corner: `base` times a factor within the allowed grading.
fn graded_spacing(rng: &mut Rng, n: usize, base: f64, max_grading: f64) -> Vec<f64> {
    let g = max_grading.max(1.0).sqrt();
    (0..n)
        .map(|_| base * rng.log_range(1.0 / g, g * (1.0 + 1e-9)))
        .collect()
}

/// Spacing so that `area / spacing²` is about `quads`.
fn base_spacing(area: f64, quads: f64) -> f64 {
    (area / quads).sqrt()
}

/// Angles strictly increasing over one turn starting at `start`, jittered around equal
/// steps; the gaps stay below π, so corners at these angles (any positive radii) form a
/// polygon star-shaped about the origin, hence simple.
fn star_angles(rng: &mut Rng, n: usize, start: f64, span: f64) -> Vec<f64> {
    let step = span / n as f64;
    (0..n)
        .map(|k| start + step * (k as f64 + 0.5 + rng.range(-0.3, 0.3)))
        .collect()
}

/// Smallest interior angle (domain on the left) at the corners of a counter-clockwise
/// polygon, degrees.
fn min_corner_angle(corners: &[Point]) -> f64 {
    let n = corners.len();
    (0..n)
        .map(|i| interior_angle(corners[(i + n - 1) % n], corners[i], corners[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
        .to_degrees()
}

/// Draw corners with `draw` until no corner is sharper than the allowed tip angle (random
/// radii can make needle-sharp corners); the draws are from `rng`, so still deterministic.
fn draw_corners(
    rng: &mut Rng,
    min_deg: f64,
    mut draw: impl FnMut(&mut Rng) -> Vec<Point>,
) -> Vec<Point> {
    // Bounded, in case an option asks for the impossible: then the last draw is kept.
    let mut corners = draw(rng);
    for _ in 0..1000 {
        if min_corner_angle(&corners) >= min_deg {
            break;
        }
        corners = draw(rng);
    }
    corners
}

fn star(rng: &mut Rng, opts: &RandomDomainOptions, quads: f64) -> Outline {
    let corners = draw_corners(rng, opts.min_tip_angle_deg, |rng| {
        let n = 5 + rng.below(12);
        let angles = {
            let start = rng.range(0.0, TAU);
            star_angles(rng, n, start, TAU)
        };
        angles
            .iter()
            .map(|&t| polar(rng.range(0.45, 1.0), t))
            .collect()
    });
    finish_outline(rng, opts, corners, quads)
}

fn gear(rng: &mut Rng, opts: &RandomDomainOptions, quads: f64) -> Outline {
    let corners = draw_corners(rng, opts.min_tip_angle_deg, |rng| {
        let teeth = 3 + rng.below(6);
        let inner = rng.range(0.35, 0.6);
        let angles = {
            let start = rng.range(0.0, TAU);
            star_angles(rng, 2 * teeth, start, TAU)
        };
        angles
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                let r = if k % 2 == 0 {
                    rng.range(0.9, 1.0)
                } else {
                    inner * rng.range(0.9, 1.1)
                };
                polar(r, t)
            })
            .collect()
    });
    finish_outline(rng, opts, corners, quads)
}

/// A star with one spike: the tip T at distance `d` and its two neighbours on the two sides
/// of the tip angle; the other corners fill the rest of the turn. Still star-shaped about the
/// origin (the neighbours' polar angles are within ±φ of the tip's), hence simple.
fn sharp_tip(rng: &mut Rng, opts: &RandomDomainOptions, quads: f64) -> Outline {
    let min_deg = opts.min_tip_angle_deg.max(1.0);
    let alpha = rng.range(min_deg, min_deg.max(40.0)).to_radians();
    let theta = rng.range(0.0, TAU);
    let d = rng.range(1.6, 2.5);
    let side = 0.75 * d;
    let tip = polar(d, theta);
    // In the tip's frame, tip - side·u(θ ± α/2) lies at polar angle ∓φ: `before` comes
    // just before the tip counter-clockwise, `after` just after.
    let before = tip - polar(side, theta + alpha / 2.0);
    let after = tip - polar(side, theta - alpha / 2.0);
    let phi = (after.y.atan2(after.x) - theta).rem_euclid(TAU);
    let gap = 0.15;
    let corners = draw_corners(rng, min_deg.min(alpha.to_degrees()) - 1e-9, |rng| {
        let rest = 4 + rng.below(7);
        let angles = star_angles(rng, rest, theta + phi + gap, TAU - 2.0 * (phi + gap));
        let mut all = vec![tip, after];
        all.extend(angles.iter().map(|&t| polar(rng.range(0.5, 1.0), t)));
        all.push(before);
        all
    });
    let mut o = finish_outline(rng, opts, corners, quads);
    // The spike is narrow: keep its tip finer than the average so it gets elements at all.
    o.spacing[0] *= 0.5;
    o
}

fn finish_outline(
    rng: &mut Rng,
    opts: &RandomDomainOptions,
    corners: Vec<Point>,
    quads: f64,
) -> Outline {
    let area = signed_area(&corners).abs();
    let spacing = graded_spacing(
        rng,
        corners.len(),
        base_spacing(area, quads),
        opts.max_grading,
    );
    Outline { corners, spacing }
}

/// Two lobes joined by a straight channel `w` wide with a spacing close to `w`: one or two
/// elements across. Corners counter-clockwise; the lobes' outer corners are jittered but
/// stay beyond the channel's ends, so the polygon stays simple.
fn passage(rng: &mut Rng, quads: f64) -> Outline {
    let w = 1.0;
    let hc = w / rng.range(1.0, 1.6);
    let c = w * rng.range(1.0, 4.0);
    let lobe = |rng: &mut Rng| {
        let hl = hc * rng.range(1.0, 2.5);
        let area = 0.5 * quads * hl * hl;
        let aspect = rng.range(0.6, 1.6);
        let a = (area * aspect).sqrt();
        let b = (0.5 * (area / aspect).sqrt()).max(w / 2.0 + 2.0 * hl);
        (a, b, hl)
    };
    let (a1, b1, h1) = lobe(rng);
    let (a2, b2, h2) = lobe(rng);
    let j = |rng: &mut Rng, s: f64| rng.range(-0.15, 0.15) * s;
    let corners = vec![
        Point::new(-c, -w / 2.0),
        Point::new(c, -w / 2.0),
        Point::new(c, -b2),
        Point::new(c + a2 + j(rng, a2), -b2 + j(rng, b2)),
        Point::new(c + a2 + j(rng, a2), b2 + j(rng, b2)),
        Point::new(c, b2),
        Point::new(c, w / 2.0),
        Point::new(-c, w / 2.0),
        Point::new(-c, b1),
        Point::new(-c - a1 + j(rng, a1), b1 + j(rng, b1)),
        Point::new(-c - a1 + j(rng, a1), -b1 + j(rng, b1)),
        Point::new(-c, -b1),
    ];
    let spacing = vec![hc, hc, h2, h2, h2, h2, hc, hc, h1, h1, h1, h1];
    Outline { corners, spacing }
}

/// A strip `w` wide and 2–4 elements across: a rectangle, or an annular sector (its arcs
/// given as corners about one spacing apart).
fn sliver(rng: &mut Rng, quads: f64) -> Outline {
    let w = 1.0;
    let across = 2 + rng.below(3);
    let h = w / across as f64;
    let aspect = (quads / (across * across) as f64).clamp(8.0, 120.0);
    let len = aspect * w;
    if rng.f64() < 0.5 {
        let corners = vec![
            Point::new(0.0, 0.0),
            Point::new(len, 0.0),
            Point::new(len, w),
            Point::new(0.0, w),
        ];
        return Outline {
            corners,
            spacing: vec![h; 4],
        };
    }
    let span = rng.range(0.5 * PI, 1.7 * PI);
    let r_in = (len / span - w / 2.0).max(w);
    let r_out = r_in + w;
    let arc = |r: f64, forward: bool| {
        let m = ((span * r / h).round() as usize).max(2);
        (0..=m).map(move |k| {
            let k = if forward { k } else { m - k };
            polar(r, span * k as f64 / m as f64)
        })
    };
    // Counter-clockwise: the outer arc forward, the inner arc back.
    let corners: Vec<Point> = arc(r_out, true).chain(arc(r_in, false)).collect();
    let spacing = vec![h; corners.len()];
    Outline { corners, spacing }
}

/// Distance from `p` to the segment a-b.
fn segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.dot(ab)).clamp(0.0, 1.0);
    p.dist(a + ab * t)
}

fn outline_distance(p: Point, o: &Outline) -> f64 {
    (0..o.corners.len())
        .map(|i| {
            let (a, b, _, _) = o.edge(i);
            segment_distance(p, a, b)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A placed hole: its disk (the hole's nodes are within it) and its outline.
struct Hole {
    center: Point,
    radius: f64,
    spacing: f64,
}

/// Add up to `opts.max_holes` holes by rejection sampling: a hole's disk must be inside the
/// outer loop with a clearance of at least one (larger) element size to the outer loop and
/// to every other hole, so loops never touch.
fn place_holes(rng: &mut Rng, opts: &RandomDomainOptions, outlines: &mut Vec<Outline>) {
    let wanted = rng.below(opts.max_holes + 1);
    let outer = outlines[0].clone();
    let bbox = BBox::of(outer.corners.iter().copied());
    let h_outer = outer.max_spacing();
    let base = base_spacing(outer.area(), 1.0) / 20.0;
    let mut holes: Vec<Hole> = Vec::new();
    for _ in 0..wanted {
        if let Some(h) = try_place_hole(rng, opts, &outer, &bbox, h_outer, base, &holes) {
            holes.push(h);
        }
    }
    for h in &holes {
        outlines.push(hole_outline(rng, h));
    }
}

fn try_place_hole(
    rng: &mut Rng,
    opts: &RandomDomainOptions,
    outer: &Outline,
    bbox: &BBox,
    h_outer: f64,
    base: f64,
    holes: &[Hole],
) -> Option<Hole> {
    let ratio = opts.max_hole_ratio.max(1.0);
    for _ in 0..60 {
        let spacing = base * rng.log_range(1.0 / ratio, ratio * (1.0 + 1e-9));
        // At least 8 nodes around.
        let r_min = 8.0 * spacing / TAU;
        let r_max = (0.25 * bbox.width().min(bbox.height())).max(r_min);
        let radius = rng.range(r_min, r_max);
        let clear = spacing.max(h_outer) * rng.range(1.0, 2.0);
        let center = Point::new(
            rng.range(bbox.min.x, bbox.max.x),
            rng.range(bbox.min.y, bbox.max.y),
        );
        let fits = point_in_polygon(center, &outer.corners)
            && outline_distance(center, outer) > radius + clear
            && holes.iter().all(|o| {
                let clear = clear.max(o.spacing.max(spacing) * 1.0);
                o.center.dist(center) > o.radius + radius + clear
            });
        if fits {
            return Some(Hole {
                center,
                radius,
                spacing,
            });
        }
    }
    None
}

/// A circle or a random star polygon within the hole's disk (counter-clockwise here;
/// [`Domain::from_loops`] turns holes clockwise).
fn hole_outline(rng: &mut Rng, h: &Hole) -> Outline {
    if rng.f64() < 0.5 {
        let n = ((TAU * h.radius / h.spacing).round() as usize).max(8);
        let start = rng.range(0.0, TAU);
        let corners: Vec<Point> = (0..n)
            .map(|k| h.center + polar(h.radius, start + TAU * k as f64 / n as f64))
            .collect();
        // Each chord is one segment: spacing = chord length.
        let chord = corners[0].dist(corners[1]);
        return Outline {
            spacing: vec![chord; n],
            corners,
        };
    }
    let n = 5 + rng.below(5);
    let angles = {
        let start = rng.range(0.0, TAU);
        star_angles(rng, n, start, TAU)
    };
    let corners: Vec<Point> = angles
        .iter()
        .map(|&t| h.center + polar(h.radius * rng.range(0.55, 1.0), t))
        .collect();
    // Enough nodes on every hole: at least 8 in all.
    let perimeter: f64 = (0..n).map(|i| corners[i].dist(corners[(i + 1) % n])).sum();
    let spacing = h.spacing.min(perimeter / 8.0);
    Outline {
        spacing: vec![spacing; n],
        corners,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::validate;

    #[test]
    fn a_thousand_seeds_give_valid_even_domains() {
        let opts = RandomDomainOptions::default();
        let mut kinds = std::collections::HashMap::new();
        let mut holes = [0usize; 4];
        for seed in 0..1000 {
            let d = random_domain(seed, &opts);
            validate(&d).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            assert_eq!(d.node_count() % 2, 0, "seed {seed}");
            assert!(d.loops.len() <= 1 + opts.max_holes, "seed {seed}");
            *kinds.entry(shape_kind(seed, &opts)).or_insert(0) += 1;
            holes[d.loops.len() - 1] += 1;
        }
        // Every family and every hole count is actually produced.
        assert_eq!(kinds.len(), ShapeKind::ALL.len(), "{kinds:?}");
        assert!(holes.iter().all(|&n| n > 0), "hole counts {holes:?}");
    }

    #[test]
    fn same_seed_same_domain_other_seed_other_domain() {
        let opts = RandomDomainOptions::default();
        assert_eq!(random_domain(42, &opts), random_domain(42, &opts));
        assert_ne!(
            random_domain(42, &opts).loops,
            random_domain(43, &opts).loops
        );
    }

    #[test]
    fn sharp_tips_are_sharp() {
        let opts = RandomDomainOptions {
            kinds: vec![ShapeKind::SharpTip],
            ..Default::default()
        };
        let mut sharpest = f64::INFINITY;
        for seed in 0..200 {
            let d = random_domain(seed, &opts);
            let p = &d.loops[0].points;
            let n = p.len();
            for i in 0..n {
                let a = crate::geom::interior_angle(p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
                sharpest = sharpest.min(a.to_degrees());
            }
        }
        assert!((15.0..20.0).contains(&sharpest), "sharpest tip {sharpest}°");
    }

    #[test]
    fn json_reads_back_bit_for_bit() {
        let opts = RandomDomainOptions::default();
        for seed in [1, 7, 99] {
            let d = random_domain(seed, &opts);
            let text = domain_to_json(&d, "test");
            let back = crate::io::nodes_json::parse(&text, "seed.json").unwrap();
            assert_eq!(back.name, d.name);
            let pts = |d: &Domain| d.loops.iter().map(|l| l.points.clone()).collect::<Vec<_>>();
            assert_eq!(pts(&back), pts(&d), "seed {seed}");
        }
    }

    #[test]
    fn error_signatures_group_alike_messages() {
        let a = "paving of 'random-3-star' left a loop of 10 edges: 15:(8.1, 7.05) 16:(8.0, -7.0) 17:(1e-3, 2)";
        let b = "paving of 'random-97-gear' left a loop of 6 edges: 1:(0.5, 0.25) 2:(3, 4)";
        assert_eq!(error_signature(a), error_signature(b));
        assert_eq!(
            error_signature(a),
            "paving of '#' left a loop of # edges: #:(#, #)"
        );
        assert_ne!(error_signature(a), error_signature("quad 3 is inverted"));
    }

    #[test]
    fn sizes_stay_in_the_aimed_range() {
        let opts = RandomDomainOptions::default();
        for seed in 0..300 {
            let d = random_domain(seed, &opts);
            let n = d.node_count();
            // Boundary nodes of a 200..2000-quad domain: a few tens to a few hundreds.
            assert!(
                (16..=1500).contains(&n),
                "seed {seed} ({}): {n} boundary nodes",
                d.name
            );
        }
    }
}
