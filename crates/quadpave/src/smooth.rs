//! Step 8: smoothing, after Canann, Tristano & Staten (1998), "An approach to combined
//! Laplacian and optimization-based smoothing":
//!
//! 1. **untangle**: nodes of quads that are inverted or not convex on entry are moved to
//!    minimise (number of invalid corners, worst corner) of the quads around them; folds no
//!    single node can undo get a patch reset (the nodes within a few edges go to the average
//!    of their neighbours inside the fixed rim, kept only if the patch has fewer invalid quads);
//! 2. **constrained Laplacian** sweeps (Gauss–Seidel): a node goes to the average of its
//!    neighbours only if no quad around it becomes invalid, no quad around it leaves Table 1's
//!    best bin (QEAS < 0.1) and the worst corner does not get worse (or stays below
//!    [`SmoothOptions::free_qeas`]); otherwise a half and a quarter step are tried;
//! 3. **guarded optimization** of every node by a pattern search under the lexicographic
//!    [`Guard`] objective (invalid quads; worst corner above [`SmoothOptions::cap_qeas`];
//!    quads outside the best bin; their concave excess; corner badness sum): the paver's good
//!    rows are never traded for an average;
//! 4. **min–max polish** of the nodes of quads above [`SmoothOptions::optimize_above_qeas`],
//!    still without losing best-bin quads, and a **rescue** of quads above
//!    [`SmoothOptions::rescue_above_qeas`] by plain min–max of their nodes and neighbours.
//!
//! The quality of a corner is its *badness*: `cos² θ` for a convex corner, which orders
//! corners exactly like QEAS and the scaled Jacobian do, and `1 + (1 + cos θ)²` for a reflex
//! or inverted one (continuous at 180°, growing to 5 at a full fold), so one objective serves both
//! untangling and improvement. Validity decisions use the exact [`orient`] predicate. Fixed
//! (boundary) nodes never move. Cost is linear in the mesh size; the inner loops work on
//! flat arrays and a fixed-size ring buffer, without allocation.

use crate::geom::{orient, Point};
use crate::mesh::{Mesh, NodeId};
use std::cell::Cell;

/// Nodes with more quads than this are left where they are (none occur in sane meshes).
const MAX_RING: usize = 24;
/// Comparison slack for badness values.
const EPS: f64 = 1e-12;
/// Badness of a corner at QEAS 0.1: a quad whose corners are all below it is in Table 1's
/// best bin.
const GOOD: f64 = 0.024_471_741_852_423_214; // sin²(9°)

/// Which average the Laplacian step moves a node to.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LaplaceKind {
    /// Mean of the edge neighbours.
    Plain,
    /// Edge neighbours weighted by edge length (evens out edge lengths faster).
    LengthWeighted,
    /// Mean over the quads of `a + c − b` (edge neighbours a, c; opposite corner b): exact
    /// on bilinear grids, keeps graded rows straight.
    Isoparametric,
    /// Angle-based (after Zhou & Shimada 2000): each edge `p-a` is turned onto the bisector
    /// of the ring's angle at `a`, keeping its length; the node goes to the mean of those
    /// positions. Gives better angles than the plain average next to irregular nodes.
    AngleBased,
    /// Mean of the plain and the angle-based positions.
    Blend,
}

/// Options of the smoother.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct SmoothOptions {
    pub laplace: LaplaceKind,
    /// Most constrained Laplacian sweeps over the mesh.
    pub max_sweeps: usize,
    /// Stop sweeping when no node moved more than this fraction of its mean edge length.
    pub tolerance: f64,
    /// A Laplacian move is accepted even if the worst corner around the node gets worse, as
    /// long as every quad around it stays below this QEAS (0 = strict Canann criterion).
    pub free_qeas: f64,
    /// Nodes of quads with a QEAS above this get optimization-based smoothing.
    pub optimize_above_qeas: f64,
    /// Passes of optimization-based smoothing.
    pub optimize_passes: usize,
    /// Passes of untangling (only when the mesh has invalid quads on entry).
    pub untangle_passes: usize,
    /// Passes of the quality-guarded optimization of every node (see [`Guard`]-ordered
    /// objective: invalid quads, worst corner above `cap_qeas`, quads outside the best bin,
    /// sum of corner badness), after the Laplacian sweeps. Later passes visit only the neighbours
    /// of nodes that moved.
    pub angle_passes: usize,
    /// Below this QEAS the worst corner around a node may grow if that brings more quads
    /// into Table 1's best bin or straightens the corners overall; above it, it only falls.
    pub cap_qeas: f64,
    /// Quads still above this QEAS at the end get min–max optimization of their nodes and
    /// the nodes' neighbours, even at the cost of best-bin quads.
    pub rescue_above_qeas: f64,
}

impl SmoothOptions {
    fn guard(&self) -> Guard {
        Guard {
            cap: badness_of_qeas(self.cap_qeas),
            minmax: false,
        }
    }
}

impl Default for SmoothOptions {
    fn default() -> Self {
        SmoothOptions {
            laplace: LaplaceKind::Plain,
            max_sweeps: 15,
            tolerance: 0.005,
            free_qeas: 0.05,
            optimize_above_qeas: 0.25,
            optimize_passes: 4,
            untangle_passes: 12,
            angle_passes: 12,
            cap_qeas: 0.4,
            rescue_above_qeas: 0.5,
        }
    }
}

/// What the smoother did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SmoothStats {
    pub sweeps: usize,
    pub laplace_moves: usize,
    pub optimized_moves: usize,
    /// Quads inverted or not convex on entry and on exit.
    pub invalid_before: usize,
    pub invalid_after: usize,
    /// Patches reset to untangle folds across several nodes.
    pub patches: usize,
}

/// Badness of the corner at `cur` of a counter-clockwise polygon `prev → cur → next`:
/// `cos² θ` in `[0, 1)` when convex, `1 + (1 + cos θ)²` in `[1, 5]` when reflex or inverted
/// (continuous at 180°, growing up to a full fold).
#[inline]
pub(crate) fn corner_badness(prev: Point, cur: Point, next: Point) -> f64 {
    let u = next - cur;
    let v = prev - cur;
    corner_parts(u, v, u.dot(u), v.dot(v)).0
}

/// Badness of a corner whose QEAS is `qeas` (convex corners: `sin²(qeas · 90°)`).
#[inline]
pub(crate) fn badness_of_qeas(qeas: f64) -> f64 {
    (qeas.clamp(0.0, 1.0) * std::f64::consts::FRAC_PI_2)
        .sin()
        .powi(2)
}

/// Worst corner badness of a quad and whether it is valid (strictly convex, exact test).
#[inline]
pub(crate) fn quad_badness(p: [Point; 4]) -> (f64, bool) {
    let mut worst: f64 = 0.0;
    let mut valid = true;
    for i in 0..4 {
        let (a, b, c) = (p[(i + 3) % 4], p[i], p[(i + 1) % 4]);
        worst = worst.max(corner_badness(a, b, c));
        valid &= orient(a, b, c) > 0.0;
    }
    (worst, valid)
}

/// The quads around a free node `p`, each as its other three corners `[a, b, c]` so that
/// `p, a, b, c` is counter-clockwise, with what does not depend on the node (computed once
/// per gather, not per trial): the edges `b − a` and `b − c`, their squared lengths (and the
/// shorter and the longer of the two), and the badness of the corner at `b`, which the node
/// cannot change but which decides, with the others, whether the quad is in Table 1's best
/// bin. One array per value, so that the values of two neighbouring quads are neighbours
/// and a trial scores two quads at once ([`Ring::pair`]).
pub(crate) struct Ring {
    len: usize,
    /// Quads whose far corner is outside Table 1's best bin: each is outside it wherever the
    /// node goes, so a score counts them in [`Score::nbad`] before it scores any quad (a
    /// partial score then knows more of the final count, see [`Score::add_counts`]).
    forced: u32,
    a: Xy,
    b: Xy,
    c: Xy,
    ba: Xy,
    bc: Xy,
    ba2: Col,
    bc2: Col,
    short2: Col,
    long2: Col,
    bad_b: Col,
    /// The moving corners of each quad as the last exact score found them (badness at p, a,
    /// c and their exact convexity, bits 0, 1 and 3: the quad's corner bits as [`turn`] turns
    /// them from the node's corner): when that score was of the position the node then moves
    /// to, the global smoother keeps them instead of scoring the ring again.
    scored: [Cell<([f64; 3], u8)>; MAX_RING],
}

/// One value per ring quad.
type Col = [f64; MAX_RING];

/// One point per ring quad, as two [`Col`]s.
#[derive(Copy, Clone)]
struct Xy {
    x: Col,
    y: Col,
}

impl Xy {
    const ZERO: Xy = Xy {
        x: [0.0; MAX_RING],
        y: [0.0; MAX_RING],
    };
    #[inline(always)]
    fn at(&self, i: usize) -> Point {
        Point::new(self.x[i], self.y[i])
    }
    #[inline(always)]
    fn set(&mut self, i: usize, p: Point) {
        (self.x[i], self.y[i]) = (p.x, p.y);
    }
    /// Quads `i` and `i + 1` (with `ONE`, quad `i` twice).
    #[inline(always)]
    fn lanes<const ONE: bool>(&self, i: usize) -> (F2, F2) {
        (load::<ONE>(&self.x, i), load::<ONE>(&self.y, i))
    }
}

/// Entries `i` and `i + 1` of `col` (with `ONE`, entry `i` twice).
#[inline(always)]
fn load<const ONE: bool>(col: &Col, i: usize) -> F2 {
    if ONE {
        F2::splat(col[i])
    } else {
        F2::load(&col[i..i + 2])
    }
}

use lanes::F2;
#[cfg(not(target_arch = "x86_64"))]
use plain_lanes as lanes;
#[cfg(target_arch = "x86_64")]
use sse2_lanes as lanes;

/// The corners of a quad that move with its node `k`, as bits of the quad's corners numbered
/// from the node (0: the node, 1: the next corner, 3: the previous one).
const MOVING: u8 = 0b1011;

/// Corner bits numbered from corner `k` of a quad (`k < 4`, four bits) in the quad's own
/// numbering: turned by `k` (a look-up: two variable shifts cost more, once per ring quad).
#[inline(always)]
fn turn(bits: u8, k: usize) -> u8 {
    TURNS[k & 3][usize::from(bits & 15)]
}

/// `TURNS[k][bits]`: the four bits `bits` turned by `k`.
const TURNS: [[u8; 16]; 4] = {
    let mut t = [[0; 16]; 4];
    let mut k = 0;
    while k < 4 {
        let mut b = 0;
        while b < 16 {
            t[k][b] = ((b << k | b >> (4 - k)) & 15) as u8;
            b += 1;
        }
        k += 1;
    }
    t
};

/// Error bound factor of `robust::orient2d`'s floating-point filter (Ozaki et al. 2016): a
/// determinant `l − r` of two rounded products whose magnitude is at least `THETA · |l + r|`
/// has the exact sign.
const THETA: f64 = 3.330_669_062_177_372_2e-16;

/// One corner at `cur` with `u = next − cur`, `v = prev − cur` and their squared lengths:
/// its badness ([`corner_badness`]: `cos² θ` without a square root when convex) and the cross
/// product `u × v` with the bound under which its sign is not certain (see [`THETA`]).
#[inline(always)]
fn corner_parts(u: Point, v: Point, uu: f64, vv: f64) -> (f64, f64, f64) {
    corner_parts_if::<true>(u, v, uu, vv)
}

/// [`corner_parts`]; `CHECKED` false says that the caller knows `0 < uu · vv < ∞` and that
/// the two edges differ in length by at most [`STRETCH_FROM`] (both tests are skipped).
#[inline(always)]
fn corner_parts_if<const CHECKED: bool>(u: Point, v: Point, uu: f64, vv: f64) -> (f64, f64, f64) {
    corner_of::<CHECKED, false>(u.x * v.y, u.y * v.x, u.dot(v), uu, vv)
}

/// [`corner_parts_if`] from the products `left = u.x · v.y`, `right = u.y · v.x` and the dot
/// product `d = u · v`; `FLIP` says that `d` is `−(u · v)`. A corner whose `v` is `−w` is
/// then given by `w` without negating it, bit for bit: `−` is exact and a rounded sum is
/// odd, so `u × v` is `u.y · w.x − u.x · w.y`, `|left + right|` is unchanged and `u · v` is
/// `−(u · w)`, whose square is the same (only the reflex branch reads its sign).
#[inline(always)]
fn corner_of<const CHECKED: bool, const FLIP: bool>(
    left: f64,
    right: f64,
    d: f64,
    uu: f64,
    vv: f64,
) -> (f64, f64, f64) {
    let l2 = uu * vv;
    let cross = left - right;
    let uncertain = THETA * (left + right).abs();
    // `0 < l2 < ∞` as one unsigned comparison of the bits: a product of squares is never
    // negative, and -0, ∞ and NaN all fail it.
    let finite = !CHECKED || l2.to_bits().wrapping_sub(1) < f64::INFINITY.to_bits() - 1;
    let bad = if cross > 0.0 && finite {
        let angle = d * d / l2;
        let (short, long) = if uu < vv { (uu, vv) } else { (vv, uu) };
        if CHECKED && long > STRETCH_FROM2 * short {
            stretched(angle, long / short)
        } else {
            angle
        }
    } else {
        reflex_badness(l2, if FLIP { -d } else { d }, finite)
    };
    (bad, cross, uncertain)
}

/// Squared edge lengths between which every product of two is a positive normal float.
const SANE_LEN2: std::ops::RangeInclusive<f64> = 1e-150..=1e150;

/// Edge-length ratio at a corner above which the corner counts as stretched, squared.
const STRETCH_FROM2: f64 = STRETCH_FROM * STRETCH_FROM;
const STRETCH_FROM: f64 = 4.0;
/// Growth of the equivalent QEAS of a stretched corner per unit of edge-length ratio.
const STRETCH_SLOPE: f64 = 1.0 / 15.0;

/// Badness of a convex corner whose two edges differ in length by `r = sqrt(ratio2)` (> 4):
/// that of the corner angle whose QEAS is `(r − 4) / 15` (0.1 at 5.5, 0.4 at 10) up to QEAS
/// 0.9 (r = 17.5), then `1 − (1 − b) · 17.5 / r` beyond, which keeps growing (a plateau would
/// leave a clipped apex of a thousand to one without a direction to open it) and stays
/// below 1, so that a convex corner is better than every reflex one. Angles alone are blind
/// to a quad with a vanishing edge (a triangle with a clipped apex has four good angles)
/// and to a sliver row; this term lets the smoother see them. A rare branch.
fn stretch_badness(ratio2: f64) -> f64 {
    let r = ratio2.sqrt();
    if r <= STRETCH_KNEE {
        badness_of_qeas((r - STRETCH_FROM) * STRETCH_SLOPE)
    } else {
        1.0 - (1.0 - badness_of_qeas(STRETCH_KNEE_QEAS)) * STRETCH_KNEE / r
    }
}

/// QEAS of the stretch term at its knee, and the edge-length ratio there.
const STRETCH_KNEE_QEAS: f64 = 0.9;
const STRETCH_KNEE: f64 = STRETCH_FROM + STRETCH_KNEE_QEAS / STRETCH_SLOPE;

/// `angle.max(stretch_badness(ratio2))`, bit for bit, mostly without the sine: below the
/// knee the stretch term is `sin² x` with `x` its angle in radians, and `sin x ≤ x` (also as
/// rounded by the library, since `x` is a float), so a corner whose angle badness exceeds
/// `x²` keeps it.
#[cold]
#[inline(never)]
fn stretched(angle: f64, ratio2: f64) -> f64 {
    let r = ratio2.sqrt();
    if r <= STRETCH_KNEE {
        // badness_of_qeas's argument, computed as it computes it.
        let x = ((r - STRETCH_FROM) * STRETCH_SLOPE).clamp(0.0, 1.0) * std::f64::consts::FRAC_PI_2;
        if angle > x * x {
            return angle;
        }
    }
    angle.max(stretch_badness(ratio2))
}

