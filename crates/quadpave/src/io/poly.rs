//! Triangle `.poly` files (planar straight-line graphs).
//!
//! Read as in Triangle: a vertex section (`<count> 2 <#attributes> <#markers>`, then
//! `<vertex #> <x> <y> [attributes] [marker]`), a segment section (`<count> <#markers>`, then
//! `<segment #> <endpoint> <endpoint> [marker]`), a hole section (`<count>`, then
//! `<hole #> <x> <y>`) and an optional regional-attribute section (read and ignored). `#`
//! starts a comment; numbering starts at 0 or 1 (the first vertex's number decides).
//!
//! What quadpave makes of it:
//! - segments are chained into closed loops; every vertex must be on exactly two segments
//!   (open chains, branching vertices and vertices on no segment are errors, with lines);
//! - the loop enclosing the others is the outer boundary; every other loop must lie inside it
//!   and contain a hole point (a loop without one would be an interior constraint, which an
//!   all-quad mesh with these boundary nodes cannot honour);
//! - a segment's marker `N ≠ 0` becomes the tag `markerN`; unmarked segments (marker 0 or
//!   none) are tagged `outer` / `hole1`, `hole2`, ... by their loop;
//! - vertex attributes, vertex markers, regional attributes and area constraints are ignored;
//!   vertices in a separate `.node` file (vertex count 0) are not supported.

use crate::geom::Point;
use crate::validate::{is_point_in_loop, locate_points, points_inside_loops, PointLocation};
use crate::{BoundaryLoop, Domain, Error, Result, TagId};

/// One non-empty line: its 1-based number and its tokens (comments removed).
struct Line<'a> {
    no: usize,
    tokens: Vec<&'a str>,
}

/// Lines in order, with a cursor, and error helpers that know the file name.
struct Reader<'a> {
    file: &'a str,
    lines: Vec<Line<'a>>,
    pos: usize,
    /// Line number of the last line of the file (for "unexpected end" errors).
    last_line: usize,
}

struct Vertex {
    p: Point,
    line: usize,
}

struct Seg {
    a: usize,
    b: usize,
    marker: i64,
    line: usize,
}

/// A closed chain of segments: vertex indices (0-based) and, per edge `i` (vertex `i` to
/// `i + 1`), the segment index.
struct Chain {
    verts: Vec<usize>,
    segs: Vec<usize>,
}

/// Parse a `.poly` file into a domain; segment markers become tags.
pub fn parse(text: &str, file: &str) -> Result<Domain> {
    let mut r = Reader::new(text, file);
    let (verts, base) = r.vertices()?;
    let segs = r.segments(&verts, base)?;
    let holes = r.holes()?;
    r.regions()?;
    let chains = chain_segments(&r, &verts, &segs, base)?;
    build_domain(&r, &verts, &segs, &chains, &holes, base)
}

impl<'a> Reader<'a> {
    fn new(text: &'a str, file: &'a str) -> Self {
        let mut lines = Vec::new();
        let mut last_line = 0;
        for (i, raw) in text.lines().enumerate() {
            last_line = i + 1;
            let content = raw.split('#').next().unwrap_or("");
            let tokens: Vec<&str> = content.split_whitespace().collect();
            if !tokens.is_empty() {
                lines.push(Line { no: i + 1, tokens });
            }
        }
        Reader {
            file,
            lines,
            pos: 0,
            last_line,
        }
    }

    fn err(&self, line: usize, message: String) -> Error {
        Error::Parse {
            file: self.file.to_string(),
            line,
            column: 0,
            message,
        }
    }

    /// Move to the next line (it becomes [`Reader::cur`]); `what` names the expected content.
    fn advance(&mut self, what: &str) -> Result<()> {
        if self.pos >= self.lines.len() {
            return Err(self.err(
                self.last_line,
                format!("unexpected end of file: expected {what}"),
            ));
        }
        self.pos += 1;
        Ok(())
    }

