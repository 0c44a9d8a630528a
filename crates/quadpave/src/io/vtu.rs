//! VTK XML unstructured grid (`.vtu`): writer and quad reader.
//!
//! The writer produces ASCII VTU: points (z = 0, shortest-round-trip so they read back
//! exactly; node `i` of the mesh is point `i`), then cells: the quads (`VTK_QUAD`) in mesh
//! order followed by the boundary edges as lines (`VTK_LINE`). Cell data: `qeas`,
//! `min_angle`, `max_angle`, `scaled_jacobian` (0 on lines) and `boundary_tag` (−1 on quads,
//! the tag index on lines). The tag names are in the field data, one `Int32` array
//! `boundary_tag:<name>` holding the index per tag (numeric so that every VTU reader, meshio
//! included, accepts it), and in a comment at the top of the file.
//!
//! The reader takes the quads (and pixels) of any VTU: ASCII, inline base64 `binary`
//! (meshio's default) or `appended` data (base64 or raw), uncompressed or zlib-compressed,
//! UInt32 or UInt64 headers, either byte order, any number of pieces.

use crate::geom::{orient, Point};
use crate::io::write_util::{edge_tag, push_f32, push_f64, push_usize, xml_escape};
use crate::io::ReadMesh;
use crate::quality::quad_quality;
use crate::{Error, QuadMesh, Result};

/// VTK cell type numbers used here.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[repr(u8)]
enum CellType {
    Line = 3,
    Pixel = 8,
    Quad = 9,
}

/// Two-dimensional VTK cell types other than quads and pixels (counted, not read).
const OTHER_2D_TYPES: [i64; 13] = [5, 6, 7, 22, 23, 28, 30, 34, 36, 69, 70, 74, 75];

// ---------------------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------------------

/// Serialize a mesh as ASCII VTU (see the module doc).
pub fn write(mesh: &QuadMesh) -> String {
    let nq = mesh.quads.len();
    let nl = mesh.boundary_edges.len();
    let mut out = String::with_capacity(1024 + mesh.points.len() * 48 + nq * 110 + nl * 40);
    out.push_str("<?xml version=\"1.0\"?>\n");
    write_tag_comment(&mut out, mesh);
    out.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    );
    out.push_str("<UnstructuredGrid>\n");
    write_field_data(&mut out, mesh);
    out.push_str("<Piece NumberOfPoints=\"");
    push_usize(&mut out, mesh.points.len());
    out.push_str("\" NumberOfCells=\"");
    push_usize(&mut out, nq + nl);
    out.push_str("\">\n<Points>\n");
    out.push_str(
        "<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for p in &mesh.points {
        push_f64(&mut out, p.x);
        out.push(' ');
        push_f64(&mut out, p.y);
        out.push_str(" 0\n");
    }
    out.push_str("</DataArray>\n</Points>\n<Cells>\n");
    write_cells(&mut out, mesh);
    out.push_str("</Cells>\n");
    write_cell_data(&mut out, mesh);
    out.push_str("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    out
}

/// Human-readable list of the tags (`--` is not allowed inside an XML comment).
fn write_tag_comment(out: &mut String, mesh: &QuadMesh) {
    let clean = |s: &str| s.replace("--", "- -").replace(['\n', '\r'], " ");
    out.push_str("<!-- quadpave mesh of region '");
    out.push_str(&clean(&mesh.region));
    out.push_str("'. Cell data boundary_tag: -1 = quad");
    for (i, name) in mesh.tag_names.iter().enumerate() {
        out.push_str(&format!(", {i} = {}", clean(name)));
    }
    out.push_str(" -->\n");
}

fn write_field_data(out: &mut String, mesh: &QuadMesh) {
    if mesh.tag_names.is_empty() {
        return;
    }
    out.push_str("<FieldData>\n");
    for (i, name) in mesh.tag_names.iter().enumerate() {
        out.push_str("<DataArray type=\"Int32\" Name=\"boundary_tag:");
        out.push_str(&xml_escape(name));
        out.push_str("\" NumberOfTuples=\"1\" format=\"ascii\">");
        push_usize(out, i);
        out.push_str("</DataArray>\n");
    }
    out.push_str("</FieldData>\n");
}

fn write_cells(out: &mut String, mesh: &QuadMesh) {
    out.push_str("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for q in &mesh.quads {
        for (i, &n) in q.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            push_usize(out, n as usize);
        }
        out.push('\n');
    }
    for e in &mesh.boundary_edges {
        push_usize(out, e[0] as usize);
        out.push(' ');
        push_usize(out, e[1] as usize);
        out.push('\n');
    }
    out.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    let mut off = 0;
    let sizes = std::iter::repeat_n(4, mesh.quads.len())
        .chain(std::iter::repeat_n(2, mesh.boundary_edges.len()));
    for (i, s) in sizes.enumerate() {
        off += s;
        push_usize(out, off);
        out.push(if i % 16 == 15 { '\n' } else { ' ' });
    }
    out.push_str("\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    push_repeated(out, &(CellType::Quad as u8).to_string(), mesh.quads.len());
    push_repeated(
        out,
        &(CellType::Line as u8).to_string(),
        mesh.boundary_edges.len(),
    );
    out.push_str("</DataArray>\n");
}

/// `n` copies of `value`, 32 per line.
fn push_repeated(out: &mut String, value: &str, n: usize) {
    for i in 0..n {
        out.push_str(value);
        out.push(if i % 32 == 31 || i + 1 == n {
            '\n'
        } else {
            ' '
        });
    }
}

/// A float cell value; 7 significant digits are plenty for quality measures and keep
/// 1e6-element files small. Non-finite values (degenerate input) become 0.
fn push_measure(out: &mut String, x: f64) {
    push_f32(out, if x.is_finite() { x as f32 } else { 0.0 });
}