/// The rare branches of [`corner_badness`] (reflex, inverted or degenerate corners), kept out
/// of the inner loop.
#[cold]
#[inline(never)]
fn reflex_badness(l2: f64, d: f64, finite: bool) -> f64 {
    if !finite {
        return 5.0;
    }
    let c = d / l2.sqrt();
    1.0 + (1.0 + c) * (1.0 + c)
}

/// Exact `cross > 0` for a cross product from [`corner_parts`]: the sign of the float when
/// the filter allows, otherwise `orient(a, b, c)` (the same corner, any cyclic order).
#[inline(always)]
fn positive_exact(cross: f64, uncertain: f64, a: Point, b: Point, c: Point) -> bool {
    if cross >= uncertain || -cross >= uncertain {
        cross > 0.0
    } else {
        orient(a, b, c) > 0.0
    }
}

/// Quality of a node's surroundings: number of quads invalid at a corner that depends on the
/// node, then the worst such corner. Smaller is better (lexicographic).
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Score {
    pub invalid: u32,
    pub worst: f64,
    /// Sum of the badness values: tie-break on plateaus of the min–max objective.
    pub sum: f64,
    /// Quads of the ring outside Table 1's best bin (QEAS ≥ 0.1, all four corners counted).
    pub nbad: u32,
    /// Sum over the ring's quads outside the best bin of the square root of their worst
    /// corner's excess over the bin edge: concave, so it favours bringing the nearly good
    /// quads into the bin over spreading small gains.
    pub excess: f64,
    /// The ring quad that holds the worst corner: a trial that makes it worse can be dropped
    /// after scoring that quad alone, so trials score it first ([`Ring::score_until`]).
    pub worst_at: u32,
}

/// One quad's part of a [`Score`]: the badness of its corners at the node and its two
/// neighbours, their worst, the quad's worst, and its counts.
#[derive(Copy, Clone)]
struct QuadPart {
    bads: [f64; 3],
    worst: f64,
    quad_worst: f64,
    /// 1 if the quad is not valid.
    invalid: u32,
    /// 1 if the quad is outside the best bin but its far corner alone does not put it there
    /// ([`Ring::forced`], counted before any quad is scored).
    outside: u32,
}

impl QuadPart {
    /// The part of a quad valid as `exact` says, or (`None`) when no corner is reflex in
    /// floating point: corner_badness is below 1 exactly when the corner's cross product is
    /// positive.
    #[inline(always)]
    fn new(bads: [f64; 3], bad_b: f64, exact: Option<bool>) -> Self {
        let [bp, ba, bc] = bads;
        // Plain comparisons rather than f64::max: a badness is never NaN.
        let w = if ba > bp { ba } else { bp };
        let w = if bc > w { bc } else { w };
        let quad_worst = if w > bad_b { w } else { bad_b };
        let ok = exact.unwrap_or(w < 1.0);
        QuadPart {
            bads,
            worst: w,
            quad_worst,
            invalid: u32::from(!ok),
            outside: u32::from(!is_forced(bad_b) && (!ok || quad_worst >= GOOD)),
        }
    }
}

/// Whether a quad whose far corner has badness `bad_b` is outside the best bin wherever the
/// node goes.
#[inline(always)]
fn is_forced(bad_b: f64) -> bool {
    bad_b >= GOOD
}

impl Score {
    const ZERO: Score = Score {
        invalid: 0,
        worst: 0.0,
        sum: 0.0,
        nbad: 0,
        excess: 0.0,
        worst_at: 0,
    };

    /// The score of no quad yet of a ring with `forced` quads outside the best bin whatever
    /// the node does ([`Ring::forced`]).
    #[inline(always)]
    fn start(forced: u32) -> Score {
        Score {
            nbad: forced,
            ..Score::ZERO
        }
    }

    /// Add ring quad `i`'s counts and worst corner (terms that do not depend on the order
    /// in which quads are added). A forced quad is already counted in `nbad`: its worst
    /// corner is at least its far corner's, so it would count whatever its part.
    #[inline(always)]
    fn add_counts(&mut self, q: &QuadPart, i: usize) {
        self.invalid += q.invalid;
        if q.worst > self.worst {
            self.worst = q.worst;
            self.worst_at = i as u32;
        }
        self.nbad += q.outside;
    }

    /// Add a quad's sums (floating-point sums, added in ring order so that their bits do not
    /// depend on which quad a trial scored first).
    #[inline(always)]
    fn add_sums(&mut self, q: &QuadPart) {
        for bad in q.bads {
            self.sum += bad;
        }
        if q.quad_worst > GOOD {
            self.excess += (q.quad_worst - GOOD).sqrt();
        }
    }

    #[inline]
    fn better_than(&self, o: &Score) -> bool {
        if self.invalid != o.invalid {
            return self.invalid < o.invalid;
        }
        if self.worst < o.worst - EPS {
            return true;
        }
        self.worst <= o.worst + EPS && self.sum < o.sum * (1.0 - 1e-9) - EPS
    }
}

/// What a pattern search minimises: a strict "better" order on [`Score`]s, and the test that
/// lets a trial position be dropped before all of its ring is scored.
trait Objective {
    fn better(&self, a: &Score, b: &Score) -> bool;
    /// Whether a trial whose first quads already score `part` cannot end better than `b`.
    /// Exact, because every term of a score only grows as quads are added: the answer is
    /// the same as `!better(full score, b)` whenever it says `true`.
    fn hopeless(&self, part: &Score, b: &Score) -> bool;
    /// Whether trials should score the best position's worst quad first: for an order that
    /// compares the worst corner right after the invalid count, one quad often decides.
    fn probe(&self) -> bool;
}

/// The plain (invalid, worst, sum) order of [`Score::better_than`].
struct MinMax;

impl Objective for MinMax {
    #[inline]
    fn better(&self, a: &Score, b: &Score) -> bool {
        a.better_than(b)
    }
    #[inline]
    fn hopeless(&self, a: &Score, b: &Score) -> bool {
        if a.invalid != b.invalid {
            return a.invalid > b.invalid;
        }
        if a.worst < b.worst - EPS {
            return false;
        }
        a.worst > b.worst + EPS || a.sum >= b.sum * (1.0 - 1e-9) - EPS
    }
    #[inline]
    fn probe(&self) -> bool {
        true
    }
}

/// The objective of the quality-guarded smoothing, lexicographic: fewer invalid quads; then a
/// lower worst corner where it is above `cap`; then fewer quads outside Table 1's best bin;
/// (for `minmax`, a lower worst corner;) then the concave excess ([`Score::excess`]); then a
/// lower sum of corner badness ([`Score::sum`]). A move is made only if it is strictly better,
/// so the number of best-bin quads never drops and the worst corner never rises above
/// `max(cap, where it was)`: smoothing cannot undo what the paver got right.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Guard {
    /// Corner badness up to which the worst corner may trade places with the other terms.
    pub cap: f64,
    /// Compare the worst corner before the angle sum (min–max polish of the worst quads,
    /// still never at the cost of a best-bin quad).
    pub minmax: bool,
}

impl Guard {
    #[inline]
    fn over(&self, s: &Score) -> f64 {
        (s.worst - self.cap).max(0.0)
    }

    /// Whether `a` is strictly better than `b`.
    #[inline]
    pub(crate) fn better(&self, a: &Score, b: &Score) -> bool {
        if a.invalid != b.invalid {
            return a.invalid < b.invalid;
        }
        let (oa, ob) = (self.over(a), self.over(b));
        if oa < ob - EPS {
            return true;
        }
        if oa > ob + EPS {
            return false;
        }
        if a.nbad != b.nbad {
            return a.nbad < b.nbad;
        }
        if self.minmax {
            if a.worst < b.worst - EPS {
                return true;
            }
            if a.worst > b.worst + EPS {
                return false;
            }
        }
        if a.excess < b.excess - 1e-9 {
            return true;
        }
        if a.excess > b.excess + 1e-9 {
            return false;
        }
        a.sum < b.sum * (1.0 - 1e-9) - EPS
    }

    /// Whether `a` is at least as good as `b` in everything but the angle sum (what a
    /// Laplacian move must keep).
    #[inline]
    fn no_worse(&self, a: &Score, b: &Score) -> bool {
        a.invalid <= b.invalid
            && (a.invalid < b.invalid || (self.over(a) <= self.over(b) + EPS && a.nbad <= b.nbad))
    }
}

impl Objective for Guard {
    #[inline]
    fn better(&self, a: &Score, b: &Score) -> bool {
        Guard::better(self, a, b)
    }
    /// Term by term in [`Guard::better`]'s order: a part already worse at a term where all
    /// earlier terms tie or are worse can only end worse.
    #[inline]
    fn hopeless(&self, a: &Score, b: &Score) -> bool {
        if a.invalid != b.invalid {
            return a.invalid > b.invalid;
        }
        let (oa, ob) = (self.over(a), self.over(b));
        if oa < ob - EPS {
            return false;
        }
        if oa > ob + EPS {
            return true;
        }
        if a.nbad != b.nbad {
            return a.nbad > b.nbad;
        }
        if self.minmax {
            if a.worst < b.worst - EPS {
                return false;
            }
            if a.worst > b.worst + EPS {
                return true;
            }
        }
        if a.excess < b.excess - 1e-9 {
            return false;
        }
        a.excess > b.excess + 1e-9 || a.sum >= b.sum * (1.0 - 1e-9) - EPS
    }
    /// Without `minmax` the count of quads outside the best bin comes before the worst
    /// corner: the worst quad's pair can rarely be told hopeless on its own.
    #[inline]
    fn probe(&self) -> bool {
        self.minmax
    }
}

impl Ring {
    pub(crate) fn new() -> Self {
        Ring {
            len: 0,
            forced: 0,
            a: Xy::ZERO,
            b: Xy::ZERO,
            c: Xy::ZERO,
            ba: Xy::ZERO,
            bc: Xy::ZERO,
            ba2: [0.0; MAX_RING],
            bc2: [0.0; MAX_RING],
            short2: [0.0; MAX_RING],
            long2: [0.0; MAX_RING],
            bad_b: [0.0; MAX_RING],
            scored: std::array::from_fn(|_| Cell::new(([0.0; 3], 0))),
        }
    }
    #[inline]
    fn clear(&mut self) {
        self.len = 0;
        self.forced = 0;
    }
    /// Add a quad; false when the ring is full.
    #[inline]
    pub(crate) fn push(&mut self, a: Point, b: Point, c: Point) -> bool {
        // corner_badness(a, b, c), as push_known's edges give it: `c − b` is `−(b − c)`
        // exactly, and negating both edges changes no product.
        let (ba, bc) = (b - a, b - c);
        let bad_b = corner_parts(bc, ba, bc.dot(bc), ba.dot(ba)).0;
        self.push_known(a, b, c, bad_b)
    }

