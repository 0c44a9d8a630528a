//! Arbitrary bytes → a small polygonal domain (outer loop, 0–3 holes), for the
//! `mesh_polygon` target. Also used by `crates/quadpave/tests/bad_input.rs` (through
//! `#[path]`) to replay saved inputs, so it depends on nothing but `quadpave` and `std`.
//!
//! Layout (a missing byte reads as 0, so every byte string decodes):
//! - byte 0: bits 0-1 hole count (0–3), bit 2 corners on an integer grid instead of a star
//!   (mostly self-intersecting: exercises `validate`), bit 3 keep an odd node count,
//!   bits 4-7 pick the scale exponent (see [`SCALES`]);
//! - byte 1: translation, in units of the domain size times 10^(k/16) (k = byte − 128);
//! - each loop: a corner count byte, then per corner two bytes (star: angle jitter and radius;
//!   grid: x and y), then one byte per edge (1–8 nodes along it);
//! - each hole first: center (2 bytes) and radius (1 byte), inside the outer star's inner
//!   radius when possible (validation refuses the rest).

#![allow(dead_code)]

use quadpave::{Domain, Point};

/// Powers of ten the whole domain is scaled by, including the 1e±12 extremes.
pub const SCALES: [f64; 16] = [
    1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1e-3, 1e3, 1e-6, 1e6, 1e-9, 1e9, 1e-12, 1e12, 0.1, 10.0,
];

struct Bytes<'a> {
    data: &'a [u8],
    at: usize,
}

impl Bytes<'_> {
    fn next(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    fn unit(&mut self) -> f64 {
        self.next() as f64 / 255.0
    }
}

/// A closed loop from `corners`, with `1..=8` nodes along each edge (the corner included).
fn subdivide(corners: &[Point], b: &mut Bytes) -> Vec<Point> {
    let k = corners.len();
    let mut pts = Vec::new();
    for i in 0..k {
        let (p, q) = (corners[i], corners[(i + 1) % k]);
        let m = 1 + (b.next() % 8) as usize;
        for j in 0..m {
            pts.push(p.lerp(q, j as f64 / m as f64));
        }
    }
    pts
}

/// Star-shaped loop around `c`: strictly increasing angles, so it is simple.
fn star(c: Point, r_min: f64, r_max: f64, b: &mut Bytes) -> Vec<Point> {
    let k = 3 + (b.next() % 10) as usize;
    let corners: Vec<Point> = (0..k)
        .map(|i| {
            let t = (i as f64 + 0.9 * b.unit()) / k as f64 * std::f64::consts::TAU;
            let r = r_min + (r_max - r_min) * b.unit();
            Point::new(c.x + r * t.cos(), c.y + r * t.sin())
        })
        .collect();
    subdivide(&corners, b)
}

/// Loop with corners on a 16 × 16 integer grid (any shape, often invalid).
fn grid(b: &mut Bytes) -> Vec<Point> {
    let k = 3 + (b.next() % 10) as usize;
    let corners: Vec<Point> = (0..k)
        .map(|_| {
            let x = (b.next() % 16) as f64 / 8.0 - 1.0;
            let y = (b.next() % 16) as f64 / 8.0 - 1.0;
            Point::new(x, y)
        })
        .collect();
    subdivide(&corners, b)
}

/// Decode `data` into a domain (oriented, not validated).
pub fn decode(data: &[u8]) -> Domain {
    let mut b = Bytes { data, at: 0 };
    let flags = b.next();
    let holes = (flags & 3) as usize;
    let on_grid = flags & 4 != 0;
    let keep_odd = flags & 8 != 0;
    let scale = SCALES[(flags >> 4) as usize];
    let shift = (b.next() as f64 - 128.0) / 16.0;
    let mut loops = vec![if on_grid {
        grid(&mut b)
    } else {
        star(Point::new(0.0, 0.0), 0.5, 1.0, &mut b)
    }];
    for _ in 0..holes {
        let c = Point::new(0.6 * b.unit() - 0.3, 0.6 * b.unit() - 0.3);
        let r = 0.02 + 0.18 * b.unit();
        loops.push(if on_grid {
            grid(&mut b)
        } else {
            star(c, 0.3 * r, r, &mut b)
        });
    }
    let total: usize = loops.iter().map(Vec::len).sum();
    if total % 2 == 1 && !keep_odd {
        // One more node in the middle of the outer loop's first edge.
        let mid = loops[0][0].lerp(loops[0][1], 0.5);
        loops[0].insert(1, mid);
    }
    // Translate by a multiple of the size (up to 2^8 = 256 times it, or far below it), then
    // scale; both round, which may create duplicates or collinear loops (validation's job).
    let offset = if shift >= 0.0 { 10f64.powf(shift) } else { 0.0 };
    for l in &mut loops {
        for p in l.iter_mut() {
            *p = Point::new((p.x + offset) * scale, (p.y - offset) * scale);
        }
    }
    Domain::from_loops("fuzz", loops)
}
