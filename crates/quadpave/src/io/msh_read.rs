//! Reading Gmsh `.msh` files (2.2 and 4.1 ASCII): 1D boundary meshes and quad meshes.
//!
//! [`read_boundary`] takes the 2-node line elements (type 1) of a 1D mesh (e.g.
//! `gmsh -1 file.geo`), chains them into closed loops and keeps the nodes bit for bit. The loop
//! enclosing the others is the outer boundary, every other loop a hole. Each edge is tagged by
//! its physical curve: the `$PhysicalNames` name, else `physicalN`; edges in no physical group
//! are tagged `outer` / `holeK` by their loop. In MSH 4.1 the physical groups of a curve come
//! from `$Entities` (the first one if a curve is in several); in MSH 2.2 from each element's
//! first tag, and an edge written twice (a curve in two physical groups) keeps its first.
//! Point elements and nodes on no line are ignored; a surface physical name (if exactly one)
//! names the meshed region.
//!
//! [`read_quads`] takes the 4-node quadrangles (type 3) of a 2D mesh, numbered densely in the
//! order of the file's nodes and oriented counter-clockwise; other 2D cells are counted in
//! [`ReadMesh::other_elements`], not silently dropped.
//!
//! Binary files, MSH 4.0/3.0 and partitioned meshes are rejected with a message saying what to
//! write instead.

use std::collections::HashMap;

use crate::geom::{signed_area, Point};
use crate::io::ReadMesh;
use crate::validate::{locate_points, PointLocation};
use crate::{BoundaryLoop, Domain, Error, Result, TagId};

/// Gmsh element types we handle or recognize.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum ElementType {
    Line2,
    Triangle3,
    Quad4,
    Point1,
    Other(u32),
}

impl ElementType {
    fn from_code(t: u32) -> Self {
        match t {
            1 => ElementType::Line2,
            2 => ElementType::Triangle3,
            3 => ElementType::Quad4,
            15 => ElementType::Point1,
            t => ElementType::Other(t),
        }
    }

    /// Number of nodes, for the types Gmsh writes (None for unknown types).
    fn node_count(t: u32) -> Option<usize> {
        Some(match t {
            1 => 2,
            2 => 3,
            3 => 4,
            4 => 4,
            5 => 8,
            6 => 6,
            7 => 5,
            8 => 3,
            9 => 6,
            10 => 9,
            11 => 10,
            12 => 27,
            13 => 18,
            14 => 14,
            15 => 1,
            16 => 8,
            17 => 20,
            18 => 15,
            19 => 13,
            20 => 9,
            21 => 10,
            22 => 12,
            23 => 15,
            24 => 15,
            25 => 21,
            26 => 4,
            27 => 5,
            28 => 6,
            29 => 20,
            30 => 35,
            31 => 56,
            36 => 16,
            37 => 25,
            _ => return None,
        })
    }