    /// [`Ring::push`] of a quad whose far corner's badness `bad_b` is known.
    #[inline]
    fn push_known(&mut self, a: Point, b: Point, c: Point, bad_b: f64) -> bool {
        if self.len == MAX_RING {
            return false;
        }
        let i = self.len;
        let (ba, bc) = (b - a, b - c);
        let (ba2, bc2) = (ba.dot(ba), bc.dot(bc));
        self.a.set(i, a);
        self.b.set(i, b);
        self.c.set(i, c);
        self.ba.set(i, ba);
        self.bc.set(i, bc);
        self.ba2[i] = ba2;
        self.bc2[i] = bc2;
        // f64::min and max keep the other value when one is NaN (see Ring::pair).
        self.short2[i] = ba2.min(bc2);
        self.long2[i] = ba2.max(bc2);
        self.bad_b[i] = bad_b;
        self.forced += u32::from(is_forced(bad_b));
        self.len += 1;
        true
    }
    /// Ring quad `i` as its corners `[a, b, c]`.
    #[inline]
    fn quad(&self, i: usize) -> [Point; 3] {
        [self.a.at(i), self.b.at(i), self.c.at(i)]
    }
    #[inline]
    fn quads(&self) -> impl Iterator<Item = [Point; 3]> + '_ {
        (0..self.len).map(|i| self.quad(i))
    }

    /// Score of the ring with the node at `p` (only corners that depend on `p`); validity
    /// decided exactly.
    #[inline]
    pub(crate) fn score(&self, p: Point) -> Score {
        self.score_with::<true>(p)
    }

    /// Number of quads of the ring that are invalid with the node at `p` (exact).
    fn invalid_at(&self, p: Point) -> u32 {
        self.quads()
            .filter(|&[a, b, c]| {
                !(orient(c, p, a) > 0.0 && orient(p, a, b) > 0.0 && orient(b, c, p) > 0.0)
            })
            .count() as u32
    }

    /// `Some(x)` if `x` is not `p` and, decided exactly, no more quads of the ring are invalid
    /// with the node at `x` than `invalid` (the exact count at `p`): [`accept_exact`], with
    /// the exact score of `x` left in [`Ring::scored`] when it says yes.
    fn accept_scored(&self, p: Point, x: Point, invalid: u32) -> Option<Point> {
        let more = |s: &Score| s.invalid > invalid;
        (x != p
            && self
                .score_until::<true, true, false>(x, None, more)
                .is_some())
        .then_some(x)
    }

    /// [`Ring::score`], with validity from the sign of the floating-point cross products when
    /// `EXACT` is false (for the many trial positions of a search; the chosen one is then
    /// checked with [`Ring::invalid_at`]).
    #[inline]
    fn score_with<const EXACT: bool>(&self, p: Point) -> Score {
        match self.score_until::<EXACT, false, true>(p, None, |_| false) {
            Some(s) => s,
            None => unreachable!("a score that never stops early is complete"),
        }
    }

    /// [`Ring::score_with`], given up (`None`) when `stop` says so of the score of the quads
    /// so far, which it is asked after quad `first` (the best position's worst quad, where a
    /// trial most often fails; `None`: ring order only) and after each pair of quads in ring
    /// order ([`Ring::pair`]). The counts and the worst corner do not depend on the order
    /// and the sums are added in ring order, so the score is the same whatever `first` is,
    /// and every term of a part is at most the full score's (a sum in ring order over fewer
    /// quads is not larger, as rounding is monotone; `nbad` starts at the forced quads,
    /// which the full count holds too), which is what `stop` may rely on: a part it gives
    /// up on cannot end otherwise, so where it is asked changes no result. With `CAPTURE`,
    /// an exact score leaves its corners in [`Ring::scored`]. Without `SUMS`,
    /// [`Score::sum`] and [`Score::excess`] stay 0 (for callers that read neither).
    #[inline(always)]
    fn score_until<const EXACT: bool, const CAPTURE: bool, const SUMS: bool>(
        &self,
        p: Point,
        first: Option<u32>,
        stop: impl Fn(&Score) -> bool,
    ) -> Option<Score> {
        let mut s = Score::start(self.forced);
        let n = self.len;
        // The pair that holds quad `first`, scored first (its counts) and kept for its turn.
        let held = first.map(|f| f as usize & !1).filter(|&h| h < n);
        let mut first_pair = None;
        if let Some(h) = held {
            let pair = self.parts::<EXACT, CAPTURE>(p, h);
            for (k, q) in pair.iter().enumerate().take(n - h) {
                s.add_counts(q, h + k);
            }
            if stop(&s) {
                return None;
            }
            first_pair = Some(pair);
        }
        let mut i = 0;
        while i < n {
            let pair = match first_pair {
                Some(pair) if held == Some(i) => pair,
                _ => self.parts::<EXACT, CAPTURE>(p, i),
            };
            for (k, q) in pair.iter().enumerate().take(n - i) {
                if held != Some(i) {
                    s.add_counts(q, i + k);
                }
                if SUMS {
                    s.add_sums(q);
                }
            }
            if stop(&s) {
                return None;
            }
            i += 2;
        }
        Some(s)
    }

    /// The score with the node at `y` if it is strictly better than `best` under `obj`,
    /// scored only until it cannot be.
    #[inline(always)]
    fn trial<const EXACT: bool>(
        &self,
        y: Point,
        best: &Score,
        obj: &impl Objective,
    ) -> Option<Score> {
        let first = obj.probe().then_some(best.worst_at);
        self.score_until::<EXACT, false, true>(y, first, |part| obj.hopeless(part, best))
            .filter(|s| obj.better(s, best))
    }

    /// Ring quads `i` and `i + 1`'s parts of the score with the node at `p` (the second is
    /// `i`'s again when `i` is the last quad).
    #[inline(always)]
    fn parts<const EXACT: bool, const CAPTURE: bool>(&self, p: Point, i: usize) -> [QuadPart; 2] {
        if i + 1 < self.len {
            self.pair::<EXACT, CAPTURE, false>(p, i)
        } else {
            self.pair::<EXACT, CAPTURE, true>(p, i)
        }
    }

    /// [`Ring::parts`] of quads `i` and `i + 1`, or (`ONE`) of quad `i` alone, computed two
    /// at a time ([`F2`]) for the common case: when the four edges' squared lengths are sane
    /// and within [`STRETCH_FROM2`] of each other, so are those of every corner (`16 x` is
    /// exact), and when every moving corner's cross product is positive (for `EXACT`, beyond
    /// doubt), each corner's badness is `d² / l2` ([`corner_of`]'s unchecked convex branch).
    /// A NaN length either reaches `short` or `long` (the test fails) or is dropped with
    /// every other length kept, and its corners are not finite. A quad that fails the test
    /// is scored alone ([`Ring::quad_part`]).
    #[inline(always)]
    fn pair<const EXACT: bool, const CAPTURE: bool, const ONE: bool>(
        &self,
        p: Point,
        i: usize,
    ) -> [QuadPart; 2] {
        let col = |c: &Col| load::<ONE>(c, i);
        let (ax, ay) = self.a.lanes::<ONE>(i);
        let (cx, cy) = self.c.lanes::<ONE>(i);
        let (bax, bay) = self.ba.lanes::<ONE>(i);
        let (bcx, bcy) = self.bc.lanes::<ONE>(i);
        let (ba2, bc2, bad_b) = (col(&self.ba2), col(&self.bc2), col(&self.bad_b));
        // The products of Ring::quad_part, operand for operand.
        let (px, py) = (F2::splat(p.x), F2::splat(p.y));
        let (e1x, e1y, e2x, e2y) = (ax - px, ay - py, cx - px, cy - py);
        let (n1, n2) = (e1x * e1x + e1y * e1y, e2x * e2x + e2y * e2y);
        // (left, right, d) of the corners at p, a and c.
        let at_p = (e1x * e2y, e1y * e2x, e1x * e2x + e1y * e2y);
        let at_a = (bay * e1x, bax * e1y, bax * e1x + bay * e1y);
        let at_c = (e2y * bcx, e2x * bcy, e2x * bcx + e2y * bcy);
        // `long` is `if n1 < n2 { n2 } else { n1 }`, i.e. `n2.max(n1)` as F2 takes it.
        let short = col(&self.short2).min(n1.min(n2));
        let long = col(&self.long2).max(n2.max(n1));
        let zero = F2::splat(0.0);
        let certain = |(l, r, _): (F2, F2, F2)| {
            let (x, uncertain) = (l - r, F2::splat(THETA) * (l + r).abs());
            let positive = zero.lt(x);
            if EXACT {
                positive.and(uncertain.le(x).or(uncertain.le(x.neg())))
            } else {
                positive
            }
        };
        let common = F2::splat(*SANE_LEN2.start())
            .le(short)
            .and(long.le(F2::splat(*SANE_LEN2.end())))
            .and(long.le(F2::splat(STRETCH_FROM2) * short))
            .and(certain(at_p))
            .and(certain(at_a))
            .and(certain(at_c))
            .bits();
        let bp = at_p.2 * at_p.2 / (n1 * n2);
        let ba = at_a.2 * at_a.2 / (ba2 * n1);
        let bc = at_c.2 * at_c.2 / (n2 * bc2);
        // QuadPart::new's maxima and counts.
        let worst = bc.max(ba.max(bp));
        let quad_worst = worst.max(bad_b);
        let good = F2::splat(GOOD);
        let ok = if EXACT {
            3
        } else {
            worst.lt(F2::splat(1.0)).bits()
        };
        let forced = good.le(bad_b).bits();
        let outside = !forced & (!ok | good.le(quad_worst).bits());
        let (bp, ba, bc) = (bp.lanes(), ba.lanes(), bc.lanes());
        let (worst, quad_worst) = (worst.lanes(), quad_worst.lanes());
        let part = |k: usize| {
            if common >> k & 1 == 0 {
                return self.quad_part::<EXACT, CAPTURE>(p, i + k);
            }
            let bads = [bp[k], ba[k], bc[k]];
            if CAPTURE {
                self.scored[i + k].set((bads, MOVING));
            }
            QuadPart {
                bads,
                worst: worst[k],
                quad_worst: quad_worst[k],
                invalid: u32::from(ok >> k & 1 == 0),
                outside: u32::from(outside >> k & 1),
            }
        };
        let first = part(0);
        [first, if ONE { first } else { part(1) }]
    }

    /// Ring quad `i`'s part of the score with the node at `p`, computed alone (a quad off
    /// [`Ring::pair`]'s common case).
    #[cold]
    #[inline(never)]
    fn quad_part<const EXACT: bool, const CAPTURE: bool>(&self, p: Point, i: usize) -> QuadPart {
        let [a, b, c] = self.quad(i);
        let (ba, bc) = (self.ba.at(i), self.bc.at(i));
        let (e1, e2) = (a - p, c - p);
        let (n1, n2) = (e1.dot(e1), e2.dot(e2));
        let at_p = (e1.x * e2.y, e1.y * e2.x, e1.dot(e2));
        let at_a = (ba.y * e1.x, ba.x * e1.y, ba.dot(e1));
        let at_c = (e2.y * bc.x, e2.x * bc.y, e2.dot(bc));
        // Within the common case the checked branches give what the unchecked ones do.
        let [(bp, xp, up), (ba, xa, ua), (bc, xc, uc)] = [
            corner_of::<true, false>(at_p.0, at_p.1, at_p.2, n1, n2),
            corner_of::<true, true>(at_a.0, at_a.1, at_a.2, self.ba2[i], n1),
            corner_of::<true, true>(at_c.0, at_c.1, at_c.2, n2, self.bc2[i]),
        ];
        let bads = [bp, ba, bc];
        let exact = if EXACT {
            let convex = u8::from(positive_exact(xp, up, c, p, a))
                | u8::from(positive_exact(xa, ua, p, a, b)) << 1
                | u8::from(positive_exact(xc, uc, b, c, p)) << 3;
            if CAPTURE {
                self.scored[i].set((bads, convex));
            }
            Some(convex == MOVING)
        } else {
            None
        };
        QuadPart::new(bads, self.bad_b[i], exact)
    }

    /// Mean length of the edges at the node.
    #[inline]
    fn mean_edge(&self, p: Point) -> f64 {
        let n = self.len.max(1) as f64;
        // sqrt of the dot product: hypot's care for overflow is not needed here and costs.
        self.quads()
            .map(|q| {
                let d = q[0] - p;
                d.dot(d).sqrt()
            })
            .sum::<f64>()
            / n
    }

    /// Where the Laplacian step would put the node.
    fn laplace_target(&self, p: Point, kind: LaplaceKind) -> Point {
        let n = self.len as f64;
        let mut acc = Point::new(0.0, 0.0);
        match kind {
            LaplaceKind::Plain => {
                for q in self.quads() {
                    acc = acc + q[0];
                }
                acc * (1.0 / n)
            }
            LaplaceKind::LengthWeighted => {
                let mut w = 0.0;
                for q in self.quads() {
                    let l = q[0].dist(p);
                    acc = acc + q[0] * l;
                    w += l;
                }
                if w > 0.0 {
                    acc * (1.0 / w)
                } else {
                    p
                }
            }
            LaplaceKind::Isoparametric => {
                for q in self.quads() {
                    acc = acc + q[0] + q[2] - q[1];
                }
                acc * (1.0 / n)
            }
            LaplaceKind::AngleBased => self.angle_target(p),
            LaplaceKind::Blend => {
                (self.laplace_target(p, LaplaceKind::Plain) + self.angle_target(p)) * 0.5
            }
        }
    }

    /// The angle-based position (see [`LaplaceKind::AngleBased`]).
    fn angle_target(&self, p: Point) -> Point {
        let mut acc = Point::new(0.0, 0.0);
        let mut count = 0.0;
        for (j, q) in self.quads().enumerate() {
            let a = q[0];
            let next = q[1];
            // The ring vertex before `a`: the far corner of the quad whose last corner is `a`.
            let Some(prev) = self
                .quads()
                .enumerate()
                .find(|&(i, r)| i != j && r[2] == a)
                .map(|(_, r)| r[1])
            else {
                continue;
            };
            let w = (next - a).normalized();
            let u = (prev - a).normalized();
            let s = u + w;
            let dir = if s.norm() < 1e-9 {
                w.perp()
            } else if w.cross(u) > 0.0 {
                s.normalized()
            } else {
                (s * -1.0).normalized()
            };
            acc = acc + a + dir * a.dist(p);
            count += 1.0;
        }
        if count > 0.0 {
            acc * (1.0 / count)
        } else {
            self.laplace_target(p, LaplaceKind::Plain)
        }
    }
}

/// Constrained Laplacian step of one node whose ring scores `old` (exactly) where it is: the
/// new position, if a full, half or quarter step is acceptable. Returns the move length
/// relative to the mean edge length too. With `CAPTURE`, the ring's [`Ring::scored`] corners
/// are then those of the new position.
fn laplace_step<const CAPTURE: bool>(
    ring: &Ring,
    p: Point,
    old: Score,
    opts: &SmoothOptions,
    free_bad: f64,
    guard: Guard,
) -> Option<(Point, f64)> {
    if ring.len < 2 {
        return None;
    }
    let target = ring.laplace_target(p, opts.laplace);
    if !target.is_finite() {
        return None;
    }
    for frac in [1.0, 0.5, 0.25] {
        let q = p + (target - p) * frac;
        if q == p {
            return None;
        }
        // Never fewer best-bin quads or a worse worst corner above the cap; below
        // `free_bad` the worst corner may grow (the Laplacian evens out sizes). Every term
        // only grows as quads are scored, so a part that fails already fails in full.
        let acceptable = |new: &Score| {
            guard.no_worse(new, &old)
                && (new.invalid < old.invalid
                    || new.worst <= old.worst + EPS
                    || (new.invalid == 0 && new.worst <= free_bad))
        };
        // The acceptance reads neither sum.
        let new = ring.score_until::<true, CAPTURE, false>(q, Some(old.worst_at), |part| {
            part.invalid >= old.invalid && !acceptable(part)
        });
        if new.as_ref().is_some_and(acceptable) {
            let len = ring.mean_edge(p);
            let rel = if len > 0.0 { q.dist(p) / len } else { 0.0 };
            return Some((q, rel));
        }
    }
    None
}

/// `Some(x)` if the search moved the node and, decided exactly, the move adds no invalid
/// quad.
#[inline]
fn accept_exact(ring: &Ring, p: Point, x: Point) -> Option<Point> {
    (x != p && ring.invalid_at(x) <= ring.invalid_at(p)).then_some(x)
}

/// The pattern search from `p`, whose ring scores `start` ([`Ring::score_with`] of the same
/// exactness), with its result checked by [`accept_exact`].
#[allow(clippy::too_many_arguments)] // the search's parameters, each used once
fn search<const EXACT: bool>(
    ring: &Ring,
    p: Point,
    start: Score,
    kind: LaplaceKind,
    iterations: usize,
    first_step: f64,
    last_step: f64,
    obj: &impl Objective,
) -> Option<Point> {
    let pattern = Pattern::new(kind, iterations, first_step, last_step);
    accept_exact(ring, p, search_to::<EXACT>(ring, p, start, pattern, obj))
}

/// A pattern search's schedule: the Laplacian target it tries first, its most iterations,
/// its first step (a fraction of the mean edge length) and its last (a fraction of the first).
#[derive(Copy, Clone)]
struct Pattern {
    kind: LaplaceKind,
    iterations: usize,
    first_step: f64,
    last_step: f64,
}

impl Pattern {
    fn new(kind: LaplaceKind, iterations: usize, first_step: f64, last_step: f64) -> Self {
        Pattern {
            kind,
            iterations,
            first_step,
            last_step,
        }
    }

    /// The min–max search of the untangling and the rescue (every node, exact trials).
    fn minmax(kind: LaplaceKind, iterations: usize) -> Self {
        Pattern::new(kind, iterations, 0.25, 1e-2)
    }
}

/// [`search`]'s last position before the exact check (`p` when it found nothing better).
#[inline(always)]
fn search_to<const EXACT: bool>(
    ring: &Ring,
    p: Point,
    start: Score,
    pattern: Pattern,
    obj: &impl Objective,
) -> Point {
    let Pattern {
        kind,
        iterations,
        first_step,
        last_step,
    } = pattern;
    if ring.len < 2 {
        return p;
    }
    let mut best = start;
    let mut x = p;
    let target = ring.laplace_target(p, kind);
    let trial = |y: Point, best: &Score| ring.trial::<EXACT>(y, best, obj);
    if target.is_finite() {
        if let Some(s) = trial(target, &best) {
            best = s;
            x = target;
        }
    }
    let h0 = first_step * ring.mean_edge(p);
    if h0.is_nan() || h0 <= 0.0 {
        return x;
    }
    // The eight directions in a frame turned toward the first neighbour (not the axes), so
    // that the search, which takes each improving direction in turn, gives the same result
    // for a copy of the mesh turned by 90°: the mesh topology does not depend on the
    // orientation of the domain.
    let first = ring.quads().next().map_or(p, |q| q[0]);
    let (fx, fy) = (first.x - p.x, first.y - p.y);
    let len = fx.hypot(fy);
    if len.is_nan() || len <= 0.0 {
        return x;
    }
    let (ux, uy) = (fx / len, fy / len);
    const D: f64 = std::f64::consts::FRAC_1_SQRT_2;
    let dirs: [(f64, f64); 8] = [
        (ux, uy),
        (-uy, ux),
        (-ux, -uy),
        (uy, -ux),
        (D * (ux - uy), D * (uy + ux)),
        (D * (-uy - ux), D * (ux - uy)),
        (D * (uy - ux), D * (-ux - uy)),
        (D * (ux + uy), D * (uy - ux)),
    ];
    let mut h = h0;
    // A trial depends only on (x, h, direction, best), and best changes only with x: the
    // directions after the last move of an iteration were tried from the same x, at the
    // same h and against the same best, and failed. The next iteration, until it moves,
    // skips them (the same trials would fail again).
    let mut failed_from = dirs.len();
    // The position before the last move: `best` beat its score, so it cannot beat `best`
    // (the order is asymmetric), and a step back that lands on it exactly is not scored.
    let mut came_from: Option<Point> = None;
    for _ in 0..iterations {
        let mut improved = false;
        for (i, &(dx, dy)) in dirs.iter().enumerate() {
            if !improved && i >= failed_from {
                break;
            }
            let y = Point::new(x.x + dx * h, x.y + dy * h);
            if came_from == Some(y) {
                continue;
            }
            if let Some(s) = trial(y, &best) {
                best = s;
                came_from = Some(x);
                x = y;
                improved = true;
                failed_from = i + 1;
            }
        }
        if !improved {
            failed_from = dirs.len();
            h *= 0.5;
            if h < h0 * last_step {
                break;
            }
        }
    }
    x
}

