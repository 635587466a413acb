//! Tests of the PLY reader: ascii and binary (both endians), skipped elements and
//! properties, truncation and parse errors, and a round trip through the writer.

use super::*;
use crate::io::{Attributes, Format, Values, read_bytes, read_path, write_path};
use glam::DVec3;

const ASCII: &[u8] = b"ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1.5 0 0\n\n0 2.25 0\n-1 -1 0.001\n3 0 1 2\n4 0 1 3 2\n";

#[test]
fn ply_ascii_keeps_positions_order_and_lines() {
    let soup = read_ply(ASCII).unwrap();
    assert_eq!(soup.dim, 3);
    assert_eq!(
        soup.coords,
        vec![
            0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 2.25, 0.0, -1.0, -1.0, 0.001
        ]
    );
    assert_eq!(soup.faces, vec![[0, 1, 2], [0, 1, 3], [0, 3, 2]]);
    let p = soup.provenance.unwrap();
    assert_eq!(p.unit, "line");
    assert_eq!(p.vertex_lines, vec![11, 12, 14, 15]);
    assert_eq!(p.face_lines, vec![16, 17, 17]);
    assert_eq!(p.triangulated_polygons, 1);
}

#[test]
fn ply_ascii_skips_extra_elements_and_vertex_properties_including_lists() {
    let text = b"ply\r\nformat ascii 1.0\r\nobj_info x\r\nelement vertex 3\r\nproperty uchar red\r\nproperty double x\r\nproperty list uchar float extra\r\nproperty double y\r\nproperty double z\r\nelement material 2\r\nproperty list int int stuff\r\nelement face 1\r\nproperty uchar flags\r\nproperty list uint8 uint32 vertex_index\r\nproperty int cell\r\nelement edge 1\r\nproperty int a\r\nproperty int b\r\nend_header\r\n7 0.5 2 9 9 1 2\r\n7 1 0 0 3\r\n7 2 1 1 4 5\r\n3 1 2 3\r\n0\r\n1 3 2 0 1 42\r\n0 1\r\n";
    let soup = read_ply(text).unwrap();
    assert_eq!(
        soup.coords,
        vec![0.5, 1.0, 2.0, 1.0, 0.0, 3.0, 2.0, 4.0, 5.0]
    );
    assert_eq!(soup.faces, vec![[2, 0, 1]]);
    let p = soup.provenance.unwrap();
    assert_eq!(p.vertex_lines, vec![20, 21, 22]);
    assert_eq!(p.face_lines, vec![25]);
}

/// Builds a binary PLY: 4 vertices (`uchar flag`, `float x`, list, `double y`,
/// `double z`), an extra element, 2 faces (a triangle and a quad) with a colour.
fn binary_ply(big: bool) -> Vec<u8> {
    let fmt = if big {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut b = format!(
        "ply\nformat {fmt} 1.0\nelement vertex 4\nproperty uchar flag\nproperty float x\nproperty list uchar short extra\nproperty double y\nproperty double z\nelement junk 2\nproperty list ushort uint v\nproperty float w\nelement face 2\nproperty list uchar int vertex_indices\nproperty uchar red\nend_header\n"
    )
    .into_bytes();
    macro_rules! put {
        ($v:expr) => {
            if big {
                b.extend_from_slice(&$v.to_be_bytes())
            } else {
                b.extend_from_slice(&$v.to_le_bytes())
            }
        };
    }
    let verts: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.5, 0.0, 0.0],
        [1.0, 1.0, 0.1],
        [0.0, 2.25, -3.0],
    ];
    for (i, v) in verts.iter().enumerate() {
        put!(7u8);
        put!(v[0] as f32);
        put!(i as u8); // list of i shorts
        for k in 0..i {
            put!(k as i16);
        }
        put!(v[1]);
        put!(v[2]);
    }
    for n in [1u16, 3] {
        put!(n);
        for k in 0..n {
            put!(k as u32);
        }
        put!(0.5f32);
    }
    put!(3u8);
    for i in [0i32, 1, 2] {
        put!(i);
    }
    put!(200u8);
    put!(4u8);
    for i in [0i32, 2, 3, 1] {
        put!(i);
    }
    put!(100u8);
    b
}

#[test]
fn ply_binary_little_and_big_endian_read_the_same() {
    for big in [false, true] {
        let soup = read_ply(&binary_ply(big)).unwrap();
        assert_eq!(
            soup.coords,
            vec![0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 1.0, 1.0, 0.1, 0.0, 2.25, -3.0],
            "big endian: {big}"
        );
        assert_eq!(soup.faces, vec![[0, 1, 2], [0, 2, 3], [0, 3, 1]]);
        let p = soup.provenance.unwrap();
        assert_eq!(p.unit, "record");
        assert_eq!(p.vertex_lines, vec![1, 2, 3, 4]);
        assert_eq!(p.face_lines, vec![1, 2, 2]);
    }
}

