//! Gmsh MSH writer (4.1 and 2.2 ASCII).
//!
//! Layout, identical in both versions so that ids mean the same thing:
//! - physical groups: boundary tag `t` is the 1D group `t + 1` named after the tag (only tags
//!   that have edges get one); the region is the 2D group `tag_names.len() + 1`;
//! - entities: surface 1 is the region; one curve entity per (boundary loop, tag) pair,
//!   numbered from 1 in order of appearance, holding that loop's edges of that tag in loop
//!   order (domain on the left);
//! - nodes: node `i` of the mesh is node tag `i + 1`, so the boundary nodes keep their ids
//!   `1..=n_boundary_nodes`; coordinates are written shortest-round-trip (exact), z = 0;
//!   in 4.1 a boundary node sits in the block of the curve whose edge starts at it, every
//!   other node in the surface block;
//! - elements: first the boundary edges as 2-node lines (type 1), by curve entity, then the
//!   quads (type 3), counter-clockwise, in mesh order: quad `k` is element
//!   `boundary_edges.len() + k + 1`.

use crate::io::write_util::{boundary_loops, edge_tag, push_f64, push_usize};
use crate::QuadMesh;

/// MSH format version.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Version {
    V41,
    V22,
}

/// Gmsh element type numbers.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[repr(u8)]
enum ElementType {
    Line2 = 1,
    Quad4 = 3,
}

/// Entity dimensions.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Dim {
    Curve = 1,
    Surface = 2,
}

/// Tag of the single surface entity.
const SURFACE_ENTITY: usize = 1;

/// A curve entity: boundary edges of one tag on one loop.
struct Curve {
    /// Index into `tag_names`, or `None` for edges without a valid tag.
    tag: Option<usize>,
    edges: Vec<usize>,
}

/// How the mesh is split into Gmsh entities.
struct Layout {
    curves: Vec<Curve>,
    /// Nodes of each entity (index 0: surface), in ascending id order within an entity.
    entity_nodes: Vec<Vec<usize>>,
}

impl Layout {
    fn new(mesh: &QuadMesh) -> Self {
        let mut curves: Vec<Curve> = Vec::new();
        for chain in boundary_loops(mesh) {
            let first = curves.len();
            for e in chain {
                let tag = edge_tag(mesh, e);
                match curves[first..].iter_mut().find(|c| c.tag == tag) {
                    Some(c) => c.edges.push(e),
                    None => curves.push(Curve {
                        tag,
                        edges: vec![e],
                    }),
                }
            }
        }
        // A boundary node belongs to the curve of the first edge that starts (or, for open
        // chains, ends) at it; all other nodes to the surface.
        let np = mesh.points.len();
        let mut node_entity = vec![0usize; np];
        let mut assigned = vec![false; np];
        for (ci, c) in curves.iter().enumerate() {
            for &e in &c.edges {
                let n = mesh.boundary_edges[e][0] as usize;
                if n < np && !assigned[n] {
                    assigned[n] = true;
                    node_entity[n] = ci + 1;
                }
            }
        }
        for (ci, c) in curves.iter().enumerate() {
            for &e in &c.edges {
                let n = mesh.boundary_edges[e][1] as usize;
                if n < np && !assigned[n] {
                    assigned[n] = true;
                    node_entity[n] = ci + 1;
                }
            }
        }
        let mut entity_nodes = vec![Vec::new(); curves.len() + 1];
        for (n, &ent) in node_entity.iter().enumerate() {
            entity_nodes[ent].push(n);
        }
        Layout {
            curves,
            entity_nodes,
        }
    }

    /// (dimension, entity tag) of entity slot `ent` (0: surface, c + 1: curve c).
    fn dim_tag(ent: usize) -> (Dim, usize) {
        if ent == 0 {
            (Dim::Surface, SURFACE_ENTITY)
        } else {
            (Dim::Curve, ent)
        }
    }
}

/// Physical group number of boundary tag `t`.
fn tag_physical(t: usize) -> usize {
    t + 1
}

/// Physical group number of the region.
fn region_physical(mesh: &QuadMesh) -> usize {
    mesh.tag_names.len() + 1
}

/// A name as Gmsh reads it between double quotes (no escapes exist, so quotes and line
/// breaks are replaced).
fn quoted(name: &str, fallback: &str) -> String {
    let n = if name.trim().is_empty() {
        fallback
    } else {
        name
    };
    let clean: String = n
        .chars()
        .map(|c| match c {
            '"' => '\'',
            c if c.is_control() => ' ',
            c => c,
        })
        .collect();
    format!("\"{clean}\"")
}

