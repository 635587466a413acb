//! Order-preserving OFF reader: `OFF` and its variants `COFF`, `NOFF`, `CNOFF`, `STOFF`,
//! `4OFF`, `nOFF`, `4nOFF`, ... (Geomview's `[ST][C][N][4][n]OFF`).
//!
//! - The header keyword is optional (Geomview allows leaving it out); `OFF BINARY` is
//!   reported as [`ReadError::Unsupported`].
//! - `4` adds a homogeneous coordinate; `nOFF` is followed by the dimension `n` (any
//!   `n >= 1`), so `4nOFF` has `n + 1` coordinates per vertex. [`TriangleSoup::dim`] is
//!   that number, and the coordinates are kept exactly as written.
//! - The dimension and the counts `nv nf [ne]` may follow the keyword on its line or come
//!   on the next lines. `ne` and any edge records are ignored.
//! - Records are line based: one vertex or face per line. Values after a vertex's
//!   coordinates (normals, colours, texture coordinates) and after a face's indices
//!   (colours) are ignored.
//! - `#` starts a comment that runs to the end of the line; blank lines are skipped.
//! - Faces `k i1 ... ik` with `k > 3` are fan-triangulated; indices are 0-based and kept
//!   as written (out-of-range indices are for [`crate::inspect`] to report).

use super::{ReadError, push_polygon};
use crate::soup::{Provenance, TriangleSoup};

/// Non-blank, comment-stripped lines as whitespace-separated tokens, with 1-based numbers.
struct Lines<'a> {
    /// The bytes not read yet.
    rest: &'a [u8],
    /// The number of the last line read.
    line: u64,
    /// The number of the last line of the file (a final newline does not start a line).
    last_line: u64,
}

impl<'a> Lines<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        let newlines = bytes.iter().filter(|&&b| b == b'\n').count() as u64;
        let last_line = (newlines + u64::from(!bytes.ends_with(b"\n"))).max(1);
        Lines {
            rest: bytes,
            line: 0,
            last_line,
        }
    }

    /// Fills `tokens` with the next line holding any token and returns its number.
    fn next_line(&mut self, tokens: &mut Vec<&'a [u8]>) -> Option<u64> {
        while self.line < self.last_line {
            let (raw, rest) = match self.rest.iter().position(|&b| b == b'\n') {
                Some(p) => (
                    self.rest.get(..p).unwrap_or(&[]),
                    self.rest.get(p + 1..).unwrap_or(&[]),
                ),
                None => (self.rest, &[][..]),
            };
            self.rest = rest;
            self.line += 1;
            let content = match raw.iter().position(|&b| b == b'#') {
                Some(p) => raw.get(..p).unwrap_or(raw),
                None => raw,
            };
            tokens.clear();
            tokens.extend(
                content
                    .split(|b| b.is_ascii_whitespace())
                    .filter(|t| !t.is_empty()),
            );
            if !tokens.is_empty() {
                return Some(self.line);
            }
        }
        None
    }
}

/// A token as text, for messages and number parsing (`None` if not UTF-8).
fn text(token: &[u8]) -> Option<&str> {
    std::str::from_utf8(token).ok()
}

fn shown(token: &[u8]) -> String {
    String::from_utf8_lossy(token).into_owned()
}

/// A line number as stored in [`Provenance`] (saturating; no real file has 4 billion lines).
fn line_u32(line: u64) -> u32 {
    u32::try_from(line).unwrap_or(u32::MAX)
}

/// Parses a non-negative count.
fn parse_count(token: &[u8], line: u64, what: &str) -> Result<u64, ReadError> {
    text(token)
        .and_then(|t| t.parse::<u64>().ok())
        .ok_or_else(|| {
            ReadError::parse(
                line,
                format!("{what} `{}` is not a non-negative integer", shown(token)),
            )
        })
}

/// Parses a 0-based vertex index that must fit `u32`.
fn parse_index(token: &[u8], line: u64) -> Result<u32, ReadError> {
    let t = text(token).unwrap_or("");
    if let Ok(v) = t.parse::<u32>() {
        return Ok(v);
    }
    let message = match t.parse::<i128>() {
        Ok(v) if v < 0 => format!("negative vertex index {v}"),
        Ok(v) => format!("vertex index {v} does not fit 32 bits"),
        Err(_) => format!("`{}` is not a vertex index", shown(token)),
    };
    Err(ReadError::parse(line, message))
}

