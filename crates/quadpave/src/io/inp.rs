//! Abaqus `.inp` writer (mesh part of an input deck).
//!
//! - `*NODE`: node `i` of the mesh is node `i + 1` (boundary nodes first), `id, x, y`;
//! - `*ELEMENT, TYPE=CPS4, ELSET=<region>`: quad `k` is element `k + 1`, counter-clockwise;
//! - per boundary tag: `*NSET, NSET=<tag>` (the nodes of its edges), `*ELSET`s
//!   `<tag>_S1`..`<tag>_S4` (elements whose face 1..4 lies on the tag; CPS4 face `Sk` joins
//!   local nodes k and k+1) and `*SURFACE, TYPE=ELEMENT, NAME=<tag>` built from them, ready
//!   for `*DSLOAD`/`*DSFLUX`/contact.
//!
//! Names are made valid Abaqus labels (letters, digits, `_`; starting with a letter; at most
//! 80 characters; unique regardless of case). Section and material are left to the user.

use std::collections::{HashMap, HashSet};

use crate::io::write_util::{edge_tag, push_f64, push_usize};
use crate::QuadMesh;

/// Abaqus reads at most 16 entries per data line of a set.
const PER_LINE: usize = 16;
/// Longest label Abaqus accepts.
const MAX_NAME: usize = 80;
/// CPS4 has four faces, S1..S4.
const FACES: usize = 4;

/// Allocates valid, unique (case-insensitively) Abaqus labels.
#[derive(Default)]
struct Names {
    taken: HashSet<String>,
}

impl Names {
    /// A label derived from `want`, reserving room for a `_S1`-style suffix.
    fn label(&mut self, want: &str, fallback: &str) -> String {
        let mut base: String = want
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if base.trim_matches('_').is_empty() {
            base = fallback.to_string();
        }
        if !base.starts_with(|c: char| c.is_ascii_alphabetic()) {
            base.insert_str(0, "T_");
        }
        base.truncate(MAX_NAME - 8);
        let mut name = base.clone();
        let mut k = 2;
        while !self.is_free(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        self.taken.insert(name.to_ascii_uppercase());
        for f in 1..=FACES {
            self.taken
                .insert(format!("{name}_S{f}").to_ascii_uppercase());
        }
        name
    }

    fn is_free(&self, name: &str) -> bool {
        let up = name.to_ascii_uppercase();
        !self.taken.contains(&up)
            && (1..=FACES).all(|f| !self.taken.contains(&format!("{up}_S{f}")))
    }
}

/// Sorted 1-based ids as data lines of at most [`PER_LINE`] entries.
fn push_id_lines(out: &mut String, ids: &[usize]) {
    for chunk in ids.chunks(PER_LINE) {
        for (i, &id) in chunk.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            push_usize(out, id);
        }
        out.push('\n');
    }
}

/// What lies on one boundary tag.
#[derive(Default)]
struct TagSets {
    /// 1-based node ids.
    nodes: Vec<usize>,
    /// 1-based element ids per face S1..S4.
    faces: [Vec<usize>; FACES],
    /// Boundary edges of this tag that are no quad's face.
    orphans: usize,
}

/// The node and face sets of every boundary tag.
fn tag_sets(mesh: &QuadMesh) -> Vec<TagSets> {
    // Boundary edge (either direction) → its tag. Paved meshes have every boundary edge as
    // the face of exactly one quad, in the same direction.
    let mut edge_of: HashMap<(u32, u32), usize> = HashMap::with_capacity(mesh.boundary_edges.len());
    let mut sets: Vec<TagSets> = (0..mesh.tag_names.len())
        .map(|_| TagSets::default())
        .collect();
    let mut found = vec![false; mesh.boundary_edges.len()];
    for (i, e) in mesh.boundary_edges.iter().enumerate() {
        if let Some(t) = edge_tag(mesh, i) {
            edge_of.insert((e[0], e[1]), i);
            sets[t].nodes.extend(e.iter().map(|&n| n as usize + 1));
        }
    }
    for (k, q) in mesh.quads.iter().enumerate() {
        for f in 0..FACES {
            let (a, b) = (q[f], q[(f + 1) % FACES]);
            let hit = edge_of.get(&(a, b)).or_else(|| edge_of.get(&(b, a)));
            if let Some(&i) = hit {
                if !found[i] {
                    found[i] = true;
                    if let Some(t) = edge_tag(mesh, i) {
                        sets[t].faces[f].push(k + 1);
                    }
                }
            }
        }
    }
    for (i, &f) in found.iter().enumerate() {
        if let (false, Some(t)) = (f, edge_tag(mesh, i)) {
            sets[t].orphans += 1;
        }
    }
    for s in &mut sets {
        s.nodes.sort_unstable();
        s.nodes.dedup();
        for f in &mut s.faces {
            f.sort_unstable();
            f.dedup();
        }
    }
    sets
}