/// Serialize a mesh as Gmsh MSH ASCII (see the module doc for the numbering).
pub fn write(mesh: &QuadMesh, version: Version) -> String {
    let layout = Layout::new(mesh);
    let mut out = String::with_capacity(
        256 + mesh.points.len() * 48 + mesh.quads.len() * 40 + mesh.boundary_edges.len() * 24,
    );
    out.push_str("$MeshFormat\n");
    out.push_str(match version {
        Version::V41 => "4.1 0 8\n",
        Version::V22 => "2.2 0 8\n",
    });
    out.push_str("$EndMeshFormat\n");
    write_physical_names(&mut out, mesh, &layout);
    match version {
        Version::V41 => {
            write_entities(&mut out, mesh, &layout);
            write_nodes_41(&mut out, mesh, &layout);
            write_elements_41(&mut out, mesh, &layout);
        }
        Version::V22 => {
            write_nodes_22(&mut out, mesh);
            write_elements_22(&mut out, mesh, &layout);
        }
    }
    out
}

fn write_physical_names(out: &mut String, mesh: &QuadMesh, layout: &Layout) {
    let mut used: Vec<usize> = layout.curves.iter().filter_map(|c| c.tag).collect();
    used.sort_unstable();
    used.dedup();
    out.push_str("$PhysicalNames\n");
    push_usize(out, used.len() + 1);
    out.push('\n');
    for t in used {
        out.push_str("1 ");
        push_usize(out, tag_physical(t));
        out.push(' ');
        out.push_str(&quoted(&mesh.tag_names[t], &format!("tag{t}")));
        out.push('\n');
    }
    out.push_str("2 ");
    push_usize(out, region_physical(mesh));
    out.push(' ');
    out.push_str(&quoted(&mesh.region, "domain"));
    out.push_str("\n$EndPhysicalNames\n");
}

/// Bounding box of some nodes as `minX minY minZ maxX maxY maxZ`.
fn push_bbox(out: &mut String, mesh: &QuadMesh, nodes: impl Iterator<Item = usize>) {
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for n in nodes {
        let p = mesh.points[n];
        x0 = x0.min(p.x);
        y0 = y0.min(p.y);
        x1 = x1.max(p.x);
        y1 = y1.max(p.y);
    }
    if x0 > x1 {
        (x0, y0, x1, y1) = (0.0, 0.0, 0.0, 0.0);
    }
    for v in [x0, y0, 0.0, x1, y1, 0.0] {
        push_f64(out, v);
        out.push(' ');
    }
}

fn write_entities(out: &mut String, mesh: &QuadMesh, layout: &Layout) {
    let np = mesh.points.len() as u32;
    out.push_str("$Entities\n0 ");
    push_usize(out, layout.curves.len());
    out.push_str(" 1 0\n");
    for (ci, c) in layout.curves.iter().enumerate() {
        push_usize(out, ci + 1);
        out.push(' ');
        let nodes = c
            .edges
            .iter()
            .flat_map(|&e| mesh.boundary_edges[e])
            .filter(|&n| n < np)
            .map(|n| n as usize);
        push_bbox(out, mesh, nodes);
        match c.tag {
            Some(t) => {
                out.push_str("1 ");
                push_usize(out, tag_physical(t));
            }
            None => out.push('0'),
        }
        // No point entities, so no bounding points.
        out.push_str(" 0\n");
    }
    push_usize(out, SURFACE_ENTITY);
    out.push(' ');
    push_bbox(out, mesh, 0..mesh.points.len());
    out.push_str("1 ");
    push_usize(out, region_physical(mesh));
    out.push(' ');
    push_usize(out, layout.curves.len());
    for ci in 0..layout.curves.len() {
        out.push(' ');
        push_usize(out, ci + 1);
    }
    out.push_str("\n$EndEntities\n");
}

fn push_xyz(out: &mut String, mesh: &QuadMesh, n: usize) {
    let p = mesh.points[n];
    push_f64(out, p.x);
    out.push(' ');
    push_f64(out, p.y);
    out.push_str(" 0\n");
}