/// Whether a move from `p` to `q` is longer than the smoothing tolerance (relative to the
/// node's mean edge length).
#[inline]
fn significant(ring: &Ring, p: Point, q: Point, opts: &SmoothOptions) -> bool {
    q.dist(p) >= opts.tolerance * ring.mean_edge(p)
}

/// Flat copy of the mesh for the global smoother.
struct Work {
    pos: Vec<Point>,
    quads: Vec<[u32; 4]>,
    /// CSR: incidences of node v are `inc[start[v]..start[v+1]]`, each `quad << 2 | corner`.
    start: Vec<u32>,
    inc: Vec<u32>,
    movable: Vec<bool>,
    /// The badness of each corner of each quad and its exact convexity (bit k: corner k),
    /// recomputed only after a node of the quad moved, unless the move's own exact score
    /// gave them ([`Work::set_pos_scored`]): the passes scan every quad and score every ring
    /// where it is, the moves touch few.
    corners: Vec<([f64; 4], u8)>,
    stale: Vec<bool>,
    /// Nodes whose last search (in the current phase) found nothing and whose quads have not
    /// moved since: the same search would find nothing again, so it is skipped.
    settled: Vec<bool>,
}

impl Work {
    fn new(mesh: &Mesh) -> Self {
        let ns = mesh.node_slots();
        let pos: Vec<Point> = (0..ns as u32).map(|i| mesh.pos(NodeId(i))).collect();
        let quads: Vec<[u32; 4]> = mesh
            .live_quads()
            .map(|q| mesh.quad(q).map(|n| n.0))
            .collect();
        Work::build(pos, quads, |i| {
            let n = NodeId(i as u32);
            mesh.node_alive(n) && !mesh.is_fixed(n)
        })
    }

    /// The work arrays of `quads` over the nodes `pos`; a node is movable if `movable` says
    /// so and it has a quad.
    fn build(pos: Vec<Point>, quads: Vec<[u32; 4]>, movable: impl Fn(usize) -> bool) -> Self {
        let ns = pos.len();
        let mut start = vec![0u32; ns + 1];
        for q in &quads {
            for &n in q {
                start[n as usize + 1] += 1;
            }
        }
        for i in 0..ns {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut inc = vec![0u32; quads.len() * 4];
        for (qi, q) in quads.iter().enumerate() {
            for (k, &n) in q.iter().enumerate() {
                inc[fill[n as usize] as usize] = (qi as u32) << 2 | k as u32;
                fill[n as usize] += 1;
            }
        }
        let movable = (0..ns)
            .map(|i| movable(i) && start[i + 1] > start[i])
            .collect();
        let n_quads = quads.len();
        Work {
            pos,
            quads,
            start,
            inc,
            movable,
            corners: vec![([0.0; 4], 0); n_quads],
            stale: vec![true; n_quads],
            settled: vec![false; ns],
        }
    }

    /// Fill `ring` with the quads around `v` and return the ring's score where `v` is
    /// ([`Ring::score_with`] of the same exactness, from the corner cache: the same values,
    /// added in the same order; without `SUMS` as [`Ring::score_until`] gives it without);
    /// `None` if the ring does not fit.
    #[inline]
    fn gather<const EXACT: bool, const SUMS: bool>(
        &mut self,
        v: usize,
        ring: &mut Ring,
    ) -> Option<Score> {
        ring.clear();
        let mut s = Score::ZERO;
        for (j, i) in (self.start[v] as usize..self.start[v + 1] as usize).enumerate() {
            let e = self.inc[i];
            let (qi, k) = ((e >> 2) as usize, (e & 3) as usize);
            let &(bad, convex) = self.quad_corners(qi);
            let q = &self.quads[qi];
            let p = |i: usize| self.pos[q[(k + i) & 3] as usize];
            if !ring.push_known(p(1), p(2), p(3), bad[(k + 2) & 3]) {
                return None;
            }
            let bads = [bad[k], bad[(k + 1) & 3], bad[(k + 3) & 3]];
            let moving = turn(MOVING, k);
            let exact = EXACT.then_some(convex & moving == moving);
            let part = QuadPart::new(bads, bad[(k + 2) & 3], exact);
            s.add_counts(&part, j);
            if SUMS {
                s.add_sums(&part);
            }
        }
        s.nbad += ring.forced;
        Some(s)
    }

    /// Mark the movable nodes of the quads around `v` (including `v`).
    fn mark_around(&self, v: usize, mark: &mut [bool]) {
        for &e in &self.inc[self.start[v] as usize..self.start[v + 1] as usize] {
            for &n in &self.quads[(e >> 2) as usize] {
                mark[n as usize] = self.movable[n as usize];
            }
        }
    }

    fn quad_points(&self, q: usize) -> [Point; 4] {
        self.quads[q].map(|n| self.pos[n as usize])
    }

    /// Move node `v` (every move goes through here or [`Work::set_pos_scored`], so that
    /// [`Work::quad_corners`] stays true).
    #[inline]
    fn set_pos(&mut self, v: usize, p: Point) {
        self.pos[v] = p;
        for &e in &self.inc[self.start[v] as usize..self.start[v + 1] as usize] {
            let q = (e >> 2) as usize;
            self.stale[q] = true;
            for &n in &self.quads[q] {
                self.settled[n as usize] = false;
            }
        }
    }

    /// [`Work::set_pos`] to the position of `ring`'s last exact score, with the corners it
    /// computed: a move changes only the three corners of each quad that it scores (the far
    /// corner's neighbours are not the node), and a corner's value depends only on its
    /// three points, so they are the values a recomputation would give.
    #[inline]
    fn set_pos_scored(&mut self, v: usize, p: Point, ring: &Ring) {
        self.pos[v] = p;
        let range = self.start[v] as usize..self.start[v + 1] as usize;
        for (&e, scored) in self.inc[range].iter().zip(&ring.scored) {
            let (q, k) = ((e >> 2) as usize, (e & 3) as usize);
            let (bads, convex) = scored.get();
            let (bad, bits) = &mut self.corners[q];
            (bad[k], bad[(k + 1) & 3], bad[(k + 3) & 3]) = (bads[0], bads[1], bads[2]);
            *bits = *bits & !turn(MOVING, k) | turn(convex, k);
            for &n in &self.quads[q] {
                self.settled[n as usize] = false;
            }
        }
    }

    /// Run `search` (a new position and what else it tells, from the ring and the node's
    /// position and [`Work::gather`]'s score there) on node `v` unless it is settled (see
    /// [`Work::settled`]); the search's last exact score must be of the position it returns,
    /// which then goes through [`Work::set_pos_scored`]. `SUMS` says whether the search reads
    /// the start score's sums. Returns the old position with the search's answer. A phase
    /// with another search starts with [`Work::unsettle`].
    fn search_node<const EXACT: bool, const SUMS: bool, T>(
        &mut self,
        v: usize,
        ring: &mut Ring,
        search: impl FnOnce(&Ring, Point, Score) -> Option<(Point, T)>,
    ) -> Option<(Point, Point, T)> {
        if self.settled[v] {
            return None;
        }
        let start = self.gather::<EXACT, SUMS>(v, ring)?;
        let old = self.pos[v];
        match search(ring, old, start) {
            Some((p, t)) => {
                self.set_pos_scored(v, p, ring);
                Some((old, p, t))
            }
            None => {
                self.settled[v] = true;
                None
            }
        }
    }

    /// [`Work::search_node`] with a pattern search (`search`: [`search_to`] from the ring, the
    /// node's position and the start score), whose result is checked as [`accept_exact`]
    /// checks it,
    /// with the exact count where the node is from the start score or the corner cache and
    /// the count at the new position from an exact score, whose corners the move then keeps
    /// (no quad of the ring needs a [`Work::refresh`] after it).
    fn pattern_search_node<const EXACT: bool>(
        &mut self,
        v: usize,
        ring: &mut Ring,
        search: impl FnOnce(&Ring, Point, Score) -> Point,
    ) -> Option<(Point, Point)> {
        if self.settled[v] {
            return None;
        }
        // An exact start score has the exact count.
        let invalid = (!EXACT).then(|| self.invalid_around(v));
        self.search_node::<EXACT, true, ()>(v, ring, |ring, p, start| {
            let x = search(ring, p, start);
            ring.accept_scored(p, x, invalid.unwrap_or(start.invalid))
                .map(|x| (x, ()))
        })
        .map(|(old, p, ())| (old, p))
    }

    /// Number of quads around `v` invalid at a corner that moves with `v` (the exact count of
    /// [`Ring::invalid_at`] where `v` is), from the corner cache.
    fn invalid_around(&mut self, v: usize) -> u32 {
        let mut n = 0;
        for i in self.start[v] as usize..self.start[v + 1] as usize {
            let e = self.inc[i];
            let moving = turn(MOVING, (e & 3) as usize);
            n += u32::from(self.quad_corners((e >> 2) as usize).1 & moving != moving);
        }
        n
    }

    fn unsettle(&mut self) {
        self.settled.fill(false);
    }

    /// The badness and exact convexity of the corners of quad `q`, from the cache unless a
    /// node of `q` moved since.
    #[inline(always)]
    fn quad_corners(&mut self, q: usize) -> &([f64; 4], u8) {
        if self.stale[q] {
            self.refresh(q);
        }
        &self.corners[q]
    }

    /// Recompute the corner cache of quad `q` ([`corner_badness`] and exact convexity).
    #[inline(never)]
    fn refresh(&mut self, q: usize) {
        let p = self.quad_points(q);
        let (bad, convex) = &mut self.corners[q];
        *convex = 0;
        for k in 0..4 {
            let (a, b, c) = (p[(k + 3) & 3], p[k], p[(k + 1) & 3]);
            let (u, w) = (c - b, a - b);
            let (bk, cross, uncertain) = corner_parts(u, w, u.dot(u), w.dot(w));
            bad[k] = bk;
            *convex |= u8::from(positive_exact(cross, uncertain, a, b, c)) << k;
        }
        self.stale[q] = false;
    }

    /// [`quad_badness`] of quad `q`, from the corner cache.
    #[inline]
    fn quad_state(&mut self, q: usize) -> (f64, bool) {
        let (bad, convex) = self.quad_corners(q);
        (bad.iter().fold(0.0, |w: f64, &b| w.max(b)), *convex == 15)
    }

    /// Whether every quad around `v` is valid with its worst corner inside Table 1's best bin,
    /// from the quad cache: exactly the rings whose exact score has `invalid == 0` and
    /// `nbad == 0`, which the guarded search cannot improve (a ring's score counts a quad
    /// outside the bin when a corner that moves with the node is not convex or any corner is
    /// at or above [`GOOD`]; a fixed corner below it is convex beyond doubt).
    fn all_in_best_bin(&mut self, v: usize) -> bool {
        (self.start[v] as usize..self.start[v + 1] as usize).all(|i| {
            let (worst, valid) = self.quad_state((self.inc[i] >> 2) as usize);
            valid && worst < GOOD
        })
    }

    fn invalid_quads(&mut self) -> Vec<usize> {
        (0..self.quads.len())
            .filter(|&q| !self.quad_state(q).1)
            .collect()
    }

    /// Movable nodes of the given quads, each once, with (for `grow`) their edge neighbours.
    fn nodes_of(&self, quads: &[usize], grow: bool, mark: &mut [bool]) -> Vec<usize> {
        let mut out = Vec::new();
        let mut add = |n: usize, out: &mut Vec<usize>| {
            if self.movable[n] && !mark[n] {
                mark[n] = true;
                out.push(n);
            }
        };
        for &q in quads {
            for &n in &self.quads[q] {
                add(n as usize, &mut out);
                if grow {
                    for &e in &self.inc
                        [self.start[n as usize] as usize..self.start[n as usize + 1] as usize]
                    {
                        let qq = &self.quads[(e >> 2) as usize];
                        let k = (e & 3) as usize;
                        add(qq[(k + 1) & 3] as usize, &mut out);
                        add(qq[(k + 3) & 3] as usize, &mut out);
                    }
                }
            }
        }
        for &n in &out {
            mark[n] = false;
        }
        out
    }

    fn untangle(&mut self, opts: &SmoothOptions, ring: &mut Ring, stats: &mut SmoothStats) {
        let pattern = Pattern::minmax(LaplaceKind::Plain, 40);
        let mut mark = vec![false; self.pos.len()];
        self.unsettle();
        for pass in 0..opts.untangle_passes {
            let bad = self.invalid_quads();
            if bad.is_empty() {
                return;
            }
            let nodes = self.nodes_of(&bad, pass > 0, &mut mark);
            for v in nodes {
                let found = self.pattern_search_node::<true>(v, ring, |ring, p, start| {
                    search_to::<true>(ring, p, start, pattern, &MinMax)
                });
                stats.optimized_moves += usize::from(found.is_some());
            }
        }
    }

    /// Node-by-node untangling, then patch resets for what is left.
    fn untangle_all(&mut self, opts: &SmoothOptions, ring: &mut Ring, stats: &mut SmoothStats) {
        self.untangle(opts, ring, stats);
        for depth in [2, 4, 7] {
            if self.invalid_quads().iter().all(|&q| self.has_doublet(q)) {
                return;
            }
            self.untangle_patches(depth, opts, ring, stats);
        }
    }

    /// Edge neighbours of `v` (each once per quad side; repeats are harmless for averages
    /// because every interior edge is seen twice).
    fn edge_neighbors(&self, v: usize) -> impl Iterator<Item = usize> + '_ {
        self.inc[self.start[v] as usize..self.start[v + 1] as usize]
            .iter()
            .flat_map(move |&e| {
                let q = &self.quads[(e >> 2) as usize];
                let k = (e & 3) as usize;
                [q[(k + 1) & 3] as usize, q[(k + 3) & 3] as usize]
            })
    }

    /// Whether quad `q` has an interior node with only two quads: such a doublet cannot be
    /// made valid by moving nodes (its two corners at the node add up to 360°).
    fn has_doublet(&self, q: usize) -> bool {
        self.quads[q].iter().any(|&n| {
            let n = n as usize;
            self.movable[n] && self.start[n + 1] - self.start[n] == 2
        })
    }

    /// The movable nodes within `depth` edges of a quad's nodes (breadth first).
    fn patch(&self, q: usize, depth: usize, seen: &mut [bool]) -> Vec<usize> {
        let mut out: Vec<usize> = Vec::new();
        for &n in &self.quads[q] {
            let n = n as usize;
            if self.movable[n] && !seen[n] {
                seen[n] = true;
                out.push(n);
            }
        }
        let mut from = 0;
        for _ in 0..depth {
            let to = out.len();
            for i in from..to {
                for m in self.edge_neighbors(out[i]).collect::<Vec<_>>() {
                    if self.movable[m] && !seen[m] {
                        seen[m] = true;
                        out.push(m);
                    }
                }
            }
            from = to;
        }
        for &n in &out {
            seen[n] = false;
        }
        out
    }

    /// Quads of the given nodes, each once.
    fn quads_around(&self, nodes: &[usize], seen: &mut [bool]) -> Vec<usize> {
        let mut out = Vec::new();
        for &v in nodes {
            for &e in &self.inc[self.start[v] as usize..self.start[v + 1] as usize] {
                let q = (e >> 2) as usize;
                if !seen[q] {
                    seen[q] = true;
                    out.push(q);
                }
            }
        }
        for &q in &out {
            seen[q] = false;
        }
        out
    }

