//! Collapse tiny quads: a quad whose shorter diagonal is far below the size of the quads
//! around it (the paver leaves some where fronts of very different density met) is removed
//! by merging the ends of a diagonal ([`collapse::apply`]; an interior node merges onto a
//! boundary node, which stays put). The smoother does not always open such a quad: in the
//! test's patch, cut from a random domain, it leaves an edge of 0.08 among edges of 1 to 2.
//!
//! The collapse trades valence for size (the merged node has more quads), so it is judged
//! differently from the valence operations: against the status quo after the same local
//! smoothing (a tiny quad that smoothing opens is left to the smoother), and kept only when
//! the neighbourhood's worst element is no worse than that, not merely below
//! [`CleanupOptions::max_qeas`](super::CleanupOptions::max_qeas). [`super::cleanup`] tries it
//! last, when the valence operations found nothing: they often remove a tiny quad better.

use super::{collapse, quad_live, Ctx, Op, Txn};
use crate::mesh::{Mesh, NodeId, QuadId};

/// A quad is tiny when its shorter diagonal is below the mean edge length of the quads
/// around it divided by this. A square among equal squares has a ratio of √2; a 3-3 diamond
/// (the valence collapse's) is around 1.5.
const TINY_RATIO: f64 = 4.0;

pub(crate) fn run(mesh: &mut Mesh, ctx: &mut Ctx) -> usize {
    let mut done = 0;
    // The longest edge around a quad's corners nearly always shows that it is not tiny,
    // without the mean of the edges around it.
    let longest = longest_edges(mesh);
    let cands = ctx.work(mesh, Op::Tiny, true, |mesh, q| {
        let q = QuadId(q);
        mesh.quad_alive(q) && may_be_tiny(mesh, q, &longest) && tiny(mesh, q)
    });
    for q in cands {
        if !quad_live(mesh, q) {
            continue;
        }
        if ctx.must_try(mesh, Op::Tiny, true, q) && try_quad(mesh, ctx, QuadId(q)) {
            done += 1;
        }
    }
    ctx.stats.tiny += done;
    done
}

/// The lengths of quad `o`'s edges, from its first corner on.
fn edge_lengths(mesh: &Mesh, o: QuadId) -> [f64; 4] {
    let p = mesh.quad_points(o);
    std::array::from_fn(|i| (p[(i + 1) % 4] - p[i]).norm())
}

/// For each node, the square of the longest edge of its quads.
fn longest_edges(mesh: &Mesh) -> Vec<f64> {
    let mut longest = vec![0.0f64; mesh.node_slots()];
    for q in mesh.live_quads() {
        let p = mesh.quad_points(q);
        let l2 = (0..4)
            .map(|i| {
                let d = p[(i + 1) % 4] - p[i];
                d.dot(d)
            })
            .fold(0.0, f64::max);
        for n in mesh.quad(q) {
            longest[n.idx()] = longest[n.idx()].max(l2);
        }
    }
    longest
}

/// False only if quad `q` is surely not [`tiny`]: the mean edge length around it is at most
/// the longest edge around its corners (`longest`, squared, from [`longest_edges`]); the
/// margin covers the rounding of the mean. Neither side is NaN (`f64::min` and `f64::max`
/// skip them), and a quad whose diagonals are both NaN is not tiny either way.
fn may_be_tiny(mesh: &Mesh, q: QuadId, longest: &[f64]) -> bool {
    let short2 = shorter_diagonal2(mesh, q);
    let bound2 = mesh
        .quad(q)
        .iter()
        .map(|n| longest[n.idx()])
        .fold(0.0, f64::max);
    short2 * TINY_RATIO * TINY_RATIO < bound2 * (1.0 + 1e-9)
}

/// The square of quad `q`'s shorter diagonal (infinite if both are NaN).
fn shorter_diagonal2(mesh: &Mesh, q: QuadId) -> f64 {
    let p = mesh.quad_points(q);
    [p[2] - p[0], p[3] - p[1]]
        .map(|d| d.dot(d))
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}

/// Whether quad `q` is tiny.
fn tiny(mesh: &Mesh, q: QuadId) -> bool {
    let short2 = shorter_diagonal2(mesh, q);
    let (mut sum, mut count) = (0.0, 0usize);
    for n in mesh.quad(q) {
        for &o in mesh.quads_of(n) {
            if o == q {
                continue;
            }
            for l in edge_lengths(mesh, o) {
                sum += l;
            }
            count += 4;
        }
    }
    count > 0 && {
        let size = sum / count as f64;
        short2 * TINY_RATIO * TINY_RATIO < size * size
    }
}

