//! JSON mesh writer.
//!
//! ```json
//! {"region": "plate", "n_boundary_nodes": 8,
//!  "points": [[x, y], ...], "quads": [[a, b, c, d], ...],
//!  "boundary_edges": [[a, b], ...], "boundary_tags": [t, ...], "tag_names": ["inlet", ...]}
//! ```
//! Indices are 0-based; quads are counter-clockwise; boundary edge `i` has the domain on its
//! left and carries tag `boundary_tags[i]` (an index into `tag_names`). The first
//! `n_boundary_nodes` points are the domain's boundary nodes. Floats are written
//! shortest-round-trip, so they read back bit for bit.

use serde::ser::{Serialize, SerializeSeq, Serializer};

use crate::geom::Point;
use crate::QuadMesh;

/// Points as `[x, y]` pairs without copying them.
struct Points<'a>(&'a [Point]);

impl Serialize for Points<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for p in self.0 {
            seq.serialize_element(&[p.x, p.y])?;
        }
        seq.end()
    }
}

#[derive(serde::Serialize)]
struct JsonMesh<'a> {
    region: &'a str,
    n_boundary_nodes: usize,
    points: Points<'a>,
    quads: &'a [[u32; 4]],
    boundary_edges: &'a [[u32; 2]],
    boundary_tags: &'a [u32],
    tag_names: &'a [String],
}

/// Serialize a mesh as JSON (see the module doc for the schema).
pub fn write(mesh: &QuadMesh) -> String {
    let doc = JsonMesh {
        region: &mesh.region,
        n_boundary_nodes: mesh.n_boundary_nodes,
        points: Points(&mesh.points),
        quads: &mesh.quads,
        boundary_edges: &mesh.boundary_edges,
        boundary_tags: &mesh.boundary_tags,
        tag_names: &mesh.tag_names,
    };
    let mut out = Vec::with_capacity(64 + mesh.points.len() * 44 + mesh.quads.len() * 30);
    // Serializing plain numbers, strings and arrays into memory cannot fail.
    serde_json::to_writer(&mut out, &doc).expect("serializing a mesh to JSON");
    out.push(b'\n');
    String::from_utf8(out).expect("serde_json writes UTF-8")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_util::fixtures::{grid, ring};

    #[derive(serde::Deserialize)]
    struct Back {
        region: String,
        n_boundary_nodes: usize,
        points: Vec<[f64; 2]>,
        quads: Vec<[u32; 4]>,
        boundary_edges: Vec<[u32; 2]>,
        boundary_tags: Vec<u32>,
        tag_names: Vec<String>,
    }

    #[test]
    fn round_trip_is_exact() {
        for mut m in [grid(5, 3), ring(9, 2)] {
            m.points[0].x = 1e-300;
            m.points[1].y = 1.0 / 3.0;
            m.region = "r\"é\n".into();
            let b: Back = serde_json::from_str(&write(&m)).unwrap();
            let pts: Vec<Point> = b.points.iter().map(|&p| p.into()).collect();
            assert_eq!(pts, m.points);
            assert_eq!(b.quads, m.quads);
            assert_eq!(b.boundary_edges, m.boundary_edges);
            assert_eq!(b.boundary_tags, m.boundary_tags);
            assert_eq!(b.tag_names, m.tag_names);
            assert_eq!(b.region, m.region);
            assert_eq!(b.n_boundary_nodes, m.n_boundary_nodes);
        }
    }

    #[test]
    fn layout_is_the_documented_one() {
        let v: serde_json::Value = serde_json::from_str(&write(&grid(1, 1))).unwrap();
        assert_eq!(v["points"][1], serde_json::json!([0.1, 0.0]));
        assert_eq!(v["quads"], serde_json::json!([[0, 1, 2, 3]]));
        assert_eq!(v["boundary_edges"][3], serde_json::json!([3, 0]));
        assert_eq!(v["boundary_tags"], serde_json::json!([0, 1, 2, 3]));
        assert_eq!(v["tag_names"][2], "top");
        assert_eq!(v["region"], "plate");
    }
}