    /// Tangles that no single node can undo (a fold across several nodes): the nodes within
    /// `depth` edges of each invalid quad are reset to the plain average of their neighbours
    /// (a Tutte-like embedding of the patch inside its fixed rim, valid whenever the rim is
    /// convex enough), then polished node by node. Kept only if the patch then has fewer
    /// invalid quads.
    fn untangle_patches(
        &mut self,
        depth: usize,
        opts: &SmoothOptions,
        ring: &mut Ring,
        stats: &mut SmoothStats,
    ) {
        let mut seen_n = vec![false; self.pos.len()];
        let mut seen_q = vec![false; self.quads.len()];
        let count_invalid = |w: &Work, qs: &[usize]| {
            qs.iter()
                .filter(|&&q| !quad_badness(w.quad_points(q)).1)
                .count()
        };
        for q in self.invalid_quads() {
            if quad_badness(self.quad_points(q)).1 || self.has_doublet(q) {
                continue; // an earlier patch fixed it, or only the clean-up can
            }
            let nodes = self.patch(q, depth, &mut seen_n);
            let quads = self.quads_around(&nodes, &mut seen_q);
            let before = count_invalid(self, &quads);
            let saved: Vec<Point> = nodes.iter().map(|&v| self.pos[v]).collect();
            for _ in 0..8 * depth {
                for &v in &nodes {
                    let (mut acc, mut k) = (Point::new(0.0, 0.0), 0.0);
                    for m in self.edge_neighbors(v) {
                        acc = acc + self.pos[m];
                        k += 1.0;
                    }
                    if k > 0.0 {
                        self.set_pos(v, acc * (1.0 / k));
                    }
                }
            }
            for _ in 0..opts.untangle_passes.min(4) {
                for &v in &nodes {
                    if let Some(start) = self.gather::<true, true>(v, ring) {
                        let p = self.pos[v];
                        let pattern = Pattern::minmax(LaplaceKind::Plain, 20);
                        let x = search_to::<true>(ring, p, start, pattern, &MinMax);
                        if let Some(x) = ring.accept_scored(p, x, start.invalid) {
                            self.set_pos_scored(v, x, ring);
                        }
                    }
                }
            }
            if count_invalid(self, &quads) < before {
                stats.patches += 1;
            } else {
                for (&v, &p) in nodes.iter().zip(&saved) {
                    self.set_pos(v, p);
                }
            }
        }
    }

    #[allow(clippy::needless_range_loop)] // `v` indexes several per-node arrays
    fn laplace(&mut self, opts: &SmoothOptions, ring: &mut Ring, stats: &mut SmoothStats) {
        let free_bad = badness_of_qeas(opts.free_qeas);
        let guard = opts.guard();
        // Only nodes next to a node that moved noticeably in the last sweep are visited:
        // after the first sweeps most of a paved mesh is at rest.
        // A node visited after its neighbour moved, and left where it was, is woken for the
        // next sweep but skipped there unless something moved since (see `Work::settled`).
        let mut active = self.movable.clone();
        let mut next = vec![false; active.len()];
        self.unsettle();
        for _ in 0..opts.max_sweeps {
            stats.sweeps += 1;
            let mut any = false;
            for v in 0..self.movable.len() {
                if !active[v] {
                    continue;
                }
                let found = self.search_node::<true, false, _>(v, ring, |ring, p, old| {
                    laplace_step::<true>(ring, p, old, opts, free_bad, guard)
                });
                if let Some((_, _, rel)) = found {
                    stats.laplace_moves += 1;
                    if rel >= opts.tolerance {
                        any = true;
                        self.mark_around(v, &mut next);
                    }
                }
            }
            if !any {
                break;
            }
            std::mem::swap(&mut active, &mut next);
            next.iter_mut().for_each(|x| *x = false);
        }
    }

    fn optimize(&mut self, opts: &SmoothOptions, ring: &mut Ring, stats: &mut SmoothStats) {
        let pattern = Pattern::new(opts.laplace, 15, 0.08, 0.125);
        let thr = badness_of_qeas(opts.optimize_above_qeas);
        let guard = Guard {
            minmax: true,
            ..opts.guard()
        };
        let mut mark = vec![false; self.pos.len()];
        self.unsettle();
        for _ in 0..opts.optimize_passes {
            let mut worst: Vec<(f64, usize)> = (0..self.quads.len())
                .filter_map(|q| {
                    let b = self.quad_state(q).0;
                    (b > thr).then_some((b, q))
                })
                .collect();
            if worst.is_empty() {
                return;
            }
            // Worst first: later nodes see the improved neighbourhood.
            worst.sort_by(|a, b| b.0.total_cmp(&a.0));
            let quads: Vec<usize> = worst.into_iter().map(|(_, q)| q).collect();
            let mut moved = 0;
            for v in self.nodes_of(&quads, false, &mut mark) {
                let found = self.pattern_search_node::<false>(v, ring, |ring, p, start| {
                    search_to::<false>(ring, p, start, pattern, &guard)
                });
                if let Some((old, p)) = found {
                    // Another pass only for moves that matter (not the last 1e-9).
                    moved += usize::from(significant(ring, old, p, opts));
                    stats.optimized_moves += 1;
                }
            }
            if moved == 0 {
                return;
            }
        }
    }

    /// Last resort for quads still above `rescue_above_qeas`: their nodes and those nodes'
    /// neighbours get plain min–max optimization (worst corner first, best-bin quads no
    /// longer protected), since one element near 90° of skew is worse for a solver than a few
    /// elements just outside the best bin.
    fn rescue(&mut self, opts: &SmoothOptions, ring: &mut Ring, stats: &mut SmoothStats) {
        let pattern = Pattern::minmax(opts.laplace, 20);
        let thr = badness_of_qeas(opts.rescue_above_qeas);
        let mut mark = vec![false; self.pos.len()];
        self.unsettle();
        for _ in 0..opts.optimize_passes {
            let bad: Vec<usize> = (0..self.quads.len())
                .filter(|&q| self.quad_state(q).0 > thr)
                .collect();
            if bad.is_empty() {
                return;
            }
            let mut moved = 0;
            for v in self.nodes_of(&bad, true, &mut mark) {
                let found = self.pattern_search_node::<true>(v, ring, |ring, p, start| {
                    search_to::<true>(ring, p, start, pattern, &MinMax)
                });
                if let Some((old, p)) = found {
                    moved += usize::from(significant(ring, old, p, opts));
                    stats.optimized_moves += 1;
                }
            }
            if moved == 0 {
                return;
            }
        }
    }

    /// Passes of the quality-guarded optimization: every node first, then only the nodes
    /// next to one that moved.
    // `v` indexes several per-node arrays and is handed to `gather`: a range loop is clearest.
    #[allow(clippy::needless_range_loop)]
    fn optimize_all(&mut self, opts: &SmoothOptions, ring: &mut Ring, stats: &mut SmoothStats) {
        // The nodes are near their optimum after the Laplacian sweeps: small steps first, and
        // a stop at a fiftieth of an edge (finer moves rarely change a bin).
        let pattern = Pattern::new(opts.laplace, 12, 0.08, 0.25);
        let guard = opts.guard();
        let mut active = self.movable.clone();
        let mut next = vec![false; active.len()];
        self.unsettle();
        for _ in 0..opts.angle_passes {
            let mut moved = 0;
            for v in 0..self.movable.len() {
                if !active[v] {
                    continue;
                }
                if !self.settled[v] && self.all_in_best_bin(v) {
                    // A ring all in the best bin has nothing measurable to gain.
                    self.settled[v] = true;
                    continue;
                }
                let found = self.pattern_search_node::<false>(v, ring, |ring, p, start| {
                    search_to::<false>(ring, p, start, pattern, &guard)
                });
                if let Some((old, p)) = found {
                    // Tiny moves do not wake the neighbours: passes end instead of polishing
                    // the last digits.
                    if significant(ring, old, p, opts) {
                        moved += 1;
                        self.mark_around(v, &mut next);
                    }
                    stats.optimized_moves += 1;
                }
            }
            if moved == 0 {
                return;
            }
            std::mem::swap(&mut active, &mut next);
            next.iter_mut().for_each(|x| *x = false);
        }
    }

    fn write_back(&self, mesh: &mut Mesh) {
        for (v, &m) in self.movable.iter().enumerate() {
            let n = NodeId(v as u32);
            if m && mesh.pos(n) != self.pos[v] {
                mesh.set_pos(n, self.pos[v]);
            }
        }
    }
}

/// Smooth all interior nodes: untangle, constrained Laplacian, then optimization around the
/// worst quads. Never moves fixed nodes; never makes a valid quad invalid.
pub fn smooth(mesh: &mut Mesh, opts: &SmoothOptions) -> SmoothStats {
    let mut w = Work::new(mesh);
    let mut ring = Ring::new();
    let mut stats = SmoothStats {
        invalid_before: w.invalid_quads().len(),
        ..SmoothStats::default()
    };
    if stats.invalid_before > 0 {
        w.untangle_all(opts, &mut ring, &mut stats);
    }
    w.laplace(opts, &mut ring, &mut stats);
    w.optimize_all(opts, &mut ring, &mut stats);
    w.optimize(opts, &mut ring, &mut stats);
    w.rescue(opts, &mut ring, &mut stats);
    if !w.invalid_quads().is_empty() {
        // A last chance for tangles that only became fixable after the Laplacian moved
        // their neighbours; the patch resets need the guarded passes again.
        w.untangle_all(opts, &mut ring, &mut stats);
        w.optimize_all(opts, &mut ring, &mut stats);
    }
    stats.invalid_after = w.invalid_quads().len();
    w.write_back(mesh);
    stats
}

/// Untangle a mesh in place (node moves, then patch resets) without any other smoothing;
/// returns the number of quads still inverted or not convex. For the clean-up, which wants
/// valid quads to judge its operations by.
pub fn untangle(mesh: &mut Mesh) -> usize {
    // Nearly every paved mesh is valid: the exact test alone, without the work arrays and
    // the corners' badness (an eighth of the clean-up of a million quads otherwise).
    if mesh.live_quads().all(|q| mesh.quad_convex(q)) {
        return 0;
    }
    let mut w = Work::new(mesh);
    let mut ring = Ring::new();
    let mut stats = SmoothStats::default();
    w.untangle_all(&SmoothOptions::default(), &mut ring, &mut stats);
    w.write_back(mesh);
    w.invalid_quads().len()
}

/// Rings of edge neighbours around the seed quads that [`untangle_near`] may move.
const UNTANGLE_DEPTH: usize = 6;

/// Untangle the quads `seeds` (those not strictly convex) by moving nodes near them, except
/// fixed nodes and those `frozen` says must stay; returns whether every seed is now strictly
/// convex, and leaves the mesh as it was when not. First the seeds' own nodes are smoothed a
/// little (that is mostly enough); if not, the nodes within [`UNTANGLE_DEPTH`] edges are
/// untangled (node moves, then patch resets) on a local copy of the patch, so the cost is
/// that of the patch, not of the mesh, and smoothed the same way. No strictly convex quad
/// stops being so.
pub fn untangle_near(
    mesh: &mut Mesh,
    seeds: &[crate::mesh::QuadId],
    frozen: impl Fn(NodeId) -> bool,
) -> bool {
    use crate::mesh::QuadId;
    let untangled = |mesh: &Mesh| seeds.iter().all(|&q| mesh.quad_convex(q));
    let can_move = |mesh: &Mesh, n: NodeId| !mesh.is_fixed(n) && !frozen(n);
    let mut own: Vec<NodeId> = seeds.iter().flat_map(|&q| mesh.quad(q)).collect();
    own.sort();
    own.dedup();
    own.retain(|&n| can_move(mesh, n));
    let start: Vec<Point> = own.iter().map(|&n| mesh.pos(n)).collect();
    polish(mesh, &own);
    if untangled(mesh) {
        return true;
    }
    // The movable nodes within UNTANGLE_DEPTH edges of the seeds (breadth first).
    let mut nodes: Vec<NodeId> = seeds.iter().flat_map(|&q| mesh.quad(q)).collect();
    nodes.sort();
    nodes.dedup();
    let mut from = 0;
    for _ in 0..UNTANGLE_DEPTH {
        let to = nodes.len();
        for i in from..to {
            if can_move(mesh, nodes[i]) {
                for m in mesh.neighbors(nodes[i]) {
                    if !nodes.contains(&m) {
                        nodes.push(m);
                    }
                }
            }
        }
        from = to;
    }
    nodes.retain(|&n| can_move(mesh, n));
    nodes.sort();
    // Every quad at a movable node, over local node numbers.
    let mut quads: Vec<QuadId> = nodes
        .iter()
        .flat_map(|&n| mesh.quads_of(n).iter().copied())
        .collect();
    quads.sort();
    quads.dedup();
    let mut ids: Vec<NodeId> = quads.iter().flat_map(|&q| mesh.quad(q)).collect();
    ids.sort();
    ids.dedup();
    let local = |n: NodeId| ids.binary_search(&n).expect("node of a patch quad") as u32;
    let local_quads: Vec<[u32; 4]> = quads.iter().map(|&q| mesh.quad(q).map(local)).collect();
    let was_convex: Vec<bool> = quads.iter().map(|&q| mesh.quad_convex(q)).collect();
    let saved: Vec<Point> = ids.iter().map(|&n| mesh.pos(n)).collect();
    let mut w = Work::build(saved.clone(), local_quads, |i| {
        nodes.binary_search(&ids[i]).is_ok()
    });
    w.untangle_all(
        &SmoothOptions::default(),
        &mut Ring::new(),
        &mut SmoothStats::default(),
    );
    for (v, &n) in ids.iter().enumerate() {
        if w.movable[v] {
            mesh.set_pos(n, w.pos[v]);
        }
    }
    polish(mesh, &own);
    let broke = quads
        .iter()
        .zip(&was_convex)
        .any(|(&q, &was)| was && !mesh.quad_convex(q));
    if broke || !untangled(mesh) {
        for (v, &n) in ids.iter().enumerate() {
            if w.movable[v] {
                mesh.set_pos(n, saved[v]);
            }
        }
        for (&n, &p) in own.iter().zip(&start) {
            mesh.set_pos(n, p);
        }
        return false;
    }
    true
}

/// A few constrained Laplacian sweeps over `nodes` ([`smooth_nodes`]), taken back if a quad
/// around them that was strictly convex stops being so.
fn polish(mesh: &mut Mesh, nodes: &[NodeId]) {
    let mut around: Vec<crate::mesh::QuadId> = nodes
        .iter()
        .flat_map(|&n| mesh.quads_of(n).iter().copied())
        .collect();
    around.sort();
    around.dedup();
    around.retain(|&q| mesh.quad_convex(q));
    let saved: Vec<Point> = nodes.iter().map(|&n| mesh.pos(n)).collect();
    smooth_nodes(mesh, nodes, 8);
    if around.iter().any(|&q| !mesh.quad_convex(q)) {
        for (&n, &p) in nodes.iter().zip(&saved) {
            mesh.set_pos(n, p);
        }
    }
}

/// Fill `ring` with the quads around `n` straight from the mesh; false if it does not fit.
fn gather_mesh(mesh: &Mesh, n: NodeId, ring: &mut Ring) -> bool {
    ring.clear();
    for &q in mesh.quads_of(n) {
        let qn = mesh.quad(q);
        let Some(k) = qn.iter().position(|&x| x == n) else {
            return false;
        };
        let p = |i: usize| mesh.pos(qn[(k + i) & 3]);
        if !ring.push(p(1), p(2), p(3)) {
            return false;
        }
    }
    true
}

/// Local smoothing of some nodes (for the paver after it closes a loop, and for the
/// clean-up after a topological change): `iterations` constrained Laplacian sweeps over the
/// nodes, then a min–max pattern search for those still next to a poor quad. Works directly on
/// the mesh adjacency, so its cost is proportional to `nodes.len()`, not to the mesh size.
/// Fixed and dead nodes are skipped. Returns the number of moves made.
pub fn smooth_nodes(mesh: &mut Mesh, nodes: &[NodeId], iterations: usize) -> usize {
    smooth_nodes_until(mesh, nodes, iterations, &mut |_, _| true)
}

