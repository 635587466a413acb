//! Tests of the glTF reader and writer: round trips (also through the gltf crate's own
//! importer), the GLB container, unwelding, transforms and strips, side files, and errors.

use super::glb::u32_at;
use super::{gltf_bytes, read_gltf_bytes};
use crate::io::{
    Attributes, Format, ReadError, Values, WriteError, read_bytes, read_path, write_path,
};
use glam::DVec3;
use std::path::Path;

fn square() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    (
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.1),
            DVec3::new(0.0, 1.0, 1.0 / 3.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

fn f32_rounded(p: &[DVec3]) -> Vec<DVec3> {
    p.iter()
        .map(|p| DVec3::new(p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64))
        .collect()
}

#[test]
fn gltf_and_glb_round_trip_through_write_path_and_read_path() {
    let dir = tempfile::tempdir().unwrap();
    let (positions, faces) = square();
    let attributes = Attributes {
        vertex_colors: Some(vec![[255, 0, 0], [0, 255, 0], [0, 0, 255], [1, 2, 3]]),
        vertex_values: vec![("distance".into(), Values::F64(vec![0.0, 1.0, 2.0, 3.0]))],
        ..Attributes::default()
    };
    for name in ["m.glb", "m.gltf"] {
        let path = dir.path().join(name);
        write_path(&path, &positions, &faces, &attributes).unwrap();
        let soup = read_path(&path).unwrap();
        assert_eq!(soup.positions(), f32_rounded(&positions), "{name}");
        assert_eq!(soup.faces, faces, "{name}");
        let p = soup.provenance.as_ref().unwrap();
        assert_eq!(p.unit, "record");
        assert_eq!(p.vertex_lines, vec![1, 2, 3, 4]);
        assert_eq!(p.face_lines, vec![1, 2]);
        // Embedded buffers read from memory too.
        let format = if name.ends_with("glb") {
            Format::Glb
        } else {
            Format::Gltf
        };
        assert_eq!(
            read_bytes(&std::fs::read(&path).unwrap(), format).unwrap(),
            soup
        );
        // The gltf crate accepts the output, custom attribute included.
        let (doc, buffers, _) = gltf::import(&path).unwrap();
        let mesh = doc.meshes().next().unwrap();
        let prim = mesh.primitives().next().unwrap();
        let semantics: Vec<String> = prim.attributes().map(|(s, _)| s.to_string()).collect();
        assert_eq!(semantics, vec!["_DISTANCE", "POSITION", "COLOR_0"]);
        let reader = prim.reader(|b| Some(&buffers[b.index()]));
        let read: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
        assert_eq!(read[3], [0.0, 1.0, (1.0f64 / 3.0) as f32]);
        let colors: Vec<[f32; 3]> = reader.read_colors(0).unwrap().into_rgb_f32().collect();
        assert_eq!(colors[0], [1.0, 0.0, 0.0]);
    }
}

#[test]
fn glb_container_has_padded_chunks() {
    let (positions, faces) = square();
    let bytes = gltf_bytes(
        &positions,
        &faces,
        &Attributes::default(),
        true,
        Path::new("x.glb"),
    )
    .unwrap();
    assert_eq!(&bytes[0..4], b"glTF");
    assert_eq!(u32_at(&bytes, 4), Some(2));
    assert_eq!(u32_at(&bytes, 8), Some(bytes.len() as u32));
    let json_len = u32_at(&bytes, 12).unwrap() as usize;
    assert_eq!(json_len % 4, 0);
    assert_eq!(&bytes[16..20], b"JSON");
    let bin_at = 20 + json_len;
    assert_eq!(&bytes[bin_at + 4..bin_at + 8], b"BIN\0");
    let bin_len = u32_at(&bytes, bin_at).unwrap() as usize;
    assert_eq!(bin_len % 4, 0);
    assert_eq!(bin_at + 8 + bin_len, bytes.len());
    // 4 positions (48 bytes) + 6 indices (24 bytes).
    assert_eq!(bin_len, 72);
    assert!(gltf::Gltf::from_slice(&bytes).is_ok());
}

#[test]
fn face_colours_unweld_into_three_vertices_per_face() {
    let dir = tempfile::tempdir().unwrap();
    let (positions, faces) = square();
    let attributes = Attributes {
        face_colors: Some(vec![[255, 0, 0], [0, 0, 255]]),
        face_values: vec![("cell".into(), Values::I32(vec![4, 7]))],
        vertex_values: vec![("distance".into(), Values::F64(vec![0.0, 1.0, 2.0, 3.0]))],
        ..Attributes::default()
    };
    let path = dir.path().join("flat.glb");
    write_path(&path, &positions, &faces, &attributes).unwrap();
    let soup = read_path(&path).unwrap();
    assert_eq!(soup.n_vertices(), 3 * faces.len());
    assert_eq!(soup.faces, vec![[0, 1, 2], [3, 4, 5]]);
    let corners: Vec<DVec3> = faces
        .iter()
        .flatten()
        .map(|&v| positions[v as usize])
        .collect();
    assert_eq!(soup.positions(), f32_rounded(&corners));
    let (doc, buffers, _) = gltf::import(&path).unwrap();
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    let reader = prim.reader(|b| Some(&buffers[b.index()]));
    let colors: Vec<[f32; 3]> = reader.read_colors(0).unwrap().into_rgb_f32().collect();
    assert_eq!(colors[..3], [[1.0, 0.0, 0.0]; 3]);
    assert_eq!(colors[3..], [[0.0, 0.0, 1.0]; 3]);
    // Clashing attribute names are refused.
    let clash = Attributes {
        face_values: vec![("Distance".into(), Values::I32(vec![1, 2]))],
        vertex_values: vec![("distance".into(), Values::F64(vec![0.0; 4]))],
        ..Attributes::default()
    };
    let e = write_path(dir.path().join("c.glb"), &positions, &faces, &clash).unwrap_err();
    assert!(matches!(e, WriteError::BadAttribute { .. }), "{e}");
}

/// A hand-written .gltf: a node with a translation and a mirroring scale whose child
/// holds a non-indexed triangle strip, and a second node with a point primitive.
fn hand_written(uri: &str) -> String {
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": [0, 2]}}],
  "nodes": [
    {{"translation": [10, 0, 0], "scale": [-1, 1, 1], "children": [1]}},
    {{"mesh": 0}},
    {{"mesh": 1}}
  ],
  "meshes": [
    {{"primitives": [{{"attributes": {{"POSITION": 0}}, "mode": 5}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": 0}}, "mode": 0}}]}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
      "min": [0, 0, 0], "max": [1, 1, 0]}}
  ],
  "bufferViews": [{{"buffer": 0, "byteLength": 48}}],
  "buffers": [{{"byteLength": 48, "uri": "{uri}"}}]
}}"#
    )
}

