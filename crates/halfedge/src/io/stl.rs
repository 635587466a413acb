//! STL reader (ascii and binary) on top of `stl_io`, welding bit-identical positions in
//! order of first appearance.
//!
//! `stl_io` parses the triangles; the welding is done here (as `stl_io` would, with the
//! same bit-pattern key and first-appearance order) so that each vertex can record the
//! triangle it first appeared in. [`Provenance`] has unit `"record"`: `face_lines` holds
//! the 1-based triangle number, `vertex_lines` the number of the triangle where the
//! vertex first appeared. Positions are the file's `f32` values converted to `f64`
//! exactly.
//!
//! Format detection: a file whose size is exactly `84 + 50·n` for the triangle count `n`
//! in its header is binary, whatever its first bytes say (many binary files start with
//! `solid`). Otherwise a file starting with `solid` and holding no NUL byte near its start
//! is ascii; anything else is binary. Binary files shorter than `84 + 50·n` bytes are
//! reported as truncated before `stl_io` sees them. Ascii errors name the line.

use super::ReadError;
use crate::soup::{Provenance, TriangleSoup};
use std::collections::HashMap;
use std::io::{Read, Seek, SeekFrom};

/// A read-only stream over `head ++ tail` without copying either: used to show `stl_io`
/// a first line it accepts (`solid ` with its space) or to hide a binary file's `solid`
/// header from its ascii probe.
struct Spliced<'a> {
    head: &'a [u8],
    tail: &'a [u8],
    pos: u64,
}

impl Spliced<'_> {
    fn len(&self) -> u64 {
        (self.head.len() + self.tail.len()) as u64
    }
}

impl Read for Spliced<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let head_len = self.head.len() as u64;
        let src: &[u8] = if self.pos < head_len {
            self.head.get(self.pos as usize..).unwrap_or(&[])
        } else {
            usize::try_from(self.pos - head_len)
                .ok()
                .and_then(|p| self.tail.get(p..))
                .unwrap_or(&[])
        };
        let n = src.len().min(buf.len());
        if let (Some(dst), Some(src)) = (buf.get_mut(..n), src.get(..n)) {
            dst.copy_from_slice(src);
        }
        self.pos += n as u64;
        Ok(n)
    }
}

impl Seek for Spliced<'_> {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let target = match to {
            SeekFrom::Start(p) => Some(p),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
            SeekFrom::End(d) => self.len().checked_add_signed(d),
        };
        self.pos = target.ok_or_else(|| {
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "seek before the start")
        })?;
        Ok(self.pos)
    }
}

/// Welds triangles into indexed vertices, first appearance first.
struct Welder {
    index: HashMap<[u32; 3], u32>,
    coords: Vec<f64>,
    faces: Vec<[u32; 3]>,
    prov: Provenance,
}

impl Welder {
    fn new(n_triangles_hint: usize) -> Self {
        Welder {
            index: HashMap::with_capacity(n_triangles_hint / 2),
            coords: Vec::with_capacity(n_triangles_hint / 2 * 3),
            faces: Vec::with_capacity(n_triangles_hint),
            prov: Provenance {
                unit: "record",
                vertex_lines: Vec::with_capacity(n_triangles_hint / 2),
                face_lines: Vec::with_capacity(n_triangles_hint),
                ..Provenance::default()
            },
        }
    }

    fn push(&mut self, t: &stl_io::Triangle) -> Result<(), ReadError> {
        let number = u32::try_from(self.faces.len() + 1).map_err(|_| ReadError::Unsupported {
            message: "more than 2^32 - 1 triangles".into(),
        })?;
        let mut face = [0u32; 3];
        for (corner, v) in face.iter_mut().zip(&t.vertices) {
            let key = v.0.map(f32::to_bits);
            let next = self.prov.vertex_lines.len();
            *corner = match self.index.get(&key) {
                Some(&i) => i,
                None => {
                    let i = u32::try_from(next).map_err(|_| ReadError::Unsupported {
                        message: "more than 2^32 vertices".into(),
                    })?;
                    self.index.insert(key, i);
                    self.coords.extend(v.0.map(f64::from));
                    self.prov.vertex_lines.push(number);
                    i
                }
            };
        }
        self.faces.push(face);
        self.prov.face_lines.push(number);
        Ok(())
    }

    fn finish(self) -> TriangleSoup {
        TriangleSoup {
            dim: 3,
            coords: self.coords,
            faces: self.faces,
            provenance: Some(self.prov),
        }
    }
}

