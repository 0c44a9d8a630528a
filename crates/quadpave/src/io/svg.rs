//! SVG picture of a mesh: elements filled by QEAS (green 0 → yellow 0.5 → red 1), boundary
//! edges drawn thick and coloured per tag, a title with the counts and legends (the paper's
//! Table 1 QEAS bins with counts, the tags).
//!
//! Made to stay readable and small for large meshes: the drawing is mapped to integer
//! view-box units (10 000 across, about 4 significant digits), quads of similar quality share
//! one `<path>` with relative coordinates, and element outlines are dropped when elements
//! become too small to see them.

use crate::geom::{BBox, Point};
use crate::io::write_util::{boundary_loops, edge_tag, xml_escape};
use crate::quality::{qeas_bin, quad_quality, QEAS_BIN_EDGES};
use crate::QuadMesh;

/// What the element fill shows.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum ColorBy {
    /// Fill by equiangle skewness on a green → yellow → red scale.
    #[default]
    Qeas,
    /// Plain fill, outlines only.
    None,
}

/// Options of the picture.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct SvgOptions {
    /// Image width in pixels (the height follows the domain's aspect ratio).
    pub width: u32,
    pub color_by: ColorBy,
    /// Draw the QEAS and tag legends below the mesh.
    pub legend: bool,
}

impl Default for SvgOptions {
    fn default() -> Self {
        SvgOptions {
            width: 1000,
            color_by: ColorBy::Qeas,
            legend: true,
        }
    }
}

/// View-box units across the drawing area.
const VIEW: f64 = 10_000.0;
/// QEAS colour levels (quads of one level share a path).
const LEVELS: usize = 50;
/// Below this mean element size (px) outlines are not drawn.
const DENSE_PX: f64 = 4.0;
/// Fill when not colouring by quality.
const PLAIN_FILL: &str = "#dde6f0";
/// Boundary tag colours: chosen apart from the green–yellow–red fill.
const TAG_COLORS: [&str; 10] = [
    "#1f4fb4", "#7b2cbf", "#111111", "#8c564b", "#e377c2", "#17becf", "#666666", "#000080",
    "#b8860b", "#ff00ff",
];