    /// Dimension of the element, for the types Gmsh writes.
    fn dim(t: u32) -> Option<u8> {
        Some(match t {
            15 => 0,
            1 | 8 | 26 | 27 | 28 => 1,
            2 | 3 | 9 | 10 | 16 | 20 | 21 | 22 | 23 | 24 | 25 | 36 | 37 => 2,
            4..=7 | 11..=14 | 17..=19 | 29..=31 => 3,
            _ => return None,
        })
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Version {
    V22,
    V41,
}

/// One element as read: where it is in the file, its physical tag (0 = none) and its nodes
/// (`MshFile::element_nodes[start..start + len]`, as indices into `MshFile::points`).
struct Element {
    kind: ElementType,
    physical: i64,
    start: usize,
    len: u8,
    line: usize,
}

/// Everything we need from a file.
struct MshFile {
    node_index: NodeMap,
    points: Vec<Point>,
    /// The file's tag of each node in `points`.
    node_tags: Vec<u64>,
    elements: Vec<Element>,
    element_nodes: Vec<u32>,
    /// (dimension, physical tag) → name.
    physical_names: HashMap<(i64, i64), String>,
}

impl MshFile {
    fn nodes(&self, el: &Element) -> &[u32] {
        &self.element_nodes[el.start..el.start + el.len as usize]
    }
}

/// Node tag → index. Gmsh tags are usually dense (1..n): a vector then, a hash map for the
/// rare far-out tags, so that a million-node file needs no hashing.
#[derive(Default)]
struct NodeMap {
    dense: Vec<u32>,
    sparse: HashMap<u64, u32>,
    dense_limit: u64,
}

impl NodeMap {
    /// Prepare for about `n` nodes (only before the first insertion: the limit must not
    /// move). `n` comes from the file: it is clamped by the text length so that a bogus count
    /// cannot make us allocate more than a few times the file size.
    fn reserve(&mut self, n: usize, text_len: usize) {
        if self.dense.is_empty() && self.sparse.is_empty() {
            self.dense_limit = (n.min(text_len / 4) as u64).saturating_mul(2) + 1024;
        }
    }

    /// Insert; false if the tag was already there.
    fn insert(&mut self, tag: u64, idx: u32) -> bool {
        if tag < self.dense_limit {
            let t = tag as usize;
            if t >= self.dense.len() {
                self.dense.resize(t + 1, u32::MAX);
            }
            let fresh = self.dense[t] == u32::MAX;
            if fresh {
                self.dense[t] = idx;
            }
            fresh
        } else {
            self.sparse.insert(tag, idx).is_none()
        }
    }

    fn get(&self, tag: u64) -> Option<u32> {
        if tag < self.dense_limit {
            self.dense
                .get(tag as usize)
                .copied()
                .filter(|&i| i != u32::MAX)
        } else {
            self.sparse.get(&tag).copied()
        }
    }
}

/// The error for the bytes of a file that are not UTF-8 text: a binary Gmsh file gets a
/// message saying that ASCII is needed, a UTF-16 file says so, anything else gets the line
/// and column of the first byte that is not UTF-8.
pub fn explain_non_utf8(file: &str, bytes: &[u8], e: std::str::Utf8Error) -> Error {
    let at = e.valid_up_to();
    let before = &bytes[..at];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    // `before` is valid UTF-8: count characters, not bytes.
    let column = std::str::from_utf8(&before[line_start..]).map_or(0, |s| s.chars().count()) + 1;
    let parse = |line, column, message: String| Error::Parse {
        file: file.to_string(),
        line,
        column,
        message,
    };
    if bytes.starts_with(b"$MeshFormat") {
        return parse(2, 0, BINARY_MSH.into());
    }
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return parse(
            1,
            1,
            "the file is UTF-16 text; save it as UTF-8 (or ASCII)".into(),
        );
    }
    parse(
        line,
        column,
        format!(
            "not a UTF-8 text file: byte 0x{:02X} (byte offset {at}) is not valid UTF-8; input \
             files must be UTF-8 or ASCII text (convert a Latin-1 file, e.g. `iconv -f latin1 \
             -t utf-8`)",
            bytes.get(at).copied().unwrap_or(0)
        ),
    )
}

/// The error for a file that could not be read as text: a binary Gmsh file gets a message
/// saying that ASCII is needed; anything else is reported as the I/O error it is.
pub fn explain_read_error(path: &std::path::Path, e: std::io::Error) -> Error {
    if e.kind() == std::io::ErrorKind::InvalidData {
        let mut head = [0u8; 64];
        let n = std::fs::File::open(path)
            .and_then(|mut f| std::io::Read::read(&mut f, &mut head))
            .unwrap_or(0);
        if head[..n].starts_with(b"$MeshFormat") {
            return Error::Parse {
                file: path.display().to_string(),
                line: 2,
                column: 0,
                message: BINARY_MSH.into(),
            };
        }
        return Error::io(
            path,
            std::io::Error::new(
                e.kind(),
                "not a text file (invalid UTF-8); input files must be text",
            ),
        );
    }
    Error::io(path, e)
}

const BINARY_MSH: &str = "binary .msh files are not supported: save the mesh as ASCII (Gmsh \
     option Mesh.Binary = 0, e.g. `gmsh -1 file.geo -setnumber Mesh.Binary 0`, or uncheck \
     'Binary' in the File > Export options)";

// ---------------------------------------------------------------------------------------
// Tokens with positions.

struct Tokens<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
    line_start: usize,
    file: &'a str,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str, file: &'a str) -> Self {
        Tokens {
            text,
            pos: 0,
            line: 1,
            line_start: 0,
            file,
        }
    }

    fn err_at(&self, line: usize, column: usize, message: String) -> Error {
        Error::Parse {
            file: self.file.to_string(),
            line,
            column,
            message,
        }
    }

    /// An error at the current position.
    fn err(&self, message: String) -> Error {
        self.err_at(self.line, self.pos - self.line_start + 1, message)
    }

    /// `n` (a count read from the file) bounded by what the rest of the text can hold, for
    /// reserving memory: a bogus count must give an error, not an allocation failure.
    fn cap(&self, n: usize) -> usize {
        n.min((self.text.len() - self.pos) / 2 + 1)
    }

    /// The next whitespace-separated token with its line and column, or None at the end.
    fn next(&mut self) -> Option<(&'a str, usize, usize)> {
        let b = self.text.as_bytes();
        while self.pos < b.len() && b[self.pos].is_ascii_whitespace() {
            if b[self.pos] == b'\n' {
                self.line += 1;
                self.line_start = self.pos + 1;
            }
            self.pos += 1;
        }
        if self.pos >= b.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < b.len() && !b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        Some((
            &self.text[start..self.pos],
            self.line,
            start - self.line_start + 1,
        ))
    }

    fn token(&mut self, what: &str) -> Result<(&'a str, usize, usize)> {
        self.next()
            .ok_or_else(|| self.err(format!("unexpected end of file: expected {what}")))
    }

    fn int<T: std::str::FromStr>(&mut self, what: &str) -> Result<T> {
        let (tok, line, col) = self.token(what)?;
        tok.parse::<T>().map_err(|_| {
            self.err_at(
                line,
                col,
                format!("expected {what} (an integer), found '{tok}'"),
            )
        })
    }

    fn real(&mut self, what: &str) -> Result<f64> {
        let (tok, line, col) = self.token(what)?;
        let v = tok.parse::<f64>().map_err(|_| {
            self.err_at(
                line,
                col,
                format!("expected {what} (a number), found '{tok}'"),
            )
        })?;
        if !v.is_finite() {
            return Err(self.err_at(line, col, format!("{what} is not finite: '{tok}'")));
        }
        Ok(v)
    }

    /// The rest of the current line (for quoted names), trimmed.
    fn rest_of_line(&mut self) -> &'a str {
        let b = self.text.as_bytes();
        let start = self.pos;
        while self.pos < b.len() && b[self.pos] != b'\n' {
            self.pos += 1;
        }
        self.text[start..self.pos].trim()
    }

    /// Expect the section end marker `$End<name>`.
    fn end_section(&mut self, name: &str) -> Result<()> {
        let want = format!("$End{name}");
        let (tok, line, col) = self.token(&want)?;
        if tok != want {
            return Err(self.err_at(line, col, format!("expected {want}, found '{tok}'")));
        }
        Ok(())
    }

    /// Skip to just after `$End<name>`.
    fn skip_section(&mut self, name: &str, line: usize) -> Result<()> {
        let want = format!("$End{name}");
        while let Some((tok, _, _)) = self.next() {
            if tok == want {
                return Ok(());
            }
        }
        Err(self.err_at(line, 1, format!("section ${name} has no {want}")))
    }
}

// ---------------------------------------------------------------------------------------
// Sections.