pub(crate) fn read_stl(bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    let announced = bytes
        .get(80..84)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes);
    let exact_binary = announced.is_some_and(|n| 84 + 50 * u64::from(n) == bytes.len() as u64);
    let looks_ascii = bytes.starts_with(b"solid")
        && !bytes
            .get(..bytes.len().min(512))
            .unwrap_or(bytes)
            .contains(&0);
    if !exact_binary && looks_ascii {
        read_ascii(bytes)
    } else {
        read_binary(bytes, announced)
    }
}

fn read_binary(bytes: &[u8], announced: Option<u32>) -> Result<TriangleSoup, ReadError> {
    let len = bytes.len() as u64;
    let Some(n) = announced else {
        return Err(ReadError::truncated_at_byte(
            len,
            format!("a binary STL starts with an 84-byte header, the file has {len} bytes"),
        ));
    };
    let need = 84 + 50 * u64::from(n);
    if len < need {
        let ends_in = (len - 84) / 50 + 1;
        return Err(ReadError::truncated_at_byte(
            len,
            format!("expected {n} triangles ({need} bytes), data ends in triangle {ends_in}"),
        ));
    }
    // Hide a `solid` header from stl_io's ascii probe.
    let (head, tail): (&[u8], &[u8]) = if bytes.starts_with(b"solid") {
        (&[0u8; 5], bytes.get(5..).unwrap_or(&[]))
    } else {
        (&[], bytes)
    };
    let mut stream = Spliced { head, tail, pos: 0 };
    let map = |e: std::io::Error, offset: u64| {
        ReadError::parse_at_byte(offset, format!("binary STL: {e}"))
    };
    let reader = stl_io::create_stl_reader(&mut stream).map_err(|e| map(e, 0))?;
    let mut welder = Welder::new(n as usize);
    for (i, t) in reader.enumerate() {
        let t = t.map_err(|e| map(e, 84 + 50 * i as u64))?;
        welder.push(&t)?;
    }
    Ok(welder.finish())
}

fn read_ascii(bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    // stl_io wants `solid ` with a space; `solid` alone on its line is common.
    let (head, tail): (&[u8], &[u8]) = match bytes.get(5) {
        Some(b' ') => (&[], bytes),
        _ => (b"solid ", bytes.get(5..).unwrap_or(&[])),
    };
    let mut stream = Spliced { head, tail, pos: 0 };
    let reader = stl_io::create_stl_reader(&mut stream)
        .map_err(|e| ReadError::parse(1, format!("ascii STL: {e}")))?;
    let mut welder = Welder::new((bytes.len() / 256).min(1 << 20));
    for t in reader {
        match t {
            Ok(t) => welder.push(&t)?,
            Err(e) => {
                let (line, eof) = locate_ascii_error(bytes, welder.faces.len());
                return Err(if eof || e.kind() == std::io::ErrorKind::UnexpectedEof {
                    ReadError::truncated(line, format!("ascii STL: {e}"))
                } else {
                    ReadError::parse(line, format!("ascii STL: {e}"))
                });
            }
        }
    }
    Ok(welder.finish())
}