fn strip_positions() -> Vec<u8> {
    [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ]
    .iter()
    .flatten()
    .flat_map(|x| x.to_le_bytes())
    .collect()
}

#[test]
fn gltf_reader_applies_transforms_flips_mirrored_winding_and_reads_strips() {
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(strip_positions())
    );
    let soup = read_gltf_bytes(hand_written(&uri).as_bytes()).unwrap();
    assert_eq!(
        soup.coords,
        vec![10.0, 0.0, 0.0, 9.0, 0.0, 0.0, 10.0, 1.0, 0.0, 9.0, 1.0, 0.0]
    );
    // Strip triangles (0,1,2), (1,3,2), flipped by the mirroring scale.
    assert_eq!(soup.faces, vec![[0, 2, 1], [1, 2, 3]]);
    let p = soup.provenance.unwrap();
    assert_eq!(p.vertex_lines, vec![1, 2, 3, 4]);
    assert_eq!(p.face_lines, vec![1, 2]);
}

#[test]
fn gltf_side_file_buffers_load_relative_to_the_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("sub dir")).unwrap();
    std::fs::write(dir.path().join("sub dir/b.bin"), strip_positions()).unwrap();
    let path = dir.path().join("m.gltf");
    std::fs::write(&path, hand_written("sub%20dir/b.bin")).unwrap();
    let soup = read_path(&path).unwrap();
    assert_eq!(soup.n_vertices(), 4);
    // From memory the side file cannot be found.
    let e = read_gltf_bytes(hand_written("sub%20dir/b.bin").as_bytes()).unwrap_err();
    assert_eq!(e.kind_name(), "unsupported");
    // A side file shorter than its byteLength is truncated.
    std::fs::write(dir.path().join("sub dir/b.bin"), &strip_positions()[..40]).unwrap();
    assert_eq!(read_path(&path).unwrap_err().kind_name(), "truncated_file");
}