/// Change of the valence deviation if quad `q` is collapsed along its diagonal `k`–`k+2`;
/// `None` if both ends are boundary nodes or an end of the other diagonal would be left with
/// too few quads (a doublet or an empty boundary corner, which the judge refuses anyway).
fn gain(mesh: &Mesh, ctx: &Ctx, q: QuadId, k: usize) -> Option<i64> {
    let v = mesh.quad(q);
    let (a, b, c, d) = (v[k], v[(k + 1) % 4], v[(k + 2) % 4], v[(k + 3) % 4]);
    if mesh.is_fixed(a) && mesh.is_fixed(c) {
        return None;
    }
    let keeps = |n: NodeId| mesh.quads_of(n).len() > if mesh.is_fixed(n) { 1 } else { 3 };
    if !keeps(b) || !keeps(d) {
        return None;
    }
    let (qa, qc) = (mesh.quads_of(a).len(), mesh.quads_of(c).len());
    let kept = if mesh.is_fixed(c) { c } else { a };
    let merged = ctx.dev(mesh, kept, qa + qc - 2);
    Some(
        merged - ctx.dev(mesh, a, qa) - ctx.dev(mesh, c, qc)
            + ctx.dev_change(mesh, b, -1)
            + ctx.dev_change(mesh, d, -1),
    )
}

/// Collapse tiny quad `q` along the first diagonal whose collapse the judge accepts, the one
/// that raises the valence deviation less first. The collapse is judged against the status
/// quo smoothed the same way: a tiny quad that smoothing opens is left to the smoother.
fn try_quad(mesh: &mut Mesh, ctx: &mut Ctx, q: QuadId) -> bool {
    if !tiny(mesh, q) {
        return false;
    }
    let mut order: Vec<(i64, usize)> = (0..2)
        .filter_map(|k| gain(mesh, ctx, q, k).map(|g| (g, k)))
        .collect();
    if order.is_empty() {
        return false;
    }
    order.sort_unstable();
    let v = mesh.quad(q);
    let mut txn = Txn::begin(mesh, ctx, &v).no_worse();
    txn.smooth_first(mesh, ctx, &v);
    if !tiny(mesh, q) {
        txn.abort(mesh);
        return false;
    }
    let mark = txn.mark();
    for (_, k) in order {
        if let Some(seeds) = collapse::apply(mesh, &mut txn, q, k) {
            if txn.smooth_and_judge(mesh, ctx, &seeds) {
                txn.commit(mesh, ctx);
                return true;
            }
            ctx.stats.refused += 1;
        }
        txn.rollback_to(mesh, mark);
    }
    txn.abort(mesh);
    false
}

#[cfg(test)]
mod tests {
    use super::super::cleanup;
    use super::super::tests::{assert_valid, build, paved};
    use super::*;
    use crate::quality::report;
    use crate::smooth::{smooth, SmoothOptions};

    /// Worst aspect ratio and shortest edge of a mesh.
    fn worst(mesh: &Mesh) -> (f64, f64) {
        let m = mesh.compact();
        let r = report(&m.points, &m.quads);
        let shortest = mesh
            .live_quads()
            .flat_map(|q| {
                let p = mesh.quad_points(q);
                (0..4).map(move |i| (p[(i + 1) % 4] - p[i]).norm())
            })
            .fold(f64::INFINITY, f64::min);
        (r.max_aspect_ratio, shortest)
    }

    #[test]
    fn the_longest_edge_bound_keeps_every_tiny_quad() {
        for (mesh, tiny_ones) in [
            (fan_patch().0, 1),
            (paved("pit"), 0),
            (paved("transition"), 2),
        ] {
            let longest = longest_edges(&mesh);
            let (mut found, mut kept) = (0, 0);
            for q in mesh.live_quads() {
                let may = may_be_tiny(&mesh, q, &longest);
                assert!(may || !tiny(&mesh, q), "{q:?} is tiny but was dismissed");
                kept += usize::from(may);
                found += usize::from(tiny(&mesh, q));
            }
            assert_eq!(found, tiny_ones);
            // The bound is what makes the scan cheap: it dismisses nearly every quad.
            assert!(
                kept * 20 < mesh.quad_count(),
                "{kept} of {} kept",
                mesh.quad_count()
            );
        }
    }

    fn tiny_count(mesh: &Mesh) -> usize {
        mesh.live_quads().filter(|&q| tiny(mesh, q)).count()
    }

