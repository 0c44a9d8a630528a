//! Reading domains and meshes, writing meshes. The format is chosen by file extension
//! (and, for `.json`, by content: boundary nodes or geometry).

pub mod geometry;
pub mod inp;
pub mod json_mesh;
pub mod msh_read;
pub mod msh_write;
pub mod nodes_json;
pub mod poly;
pub mod svg;
pub mod vtu;
pub(crate) mod write_util;

use std::path::Path;

use crate::geom::Point;
use crate::mesh::QuadMesh;
use crate::{Domain, Error, Result};

/// Input kinds quadpave reads.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum InputKind {
    /// Geometry file (TOML): loops of curves with sizing and tags.
    GeometryToml,
    /// Geometry file in JSON (same schema as TOML).
    GeometryJson,
    /// Pre-discretized boundary nodes `{"name","description","loops":[[[x,y],...],...]}`.
    NodesJson,
    /// Triangle `.poly` (PSLG).
    Poly,
    /// Gmsh `.msh` 1D boundary mesh.
    Msh,
}

impl InputKind {
    /// What a file of this kind holds, for messages ("a Triangle .poly file").
    pub fn describe(self) -> &'static str {
        match self {
            InputKind::GeometryToml => "a geometry file (TOML: loops of curves)",
            InputKind::GeometryJson | InputKind::NodesJson => {
                "a JSON geometry file or boundary nodes {\"loops\": [[[x, y], ...], ...]}"
            }
            InputKind::Poly => "a Triangle .poly file (vertices, segments, holes)",
            InputKind::Msh => "a Gmsh .msh file (ASCII, version 2.2 or 4.1)",
        }
    }
}

fn file_label(path: &Path) -> String {
    path.display().to_string()
}

fn read_text(path: &Path) -> Result<String> {
    // A binary .msh is not UTF-8: say so instead of a bare "invalid UTF-8"; for other
    // files, say where the first byte that is not UTF-8 is.
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    String::from_utf8(bytes)
        .map_err(|e| msh_read::explain_non_utf8(&file_label(path), e.as_bytes(), e.utf8_error()))
}

/// Which kind of input this file is, by extension and (for JSON) content.
pub fn input_kind(path: &Path, text: &str) -> Result<InputKind> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "toml" => Ok(InputKind::GeometryToml),
        "poly" => Ok(InputKind::Poly),
        "msh" => Ok(InputKind::Msh),
        "json" => Ok(if nodes_json::looks_like_nodes(text) {
            InputKind::NodesJson
        } else {
            InputKind::GeometryJson
        }),
        _ => Err(Error::InvalidOption(format!(
            "{}: unknown input format '.{ext}' (expected .toml, .json, .poly or .msh)",
            path.display()
        ))),
    }
}

/// Read, discretize (for geometry files) and validate a domain from any supported file.
///
/// Boundary-node files are validated as written, before their loops are oriented, so that
/// the point and edge numbers in a message are those of the file.
pub fn read_domain(path: &Path) -> Result<Domain> {
    let mut domain = read(path, false)?;
    crate::validate::validate_as_given(&domain)?;
    domain.orient();
    crate::validate::validate_orientation(&domain)?;
    Ok(domain)
}

/// Read a domain and validate it as [`read_domain`] does (point numbers in messages are the
/// file's), but return the (oriented) domain whatever the validation says, for
/// `quadpave check`, which describes a domain even when it cannot be meshed. `Err` only when
/// the file cannot be read or parsed.
pub fn read_domain_and_validation(path: &Path) -> Result<(Domain, Result<()>)> {
    let mut domain = read(path, false)?;
    let validation = crate::validate::validate_as_given(&domain);
    domain.orient();
    let validation = validation.and_then(|()| crate::validate::validate_orientation(&domain));
    Ok((domain, validation))
}

/// [`read_domain`] without the final validation (for `quadpave check`, which describes a
/// domain even when it cannot be meshed).
pub fn read_domain_unvalidated(path: &Path) -> Result<Domain> {
    read(path, true)
}