fn write_nodes_41(out: &mut String, mesh: &QuadMesh, layout: &Layout) {
    let np = mesh.points.len();
    // Curves first, then the surface (Gmsh's own order is by dimension).
    let order: Vec<usize> = (1..layout.entity_nodes.len())
        .chain(std::iter::once(0))
        .filter(|&e| !layout.entity_nodes[e].is_empty())
        .collect();
    out.push_str("$Nodes\n");
    push_usize(out, order.len());
    out.push(' ');
    push_usize(out, np);
    out.push(' ');
    push_usize(out, if np == 0 { 0 } else { 1 });
    out.push(' ');
    push_usize(out, np);
    out.push('\n');
    for ent in order {
        let nodes = &layout.entity_nodes[ent];
        let (dim, tag) = Layout::dim_tag(ent);
        push_usize(out, dim as usize);
        out.push(' ');
        push_usize(out, tag);
        out.push_str(" 0 ");
        push_usize(out, nodes.len());
        out.push('\n');
        for &n in nodes {
            push_usize(out, n + 1);
            out.push('\n');
        }
        for &n in nodes {
            push_xyz(out, mesh, n);
        }
    }
    out.push_str("$EndNodes\n");
}

fn write_elements_41(out: &mut String, mesh: &QuadMesh, layout: &Layout) {
    let n_lines: usize = layout.curves.iter().map(|c| c.edges.len()).sum();
    let total = n_lines + mesh.quads.len();
    let blocks = layout.curves.len() + usize::from(!mesh.quads.is_empty());
    out.push_str("$Elements\n");
    push_usize(out, blocks);
    out.push(' ');
    push_usize(out, total);
    out.push(' ');
    push_usize(out, if total == 0 { 0 } else { 1 });
    out.push(' ');
    push_usize(out, total);
    out.push('\n');
    let mut id = 1;
    for (ci, c) in layout.curves.iter().enumerate() {
        push_block_header(out, Dim::Curve, ci + 1, ElementType::Line2, c.edges.len());
        for &e in &c.edges {
            push_element(out, id, &mesh.boundary_edges[e]);
            id += 1;
        }
    }
    if !mesh.quads.is_empty() {
        push_block_header(
            out,
            Dim::Surface,
            SURFACE_ENTITY,
            ElementType::Quad4,
            mesh.quads.len(),
        );
        for q in &mesh.quads {
            push_element(out, id, q);
            id += 1;
        }
    }
    out.push_str("$EndElements\n");
}

fn push_block_header(out: &mut String, dim: Dim, entity: usize, ty: ElementType, count: usize) {
    push_usize(out, dim as usize);
    out.push(' ');
    push_usize(out, entity);
    out.push(' ');
    push_usize(out, ty as usize);
    out.push(' ');
    push_usize(out, count);
    out.push('\n');
}

/// `id n1 n2 ...` with 1-based node tags.
fn push_element(out: &mut String, id: usize, nodes: &[u32]) {
    push_usize(out, id);
    for &n in nodes {
        out.push(' ');
        push_usize(out, n as usize + 1);
    }
    out.push('\n');
}

fn write_nodes_22(out: &mut String, mesh: &QuadMesh) {
    out.push_str("$Nodes\n");
    push_usize(out, mesh.points.len());
    out.push('\n');
    for n in 0..mesh.points.len() {
        push_usize(out, n + 1);
        out.push(' ');
        push_xyz(out, mesh, n);
    }
    out.push_str("$EndNodes\n");
}