fn write_cell_data(out: &mut String, mesh: &QuadMesh) {
    let quality: Vec<_> = mesh
        .quads
        .iter()
        // A bad index (hand-built mesh) gives a degenerate quad, not a panic.
        .map(|q| quad_quality(q.map(|n| mesh.points.get(n as usize).copied().unwrap_or_default())))
        .collect();
    let nl = mesh.boundary_edges.len();
    out.push_str("<CellData Scalars=\"qeas\">\n");
    type Measure = fn(&crate::quality::QuadQuality) -> f64;
    let measures: [(&str, Measure); 4] = [
        ("qeas", |q| q.qeas),
        ("min_angle", |q| q.min_angle),
        ("max_angle", |q| q.max_angle),
        ("scaled_jacobian", |q| q.scaled_jacobian),
    ];
    for (name, get) in measures {
        out.push_str(&format!(
            "<DataArray type=\"Float32\" Name=\"{name}\" format=\"ascii\">\n"
        ));
        for (i, q) in quality.iter().enumerate() {
            push_measure(out, get(q));
            out.push(if i % 8 == 7 { '\n' } else { ' ' });
        }
        out.push('\n');
        push_repeated(out, "0", nl);
        out.push_str("</DataArray>\n");
    }
    out.push_str("<DataArray type=\"Int32\" Name=\"boundary_tag\" format=\"ascii\">\n");
    push_repeated(out, "-1", mesh.quads.len());
    for i in 0..nl {
        match edge_tag(mesh, i) {
            Some(t) => push_usize(out, t),
            None => out.push_str("-1"),
        }
        out.push(if i % 32 == 31 || i + 1 == nl {
            '\n'
        } else {
            ' '
        });
    }
    out.push_str("</DataArray>\n</CellData>\n");
}

// ---------------------------------------------------------------------------------------
// Minimal XML tree (enough for VTK files: elements, attributes, text, comments)
// ---------------------------------------------------------------------------------------

struct Element<'a> {
    name: &'a str,
    attrs: Vec<(&'a str, String)>,
    children: Vec<Element<'a>>,
    /// Everything between the start and the end tag (for leaf elements: the data).
    text: &'a str,
    /// Byte offset of the start tag, for error locations.
    pos: usize,
}

impl<'a> Element<'a> {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| *k == name)
            .map(|(_, v)| v.as_str())
    }
    fn children_named<'s>(&'s self, name: &'s str) -> impl Iterator<Item = &'s Element<'a>> + 's {
        self.children.iter().filter(move |c| c.name == name)
    }
    fn child(&self, name: &str) -> Option<&Element<'a>> {
        self.children.iter().find(|c| c.name == name)
    }
}

/// Reading context: the file (for error messages) and its text.
struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    /// A parse error located at byte offset `pos`.
    fn err(&self, pos: usize, message: impl Into<String>) -> Error {
        let pos = pos.min(self.text.len());
        let before = &self.text.as_bytes()[..pos];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        let column = self.text[line_start..pos].chars().count() + 1;
        Error::Parse {
            file: self.file.to_string(),
            line,
            column,
            message: message.into(),
        }
    }
}