/// The header keyword's flags: `(homogeneous "4", dimension given "n")`, or `None` if
/// `token` is not an OFF keyword. Accepts the prefixes `ST`, `C`, `N`, `4`, `n` in any
/// order, each at most once.
fn parse_keyword(token: &[u8]) -> Option<(bool, bool)> {
    let mut s = token;
    let (mut st, mut c, mut n_normals, mut four, mut n_dim) = (false, false, false, false, false);
    while s != b"OFF" {
        let (flag, len) = match s {
            [b'S', b'T', ..] => (&mut st, 2),
            [b'C', ..] => (&mut c, 1),
            [b'N', ..] => (&mut n_normals, 1),
            [b'4', ..] => (&mut four, 1),
            [b'n', ..] => (&mut n_dim, 1),
            _ => return None,
        };
        if *flag {
            return None;
        }
        *flag = true;
        s = s.get(len..)?;
    }
    Some((four, n_dim))
}

/// Reads an OFF file (see the module documentation).
pub(crate) fn read_off(bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    let mut lines = Lines::new(bytes);
    let mut tokens: Vec<&[u8]> = Vec::with_capacity(16);
    let Header { dim, nv, nf } = read_header(&mut lines, &mut tokens)?;

    // Capacities are hints, capped by what the file could hold.
    let per_vertex_bytes = dim.saturating_mul(2).max(2);
    let max_vertices = bytes.len() / per_vertex_bytes;
    let nv_cap = usize::try_from(nv).unwrap_or(usize::MAX).min(max_vertices);
    let nf_cap = usize::try_from(nf)
        .unwrap_or(usize::MAX)
        .min(bytes.len() / 8);
    let mut coords: Vec<f64> = Vec::with_capacity(nv_cap.saturating_mul(dim));
    let mut faces: Vec<[u32; 3]> = Vec::with_capacity(nf_cap);
    let mut prov = Provenance {
        unit: "line",
        vertex_lines: Vec::with_capacity(nv_cap),
        face_lines: Vec::with_capacity(nf_cap),
        ..Provenance::default()
    };

    read_vertices(&mut lines, &mut tokens, dim, nv, &mut coords, &mut prov)?;
    read_faces(&mut lines, &mut tokens, nf, &mut faces, &mut prov)?;
    Ok(TriangleSoup {
        dim,
        coords,
        faces,
        provenance: Some(prov),
    })
}

/// What the header announces.
struct Header {
    /// Coordinates per vertex.
    dim: usize,
    /// Vertex count.
    nv: u64,
    /// Face count.
    nf: u64,
}

/// Reads the header: `[keyword [BINARY]] [dim] nv nf [ne]`, spread over one or more lines.
fn read_header<'a>(lines: &mut Lines<'a>, tokens: &mut Vec<&'a [u8]>) -> Result<Header, ReadError> {
    let Some(mut line) = lines.next_line(tokens) else {
        return Err(ReadError::truncated(
            lines.last_line,
            "empty file: expected an OFF header",
        ));
    };
    let first = tokens.first().copied().unwrap_or(b"");
    let (mut dim, mut pos) = (3usize, 0usize);
    let header_line = line;
    if !first.iter().all(u8::is_ascii_digit) {
        let (four, n_dim) = parse_keyword(first).ok_or_else(|| {
            ReadError::parse(
                line,
                format!(
                    "`{}` is not an OFF header (expected OFF, COFF, NOFF, nOFF, ...)",
                    shown(first)
                ),
            )
        })?;
        pos = 1;
        if tokens.get(1).is_some_and(|t| *t == b"BINARY") {
            return Err(ReadError::Unsupported {
                message: format!("binary OFF (`{} BINARY`)", shown(first)),
            });
        }
        if n_dim {
            if tokens.len() <= pos {
                line = lines.next_line(tokens).ok_or_else(|| {
                    ReadError::truncated(lines.last_line, "expected the dimension after nOFF")
                })?;
                pos = 0;
            }
            let token = tokens.get(pos).copied().unwrap_or(b"");
            let n = parse_count(token, line, "dimension")?;
            if n == 0 {
                return Err(ReadError::parse(line, "dimension 0 (nOFF needs n >= 1)"));
            }
            dim = usize::try_from(n)
                .map_err(|_| ReadError::parse(line, format!("dimension {n} is too large")))?;
            pos += 1;
        }
        if four {
            dim = dim
                .checked_add(1)
                .ok_or_else(|| ReadError::parse(header_line, "dimension is too large"))?;
        }
        if tokens.len() <= pos {
            line = lines.next_line(tokens).ok_or_else(|| {
                ReadError::truncated(
                    lines.last_line,
                    "expected the counts `vertices faces edges`",
                )
            })?;
            pos = 0;
        }
    }
    let counts = tokens.get(pos..).unwrap_or(&[]);
    let (Some(&nv_tok), Some(&nf_tok)) = (counts.first(), counts.get(1)) else {
        return Err(ReadError::parse(
            line,
            "expected the counts `vertices faces edges`",
        ));
    };
    let nv = parse_count(nv_tok, line, "vertex count")?;
    let nf = parse_count(nf_tok, line, "face count")?;

    Ok(Header { dim, nv, nf })
}

