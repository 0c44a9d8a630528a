//! Helpers shared by the mesh writers: fast number formatting and boundary loops.

use crate::QuadMesh;

/// Append a float that reads back bit for bit: shortest round-trip digits (zmij, the
/// formatter serde_json uses; several times faster than `{}`), with an exponent (`1e-300`,
/// `3.14e+20`) only for very small or large magnitudes, as strtod, numpy, Fortran and
/// Abaqus all read it.
#[inline]
pub(crate) fn push_f64(out: &mut String, x: f64) {
    let mut buf = zmij::Buffer::new();
    let s = buf.format(x);
    // "1.0" → "1": shorter files, same value.
    out.push_str(s.strip_suffix(".0").unwrap_or(s));
}

/// [`push_f64`] for single precision.
#[inline]
pub(crate) fn push_f32(out: &mut String, x: f32) {
    let mut buf = zmij::Buffer::new();
    let s = buf.format(x);
    out.push_str(s.strip_suffix(".0").unwrap_or(s));
}

/// Append an unsigned integer (faster than `write!`, which matters for 1e6-element meshes).
#[inline]
pub(crate) fn push_u64(out: &mut String, mut n: u64) {
    let mut buf = [0u8; 20];
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    // The buffer holds ASCII digits only.
    out.push_str(std::str::from_utf8(&buf[i..]).unwrap_or("0"));
}

#[inline]
pub(crate) fn push_usize(out: &mut String, n: usize) {
    push_u64(out, n as u64);
}

/// The boundary edges grouped into chains: each chain lists edge indices in order, each edge
/// starting where the previous one ended. For a mesh from the paver these are the domain's
/// closed loops, outer first. Edges that do not chain up (hand-built meshes) still appear,
/// each in some chain, so that nothing is dropped.
pub(crate) fn boundary_loops(mesh: &QuadMesh) -> Vec<Vec<usize>> {
    let ne = mesh.boundary_edges.len();
    let np = mesh.points.len();
    // Edge starting at each node (the first one if several do).
    let mut starting = vec![usize::MAX; np];
    for (i, e) in mesh.boundary_edges.iter().enumerate() {
        if let Some(s) = starting.get_mut(e[0] as usize) {
            if *s == usize::MAX {
                *s = i;
            }
        }
    }
    let mut seen = vec![false; ne];
    let mut loops = Vec::new();
    for first in 0..ne {
        if seen[first] {
            continue;
        }
        let mut chain = Vec::new();
        let mut e = first;
        while !seen[e] {
            seen[e] = true;
            chain.push(e);
            let end = mesh.boundary_edges[e][1] as usize;
            match starting.get(end) {
                Some(&next) if next != usize::MAX => e = next,
                _ => break,
            }
        }
        loops.push(chain);
    }
    loops
}

/// Tag of boundary edge `i`, or `None` when the mesh has no (valid) tag for it.
pub(crate) fn edge_tag(mesh: &QuadMesh, i: usize) -> Option<usize> {
    mesh.boundary_tags
        .get(i)
        .map(|&t| t as usize)
        .filter(|&t| t < mesh.tag_names.len())
}

/// Escape text for XML content and attribute values.
pub(crate) fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// Hand-built meshes for the writers' tests (the mesher is tested elsewhere).
#[cfg(test)]
pub(crate) mod fixtures {
    use crate::geom::Point;
    use crate::QuadMesh;