fn read_file(text: &str, file: &str) -> Result<MshFile> {
    let mut t = Tokens::new(text, file);
    let mut version = None;
    let mut msh = MshFile {
        node_index: NodeMap::default(),
        points: Vec::new(),
        node_tags: Vec::new(),
        elements: Vec::new(),
        element_nodes: Vec::new(),
        physical_names: HashMap::new(),
    };
    // (dimension, entity tag) → physical tags (MSH 4.1).
    let mut entities: HashMap<(i32, i64), Vec<i64>> = HashMap::new();
    let mut saw_nodes = false;
    while let Some((tok, line, col)) = t.next() {
        let Some(name) = tok.strip_prefix('$') else {
            return Err(t.err_at(
                line,
                col,
                format!("expected a section such as $Nodes, found '{tok}'"),
            ));
        };
        match name {
            "MeshFormat" => version = Some(mesh_format(&mut t, line)?),
            "PhysicalNames" => physical_names(&mut t, &mut msh)?,
            "Entities" => {
                require_version(version, &t, name, line, col)?;
                entities = read_entities(&mut t)?;
            }
            "PartitionedEntities" => {
                return Err(t.err_at(
                    line,
                    col,
                    "partitioned meshes are not supported: save the mesh unpartitioned".into(),
                ))
            }
            "Nodes" => {
                match require_version(version, &t, name, line, col)? {
                    Version::V22 => nodes_v22(&mut t, &mut msh)?,
                    Version::V41 => nodes_v41(&mut t, &mut msh)?,
                }
                saw_nodes = true;
            }
            "Elements" => match require_version(version, &t, name, line, col)? {
                Version::V22 => elements_v22(&mut t, &mut msh)?,
                Version::V41 => elements_v41(&mut t, &mut msh, &entities)?,
            },
            _ => t.skip_section(name, line)?,
        }
    }
    if version.is_none() {
        return Err(t.err_at(1, 1, "no $MeshFormat section: not a Gmsh .msh file".into()));
    }
    if !saw_nodes {
        return Err(t.err_at(t.line, 1, "no $Nodes section".into()));
    }
    Ok(msh)
}

fn require_version(
    v: Option<Version>,
    t: &Tokens,
    name: &str,
    line: usize,
    col: usize,
) -> Result<Version> {
    v.ok_or_else(|| {
        t.err_at(
            line,
            col,
            format!("${name} before $MeshFormat: not a Gmsh .msh file"),
        )
    })
}

fn mesh_format(t: &mut Tokens, line: usize) -> Result<Version> {
    let (ver, vl, vc) = t.token("the format version")?;
    let file_type: i64 = t.int("the file type (0 = ASCII, 1 = binary)")?;
    let _data_size: i64 = t.int("the data size")?;
    if file_type != 0 {
        return Err(t.err_at(line + 1, 1, BINARY_MSH.into()));
    }
    let version = match ver {
        "2" | "2.0" | "2.1" | "2.2" => Version::V22,
        "4.1" => Version::V41,
        other => {
            return Err(t.err_at(
                vl,
                vc,
                format!(
                    "MSH version {other} is not supported: save as MSH 4.1 or 2.2 ASCII \
                     (gmsh option Mesh.MshFileVersion)"
                ),
            ))
        }
    };
    t.end_section("MeshFormat")?;
    Ok(version)
}

fn physical_names(t: &mut Tokens, msh: &mut MshFile) -> Result<()> {
    let n: usize = t.int("the number of physical names")?;
    for _ in 0..n {
        let dim: i64 = t.int("the dimension of a physical name")?;
        let tag: i64 = t.int("the tag of a physical name")?;
        let line = t.line;
        let raw = t.rest_of_line();
        let name = raw
            .strip_prefix('"')
            .and_then(|s| s.strip_suffix('"'))
            .ok_or_else(|| {
                t.err_at(
                    line,
                    1,
                    format!("expected a quoted physical name, found '{raw}'"),
                )
            })?;
        msh.physical_names.insert((dim, tag), name.to_string());
    }
    t.end_section("PhysicalNames")
}

/// MSH 4.1 `$Entities`: the physical tags of every point, curve, surface and volume.
fn read_entities(t: &mut Tokens) -> Result<HashMap<(i32, i64), Vec<i64>>> {
    let counts: [usize; 4] = [
        t.int("the number of point entities")?,
        t.int("the number of curve entities")?,
        t.int("the number of surface entities")?,
        t.int("the number of volume entities")?,
    ];
    let mut map = HashMap::new();
    for (dim, &n) in counts.iter().enumerate() {
        for _ in 0..n {
            let tag: i64 = t.int("an entity tag")?;
            // A point has its coordinates, the others a bounding box.
            let n_coords = if dim == 0 { 3 } else { 6 };
            for _ in 0..n_coords {
                t.real("an entity coordinate")?;
            }
            let n_phys: usize = t.int("the number of physical tags")?;
            let mut phys = Vec::with_capacity(t.cap(n_phys));
            for _ in 0..n_phys {
                phys.push(t.int::<i64>("a physical tag")?);
            }
            if dim > 0 {
                let n_bound: usize = t.int("the number of bounding entities")?;
                for _ in 0..n_bound {
                    t.int::<i64>("a bounding entity tag")?;
                }
            }
            map.insert((dim as i32, tag), phys);
        }
    }
    t.end_section("Entities")?;
    Ok(map)
}

fn add_node(
    t: &Tokens,
    msh: &mut MshFile,
    tag: u64,
    p: Point,
    z: f64,
    line: usize,
    col: usize,
) -> Result<()> {
    if z != 0.0 {
        return Err(t.err_at(
            line,
            col,
            format!("node {tag} has z = {z}: quadpave reads planar meshes in the plane z = 0"),
        ));
    }
    let idx = msh.points.len() as u32;
    if !msh.node_index.insert(tag, idx) {
        return Err(t.err_at(line, col, format!("node {tag} is defined twice")));
    }
    msh.points.push(p);
    msh.node_tags.push(tag);
    Ok(())
}

fn nodes_v22(t: &mut Tokens, msh: &mut MshFile) -> Result<()> {
    let n: usize = t.int("the number of nodes")?;
    msh.node_index.reserve(n, t.text.len());
    let n_cap = t.cap(n);
    msh.points.reserve(n_cap);
    msh.node_tags.reserve(n_cap);
    for _ in 0..n {
        let tag: u64 = t.int("a node number")?;
        let line = t.line;
        let x = t.real("a node's x coordinate")?;
        let y = t.real("a node's y coordinate")?;
        let z = t.real("a node's z coordinate")?;
        add_node(t, msh, tag, Point::new(x, y), z, line, 1)?;
    }
    t.end_section("Nodes")
}

