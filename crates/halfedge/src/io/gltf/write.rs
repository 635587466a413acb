//! The glTF writer: one mesh with one triangle primitive (positions, indices, colours and
//! `_NAME` scalars; unwelded when there is face data), as `.gltf` JSON or GLB.

use super::glb;
use crate::io::{Attributes, Values, WriteError};
use glam::DVec3;
use gltf::json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::mesh::{Mode, Semantic};
use json::validation::{Checked, USize64};
use std::collections::BTreeMap;
use std::path::Path;

/// The linear value glTF wants for an sRGB colour channel.
fn srgb_to_linear(c: u8) -> f32 {
    let c = f64::from(c) / 255.0;
    (if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }) as f32
}

fn value_f32(v: &Values, i: usize) -> f32 {
    match v {
        Values::F64(x) => x.get(i).copied().unwrap_or(0.0) as f32,
        Values::I32(x) => x.get(i).copied().unwrap_or(0) as f32,
    }
}

/// The output vertices: the input's, or one per face corner when face data must show
/// flat (`unweld`), each with the input vertex and face it comes from.
struct OutputVertices {
    unweld: bool,
    /// The input vertex of each output vertex.
    source: Vec<u32>,
    /// The face of each output vertex, when unwelded (else empty).
    face_of: Vec<usize>,
}

impl OutputVertices {
    fn new(n_positions: usize, faces: &[[u32; 3]], attributes: &Attributes) -> Self {
        let unweld = attributes.face_colors.is_some() || !attributes.face_values.is_empty();
        let (source, face_of): (Vec<u32>, Vec<usize>) = if unweld {
            faces
                .iter()
                .enumerate()
                .flat_map(|(f, face)| face.iter().map(move |&v| (v, f)))
                .unzip()
        } else {
            (
                (0..n_positions)
                    .map(|v| u32::try_from(v).unwrap_or(u32::MAX))
                    .collect(),
                Vec::new(),
            )
        };
        OutputVertices {
            unweld,
            source,
            face_of,
        }
    }
    fn len(&self) -> usize {
        self.source.len()
    }
    /// The input vertex of output vertex `k`.
    fn vertex(&self, k: usize) -> usize {
        self.source.get(k).map_or(usize::MAX, |&v| v as usize)
    }
    /// The face of output vertex `k` (when unwelded).
    fn face(&self, k: usize) -> usize {
        self.face_of.get(k).copied().unwrap_or(usize::MAX)
    }
}

/// Attribute names must stay distinct once upper-cased.
fn check_attribute_names(attributes: &Attributes) -> Result<(), WriteError> {
    let mut names: BTreeMap<String, &str> = BTreeMap::new();
    for (name, _) in attributes
        .vertex_values
        .iter()
        .chain(&attributes.face_values)
    {
        if let Some(other) = names.insert(name.to_ascii_uppercase(), name) {
            return Err(WriteError::BadAttribute {
                message: format!(
                    "properties `{other}` and `{name}` would both be the glTF attribute `_{}`",
                    name.to_ascii_uppercase()
                ),
            });
        }
    }
    Ok(())
}

/// The binary buffer under construction, with its views and accessors.
struct Builder {
    root: json::Root,
    bin: Vec<u8>,
}

/// A primitive's attributes by semantic.
type PrimitiveAttributes = BTreeMap<Checked<Semantic>, json::Index<json::Accessor>>;