/// Serialize a mesh as an Abaqus input deck (see the module doc).
pub fn write(mesh: &QuadMesh) -> String {
    let mut out = String::with_capacity(256 + mesh.points.len() * 48 + mesh.quads.len() * 40);
    let mut names = Names::default();
    let region = names.label(&mesh.region, "REGION");
    out.push_str("*HEADING\n");
    // The heading is free text, but a leading '*' would start a keyword line.
    out.push_str(&format!(
        "quadpave mesh of region {}: {} nodes, {} CPS4 elements\n",
        mesh.region
            .replace(['\n', '\r'], " ")
            .trim_start_matches('*'),
        mesh.points.len(),
        mesh.quads.len()
    ));
    out.push_str("*NODE\n");
    for (i, p) in mesh.points.iter().enumerate() {
        push_usize(&mut out, i + 1);
        out.push_str(", ");
        push_f64(&mut out, p.x);
        out.push_str(", ");
        push_f64(&mut out, p.y);
        out.push('\n');
    }
    out.push_str("*ELEMENT, TYPE=CPS4, ELSET=");
    out.push_str(&region);
    out.push('\n');
    for (k, q) in mesh.quads.iter().enumerate() {
        push_usize(&mut out, k + 1);
        for &n in q {
            out.push_str(", ");
            push_usize(&mut out, n as usize + 1);
        }
        out.push('\n');
    }
    for (t, sets) in tag_sets(mesh).iter().enumerate() {
        if sets.nodes.is_empty() {
            continue;
        }
        write_tag(
            &mut out,
            &names.label(&mesh.tag_names[t], &format!("TAG{t}")),
            &mesh.tag_names[t],
            sets,
        );
    }
    out
}