    /// A count from the file bounded by the lines left, for reserving memory (a bogus
    /// count must give an error, not an allocation failure).
    fn cap(&self, n: usize) -> usize {
        n.min(self.lines.len() - self.pos + 1)
    }

    /// The line last moved to.
    fn cur(&self) -> &Line<'a> {
        &self.lines[self.pos - 1]
    }

    fn int(&self, line: &Line, k: usize, what: &str) -> Result<i64> {
        let tok = line
            .tokens
            .get(k)
            .ok_or_else(|| self.err(line.no, format!("missing {what}")))?;
        tok.parse::<i64>()
            .map_err(|_| self.err(line.no, format!("{what} must be an integer, found '{tok}'")))
    }

    fn count(&self, line: &Line, k: usize, what: &str) -> Result<usize> {
        let v = self.int(line, k, what)?;
        usize::try_from(v)
            .map_err(|_| self.err(line.no, format!("{what} must not be negative, found {v}")))
    }

    fn real(&self, line: &Line, k: usize, what: &str) -> Result<f64> {
        let tok = line
            .tokens
            .get(k)
            .ok_or_else(|| self.err(line.no, format!("missing {what}")))?;
        let v = tok
            .parse::<f64>()
            .map_err(|_| self.err(line.no, format!("{what} must be a number, found '{tok}'")))?;
        if !v.is_finite() {
            return Err(self.err(line.no, format!("{what} is not finite: '{tok}'")));
        }
        Ok(v)
    }

    /// The vertex section; returns the vertices and the numbering base (0 or 1).
    fn vertices(&mut self) -> Result<(Vec<Vertex>, i64)> {
        self.advance("the vertex count line '<#vertices> 2 <#attributes> <#markers>'")?;
        let no = self.cur().no;
        let header_tokens = self.cur().tokens.len();
        let (n, dim) = {
            let h = self.cur();
            let n = self.count(h, 0, "the number of vertices")?;
            let dim = if header_tokens > 1 {
                self.int(h, 1, "the dimension")?
            } else {
                2
            };
            (n, dim)
        };
        if dim != 2 {
            return Err(self.err(no, format!("the dimension must be 2, found {dim}")));
        }
        if n == 0 {
            return Err(self.err(
                no,
                "0 vertices: vertices in a separate .node file are not supported; put them in the \
                 .poly file"
                    .into(),
            ));
        }
        let mut verts = Vec::with_capacity(self.cap(n));
        let mut base = 0;
        for i in 0..n {
            self.advance(&format!("vertex {} of {n}", i + 1))?;
            let l = self.cur();
            let no = l.no;
            let num = self.int(l, 0, "the vertex number")?;
            if i == 0 {
                if num != 0 && num != 1 {
                    return Err(self.err(
                        no,
                        format!("vertex numbers must start at 0 or 1, found {num}"),
                    ));
                }
                base = num;
            } else if num != base + i as i64 {
                return Err(self.err(
                    no,
                    format!(
                        "vertex numbers must be consecutive: expected {}, found {num}",
                        base + i as i64
                    ),
                ));
            }
            let x = self.real(l, 1, &format!("the x coordinate of vertex {num}"))?;
            let y = self.real(l, 2, &format!("the y coordinate of vertex {num}"))?;
            verts.push(Vertex {
                p: Point::new(x, y),
                line: no,
            });
        }
        Ok((verts, base))
    }

    fn segments(&mut self, verts: &[Vertex], base: i64) -> Result<Vec<Seg>> {
        self.advance("the segment count line '<#segments> <#markers>'")?;
        let h = self.cur();
        let n = self.count(h, 0, "the number of segments")?;
        let has_markers = if h.tokens.len() > 1 {
            self.int(h, 1, "the number of segment markers")? != 0
        } else {
            false
        };
        let mut segs = Vec::with_capacity(self.cap(n));
        for i in 0..n {
            self.advance(&format!("segment {} of {n}", i + 1))?;
            let l = self.cur();
            let end = |k: usize| -> Result<usize> {
                let v = self.int(l, k, "a segment end point")?;
                let idx = v - base;
                if idx < 0 || idx >= verts.len() as i64 {
                    return Err(self.err(
                        l.no,
                        format!(
                            "segment end point {v} is not a vertex (vertices are numbered {base} to {})",
                            base + verts.len() as i64 - 1
                        ),
                    ));
                }
                Ok(idx as usize)
            };
            let (a, b) = (end(1)?, end(2)?);
            // Triangle reads a missing marker as 0.
            let marker = if has_markers && l.tokens.len() > 3 {
                self.int(l, 3, "the segment marker")?
            } else {
                0
            };
            if a == b {
                return Err(self.err(
                    l.no,
                    format!("segment joins vertex {} to itself", a as i64 + base),
                ));
            }
            segs.push(Seg {
                a,
                b,
                marker,
                line: l.no,
            });
        }
        Ok(segs)
    }

    /// Hole points with their line numbers (a missing hole section means no holes).
    fn holes(&mut self) -> Result<Vec<(Point, usize)>> {
        if self.pos >= self.lines.len() {
            return Ok(Vec::new());
        }
        self.advance("the hole count")?;
        let h = self.cur();
        let n = self.count(h, 0, "the number of holes")?;
        let mut holes = Vec::with_capacity(self.cap(n));
        for i in 0..n {
            self.advance(&format!("hole {} of {n}", i + 1))?;
            let l = self.cur();
            let x = self.real(l, 1, "the hole's x coordinate")?;
            let y = self.real(l, 2, "the hole's y coordinate")?;
            holes.push((Point::new(x, y), l.no));
        }
        Ok(holes)
    }

    /// The optional regional attribute section: checked for shape, then ignored.
    fn regions(&mut self) -> Result<()> {
        if self.pos >= self.lines.len() {
            return Ok(());
        }
        self.advance("the region count")?;
        let h = self.cur();
        let n = self.count(h, 0, "the number of regional attributes")?;
        for i in 0..n {
            self.advance(&format!("region {} of {n}", i + 1))?;
            let l = self.cur();
            self.real(l, 1, "the region's x coordinate")?;
            self.real(l, 2, "the region's y coordinate")?;
        }
        if self.pos < self.lines.len() {
            let l = &self.lines[self.pos];
            return Err(self.err(
                l.no,
                "unexpected content after the regional attribute section".into(),
            ));
        }
        Ok(())
    }
}