fn nodes_v41(t: &mut Tokens, msh: &mut MshFile) -> Result<()> {
    let blocks: usize = t.int("the number of node blocks")?;
    let n: usize = t.int("the number of nodes")?;
    let _min: u64 = t.int("the minimum node tag")?;
    let _max: u64 = t.int("the maximum node tag")?;
    msh.node_index.reserve(n, t.text.len());
    let n_cap = t.cap(n);
    msh.points.reserve(n_cap);
    msh.node_tags.reserve(n_cap);
    for _ in 0..blocks {
        let entity_dim: usize = t.int("the entity dimension of a node block")?;
        let _entity: i64 = t.int("the entity tag of a node block")?;
        let parametric: u8 = t.int("the parametric flag of a node block")?;
        let count: usize = t.int("the number of nodes in the block")?;
        let mut tags = Vec::with_capacity(t.cap(count));
        for _ in 0..count {
            tags.push(t.int::<u64>("a node tag")?);
        }
        let n_params = if parametric != 0 { entity_dim } else { 0 };
        for &tag in &tags {
            let x = t.real("a node's x coordinate")?;
            let line = t.line;
            let y = t.real("a node's y coordinate")?;
            let z = t.real("a node's z coordinate")?;
            for _ in 0..n_params {
                t.real("a node's parametric coordinate")?;
            }
            add_node(t, msh, tag, Point::new(x, y), z, line, 1)?;
        }
    }
    if msh.points.len() != n {
        return Err(t.err(format!(
            "$Nodes announces {n} nodes but its blocks hold {}",
            msh.points.len()
        )));
    }
    t.end_section("Nodes")
}

/// Read `nn` node tags of an element, resolved to indices; returns where they start.
fn element_nodes(t: &mut Tokens, msh: &mut MshFile, nn: usize) -> Result<usize> {
    let start = msh.element_nodes.len();
    for _ in 0..nn {
        let (tok, line, col) = t.token("an element node")?;
        let tag: u64 = tok.parse().map_err(|_| {
            t.err_at(
                line,
                col,
                format!("expected an element node (an integer), found '{tok}'"),
            )
        })?;
        let idx = msh.node_index.get(tag).ok_or_else(|| {
            t.err_at(
                line,
                col,
                format!("element uses node {tag}, which is not in $Nodes"),
            )
        })?;
        msh.element_nodes.push(idx);
    }
    Ok(start)
}

fn elements_v22(t: &mut Tokens, msh: &mut MshFile) -> Result<()> {
    let n: usize = t.int("the number of elements")?;
    msh.elements.reserve(t.cap(n));
    for _ in 0..n {
        let _id: u64 = t.int("an element number")?;
        let line = t.line;
        let (code_tok, cl, cc) = t.token("an element type")?;
        let code: u32 = code_tok.parse().map_err(|_| {
            t.err_at(
                cl,
                cc,
                format!("expected an element type, found '{code_tok}'"),
            )
        })?;
        let ntags: usize = t.int("the number of element tags")?;
        let mut physical = 0;
        for k in 0..ntags {
            let v: i64 = t.int("an element tag")?;
            if k == 0 {
                physical = v;
            }
        }
        let nn = ElementType::node_count(code)
            .ok_or_else(|| t.err_at(cl, cc, format!("unknown element type {code}")))?;
        let start = element_nodes(t, msh, nn)?;
        msh.elements.push(Element {
            kind: ElementType::from_code(code),
            physical,
            start,
            len: nn as u8,
            line,
        });
    }
    t.end_section("Elements")
}

fn elements_v41(
    t: &mut Tokens,
    msh: &mut MshFile,
    entities: &HashMap<(i32, i64), Vec<i64>>,
) -> Result<()> {
    let blocks: usize = t.int("the number of element blocks")?;
    let n: usize = t.int("the number of elements")?;
    let _min: u64 = t.int("the minimum element tag")?;
    let _max: u64 = t.int("the maximum element tag")?;
    msh.elements.reserve(t.cap(n));
    for _ in 0..blocks {
        let dim: i32 = t.int("the entity dimension of an element block")?;
        let entity: i64 = t.int("the entity tag of an element block")?;
        let (code_tok, cl, cc) = t.token("an element type")?;
        let code: u32 = code_tok.parse().map_err(|_| {
            t.err_at(
                cl,
                cc,
                format!("expected an element type, found '{code_tok}'"),
            )
        })?;
        let count: usize = t.int("the number of elements in the block")?;
        let nn = ElementType::node_count(code)
            .ok_or_else(|| t.err_at(cl, cc, format!("unknown element type {code}")))?;
        let physical = entities
            .get(&(dim, entity))
            .and_then(|p| p.first().copied())
            .unwrap_or(0);
        for _ in 0..count {
            let _id: u64 = t.int("an element tag")?;
            let line = t.line;
            let start = element_nodes(t, msh, nn)?;
            msh.elements.push(Element {
                kind: ElementType::from_code(code),
                physical,
                start,
                len: nn as u8,
                line,
            });
        }
    }
    t.end_section("Elements")
}

// ---------------------------------------------------------------------------------------
// Boundary.

/// A domain from a 1D boundary mesh; physical names become tags.
pub fn read_boundary(text: &str, file: &str) -> Result<Domain> {
    let msh = read_file(text, file)?;
    let err = |line: usize, message: String| Error::Parse {
        file: file.to_string(),
        line,
        column: 0,
        message,
    };
    let edges = boundary_edges(&msh, &err)?;
    let loops = chain_edges(&msh, &edges, &err)?;
    let mut domain = Domain {
        name: String::new(),
        region: region_name(&msh),
        loops: Vec::with_capacity(loops.len()),
        tags: Vec::new(),
    };
    let outer = outer_loop(&msh, &loops, &edges, &err)?;
    let order: Vec<usize> = std::iter::once(outer)
        .chain((0..loops.len()).filter(|&l| l != outer))
        .collect();
    for (k, &l) in order.iter().enumerate() {
        let default = if k == 0 {
            "outer".to_string()
        } else {
            format!("hole{k}")
        };
        let edge_tags: Vec<TagId> = loops[l]
            .edges
            .iter()
            .map(|&e| match edges[e].physical {
                0 => domain.tag_id(&default),
                p => {
                    let name = msh
                        .physical_names
                        .get(&(1, p))
                        .cloned()
                        .unwrap_or_else(|| format!("physical{p}"));
                    domain.tag_id(&name)
                }
            })
            .collect();
        let points = loops[l]
            .nodes
            .iter()
            .map(|&n| msh.points[n as usize])
            .collect();
        domain.loops.push(BoundaryLoop { points, edge_tags });
    }
    domain.orient();
    Ok(domain)
}