/// [`smooth_nodes`], asking `go_on(mesh, i)` once `nodes[i]` has made its last move (after
/// its min–max search) whether to go on; it stops when told not to (the clean-up's judge, as
/// soon as it knows that it refuses the change whatever the nodes left do).
pub(crate) fn smooth_nodes_until(
    mesh: &mut Mesh,
    nodes: &[NodeId],
    iterations: usize,
    // One function for both callers: as a generic, its searches were no longer inlined.
    go_on: &mut dyn FnMut(&Mesh, usize) -> bool,
) -> usize {
    let opts = SmoothOptions::default();
    let free_bad = badness_of_qeas(opts.free_qeas);
    let thr = badness_of_qeas(opts.optimize_above_qeas);
    let guard = opts.guard();
    let mut ring = Ring::new();
    let mut moves = 0;
    let movable = |mesh: &Mesh, n: NodeId| {
        mesh.node_alive(n) && !mesh.is_fixed(n) && !mesh.quads_of(n).is_empty()
    };
    for _ in 0..iterations {
        let mut max_rel: f64 = 0.0;
        for &n in nodes {
            if !movable(mesh, n) || !gather_mesh(mesh, n, &mut ring) {
                continue;
            }
            let p = mesh.pos(n);
            let old = ring.score(p);
            if let Some((p, rel)) = laplace_step::<false>(&ring, p, old, &opts, free_bad, guard) {
                mesh.set_pos(n, p);
                moves += 1;
                max_rel = max_rel.max(rel);
            }
        }
        if max_rel < opts.tolerance {
            break;
        }
    }
    for (i, &n) in nodes.iter().enumerate() {
        if movable(mesh, n) && gather_mesh(mesh, n, &mut ring) {
            let p = mesh.pos(n);
            // As in the global smoother's searches, the trial positions are told valid by the
            // sign of their floating-point cross products and only the result is checked
            // exactly: the exact tests were a quarter of this search's cost. The worst corner
            // does not depend on how validity is told, so the exact count of invalid quads is
            // needed only below the threshold.
            let start = ring.score_with::<false>(p);
            if start.worst > thr || ring.invalid_at(p) > 0 {
                if let Some(p) =
                    search::<false>(&ring, p, start, opts.laplace, 30, 0.25, 1e-2, &MinMax)
                {
                    mesh.set_pos(n, p);
                    moves += 1;
                }
            }
        }
        if !go_on(mesh, i) {
            break;
        }
    }
    moves
}

/// Two floats computed as one ([`Ring::pair`]): each operation is the same IEEE operation
/// on each lane (no fused multiply-add), so a lane holds exactly what the scalar code
/// computes. SSE2 on x86_64, whose every target has it; plain pairs elsewhere.
#[cfg(target_arch = "x86_64")]
mod sse2_lanes {
    // SAFETY (every `unsafe` below): the intrinsics are SSE2, which every x86_64 target
    // has; the one load reads two floats of a slice of two.
    use std::arch::x86_64::*;

    #[derive(Copy, Clone)]
    pub(super) struct F2(__m128d);

    /// A lane mask: all ones where a comparison holds.
    #[derive(Copy, Clone)]
    pub(super) struct M2(__m128d);