    /// A patch of the clean-up of random domain 4740 (`testing::random_domain`), cut out
    /// when the tiny quad 51-52-53-54 at (206.3, 190.5), 0.07 across, sat at the hub of a
    /// fan of quads ten to twenty times larger; the patch's outer nodes are its boundary.
    fn fan_patch() -> (Mesh, crate::Domain) {
        let boundary = [
            (206.99424438274036, 195.0168524234128),
            (205.7914384897728, 193.84554607922425),
            (204.43771836252728, 192.52727770145103),
            (203.05162115468912, 190.91476870362658),
            (201.82343417294635, 189.48596374833784),
            (202.47615520270318, 189.01557599140924),
            (203.0815616438014, 188.4876183126193),
            (204.05994772894707, 188.77902791449742),
            (204.74190890302395, 188.4695916590028),
            (204.9163759295503, 189.20130883716914),
            (205.39466745595135, 188.76388338068642),
            (205.8778620779401, 188.4020893428337),
            (206.2523450085711, 188.02916028796542),
            (206.49931694913886, 187.66591135993795),
            (206.75616269037872, 187.72770714938656),
            (206.7842655383408, 187.4256408027036),
            (207.04527348683536, 187.3415177090202),
            (207.25728776981492, 187.19464550450826),
            (207.37541902380383, 187.66719008247196),
            (207.74111003579463, 187.48089489129686),
            (208.0184780993493, 188.15614544948755),
            (208.44778021403624, 187.58356025192526),
            (208.9782979733924, 188.07855624326646),
            (209.17386631440715, 187.36585238741128),
            (209.56709433917933, 187.65541565415833),
            (209.98993270760602, 187.9767600696868),
            (209.83538459054287, 188.79404364846243),
            (211.0162251830921, 189.20122373357344),
            (210.13612584845163, 190.66699100491317),
            (211.46631301621977, 191.83379826359464),
            (209.65994182610564, 192.799334913466),
            (208.192924400719, 194.01372223268993),
        ];
        let interior = [
            (207.31478622887315, 193.13760025069345),
            (208.71371325636426, 191.96415970230873),
            (204.0497642466847, 189.65447617633822),
            (209.1583475673476, 189.87949068198736),
            (207.0584334801436, 187.73446998772278),
            (208.51316249845132, 188.94888313437932),
            (209.38885025068382, 188.4545926838352),
            (206.09776874724645, 188.71261316458254),
            (205.73816018042243, 189.1133021480336),
            (206.3031565821226, 189.12889831100614),
            (206.70445585082896, 189.8209506059191),
            (206.55236658211095, 189.8242578632741),
            (206.11874059648542, 189.3679488402208),
            (205.38136014486267, 189.51034940905532),
            (205.85472805563973, 189.82184308649335),
            (206.3442270483279, 189.80513765804568),
            (206.1911386060435, 190.22433885346246),
            (206.08237341122648, 190.22773997368512),
            (206.4491267852344, 191.4741968178434),
            (206.32056197965807, 190.6036469185706),
            (206.33137468507869, 190.5398428560029),
            (206.37437928692324, 190.51398452832026),
            (206.4353296398182, 190.52452425251877),
            (207.36220855096894, 190.84948605584),
            (209.01494366345838, 189.64388143339139),
            (206.51857768776546, 192.11369872431288),
            (205.2896199525735, 190.64960050416838),
            (207.85125405574033, 191.21658055575577),
            (207.36684741038582, 189.6053831714543),
            (206.0280568439045, 189.9209115422984),
            (205.8777344023986, 190.28830466825477),
            (207.4620383048477, 188.43113195956516),
            (206.43529487493996, 188.31141084950798),
            (206.85241987117956, 188.77685861679763),
        ];
        let quads = [
            [0, 1, 32, 31],
            [1, 2, 57, 32],
            [31, 32, 33, 30],
            [32, 57, 59, 33],
            [58, 2, 3, 34],
            [30, 33, 28, 29],
            [33, 59, 35, 28],
            [4, 5, 34, 3],
            [28, 35, 26, 27],
            [19, 20, 63, 18],
            [16, 17, 18, 36],
            [20, 21, 22, 37],
            [15, 16, 36, 14],
            [36, 18, 63, 65],
            [37, 22, 38, 56],
            [38, 22, 23, 24],
            [35, 56, 38, 26],
            [36, 65, 64, 14],
            [13, 14, 64, 12],
            [11, 12, 64, 39],
            [11, 39, 40, 10],
            [39, 64, 65, 41],
            [65, 63, 60, 42],
            [41, 65, 42, 43],
            [39, 41, 44, 40],
            [10, 40, 45, 9],
            [38, 24, 25, 26],
            [7, 8, 9, 34],
            [34, 9, 45, 58],
            [40, 44, 46, 45],
            [44, 41, 43, 47],
            [44, 47, 61, 46],
            [47, 48, 49, 61],
            [45, 46, 62, 58],
            [58, 62, 51, 50],
            [62, 49, 52, 51],
            [49, 48, 53, 52],
            [42, 60, 55, 54],
            [59, 57, 50, 55],
            [5, 6, 7, 34],
            [55, 50, 51, 54],
            [54, 51, 52, 53],
            [50, 57, 2, 58],
            [46, 61, 49, 62],
            [43, 42, 54, 53],
            [53, 48, 47, 43],
            [56, 35, 59, 55],
            [60, 63, 20, 37],
            [37, 56, 55, 60],
        ];
        build(&boundary, &interior, &quads)
    }