impl Builder {
    /// Appends `data` as a new buffer view (4-byte aligned) and returns its accessor.
    fn accessor(
        &mut self,
        data: Vec<u8>,
        count: usize,
        ct: ComponentType,
        ty: Type,
        target: json::buffer::Target,
        min_max: Option<(Vec<f32>, Vec<f32>)>,
    ) -> json::Index<json::Accessor> {
        self.pad();
        let offset = self.bin.len();
        let length = data.len();
        self.bin.extend_from_slice(&data);
        let view = self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(length),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            extensions: None,
            extras: Default::default(),
            name: None,
            target: Some(Checked::Valid(target)),
        });
        let (min, max) = match min_max {
            Some((lo, hi)) => (Some(json::Value::from(lo)), Some(json::Value::from(hi))),
            None => (None, None),
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Checked::Valid(GenericComponentType(ct)),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(ty),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// Pads the binary buffer with zeros to a multiple of 4 bytes.
    fn pad(&mut self) {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
    }

    fn floats(
        &mut self,
        values: impl Iterator<Item = f32>,
        count: usize,
        ty: Type,
    ) -> json::Index<json::Accessor> {
        let data: Vec<u8> = values.flat_map(f32::to_le_bytes).collect();
        self.accessor(
            data,
            count,
            ComponentType::F32,
            ty,
            json::buffer::Target::ArrayBuffer,
            None,
        )
    }

    /// The `POSITION` accessor (`f32`, with the `min`/`max` of the finite coordinates).
    fn positions(
        &mut self,
        positions: &[DVec3],
        out: &OutputVertices,
    ) -> json::Index<json::Accessor> {
        let n = out.len();
        let p32: Vec<[f32; 3]> = (0..n)
            .map(|k| {
                let p = positions.get(out.vertex(k)).copied().unwrap_or(DVec3::ZERO);
                [p.x as f32, p.y as f32, p.z as f32]
            })
            .collect();
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &p32 {
            for ((l, h), &x) in lo.iter_mut().zip(hi.iter_mut()).zip(p) {
                if x.is_finite() {
                    *l = l.min(x);
                    *h = h.max(x);
                }
            }
        }
        for (l, h) in lo.iter_mut().zip(hi.iter_mut()) {
            if *l > *h {
                (*l, *h) = (0.0, 0.0);
            }
        }
        let data: Vec<u8> = p32.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        self.accessor(
            data,
            n,
            ComponentType::F32,
            Type::Vec3,
            json::buffer::Target::ArrayBuffer,
            Some((lo.to_vec(), hi.to_vec())),
        )
    }

    /// Adds the colour sets (`COLOR_0` the face colours if any, then the vertex colours)
    /// and the `_NAME` scalars (vertex values, then face values) to `attrs`.
    fn colors_and_values(
        &mut self,
        attributes: &Attributes,
        out: &OutputVertices,
        attrs: &mut PrimitiveAttributes,
    ) {
        let n = out.len();
        let mut color_sets = Vec::new();
        if let Some(fc) = &attributes.face_colors {
            color_sets.push(
                (0..n)
                    .map(|k| fc.get(out.face(k)).copied().unwrap_or_default())
                    .collect::<Vec<_>>(),
            );
        }
        if let Some(vc) = &attributes.vertex_colors {
            color_sets.push(
                (0..n)
                    .map(|k| vc.get(out.vertex(k)).copied().unwrap_or_default())
                    .collect(),
            );
        }
        for (set, colors) in color_sets.iter().enumerate() {
            let acc = self.floats(
                colors.iter().flatten().map(|&c| srgb_to_linear(c)),
                n,
                Type::Vec3,
            );
            attrs.insert(Checked::Valid(Semantic::Colors(set as u32)), acc);
        }
        for (name, values) in &attributes.vertex_values {
            let acc = self.floats(
                (0..n).map(|k| value_f32(values, out.vertex(k))),
                n,
                Type::Scalar,
            );
            attrs.insert(
                Checked::Valid(Semantic::Extras(name.to_ascii_uppercase())),
                acc,
            );
        }
        for (name, values) in &attributes.face_values {
            let acc = self.floats(
                (0..n).map(|k| value_f32(values, out.face(k))),
                n,
                Type::Scalar,
            );
            attrs.insert(
                Checked::Valid(Semantic::Extras(name.to_ascii_uppercase())),
                acc,
            );
        }
    }

    /// The `u32` index accessor and the primitive's mode: `TRIANGLES`, or `POINTS`
    /// without indices when there are no faces.
    fn indices(
        &mut self,
        faces: &[[u32; 3]],
        out: &OutputVertices,
    ) -> (Option<json::Index<json::Accessor>>, Mode) {
        if faces.is_empty() {
            return (None, Mode::Points);
        }
        let index_count = 3 * faces.len();
        let data: Vec<u8> = if out.unweld {
            (0..index_count as u32).flat_map(u32::to_le_bytes).collect()
        } else {
            faces
                .iter()
                .flatten()
                .flat_map(|v| v.to_le_bytes())
                .collect()
        };
        let acc = self.accessor(
            data,
            index_count,
            ComponentType::U32,
            Type::Scalar,
            json::buffer::Target::ElementArrayBuffer,
            None,
        );
        (Some(acc), Mode::Triangles)
    }

    /// The mesh (accessors, primitive) and the node that holds it.
    fn mesh_node(
        &mut self,
        positions: &[DVec3],
        faces: &[[u32; 3]],
        attributes: &Attributes,
        out: &OutputVertices,
    ) -> json::Index<json::Node> {
        let mut attrs = BTreeMap::new();
        let pos = self.positions(positions, out);
        attrs.insert(Checked::Valid(Semantic::Positions), pos);
        self.colors_and_values(attributes, out, &mut attrs);
        let (indices, mode) = self.indices(faces, out);
        let mesh = self.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: None,
            primitives: vec![json::mesh::Primitive {
                attributes: attrs,
                extensions: None,
                extras: Default::default(),
                indices,
                material: None,
                mode: Checked::Valid(mode),
                targets: None,
            }],
            weights: None,
        });
        self.root.push(json::Node {
            mesh: Some(mesh),
            ..Default::default()
        })
    }

    /// The buffer (padded to 4 bytes): the GLB `BIN` chunk when `binary`, else a base64
    /// data URI.
    fn buffer(&mut self, binary: bool) {
        self.pad();
        self.root.push(json::Buffer {
            byte_length: USize64::from(self.bin.len()),
            extensions: None,
            extras: Default::default(),
            name: None,
            uri: (!binary).then(|| {
                format!(
                    "data:application/octet-stream;base64,{}",
                    base64::encode(&self.bin)
                )
            }),
        });
    }
}