/// Chain the segments into closed loops; every vertex must be on exactly two segments.
fn chain_segments(r: &Reader, verts: &[Vertex], segs: &[Seg], base: i64) -> Result<Vec<Chain>> {
    let num = |v: usize| v as i64 + base;
    let mut incident: Vec<Vec<usize>> = vec![Vec::new(); verts.len()];
    for (s, seg) in segs.iter().enumerate() {
        incident[seg.a].push(s);
        incident[seg.b].push(s);
    }
    check_duplicate_segments(r, segs, base)?;
    for (v, inc) in incident.iter().enumerate() {
        let lines = |inc: &[usize]| {
            inc.iter()
                .map(|&s| segs[s].line.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        match inc.len() {
            2 => {}
            0 => {
                return Err(r.err(
                    verts[v].line,
                    format!(
                        "vertex {} is on no segment; quadpave needs closed boundary loops only \
                         (interior points cannot be kept in an all-quad mesh of these boundary nodes)",
                        num(v)
                    ),
                ))
            }
            1 => {
                let (end, end_line) = follow_open_chain(&incident, segs, v);
                return Err(r.err(
                    segs[inc[0]].line,
                    format!(
                        "open chain: the segments from vertex {} (line {}) to vertex {} (line \
                         {end_line}) do not close into a loop (is the segment {}-{} missing?)",
                        num(v),
                        lines(inc),
                        num(end),
                        num(end),
                        num(v)
                    ),
                ));
            }
            k => {
                return Err(r.err(
                    segs[inc[2]].line,
                    format!(
                        "branching vertex: vertex {} is on {k} segments (lines {}); each boundary \
                         vertex must be on exactly two",
                        num(v),
                        lines(inc)
                    ),
                ))
            }
        }
    }
    let mut used = vec![false; segs.len()];
    let mut chains = Vec::new();
    for s0 in 0..segs.len() {
        if used[s0] {
            continue;
        }
        let start = segs[s0].a;
        let (mut v, mut s) = (start, s0);
        let mut chain = Chain {
            verts: Vec::new(),
            segs: Vec::new(),
        };
        loop {
            used[s] = true;
            chain.verts.push(v);
            chain.segs.push(s);
            v = if segs[s].a == v { segs[s].b } else { segs[s].a };
            if v == start {
                break;
            }
            s = if incident[v][0] == s {
                incident[v][1]
            } else {
                incident[v][0]
            };
        }
        chains.push(chain);
    }
    Ok(chains)
}

/// From a vertex on one segment, follow the chain to its other end (a vertex not on exactly
/// two segments); returns that vertex and the line of the last segment.
fn follow_open_chain(incident: &[Vec<usize>], segs: &[Seg], start: usize) -> (usize, usize) {
    let (mut v, mut s) = (start, incident[start][0]);
    for _ in 0..segs.len() {
        v = if segs[s].a == v { segs[s].b } else { segs[s].a };
        if incident[v].len() != 2 {
            break;
        }
        s = if incident[v][0] == s {
            incident[v][1]
        } else {
            incident[v][0]
        };
    }
    (v, segs[s].line)
}

fn check_duplicate_segments(r: &Reader, segs: &[Seg], base: i64) -> Result<()> {
    let mut keys: Vec<((usize, usize), usize)> = segs
        .iter()
        .enumerate()
        .map(|(i, s)| ((s.a.min(s.b), s.a.max(s.b)), i))
        .collect();
    keys.sort_unstable();
    for w in keys.windows(2) {
        if w[0].0 == w[1].0 {
            let (first, second) = (&segs[w[0].1], &segs[w[1].1]);
            let (a, b) = w[0].0;
            return Err(r.err(
                second.line.max(first.line),
                format!(
                    "segment {}-{} appears twice (lines {} and {})",
                    a as i64 + base,
                    b as i64 + base,
                    first.line.min(second.line),
                    first.line.max(second.line)
                ),
            ));
        }
    }
    Ok(())
}

/// "the loop through vertices 4, 5, 6, ... (segment lines 20-27)" for messages.
fn describe_chain(chain: &Chain, segs: &[Seg], base: i64) -> String {
    const SHOWN: usize = 5;
    let mut vs: Vec<String> = chain
        .verts
        .iter()
        .take(SHOWN)
        .map(|&v| (v as i64 + base).to_string())
        .collect();
    if chain.verts.len() > SHOWN {
        vs.push("...".into());
    }
    let lines: Vec<usize> = chain.segs.iter().map(|&s| segs[s].line).collect();
    let (lo, hi) = (
        lines.iter().min().copied().unwrap_or(0),
        lines.iter().max().copied().unwrap_or(0),
    );
    format!(
        "the loop through vertices {} (segments on lines {lo}-{hi})",
        vs.join(", ")
    )
}

fn build_domain(
    r: &Reader,
    verts: &[Vertex],
    segs: &[Seg],
    chains: &[Chain],
    holes: &[(Point, usize)],
    base: i64,
) -> Result<Domain> {
    if chains.is_empty() {
        return Err(r.err(
            r.last_line,
            "no segments: the boundary must be given as closed loops of segments".into(),
        ));
    }
    let points: Vec<Vec<Point>> = chains
        .iter()
        .map(|c| c.verts.iter().map(|&v| verts[v].p).collect())
        .collect();
    // The outer loop encloses the others, so it has the largest area.
    let outer = (0..chains.len())
        .max_by(|&i, &j| {
            crate::geom::signed_area(&points[i])
                .abs()
                .total_cmp(&crate::geom::signed_area(&points[j]).abs())
        })
        .unwrap_or(0);
    let first_seg_line = |c: usize| segs[chains[c].segs[0]].line;
    let inner: Vec<usize> = (0..chains.len()).filter(|&c| c != outer).collect();
    let probes: Vec<Point> = inner.iter().map(|&c| points[c][0]).collect();
    let located = locate_points(&probes, &points[outer]);
    for (&c, &loc) in inner.iter().zip(&located) {
        if loc != PointLocation::Inside {
            return Err(r.err(
                first_seg_line(c),
                format!(
                    "{} is not inside the outer boundary ({}); quadpave meshes one connected \
                     region bounded by one outer loop",
                    describe_chain(&chains[c], segs, base),
                    describe_chain(&chains[outer], segs, base)
                ),
            ));
        }
    }
    check_hole_points(r, segs, chains, &points, outer, holes, base)?;

    let order: Vec<usize> = std::iter::once(outer)
        .chain((0..chains.len()).filter(|&c| c != outer))
        .collect();
    let mut domain = Domain {
        name: String::new(),
        region: "domain".to_string(),
        loops: Vec::with_capacity(order.len()),
        tags: Vec::new(),
    };
    for (k, &c) in order.iter().enumerate() {
        let default = if k == 0 {
            "outer".to_string()
        } else {
            format!("hole{k}")
        };
        let edge_tags: Vec<TagId> = chains[c]
            .segs
            .iter()
            .map(|&s| match segs[s].marker {
                0 => domain.tag_id(&default),
                m => domain.tag_id(&format!("marker{m}")),
            })
            .collect();
        domain.loops.push(BoundaryLoop {
            points: points[c].clone(),
            edge_tags,
        });
    }
    domain.orient();
    Ok(domain)
}

/// Every inner loop must contain a hole point, and every hole point must be in an inner loop.
fn check_hole_points(
    r: &Reader,
    segs: &[Seg],
    chains: &[Chain],
    points: &[Vec<Point>],
    outer: usize,
    holes: &[(Point, usize)],
    base: i64,
) -> Result<()> {
    let inner: Vec<usize> = (0..chains.len()).filter(|&c| c != outer).collect();
    let inner_pts: Vec<&[Point]> = inner.iter().map(|&c| points[c].as_slice()).collect();
    let hole_pts: Vec<Point> = holes.iter().map(|h| h.0).collect();
    let pairs = points_inside_loops(&hole_pts, &inner_pts);
    let mut has_hole = vec![false; chains.len()];
    let mut marks = vec![false; holes.len()];
    for &(h, k) in &pairs {
        has_hole[inner[k]] = true;
        marks[h] = true;
    }
    if let Some(h) = marks.iter().position(|&m| !m) {
        let (p, line) = holes[h];
        let where_ = if is_point_in_loop(p, &points[outer]) {
            "it is inside the meshed region, not inside any inner loop (it would eat the region)"
        } else {
            "it is outside the outer boundary"
        };
        return Err(r.err(
            line,
            format!("hole point ({}, {}) marks no hole: {where_}", p.x, p.y),
        ));
    }
    if let Some(c) = (0..chains.len()).find(|&c| c != outer && !has_hole[c]) {
        return Err(r.err(
            segs[chains[c].segs[0]].line,
            format!(
                "{} lies inside the outer boundary but no hole point marks it as a hole; an \
                 interior constraint loop cannot be meshed by quadpave (add a hole point inside it \
                 if it is a hole)",
                describe_chain(&chains[c], segs, base)
            ),
        ));
    }
    Ok(())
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

    fn parse_err(text: &str) -> (usize, String) {
        match parse(text, "t.poly") {
            Err(Error::Parse {
                line,
                message,
                file,
                ..
            }) => {
                assert_eq!(file, "t.poly");
                (line, message)
            }
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    /// The tag name of the edge joining `a` and `b` (either direction).
    fn tag_of(d: &Domain, a: Point, b: Point) -> Option<String> {
        for l in &d.loops {
            let n = l.len();
            for i in 0..n {
                let (p, q) = (l.points[i], l.points[(i + 1) % n]);
                if (p == a && q == b) || (p == b && q == a) {
                    return Some(d.tags[l.edge_tags[i] as usize].clone());
                }
            }
        }
        None
    }

    #[test]
    fn plate_with_hole_and_markers() {
        let d = parse(&fixture("plate_hole.poly"), "plate_hole.poly").unwrap();
        crate::validate::validate(&d).unwrap();
        assert_eq!(d.loops.len(), 2);
        assert_eq!(d.loops[0].len(), 8);
        assert_eq!(d.loops[1].len(), 4);
        assert!(d.loops[0].signed_area() > 0.0 && d.loops[1].signed_area() < 0.0);
        // Coordinates exactly as written.
        assert!(d.loops[0].points.contains(&Point::new(0.1, 0.0)));
        assert!(d.loops[0]
            .points
            .contains(&Point::new(4.0, 0.30000000000000004)));
        let p = Point::new;
        assert_eq!(
            tag_of(&d, p(0.0, 0.0), p(0.1, 0.0)).as_deref(),
            Some("marker3")
        );
        assert_eq!(
            tag_of(&d, p(4.0, 0.0), p(4.0, 0.30000000000000004)).as_deref(),
            Some("marker2")
        );
        assert_eq!(
            tag_of(&d, p(0.0, 2.0), p(0.0, 0.0)).as_deref(),
            Some("outer")
        );
        assert_eq!(
            tag_of(&d, p(1.0, 1.0), p(2.0, 1.0)).as_deref(),
            Some("hole1")
        );
        assert_eq!(
            tag_of(&d, p(2.0, 1.0), p(2.0, 1.5)).as_deref(),
            Some("marker7")
        );
    }

    #[test]
    fn read_domain_end_to_end() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/input");
        let d = crate::io::read_domain(&dir.join("plate_hole.poly")).unwrap();
        assert_eq!(d.name, "plate_hole");
        let err = crate::io::read_domain(&dir.join("open_chain.poly"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("open_chain.poly:8:") && err.contains("open chain"),
            "{err}"
        );
    }

    #[test]
    fn zero_based_no_markers_outer_listed_last() {
        // The hole's segments come first; the enclosing loop is still the outer one.
        let text = "8 2 0 0\n0 1 1\n1 2 1\n2 2 2\n3 1 2\n4 0 0\n5 3 0\n6 3 3\n7 0 3\n\
                    8 0\n0 0 1\n1 1 2\n2 2 3\n3 3 0\n4 4 5\n5 5 6\n6 6 7\n7 7 4\n1\n0 1.5 1.5\n";
        let d = parse(text, "t.poly").unwrap();
        assert_eq!(d.loops[0].len(), 4);
        assert!(d.loops[0].points.contains(&Point::new(3.0, 3.0)));
        assert_eq!(d.tags, vec!["outer".to_string(), "hole1".to_string()]);
        crate::validate::validate(&d).unwrap();
    }

    #[test]
    fn open_chain_is_located() {
        let (line, msg) = parse_err(&fixture("open_chain.poly"));
        assert!(
            msg.contains("open chain: the segments from vertex 1 (line 8) to vertex 4 (line 11)"),
            "{msg}"
        );
        assert!(msg.contains("segment 4-1 missing"), "{msg}");
        assert_eq!(line, 8);
    }

    #[test]
    fn branching_and_unused_vertices() {
        // Vertex 1 on three segments.
        let text = "4 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n5 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n5 1 3\n";
        let (line, msg) = parse_err(text);
        assert!(
            msg.contains("branching vertex: vertex 1 is on 3 segments"),
            "{msg}"
        );
        assert!(msg.contains("lines 7, 10, 11"), "{msg}");
        assert_eq!(line, 11);
        let text =
            "5 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n5 0.5 0.5\n4 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n";
        let (line, msg) = parse_err(text);
        assert!(msg.contains("vertex 5 is on no segment"), "{msg}");
        assert_eq!(line, 6);
    }

    #[test]
    fn inner_loop_needs_a_hole_point() {
        let text = "8 2 0 0\n1 0 0\n2 3 0\n3 3 3\n4 0 3\n5 1 1\n6 2 1\n7 2 2\n8 1 2\n\
                    8 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n5 5 6\n6 6 7\n7 7 8\n8 8 5\n0\n";
        let (line, msg) = parse_err(text);
        assert!(
            msg.contains("vertices 5, 6, 7, 8") && msg.contains("no hole point"),
            "{msg}"
        );
        assert_eq!(line, 15);
        // A hole point in the region itself is an error too.
        let text = text.replace("\n0\n", "\n2\n1 1.5 1.5\n2 0.5 0.5\n");
        let (line, msg) = parse_err(&text);
        assert!(msg.contains("hole point (0.5, 0.5) marks no hole"), "{msg}");
        assert_eq!(line, 21);
    }

    #[test]
    fn disjoint_loops_are_rejected() {
        let text = "6 2 0 0\n1 0 0\n2 1 0\n3 0 1\n4 5 5\n5 7 5\n6 5 7\n6 0\n1 1 2\n2 2 3\n3 3 1\n4 4 5\n5 5 6\n6 6 4\n1\n1 5.5 5.5\n";
        let (_, msg) = parse_err(text);
        assert!(msg.contains("is not inside the outer boundary"), "{msg}");
    }

    /// Truncated and corrupted files give errors, never panics.
    #[test]
    fn corrupted_files_never_panic() {
        let mut state = 5u64;
        let mut rnd = |n: usize| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) as usize) % n
        };
        let junk = [b'0', b'1', b'3', b'-', b' ', b'\n', b'#', b'x', b'9', b'.'];
        let text = fixture("plate_hole.poly");
        for k in 0..text.len() {
            let _ = parse(&text[..k], "t.poly");
        }
        for _ in 0..2000 {
            let mut bytes = text.clone().into_bytes();
            for _ in 0..2 {
                let i = rnd(bytes.len());
                bytes[i] = junk[rnd(junk.len())];
            }
            let _ = parse(&String::from_utf8(bytes).unwrap(), "t.poly");
        }
        assert!(parse("99999999999999 2 0 0\n1 0 0\n", "t").is_err());
    }

    #[test]
    fn malformed_numbers_and_sections() {
        let (line, msg) = parse_err("3 2 0 0\n1 0 0\n2 1 x\n3 0 1\n");
        assert_eq!(line, 3);
        assert!(
            msg.contains("y coordinate of vertex 2") && msg.contains("'x'"),
            "{msg}"
        );
        let (line, msg) = parse_err("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n2 2 4\n");
        assert_eq!(line, 7);
        assert!(msg.contains("segment end point 4 is not a vertex"), "{msg}");
        let (_, msg) = parse_err("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n");
        assert!(
            msg.contains("unexpected end of file: expected segment 2 of 3"),
            "{msg}"
        );
        let (_, msg) = parse_err("3 3 0 0\n");
        assert!(msg.contains("dimension must be 2"), "{msg}");
        let (_, msg) = parse_err("0 2 0 0\n3 0\n");
        assert!(msg.contains(".node file"), "{msg}");
        let (line, msg) = parse_err("3 2 0 0\n1 0 0\n3 1 0\n3 0 1\n");
        assert_eq!(line, 3);
        assert!(msg.contains("consecutive"), "{msg}");
        let (_, msg) = parse_err("3 2 0 0\n1 0 0\n2 1 inf\n3 0 1\n");
        assert!(msg.contains("not finite"), "{msg}");
        let (line, msg) =
            parse_err("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n4 0\n1 1 2\n2 2 3\n3 3 1\n4 2 1\n");
        assert!(
            msg.contains("segment 1-2 appears twice (lines 6 and 9)"),
            "{msg}"
        );
        assert_eq!(line, 9);
    }
}