/// Read a domain; `orient`: orient the loops of a boundary-node file too (the other formats
/// are always oriented by their parsers).
fn read(path: &Path, orient: bool) -> Result<Domain> {
    let text = read_text(path)?;
    let label = file_label(path);
    let kind = input_kind(path, &text)?;
    if text.trim().is_empty() {
        return Err(Error::Parse {
            file: label,
            line: 1,
            column: 1,
            message: format!("the file is empty: expected {}", kind.describe()),
        });
    }
    let mut domain = match kind {
        InputKind::GeometryToml => geometry::parse(&text, geometry::Syntax::Toml, &label)?,
        InputKind::GeometryJson => geometry::parse(&text, geometry::Syntax::Json, &label)?,
        InputKind::NodesJson if orient => nodes_json::parse(&text, &label)?,
        InputKind::NodesJson => nodes_json::parse_as_given(&text, &label)?,
        InputKind::Poly => poly::parse(&text, &label)?,
        InputKind::Msh => msh_read::read_boundary(&text, &label)?,
    };
    if domain.name.is_empty() {
        domain.name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("domain")
            .to_string();
    }
    Ok(domain)
}

/// A quad mesh read from a file (for `quadpave quality`): points and CCW quads.
pub struct ReadMesh {
    pub points: Vec<Point>,
    pub quads: Vec<[u32; 4]>,
    /// Number of 2D cells that are not quads (triangles, ...) found and skipped, so that a
    /// caller can warn instead of silently reporting on part of the mesh.
    pub other_elements: usize,
}

/// Read a quad mesh written by any mesher: Gmsh `.msh` (2.2 or 4.1, ASCII) or VTK `.vtu`.
pub fn read_quad_mesh(path: &Path) -> Result<ReadMesh> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("vtu"))
    {
        // Raw appended VTU data (ParaView's default) is binary, not UTF-8 text.
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        return vtu::read_quads_bytes(&bytes, &file_label(path));
    }
    let text = read_text(path)?;
    let label = file_label(path);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "msh" => msh_read::read_quads(&text, &label),
        "vtu" => vtu::read_quads(&text, &label),
        _ => Err(Error::InvalidOption(format!(
            "{}: cannot read a quad mesh from '.{ext}' (expected .msh or .vtu)",
            path.display()
        ))),
    }
}

/// Output formats.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum OutputFormat {
    Msh41,
    Msh22,
    Vtu,
    Inp,
    Json,
    Svg,
}

impl OutputFormat {
    /// Format from a path's extension; `.msh` is MSH 4.1 unless `msh22` is set.
    pub fn from_path(path: &Path, msh22: bool) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        Ok(match ext.as_str() {
            "msh" if msh22 => OutputFormat::Msh22,
            "msh" => OutputFormat::Msh41,
            "vtu" => OutputFormat::Vtu,
            "inp" => OutputFormat::Inp,
            "json" => OutputFormat::Json,
            "svg" => OutputFormat::Svg,
            _ => {
                return Err(Error::InvalidOption(format!(
                    "{}: unknown output format '.{ext}' (expected .msh, .vtu, .inp, .json or .svg)",
                    path.display()
                )))
            }
        })
    }
}

/// Serialize a mesh in the given format.
pub fn mesh_to_string(mesh: &QuadMesh, format: OutputFormat) -> String {
    match format {
        OutputFormat::Msh41 => msh_write::write(mesh, msh_write::Version::V41),
        OutputFormat::Msh22 => msh_write::write(mesh, msh_write::Version::V22),
        OutputFormat::Vtu => vtu::write(mesh),
        OutputFormat::Inp => inp::write(mesh),
        OutputFormat::Json => json_mesh::write(mesh),
        OutputFormat::Svg => svg::write(mesh, &svg::SvgOptions::default()),
    }
}

/// Write a mesh to a file, format by extension. The file is written whole or not at all
/// (written to a temporary file beside it, then renamed).
pub fn write_mesh(mesh: &QuadMesh, path: &Path, msh22: bool) -> Result<()> {
    let format = OutputFormat::from_path(path, msh22)?;
    let text = mesh_to_string(mesh, format);
    write_atomically(path, text.as_bytes())
}

/// Write bytes to `path` via a temporary file in the same folder, so that a failure never
/// leaves a partial file behind.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}