/// Reads `nv` vertex records of `dim` coordinates each.
fn read_vertices<'a>(
    lines: &mut Lines<'a>,
    tokens: &mut Vec<&'a [u8]>,
    dim: usize,
    nv: u64,
    coords: &mut Vec<f64>,
    prov: &mut Provenance,
) -> Result<(), ReadError> {
    for i in 0..nv {
        let line = lines.next_line(tokens).ok_or_else(|| {
            ReadError::truncated(
                lines.last_line,
                format!("expected {nv} vertices, found {i}"),
            )
        })?;
        if tokens.len() < dim {
            return Err(ReadError::parse(
                line,
                format!(
                    "vertex record has {} values, expected {dim} coordinates",
                    tokens.len()
                ),
            ));
        }
        for token in tokens.iter().take(dim) {
            let x: f64 = text(token).and_then(|t| t.parse().ok()).ok_or_else(|| {
                ReadError::parse(line, format!("`{}` is not a number", shown(token)))
            })?;
            coords.push(x);
        }
        prov.vertex_lines.push(line_u32(line));
    }

    Ok(())
}

/// Reads `nf` face records, fan-triangulating polygons.
fn read_faces<'a>(
    lines: &mut Lines<'a>,
    tokens: &mut Vec<&'a [u8]>,
    nf: u64,
    faces: &mut Vec<[u32; 3]>,
    prov: &mut Provenance,
) -> Result<(), ReadError> {
    let mut corners: Vec<u32> = Vec::with_capacity(8);
    for j in 0..nf {
        let line = lines.next_line(tokens).ok_or_else(|| {
            ReadError::truncated(lines.last_line, format!("expected {nf} faces, found {j}"))
        })?;
        let k = parse_count(
            tokens.first().copied().unwrap_or(b""),
            line,
            "face corner count",
        )?;
        if k < 3 {
            return Err(ReadError::parse(
                line,
                format!("face has {k} corners, expected at least 3"),
            ));
        }
        corners.clear();
        let mut listed = tokens.iter().skip(1);
        for _ in 0..k {
            let token = listed.next().ok_or_else(|| {
                ReadError::parse(
                    line,
                    format!(
                        "face record lists {} indices, expected {k}",
                        tokens.len().saturating_sub(1)
                    ),
                )
            })?;
            corners.push(parse_index(token, line)?);
        }
        push_polygon(faces, prov, &corners, line_u32(line));
    }

    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines_of(soup: &TriangleSoup) -> (Vec<u32>, Vec<u32>) {
        let p = soup.provenance.as_ref().unwrap();
        (p.vertex_lines.clone(), p.face_lines.clone())
    }

    #[test]
    fn off_keeps_positions_order_and_line_numbers() {
        let text = b"OFF\n# a comment\n4 2 0\n0 0 0\n1.5 0 0 # trailing comment\n\n0 2.25 0\n-1 -1 1e-3\n3 0 1 2\n3 2 1 3\n";
        let soup = read_off(text).unwrap();
        assert_eq!(soup.dim, 3);
        assert_eq!(
            soup.coords,
            vec![
                0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 2.25, 0.0, -1.0, -1.0, 1e-3
            ]
        );
        assert_eq!(soup.faces, vec![[0, 1, 2], [2, 1, 3]]);
        assert_eq!(lines_of(&soup), (vec![4, 5, 7, 8], vec![9, 10]));
        assert_eq!(soup.provenance.unwrap().unit, "line");
    }

    #[test]
    fn off_counts_on_the_header_line_and_coff_extra_values_ignored() {
        let text = b"COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 10 20 30\n";
        let soup = read_off(text).unwrap();
        assert_eq!(soup.n_vertices(), 3);
        assert_eq!(soup.vertex(1), &[1.0, 0.0, 0.0]);
        assert_eq!(soup.faces, vec![[0, 1, 2]]);
        assert_eq!(lines_of(&soup), (vec![2, 3, 4], vec![5]));
    }

    #[test]
    fn off_without_keyword_and_with_cnoff_normals() {
        let soup = read_off(b"3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
        assert_eq!((soup.n_vertices(), soup.faces.len()), (3, 1));
        let soup = read_off(b"CNOFF\n3 1 0\n0 0 0 0 0 1 1 1 1 1\n1 0 0 0 0 1 1 1 1 1\n0 1 0 0 0 1 1 1 1 1\n3 0 1 2\n").unwrap();
        assert_eq!(
            soup.coords,
            vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        );
    }

    #[test]
    fn noff_with_dimension_4_keeps_four_coordinates() {
        let text = b"nOFF\n4\n3 1 0\n0 0 0 9\n1 0 0 8\n0 1 0 7\n3 0 1 2\n";
        let soup = read_off(text).unwrap();
        assert_eq!(soup.dim, 4);
        assert_eq!(soup.vertex(2), &[0.0, 1.0, 0.0, 7.0]);
        assert_eq!(lines_of(&soup), (vec![4, 5, 6], vec![7]));
        // Dimension and counts on the header line; `4nOFF` adds one coordinate.
        let soup = read_off(b"4nOFF 2 3 1 0\n0 0 1\n1 0 1\n0 1 1\n3 0 1 2\n").unwrap();
        assert_eq!(soup.dim, 3);
        assert_eq!(soup.vertex(1), &[1.0, 0.0, 1.0]);
        // 4OFF: homogeneous coordinates.
        let soup = read_off(b"4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n").unwrap();
        assert_eq!(soup.dim, 4);
        assert_eq!(soup.coords.len(), 12);
    }

    #[test]
    fn off_fan_triangulates_polygons() {
        let text = b"OFF\n5 1 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n5 0 1 2 3 4 1 1 1\n";
        let soup = read_off(text).unwrap();
        assert_eq!(soup.faces, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
        let p = soup.provenance.unwrap();
        assert_eq!(p.face_lines, vec![8, 8, 8]);
        assert_eq!(p.triangulated_polygons, 1);
    }

    #[test]
    fn off_keeps_out_of_range_indices_but_rejects_negative_and_huge_ones() {
        let soup = read_off(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").unwrap();
        assert_eq!(soup.faces, vec![[0, 1, 7]]);
        let e = read_off(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n").unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(6)));
        assert!(e.to_string().contains("negative"), "{e}");
        let e = read_off(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 4294967296 2\n").unwrap_err();
        assert!(e.to_string().contains("32 bits"), "{e}");
    }

    #[test]
    fn off_parse_errors_name_the_line() {
        let e = read_off(b"OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n").unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(4)));
        let e = read_off(b"OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n").unwrap_err();
        assert_eq!(e.line(), Some(4));
        let e = read_off(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n").unwrap_err();
        assert_eq!(e.line(), Some(6));
        assert!(e.to_string().contains("2 corners"), "{e}");
        let e = read_off(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n").unwrap_err();
        assert_eq!(e.line(), Some(6));
        let e = read_off(b"# c\nPFF\n3 1 0\n").unwrap_err();
        assert_eq!(e.line(), Some(2));
        let e = read_off(b"OFF\n3 x 0\n").unwrap_err();
        assert_eq!(e.line(), Some(2));
        let e = read_off(b"nOFF 0\n3 1 0\n").unwrap_err();
        assert_eq!(e.kind_name(), "parse_error");
    }

    #[test]
    fn off_truncated_files_say_what_was_expected() {
        let e = read_off(b"OFF\n4 1 0\n0 0 0\n1 0 0\n").unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("truncated_file", Some(4)));
        assert!(
            e.to_string().contains("expected 4 vertices, found 2"),
            "{e}"
        );
        let e = read_off(b"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2").unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("truncated_file", Some(6)));
        assert!(e.to_string().contains("expected 2 faces, found 1"), "{e}");
        assert_eq!(read_off(b"").unwrap_err().kind_name(), "truncated_file");
        assert_eq!(
            read_off(b"OFF\n").unwrap_err().kind_name(),
            "truncated_file"
        );
    }

    #[test]
    fn off_huge_counts_do_not_allocate_and_are_truncated() {
        let e = read_off(b"OFF\n1000000000000000000 1000000000000000000 0\n0 0 0\n").unwrap_err();
        assert_eq!(e.kind_name(), "truncated_file");
        let e = read_off(b"nOFF 1000000000000 1 0 0\n0 0 0\n").unwrap_err();
        assert_eq!(e.kind_name(), "parse_error");
    }

    #[test]
    fn binary_off_is_unsupported() {
        let e = read_off(b"OFF BINARY\n\0\0\0\x03").unwrap_err();
        assert_eq!(e.kind_name(), "unsupported");
    }
}