#[test]
fn gltf_errors_name_line_or_byte_and_truncation() {
    // JSON syntax error on line 3.
    let e = read_gltf_bytes(b"{\n  \"asset\": {\"version\": \"2.0\"},\n  \"scenes\": [}\n}")
        .unwrap_err();
    assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(3)));
    // JSON cut short.
    let e = read_gltf_bytes(b"{\n  \"asset\": {\"version\": ").unwrap_err();
    assert_eq!(e.kind_name(), "truncated_file");
    // A view beyond its buffer.
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(&strip_positions()[..24])
    );
    let text =
        hand_written(&uri).replace("\"byteLength\": 48, \"uri\"", "\"byteLength\": 24, \"uri\"");
    let e = read_gltf_bytes(text.as_bytes()).unwrap_err();
    assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(0)));
    // A GLB cut short, and a GLB whose JSON is broken: the error names the byte.
    let (positions, faces) = square();
    let glb = gltf_bytes(
        &positions,
        &faces,
        &Attributes::default(),
        true,
        Path::new("x.glb"),
    )
    .unwrap();
    let e = read_gltf_bytes(&glb[..glb.len() - 10]).unwrap_err();
    assert_eq!(
        (e.kind_name(), e.line()),
        ("truncated_file", Some(glb.len() as u64 - 10))
    );
    let e = read_gltf_bytes(&glb[..7]).unwrap_err();
    assert_eq!(e.kind_name(), "truncated_file");
    let mut broken = glb.clone();
    broken[20] = b'[';
    let e = read_gltf_bytes(&broken).unwrap_err();
    assert_eq!(e.kind_name(), "parse_error");
    assert!(matches!(e, ReadError::Parse { unit: "byte", .. }), "{e}");
}

#[test]
fn gltf_points_only_is_unsupported_and_draco_is_refused() {
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(strip_positions())
    );
    let text = hand_written(&uri).replace("\"mode\": 5", "\"mode\": 1");
    assert_eq!(
        read_gltf_bytes(text.as_bytes()).unwrap_err().kind_name(),
        "unsupported"
    );
    let text = hand_written(&uri).replace(
        "\"scene\": 0,",
        "\"scene\": 0, \"extensionsRequired\": [\"KHR_draco_mesh_compression\"],",
    );
    assert_eq!(
        read_gltf_bytes(text.as_bytes()).unwrap_err().kind_name(),
        "unsupported"
    );
}

#[test]
fn gltf_hostile_structures_are_errors_not_panics() {
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(strip_positions())
    );
    let good = hand_written(&uri);
    for (from, to) in [
        (
            "\"POSITION\": 0}, \"mode\": 5",
            "\"POSITION\": 9}, \"mode\": 5",
        ),
        ("\"children\": [1]", "\"children\": [0]"),
        ("\"count\": 4", "\"count\": 18446744073709551615"),
        (
            "\"byteLength\": 48}]",
            "\"byteLength\": 48, \"byteStride\": 4}]",
        ),
        ("\"scene\": 0", "\"scene\": 7"),
    ] {
        let text = good.replace(from, to);
        assert_ne!(text, good, "{from}");
        let e = read_gltf_bytes(text.as_bytes()).unwrap_err();
        assert_eq!(e.kind_name(), "parse_error", "{from} -> {to}: {e}");
    }
    // An accessor without a view but a huge count.
    let text = good
        .replace("\"bufferView\": 0, ", "")
        .replace("\"count\": 4", "\"count\": 1000000000000");
    assert_eq!(
        read_gltf_bytes(text.as_bytes()).unwrap_err().kind_name(),
        "parse_error"
    );
}
