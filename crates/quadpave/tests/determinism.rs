//! Determinism and invariance of the whole pipeline on the shared benchmark domains.
//!
//! - Determinism: meshing the same domain three times gives the same `QuadMesh`, bit for
//!   bit, and the same MSH 4.1 text.
//! - Exact invariance: scalings by 2^-10 and 2^10 are exact in floating point, so a mesher
//!   without hidden absolute tolerances gives the same mesh scaled, bit for bit (asserted).
//!   A 90° rotation ((x, y) → (-y, x)) is exact too: the paving of the rotated domain is
//!   the rotated paving, bit for bit, and the whole pipeline keeps element count, valence
//!   and QEAS histograms (asserted).
//! - Inexact transforms (translation by (1e3, -2e3), scalings by 1e-3 and 1e3) round the
//!   coordinates, so the meshes may legitimately differ: they must mesh (asserted), and the
//!   differences are printed (`--nocapture`).
use quadpave::io::{mesh_to_string, OutputFormat};
use quadpave::{quality, Domain, MeshOptions, Point, QuadMesh};

const DOMAINS: [&str; 5] = ["pit", "three_circles", "complex", "perforated", "sliver"];

fn domain(name: &str) -> Domain {
    let p = format!(
        "{}/../../../shared/domains/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    quadpave::io::read_domain(p.as_ref()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn mesh(d: &Domain) -> QuadMesh {
    quadpave::mesh(d, &MeshOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", d.name))
}

/// Every coordinate's bits, so that -0.0 vs 0.0 or a NaN would show as a difference.
fn point_bits(m: &QuadMesh) -> Vec<(u64, u64)> {
    m.points
        .iter()
        .map(|p| (p.x.to_bits(), p.y.to_bits()))
        .collect()
}

#[test]
fn meshing_twice_gives_the_same_bits() {
    for name in DOMAINS {
        let d = domain(name);
        let first = mesh(&d);
        let text = mesh_to_string(&first, OutputFormat::Msh41);
        for run in 1..3 {
            let again = mesh(&d);
            assert_eq!(
                point_bits(&again),
                point_bits(&first),
                "{name}: run {run} moved nodes"
            );
            assert_eq!(again, first, "{name}: run {run} gave another mesh");
            assert!(
                mesh_to_string(&again, OutputFormat::Msh41) == text,
                "{name}: run {run} gave another MSH text"
            );
        }
    }
}

/// A geometric transform of a domain (orientation-preserving, so loops stay oriented).
#[derive(Clone, Copy, Debug)]
enum Transform {
    Rotate90,
    /// Rotation about the origin by this many degrees (inexact unless a multiple of 90).
    Rotate(f64),
    Scale(f64),
    Translate(f64, f64),
}

impl Transform {
    fn apply(self, p: Point) -> Point {
        match self {
            Transform::Rotate90 => Point::new(-p.y, p.x),
            Transform::Rotate(deg) => {
                let (s, c) = deg.to_radians().sin_cos();
                Point::new(c * p.x - s * p.y, s * p.x + c * p.y)
            }
            Transform::Scale(s) => Point::new(p.x * s, p.y * s),
            Transform::Translate(dx, dy) => Point::new(p.x + dx, p.y + dy),
        }
    }

    fn domain(self, d: &Domain) -> Domain {
        let mut t = d.clone();
        for l in &mut t.loops {
            for p in &mut l.points {
                *p = self.apply(*p);
            }
        }
        t
    }
}

/// What is compared between a mesh and the mesh of the transformed domain.
#[derive(Clone, Debug, PartialEq)]
struct Shape {
    elements: usize,
    valence: Vec<usize>,
    qeas: Vec<usize>,
}

fn shape(m: &QuadMesh) -> Shape {
    let r = quality::report(&m.points, &m.quads);
    Shape {
        elements: r.elements,
        valence: r.valence_histogram.clone(),
        qeas: r.qeas_histogram.iter().map(|b| b.count).collect(),
    }
}

/// Shape differences and meshing failures over all domains and transforms.
#[derive(Default)]
struct Findings {
    /// (domain, transform, original, transformed) whose shapes differ.
    differ: Vec<(String, Transform, Shape, Shape)>,
    /// "domain transform: error" of the transformed domains that did not mesh.
    failed: Vec<String>,
}

/// Mesh every domain and its transforms, printing what differs.
fn differences(transforms: &[Transform]) -> Findings {
    let mut out = Findings::default();
    for name in DOMAINS {
        let d = domain(name);
        let base = shape(&mesh(&d));
        for &t in transforms {
            let m = match quadpave::mesh(&t.domain(&d), &MeshOptions::default()) {
                Ok(m) => m,
                Err(e) => {
                    println!("{name} {t:?}: FAILED {e}");
                    out.failed.push(format!("{name} {t:?}: {e}"));
                    continue;
                }
            };
            let s = shape(&m);
            if s != base {
                println!("{name} {t:?}:\n  original    {base:?}\n  transformed {s:?}");
                out.differ.push((name.to_string(), t, base.clone(), s));
            } else {
                println!("{name} {t:?}: same element count, valence and QEAS histograms");
            }
        }
    }
    out
}

/// Nodes of `m` that are not exactly `t` applied to the same node of `base`.
fn not_mapped(m: &QuadMesh, base: &QuadMesh, t: Transform) -> usize {
    m.points
        .iter()
        .zip(&base.points)
        .filter(|(p, q)| **p != t.apply(**q))
        .count()
}

/// Scaling by a power of two changes no mantissa, so a scale-free mesher must give the same
/// mesh with every node scaled: asserted bit for bit (stronger than the histograms).
#[test]
fn power_of_two_scaling_scales_the_mesh_exactly() {
    for name in DOMAINS {
        let d = domain(name);
        let base = mesh(&d);
        for e in [-10, 10] {
            let t = Transform::Scale(2f64.powi(e));
            let m = mesh(&t.domain(&d));
            assert_eq!(
                m.quads.len(),
                base.quads.len(),
                "{name} scaled by 2^{e}: element count"
            );
            assert_eq!(m.quads, base.quads, "{name} scaled by 2^{e}: connectivity");
            let moved = not_mapped(&m, &base, t);
            assert_eq!(
                moved, 0,
                "{name} scaled by 2^{e}: {moved} nodes not scaled exactly"
            );
            assert_eq!(shape(&m), shape(&base), "{name} scaled by 2^{e}");
        }
    }
}

/// A 90° rotation is exact, and the paver decides everything by exact predicates and
/// two-term sums (which rotate exactly), the smoother searches in a frame turned with the
/// mesh: the paving of the rotated domain is the rotated paving, same connectivity and every
/// node bit for bit, and the whole pipeline gives the same element count, valence and QEAS
/// histograms (all asserted).
///
/// History: at commit 0a9089a the paver changed `complex`'s valence 3/4/5 (72/2088/86 ->
/// 70/2092/84) until the trig-free node classification; with the transition element
/// (bc8d216) `complex`'s raw paving kept an inverted quad whose untangling, by an
/// axis-aligned pattern search, moved 6 nodes differently (2733 vs 2731 elements) until the
/// search frame turned toward the first neighbour (7df47a2).
#[test]
fn exact_rotation_keeps_the_mesh() {
    let t = Transform::Rotate90;
    for name in DOMAINS {
        let d = domain(name);
        let raw = |d: &Domain| {
            quadpave::pave::pave(d, &MeshOptions::default())
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .compact()
        };
        let (base, m) = (raw(&d), raw(&t.domain(&d)));
        assert_eq!(m.quads, base.quads, "{name} rotated: paving connectivity");
        let moved = not_mapped(&m, &base, t);
        assert_eq!(
            moved, 0,
            "{name} rotated: {moved} paved nodes not rotated exactly"
        );
    }
    let found = differences(&[t]);
    assert!(found.failed.is_empty(), "{:?}", found.failed);
    let changed: Vec<String> = found
        .differ
        .iter()
        .map(|(n, t, a, b)| format!("{n} {t:?}: {a:?} -> {b:?}"))
        .collect();
    assert!(changed.is_empty(), "not invariant:\n{}", changed.join("\n"));
}

/// Found by this test: at commit 0a9089a `complex` scaled by 1e3 did not mesh ("paving
/// left a loop of 4 edges that no element or chord can close"); it does since the ring
/// closure.
#[test]
fn inexact_transforms_still_mesh() {
    let transforms = [
        Transform::Translate(1e3, -2e3),
        Transform::Scale(1e-3),
        Transform::Scale(1e3),
        Transform::Rotate(30.0),
        Transform::Rotate(45.0),
        Transform::Rotate(137.0),
    ];
    let found = differences(&transforms);
    println!(
        "{} of {} transformed meshes differ from the original",
        found.differ.len(),
        transforms.len() * DOMAINS.len()
    );
    assert!(
        found.failed.is_empty(),
        "transformed domains that do not mesh:\n{}",
        found.failed.join("\n")
    );
}