/// Colour of a QEAS value in [0, 1]: green → yellow (0.5) → red (1), ColorBrewer RdYlGn.
pub fn qeas_color(q: f64) -> String {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [26.0, 152.0, 80.0]),
        (0.25, [166.0, 217.0, 106.0]),
        (0.5, [254.0, 224.0, 139.0]),
        (0.75, [252.0, 141.0, 89.0]),
        (1.0, [215.0, 48.0, 39.0]),
    ];
    let q = if q.is_finite() {
        q.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let k = STOPS.iter().position(|s| s.0 >= q).unwrap_or(4).max(1);
    let ((t0, c0), (t1, c1)) = (STOPS[k - 1], STOPS[k]);
    let t = (q - t0) / (t1 - t0);
    let c: Vec<u8> = (0..3)
        .map(|i| (c0[i] + t * (c1[i] - c0[i])).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// World → integer view-box coordinates (y up in the world, down in SVG).
struct View {
    min: Point,
    max_y: f64,
    scale: f64,
    /// Offset of the drawing area in the view box.
    left: f64,
    top: f64,
}

impl View {
    #[inline]
    fn map(&self, p: Point) -> (i64, i64) {
        (
            (self.left + (p.x - self.min.x) * self.scale).round() as i64,
            (self.top + (self.max_y - p.y) * self.scale).round() as i64,
        )
    }
}

/// Append an integer, as path data wants it (a `-` also separates numbers).
fn push_i(out: &mut String, v: i64, sep: bool) {
    use std::fmt::Write;
    if sep && v >= 0 {
        out.push(' ');
    }
    let _ = write!(out, "{v}");
}

/// A length in view-box units, at about 3 significant digits.
fn len(v: f64) -> String {
    if v >= 10.0 {
        format!("{}", v.round())
    } else {
        format!("{v:.2}")
    }
}

/// Path data for a closed polygon: absolute move, relative line-tos.
fn push_polygon(out: &mut String, view: &View, pts: &[Point]) {
    let (mut px, mut py) = view.map(pts[0]);
    out.push('M');
    push_i(out, px, false);
    push_i(out, py, true);
    out.push('l');
    for (i, p) in pts[1..].iter().enumerate() {
        let (x, y) = view.map(*p);
        push_i(out, x - px, i > 0);
        push_i(out, y - py, true);
        (px, py) = (x, y);
    }
    out.push('z');
}

/// Layout of the whole picture, in view-box units.
struct Frame {
    view: View,
    width: f64,
    height: f64,
    /// View-box units per pixel.
    px: f64,
    legend_top: f64,
    margin: f64,
}

/// One entry of a legend: a swatch (fill or line) and its label.
struct LegendEntry {
    color: String,
    line: bool,
    label: String,
}

const LEGEND_ENTRY_PX: f64 = 190.0;
const LEGEND_ROW_PX: f64 = 20.0;
/// Height of one title line and the title's font size.
const TITLE_LINE_PX: f64 = 22.0;
const TITLE_FONT_PX: f64 = 16.0;
const FONT_PX: f64 = 13.0;

fn legend_rows(entries: usize, cols: usize) -> usize {
    entries.div_ceil(cols.max(1))
}

fn frame(bbox: &BBox, opts: &SvgOptions, title_lines: usize, legend_entries: [usize; 2]) -> Frame {
    let extent = bbox
        .width()
        .max(bbox.height() * 1e-3)
        .max(f64::MIN_POSITIVE);
    let scale = VIEW / extent;
    let margin = VIEW * 0.02;
    let width = VIEW + 2.0 * margin;
    let width_px = opts.width.max(100) as f64;
    let px = width / width_px;
    let top = margin + (TITLE_LINE_PX * title_lines as f64 + 10.0) * px;
    let draw_h = bbox.height() * scale;
    let legend_top = top + draw_h + margin;
    let cols = ((width_px - 40.0) / LEGEND_ENTRY_PX).floor().max(1.0) as usize;
    let rows: usize = legend_entries
        .iter()
        .map(|&n| legend_rows(n, cols) + 1)
        .sum();
    let legend_h = if opts.legend {
        rows as f64 * LEGEND_ROW_PX * px
    } else {
        0.0
    };
    Frame {
        view: View {
            min: bbox.min,
            max_y: bbox.max.y,
            scale,
            left: margin,
            top,
        },
        width,
        height: legend_top + legend_h + margin,
        px,
        legend_top,
        margin,
    }
}

/// Render a mesh as SVG (see the module doc).
pub fn write(mesh: &QuadMesh, opts: &SvgOptions) -> String {
    let np = mesh.points.len() as u32;
    let valid: Vec<&[u32; 4]> = mesh
        .quads
        .iter()
        .filter(|q| q.iter().all(|&n| n < np))
        .collect();
    let qeas: Vec<f64> = valid
        .iter()
        .map(|q| quad_quality(q.map(|n| mesh.points[n as usize])).qeas)
        .collect();
    let tag_entries = tag_legend(mesh);
    let bins = qeas_bins(&qeas);
    let qeas_entries = if opts.color_by == ColorBy::Qeas {
        bins.len()
    } else {
        0
    };
    let bbox = if mesh.points.is_empty() {
        BBox::of([Point::new(0.0, 0.0), Point::new(1.0, 1.0)])
    } else {
        BBox::of(mesh.points.iter().copied())
    };
    let title = title_lines(mesh, valid.len(), &qeas, opts.width.max(100) as f64);
    let f = frame(&bbox, opts, title.len(), [qeas_entries, tag_entries.len()]);

    let mut out = String::with_capacity(4096 + valid.len() * 32 + mesh.boundary_edges.len() * 12);
    out.push_str(&format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\">\n",
        opts.width.max(100),
        (f.height / f.px).round(),
        f.width.round(),
        f.height.round()
    ));
    out.push_str(&format!(
        "<title>{}</title>\n",
        xml_escape(&title.join(", "))
    ));
    out.push_str(&format!(
        "<rect width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>\n",
        f.width.round(),
        f.height.round()
    ));
    write_elements(&mut out, mesh, &valid, &qeas, opts, &f);
    write_boundary(&mut out, mesh, &f);
    out.push_str(&format!(
        "<g font-family=\"Helvetica, Arial, sans-serif\" font-size=\"{}\" fill=\"#222222\">\n",
        (FONT_PX * f.px).round()
    ));
    for (i, line) in title.iter().enumerate() {
        out.push_str(&format!(
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" font-weight=\"bold\">{}</text>\n",
            f.margin.round(),
            (f.margin + (TITLE_LINE_PX * i as f64 + 18.0) * f.px).round(),
            (TITLE_FONT_PX * f.px).round(),
            xml_escape(line)
        ));
    }
    if opts.legend {
        let mut y = f.legend_top;
        if opts.color_by == ColorBy::Qeas {
            y = write_legend(
                &mut out,
                &f,
                y,
                "Element quality (QEAS, Table 1 bins)",
                &bins,
            );
        }
        if !tag_entries.is_empty() {
            write_legend(&mut out, &f, y, "Boundary tags", &tag_entries);
        }
    }
    out.push_str("</g>\n</svg>\n");
    out
}

/// The title: counts and QEAS summary, on two lines when one would not fit `width_px`.
fn title_lines(mesh: &QuadMesh, quads: usize, qeas: &[f64], width_px: f64) -> Vec<String> {
    let region = if mesh.region.trim().is_empty() {
        "mesh"
    } else {
        mesh.region.as_str()
    };
    let mut lines = vec![format!(
        "{region}: {quads} quads, {} nodes",
        mesh.points.len()
    )];
    if !qeas.is_empty() {
        let mean = qeas.iter().sum::<f64>() / qeas.len() as f64;
        let max = qeas.iter().copied().fold(0.0, f64::max);
        let stats = format!("QEAS mean {mean:.3}, max {max:.3}");
        // Bold sans-serif glyphs average about 0.62 em.
        let one_line = (lines[0].chars().count() + 2 + stats.len()) as f64 * 0.62 * TITLE_FONT_PX;
        if one_line > width_px * 0.96 {
            lines.push(stats);
        } else {
            lines[0] = format!("{}, {stats}", lines[0]);
        }
    }
    lines
}

/// Table 1 bins with counts and shares, coloured like the elements they count.
fn qeas_bins(qeas: &[f64]) -> Vec<LegendEntry> {
    let mut counts = [0usize; 6];
    for &q in qeas {
        counts[qeas_bin(q)] += 1;
    }
    let total = qeas.len().max(1) as f64;
    (0..6)
        .map(|b| {
            let (lo, hi) = (QEAS_BIN_EDGES[b], QEAS_BIN_EDGES[b + 1]);
            LegendEntry {
                color: qeas_color(level_value(level_of(if b == 5 {
                    0.75
                } else {
                    0.5 * (lo + hi)
                }))),
                line: false,
                label: format!(
                    "{lo}–{hi}: {} ({:.1}%)",
                    counts[b],
                    100.0 * counts[b] as f64 / total
                ),
            }
        })
        .collect()
}

/// Tags that have edges, with their colours.
fn tag_legend(mesh: &QuadMesh) -> Vec<LegendEntry> {
    let mut count = vec![0usize; mesh.tag_names.len()];
    for i in 0..mesh.boundary_edges.len() {
        if let Some(t) = edge_tag(mesh, i) {
            count[t] += 1;
        }
    }
    count
        .iter()
        .enumerate()
        .filter(|(_, &c)| c > 0)
        .map(|(t, &c)| LegendEntry {
            color: TAG_COLORS[t % TAG_COLORS.len()].to_string(),
            line: true,
            label: format!("{} ({c} edges)", mesh.tag_names[t]),
        })
        .collect()
}

fn level_of(q: f64) -> usize {
    let q = if q.is_finite() {
        q.clamp(0.0, 1.0)
    } else {
        1.0
    };
    ((q * LEVELS as f64) as usize).min(LEVELS - 1)
}

fn level_value(level: usize) -> f64 {
    (level as f64 + 0.5) / LEVELS as f64
}

/// Mean element size in pixels.
fn element_px(mesh: &QuadMesh, quads: &[&[u32; 4]], f: &Frame) -> f64 {
    if quads.is_empty() {
        return 0.0;
    }
    let area: f64 = quads
        .iter()
        .map(|q| crate::geom::signed_area(&q.map(|n| mesh.points[n as usize])).abs())
        .sum();
    (area / quads.len() as f64).sqrt() * f.view.scale / f.px
}

fn write_elements(
    out: &mut String,
    mesh: &QuadMesh,
    quads: &[&[u32; 4]],
    qeas: &[f64],
    opts: &SvgOptions,
    f: &Frame,
) {
    let size = element_px(mesh, quads, f);
    let dense = size < DENSE_PX;
    let outline = len((size / 25.0).clamp(0.3, 1.0) * f.px);
    // Quads grouped by fill.
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); LEVELS];
    for (i, &q) in qeas.iter().enumerate() {
        let level = if opts.color_by == ColorBy::Qeas {
            level_of(q)
        } else {
            0
        };
        groups[level].push(i);
    }
    for (level, members) in groups.iter().enumerate() {
        if members.is_empty() {
            continue;
        }
        let fill = match opts.color_by {
            ColorBy::Qeas => qeas_color(level_value(level)),
            ColorBy::None => PLAIN_FILL.to_string(),
        };
        // Dense: a hairline in the fill colour hides anti-aliasing seams between quads.
        let (stroke, width) = if dense && opts.color_by == ColorBy::Qeas {
            (fill.clone(), len(0.5 * f.px))
        } else if dense {
            ("#6b7b8c".to_string(), len(0.3 * f.px))
        } else {
            ("#333333".to_string(), outline.clone())
        };
        out.push_str(&format!(
            "<path fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"{width}\" stroke-linejoin=\"round\" d=\""
        ));
        for &i in members {
            push_polygon(out, &f.view, &quads[i].map(|n| mesh.points[n as usize]));
        }
        out.push_str("\"/>\n");
    }
}