/// The 1-based line of the error `stl_io` met while reading facet `done + 1`, by checking
/// that facet's lines against the grammar `stl_io` uses; and whether the file ended
/// there. `stl_io` skips blank lines and reads seven lines per facet.
fn locate_ascii_error(bytes: &[u8], done: usize) -> (u64, bool) {
    let mut lines = bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .skip(1)
        .map(|(i, raw)| (i as u64 + 1, std::str::from_utf8(raw).ok()))
        .filter(|(_, text)| text.is_none_or(|t| !t.trim().is_empty()));
    let mut last = 1;
    for _ in 0..done.saturating_mul(7) {
        match lines.next() {
            Some((n, _)) => last = n,
            None => return (last, true),
        }
    }
    let finite = |t: &str| t.parse::<f32>().is_ok_and(f32::is_finite);
    for step in 0..7 {
        let Some((n, text)) = lines.next() else {
            return (last, true);
        };
        last = n;
        let Some(text) = text else {
            return (n, false);
        };
        let tokens: Vec<&str> = text.split_whitespace().collect();
        let ok = match step {
            0 => match tokens.as_slice() {
                ["facet", "normal", x, y, z] => finite(x) && finite(y) && finite(z),
                _ => false,
            },
            1 => tokens == ["outer", "loop"],
            2..=4 => match tokens.as_slice() {
                ["vertex", x, y, z] => finite(x) && finite(y) && finite(z),
                _ => false,
            },
            5 => tokens == ["endloop"],
            _ => tokens == ["endfacet"],
        };
        if !ok {
            return (n, false);
        }
    }
    (last, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 12 triangles of a unit cube, outward facing.
    fn cube() -> Vec<[[f32; 3]; 3]> {
        let p = |i: u8| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        quads
            .iter()
            .flat_map(|q| [[p(q[0]), p(q[1]), p(q[2])], [p(q[0]), p(q[2]), p(q[3])]])
            .collect()
    }

    fn ascii(tris: &[[[f32; 3]; 3]], name_line: &str) -> String {
        let mut s = format!("{name_line}\n");
        for t in tris {
            s += "  facet normal 0 0 0\n    outer loop\n";
            for v in t {
                s += &format!("      vertex {:e} {:e} {:e}\n", v[0], v[1], v[2]);
            }
            s += "    endloop\n  endfacet\n";
        }
        s + "endsolid cube\n"
    }

    fn binary(tris: &[[[f32; 3]; 3]], header: &[u8]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b[..header.len()].copy_from_slice(header);
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    b.extend_from_slice(&c.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0, 0]);
        }
        b
    }

    #[test]
    fn stl_ascii_cube_is_welded_in_first_appearance_order() {
        let soup = read_stl(ascii(&cube(), "solid cube").as_bytes()).unwrap();
        assert_eq!((soup.n_vertices(), soup.faces.len()), (8, 12));
        // First triangle: corners 0, 2, 3 of the cube become vertices 0, 1, 2.
        assert_eq!(soup.faces[0], [0, 1, 2]);
        assert_eq!(soup.vertex(1), &[0.0, 1.0, 0.0]);
        assert_eq!(soup.vertex(2), &[1.0, 1.0, 0.0]);
        let p = soup.provenance.unwrap();
        assert_eq!(p.unit, "record");
        assert_eq!(p.face_lines, (1..=12).collect::<Vec<u32>>());
        assert_eq!(p.vertex_lines, vec![1, 1, 1, 2, 3, 3, 3, 4]);
        assert!(
            crate::inspect(&TriangleSoup {
                provenance: None,
                ..soup
            })
            .is_valid()
        );
    }

    #[test]
    fn stl_binary_cube_with_solid_header_reads_like_ascii() {
        let from_ascii = read_stl(ascii(&cube(), "solid").as_bytes()).unwrap();
        for header in [&b"binary cube"[..], b"solid cube, binary"] {
            let soup = read_stl(&binary(&cube(), header)).unwrap();
            assert_eq!(soup, from_ascii);
        }
    }

    #[test]
    fn stl_converts_f32_to_f64_exactly() {
        let t = [[[0.1f32, 1e-30, -3.5], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]];
        let soup = read_stl(&binary(&t, b"")).unwrap();
        assert_eq!(soup.vertex(0), &[0.1f32 as f64, 1e-30f32 as f64, -3.5]);
    }

    #[test]
    fn stl_truncated_binary_is_reported_before_parsing() {
        let full = binary(&cube(), b"solid cube");
        let cut = &full[..full.len() - 30];
        let e = read_stl(cut).unwrap_err();
        assert_eq!(
            (e.kind_name(), e.line()),
            ("truncated_file", Some(cut.len() as u64))
        );
        assert!(e.to_string().contains("expected 12 triangles"), "{e}");
        assert!(e.to_string().contains("data ends in triangle 12"), "{e}");
        let e = read_stl(&full[..50]).unwrap_err();
        assert_eq!(e.kind_name(), "truncated_file");
        assert_eq!(read_stl(b"").unwrap_err().kind_name(), "truncated_file");
    }

    #[test]
    fn stl_ascii_errors_name_the_line() {
        let text = ascii(&cube()[..2], "solid cube");
        let bad = text.replacen("vertex 1e0 1e0 0e0", "vertex 1e0 one 0e0", 1);
        assert_ne!(bad, text);
        let e = read_stl(bad.as_bytes()).unwrap_err();
        assert_eq!(e.kind_name(), "parse_error");
        // Line 1 solid, 2 facet, 3 outer loop, 4 vertex 0 0 0, 5 vertex 0 1 0, 6 vertex 1 1 0.
        assert_eq!(e.line(), Some(6));
        // The second facet's `endloop` (lines 9 to 15 hold the second facet).
        let at = text.rfind("endloop").unwrap();
        let bad = format!("{}endlop{}", &text[..at], &text[at + 7..]);
        let e = read_stl(bad.as_bytes()).unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(14)));
        // Cut after the last vertex line (line 13).
        let cut = &text[..text.len() - "    endloop\n  endfacet\nendsolid cube\n".len()];
        let e = read_stl(cut.as_bytes()).unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("truncated_file", Some(13)));
    }
}