fn decode_entities(s: &str) -> String {
    if !s.contains('&') {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        rest = &rest[i..];
        let end = rest.find(';').unwrap_or(0);
        let ent = &rest[1..end.max(1)];
        let c = match ent {
            "amp" => Some('&'),
            "lt" => Some('<'),
            "gt" => Some('>'),
            "quot" => Some('"'),
            "apos" => Some('\''),
            _ if ent.starts_with("#x") => u32::from_str_radix(&ent[2..], 16)
                .ok()
                .and_then(char::from_u32),
            _ if ent.starts_with('#') => ent[1..].parse().ok().and_then(char::from_u32),
            _ => None,
        };
        match (end, c) {
            (e, Some(c)) if e > 0 => {
                out.push(c);
                rest = &rest[e + 1..];
            }
            _ => {
                out.push('&');
                rest = &rest[1..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// Parse the attributes of a start tag (the part after the name).
fn parse_attrs<'a>(ctx: &Ctx<'a>, s: &'a str, base: usize) -> Result<Vec<(&'a str, String)>> {
    let mut attrs = Vec::new();
    let mut rest = s.trim_start();
    while !rest.is_empty() {
        let here = base + (s.len() - rest.len());
        let eq = rest
            .find('=')
            .ok_or_else(|| ctx.err(here, "attribute without '=' in XML tag"))?;
        let name = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let quote = after.chars().next().filter(|&c| c == '"' || c == '\'');
        let quote = quote
            .ok_or_else(|| ctx.err(here, format!("attribute '{name}' value is not quoted")))?;
        let close = after[1..]
            .find(quote)
            .ok_or_else(|| ctx.err(here, format!("attribute '{name}' value is not closed")))?;
        attrs.push((name, decode_entities(&after[1..1 + close])));
        rest = after[close + 2..].trim_start();
    }
    Ok(attrs)
}

/// Find the `>` closing a tag that starts at `from` (quotes may contain `>`).
fn tag_end(text: &str, from: usize) -> Option<usize> {
    let mut quote = None;
    for (i, b) in text.as_bytes()[from..].iter().enumerate() {
        match (quote, *b) {
            (None, b'"') | (None, b'\'') => quote = Some(*b),
            (Some(q), b) if b == q => quote = None,
            (None, b'>') => return Some(from + i),
            _ => {}
        }
    }
    None
}

/// Parse a whole document into its root element.
fn parse_xml<'a>(ctx: &Ctx<'a>) -> Result<Element<'a>> {
    let text = ctx.text;
    let mut stack: Vec<(Element<'a>, usize)> = Vec::new();
    let mut root: Option<Element<'a>> = None;
    let mut i = 0;
    while let Some(off) = text[i..].find('<') {
        let j = i + off;
        let rest = &text[j..];
        let skip_to = |end: &str, what: &str| -> Result<usize> {
            rest.find(end)
                .map(|k| j + k + end.len())
                .ok_or_else(|| ctx.err(j, format!("unterminated {what}")))
        };
        if rest.starts_with("<!--") {
            i = skip_to("-->", "comment")?;
        } else if rest.starts_with("<?") {
            i = skip_to("?>", "processing instruction")?;
        } else if rest.starts_with("<![CDATA[") {
            i = skip_to("]]>", "CDATA section")?;
        } else if rest.starts_with("<!") {
            i = skip_to(">", "declaration")?;
        } else if let Some(r) = rest.strip_prefix("</") {
            let close = r
                .find('>')
                .ok_or_else(|| ctx.err(j, "unterminated end tag"))?;
            let name = r[..close].trim();
            let (mut el, content_start) = stack
                .pop()
                .ok_or_else(|| ctx.err(j, format!("end tag </{name}> without a start tag")))?;
            if el.name != name {
                return Err(ctx.err(j, format!("end tag </{name}> does not match <{}>", el.name)));
            }
            el.text = &text[content_start..j];
            i = j + 2 + close + 1;
            attach(&mut stack, &mut root, el, ctx, j)?;
        } else {
            let end = tag_end(text, j).ok_or_else(|| ctx.err(j, "unterminated tag"))?;
            let inner = &text[j + 1..end];
            let self_closing = inner.ends_with('/');
            let inner = inner.strip_suffix('/').unwrap_or(inner);
            let name_len = inner
                .find(|c: char| c.is_whitespace())
                .unwrap_or(inner.len());
            let name = &inner[..name_len];
            if name.is_empty() {
                return Err(ctx.err(j, "tag without a name"));
            }
            let attrs = parse_attrs(ctx, &inner[name_len..], j + 1 + name_len)?;
            let mut el = Element {
                name,
                attrs,
                children: Vec::new(),
                text: "",
                pos: j,
            };
            i = end + 1;
            if self_closing {
                attach(&mut stack, &mut root, el, ctx, j)?;
            } else if name == "AppendedData" {
                // Raw appended data may contain '<': take everything up to the last end tag.
                let close = text[i..]
                    .rfind("</AppendedData>")
                    .ok_or_else(|| ctx.err(j, "<AppendedData> is not closed"))?;
                el.text = &text[i..i + close];
                i += close + "</AppendedData>".len();
                attach(&mut stack, &mut root, el, ctx, j)?;
            } else {
                stack.push((el, i));
            }
        }
    }
    if let Some((el, _)) = stack.last() {
        return Err(ctx.err(el.pos, format!("<{}> is not closed", el.name)));
    }
    root.ok_or_else(|| ctx.err(0, "not an XML file (no root element)"))
}

fn attach<'a>(
    stack: &mut [(Element<'a>, usize)],
    root: &mut Option<Element<'a>>,
    el: Element<'a>,
    ctx: &Ctx<'a>,
    pos: usize,
) -> Result<()> {
    match stack.last_mut() {
        Some((parent, _)) => parent.children.push(el),
        None if root.is_none() => *root = Some(el),
        None => return Err(ctx.err(pos, "more than one root element")),
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// VTK data arrays
// ---------------------------------------------------------------------------------------

/// Scalar types of VTK data arrays.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "Int8" | "Char" => Scalar::I8,
            "UInt8" | "UnsignedChar" => Scalar::U8,
            "Int16" | "Short" => Scalar::I16,
            "UInt16" | "UnsignedShort" => Scalar::U16,
            "Int32" | "Int" => Scalar::I32,
            "UInt32" | "UnsignedInt" => Scalar::U32,
            "Int64" | "Long" | "LongLong" | "IdType" => Scalar::I64,
            "UInt64" | "UnsignedLong" | "UnsignedLongLong" => Scalar::U64,
            "Float32" | "Float" => Scalar::F32,
            "Float64" | "Double" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }
    fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }
    /// Decode one value from `size()` bytes.
    fn decode(self, b: &[u8], big_endian: bool) -> f64 {
        let mut buf = [0u8; 8];
        let n = self.size();
        buf[..n].copy_from_slice(&b[..n]);
        if big_endian {
            buf[..n].reverse();
        }
        match self {
            Scalar::I8 => buf[0] as i8 as f64,
            Scalar::U8 => buf[0] as f64,
            Scalar::I16 => i16::from_le_bytes([buf[0], buf[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([buf[0], buf[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::I64 => i64::from_le_bytes(buf) as f64,
            Scalar::U64 => u64::from_le_bytes(buf) as f64,
            Scalar::F64 => f64::from_le_bytes(buf),
        }
    }
}

/// File-wide settings of a VTK XML file that binary data depends on.
struct Encoding<'a> {
    big_endian: bool,
    header: Scalar,
    zlib: bool,
    /// Appended data (after the leading `_`) and the position of `<AppendedData>`.
    appended: Option<(Appended<'a>, usize)>,
}

/// The data of `<AppendedData>`.
#[derive(Copy, Clone)]
enum Appended<'a> {
    Base64(&'a str),
    Raw(&'a [u8]),
}

/// Base64 decoder that also reads several independently encoded pieces written one after
/// the other (VTK writes a block's header and its data as separate base64 strings): each
/// group of four characters is decoded on its own, padding only shortens its group.
struct Base64Stream<'a> {
    chars: std::str::Bytes<'a>,
    out: Vec<u8>,
}

impl<'a> Base64Stream<'a> {
    fn new(s: &'a str) -> Self {
        Base64Stream {
            chars: s.bytes(),
            out: Vec::new(),
        }
    }

    fn value(c: u8) -> Option<u8> {
        match c {
            b'A'..=b'Z' => Some(c - b'A'),
            b'a'..=b'z' => Some(c - b'a' + 26),
            b'0'..=b'9' => Some(c - b'0' + 52),
            b'+' => Some(62),
            b'/' => Some(63),
            _ => None,
        }
    }

    /// Decode until at least `n` bytes are available; false if the text ends first.
    fn fill(&mut self, n: usize) -> std::result::Result<bool, String> {
        self.out.reserve(n.saturating_sub(self.out.len()));
        while self.out.len() < n {
            let mut group = [0u8; 4];
            let mut k = 0;
            for c in self.chars.by_ref() {
                if c.is_ascii_whitespace() {
                    continue;
                }
                group[k] = c;
                k += 1;
                if k == 4 {
                    break;
                }
            }
            if k == 0 {
                return Ok(false);
            }
            if k < 4 {
                return Err("base64 data ends in the middle of a group".into());
            }
            let pad = group.iter().rev().take_while(|&&c| c == b'=').count();
            if pad > 2 {
                return Err("invalid base64 padding".into());
            }
            let mut v: u32 = 0;
            for &c in &group[..4 - pad] {
                let d = Self::value(c)
                    .ok_or_else(|| format!("invalid base64 character '{}'", c as char))?;
                v = (v << 6) | d as u32;
            }
            v <<= 6 * pad as u32;
            let bytes = [(v >> 16) as u8, (v >> 8) as u8, v as u8];
            self.out.extend_from_slice(&bytes[..3 - pad]);
        }
        Ok(true)
    }
}

/// Source of the bytes of a binary array: base64 text or raw bytes.
enum ByteSource<'a> {
    Base64(Base64Stream<'a>),
    Raw(&'a [u8], usize),
}

impl ByteSource<'_> {
    /// The next `n` bytes.
    fn take(&mut self, n: usize) -> std::result::Result<Vec<u8>, String> {
        match self {
            ByteSource::Base64(s) => {
                if !s.fill(n)? {
                    return Err(format!("binary data ends early (wanted {n} more bytes)"));
                }
                let rest = s.out.split_off(n);
                Ok(std::mem::replace(&mut s.out, rest))
            }
            ByteSource::Raw(b, at) => {
                let end = at.checked_add(n).filter(|&e| e <= b.len());
                let end =
                    end.ok_or_else(|| format!("binary data ends early (wanted {n} more bytes)"))?;
                let out = b[*at..end].to_vec();
                *at = end;
                Ok(out)
            }
        }
    }
}

fn header_values(bytes: &[u8], enc: &Encoding) -> Vec<usize> {
    let s = enc.header.size();
    bytes
        .chunks_exact(s)
        .map(|c| enc.header.decode(c, enc.big_endian) as usize)
        .collect()
}

/// Decode a binary block (header + data, compressed or not) into raw little/big-endian bytes.
fn read_block(src: &mut ByteSource, enc: &Encoding) -> std::result::Result<Vec<u8>, String> {
    let hs = enc.header.size();
    if !enc.zlib {
        let n = header_values(&src.take(hs)?, enc)[0];
        return src.take(n);
    }
    let head = header_values(&src.take(3 * hs)?, enc);
    let (blocks, block_size, last_size) = (head[0], head[1], head[2]);
    if blocks > (1 << 40) / block_size.max(1) {
        return Err(format!(
            "implausible compression header ({blocks} blocks of {block_size} bytes)"
        ));
    }
    let sizes = header_values(&src.take(blocks * hs)?, enc);
    let mut out = Vec::with_capacity(blocks * block_size);
    for (b, &cs) in sizes.iter().enumerate() {
        let want = if b + 1 == blocks && last_size != 0 {
            last_size
        } else {
            block_size
        };
        let compressed = src.take(cs)?;
        let mut d = flate2::read::ZlibDecoder::new(&compressed[..]);
        let before = out.len();
        std::io::Read::read_to_end(&mut d, &mut out).map_err(|e| format!("zlib block {b}: {e}"))?;
        if out.len() - before != want {
            return Err(format!(
                "zlib block {b} holds {} bytes, the header says {want}",
                out.len() - before
            ));
        }
    }
    Ok(out)
}

/// The values of a `<DataArray>` (as f64: exact for every integer a mesh index can be).
fn read_array(ctx: &Ctx, da: &Element, enc: &Encoding) -> Result<Vec<f64>> {
    let name = da.attr("Name").unwrap_or("(unnamed)");
    let ty_name = da.attr("type").unwrap_or("");
    let ty = Scalar::parse(ty_name).ok_or_else(|| {
        ctx.err(
            da.pos,
            format!("DataArray '{name}': unsupported type '{ty_name}'"),
        )
    })?;
    let located = |m: String| ctx.err(da.pos, format!("DataArray '{name}': {m}"));
    let bytes = match da.attr("format").unwrap_or("ascii") {
        "ascii" => return read_ascii(ctx, da, name, ty),
        "binary" => {
            read_block(&mut ByteSource::Base64(Base64Stream::new(da.text)), enc).map_err(located)?
        }
        "appended" => {
            let (data, data_pos) = enc.appended.ok_or_else(|| {
                located("format=\"appended\" but the file has no <AppendedData>".into())
            })?;
            let off: usize = da
                .attr("offset")
                .and_then(|o| o.trim().parse().ok())
                .ok_or_else(|| located("appended data without a valid offset".into()))?;
            let past = || {
                ctx.err(
                    data_pos,
                    format!("DataArray '{name}': offset {off} is past the appended data"),
                )
            };
            let mut src = match data {
                Appended::Base64(d) => {
                    ByteSource::Base64(Base64Stream::new(d.get(off..).ok_or_else(past)?))
                }
                Appended::Raw(d) if off <= d.len() => ByteSource::Raw(d, off),
                Appended::Raw(_) => return Err(past()),
            };
            read_block(&mut src, enc).map_err(located)?
        }
        other => return Err(located(format!("unknown format '{other}'"))),
    };
    if bytes.len() % ty.size() != 0 {
        return Err(located(format!(
            "{} bytes is not a whole number of {ty_name} values",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(ty.size())
        .map(|c| ty.decode(c, enc.big_endian))
        .collect())
}

fn read_ascii(ctx: &Ctx, da: &Element, name: &str, ty: Scalar) -> Result<Vec<f64>> {
    let base = da.text.as_ptr() as usize - ctx.text.as_ptr() as usize;
    let mut out = Vec::with_capacity(da.text.len() / 4);
    for tok in da.text.split_ascii_whitespace() {
        let v = if ty.is_float() {
            tok.parse::<f64>().ok()
        } else {
            tok.parse::<i64>().ok().map(|v| v as f64)
        };
        match v {
            Some(v) => out.push(v),
            None => {
                let at = base + (tok.as_ptr() as usize - da.text.as_ptr() as usize);
                return Err(ctx.err(
                    at,
                    format!("DataArray '{name}': '{tok}' is not a valid number"),
                ));
            }
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------------------

/// The file-wide encoding settings from `<VTKFile>`; `raw` is the appended data when the
/// caller took it out of a file that is not UTF-8 text.
fn encoding<'a>(ctx: &Ctx<'a>, root: &Element<'a>, raw: Option<&'a [u8]>) -> Result<Encoding<'a>> {
    let big_endian = match root.attr("byte_order").unwrap_or("LittleEndian") {
        "LittleEndian" => false,
        "BigEndian" => true,
        other => return Err(ctx.err(root.pos, format!("unknown byte_order '{other}'"))),
    };
    let header = match root.attr("header_type").unwrap_or("UInt32") {
        "UInt32" => Scalar::U32,
        "UInt64" => Scalar::U64,
        other => return Err(ctx.err(root.pos, format!("unsupported header_type '{other}'"))),
    };
    let zlib = match root.attr("compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(other) => {
            return Err(ctx.err(
                root.pos,
                format!("compressor '{other}' is not supported (use zlib or no compression)"),
            ))
        }
    };
    let appended = match root.child("AppendedData") {
        None => None,
        Some(a) => {
            let base64 = match a.attr("encoding").unwrap_or("raw") {
                "base64" => true,
                "raw" => false,
                other => {
                    return Err(ctx.err(a.pos, format!("unknown AppendedData encoding '{other}'")))
                }
            };
            let start = a
                .text
                .find('_')
                .ok_or_else(|| ctx.err(a.pos, "<AppendedData> must start with '_'"))?;
            let data = &a.text[start + 1..];
            match (base64, raw) {
                (true, None) => Some((Appended::Base64(data), a.pos)),
                (false, None) => Some((Appended::Raw(data.as_bytes()), a.pos)),
                (false, Some(r)) => Some((Appended::Raw(r), a.pos)),
                (true, Some(_)) => {
                    return Err(ctx.err(a.pos, "base64 appended data is not valid UTF-8 text"))
                }
            }
        }
    };
    Ok(Encoding {
        big_endian,
        header,
        zlib,
        appended,
    })
}

fn count_attr(ctx: &Ctx, el: &Element, name: &str) -> Result<usize> {
    el.attr(name)
        .and_then(|v| v.trim().parse().ok())
        .ok_or_else(|| {
            ctx.err(
                el.pos,
                format!("<{}> needs a non-negative integer {name}", el.name),
            )
        })
}

/// Cell arrays of one piece.
fn cell_array<'e, 'a>(ctx: &Ctx, cells: &'e Element<'a>, name: &str) -> Result<&'e Element<'a>> {
    cells
        .children_named("DataArray")
        .find(|d| d.attr("Name") == Some(name))
        .ok_or_else(|| ctx.err(cells.pos, format!("<Cells> has no '{name}' DataArray")))
}

/// Integer values of an array, checked to be whole numbers in `0..=max`.
fn indices(ctx: &Ctx, da: &Element, values: Vec<f64>, max: f64) -> Result<Vec<usize>> {
    let name = da.attr("Name").unwrap_or("(unnamed)");
    if let Some((i, v)) = values
        .iter()
        .enumerate()
        .find(|(_, &v)| !(v >= 0.0 && v <= max && v.fract() == 0.0))
    {
        return Err(ctx.err(
            da.pos,
            format!("DataArray '{name}': value {v} at position {i} is out of range 0..={max}"),
        ));
    }
    Ok(values.into_iter().map(|v| v as usize).collect())
}

/// Quads (pixels reordered) and the count of other 2D cells of one piece, appended to `out`.
fn read_piece(
    ctx: &Ctx,
    piece: &Element,
    enc: &Encoding,
    out: &mut ReadMesh,
    z: &mut Vec<f64>,
) -> Result<()> {
    let np = count_attr(ctx, piece, "NumberOfPoints")?;
    let nc = count_attr(ctx, piece, "NumberOfCells")?;
    let base = out.points.len();
    if np > 0 {
        let pts = piece
            .child("Points")
            .ok_or_else(|| ctx.err(piece.pos, "<Piece> has no <Points>"))?;
        let da = pts
            .child("DataArray")
            .ok_or_else(|| ctx.err(pts.pos, "<Points> has no DataArray"))?;
        let comps = da
            .attr("NumberOfComponents")
            .and_then(|c| c.trim().parse().ok())
            .unwrap_or(3usize);
        if !(2..=3).contains(&comps) {
            return Err(ctx.err(
                da.pos,
                format!("points have {comps} components (expected 3)"),
            ));
        }
        let v = read_array(ctx, da, enc)?;
        if v.len() != np * comps {
            return Err(ctx.err(
                da.pos,
                format!(
                    "{} point coordinates for NumberOfPoints={np} × {comps} components",
                    v.len()
                ),
            ));
        }
        for c in v.chunks_exact(comps) {
            out.points.push(Point::new(c[0], c[1]));
            z.push(if comps == 3 { c[2] } else { 0.0 });
        }
    }
    if nc == 0 {
        return Ok(());
    }
    if base + np > u32::MAX as usize {
        return Err(ctx.err(piece.pos, "too many points (more than 2^32)"));
    }
    let cells = piece
        .child("Cells")
        .ok_or_else(|| ctx.err(piece.pos, "<Piece> has no <Cells>"))?;
    let (conn_el, off_el, ty_el) = (
        cell_array(ctx, cells, "connectivity")?,
        cell_array(ctx, cells, "offsets")?,
        cell_array(ctx, cells, "types")?,
    );
    let conn = indices(
        ctx,
        conn_el,
        read_array(ctx, conn_el, enc)?,
        np.saturating_sub(1) as f64,
    )?;
    if np == 0 && !conn.is_empty() {
        return Err(ctx.err(conn_el.pos, "cells refer to points but the piece has none"));
    }
    let mut offsets = indices(
        ctx,
        off_el,
        read_array(ctx, off_el, enc)?,
        conn.len() as f64,
    )?;
    // VTU offsets are cell ends; accept the start-including form (a leading 0) too.
    if offsets.len() == nc + 1 && offsets[0] == 0 {
        offsets.remove(0);
    }
    let types = read_array(ctx, ty_el, enc)?;
    if offsets.len() != nc || types.len() != nc {
        return Err(ctx.err(
            cells.pos,
            format!(
                "NumberOfCells={nc} but {} offsets and {} types",
                offsets.len(),
                types.len()
            ),
        ));
    }
    let mut start = 0;
    for (c, (&end, &ty)) in offsets.iter().zip(&types).enumerate() {
        if end < start {
            return Err(ctx.err(off_el.pos, format!("offsets decrease at cell {c}")));
        }
        let nodes = &conn[start..end];
        start = end;
        let ty = ty as i64;
        let quad = match (ty, nodes.len()) {
            (t, 4) if t == CellType::Quad as i64 => [nodes[0], nodes[1], nodes[2], nodes[3]],
            (t, 4) if t == CellType::Pixel as i64 => [nodes[0], nodes[1], nodes[3], nodes[2]],
            (t, n) if t == CellType::Quad as i64 || t == CellType::Pixel as i64 => {
                return Err(ctx.err(off_el.pos, format!("cell {c} is a quad with {n} nodes")));
            }
            (t, _) if OTHER_2D_TYPES.contains(&t) => {
                out.other_elements += 1;
                continue;
            }
            _ => continue,
        };
        out.quads.push(quad.map(|n| (base + n) as u32));
    }
    Ok(())
}

/// Make every quad counter-clockwise (twice its signed area, from exact predicates).
fn orient_ccw(points: &[Point], quads: &mut [[u32; 4]]) {
    for q in quads {
        let p = q.map(|n| points[n as usize]);
        if orient(p[0], p[1], p[2]) + orient(p[0], p[2], p[3]) < 0.0 {
            q.swap(1, 3);
        }
    }
}

/// Quads must be read in the xy plane: refuse a mesh that is not flat in z.
fn check_flat(ctx: &Ctx, root: &Element, points: &[Point], z: &[f64]) -> Result<()> {
    let Some(&z0) = z.first() else { return Ok(()) };
    let extent = points
        .iter()
        .fold(0.0f64, |m, p| m.max(p.x.abs()).max(p.y.abs()))
        .max(z0.abs());
    if let Some((i, &zi)) = z
        .iter()
        .enumerate()
        .find(|(_, &zi)| (zi - z0).abs() > 1e-9 * extent.max(1e-300))
    {
        return Err(ctx.err(
            root.pos,
            format!("point {i} has z = {zi} but point 0 has z = {z0}: only flat meshes in a z = constant plane can be read"),
        ));
    }
    Ok(())
}

/// Read the quads of a `.vtu` file (see the module doc for the encodings supported).
pub fn read_quads(text: &str, file: &str) -> Result<ReadMesh> {
    read_document(text, file, None)
}

/// [`read_quads`] from the bytes of a file: also reads raw (unencoded) appended binary data,
/// ParaView's default, which makes the file not valid UTF-8.
pub fn read_quads_bytes(bytes: &[u8], file: &str) -> Result<ReadMesh> {
    let utf8_err = match std::str::from_utf8(bytes) {
        Ok(text) => return read_quads(text, file),
        Err(e) => e,
    };
    let find = |hay: &[u8], needle: &[u8]| hay.windows(needle.len()).position(|w| w == needle);
    let not_text = |at: usize| {
        // Locate the first bad byte in the valid text before it.
        let text = std::str::from_utf8(&bytes[..at]).unwrap_or("");
        Ctx { file, text }.err(at, "not UTF-8 text (and not inside raw <AppendedData>)")
    };
    let Some(tag) = find(bytes, b"<AppendedData") else {
        return Err(not_text(utf8_err.valid_up_to()));
    };
    let head = std::str::from_utf8(&bytes[..tag]).map_err(|e| not_text(e.valid_up_to()))?;
    let close = find(&bytes[tag..], b">").map(|i| tag + i);
    let underscore = close.and_then(|c| find(&bytes[c..], b"_").map(|i| c + i));
    let end = bytes.windows(15).rposition(|w| w == b"</AppendedData>");
    let (Some(close), Some(underscore), Some(end)) = (close, underscore, end) else {
        return Err(not_text(tag));
    };
    if end < underscore {
        return Err(not_text(tag));
    }
    let start_tag = std::str::from_utf8(&bytes[tag..=close]).map_err(|_| not_text(tag))?;
    let tail = std::str::from_utf8(&bytes[end..]).map_err(|e| not_text(end + e.valid_up_to()))?;
    // Same text with the raw data left out, so positions before it stay right.
    let text = format!("{head}{start_tag}_{tail}");
    read_document(&text, file, Some(&bytes[underscore + 1..end]))
}

fn read_document(text: &str, file: &str, raw: Option<&[u8]>) -> Result<ReadMesh> {
    let ctx = Ctx { file, text };
    let root = parse_xml(&ctx)?;
    if root.name != "VTKFile" {
        return Err(ctx.err(
            root.pos,
            format!("root element is <{}>, not <VTKFile>", root.name),
        ));
    }
    match root.attr("type") {
        Some("UnstructuredGrid") => {}
        other => {
            return Err(ctx.err(
                root.pos,
                format!(
                    "VTK file type is '{}', only UnstructuredGrid (.vtu) is read",
                    other.unwrap_or("")
                ),
            ))
        }
    }
    let enc = encoding(&ctx, &root, raw)?;
    let grid = root
        .child("UnstructuredGrid")
        .ok_or_else(|| ctx.err(root.pos, "<VTKFile> has no <UnstructuredGrid>"))?;
    let mut out = ReadMesh {
        points: Vec::new(),
        quads: Vec::new(),
        other_elements: 0,
    };
    let mut z = Vec::new();
    let mut pieces = 0;
    for piece in grid.children_named("Piece") {
        read_piece(&ctx, piece, &enc, &mut out, &mut z)?;
        pieces += 1;
    }
    if pieces == 0 {
        return Err(ctx.err(grid.pos, "<UnstructuredGrid> has no <Piece>"));
    }
    if out.quads.is_empty() {
        return Err(ctx.err(
            grid.pos,
            format!(
                "no quadrilateral cells (VTK_QUAD) found ({} other 2D cells)",
                out.other_elements
            ),
        ));
    }
    check_flat(&ctx, &root, &out.points, &z)?;
    orient_ccw(&out.points, &mut out.quads);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_util::fixtures::{grid, ring};

    const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/output");

    fn fixture(name: &str) -> String {
        std::fs::read_to_string(format!("{FIXTURES}/{name}")).unwrap()
    }

    #[test]
    fn own_output_round_trips_exactly() {
        for m in [grid(7, 4), ring(16, 3)] {
            let text = write(&m);
            let back = read_quads(&text, "t.vtu").unwrap();
            assert_eq!(back.points, m.points);
            assert_eq!(back.quads, m.quads);
            assert_eq!(back.other_elements, 0);
        }
    }

    #[test]
    fn writer_cell_data_is_consistent() {
        let m = grid(3, 2);
        let text = write(&m);
        let ctx = Ctx {
            file: "t",
            text: &text,
        };
        let root = parse_xml(&ctx).unwrap();
        let enc = encoding(&ctx, &root, None).unwrap();
        let piece = root
            .child("UnstructuredGrid")
            .unwrap()
            .child("Piece")
            .unwrap();
        assert_eq!(piece.attr("NumberOfCells"), Some("16"));
        let cd = piece.child("CellData").unwrap();
        let get = |name: &str| {
            let da = cd
                .children_named("DataArray")
                .find(|d| d.attr("Name") == Some(name))
                .unwrap();
            read_array(&ctx, da, &enc).unwrap()
        };
        let tags = get("boundary_tag");
        assert_eq!(tags.len(), 16);
        assert!(tags[..6].iter().all(|&t| t == -1.0));
        assert_eq!(
            &tags[6..],
            &[0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 2.0, 3.0, 3.0]
        );
        for name in ["qeas", "min_angle", "max_angle", "scaled_jacobian"] {
            let v = get(name);
            assert_eq!(v.len(), 16);
            assert!(v.iter().all(|x| x.is_finite()));
        }
        assert!(get("qeas")[..6].iter().all(|&q| q < 1e-6));
        assert!(get("min_angle")[..6]
            .iter()
            .all(|&a| (a - 90.0).abs() < 1e-4));
        // Tag names in the field data.
        let fd = root
            .child("UnstructuredGrid")
            .unwrap()
            .child("FieldData")
            .unwrap();
        let names: Vec<&str> = fd.children.iter().filter_map(|d| d.attr("Name")).collect();
        assert_eq!(
            names,
            [
                "boundary_tag:bottom",
                "boundary_tag:right",
                "boundary_tag:top",
                "boundary_tag:left"
            ]
        );
    }

    #[test]
    fn offsets_with_a_leading_zero_and_pixels() {
        let m = grid(2, 1);
        let text = write(&m)
            .replacen("format=\"ascii\">\n4 8", "format=\"ascii\">\n0 4 8", 1)
            // Second quad as a pixel: VTK_PIXEL orders its corners 0,1,3,2.
            .replacen("\n1 2 3 4\n", "\n1 2 4 3\n", 1)
            .replacen("9 9\n", "9 8\n", 1);
        assert!(
            text.contains("\n0 4 8 ") && text.contains("\n1 2 4 3\n") && text.contains("\n9 8\n")
        );
        let back = read_quads(&text, "p.vtu").unwrap();
        assert_eq!(back.quads, m.quads);
    }

    #[test]
    fn clockwise_quads_are_turned() {
        let mut m = grid(2, 2);
        for q in &mut m.quads {
            q.reverse();
        }
        let back = read_quads(&write(&m), "t.vtu").unwrap();
        let want = grid(2, 2);
        for (a, b) in back.quads.iter().zip(&want.quads) {
            // Same cycle, same orientation.
            let r = (0..4).find(|&r| (0..4).all(|i| a[i] == b[(i + r) % 4]));
            assert!(r.is_some(), "{a:?} vs {b:?}");
        }
    }

    /// meshio 5.3 output of the same 3×2 grid with a triangle added (made by
    /// make_meshio_fixtures.py beside them): ASCII, base64 binary, zlib with both header types.
    #[test]
    fn reads_meshio_files() {
        let m = grid(3, 2);
        for name in [
            "meshio_ascii.vtu",
            "meshio_binary.vtu",
            "meshio_zlib.vtu",
            "meshio_zlib_uint64.vtu",
        ] {
            let back = read_quads(&fixture(name), name).unwrap_or_else(|e| panic!("{name}: {e}"));
            if name == "meshio_ascii.vtu" {
                // meshio's ASCII keeps 12 significant digits only.
                assert_eq!(back.points.len(), m.points.len());
                for (a, b) in back.points.iter().zip(&m.points) {
                    assert!(a.dist(*b) < 1e-12, "{a:?} {b:?}");
                }
            } else {
                assert_eq!(back.points, m.points, "{name}");
            }
            assert_eq!(back.quads, m.quads, "{name}");
            assert_eq!(back.other_elements, 1, "{name}");
        }
    }

    fn b64(data: &[u8]) -> String {
        const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut out = String::new();
        for c in data.chunks(3) {
            let v = (c[0] as u32) << 16
                | (*c.get(1).unwrap_or(&0) as u32) << 8
                | *c.get(2).unwrap_or(&0) as u32;
            for k in 0..4 {
                out.push(if k <= c.len() {
                    A[(v >> (18 - 6 * k) & 63) as usize] as char
                } else {
                    '='
                });
            }
        }
        out
    }

    #[derive(Copy, Clone, Debug)]
    enum Mode {
        Inline,
        AppendedBase64,
        AppendedRaw,
    }

    /// A VTU of `m` with binary arrays encoded the way VTK and meshio do.
    fn synth(m: &QuadMesh, mode: Mode, zlib: bool, header64: bool, big: bool) -> Vec<u8> {
        use std::io::Write;
        let order = |mut b: Vec<u8>| {
            if big {
                b.reverse();
            }
            b
        };
        let hdr = |v: usize| {
            if header64 {
                order((v as u64).to_le_bytes().to_vec())
            } else {
                order((v as u32).to_le_bytes().to_vec())
            }
        };
        // (header, payload) of one array.
        let block = |data: Vec<u8>| -> (Vec<u8>, Vec<u8>) {
            if !zlib {
                return (hdr(data.len()), data);
            }
            let bs = 64;
            let chunks: Vec<Vec<u8>> = data
                .chunks(bs)
                .map(|c| {
                    let mut e =
                        flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
                    e.write_all(c).unwrap();
                    e.finish().unwrap()
                })
                .collect();
            let last = if data.len() % bs == 0 {
                bs
            } else {
                data.len() % bs
            };
            let mut h = [hdr(chunks.len()), hdr(bs), hdr(last)].concat();
            for c in &chunks {
                h.extend(hdr(c.len()));
            }
            (h, chunks.concat())
        };
        let f64s = |v: Vec<f64>| {
            v.into_iter()
                .flat_map(|x| order(x.to_le_bytes().to_vec()))
                .collect::<Vec<u8>>()
        };
        let points = f64s(m.points.iter().flat_map(|p| [p.x, p.y, 0.0]).collect());
        let conn: Vec<u8> = m
            .quads
            .iter()
            .flatten()
            .flat_map(|&n| order((n as i32).to_le_bytes().to_vec()))
            .collect();
        let offs: Vec<u8> = (1..=m.quads.len())
            .flat_map(|k| order((4 * k as i64).to_le_bytes().to_vec()))
            .collect();
        let types = vec![9u8; m.quads.len()];
        let arrays = [
            ("Float64", "Points\" NumberOfComponents=\"3", points),
            ("Int32", "connectivity", conn),
            ("Int64", "offsets", offs),
            ("UInt8", "types", types),
        ];
        let mut appended: Vec<u8> = Vec::new();
        let mut elems = Vec::new();
        for (ty, name, data) in arrays {
            let (h, payload) = block(data);
            // Compressed: header and data encoded apart (VTK); plain: together (meshio).
            let text = if zlib {
                b64(&h) + &b64(&payload)
            } else {
                b64(&[h.clone(), payload.clone()].concat())
            };
            let head = format!("<DataArray type=\"{ty}\" Name=\"{name}\"");
            elems.push(match mode {
                Mode::Inline => format!("{head} format=\"binary\">\n{text}\n</DataArray>"),
                Mode::AppendedBase64 => {
                    let e = format!("{head} format=\"appended\" offset=\"{}\"/>", appended.len());
                    appended.extend(text.bytes());
                    e
                }
                Mode::AppendedRaw => {
                    let e = format!("{head} format=\"appended\" offset=\"{}\"/>", appended.len());
                    appended.extend(h);
                    appended.extend(payload);
                    e
                }
            });
        }
        let mut out = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"{}\" header_type=\"{}\"{}>\n\
             <UnstructuredGrid>\n<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n<Points>\n{}\n</Points>\n<Cells>\n{}\n{}\n{}\n</Cells>\n\
             </Piece>\n</UnstructuredGrid>\n",
            if big { "BigEndian" } else { "LittleEndian" },
            if header64 { "UInt64" } else { "UInt32" },
            if zlib { " compressor=\"vtkZLibDataCompressor\"" } else { "" },
            m.points.len(),
            m.quads.len(),
            elems[0],
            elems[1],
            elems[2],
            elems[3]
        )
        .into_bytes();
        match mode {
            Mode::Inline => {}
            Mode::AppendedBase64 => out.extend(b"<AppendedData encoding=\"base64\">\n _"),
            Mode::AppendedRaw => out.extend(b"<AppendedData encoding=\"raw\">\n _"),
        }
        if !matches!(mode, Mode::Inline) {
            out.extend(appended);
            out.extend(b"\n</AppendedData>\n");
        }
        out.extend(b"</VTKFile>\n");
        out
    }

    #[test]
    fn reads_every_binary_encoding() {
        let m = ring(20, 3);
        for mode in [Mode::Inline, Mode::AppendedBase64, Mode::AppendedRaw] {
            for zlib in [false, true] {
                for header64 in [false, true] {
                    for big in [false, true] {
                        let bytes = synth(&m, mode, zlib, header64, big);
                        if matches!(mode, Mode::AppendedRaw) {
                            assert!(
                                std::str::from_utf8(&bytes).is_err(),
                                "raw data should not be text"
                            );
                        }
                        let what = format!("{mode:?} zlib={zlib} header64={header64} big={big}");
                        let back = read_quads_bytes(&bytes, "s.vtu")
                            .unwrap_or_else(|e| panic!("{what}: {e}"));
                        assert_eq!(back.points, m.points, "{what}");
                        assert_eq!(back.quads, m.quads, "{what}");
                    }
                }
            }
        }
    }

    #[test]
    fn corrupt_binary_is_reported() {
        let m = grid(4, 4);
        let bytes = synth(&m, Mode::Inline, true, false, false);
        let text = String::from_utf8(bytes).unwrap();
        // Flip a character inside the compressed points.
        let at = text.find("format=\"binary\">\n").unwrap() + 40;
        let mut bad = text.clone().into_bytes();
        bad[at] = if bad[at] == b'A' { b'B' } else { b'A' };
        let e = read_quads_bytes(&bad, "c.vtu").err().unwrap().to_string();
        assert!(e.contains("c.vtu:") && e.contains("Points"), "{e}");
        // Not UTF-8 outside appended data.
        let mut bad = text.into_bytes();
        bad[3] = 0xff;
        let e = read_quads_bytes(&bad, "c.vtu").err().unwrap().to_string();
        assert!(e.contains("c.vtu:1:4") && e.contains("UTF-8"), "{e}");
    }

    #[test]
    fn base64_pieces_decode() {
        // "AQID" = [1,2,3]; "BAU=" = [4,5]; "Bg==" = [6], concatenated pieces.
        let mut s = Base64Stream::new("AQID\nBAU= Bg==");
        assert!(s.fill(6).unwrap());
        assert_eq!(s.out, [1, 2, 3, 4, 5, 6]);
        assert!(!Base64Stream::new("").fill(1).unwrap());
        assert!(Base64Stream::new("AQ*D").fill(1).is_err());
        assert!(Base64Stream::new("AQI").fill(1).is_err());
    }

    fn err_of(text: &str) -> String {
        match read_quads(text, "bad.vtu") {
            Err(e @ Error::Parse { .. }) => e.to_string(),
            Err(e) => panic!("not a parse error: {e}"),
            Ok(_) => panic!("accepted"),
        }
    }

    #[test]
    fn bad_files_give_located_errors() {
        let good = write(&grid(2, 1));
        // Index out of range.
        let bad = good.replacen(
            "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n0",
            "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n99",
            1,
        );
        let e = err_of(&bad);
        assert!(e.contains("connectivity") && e.contains("99"), "{e}");
        assert!(e.starts_with("bad.vtu:"), "{e}");
        // Bad number, located on its line.
        let bad = good.replacen(" 0\n", " zz\n", 1);
        let e = err_of(&bad);
        let line = bad.lines().position(|l| l.contains("zz")).unwrap() + 1;
        assert!(
            e.starts_with(&format!("bad.vtu:{line}:")) && e.contains("'zz'"),
            "{e}"
        );
        // Truncated file.
        let e = err_of(&good[..good.find("</Cells>").unwrap()]);
        assert!(e.contains("<Cells> is not closed"), "{e}");
        let e = err_of(&good[..good.find("</Cells>").unwrap() + 3]);
        assert!(e.contains("unterminated end tag"), "{e}");
        // Not a VTU.
        assert!(err_of("<VTKFile type=\"PolyData\"></VTKFile>").contains("PolyData"));
        assert!(err_of("hello").contains("no root"));
        // Unsupported compressor.
        let bad = good.replacen(
            "header_type=\"UInt64\"",
            "header_type=\"UInt64\" compressor=\"vtkLZ4DataCompressor\"",
            1,
        );
        assert!(err_of(&bad).contains("vtkLZ4DataCompressor"));
        // Non-flat.
        let bad = good.replacen(" 0\n", " 5\n", 1);
        assert!(err_of(&bad).contains("z = 5"), "{}", err_of(&bad));
        // No quads at all.
        let bad = good.replace("9\n", "5\n").replace("9 ", "5 ");
        let e = err_of(&bad);
        assert!(
            e.contains("no quadrilateral") && e.contains("2 other"),
            "{e}"
        );
    }
}