/// Boundary edges per tag, as polylines along the loops.
fn write_boundary(out: &mut String, mesh: &QuadMesh, f: &Frame) {
    let np = mesh.points.len() as u32;
    let ntags = mesh.tag_names.len();
    let mut paths = vec![String::new(); ntags + 1];
    let mut last_end: Vec<Option<(u32, (i64, i64))>> = vec![None; ntags + 1];
    for chain in boundary_loops(mesh) {
        for e in chain {
            let [a, b] = mesh.boundary_edges[e];
            if a >= np || b >= np {
                continue;
            }
            let t = edge_tag(mesh, e).unwrap_or(ntags);
            let d = &mut paths[t];
            let (pb, to) = (f.view.map(mesh.points[b as usize]), b);
            match last_end[t] {
                Some((end, pe)) if end == a => {
                    // Continue the polyline.
                    push_i(d, pb.0 - pe.0, true);
                    push_i(d, pb.1 - pe.1, true);
                }
                _ => {
                    let pa = f.view.map(mesh.points[a as usize]);
                    d.push('M');
                    push_i(d, pa.0, false);
                    push_i(d, pa.1, true);
                    d.push('l');
                    push_i(d, pb.0 - pa.0, false);
                    push_i(d, pb.1 - pa.1, true);
                }
            }
            last_end[t] = Some((to, pb));
        }
    }
    let width = len(2.5 * f.px);
    for (t, d) in paths.iter().enumerate() {
        if d.is_empty() {
            continue;
        }
        let color = if t < ntags {
            TAG_COLORS[t % TAG_COLORS.len()]
        } else {
            "#000000"
        };
        out.push_str(&format!(
            "<path fill=\"none\" stroke=\"{color}\" stroke-width=\"{width}\" stroke-linecap=\"round\" stroke-linejoin=\"round\" d=\"{d}\"/>\n"
        ));
    }
}