#[test]
fn ply_binary_truncated_says_what_was_expected() {
    let full = binary_ply(false);
    // Cut inside the second face's index list.
    let cut = &full[..full.len() - 6];
    let e = read_ply(cut).unwrap_err();
    assert_eq!(e.kind_name(), "truncated_file");
    assert_eq!(e.line(), Some(cut.len() as u64));
    assert!(
        e.to_string()
            .contains("expected 2 faces, data ends in face 2"),
        "{e}"
    );
    // Cut inside the vertices.
    let header_len = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    let e = read_ply(&full[..header_len + 30]).unwrap_err();
    assert!(
        e.to_string()
            .contains("expected 4 vertices, data ends in vertex 2"),
        "{e}"
    );
    // A header announcing far more vertices than the data holds.
    let text = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0";
    let e = read_ply(text).unwrap_err();
    assert!(e.to_string().contains("data ends in vertex 1"), "{e}");
    // Skipped fixed-size element.
    let text = b"ply\nformat binary_big_endian 1.0\nelement junk 5\nproperty int a\nend_header\n\0\0\0\0\0\0\0\0\0\0";
    let e = read_ply(text).unwrap_err();
    assert!(
        e.to_string()
            .contains("expected 5 `junk` elements, data ends in `junk` element 3"),
        "{e}"
    );
}

#[test]
fn ply_ascii_truncated_says_what_was_expected() {
    let e = read_ply(&ASCII[..ASCII.len() - 10]).unwrap_err();
    assert_eq!((e.kind_name(), e.line()), ("truncated_file", Some(16)));
    assert!(
        e.to_string()
            .contains("expected 2 faces, data ends before face 2"),
        "{e}"
    );
    let e = read_ply(b"ply\nformat ascii 1.0\nelement vertex 3\n").unwrap_err();
    assert_eq!(e.kind_name(), "truncated_file");
}

#[test]
fn ply_parse_errors_name_the_line_or_byte() {
    let bad = String::from_utf8(ASCII.to_vec())
        .unwrap()
        .replace("1.5 0 0", "1.5 zero 0");
    let e = read_ply(bad.as_bytes()).unwrap_err();
    assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(12)));
    let bad = String::from_utf8(ASCII.to_vec())
        .unwrap()
        .replace("3 0 1 2", "3 0 -1 2");
    let e = read_ply(bad.as_bytes()).unwrap_err();
    assert_eq!(e.line(), Some(16));
    assert!(e.to_string().contains("negative"), "{e}");
    let bad = String::from_utf8(ASCII.to_vec())
        .unwrap()
        .replace("3 0 1 2", "2 0 1");
    assert_eq!(read_ply(bad.as_bytes()).unwrap_err().line(), Some(16));
    let bad = String::from_utf8(ASCII.to_vec())
        .unwrap()
        .replace("property float y\n", "");
    let e = read_ply(bad.as_bytes()).unwrap_err();
    assert_eq!(e.line(), Some(4));
    assert!(e.to_string().contains("`y`"), "{e}");
    let bad = String::from_utf8(ASCII.to_vec())
        .unwrap()
        .replace("vertex_indices", "corners");
    assert_eq!(read_ply(bad.as_bytes()).unwrap_err().line(), Some(8));
    let bad = String::from_utf8(ASCII.to_vec())
        .unwrap()
        .replace("float z", "quad z");
    assert_eq!(read_ply(bad.as_bytes()).unwrap_err().line(), Some(7));
    assert_eq!(read_ply(b"plx\n").unwrap_err().line(), Some(1));

    // Binary: a negative face index names its byte offset.
    let mut full = binary_ply(false);
    let at = full.len() - 1 - 4 * 4;
    full[at..at + 4].copy_from_slice(&(-5i32).to_le_bytes());
    let e = read_ply(&full).unwrap_err();
    assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(at as u64)));
    let ReadError::Parse { unit, .. } = e else {
        unreachable!()
    };
    assert_eq!(unit, "byte");
}

#[test]
fn ply_round_trip_through_the_writer_with_attributes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.ply");
    let positions = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(0.1, 0.2, 1.0 / 3.0),
    ];
    let faces = vec![[0, 1, 2], [0, 3, 1], [1, 3, 2]];
    let attributes = Attributes {
        vertex_colors: Some(vec![[255, 0, 0], [0, 255, 0], [0, 0, 255], [9, 9, 9]]),
        face_colors: None,
        vertex_values: vec![("distance".into(), Values::F64(vec![0.0, 1.0, 2.0, 0.5]))],
        face_values: vec![("cell".into(), Values::I32(vec![0, -1, 7]))],
    };
    write_path(&path, &positions, &faces, &attributes).unwrap();
    let soup = read_path(&path).unwrap();
    assert_eq!(soup.positions(), positions);
    assert_eq!(soup.faces, faces);
    let again = read_bytes(&std::fs::read(&path).unwrap(), Format::Ply).unwrap();
    assert_eq!(again, soup);
}