fn write_elements_22(out: &mut String, mesh: &QuadMesh, layout: &Layout) {
    let n_lines: usize = layout.curves.iter().map(|c| c.edges.len()).sum();
    out.push_str("$Elements\n");
    push_usize(out, n_lines + mesh.quads.len());
    out.push('\n');
    let mut id = 1;
    // `id type 2 physical elementary nodes...`; physical 0 means "no group".
    let mut push =
        |out: &mut String, ty: ElementType, physical: usize, entity: usize, nodes: &[u32]| {
            push_usize(out, id);
            out.push(' ');
            push_usize(out, ty as usize);
            out.push_str(" 2 ");
            push_usize(out, physical);
            out.push(' ');
            push_usize(out, entity);
            for &n in nodes {
                out.push(' ');
                push_usize(out, n as usize + 1);
            }
            out.push('\n');
            id += 1;
        };
    for (ci, c) in layout.curves.iter().enumerate() {
        let physical = c.tag.map_or(0, tag_physical);
        for &e in &c.edges {
            push(
                out,
                ElementType::Line2,
                physical,
                ci + 1,
                &mesh.boundary_edges[e],
            );
        }
    }
    let region = region_physical(mesh);
    for q in &mesh.quads {
        push(out, ElementType::Quad4, region, SURFACE_ENTITY, q);
    }
    out.push_str("$EndElements\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_util::fixtures::{grid, ring};
    use crate::Point;
    use std::collections::HashMap;

    /// Minimal independent MSH reader for the tests: sections as token lists.
    fn sections(text: &str) -> HashMap<String, Vec<String>> {
        let mut out = HashMap::new();
        let mut cur: Option<(String, Vec<String>)> = None;
        for line in text.lines() {
            if let Some(name) = line.strip_prefix("$End") {
                let (n, body) = cur.take().expect("section end without start");
                assert_eq!(n, name);
                out.insert(n, body);
            } else if let Some(name) = line.strip_prefix('$') {
                assert!(cur.is_none(), "nested section {name}");
                cur = Some((name.to_string(), Vec::new()));
            } else if let Some((_, body)) = cur.as_mut() {
                body.push(line.to_string());
            }
        }
        assert!(cur.is_none());
        out
    }

    struct Parsed {
        nodes: HashMap<usize, Point>,
        /// (type, physical, entity, nodes)
        elements: Vec<(usize, usize, usize, Vec<usize>)>,
        names: Vec<(usize, usize, String)>,
    }

    fn nums(line: &str) -> Vec<usize> {
        line.split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect()
    }

    fn parse_names(s: &HashMap<String, Vec<String>>) -> Vec<(usize, usize, String)> {
        let body = &s["PhysicalNames"];
        let n: usize = body[0].trim().parse().unwrap();
        assert_eq!(body.len(), n + 1);
        body[1..]
            .iter()
            .map(|l| {
                let mut it = l.splitn(3, ' ');
                let d = it.next().unwrap().parse().unwrap();
                let t = it.next().unwrap().parse().unwrap();
                (d, t, it.next().unwrap().trim_matches('"').to_string())
            })
            .collect()
    }

    fn parse41(text: &str) -> Parsed {
        let s = sections(text);
        assert_eq!(s["MeshFormat"], vec!["4.1 0 8"]);
        // Entities: curve/surface tag → physical tag.
        let ent = &s["Entities"];
        let counts = nums(&ent[0]);
        assert_eq!(counts[0], 0);
        assert_eq!(counts[2], 1);
        let mut phys: HashMap<(usize, usize), usize> = HashMap::new();
        for (i, line) in ent[1..].iter().enumerate() {
            let t: Vec<&str> = line.split_whitespace().collect();
            let dim = if i < counts[1] { 1 } else { 2 };
            let nphys: usize = t[7].parse().unwrap();
            assert_eq!(nphys, 1);
            phys.insert((dim, t[0].parse().unwrap()), t[8].parse().unwrap());
            let nbound: usize = t[9].parse().unwrap();
            assert_eq!(t.len(), 10 + nbound);
        }
        let body = &s["Nodes"];
        let head = nums(&body[0]);
        let mut nodes = HashMap::new();
        let mut i = 1;
        for _ in 0..head[0] {
            let b = nums(&body[i]);
            i += 1;
            let tags: Vec<usize> = (0..b[3])
                .map(|k| body[i + k].trim().parse().unwrap())
                .collect();
            i += b[3];
            for t in tags {
                let c: Vec<f64> = body[i]
                    .split_whitespace()
                    .map(|v| v.parse().unwrap())
                    .collect();
                assert_eq!(c[2], 0.0);
                assert!(
                    nodes.insert(t, Point::new(c[0], c[1])).is_none(),
                    "node {t} twice"
                );
                i += 1;
            }
        }
        assert_eq!(i, body.len());
        assert_eq!(nodes.len(), head[1]);
        let body = &s["Elements"];
        let head = nums(&body[0]);
        let mut elements = Vec::new();
        let mut i = 1;
        for _ in 0..head[0] {
            let b = nums(&body[i]);
            i += 1;
            for k in 0..b[3] {
                let e = nums(&body[i + k]);
                assert_eq!(e[0], elements.len() + 1, "element ids are consecutive");
                elements.push((b[2], phys[&(b[0], b[1])], b[1], e[1..].to_vec()));
            }
            i += b[3];
        }
        assert_eq!(i, body.len());
        assert_eq!(elements.len(), head[1]);
        Parsed {
            nodes,
            elements,
            names: parse_names(&s),
        }
    }

    fn parse22(text: &str) -> Parsed {
        let s = sections(text);
        assert_eq!(s["MeshFormat"], vec!["2.2 0 8"]);
        let body = &s["Nodes"];
        let n: usize = body[0].parse().unwrap();
        assert_eq!(body.len(), n + 1);
        let nodes = body[1..]
            .iter()
            .map(|l| {
                let t: Vec<&str> = l.split_whitespace().collect();
                (
                    t[0].parse().unwrap(),
                    Point::new(t[1].parse().unwrap(), t[2].parse().unwrap()),
                )
            })
            .collect();
        let body = &s["Elements"];
        let elements = body[1..]
            .iter()
            .map(|l| {
                let e = nums(l);
                assert_eq!(e[2], 2);
                (e[1], e[3], e[4], e[5..].to_vec())
            })
            .collect::<Vec<_>>();
        assert_eq!(elements.len(), body[0].parse::<usize>().unwrap());
        Parsed {
            nodes,
            elements,
            names: parse_names(&s),
        }
    }

    /// Both versions describe the same mesh: exact nodes, the quads, the tagged edges.
    fn check_same_mesh(m: &QuadMesh, p: &Parsed) {
        assert_eq!(p.nodes.len(), m.points.len());
        for (i, pt) in m.points.iter().enumerate() {
            let q = p.nodes[&(i + 1)];
            assert_eq!(
                (q.x.to_bits(), q.y.to_bits()),
                (pt.x.to_bits(), pt.y.to_bits())
            );
        }
        let region = m.tag_names.len() + 1;
        let quads: Vec<Vec<usize>> = p
            .elements
            .iter()
            .filter(|e| e.0 == 3)
            .map(|e| {
                assert_eq!(e.1, region);
                e.3.clone()
            })
            .collect();
        let want: Vec<Vec<usize>> = m
            .quads
            .iter()
            .map(|q| q.iter().map(|&n| n as usize + 1).collect())
            .collect();
        assert_eq!(quads, want);
        let mut lines: Vec<(usize, Vec<usize>)> = p
            .elements
            .iter()
            .filter(|e| e.0 == 1)
            .map(|e| (e.1, e.3.clone()))
            .collect();
        lines.sort();
        let mut want: Vec<(usize, Vec<usize>)> = m
            .boundary_edges
            .iter()
            .zip(&m.boundary_tags)
            .map(|(e, &t)| (t as usize + 1, vec![e[0] as usize + 1, e[1] as usize + 1]))
            .collect();
        want.sort();
        assert_eq!(lines, want);
        let mut names = p.names.clone();
        names.sort();
        let mut want: Vec<(usize, usize, String)> = m
            .tag_names
            .iter()
            .enumerate()
            .map(|(i, n)| (1, i + 1, n.clone()))
            .collect();
        want.push((2, region, m.region.clone()));
        assert_eq!(names, want);
    }

    #[test]
    fn grid_round_trips_in_both_versions() {
        let m = grid(4, 3);
        let p = parse41(&write(&m, Version::V41));
        check_same_mesh(&m, &p);
        // One curve entity per tag on the single loop.
        let mut ents: Vec<usize> = p
            .elements
            .iter()
            .filter(|e| e.0 == 1)
            .map(|e| e.2)
            .collect();
        ents.dedup();
        assert_eq!(ents, vec![1, 2, 3, 4]);
        check_same_mesh(&m, &parse22(&write(&m, Version::V22)));
    }

    #[test]
    fn ring_has_a_curve_per_loop() {
        let m = ring(10, 2);
        let text = write(&m, Version::V41);
        let p = parse41(&text);
        check_same_mesh(&m, &p);
        let mut ents: Vec<usize> = p
            .elements
            .iter()
            .filter(|e| e.0 == 1)
            .map(|e| e.2)
            .collect();
        ents.dedup();
        assert_eq!(ents, vec![1, 2]);
        // Surface entity bounded by both curves.
        let s = sections(&text);
        assert!(
            s["Entities"].last().unwrap().ends_with(" 2 1 2"),
            "{:?}",
            s["Entities"]
        );
        check_same_mesh(&m, &parse22(&write(&m, Version::V22)));
    }

    #[test]
    fn one_tag_on_two_loops_gives_two_curves_one_group() {
        let mut m = ring(6, 1);
        m.boundary_tags = vec![0; 12];
        m.tag_names = vec!["wall".into(), "unused".into()];
        let p = parse41(&write(&m, Version::V41));
        check_no_unused(&p);
        let lines: Vec<(usize, usize)> = p
            .elements
            .iter()
            .filter(|e| e.0 == 1)
            .map(|e| (e.1, e.2))
            .collect();
        assert!(lines.iter().all(|&(phys, _)| phys == 1));
        assert_eq!(lines.iter().filter(|l| l.1 == 2).count(), 6);
    }

    fn check_no_unused(p: &Parsed) {
        // The unused tag has no physical group; the region keeps number len + 1 = 3.
        let mut names = p.names.clone();
        names.sort();
        assert_eq!(
            names,
            vec![(1, 1, "wall".to_string()), (2, 3, "ring".to_string())]
        );
    }

    #[test]
    fn awkward_numbers_and_names() {
        let mut m = grid(2, 1);
        m.points[0] = Point::new(1e-300, -0.0);
        m.points[1] = Point::new(std::f64::consts::PI * 1e20, 1.0 / 3.0);
        m.region = String::new();
        m.tag_names[0] = "in\"let".into();
        let p = parse41(&write(&m, Version::V41));
        assert_eq!(p.nodes[&1].x, 1e-300);
        assert_eq!(p.nodes[&2].x, std::f64::consts::PI * 1e20);
        assert_eq!(p.nodes[&2].y, 1.0 / 3.0);
        assert!(p.names.contains(&(1, 1, "in'let".to_string())));
        assert!(p.names.contains(&(2, 5, "domain".to_string())));
    }

    /// A boundary edge by its endpoints' bits, with its tag name.
    type EdgeKey = ((u64, u64), (u64, u64), String);

    /// The project's own MSH reader gets back the exact nodes, the quads and, from the
    /// tagged lines, the domain with its tags.
    #[test]
    fn project_reader_reads_both_versions() {
        for m in [grid(5, 3), ring(12, 2)] {
            for v in [Version::V41, Version::V22] {
                let text = write(&m, v);
                let back = crate::io::msh_read::read_quads(&text, "w.msh").unwrap();
                assert_eq!(back.points, m.points, "{v:?}");
                assert_eq!(back.quads, m.quads, "{v:?}");
                assert_eq!(back.other_elements, 0);
                let d = crate::io::msh_read::read_boundary(&text, "w.msh").unwrap();
                assert_eq!(d.region, m.region);
                let pts: Vec<Point> = d
                    .loops
                    .iter()
                    .flat_map(|l| l.points.iter().copied())
                    .collect();
                let mut want = m.points[..m.n_boundary_nodes].to_vec();
                let mut got = pts.clone();
                let key = |p: &Point| (p.x.to_bits(), p.y.to_bits());
                want.sort_by_key(key);
                got.sort_by_key(key);
                assert_eq!(got, want, "{v:?}: boundary nodes kept exactly");
                // Every edge keeps its tag name.
                let mut tagged: Vec<EdgeKey> = d
                    .loops
                    .iter()
                    .flat_map(|l| {
                        (0..l.len()).map(|i| {
                            let (a, b) = (l.points[i], l.points[(i + 1) % l.len()]);
                            let (a, b) = if key(&a) < key(&b) { (a, b) } else { (b, a) };
                            (key(&a), key(&b), d.tags[l.edge_tags[i] as usize].clone())
                        })
                    })
                    .collect();
                let mut want: Vec<EdgeKey> = m
                    .boundary_edges
                    .iter()
                    .zip(&m.boundary_tags)
                    .map(|(e, &t)| {
                        let (a, b) = (m.points[e[0] as usize], m.points[e[1] as usize]);
                        let (a, b) = if key(&a) < key(&b) { (a, b) } else { (b, a) };
                        (key(&a), key(&b), m.tag_names[t as usize].clone())
                    })
                    .collect();
                tagged.sort();
                want.sort();
                assert_eq!(tagged, want, "{v:?}");
            }
        }
    }

    #[test]
    fn empty_mesh_is_well_formed() {
        let m = QuadMesh {
            points: vec![],
            quads: vec![],
            boundary_edges: vec![],
            boundary_tags: vec![],
            tag_names: vec![],
            region: "r".into(),
            n_boundary_nodes: 0,
        };
        let s = sections(&write(&m, Version::V41));
        assert_eq!(s["Nodes"], vec!["0 0 0 0"]);
        assert_eq!(s["Elements"], vec!["0 0 0 0"]);
    }

    #[test]
    fn large_mesh_writes_quickly() {
        let m = grid(1000, 1000);
        let t = std::time::Instant::now();
        let text = write(&m, Version::V41);
        let dt = t.elapsed();
        assert!(text.len() > 40_000_000);
        // Generous bound: debug-ish test profile on a shared machine.
        assert!(dt.as_secs_f64() < 10.0, "{dt:?}");
    }
}