    #[test]
    fn a_tiny_quad_at_the_hub_of_a_fan_is_collapsed() {
        let (mesh, domain) = fan_patch();
        assert_valid(&mesh, &domain);
        assert_eq!(tiny_count(&mesh), 1);
        // Smoothing alone cannot open it: it keeps an edge below 0.1 and an aspect ratio
        // near 10 (measured 0.082 and 9.2).
        let mut alone = mesh.clone();
        smooth(&mut alone, &SmoothOptions::default());
        let (alone_aspect, alone_edge) = worst(&alone);
        assert!(
            alone_edge < 0.1 && alone_aspect > 8.0,
            "{:?}",
            worst(&alone)
        );
        // No valence operation applies here: the clean-up collapses it (the merged node then
        // gets split, which leaves the valences as they were).
        let mut cleaned = mesh.clone();
        let stats = cleanup(&mut cleaned);
        assert!(stats.tiny >= 1, "{stats:?}");
        assert_eq!(tiny_count(&cleaned), 0);
        assert_valid(&cleaned, &domain);
        for n in 0..mesh.n_fixed() as u32 {
            assert_eq!(cleaned.pos(NodeId(n)), mesh.pos(NodeId(n)));
        }
        smooth(&mut cleaned, &SmoothOptions::default());
        assert_valid(&cleaned, &domain);
        let (aspect, edge) = worst(&cleaned);
        // Measured: aspect 3.97, shortest edge 0.26.
        assert!(
            aspect < 5.0 && edge > 2.0 * alone_edge,
            "{:?}",
            worst(&cleaned)
        );
        let (a, b) = (report_of(&alone), report_of(&cleaned));
        assert!(b.max_qeas <= a.max_qeas, "{} -> {}", a.max_qeas, b.max_qeas);
        assert!(b.irregular_interior_nodes <= a.irregular_interior_nodes);
    }

    fn report_of(mesh: &Mesh) -> crate::quality::QualityReport {
        let m = mesh.compact();
        report(&m.points, &m.quads)
    }

    /// A square domain [-1, 1]² whose 12 boundary nodes (corners and two per side) are joined
    /// to a tiny square of side `2e` at the centre:
    ///
    /// ```text
    ///   +-----+-----+-----+
    ///   |     \     /     |      nine quads: the tiny square, four clipped
    ///   |      \   /      |      triangles across its edges and four corner
    ///   +-------[]--------+      quads; every interior node has four quads
    ///   |      /   \      |
    ///   +-----+-----+-----+
    /// ```
    fn wheel(e: f64) -> (Mesh, crate::Domain) {
        let a = 0.4;
        let boundary = [
            (-1.0, -1.0),
            (-a, -1.0),
            (a, -1.0),
            (1.0, -1.0),
            (1.0, -a),
            (1.0, a),
            (1.0, 1.0),
            (a, 1.0),
            (-a, 1.0),
            (-1.0, 1.0),
            (-1.0, a),
            (-1.0, -a),
        ];
        // t0..t3 (ids 12..15): bottom-left, bottom-right, top-right, top-left.
        let interior = [(-e, -e), (e, -e), (e, e), (-e, e)];
        let quads = [
            [12, 13, 14, 15],
            [12, 1, 2, 13],
            [13, 2, 3, 4],
            [13, 4, 5, 14],
            [14, 5, 6, 7],
            [14, 7, 8, 15],
            [15, 8, 9, 10],
            [15, 10, 11, 12],
            [12, 11, 0, 1],
        ];
        build(&boundary, &interior, &quads)
    }

    #[test]
    fn a_tiny_quad_that_smoothing_opens_is_left_to_the_smoother() {
        let (mesh, domain) = wheel(0.01);
        assert_valid(&mesh, &domain);
        assert_eq!(tiny_count(&mesh), 1);
        let mut cleaned = mesh.clone();
        let stats = cleanup(&mut cleaned);
        assert_eq!(stats.tiny, 0, "{stats:?}");
        assert_eq!(cleaned.quad_count(), 9);
        // Smoothing makes it the middle of a 3 × 3 grid.
        smooth(&mut cleaned, &SmoothOptions::default());
        assert_valid(&cleaned, &domain);
        let (aspect, edge) = worst(&cleaned);
        assert!(aspect < 2.0 && edge > 0.4, "{:?}", worst(&cleaned));
    }
}