    /// A structured `nx` × `ny` grid on [0, 0.1·nx] × [0, 0.1·ny] (coordinates like 0.3 that
    /// are not exact binary fractions, to test round trips). Boundary nodes first, CCW from
    /// the origin; edges tagged `bottom`, `right`, `top`, `left`.
    pub fn grid(nx: usize, ny: usize) -> QuadMesh {
        let h = 0.1;
        let coord = |i: usize, j: usize| Point::new(i as f64 * h, j as f64 * h);
        let mut id = vec![u32::MAX; (nx + 1) * (ny + 1)];
        let at = |i: usize, j: usize| j * (nx + 1) + i;
        let mut points = Vec::new();
        let mut boundary_tags = Vec::new();
        let mut walk = Vec::new();
        walk.extend((0..nx).map(|i| (i, 0, 0)));
        walk.extend((0..ny).map(|j| (nx, j, 1)));
        walk.extend((1..=nx).rev().map(|i| (i, ny, 2)));
        walk.extend((1..=ny).rev().map(|j| (0, j, 3)));
        for &(i, j, t) in &walk {
            id[at(i, j)] = points.len() as u32;
            points.push(coord(i, j));
            boundary_tags.push(t);
        }
        let nb = points.len();
        for j in 1..ny {
            for i in 1..nx {
                id[at(i, j)] = points.len() as u32;
                points.push(coord(i, j));
            }
        }
        let mut quads = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                quads.push([
                    id[at(i, j)],
                    id[at(i + 1, j)],
                    id[at(i + 1, j + 1)],
                    id[at(i, j + 1)],
                ]);
            }
        }
        QuadMesh {
            points,
            quads,
            boundary_edges: (0..nb).map(|i| [i as u32, ((i + 1) % nb) as u32]).collect(),
            boundary_tags,
            tag_names: ["bottom", "right", "top", "left"]
                .map(String::from)
                .to_vec(),
            region: "plate".into(),
            n_boundary_nodes: nb,
        }
    }

    /// A ring of `n` × `layers` quads between radii 1 and 2: two loops (outer CCW tagged
    /// `outer`, hole CW tagged `hole`), boundary nodes first.
    pub fn ring(n: usize, layers: usize) -> QuadMesh {
        let pt = |k: usize, r: f64| {
            let a = std::f64::consts::TAU * (k % n) as f64 / n as f64;
            Point::new(r * a.cos(), r * a.sin())
        };
        let radius = |l: usize| 1.0 + l as f64 / layers as f64;
        let mut points: Vec<Point> = (0..n).map(|k| pt(k, 2.0)).collect();
        // Hole loop clockwise: angles decreasing.
        points.extend((0..n).map(|k| pt(n - k, 1.0)));
        let nb = 2 * n;
        let mut id = vec![vec![0u32; n]; layers + 1];
        id[layers] = (0..n as u32).collect();
        id[0] = (0..n).map(|k| (n + (n - k) % n) as u32).collect();
        for (l, row) in id.iter_mut().enumerate().take(layers).skip(1) {
            for (k, v) in row.iter_mut().enumerate() {
                *v = points.len() as u32;
                points.push(pt(k, radius(l)));
            }
        }
        let mut quads = Vec::new();
        for l in 0..layers {
            for k in 0..n {
                let k1 = (k + 1) % n;
                quads.push([id[l][k], id[l + 1][k], id[l + 1][k1], id[l][k1]]);
            }
        }
        let mut boundary_edges = Vec::new();
        for k in 0..n {
            boundary_edges.push([k as u32, ((k + 1) % n) as u32]);
        }
        for k in 0..n {
            boundary_edges.push([(n + k) as u32, (n + (k + 1) % n) as u32]);
        }
        let mut boundary_tags = vec![0; n];
        boundary_tags.extend(vec![1; n]);
        QuadMesh {
            points,
            quads,
            boundary_edges,
            boundary_tags,
            tag_names: vec!["outer".into(), "hole".into()],
            region: "ring".into(),
            n_boundary_nodes: nb,
        }
    }

    #[test]
    fn fixtures_are_valid_meshes() {
        for m in [grid(3, 2), grid(1, 1), ring(12, 3), ring(8, 1)] {
            crate::mesh::check_mesh(&m.points, &m.quads, None).unwrap();
            // Every boundary edge is a quad edge in the same direction.
            for e in &m.boundary_edges {
                assert!(m
                    .quads
                    .iter()
                    .any(|q| (0..4).any(|i| q[i] == e[0] && q[(i + 1) % 4] == e[1])));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_and_stay_short() {
        for x in [
            0.0,
            -0.0,
            0.1,
            0.30000000000000004,
            1e-300,
            -2.5e-7,
            1e20,
            123456.789,
            f64::MIN_POSITIVE,
        ] {
            let mut s = String::new();
            push_f64(&mut s, x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.len() < 26, "{s}");
        }
        let mut s = String::new();
        for n in [0u64, 7, 10, 4294967295, u64::MAX] {
            push_u64(&mut s, n);
            s.push(' ');
        }
        assert_eq!(s, "0 7 10 4294967295 18446744073709551615 ");
    }

    #[test]
    fn loops_of_a_ring() {
        let m = fixtures::ring(6, 2);
        let loops = boundary_loops(&m);
        assert_eq!(loops, vec![(0..6).collect::<Vec<_>>(), (6..12).collect()]);
    }
}
