//! Order-preserving Wavefront OBJ reader.
//!
//! Why not `tobj`: it renumbers vertices by first use, drops unreferenced ones and reports
//! no line numbers, while every index in this project is the file's own (see
//! docs/DEPENDENCIES.md). Only `v` and `f` records matter here; `vt`, `vn`, groups,
//! materials and the like are skipped.

use super::{ReadError, push_polygon};
use crate::soup::{Provenance, TriangleSoup};

pub(crate) fn read_obj(bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    let mut coords: Vec<f64> = Vec::with_capacity(bytes.len() / 20);
    let mut faces: Vec<[u32; 3]> = Vec::with_capacity(bytes.len() / 40);
    let mut prov = Provenance {
        unit: "line",
        ..Provenance::default()
    };
    let mut corners: Vec<u32> = Vec::with_capacity(8);
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = i as u64 + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let trimmed = raw.trim_ascii_start();
        let (is_v, is_f) = match trimmed {
            [b'v', b' ' | b'\t', ..] => (true, false),
            [b'f', b' ' | b'\t', ..] => (false, true),
            _ => (false, false),
        };
        if !is_v && !is_f {
            continue;
        }
        let text = std::str::from_utf8(&trimmed[2..])
            .map_err(|_| ReadError::parse(line_no, "invalid UTF-8 in a `v` or `f` record"))?;
        if is_v {
            let mut it = text.split_ascii_whitespace();
            for k in 0..3 {
                let tok = it.next().ok_or_else(|| {
                    ReadError::parse(
                        line_no,
                        format!("vertex record has {k} coordinates, expected 3"),
                    )
                })?;
                let x: f64 = tok
                    .parse()
                    .map_err(|_| ReadError::parse(line_no, format!("`{tok}` is not a number")))?;
                coords.push(x);
            }
            prov.vertex_lines.push(line_no as u32);
        } else {
            corners.clear();
            let n_v = (coords.len() / 3) as i64;
            for tok in text.split_ascii_whitespace() {
                let idx_text = tok.split('/').next().unwrap_or("");
                let idx: i64 = idx_text.parse().map_err(|_| {
                    ReadError::parse(line_no, format!("`{tok}` is not a vertex index"))
                })?;
                let resolved = match idx {
                    0 => {
                        return Err(ReadError::parse(
                            line_no,
                            "vertex index 0 (OBJ indices start at 1)",
                        ));
                    }
                    i if i > 0 => i - 1,
                    i => n_v + i,
                };
                if resolved < 0 {
                    return Err(ReadError::parse(
                        line_no,
                        format!("relative index {idx} points before the first vertex"),
                    ));
                }
                let resolved = u32::try_from(resolved).map_err(|_| {
                    ReadError::parse(line_no, format!("vertex index {idx} is too large"))
                })?;
                corners.push(resolved);
            }
            if corners.len() < 3 {
                return Err(ReadError::parse(
                    line_no,
                    format!("face has {} corners, expected at least 3", corners.len()),
                ));
            }
            push_polygon(&mut faces, &mut prov, &corners, line_no as u32);
        }
    }
    Ok(TriangleSoup {
        dim: 3,
        coords,
        faces,
        provenance: Some(prov),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obj_keeps_file_order_unreferenced_vertices_and_lines() {
        let text = b"# c\nv 0 0 0\nv 9 9 9\nv 1 0 0\nvn 0 0 1\nv 0 1 0\nf 1//1 3//1 4//1\n";
        let soup = read_obj(text).unwrap();
        assert_eq!(soup.n_vertices(), 4);
        assert_eq!(soup.vertex(1), &[9.0, 9.0, 9.0]);
        assert_eq!(soup.faces, vec![[0, 2, 3]]);
        let p = soup.provenance.unwrap();
        assert_eq!(p.vertex_lines, vec![2, 3, 4, 6]);
        assert_eq!(p.face_lines, vec![7]);
    }

    #[test]
    fn obj_resolves_negative_indices_and_fan_triangulates_quads() {
        let text = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n";
        let soup = read_obj(text).unwrap();
        assert_eq!(soup.faces, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(soup.provenance.unwrap().triangulated_polygons, 1);
    }

    #[test]
    fn obj_parse_errors_name_the_line() {
        let e = read_obj(b"v 0 0 0\nv 1 x 0\n").unwrap_err();
        assert_eq!(e.line(), Some(2));
        assert_eq!(e.kind_name(), "parse_error");
        let e = read_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n").unwrap_err();
        assert_eq!(e.line(), Some(5));
        let e = read_obj(b"v 0 0 0\nf 0 1 2\n").unwrap_err();
        assert!(e.to_string().contains("index 0"), "{e}");
    }
}