/// A boundary edge: node indices, physical tag, line of its element.
struct Edge {
    a: u32,
    b: u32,
    physical: i64,
    line: usize,
}

struct Chain {
    nodes: Vec<u32>,
    edges: Vec<usize>,
}

/// The distinct line elements as edges (an edge listed twice keeps its first physical tag).
fn boundary_edges(msh: &MshFile, err: &impl Fn(usize, String) -> Error) -> Result<Vec<Edge>> {
    let mut edges = Vec::new();
    let mut seen: HashMap<(u32, u32), usize> = HashMap::new();
    for el in &msh.elements {
        match el.kind {
            ElementType::Line2 => {
                let (a, b) = (msh.nodes(el)[0], msh.nodes(el)[1]);
                if a == b {
                    return Err(err(
                        el.line,
                        format!(
                            "line element joins node {} to itself",
                            msh.node_tags[a as usize]
                        ),
                    ));
                }
                if seen.insert((a.min(b), a.max(b)), edges.len()).is_none() {
                    edges.push(Edge {
                        a,
                        b,
                        physical: el.physical,
                        line: el.line,
                    });
                }
            }
            ElementType::Other(code) if ElementType::dim(code) == Some(1) => {
                return Err(err(
                    el.line,
                    format!(
                        "element type {code} is a higher-order line: write a first-order mesh \
                         (gmsh -order 1), whose boundary is 2-node lines"
                    ),
                ))
            }
            _ => {}
        }
    }
    if edges.is_empty() {
        return Err(err(
            0,
            "no line elements (type 1): expected a 1D boundary mesh (gmsh -1); if physical groups \
             are defined, the boundary curves must be in one (or set Mesh.SaveAll = 1)"
                .into(),
        ));
    }
    Ok(edges)
}

/// Chain edges into closed loops: every node on a line must be on exactly two.
fn chain_edges(
    msh: &MshFile,
    edges: &[Edge],
    err: &impl Fn(usize, String) -> Error,
) -> Result<Vec<Chain>> {
    let tag = |n: u32| msh.node_tags[n as usize];
    let mut incident: HashMap<u32, Vec<usize>> = HashMap::new();
    for (e, edge) in edges.iter().enumerate() {
        incident.entry(edge.a).or_default().push(e);
        incident.entry(edge.b).or_default().push(e);
    }
    // Report problems in file order (lowest element line first) for determinism.
    let mut bad: Vec<(usize, String)> = incident
        .iter()
        .filter(|(_, inc)| inc.len() != 2)
        .map(|(&n, inc)| {
            let lines: Vec<String> = inc.iter().map(|&e| edges[e].line.to_string()).collect();
            let first = inc.iter().map(|&e| edges[e].line).min().unwrap_or(0);
            let msg = if inc.len() == 1 {
                format!(
                    "open boundary: node {} is the end of only one line element (line {}); the \
                     boundary must be closed loops",
                    tag(n),
                    lines.join(", ")
                )
            } else {
                format!(
                    "branching boundary: node {} is on {} line elements (lines {}); each \
                     boundary node must be on exactly two",
                    tag(n),
                    inc.len(),
                    lines.join(", ")
                )
            };
            (first, msg)
        })
        .collect();
    bad.sort();
    if let Some((line, msg)) = bad.into_iter().next() {
        return Err(err(line, msg));
    }
    let mut used = vec![false; edges.len()];
    let mut chains = Vec::new();
    for e0 in 0..edges.len() {
        if used[e0] {
            continue;
        }
        let start = edges[e0].a;
        let (mut n, mut e) = (start, e0);
        let mut chain = Chain {
            nodes: Vec::new(),
            edges: Vec::new(),
        };
        loop {
            used[e] = true;
            chain.nodes.push(n);
            chain.edges.push(e);
            n = if edges[e].a == n {
                edges[e].b
            } else {
                edges[e].a
            };
            if n == start {
                break;
            }
            let inc = &incident[&n];
            e = if inc[0] == e { inc[1] } else { inc[0] };
        }
        chains.push(chain);
    }
    Ok(chains)
}

/// The loop that encloses all others (largest area); every other loop must be inside it.
fn outer_loop(
    msh: &MshFile,
    loops: &[Chain],
    edges: &[Edge],
    err: &impl Fn(usize, String) -> Error,
) -> Result<usize> {
    let pts: Vec<Vec<Point>> = loops
        .iter()
        .map(|c| c.nodes.iter().map(|&n| msh.points[n as usize]).collect())
        .collect();
    let outer = (0..loops.len())
        .max_by(|&i, &j| {
            signed_area(&pts[i])
                .abs()
                .total_cmp(&signed_area(&pts[j]).abs())
        })
        .unwrap_or(0);
    let inner: Vec<usize> = (0..loops.len()).filter(|&l| l != outer).collect();
    let probes: Vec<Point> = inner.iter().map(|&l| pts[l][0]).collect();
    let located = locate_points(&probes, &pts[outer]);
    for (&l, &loc) in inner.iter().zip(&located) {
        if loc != PointLocation::Inside {
            let line = edges[loops[l].edges[0]].line;
            let p = pts[l][0];
            return Err(err(
                line,
                format!(
                    "the boundary loop through ({}, {}) (elements from line {line}) is not inside \
                     the outer loop; quadpave meshes one region bounded by one outer loop",
                    p.x, p.y
                ),
            ));
        }
    }
    Ok(outer)
}

/// The name of the one surface physical group, if there is exactly one.
fn region_name(msh: &MshFile) -> String {
    let mut surfaces = msh.physical_names.iter().filter(|((d, _), _)| *d == 2);
    match (surfaces.next(), surfaces.next()) {
        (Some((_, name)), None) => name.clone(),
        _ => "domain".to_string(),
    }
}

// ---------------------------------------------------------------------------------------
// Quads.