fn write_tag(out: &mut String, label: &str, original: &str, sets: &TagSets) {
    if label != original {
        out.push_str(&format!(
            "** boundary tag '{}' is written as {label}\n",
            original.replace(['\n', '\r'], " ")
        ));
    }
    if sets.orphans > 0 {
        out.push_str(&format!(
            "** warning: {} edge(s) of {label} are no element's face and are only in the node set\n",
            sets.orphans
        ));
    }
    out.push_str(&format!("*NSET, NSET={label}\n"));
    push_id_lines(out, &sets.nodes);
    for (f, elems) in sets.faces.iter().enumerate() {
        if !elems.is_empty() {
            out.push_str(&format!("*ELSET, ELSET={label}_S{}\n", f + 1));
            push_id_lines(out, elems);
        }
    }
    if sets.faces.iter().any(|f| !f.is_empty()) {
        out.push_str(&format!("*SURFACE, TYPE=ELEMENT, NAME={label}\n"));
        for (f, elems) in sets.faces.iter().enumerate() {
            if !elems.is_empty() {
                out.push_str(&format!("{label}_S{0}, S{0}\n", f + 1));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_util::fixtures::{grid, ring};

    /// Keyword blocks: (keyword line, data lines), comments dropped.
    fn blocks(text: &str) -> Vec<(String, Vec<String>)> {
        let mut out: Vec<(String, Vec<String>)> = Vec::new();
        for line in text.lines() {
            if line.starts_with("**") {
                continue;
            }
            if line.starts_with('*') {
                out.push((line.to_string(), Vec::new()));
            } else {
                out.last_mut()
                    .expect("data before any keyword")
                    .1
                    .push(line.to_string());
            }
        }
        out
    }

    fn ids(lines: &[String]) -> Vec<usize> {
        for l in lines {
            assert!(l.split(',').count() <= PER_LINE, "{l}");
        }
        lines
            .iter()
            .flat_map(|l| l.split(',').map(|t| t.trim().parse::<usize>().unwrap()))
            .collect()
    }

    fn block<'a>(b: &'a [(String, Vec<String>)], key: &str) -> &'a [String] {
        &b.iter()
            .find(|(k, _)| k == key)
            .unwrap_or_else(|| panic!("no {key}"))
            .1
    }

    #[test]
    fn grid_sets_and_surfaces() {
        let (nx, ny) = (20, 3);
        let m = grid(nx, ny);
        let text = write(&m);
        let b = blocks(&text);
        // Nodes exact, elements as given.
        let nodes = block(&b, "*NODE");
        assert_eq!(nodes.len(), m.points.len());
        for (i, l) in nodes.iter().enumerate() {
            let t: Vec<&str> = l.split(", ").collect();
            assert_eq!(t[0].parse::<usize>().unwrap(), i + 1);
            assert_eq!(t[1].parse::<f64>().unwrap(), m.points[i].x);
            assert_eq!(t[2].parse::<f64>().unwrap(), m.points[i].y);
        }
        let elems = block(&b, "*ELEMENT, TYPE=CPS4, ELSET=plate");
        assert_eq!(elems.len(), nx * ny);
        assert_eq!(
            elems[0],
            format!(
                "1, {}, {}, {}, {}",
                m.quads[0][0] + 1,
                m.quads[0][1] + 1,
                m.quads[0][2] + 1,
                m.quads[0][3] + 1
            )
        );
        // Bottom: nodes 1..=nx+1 (last is the right side's first), faces S1 of row 0.
        assert_eq!(
            ids(block(&b, "*NSET, NSET=bottom")),
            (1..=nx + 1).collect::<Vec<_>>()
        );
        assert_eq!(
            ids(block(&b, "*ELSET, ELSET=bottom_S1")),
            (1..=nx).collect::<Vec<_>>()
        );
        // Grid quads start at their lower-left corner: right side is S2, top S3, left S4.
        assert_eq!(
            ids(block(&b, "*ELSET, ELSET=right_S2")),
            (0..ny).map(|j| j * nx + nx).collect::<Vec<_>>()
        );
        assert_eq!(
            ids(block(&b, "*ELSET, ELSET=top_S3")),
            ((ny - 1) * nx + 1..=nx * ny).collect::<Vec<_>>()
        );
        assert_eq!(
            ids(block(&b, "*ELSET, ELSET=left_S4")),
            (0..ny).map(|j| j * nx + 1).collect::<Vec<_>>()
        );
        assert_eq!(
            block(&b, "*SURFACE, TYPE=ELEMENT, NAME=top"),
            ["top_S3, S3"]
        );
        assert_eq!(ids(block(&b, "*NSET, NSET=left")).len(), ny + 1);
        assert!(!text.contains("warning"));
    }

    #[test]
    fn ring_faces_cover_every_boundary_edge() {
        let m = ring(24, 3);
        let b = blocks(&write(&m));
        for tag in ["outer", "hole"] {
            let n: usize = (1..=4)
                .filter_map(|f| {
                    b.iter()
                        .find(|(k, _)| *k == format!("*ELSET, ELSET={tag}_S{f}"))
                })
                .map(|(_, l)| ids(l).len())
                .sum();
            assert_eq!(n, 24, "{tag}");
            assert_eq!(ids(block(&b, &format!("*NSET, NSET={tag}"))).len(), 24);
        }
    }

    #[test]
    fn names_are_made_valid_and_unique() {
        let mut m = grid(2, 2);
        m.tag_names = vec![
            "inlet wall".into(),
            "Inlet_Wall".into(),
            "3d".into(),
            "".into(),
        ];
        m.region = "*plate".into();
        let text = write(&m);
        for key in [
            "*NSET, NSET=inlet_wall",
            "*NSET, NSET=Inlet_Wall_2",
            "*NSET, NSET=T_3d",
            "*NSET, NSET=TAG3",
        ] {
            assert!(
                text.contains(&format!("{key}\n")),
                "{key} missing in\n{text}"
            );
        }
        assert!(
            text.contains("*ELEMENT, TYPE=CPS4, ELSET=T__plate\n"),
            "{text}"
        );
        // The heading line is not a keyword.
        assert_eq!(blocks(&text)[0].1.len(), 1);
    }

    #[test]
    fn edges_that_are_no_face_are_reported() {
        let mut m = grid(2, 1);
        m.boundary_edges.push([0, 4]);
        m.boundary_tags.push(0);
        let text = write(&m);
        assert!(text.contains("** warning: 1 edge(s) of bottom"), "{text}");
    }
}