    impl F2 {
        #[inline(always)]
        pub fn splat(x: f64) -> F2 {
            F2(unsafe { _mm_set1_pd(x) })
        }
        #[inline(always)]
        pub fn load(two: &[f64]) -> F2 {
            assert!(two.len() == 2);
            F2(unsafe { _mm_loadu_pd(two.as_ptr()) })
        }
        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            let mut out = [0.0; 2];
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
        /// Per lane `if self < o { self } else { o }`.
        #[inline(always)]
        pub fn min(self, o: F2) -> F2 {
            F2(unsafe { _mm_min_pd(self.0, o.0) })
        }
        /// Per lane `if self > o { self } else { o }`.
        #[inline(always)]
        pub fn max(self, o: F2) -> F2 {
            F2(unsafe { _mm_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn abs(self) -> F2 {
            F2(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        pub fn neg(self) -> F2 {
            F2(unsafe { _mm_xor_pd(_mm_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        pub fn lt(self, o: F2) -> M2 {
            M2(unsafe { _mm_cmplt_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn le(self, o: F2) -> M2 {
            M2(unsafe { _mm_cmple_pd(self.0, o.0) })
        }
    }

    impl M2 {
        #[inline(always)]
        pub fn and(self, o: M2) -> M2 {
            M2(unsafe { _mm_and_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn or(self, o: M2) -> M2 {
            M2(unsafe { _mm_or_pd(self.0, o.0) })
        }
        /// Bit k: lane k holds.
        #[inline(always)]
        pub fn bits(self) -> u8 {
            unsafe { _mm_movemask_pd(self.0) as u8 }
        }
    }

    macro_rules! op {
        ($trait:ident, $f:ident, $intr:ident) => {
            impl std::ops::$trait for F2 {
                type Output = F2;
                #[inline(always)]
                fn $f(self, o: F2) -> F2 {
                    F2(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    op!(Add, add, _mm_add_pd);
    op!(Sub, sub, _mm_sub_pd);
    op!(Mul, mul, _mm_mul_pd);
    op!(Div, div, _mm_div_pd);
}

/// The same lanes as plain pairs of floats, for other targets (compiled into the tests on
/// x86_64 too, which check it against the SSE2 lanes).
#[cfg(any(test, not(target_arch = "x86_64")))]
mod plain_lanes {
    #[derive(Copy, Clone)]
    pub(super) struct F2([f64; 2]);

    #[derive(Copy, Clone)]
    pub(super) struct M2([bool; 2]);

    impl F2 {
        #[inline(always)]
        fn zip(self, o: F2, f: impl Fn(f64, f64) -> f64) -> F2 {
            F2([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }
        #[inline(always)]
        fn test(self, o: F2, f: impl Fn(f64, f64) -> bool) -> M2 {
            M2([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }
        #[inline(always)]
        pub fn splat(x: f64) -> F2 {
            F2([x, x])
        }
        #[inline(always)]
        pub fn load(two: &[f64]) -> F2 {
            F2([two[0], two[1]])
        }
        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            self.0
        }
        #[inline(always)]
        pub fn min(self, o: F2) -> F2 {
            self.zip(o, |a, b| if a < b { a } else { b })
        }
        #[inline(always)]
        pub fn max(self, o: F2) -> F2 {
            self.zip(o, |a, b| if a > b { a } else { b })
        }
        #[inline(always)]
        pub fn abs(self) -> F2 {
            F2(self.0.map(f64::abs))
        }
        #[inline(always)]
        pub fn neg(self) -> F2 {
            F2(self.0.map(|a| -a))
        }
        #[inline(always)]
        pub fn lt(self, o: F2) -> M2 {
            self.test(o, |a, b| a < b)
        }
        #[inline(always)]
        pub fn le(self, o: F2) -> M2 {
            self.test(o, |a, b| a <= b)
        }
    }

    impl M2 {
        #[inline(always)]
        pub fn and(self, o: M2) -> M2 {
            M2([self.0[0] && o.0[0], self.0[1] && o.0[1]])
        }
        #[inline(always)]
        pub fn or(self, o: M2) -> M2 {
            M2([self.0[0] || o.0[0], self.0[1] || o.0[1]])
        }
        #[inline(always)]
        pub fn bits(self) -> u8 {
            u8::from(self.0[0]) | u8::from(self.0[1]) << 1
        }
    }

    macro_rules! op {
        ($trait:ident, $f:ident, $op:tt) => {
            impl std::ops::$trait for F2 {
                type Output = F2;
                #[inline(always)]
                fn $f(self, o: F2) -> F2 {
                    self.zip(o, |a, b| a $op b)
                }
            }
        };
    }
    op!(Add, add, +);
    op!(Sub, sub, -);
    op!(Mul, mul, *);
    op!(Div, div, /);
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // grid nodes read best by their coordinates
pub(crate) mod test_meshes {
    //! Small hand-built meshes shared by the smoothing and clean-up tests.
    use crate::domain::Domain;
    use crate::geom::Point;
    use crate::mesh::{Mesh, NodeId};
    use crate::testing::Rng;

    /// Structured `nx × ny` grid of unit squares: boundary nodes first (counter-clockwise
    /// from the origin), then interior nodes row by row. Returns the mesh, the domain and
    /// the node id of grid point (i, j).
    pub fn grid(nx: usize, ny: usize) -> (Mesh, Domain, Vec<Vec<NodeId>>) {
        let mut ring = Vec::new();
        for i in 0..nx {
            ring.push((i, 0));
        }
        for j in 0..ny {
            ring.push((nx, j));
        }
        for i in (1..=nx).rev() {
            ring.push((i, ny));
        }
        for j in (1..=ny).rev() {
            ring.push((0, j));
        }
        let pts: Vec<Point> = ring
            .iter()
            .map(|&(i, j)| Point::new(i as f64, j as f64))
            .collect();
        let domain = Domain::from_loops("grid", vec![pts]);
        let mut mesh = Mesh::from_domain(&domain);
        let mut id = vec![vec![NodeId(u32::MAX); ny + 1]; nx + 1];
        for (k, &(i, j)) in ring.iter().enumerate() {
            id[i][j] = NodeId(k as u32);
        }
        for j in 1..ny {
            for i in 1..nx {
                id[i][j] = mesh.add_node(Point::new(i as f64, j as f64));
            }
        }
        for j in 0..ny {
            for i in 0..nx {
                mesh.add_quad([id[i][j], id[i + 1][j], id[i + 1][j + 1], id[i][j + 1]]);
            }
        }
        (mesh, domain, id)
    }

    /// Move every interior node by up to `amp` in x and in y (two draws per node, in node
    /// order).
    pub fn jiggle(mesh: &mut Mesh, rng: &mut Rng, amp: f64) {
        let interior: Vec<NodeId> = mesh.live_nodes().filter(|&n| !mesh.is_fixed(n)).collect();
        for n in interior {
            let p = mesh.pos(n);
            mesh.set_pos(
                n,
                Point::new(
                    p.x + amp * rng.range(-1.0, 1.0),
                    p.y + amp * rng.range(-1.0, 1.0),
                ),
            );
        }
    }

    /// A score's fields, bit for bit (floats by their bits).
    pub fn bits(s: &super::Score) -> (u32, u32, u64, u64, u64) {
        (
            s.invalid,
            s.nbad,
            s.worst.to_bits(),
            s.sum.to_bits(),
            s.excess.to_bits(),
        )
    }

    pub fn report(mesh: &Mesh) -> crate::quality::QualityReport {
        let qm = mesh.compact();
        crate::quality::report(&qm.points, &qm.quads)
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // grid nodes read best by their coordinates
mod tests {
    use super::test_meshes::*;
    use super::*;
    use crate::mesh::check_mesh;
    use crate::testing::Rng;

    #[test]
    fn badness_orders_corners_like_qeas() {
        let o = Point::new(0.0, 0.0);
        let at = |deg: f64| {
            let r = deg.to_radians();
            corner_badness(Point::new(r.cos(), r.sin()), o, Point::new(1.0, 0.0))
        };
        assert!(at(90.0).abs() < 1e-12);
        assert!((at(60.0) - 0.25).abs() < 1e-12 && (at(120.0) - 0.25).abs() < 1e-12);
        assert!((at(60.0) - badness_of_qeas(1.0 / 3.0)).abs() < 1e-12);
        // Reflex corners are worse than any convex one and get worse up to a full fold.
        assert!(
            at(179.0) < 1.0 && at(181.0) > 1.0 && at(181.0) < at(270.0) && at(270.0) < at(350.0)
        );
    }

    #[test]
    fn badness_sees_a_corner_between_edges_of_very_different_length() {
        let o = Point::new(0.0, 0.0);
        let right = |a: f64, b: f64| corner_badness(Point::new(0.0, b), o, Point::new(a, 0.0));
        // Graded rows (ratio up to 4) are judged by their angle alone.
        assert_eq!(right(1.0, 4.0), 0.0);
        assert_eq!(right(3.0, 1.0), 0.0);
        // Ratio 5.5 is at the edge of Table 1's best bin, 10 at QEAS 0.4, and a vanishing
        // edge is as bad as a convex corner can be.
        assert!((right(1.0, 5.5) - GOOD).abs() < 1e-12);
        assert!((right(10.0, 1.0) - badness_of_qeas(0.4)).abs() < 1e-12);
        assert!(right(1.0, 1e-6) > 0.99 && right(1.0, 1e-6) < 1.0);
        // No plateau: a thousandfold corner is still worse than a hundredfold one.
        assert!(right(1.0, 1e-2) < right(1.0, 1e-3) && right(1.0, 17.0) < right(1.0, 18.0));
        // A skewed corner keeps the worse of its two measures.
        let r = 60f64.to_radians();
        let skew = corner_badness(
            Point::new(5.0 * r.cos(), 5.0 * r.sin()),
            o,
            Point::new(1.0, 0.0),
        );
        assert!((skew - 0.25).abs() < 1e-12);
    }

    #[test]
    fn degenerate_corners_are_the_worst() {
        let o = Point::new(0.0, 0.0);
        let right = |s: f64| corner_badness(Point::new(0.0, s), o, Point::new(s, 0.0));
        // A zero edge, and edges whose squared lengths' product overflows or underflows.
        assert_eq!(corner_badness(o, o, Point::new(1.0, 0.0)), 5.0);
        assert_eq!(right(1e80), 5.0);
        assert_eq!(right(1e-90), 5.0);
        // A product that is subnormal but not zero still measures the angle.
        assert_eq!(right(1e-80), 0.0);
        assert_eq!(right(f64::MAX.sqrt().sqrt() * 0.5), 0.0);
    }

    #[test]
    fn the_stretch_shortcut_gives_the_same_bits() {
        let mut rng = Rng::new(31);
        let mut short = 0;
        for i in 0..200_000 {
            // Ratios from just above the threshold to far beyond the knee, angles from right
            // to flat, with the cases where the two terms nearly tie.
            let r = STRETCH_FROM * (1.0 + 4.0 * (0.5 + 0.5 * rng.range(-1.0, 1.0)).powi(3 + i % 3));
            let sb = stretch_badness(r * r);
            let angle = match i % 4 {
                0 => sb * (1.0 + 1e-15 * rng.range(-1.0, 1.0)),
                1 => f64::from_bits(sb.to_bits() + (i as u64 % 5)),
                _ => (0.5 + 0.5 * rng.range(-1.0, 1.0)).powi(4),
            };
            let want = angle.max(sb);
            assert_eq!(
                stretched(angle, r * r).to_bits(),
                want.to_bits(),
                "{angle} {r}"
            );
            short += usize::from(angle > sb);
        }
        assert!(short > 50_000, "{short}");
    }

    #[test]
    fn a_squeezed_column_is_opened() {
        // 4×6 grid whose interior nodes at x = 1 are pushed to x = 0.03: the quads between
        // rows 1 and 5 keep their right angles, so only the length term can tell that they
        // are slivers.
        let (mut mesh, _, id) = grid(4, 6);
        for j in 1..6 {
            mesh.set_pos(id[1][j], Point::new(0.03, j as f64));
        }
        let before = report(&mesh);
        assert!(before.max_aspect_ratio > 30.0, "{before}");
        smooth(&mut mesh, &SmoothOptions::default());
        let after = report(&mesh);
        assert!(after.max_aspect_ratio < 4.0, "{after}");
        assert_eq!(after.invalid_elements, 0);
    }

    /// The score as first written, corner by corner with [`corner_badness`] and [`orient`]:
    /// the reference the shared-edge evaluation must match bit for bit.
    /// [`corner_badness`] as first written, branch by branch.
    fn reference_badness(prev: Point, cur: Point, next: Point) -> f64 {
        let u = next - cur;
        let v = prev - cur;
        let l2 = u.dot(u) * v.dot(v);
        if l2.is_nan() || l2 <= 0.0 || !l2.is_finite() {
            return 5.0;
        }
        let d = u.dot(v);
        if u.cross(v) > 0.0 {
            let (uu, vv) = (u.dot(u), v.dot(v));
            let ratio2 = uu.max(vv) / uu.min(vv);
            let angle = d * d / l2;
            if ratio2 > STRETCH_FROM2 {
                angle.max(stretch_badness(ratio2))
            } else {
                angle
            }
        } else {
            let c = d / l2.sqrt();
            1.0 + (1.0 + c) * (1.0 + c)
        }
    }

    fn reference_score(ring: &Ring, p: Point, exact: bool) -> Score {
        let mut s = Score {
            invalid: 0,
            worst: 0.0,
            sum: 0.0,
            nbad: 0,
            excess: 0.0,
            worst_at: 0, // not compared: only which quad a trial scores first
        };
        for [a, b, c] in ring.quads() {
            let bads = [
                reference_badness(c, p, a),
                reference_badness(p, a, b),
                reference_badness(b, c, p),
            ];
            let ok = if exact {
                orient(c, p, a) > 0.0 && orient(p, a, b) > 0.0 && orient(b, c, p) > 0.0
            } else {
                bads.iter().all(|&b| b < 1.0)
            };
            s.invalid += u32::from(!ok);
            let mut quad_worst = reference_badness(a, b, c);
            for bad in bads {
                quad_worst = quad_worst.max(bad);
                s.worst = s.worst.max(bad);
                s.sum += bad;
            }
            s.nbad += u32::from(!ok || quad_worst >= GOOD);
            if quad_worst > GOOD {
                s.excess += (quad_worst - GOOD).sqrt();
            }
        }
        s
    }

    /// Random rings around a node, from near-regular to folded and degenerate (repeated
    /// points, collinear corners on a coarse lattice, where the exact predicate decides).
    fn random_ring(rng: &mut Rng, len: usize, spread: f64, lattice: bool) -> (Ring, Point) {
        let pt = |rng: &mut Rng, x: f64, y: f64| {
            let (dx, dy) = (spread * rng.range(-1.0, 1.0), spread * rng.range(-1.0, 1.0));
            if lattice {
                Point::new((x + dx).round(), (y + dy).round())
            } else {
                Point::new(x + dx, y + dy)
            }
        };
        let mut ring = Ring::new();
        let k = len as f64;
        for i in 0..len {
            let t0 = std::f64::consts::TAU * i as f64 / k;
            let t1 = std::f64::consts::TAU * (i as f64 + 0.5) / k;
            let t2 = std::f64::consts::TAU * (i as f64 + 1.0) / k;
            let s = if lattice { 3.0 } else { 1.0 };
            let a = pt(rng, s * t0.cos(), s * t0.sin());
            let b = pt(rng, 1.5 * s * t1.cos(), 1.5 * s * t1.sin());
            let c = pt(rng, s * t2.cos(), s * t2.sin());
            ring.push(a, b, c);
        }
        let p = pt(rng, 0.0, 0.0);
        (ring, p)
    }

    #[test]
    fn ring_score_matches_the_corner_by_corner_reference_bit_for_bit() {
        let mut rng = Rng::new(2024);
        let mut invalid_seen = 0;
        for i in 0..20_000 {
            let len = 3 + i % 6;
            let spread = [0.05, 0.3, 1.0][i % 3];
            let (ring, p) = random_ring(&mut rng, len, spread, i % 4 == 0);
            // Some rings far from unit size, where products of squared lengths underflow
            // or overflow.
            let scale = [1.0, 1.0, 1.0, 1e-77, 1e77, 1e150][i % 6];
            let (ring, p) = if scale == 1.0 {
                (ring, p)
            } else {
                let mut scaled = Ring::new();
                for [a, b, c] in ring.quads() {
                    scaled.push(a * scale, b * scale, c * scale);
                }
                (scaled, p * scale)
            };
            for exact in [true, false] {
                let want = reference_score(&ring, p, exact);
                let got = if exact {
                    ring.score_with::<true>(p)
                } else {
                    ring.score_with::<false>(p)
                };
                assert_eq!(bits(&got), bits(&want), "ring {i}, exact {exact}");
                invalid_seen += usize::from(want.invalid > 0);
            }
        }
        // The sample covers folded rings, not only valid ones.
        assert!(invalid_seen > 1000, "{invalid_seen}");
    }

    /// A quad part's values, bit for bit.
    fn part_bits(q: &QuadPart) -> ([u64; 5], u32, u32) {
        let [bp, ba, bc] = q.bads.map(f64::to_bits);
        let (w, qw) = (q.worst.to_bits(), q.quad_worst.to_bits());
        ([bp, ba, bc, w, qw], q.invalid, q.outside)
    }

    /// The plain lanes other targets use give, bit for bit, what the SSE2 lanes give (and
    /// those what the scalar code gives: `quads_scored_in_pairs_are_scored_as_alone`), on
    /// the values where IEEE operations differ most: signed zeros, NaN, infinities,
    /// subnormals.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_plain_lanes_compute_what_the_sse2_lanes_compute() {
        use super::{plain_lanes as plain, sse2_lanes as sse2};
        let values = [
            0.0,
            -0.0,
            1.0,
            -1.5,
            3.0e-310,
            -2.0e-320,
            1.0e308,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            0.1,
            -7.25,
        ];
        let bits = |l: [f64; 2]| l.map(f64::to_bits);
        for &a0 in &values {
            for &b0 in &values {
                // Lane 1 holds another pair, so that the lanes are told apart.
                let (a1, b1) = (b0, -a0);
                let (pa, pb) = (plain::F2::load(&[a0, a1]), plain::F2::load(&[b0, b1]));
                let (sa, sb) = (sse2::F2::load(&[a0, a1]), sse2::F2::load(&[b0, b1]));
                let case = format!("a = ({a0:e}, {a1:e}), b = ({b0:e}, {b1:e})");
                let pairs = [
                    ("+", (pa + pb).lanes(), (sa + sb).lanes()),
                    ("-", (pa - pb).lanes(), (sa - sb).lanes()),
                    ("*", (pa * pb).lanes(), (sa * sb).lanes()),
                    ("/", (pa / pb).lanes(), (sa / sb).lanes()),
                    ("min", pa.min(pb).lanes(), sa.min(sb).lanes()),
                    ("max", pa.max(pb).lanes(), sa.max(sb).lanes()),
                    ("abs", pa.abs().lanes(), sa.abs().lanes()),
                    ("neg", pa.neg().lanes(), sa.neg().lanes()),
                    (
                        "splat",
                        plain::F2::splat(a0).lanes(),
                        sse2::F2::splat(a0).lanes(),
                    ),
                ];
                for (op, p, s) in pairs {
                    // NaN payloads are not compared: no result is read from a NaN's bits.
                    let same = p
                        .iter()
                        .zip(&s)
                        .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()));
                    assert!(
                        same,
                        "{op}: plain {:?}, SSE2 {:?} for {case}",
                        bits(p),
                        bits(s)
                    );
                }
                let masks = [
                    ("<", pa.lt(pb).bits(), sa.lt(sb).bits()),
                    ("<=", pa.le(pb).bits(), sa.le(sb).bits()),
                    (
                        "and",
                        pa.lt(pb).and(pa.le(pb)).bits(),
                        sa.lt(sb).and(sa.le(sb)).bits(),
                    ),
                    (
                        "or",
                        pa.lt(pb).or(pb.le(pa)).bits(),
                        sa.lt(sb).or(sb.le(sa)).bits(),
                    ),
                ];
                for (op, p, s) in masks {
                    assert_eq!(p, s, "{op} for {case}");
                }
            }
        }
    }

    #[test]
    fn quads_scored_in_pairs_are_scored_as_alone() {
        let mut rng = Rng::new(31);
        let mut common = [0usize; 2];
        for i in 0..20_000 {
            let (mut ring, mut p) =
                random_ring(&mut rng, 2 + i % 7, [0.05, 0.3, 1.0][i % 3], false);
            if i % 5 == 0 {
                // A node almost on the line through its first neighbours, where the
                // floating-point sign of a corner is in doubt and the exact test decides.
                let [a, _, c] = ring.quad(0);
                let t = 0.5 + 0.4 * rng.range(-1.0, 1.0);
                p = a + (c - a) * t + (c - a).perp() * (1e-17 * rng.range(-1.0, 1.0));
            }
            if i % 7 == 0 {
                // Stretched and degenerate quads: a neighbour far away or on the node.
                let [a, b, c] = ring.quad(1);
                ring.len = 1;
                ring.forced = u32::from(is_forced(ring.bad_b[0]));
                let far = if i % 2 == 0 { a * 30.0 } else { p };
                ring.push(far, b, c);
            }
            for k in 0..ring.len {
                let check = |pair: [QuadPart; 2], exact: &str| {
                    for (lane, q) in pair.iter().enumerate().take(ring.len - k) {
                        let alone = if exact == "exact" {
                            ring.quad_part::<true, false>(p, k + lane)
                        } else {
                            ring.quad_part::<false, false>(p, k + lane)
                        };
                        assert_eq!(part_bits(q), part_bits(&alone), "ring {i} quad {k} {exact}");
                    }
                };
                check(ring.parts::<true, false>(p, k), "exact");
                check(ring.parts::<false, false>(p, k), "float");
                // The captured corners are those of the quad scored alone.
                ring.parts::<true, true>(p, k);
                let paired: Vec<_> = (k..ring.len.min(k + 2))
                    .map(|j| ring.scored[j].get())
                    .collect();
                for (j, got) in (k..).zip(paired) {
                    ring.quad_part::<true, true>(p, j);
                    let want = ring.scored[j].get();
                    assert_eq!(
                        (got.0.map(f64::to_bits), got.1),
                        (want.0.map(f64::to_bits), want.1),
                        "ring {i} quad {j}"
                    );
                }
            }
            let s = ring.score_with::<true>(p);
            common[usize::from(s.invalid == 0)] += 1;
        }
        // Both folded and valid rings occur.
        assert!(common[0] > 1000 && common[1] > 1000, "{common:?}");
    }

    #[test]
    fn a_trial_is_dropped_early_only_when_it_cannot_win() {
        let mut rng = Rng::new(77);
        let guards = [
            Guard {
                cap: badness_of_qeas(0.4),
                minmax: false,
            },
            Guard {
                cap: badness_of_qeas(0.4),
                minmax: true,
            },
        ];
        let (mut dropped, mut kept) = (0, 0);
        for i in 0..20_000 {
            let (ring, p) = random_ring(&mut rng, 3 + i % 5, [0.1, 0.4][i % 2], false);
            let q = Point::new(
                p.x + 0.2 * rng.range(-1.0, 1.0),
                p.y + 0.2 * rng.range(-1.0, 1.0),
            );
            let best = ring.score_with::<false>(p);
            let full = ring.score_with::<false>(q);
            let mut check = |obj: &dyn Fn(&Score, &Score) -> bool, early: Option<Score>| match early
            {
                None => {
                    dropped += 1;
                    assert!(!obj(&full, &best), "ring {i}: dropped a winner");
                }
                Some(s) => {
                    kept += 1;
                    assert_eq!(s, full);
                }
            };
            check(
                &|a, b| MinMax.better(a, b),
                ring.score_until::<false, false, true>(q, Some(best.worst_at), |part| {
                    MinMax.hopeless(part, &best)
                }),
            );
            for g in guards {
                check(
                    &|a, b| g.better(a, b),
                    ring.score_until::<false, false, true>(q, Some(best.worst_at), |part| {
                        g.hopeless(part, &best)
                    }),
                );
            }
        }
        // Both outcomes occur often: the test exercises the early exit.
        assert!(dropped > 5000 && kept > 5000, "{dropped} {kept}");
    }

    /// The pattern search as first written: every direction of every iteration scored in
    /// full, no trial skipped, no early exit.
    fn reference_search<const EXACT: bool>(
        ring: &Ring,
        p: Point,
        iterations: usize,
        first_step: f64,
        last_step: f64,
        better: &dyn Fn(&Score, &Score) -> bool,
    ) -> Option<Point> {
        let mut best = ring.score_with::<EXACT>(p);
        let mut x = p;
        let target = ring.laplace_target(p, LaplaceKind::Plain);
        if target.is_finite() {
            let s = ring.score_with::<EXACT>(target);
            if better(&s, &best) {
                (best, x) = (s, target);
            }
        }
        let h0 = first_step * ring.mean_edge(p);
        let first = ring.quad(0)[0];
        let (fx, fy) = (first.x - p.x, first.y - p.y);
        let len = fx.hypot(fy);
        let (ux, uy) = (fx / len, fy / len);
        const D: f64 = std::f64::consts::FRAC_1_SQRT_2;
        let dirs = [
            (ux, uy),
            (-uy, ux),
            (-ux, -uy),
            (uy, -ux),
            (D * (ux - uy), D * (uy + ux)),
            (D * (-uy - ux), D * (ux - uy)),
            (D * (uy - ux), D * (-ux - uy)),
            (D * (ux + uy), D * (uy - ux)),
        ];
        let mut h = h0;
        for _ in 0..iterations {
            let mut improved = false;
            for (dx, dy) in dirs {
                let y = Point::new(x.x + dx * h, x.y + dy * h);
                let s = ring.score_with::<EXACT>(y);
                if better(&s, &best) {
                    (best, x) = (s, y);
                    improved = true;
                }
            }
            if !improved {
                h *= 0.5;
                if h < h0 * last_step {
                    break;
                }
            }
        }
        accept_exact(ring, p, x)
    }

    #[test]
    fn search_finds_what_the_plain_pattern_search_finds() {
        let mut rng = Rng::new(4242);
        let guard = Guard {
            cap: badness_of_qeas(0.4),
            minmax: false,
        };
        let polish = Guard {
            minmax: true,
            ..guard
        };
        let mut moved = 0;
        for i in 0..3_000 {
            let (ring, p) = random_ring(&mut rng, 3 + i % 5, [0.05, 0.2, 0.5][i % 3], false);
            let same = |got: Option<Point>, want: Option<Point>| {
                assert_eq!(
                    got.map(|q| (q.x.to_bits(), q.y.to_bits())),
                    want.map(|q| (q.x.to_bits(), q.y.to_bits())),
                    "ring {i}"
                );
                usize::from(got.is_some())
            };
            let kind = LaplaceKind::Plain;
            let (exact, float) = (ring.score_with::<true>(p), ring.score_with::<false>(p));
            moved += same(
                search::<true>(&ring, p, exact, kind, 30, 0.25, 1e-2, &MinMax),
                reference_search::<true>(&ring, p, 30, 0.25, 1e-2, &|a, b| MinMax.better(a, b)),
            );
            moved += same(
                search::<false>(&ring, p, float, kind, 12, 0.08, 0.25, &guard),
                reference_search::<false>(&ring, p, 12, 0.08, 0.25, &|a, b| guard.better(a, b)),
            );
            moved += same(
                search::<false>(&ring, p, float, kind, 15, 0.08, 0.125, &polish),
                reference_search::<false>(&ring, p, 15, 0.08, 0.125, &|a, b| polish.better(a, b)),
            );
        }
        // Most searches move the node: the comparison covers long searches, not only
        // immediate stops.
        assert!(moved > 5_000, "{moved}");
    }

    #[test]
    fn turned_bits_number_the_corners_from_the_node() {
        // Bit i of a ring quad's bits is the quad's corner k + i.
        for k in 0..4 {
            for bits in 0..16u8 {
                for i in 0..4 {
                    assert_eq!(
                        turn(bits, k) >> ((k + i) & 3) & 1,
                        bits >> i & 1,
                        "k {k} bits {bits:04b}"
                    );
                }
            }
        }
    }

    /// A movable node of `w`, at random.
    fn random_movable(w: &Work, rng: &mut Rng) -> usize {
        loop {
            let v = (rng.range(-1.0, 1.0).abs() * w.pos.len() as f64) as usize % w.pos.len();
            if w.movable[v] {
                return v;
            }
        }
    }

    #[test]
    fn the_corner_cache_scores_every_ring_as_the_ring_itself_does() {
        let (mut mesh, _, _) = grid(8, 8);
        let mut rng = Rng::new(5);
        jiggle(&mut mesh, &mut rng, 0.3);
        let mut w = Work::new(&mesh);
        let mut ring = Ring::new();
        let mut invalid_seen = 0;
        for round in 0..400 {
            // Moves of both kinds, some of them folding quads: the cache must follow each.
            let v = random_movable(&w, &mut rng);
            let p = w.pos[v];
            let q = Point::new(
                p.x + 0.6 * rng.range(-1.0, 1.0),
                p.y + 0.6 * rng.range(-1.0, 1.0),
            );
            if round % 2 == 0 {
                assert!(w.gather::<true, true>(v, &mut ring).is_some());
                ring.score_until::<true, true, true>(q, None, |_| false);
                w.set_pos_scored(v, q, &ring);
            } else {
                w.set_pos(v, q);
            }
            for u in 0..w.pos.len() {
                if !w.movable[u] {
                    continue;
                }
                let float = w.gather::<false, true>(u, &mut ring).unwrap();
                let exact = w.gather::<true, true>(u, &mut ring).unwrap();
                assert_eq!(
                    bits(&exact),
                    bits(&ring.score_with::<true>(w.pos[u])),
                    "{round}"
                );
                assert_eq!(
                    bits(&float),
                    bits(&ring.score_with::<false>(w.pos[u])),
                    "{round}"
                );
                invalid_seen += usize::from(exact.invalid > 0);
            }
            for q in 0..w.quads.len() {
                let want = quad_badness(w.quad_points(q));
                let got = w.quad_state(q);
                assert_eq!(
                    (got.0.to_bits(), got.1),
                    (want.0.to_bits(), want.1),
                    "{round}"
                );
            }
        }
        assert!(invalid_seen > 1000, "{invalid_seen}");
    }

    #[test]
    fn the_cached_exact_check_accepts_what_accept_exact_accepts() {
        let (mut mesh, _, _) = grid(10, 10);
        let mut rng = Rng::new(17);
        jiggle(&mut mesh, &mut rng, 0.45);
        let mut w = Work::new(&mesh);
        let mut ring = Ring::new();
        let (mut accepted, mut refused) = (0, 0);
        for round in 0..3_000 {
            let v = random_movable(&w, &mut rng);
            let p = w.pos[v];
            let invalid = w.invalid_around(v);
            assert!(w.gather::<false, true>(v, &mut ring).is_some());
            assert_eq!(invalid, ring.invalid_at(p), "{round}");
            let x = Point::new(
                p.x + 0.5 * rng.range(-1.0, 1.0),
                p.y + 0.5 * rng.range(-1.0, 1.0),
            );
            let got = ring.accept_scored(p, x, invalid);
            assert_eq!(got, accept_exact(&ring, p, x), "{round}");
            match got {
                Some(x) => {
                    // The move keeps the exact score's corners: those a recomputation gives.
                    w.set_pos_scored(v, x, &ring);
                    for i in w.start[v] as usize..w.start[v + 1] as usize {
                        let q = (w.inc[i] >> 2) as usize;
                        let want = quad_badness(w.quad_points(q));
                        let got = w.quad_state(q);
                        assert_eq!((got.0.to_bits(), got.1), (want.0.to_bits(), want.1));
                    }
                    accepted += 1;
                }
                None => refused += 1,
            }
        }
        assert!(accepted > 300 && refused > 300, "{accepted} {refused}");
    }

    #[test]
    fn the_quad_cache_tells_which_rings_the_guarded_search_leaves_alone() {
        let (mut mesh, _, _) = grid(12, 12);
        let mut rng = Rng::new(99);
        let (mut alone, mut searched) = (0, 0);
        for amp in [0.02, 0.08, 0.2, 0.6] {
            jiggle(&mut mesh, &mut rng, amp);
            let mut w = Work::new(&mesh);
            let mut ring = Ring::new();
            for v in 0..w.pos.len() {
                if !w.movable[v] {
                    continue;
                }
                assert!(w.gather::<true, true>(v, &mut ring).is_some());
                let s = ring.score(w.pos[v]);
                let left_alone = s.invalid == 0 && s.nbad == 0;
                assert_eq!(
                    w.all_in_best_bin(v),
                    left_alone,
                    "node {v}, amplitude {amp}"
                );
                alone += usize::from(left_alone);
                searched += usize::from(!left_alone);
            }
        }
        assert!(alone > 50 && searched > 50, "{alone} {searched}");
    }

    #[test]
    fn perturbed_grid_smooths_back_to_squares() {
        let (mut mesh, domain, _) = grid(10, 10);
        let mut rng = Rng::new(7);
        jiggle(&mut mesh, &mut rng, 0.3);
        let before = report(&mesh);
        assert_eq!(before.invalid_elements, 0);
        assert!(before.max_qeas > 0.3, "{before}");
        let boundary: Vec<Point> = (0..mesh.n_fixed() as u32)
            .map(|i| mesh.pos(NodeId(i)))
            .collect();
        let stats = smooth(&mut mesh, &SmoothOptions::default());
        let after = report(&mesh);
        assert!(after.max_qeas < 0.02, "{after}\n{stats:?}");
        assert_eq!(after.percent_in_bin(0), 100.0);
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
        // Boundary nodes untouched, bit for bit.
        for (i, p) in boundary.iter().enumerate() {
            assert_eq!(mesh.pos(NodeId(i as u32)), *p);
        }
        // Nodes are back near their grid positions.
        for n in mesh.live_nodes().filter(|&n| !mesh.is_fixed(n)) {
            let p = mesh.pos(n);
            assert!(
                (p.x - p.x.round()).abs() < 0.05 && (p.y - p.y.round()).abs() < 0.05,
                "{p:?}"
            );
        }
    }

    #[test]
    fn every_laplace_kind_restores_a_perturbed_grid() {
        for kind in [
            LaplaceKind::Plain,
            LaplaceKind::LengthWeighted,
            LaplaceKind::Isoparametric,
            LaplaceKind::AngleBased,
            LaplaceKind::Blend,
        ] {
            let (mut mesh, domain, _) = grid(8, 8);
            let mut rng = Rng::new(11);
            jiggle(&mut mesh, &mut rng, 0.25);
            let opts = SmoothOptions {
                laplace: kind,
                ..SmoothOptions::default()
            };
            smooth(&mut mesh, &opts);
            let r = report(&mesh);
            // Every kind gets all quads back into Table 1's best bin.
            assert!(r.max_qeas <= 0.1 + 1e-9, "{kind:?}: {r}");
            let qm = mesh.compact();
            assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
        }
    }

    #[test]
    fn folded_node_is_untangled() {
        let (mut mesh, domain, id) = grid(6, 6);
        // Fold node (3,3) over its neighbour (4,3): the two quads on its right invert.
        mesh.set_pos(id[3][3], Point::new(4.6, 3.3));
        let before = report(&mesh);
        assert_eq!(before.invalid_elements, 2, "{before}");
        let stats = smooth(&mut mesh, &SmoothOptions::default());
        assert_eq!(
            (stats.invalid_before, stats.invalid_after),
            (before.invalid_elements, 0)
        );
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
        assert!(report(&mesh).max_qeas < 0.05);
    }

    /// A crumpled 3x3 block of nodes (grid points 4..7 both ways): each moved by up to 1.2
    /// cells.
    fn crumple(mesh: &mut Mesh, id: &[Vec<NodeId>]) {
        let mut rng = Rng::new(99);
        for i in 4..7 {
            for j in 4..7 {
                let p = mesh.pos(id[i][j]);
                mesh.set_pos(
                    id[i][j],
                    Point::new(
                        p.x + 1.2 * rng.range(-1.0, 1.0),
                        p.y + 1.2 * rng.range(-1.0, 1.0),
                    ),
                );
            }
        }
    }

    #[test]
    fn several_folds_and_a_crumpled_patch_are_untangled() {
        let (mut mesh, domain, id) = grid(12, 12);
        crumple(&mut mesh, &id);
        mesh.set_pos(id[9][2], Point::new(10.5, 1.2));
        assert!(report(&mesh).invalid_elements > 3);
        smooth(&mut mesh, &SmoothOptions::default());
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
    }

    #[test]
    fn a_crumpled_patch_is_untangled_locally_or_left_as_it_was() {
        // The crumpled block of the test above, as the paver's lenient closures leave it: the
        // seeds are its invalid quads, which need their neighbours moved too.
        let (mut mesh, _, id) = grid(12, 12);
        crumple(&mut mesh, &id);
        let convex = |mesh: &Mesh, q: crate::mesh::QuadId| {
            crate::geom::is_strictly_convex(&mesh.quad_points(q))
        };
        let seeds: Vec<_> = mesh.live_quads().filter(|&q| !convex(&mesh, q)).collect();
        assert!(seeds.len() > 3);
        // With the block held, a seed with all four corners in it cannot be fixed: nothing
        // moves.
        let held = |n: NodeId| (4..7).any(|i| (4..7).any(|j| id[i][j] == n));
        assert!(seeds.iter().any(|&q| mesh.quad(q).iter().all(|&n| held(n))));
        let crumpled: Vec<Point> = mesh.live_nodes().map(|n| mesh.pos(n)).collect();
        assert!(!untangle_near(&mut mesh, &seeds, held));
        let now: Vec<Point> = mesh.live_nodes().map(|n| mesh.pos(n)).collect();
        assert_eq!(now, crumpled);
        assert!(untangle_near(&mut mesh, &seeds, |_| false));
        assert!(mesh.live_quads().all(|q| convex(&mesh, q)));
        // Only nodes near the seeds moved: the far corner of the grid is where it was.
        assert_eq!(mesh.pos(id[10][10]), Point::new(10.0, 10.0));
    }

    #[test]
    fn smoothing_never_inverts_and_is_idempotent() {
        // A trapezoidal domain with a strongly graded grid: Laplacian alone would pull the
        // thin first row inside out; the constrained smoother must keep every quad valid.
        let (mut mesh, _, _) = grid(8, 8);
        // Rows get thinner towards the bottom (first row 1/64 of the last), the domain widens
        // fourfold towards the top.
        let map = |p: Point| {
            let t = p.y / 8.0;
            Point::new((p.x - 4.0) * (1.0 + 3.0 * t) + 4.0, 8.0 * t.powi(3))
        };
        // Rebuild with mapped coordinates: boundary loop from the mapped grid.
        let mut pts = Vec::new();
        for k in 0..mesh.n_fixed() as u32 {
            pts.push(map(mesh.pos(NodeId(k))));
        }
        let domain = crate::domain::Domain::from_loops("graded", vec![pts]);
        let mut m2 = Mesh::from_domain(&domain);
        let mut map_id = vec![NodeId(0); mesh.node_slots()];
        for n in mesh.live_nodes() {
            map_id[n.idx()] = if mesh.is_fixed(n) {
                n
            } else {
                m2.add_node(map(mesh.pos(n)))
            };
        }
        for q in mesh.live_quads() {
            m2.add_quad(mesh.quad(q).map(|n| map_id[n.idx()]));
        }
        mesh = m2;
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
        smooth(&mut mesh, &SmoothOptions::default());
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
        let first = report(&mesh);
        assert_eq!(first.invalid_elements, 0);
        // Again: the worst quad can only get worse up to the free threshold.
        let stats = smooth(&mut mesh, &SmoothOptions::default());
        let second = report(&mesh);
        assert!(
            second.max_qeas <= first.max_qeas.max(0.1) + 1e-9,
            "{first}\n{second}"
        );
        assert!(stats.sweeps <= SmoothOptions::default().max_sweeps);
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
    }

    #[test]
    fn smooth_nodes_moves_only_the_given_nodes() {
        let (mut mesh, domain, id) = grid(6, 6);
        mesh.set_pos(id[2][2], Point::new(2.4, 2.35));
        mesh.set_pos(id[4][4], Point::new(4.3, 3.8));
        let before = mesh.pos(id[4][4]);
        let moves = smooth_nodes(&mut mesh, &[id[2][2], NodeId(0)], 10);
        assert!(moves > 0);
        assert!(mesh.pos(id[2][2]).dist(Point::new(2.0, 2.0)) < 0.01);
        assert_eq!(mesh.pos(id[4][4]), before);
        assert_eq!(mesh.pos(NodeId(0)), Point::new(0.0, 0.0));
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
    }

    /// A 3x3 block of nodes mirrored left to right inside a grid: the block's quads are all
    /// inside out and every node's neighbours are displaced with it, the kind of fold the
    /// patch reset is for.
    fn mirrored_block() -> (Mesh, crate::Domain) {
        let (mut mesh, domain, id) = grid(9, 9);
        for i in 3..=5 {
            for j in 3..=5 {
                let p = mesh.pos(id[i][j]);
                mesh.set_pos(id[i][j], Point::new(8.0 - p.x, p.y));
            }
        }
        (mesh, domain)
    }

    #[test]
    fn a_mirrored_patch_is_reset_and_untangled() {
        let (mesh, domain) = mirrored_block();
        assert!(report(&mesh).invalid_elements >= 6);
        // The patch reset alone repairs it.
        let mut w = Work::new(&mesh);
        let mut ring = Ring::new();
        let mut stats = SmoothStats::default();
        w.untangle_patches(2, &SmoothOptions::default(), &mut ring, &mut stats);
        assert!(stats.patches >= 1, "{stats:?}");
        assert!(w.invalid_quads().is_empty());
        // And the whole smoother ends valid and near the grid.
        let mut mesh = mesh;
        let stats = smooth(&mut mesh, &SmoothOptions::default());
        assert_eq!(stats.invalid_after, 0, "{stats:?}");
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
        assert!(report(&mesh).max_qeas < 0.1);
    }

    #[test]
    fn untangle_leaves_a_valid_mesh_alone_and_repairs_a_fold() {
        let (mut mesh, domain, id) = grid(6, 6);
        let before: Vec<Point> = mesh.live_nodes().map(|n| mesh.pos(n)).collect();
        assert_eq!(untangle(&mut mesh), 0);
        assert_eq!(
            mesh.live_nodes().map(|n| mesh.pos(n)).collect::<Vec<_>>(),
            before
        );
        mesh.set_pos(id[3][3], Point::new(4.6, 3.3));
        assert_eq!(untangle(&mut mesh), 0);
        let qm = mesh.compact();
        assert_eq!(check_mesh(&qm.points, &qm.quads, Some(&domain)), Ok(()));
    }

    /// On real paved meshes (after the clean-up, so valid): the final smoothing never
    /// loses a best-bin quad (QEAS < 0.1) and never raises the worst QEAS above
    /// max(before, cap) (the unguarded Laplacian this replaced took three_circles' raw paving
    /// from 90 % to 79 % best-bin quads).
    #[test]
    fn smoothing_a_paved_mesh_keeps_its_best_bin_quads() {
        for name in ["pit", "three_circles"] {
            let d = crate::testing::shared_domain(name);
            let mut mesh = match crate::pave::pave(&d, &crate::MeshOptions::default()) {
                Ok(m) => m,
                // The paver's failures are its own tests' business.
                Err(e) => {
                    eprintln!("{name}: paving failed, not tested: {e}");
                    continue;
                }
            };
            crate::cleanup::cleanup(&mut mesh);
            let before = report(&mesh);
            if before.invalid_elements > 0 {
                eprintln!("{name}: clean-up left invalid quads, not tested");
                continue;
            }
            let opts = SmoothOptions::default();
            smooth(&mut mesh, &opts);
            let after = report(&mesh);
            let qm = mesh.compact();
            assert_eq!(
                check_mesh(&qm.points, &qm.quads, Some(&d)),
                Ok(()),
                "{name}"
            );
            assert!(
                after.qeas_histogram[0].count >= before.qeas_histogram[0].count,
                "{name}: best bin {} -> {}",
                before.qeas_histogram[0].count,
                after.qeas_histogram[0].count
            );
            assert!(
                after.max_qeas <= before.max_qeas.max(opts.cap_qeas) + 1e-6,
                "{name}: max QEAS {} -> {}",
                before.max_qeas,
                after.max_qeas
            );
        }
    }
}