/// The quads of a 2D mesh.
pub fn read_quads(text: &str, file: &str) -> Result<ReadMesh> {
    let msh = read_file(text, file)?;
    let err = |line: usize, message: String| Error::Parse {
        file: file.to_string(),
        line,
        column: 0,
        message,
    };
    let mut quads_old: Vec<[u32; 4]> = Vec::new();
    let mut other = 0usize;
    for el in &msh.elements {
        match el.kind {
            ElementType::Quad4 => {
                let n = msh.nodes(el);
                quads_old.push([n[0], n[1], n[2], n[3]]);
            }
            ElementType::Triangle3 => other += 1,
            ElementType::Other(code) if ElementType::dim(code) == Some(2) => other += 1,
            _ => {}
        }
    }
    if quads_old.is_empty() {
        return Err(err(
            0,
            format!(
                "no quadrangles (element type 3) in this mesh{}",
                if other > 0 {
                    format!(" ({other} other 2D elements, e.g. triangles)")
                } else {
                    String::new()
                }
            ),
        ));
    }
    // Dense numbering in the order of the file's nodes, keeping only the quads' nodes.
    let mut used = vec![false; msh.points.len()];
    for q in &quads_old {
        for &n in q {
            used[n as usize] = true;
        }
    }
    let mut new_index = vec![u32::MAX; msh.points.len()];
    let mut points = Vec::new();
    for (i, &u) in used.iter().enumerate() {
        if u {
            new_index[i] = points.len() as u32;
            points.push(msh.points[i]);
        }
    }
    let quads = quads_old
        .iter()
        .map(|q| {
            let q = q.map(|n| new_index[n as usize]);
            let corners = q.map(|n| points[n as usize]);
            if signed_area(&corners) < 0.0 {
                [q[0], q[3], q[2], q[1]]
            } else {
                q
            }
        })
        .collect();
    Ok(ReadMesh {
        points,
        quads,
        other_elements: other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture(name: &str) -> String {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/input")
            .join(name);
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    fn expected() -> serde_json::Value {
        serde_json::from_str(&fixture("gmsh_expected.json")).unwrap()
    }

    fn parse_err<T>(res: Result<T>) -> (usize, String) {
        match res.map(|_| ()) {
            Err(Error::Parse { line, message, .. }) => (line, message),
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    /// Number of edges per tag name.
    fn edges_per_tag(d: &Domain) -> HashMap<String, usize> {
        let mut m = HashMap::new();
        for l in &d.loops {
            for &t in &l.edge_tags {
                *m.entry(d.tags[t as usize].clone()).or_insert(0) += 1;
            }
        }
        m
    }

    /// Every coordinate of the `$Nodes` section parsed independently, as bit patterns.
    fn node_bits_v22(text: &str) -> Vec<(u64, u64)> {
        let s = &text[text.find("$Nodes").unwrap()..text.find("$EndNodes").unwrap()];
        s.lines()
            .skip(2)
            .map(|l| {
                let t: Vec<f64> = l
                    .split_whitespace()
                    .skip(1)
                    .map(|v| v.parse().unwrap())
                    .collect();
                (t[0].to_bits(), t[1].to_bits())
            })
            .collect()
    }

    #[test]
    fn gmsh_boundary_tags_and_exact_nodes() {
        let exp = &expected()["boundary"];
        for name in ["gmsh_boundary_v22.msh", "gmsh_boundary_v41.msh"] {
            let text = fixture(name);
            let d = read_boundary(&text, name).unwrap();
            crate::validate::validate(&d).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(d.loops.len(), 2, "{name}");
            assert_eq!(d.region, "fluid");
            assert_eq!(
                d.node_count() as u64,
                exp["nodes"].as_u64().unwrap(),
                "{name}"
            );
            let per_tag = edges_per_tag(&d);
            for (group, count) in exp["edges_per_group"].as_object().unwrap() {
                assert_eq!(
                    per_tag.get(group).copied(),
                    Some(count.as_u64().unwrap() as usize),
                    "{name}: {group}"
                );
            }
            assert_eq!(per_tag.len(), 4, "{name}: {per_tag:?}");
            // The hole is the cylinder, the outer loop carries the other three groups.
            let hole_tags: Vec<&str> = d.loops[1]
                .edge_tags
                .iter()
                .map(|&t| d.tags[t as usize].as_str())
                .collect();
            assert!(hole_tags.iter().all(|&t| t == "cylinder"), "{name}");
            // Tags on the right edges: every inlet edge lies on x = 0, every outlet on x = 4.
            for l in &d.loops {
                let n = l.len();
                for i in 0..n {
                    let (a, b) = (l.points[i], l.points[(i + 1) % n]);
                    match d.tags[l.edge_tags[i] as usize].as_str() {
                        "inlet" => {
                            assert!(a.x == 0.0 && b.x == 0.0, "{name}: inlet edge {a:?}-{b:?}")
                        }
                        "outlet" => {
                            assert!(a.x == 4.0 && b.x == 4.0, "{name}: outlet edge {a:?}-{b:?}")
                        }
                        "walls" => assert!(a.y == b.y && (a.y == 0.0 || a.y == 2.0), "{name}"),
                        "cylinder" => {
                            assert!(((a.x - 1.2).hypot(a.y - 1.0) - 0.4).abs() < 1e-12, "{name}")
                        }
                        t => panic!("{name}: unexpected tag {t}"),
                    }
                }
            }
            let (sx, sy) = d
                .boundary_points()
                .fold((0.0, 0.0), |(x, y), p| (x + p.x, y + p.y));
            assert!((sx - exp["sum_x"].as_f64().unwrap()).abs() < 1e-9, "{name}");
            assert!((sy - exp["sum_y"].as_f64().unwrap()).abs() < 1e-9, "{name}");
        }
        // Bit-exact: every node we kept is a node of the file as written.
        let text = fixture("gmsh_boundary_v22.msh");
        let file_nodes: std::collections::HashSet<(u64, u64)> =
            node_bits_v22(&text).into_iter().collect();
        let d = read_boundary(&text, "b").unwrap();
        for p in d.boundary_points() {
            assert!(
                file_nodes.contains(&(p.x.to_bits(), p.y.to_bits())),
                "{p:?} not in the file"
            );
        }
    }

    #[test]
    fn gmsh_quads_match_gmsh_report() {
        let exp = &expected()["quads"];
        let n_quads = exp["elements"]["Quadrilateral 4"].as_u64().unwrap() as usize;
        for name in ["gmsh_quads_v22.msh", "gmsh_quads_v41.msh"] {
            let m = read_quads(&fixture(name), name).unwrap();
            assert_eq!(m.quads.len(), n_quads, "{name}");
            assert_eq!(m.other_elements, 0, "{name}");
            assert_eq!(
                m.points.len() as u64,
                exp["quad_nodes"].as_u64().unwrap(),
                "{name}"
            );
            let mut area = 0.0;
            for q in &m.quads {
                let a = signed_area(&q.map(|n| m.points[n as usize]));
                assert!(a > 0.0, "{name}: quad {q:?} not counter-clockwise");
                area += a;
            }
            assert!(
                (area - exp["quad_area"].as_f64().unwrap()).abs() < 1e-12,
                "{name}: area {area}"
            );
            // Conforming: each interior edge in exactly two quads, in opposite directions.
            let mut dir: HashMap<(u32, u32), u32> = HashMap::new();
            for q in &m.quads {
                for i in 0..4 {
                    *dir.entry((q[i], q[(i + 1) % 4])).or_insert(0) += 1;
                }
            }
            assert!(
                dir.values().all(|&c| c == 1),
                "{name}: an edge is used twice in one direction"
            );
        }
    }

    #[test]
    fn mixed_mesh_counts_triangles() {
        let exp = &expected()["mixed"];
        let m = read_quads(&fixture("gmsh_mixed_v41.msh"), "mixed").unwrap();
        assert_eq!(
            m.quads.len() as u64,
            exp["elements"]["Quadrilateral 4"].as_u64().unwrap()
        );
        assert_eq!(
            m.other_elements as u64,
            exp["elements"]["Triangle 3"].as_u64().unwrap()
        );
        assert_eq!(m.points.len() as u64, exp["quad_nodes"].as_u64().unwrap());
    }

    /// A hand-written 2.2 file: nodes with sparse numbers, a clockwise quad, a triangle, a
    /// named and an unnamed physical curve.
    const HAND_V22: &str = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n\
        $PhysicalNames\n1\n1 7 \"left side\"\n$EndPhysicalNames\n\
        $Nodes\n5\n10 0 0 0\n20 1 0 0\n30 1 1 0\n40 0 1 0\n50 2 0 0\n$EndNodes\n\
        $Elements\n7\n\
        1 15 2 0 1 10\n\
        2 1 2 3 1 10 20\n3 1 2 3 1 20 30\n4 1 2 0 2 30 40\n5 1 2 7 3 40 10\n\
        6 3 2 1 1 10 40 30 20\n7 2 2 1 1 20 50 30\n$EndElements\n";

    #[test]
    fn hand_written_v22() {
        let d = read_boundary(HAND_V22, "h.msh").unwrap();
        assert_eq!(d.loops.len(), 1);
        assert_eq!(d.loops[0].len(), 4);
        let t = edges_per_tag(&d);
        assert_eq!(t.get("physical3"), Some(&2));
        assert_eq!(t.get("left side"), Some(&1));
        assert_eq!(t.get("outer"), Some(&1));
        // The "left side" edge is (0,1)-(0,0).
        let l = &d.loops[0];
        let i = l
            .edge_tags
            .iter()
            .position(|&g| d.tags[g as usize] == "left side")
            .unwrap();
        let (a, b) = (l.points[i], l.points[(i + 1) % 4]);
        assert!(a.x == 0.0 && b.x == 0.0);

        let m = read_quads(HAND_V22, "h.msh").unwrap();
        assert_eq!(m.quads.len(), 1);
        assert_eq!(m.other_elements, 1);
        assert_eq!(m.points.len(), 4, "node 50 is on the triangle only");
        assert!(signed_area(&m.quads[0].map(|n| m.points[n as usize])) > 0.0);
    }

    /// The same in 4.1, with physical groups through $Entities.
    const HAND_V41: &str = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n\
        $PhysicalNames\n2\n1 7 \"left side\"\n2 9 \"plate\"\n$EndPhysicalNames\n\
        $Entities\n0 2 1 0\n\
        1 0 0 0 1 1 0 1 3 0\n2 0 0 0 0 1 0 1 7 0\n\
        1 0 0 0 1 1 0 1 9 2 1 2\n$EndEntities\n\
        $Nodes\n2 4 10 40\n\
        1 1 0 3\n10\n20\n30\n0 0 0\n1 0 0\n1 1 0\n\
        1 2 1 1\n40\n0 1 0 0.5\n$EndNodes\n\
        $Elements\n3 5 1 5\n\
        1 1 1 3\n1 10 20\n2 20 30\n3 30 40\n\
        1 2 1 1\n4 40 10\n\
        2 1 3 1\n5 10 20 30 40\n$EndElements\n";

    #[test]
    fn hand_written_v41() {
        let d = read_boundary(HAND_V41, "h.msh").unwrap();
        assert_eq!(d.region, "plate");
        let t = edges_per_tag(&d);
        assert_eq!(t.get("physical3"), Some(&3));
        assert_eq!(t.get("left side"), Some(&1));
        let m = read_quads(HAND_V41, "h.msh").unwrap();
        assert_eq!((m.quads.len(), m.points.len(), m.other_elements), (1, 4, 0));
        assert_eq!(m.points[3], Point::new(0.0, 1.0));
    }

    /// Our own writer's output reads back exactly: points bit for bit, quads, and the
    /// boundary with its tags.
    #[test]
    fn round_trip_with_our_writer() {
        use crate::io::msh_write::{write, Version as W};
        use crate::io::write_util::fixtures::{grid, ring};
        for mesh in [grid(3, 2), ring(8, 2)] {
            for v in [W::V41, W::V22] {
                let text = write(&mesh, v);
                let m = read_quads(&text, "ours.msh").unwrap_or_else(|e| panic!("{v:?}: {e}"));
                assert_eq!(m.other_elements, 0);
                assert_eq!(m.points.len(), mesh.points.len(), "{v:?}");
                for (a, b) in m.points.iter().zip(&mesh.points) {
                    assert_eq!(
                        (a.x.to_bits(), a.y.to_bits()),
                        (b.x.to_bits(), b.y.to_bits()),
                        "{v:?}"
                    );
                }
                assert_eq!(m.quads, mesh.quads, "{v:?}");

                let d = read_boundary(&text, "ours.msh").unwrap_or_else(|e| panic!("{v:?}: {e}"));
                assert_eq!(d.node_count(), mesh.n_boundary_nodes, "{v:?}");
                assert_eq!(d.region, mesh.region, "{v:?}");
                // Each written boundary edge comes back with its tag name.
                let mut tag_of_edge = HashMap::new();
                for l in &d.loops {
                    let n = l.len();
                    for i in 0..n {
                        let (p, q) = (l.points[i], l.points[(i + 1) % n]);
                        tag_of_edge.insert(
                            (
                                (p.x.to_bits(), p.y.to_bits()),
                                (q.x.to_bits(), q.y.to_bits()),
                            ),
                            d.tags[l.edge_tags[i] as usize].clone(),
                        );
                    }
                }
                for (e, &t) in mesh.boundary_edges.iter().zip(&mesh.boundary_tags) {
                    let (p, q) = (mesh.points[e[0] as usize], mesh.points[e[1] as usize]);
                    let key = (
                        (p.x.to_bits(), p.y.to_bits()),
                        (q.x.to_bits(), q.y.to_bits()),
                    );
                    assert_eq!(
                        tag_of_edge.get(&key),
                        Some(&mesh.tag_names[t as usize]),
                        "{v:?}: edge {e:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn read_domain_end_to_end_and_binary_files() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/input");
        let d = crate::io::read_domain(&dir.join("gmsh_boundary_v41.msh")).unwrap();
        assert_eq!(d.name, "gmsh_boundary_v41");
        assert!(d.tags.contains(&"inlet".to_string()));
        // A real binary file written by Gmsh (not valid UTF-8).
        let err = crate::io::read_domain(&dir.join("gmsh_binary_v41.msh")).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("binary .msh files are not supported") && msg.contains("ASCII"),
            "{msg}"
        );
        assert!(msg.contains("gmsh_binary_v41.msh:2"), "{msg}");
    }

    /// Truncated and corrupted files give errors, never panics (nor huge allocations).
    #[test]
    fn corrupted_files_never_panic() {
        let mut rng = crate::testing::Rng::new(99);
        let mut rnd = |n: usize| rng.below(n);
        let junk = [b'0', b'7', b'-', b' ', b'\n', b'$', b'"', b'x', b'9', b'.'];
        for name in [
            "gmsh_boundary_v22.msh",
            "gmsh_boundary_v41.msh",
            "gmsh_mixed_v41.msh",
        ] {
            let text = fixture(name);
            for k in (0..text.len()).step_by(37) {
                let _ = read_boundary(&text[..k], name);
                let _ = read_quads(&text[..k], name);
            }
            for _ in 0..300 {
                let mut bytes = text.clone().into_bytes();
                for _ in 0..3 {
                    let i = rnd(bytes.len());
                    bytes[i] = junk[rnd(junk.len())];
                }
                let t = String::from_utf8(bytes).unwrap();
                let _ = read_boundary(&t, name);
                let _ = read_quads(&t, name);
            }
        }
        // Absurd counts.
        let huge = HAND_V22.replace("$Nodes\n5\n", "$Nodes\n999999999999999\n");
        assert!(read_boundary(&huge, "h").is_err());
        let far = HAND_V22.replace("10 0 0 0\n", "99999999999 0 0 0\n");
        assert!(read_boundary(&far, "h").is_err()); // node 10 is now missing
    }

    #[test]
    fn errors_are_located() {
        let bin = HAND_V22.replace("2.2 0 8", "2.2 1 8");
        let (line, msg) = parse_err(read_boundary(&bin, "b.msh"));
        assert!(msg.contains("binary") && msg.contains("ASCII"), "{msg}");
        assert_eq!(line, 2);
        let (_, msg) = parse_err(read_boundary(&HAND_V22.replace("2.2 0 8", "4 0 8"), "b"));
        assert!(msg.contains("MSH version 4 is not supported"), "{msg}");
        // Open chain: drop element 5 (the closing line).
        let open = HAND_V22
            .replace("5 1 2 7 3 40 10\n", "")
            .replace("$Elements\n7", "$Elements\n6");
        let (line, msg) = parse_err(read_boundary(&open, "b"));
        assert!(msg.contains("open boundary: node 10"), "{msg}");
        assert_eq!(line, 19);
        // Branching: an extra line 10-30.
        let branch = HAND_V22
            .replace("$Elements\n7", "$Elements\n8")
            .replace("$EndElements", "8 1 2 0 1 10 30\n$EndElements");
        let (_, msg) = parse_err(read_boundary(&branch, "b"));
        assert!(
            msg.contains("branching boundary: node 10 is on 3 line elements"),
            "{msg}"
        );
        let (line, msg) = parse_err(read_boundary(
            &HAND_V22.replace("30 1 1 0", "30 1 x 0"),
            "b",
        ));
        assert!(msg.contains("'x'"), "{msg}");
        assert_eq!(line, 12);
        let (line, msg) = parse_err(read_boundary(
            &HAND_V22.replace("3 1 2 3 1 20 30", "3 1 2 3 1 20 31"),
            "b",
        ));
        assert!(msg.contains("node 31, which is not in $Nodes"), "{msg}");
        assert_eq!(line, 20);
        let (_, msg) = parse_err(read_boundary(
            &HAND_V22.replace("50 2 0 0", "50 2 0 0.5"),
            "b",
        ));
        assert!(msg.contains("z = 0.5"), "{msg}");
        let (_, msg) = parse_err(read_boundary("$Nodes\n0\n$EndNodes\n", "b"));
        assert!(msg.contains("before $MeshFormat"), "{msg}");
        let (_, msg) = parse_err(read_quads(&fixture("gmsh_boundary_v41.msh"), "b"));
        assert!(msg.contains("no quadrangles"), "{msg}");
        let tri_only = HAND_V22
            .replace("6 3 2 1 1 10 40 30 20\n", "")
            .replace("$Elements\n7", "$Elements\n6");
        let (_, msg) = parse_err(read_quads(&tri_only, "b"));
        assert!(msg.contains("1 other 2D elements"), "{msg}");
    }
}