/// Builds a glTF 2.0 document (GLB when `binary`, else `.gltf` JSON with the buffer as a
/// base64 data URI). `path` names the target in errors.
pub(crate) fn gltf_bytes(
    positions: &[DVec3],
    faces: &[[u32; 3]],
    attributes: &Attributes,
    binary: bool,
    path: &Path,
) -> Result<Vec<u8>, WriteError> {
    let io_err = |message: String| WriteError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(message),
    };
    let out = OutputVertices::new(positions.len(), faces, attributes);
    check_attribute_names(attributes)?;
    let mut b = Builder {
        root: json::Root::default(),
        bin: Vec::new(),
    };
    b.root.asset.generator = Some("icvt".into());
    let mut scene_nodes = Vec::new();
    if out.len() > 0 {
        scene_nodes.push(b.mesh_node(positions, faces, attributes, &out));
        b.buffer(binary);
    }
    let scene = b.root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: None,
        nodes: scene_nodes,
    });
    b.root.scene = Some(scene);

    if !binary {
        let mut text = json::serialize::to_vec_pretty(&b.root)
            .map_err(|e| io_err(format!("cannot serialize glTF JSON: {e}")))?;
        text.push(b'\n');
        return Ok(text);
    }
    let json_chunk = json::serialize::to_vec(&b.root)
        .map_err(|e| io_err(format!("cannot serialize glTF JSON: {e}")))?;
    // The buffer is already padded to 4 bytes with zeros.
    glb::frame(json_chunk, &b.bin).map_err(io_err)
}