/// A legend block: heading, then entries in a grid. Returns the y below it.
fn write_legend(
    out: &mut String,
    f: &Frame,
    top: f64,
    heading: &str,
    entries: &[LegendEntry],
) -> f64 {
    let px = f.px;
    let row = LEGEND_ROW_PX * px;
    let cols = (((f.width / px) - 40.0) / LEGEND_ENTRY_PX).floor().max(1.0) as usize;
    let r = |v: f64| v.round();
    out.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" font-weight=\"bold\">{}</text>\n",
        r(f.margin),
        r(top + 14.0 * px),
        xml_escape(heading)
    ));
    for (i, e) in entries.iter().enumerate() {
        let x = f.margin + (i % cols) as f64 * LEGEND_ENTRY_PX * px;
        let y = top + row * (1 + i / cols) as f64;
        if e.line {
            out.push_str(&format!(
                "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\"/>\n",
                r(x),
                r(y + 9.0 * px),
                r(x + 22.0 * px),
                r(y + 9.0 * px),
                e.color,
                r(3.0 * px)
            ));
        } else {
            out.push_str(&format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" stroke=\"#333333\" stroke-width=\"{}\"/>\n",
                r(x),
                r(y + 2.0 * px),
                r(22.0 * px),
                r(14.0 * px),
                e.color,
                r(0.5 * px)
            ));
        }
        out.push_str(&format!(
            "<text x=\"{}\" y=\"{}\">{}</text>\n",
            r(x + 28.0 * px),
            r(y + 14.0 * px),
            xml_escape(&e.label)
        ));
    }
    top + row * (1 + legend_rows(entries.len(), cols)) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_util::fixtures::{grid, ring};

    /// Tag balance and element counts of an XML document (a light well-formedness check).
    fn elements(svg: &str) -> std::collections::HashMap<String, usize> {
        let mut depth: Vec<String> = Vec::new();
        let mut count = std::collections::HashMap::new();
        let mut rest = svg;
        while let Some(i) = rest.find('<') {
            let end = rest[i..].find('>').expect("unclosed tag") + i;
            let tag = &rest[i + 1..end];
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(depth.pop().as_deref(), Some(name), "mismatched </{name}>");
            } else {
                let name = tag
                    .split_whitespace()
                    .next()
                    .unwrap()
                    .trim_end_matches('/')
                    .to_string();
                *count.entry(name.clone()).or_insert(0) += 1;
                if !tag.ends_with('/') {
                    depth.push(name);
                }
                // Attribute values are quoted and never hold a raw '<' or '&'.
                assert_eq!(tag.matches('"').count() % 2, 0, "{tag}");
            }
            assert!(!rest[..i].contains('<'));
            rest = &rest[end + 1..];
        }
        assert!(depth.is_empty(), "unclosed {depth:?}");
        for (i, _) in svg.match_indices('&') {
            let ent = &svg[i..(i + 6).min(svg.len())];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                    .iter()
                    .any(|e| ent.starts_with(e)),
                "{ent}"
            );
        }
        count
    }

    #[test]
    fn grid_picture_is_well_formed_with_legends() {
        let m = grid(6, 4);
        let svg = write(&m, &SvgOptions::default());
        let c = elements(&svg);
        assert_eq!(c["svg"], 1);
        assert!(svg.contains("plate: 24 quads, 35 nodes"));
        // All squares: one fill level; four tags; six QEAS swatches.
        assert_eq!(
            svg.matches(&format!("fill=\"{}\" stroke", qeas_color(level_value(0))))
                .count(),
            1
        );
        assert_eq!(c["line"], 4);
        assert_eq!(c["rect"], 1 + 6);
        assert!(svg.contains("0–0.1: 24 (100.0%)"));
        assert!(svg.contains("0.5–1: 0 (0.0%)"));
        assert!(svg.contains("bottom (6 edges)"));
        // Large elements get dark outlines.
        assert!(
            svg.contains("stroke=\"#333333\" stroke-width=\"10\" stroke-linejoin"),
            "{svg}"
        );
        // Every quad is one subpath.
        let subpaths: usize = svg
            .lines()
            .filter(|l| l.starts_with("<path fill=\"#"))
            .map(|l| l.matches('z').count())
            .sum();
        assert_eq!(subpaths, 24);
    }

    #[test]
    fn narrow_pictures_wrap_the_title() {
        let m = grid(3, 3);
        let wide = write(&m, &SvgOptions::default());
        assert!(wide.contains("nodes, QEAS mean 0.000"));
        let o = SvgOptions {
            width: 300,
            ..Default::default()
        };
        let narrow = write(&m, &o);
        elements(&narrow);
        assert!(narrow.contains(">plate: 9 quads, 16 nodes</text>"));
        assert!(narrow.contains(">QEAS mean 0.000, max 0.000</text>"));
        assert!(narrow.contains("<title>plate: 9 quads, 16 nodes, QEAS mean"));
    }

    #[test]
    fn y_axis_points_up() {
        let m = grid(1, 1);
        let f = frame(
            &BBox::of(m.points.iter().copied()),
            &SvgOptions::default(),
            1,
            [0, 0],
        );
        let (_, y_low) = f.view.map(Point::new(0.0, 0.0));
        let (_, y_high) = f.view.map(Point::new(0.0, 0.1));
        assert!(y_high < y_low);
        let (x0, _) = f.view.map(Point::new(0.0, 0.0));
        let (x1, _) = f.view.map(Point::new(0.1, 0.0));
        assert_eq!(x1 - x0, VIEW as i64);
    }

    #[test]
    fn skewed_quads_take_warmer_colours() {
        let mut m = grid(2, 1);
        // Shear the top row of nodes: both quads become parallelograms.
        for p in &mut m.points {
            p.x += p.y * 0.8;
        }
        let svg = write(&m, &SvgOptions::default());
        let q = quad_quality(m.quads[0].map(|n| m.points[n as usize])).qeas;
        assert!(q > 0.3);
        assert!(svg.contains(&format!(
            "fill=\"{}\" stroke",
            qeas_color(level_value(level_of(q)))
        )));
        assert!(
            qeas_color(0.0) == "#1a9850"
                && qeas_color(0.5) == "#fee08b"
                && qeas_color(1.0) == "#d73027"
        );
    }

    #[test]
    fn dense_mesh_is_compact_and_plain_option_works() {
        let m = grid(320, 320);
        let svg = write(&m, &SvgOptions::default());
        elements(&svg);
        // ~1e5 quads: no dark outlines, a few bytes per quad.
        let element_paths: Vec<&str> = svg
            .lines()
            .filter(|l| l.starts_with("<path fill=\"#"))
            .collect();
        assert!(!element_paths.is_empty());
        assert!(
            element_paths
                .iter()
                .all(|l| !l.contains("stroke=\"#333333\"")),
            "outlines drawn when dense"
        );
        assert!(svg.len() < 40 * m.quads.len(), "{} bytes", svg.len());
        let opts = SvgOptions {
            color_by: ColorBy::None,
            legend: false,
            ..Default::default()
        };
        let svg = write(&ring(12, 2), &opts);
        let c = elements(&svg);
        assert!(svg.contains(PLAIN_FILL));
        assert!(!svg.contains("QEAS, Table 1"));
        assert_eq!(c.get("rect"), Some(&1));
    }

    #[test]
    fn names_are_escaped_and_empty_mesh_renders() {
        let mut m = ring(8, 1);
        m.region = "a<b & \"c\"".into();
        m.tag_names[0] = "<wall>".into();
        let svg = write(&m, &SvgOptions::default());
        elements(&svg);
        assert!(svg.contains("a&lt;b &amp; &quot;c&quot;"));
        assert!(svg.contains("&lt;wall&gt;"));
        let empty = QuadMesh {
            points: vec![],
            quads: vec![],
            boundary_edges: vec![],
            boundary_tags: vec![],
            tag_names: vec![],
            region: String::new(),
            n_boundary_nodes: 0,
        };
        let svg = write(&empty, &SvgOptions::default());
        elements(&svg);
        assert!(svg.contains("mesh: 0 quads, 0 nodes"));
    }
}
