//! glTF 2.0 reader and writer (`.gltf` JSON and `.glb` binary).
//!
//! # Reading
//!
//! The document is deserialized with the `gltf` crate's JSON types; the geometry is then
//! gathered here with every index, offset and length checked, because these readers face
//! hostile files and `gltf`'s own accessor iterators and importer trust the document (they
//! index and unwrap, and `gltf::import` also decodes every image). Only what the geometry
//! needs is checked; the rest of the document is not validated.
//!
//! - The default scene is walked, or every scene when there is none, or every root node
//!   when there are no scenes, or every mesh when there are no nodes. Node transforms are
//!   composed in `f64`; a transform with negative determinant flips the triangles'
//!   winding. The node hierarchy must be a tree.
//! - Each primitive of mode `TRIANGLES`, `TRIANGLE_STRIP` or `TRIANGLE_FAN` contributes
//!   its `POSITION` vertices in accessor order and its triangles (`indices`, or `0..n`
//!   without them), offset by the vertices before it. Degenerate strip and fan triangles
//!   (a repeated index, used to stitch strips) are dropped. Point and line primitives are
//!   skipped; a file with nothing else is [`ReadError::Unsupported`]. Morph targets and
//!   skins are ignored. Integer positions (`KHR_mesh_quantization`) and sparse accessors
//!   are supported.
//! - [`Provenance`] has unit `"record"`: `vertex_lines` holds each vertex's 1-based number
//!   within its primitive's `POSITION` accessor, `face_lines` each triangle's 1-based
//!   number within its primitive (for strips and fans, the number of the triangle in the
//!   strip or fan).
//! - Buffers: the GLB `BIN` chunk, base64 `data:` URIs, and (from [`read_gltf_path`]
//!   only) files relative to the `.gltf` file. Only the buffers the meshes use are loaded.
//! - Errors: JSON syntax errors name their line (`.gltf`) or byte offset (`.glb`); a JSON
//!   text or GLB chunk that ends early is [`ReadError::Truncated`]; structural problems
//!   (a missing accessor, a view outside its buffer, ...) are [`ReadError::Parse`] at
//!   line 0 (`.gltf`) or byte 0 (`.glb`), their position in the file being unknown.
//!   Required extensions that change geometry (Draco, meshopt, GPU instancing, or any
//!   unknown one) are [`ReadError::Unsupported`].
//!
//! # Writing
//!
//! One mesh with one triangle primitive: `POSITION` (`f32` VEC3, with `min`/`max`),
//! `u32` indices, `COLOR_0` (`f32` VEC3, the sRGB colours converted to the linear values
//! glTF specifies), and each named scalar as an `f32` SCALAR attribute `_NAME` (the name
//! upper-cased). With face colours or face values the mesh is unwelded: each face gets its
//! own three vertices carrying its data, so flat per-face colours show in any viewer
//! (vertex colours then go to `COLOR_1`). `.glb` holds the buffer in its `BIN` chunk,
//! `.gltf` embeds it as a base64 data URI.

use super::ReadError;
use super::write::{Attributes, Values, WriteError};
use crate::soup::{Provenance, TriangleSoup};
use glam::{DMat3, DMat4, DQuat, DVec3};
use gltf::json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::mesh::{Mode, Semantic};
use json::validation::{Checked, USize64};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

// ---------------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------------

/// Accessors without a buffer view (all zeros, plus sparse values) may not claim more
/// elements than this: their size is not bounded by the file's.
const MAX_VIEWLESS_ELEMENTS: usize = 1 << 24;

/// Reads a `.gltf` or `.glb` file, loading side-file buffers relative to it.
pub(crate) fn read_gltf_path(path: &Path) -> Result<TriangleSoup, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let base = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    read_gltf(&bytes, Some(base))
}

/// Reads glTF JSON or GLB from memory; buffers must be embedded (GLB chunk or data URI).
pub(crate) fn read_gltf_bytes(bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    read_gltf(bytes, None)
}

/// The JSON text and binary chunk of a file.
struct Container<'a> {
    json: &'a [u8],
    /// Byte offset of the JSON text in the file, for GLB.
    glb_json_offset: Option<usize>,
    bin: Option<&'a [u8]>,
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes(b.try_into().ok()?))
}

fn split_container(bytes: &[u8]) -> Result<Container<'_>, ReadError> {
    if !bytes.starts_with(b"glTF") {
        let json = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        return Ok(Container {
            json,
            glb_json_offset: None,
            bin: None,
        });
    }
    let len = bytes.len();
    let (Some(version), Some(length)) = (u32_at(bytes, 4), u32_at(bytes, 8)) else {
        return Err(ReadError::truncated_at_byte(
            len as u64,
            format!("a GLB header has 12 bytes, the file has {len}"),
        ));
    };
    if version != 2 {
        return Err(ReadError::Unsupported {
            message: format!("GLB version {version} (only glTF 2.0 is supported)"),
        });
    }
    let length = length as usize;
    if length > len {
        return Err(ReadError::truncated_at_byte(
            len as u64,
            format!("the GLB header announces {length} bytes, the file has {len}"),
        ));
    }
    let body = bytes.get(..length).unwrap_or(bytes);
    let mut at = 12usize;
    let mut json: Option<(&[u8], usize)> = None;
    let mut bin = None;
    while at < length {
        let (Some(chunk_len), Some(kind)) = (u32_at(body, at), body.get(at + 4..at + 8)) else {
            return Err(ReadError::truncated_at_byte(
                length as u64,
                format!("the GLB chunk header at byte {at} is cut off"),
            ));
        };
        let start = at + 8;
        let Some(data) = start
            .checked_add(chunk_len as usize)
            .and_then(|end| body.get(start..end))
        else {
            return Err(ReadError::truncated_at_byte(
                length as u64,
                format!("the GLB chunk at byte {at} announces {chunk_len} bytes"),
            ));
        };
        match kind {
            b"JSON" if json.is_none() => json = Some((data, start)),
            _ if json.is_none() => {
                return Err(ReadError::parse_at_byte(
                    at as u64 + 4,
                    "the first GLB chunk is not JSON",
                ));
            }
            b"BIN\0" if bin.is_none() => bin = Some(data),
            _ => {} // Unknown chunks are ignored, as the specification asks.
        }
        at = start + data.len();
    }
    let Some((json, offset)) = json else {
        return Err(ReadError::truncated_at_byte(
            length as u64,
            "the GLB file has no JSON chunk",
        ));
    };
    Ok(Container {
        json,
        glb_json_offset: Some(offset),
        bin,
    })
}

/// Maps a JSON error to a line (`.gltf`) or byte offset (`.glb`).
fn json_error(e: &json::Error, c: &Container<'_>) -> ReadError {
    let message = format!("invalid glTF JSON: {e}");
    match c.glb_json_offset {
        None if e.is_eof() => ReadError::truncated(e.line() as u64, message),
        None => ReadError::parse(e.line() as u64, message),
        Some(base) => {
            // The byte of (line, column) within the JSON chunk.
            let mut offset = 0usize;
            for (i, line) in c.json.split(|&b| b == b'\n').enumerate() {
                if i + 1 == e.line() {
                    offset += e.column().saturating_sub(1).min(line.len());
                    break;
                }
                offset += line.len() + 1;
            }
            let byte = (base + offset.min(c.json.len())) as u64;
            if e.is_eof() {
                ReadError::truncated_at_byte(byte, message)
            } else {
                ReadError::parse_at_byte(byte, message)
            }
        }
    }
}

/// Whether a required extension leaves the geometry readable by this reader.
fn extension_supported(name: &str) -> bool {
    name == "KHR_mesh_quantization"
        || name == "KHR_lights_punctual"
        || name.starts_with("KHR_materials_")
        || name.starts_with("KHR_texture_")
        || name.starts_with("EXT_texture_")
}

fn read_gltf(bytes: &[u8], base: Option<&Path>) -> Result<TriangleSoup, ReadError> {
    let container = split_container(bytes)?;
    let root: json::Root =
        json::deserialize::from_slice(container.json).map_err(|e| json_error(&e, &container))?;
    if let Some(ext) = root
        .extensions_required
        .iter()
        .find(|e| !extension_supported(e))
    {
        return Err(ReadError::Unsupported {
            message: format!("the glTF file requires extension {ext}"),
        });
    }
    let glb = container.glb_json_offset.is_some();
    let buffers = load_buffers(&root, base, container.bin, glb)?;
    let mut reader = Gather {
        root: &root,
        buffers: &buffers,
        glb,
        coords: Vec::new(),
        faces: Vec::new(),
        prov: Provenance {
            unit: "record",
            ..Provenance::default()
        },
        found_triangles: false,
        skipped: 0,
    };
    reader.walk()?;
    if !reader.found_triangles && reader.skipped > 0 {
        return Err(ReadError::Unsupported {
            message: format!(
                "the glTF file has no triangles, only {} point or line primitives",
                reader.skipped
            ),
        });
    }
    Ok(TriangleSoup {
        dim: 3,
        coords: reader.coords,
        faces: reader.faces,
        provenance: Some(reader.prov),
    })
}

/// A structural error: its position in the file is unknown (line 0 or byte 0).
fn structural(glb: bool, message: impl Into<String>) -> ReadError {
    if glb {
        ReadError::parse_at_byte(0, message)
    } else {
        ReadError::parse(0, message)
    }
}

/// Decodes `%XX` escapes of a relative URI.
fn percent_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while let Some(&c) = b.get(i) {
        let hex = |k: usize| b.get(k).and_then(|&h| (h as char).to_digit(16));
        match (c, hex(i + 1), hex(i + 2)) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            _ => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// The buffers the meshes' accessors use (`None` for the others).
fn load_buffers<'a>(
    root: &json::Root,
    base: Option<&Path>,
    bin: Option<&'a [u8]>,
    glb: bool,
) -> Result<Vec<Option<Cow<'a, [u8]>>>, ReadError> {
    let mut needed = vec![false; root.buffers.len()];
    let mut need_view = |v: usize| {
        if let Some(view) = root.buffer_views.get(v)
            && let Some(n) = needed.get_mut(view.buffer.value())
        {
            *n = true;
        }
    };
    for primitive in root.meshes.iter().flat_map(|m| &m.primitives) {
        let used = primitive
            .attributes
            .get(&Checked::Valid(Semantic::Positions))
            .into_iter()
            .chain(primitive.indices.as_ref());
        for a in used.filter_map(|a| root.accessors.get(a.value())) {
            if let Some(v) = a.buffer_view {
                need_view(v.value());
            }
            if let Some(s) = &a.sparse {
                need_view(s.indices.buffer_view.value());
                need_view(s.values.buffer_view.value());
            }
        }
    }
    let mut out = Vec::with_capacity(root.buffers.len());
    for (i, (buffer, &needed)) in root.buffers.iter().zip(&needed).enumerate() {
        if !needed {
            out.push(None);
            continue;
        }
        let want = buffer.byte_length.0;
        let data: Cow<'a, [u8]> = match buffer.uri.as_deref() {
            None => match bin {
                Some(b) if i == 0 => Cow::Borrowed(b),
                _ => {
                    return Err(structural(
                        glb,
                        format!("buffer {i} has no uri and is not the GLB binary chunk"),
                    ));
                }
            },
            Some(uri) => {
                if let Some(data) = uri.strip_prefix("data:") {
                    let Some((_, payload)) = data.split_once(";base64,") else {
                        return Err(ReadError::Unsupported {
                            message: format!("buffer {i}: data URI without base64"),
                        });
                    };
                    Cow::Owned(base64::decode(payload).map_err(|e| {
                        structural(glb, format!("buffer {i}: invalid base64 data: {e}"))
                    })?)
                } else {
                    let relative = if let Some(p) = uri.strip_prefix("file:") {
                        p.strip_prefix("//").unwrap_or(p).to_string()
                    } else if uri.split('/').next().is_some_and(|s| s.contains(':')) {
                        return Err(ReadError::Unsupported {
                            message: format!("buffer {i}: URI scheme of `{uri}`"),
                        });
                    } else {
                        percent_decode(uri).ok_or_else(|| {
                            structural(glb, format!("buffer {i}: invalid URI `{uri}`"))
                        })?
                    };
                    let Some(base) = base else {
                        return Err(ReadError::Unsupported {
                            message: format!(
                                "buffer {i} is in the side file `{uri}`; read the file by path"
                            ),
                        });
                    };
                    Cow::Owned(read_side_file(&base.join(relative), want)?)
                }
            }
        };
        let want_usize = usize::try_from(want).unwrap_or(usize::MAX);
        if data.len() < want_usize {
            return Err(ReadError::truncated_at_byte(
                data.len() as u64,
                format!(
                    "buffer {i} holds {} bytes, its byteLength is {want}",
                    data.len()
                ),
            ));
        }
        // Views must lie within `byteLength`; drop any padding beyond it.
        let data = match data {
            Cow::Borrowed(b) => Cow::Borrowed(b.get(..want_usize).unwrap_or(b)),
            Cow::Owned(mut v) => {
                v.truncate(want_usize);
                Cow::Owned(v)
            }
        };
        out.push(Some(data));
    }
    Ok(out)
}

/// Reads the first `want` bytes of a buffer file, which must be a regular file.
fn read_side_file(path: &Path, want: u64) -> Result<Vec<u8>, ReadError> {
    let io_err = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io_err)?;
    let meta = file.metadata().map_err(io_err)?;
    if !meta.is_file() {
        return Err(ReadError::Unsupported {
            message: format!("buffer `{}` is not a regular file", path.display()),
        });
    }
    if meta.len() < want {
        return Err(ReadError::truncated_at_byte(
            meta.len(),
            format!(
                "buffer file `{}` has {} bytes, its byteLength is {want}",
                path.display(),
                meta.len()
            ),
        ));
    }
    let mut data = Vec::with_capacity(usize::try_from(want).unwrap_or(0));
    file.take(want).read_to_end(&mut data).map_err(io_err)?;
    Ok(data)
}

/// One component at `at`, converted (and normalized, for normalized integers) to `f64`.
fn component(bytes: &[u8], at: usize, ty: ComponentType, normalized: bool) -> Option<f64> {
    let b = bytes.get(at..at.checked_add(ty.size())?)?;
    let raw = match ty {
        ComponentType::I8 => f64::from(i8::from_le_bytes(b.try_into().ok()?)),
        ComponentType::U8 => f64::from(u8::from_le_bytes(b.try_into().ok()?)),
        ComponentType::I16 => f64::from(i16::from_le_bytes(b.try_into().ok()?)),
        ComponentType::U16 => f64::from(u16::from_le_bytes(b.try_into().ok()?)),
        ComponentType::U32 => f64::from(u32::from_le_bytes(b.try_into().ok()?)),
        ComponentType::F32 => f64::from(f32::from_le_bytes(b.try_into().ok()?)),
    };
    Some(if normalized {
        match ty {
            ComponentType::I8 => (raw / 127.0).max(-1.0),
            ComponentType::U8 => raw / 255.0,
            ComponentType::I16 => (raw / 32767.0).max(-1.0),
            ComponentType::U16 => raw / 65535.0,
            ComponentType::U32 => raw / 4_294_967_295.0,
            ComponentType::F32 => raw,
        }
    } else {
        raw
    })
}

/// Gathers the triangles of the scene(s).
struct Gather<'r, 'b> {
    root: &'r json::Root,
    buffers: &'r [Option<Cow<'b, [u8]>>],
    glb: bool,
    coords: Vec<f64>,
    faces: Vec<[u32; 3]>,
    prov: Provenance,
    found_triangles: bool,
    skipped: usize,
}

impl Gather<'_, '_> {
    fn err(&self, message: impl Into<String>) -> ReadError {
        structural(self.glb, message)
    }

    /// The bytes of a buffer view and its stride.
    fn view(&self, v: usize) -> Result<(&[u8], Option<usize>), ReadError> {
        let view = self
            .root
            .buffer_views
            .get(v)
            .ok_or_else(|| self.err(format!("buffer view {v} does not exist")))?;
        let b = view.buffer.value();
        let buffer = self
            .buffers
            .get(b)
            .and_then(|d| d.as_deref())
            .ok_or_else(|| self.err(format!("buffer view {v}: buffer {b} does not exist")))?;
        let start = view.byte_offset.map_or(0, |o| o.0);
        let len = view.byte_length.0;
        let slice = start
            .checked_add(len)
            .and_then(|end| buffer.get(usize::try_from(start).ok()?..usize::try_from(end).ok()?))
            .ok_or_else(|| {
                self.err(format!(
                    "buffer view {v} (bytes {start} + {len}) lies outside buffer {b} of {} bytes",
                    buffer.len()
                ))
            })?;
        Ok((slice, view.byte_stride.map(|s| s.0).filter(|&s| s > 0)))
    }

    /// `count` elements of `ncomp` components, tightly packed or strided, from a view.
    #[allow(clippy::too_many_arguments)]
    fn strided(
        &self,
        v: usize,
        offset: usize,
        stride: Option<usize>,
        count: usize,
        ty: ComponentType,
        ncomp: usize,
        normalized: bool,
        what: &str,
    ) -> Result<Vec<f64>, ReadError> {
        let (data, view_stride) = self.view(v)?;
        let elem = ty.size() * ncomp;
        let stride = stride.or(view_stride).unwrap_or(elem);
        if stride < elem {
            return Err(self.err(format!(
                "{what}: byte stride {stride} is smaller than an element ({elem} bytes)"
            )));
        }
        if count == 0 {
            return Ok(Vec::new());
        }
        let needed = (count - 1)
            .checked_mul(stride)
            .and_then(|n| n.checked_add(offset))
            .and_then(|n| n.checked_add(elem));
        if needed.is_none_or(|n| n > data.len()) {
            return Err(self.err(format!(
                "{what}: {count} elements from byte {offset} do not fit buffer view {v} of {} bytes",
                data.len()
            )));
        }
        // `count <= data.len() / stride + 1`: the capacity is bounded by the file.
        let mut out = Vec::with_capacity(count * ncomp);
        for i in 0..count {
            let at = offset + i * stride;
            for c in 0..ncomp {
                let x = component(data, at + c * ty.size(), ty, normalized)
                    .ok_or_else(|| self.err(format!("{what}: element {i} out of bounds")))?;
                out.push(x);
            }
        }
        Ok(out)
    }

    /// The values of accessor `a`, which must have type `want`, as `f64`, element after
    /// element; the second value is its component type.
    fn accessor(
        &self,
        a: usize,
        want: Type,
        integer_only: bool,
        what: &str,
    ) -> Result<(Vec<f64>, ComponentType), ReadError> {
        let acc = self
            .root
            .accessors
            .get(a)
            .ok_or_else(|| self.err(format!("{what}: accessor {a} does not exist")))?;
        let what = format!("{what} (accessor {a})");
        let Checked::Valid(ty) = acc.type_ else {
            return Err(self.err(format!("{what}: invalid type")));
        };
        if ty != want {
            return Err(self.err(format!("{what}: type {ty:?}, expected {want:?}")));
        }
        let Checked::Valid(GenericComponentType(ct)) = acc.component_type else {
            return Err(self.err(format!("{what}: invalid componentType")));
        };
        if integer_only && ct == ComponentType::F32 {
            return Err(self.err(format!("{what}: float indices")));
        }
        let normalized = acc.normalized && !integer_only;
        let ncomp = ty.multiplicity();
        let count = usize::try_from(acc.count.0)
            .map_err(|_| self.err(format!("{what}: count {} is too large", acc.count.0)))?;
        let mut values = match acc.buffer_view {
            Some(v) => {
                let offset = usize::try_from(acc.byte_offset.map_or(0, |o| o.0))
                    .map_err(|_| self.err(format!("{what}: byteOffset is too large")))?;
                self.strided(v.value(), offset, None, count, ct, ncomp, normalized, &what)?
            }
            None => {
                if count > MAX_VIEWLESS_ELEMENTS {
                    return Err(self.err(format!(
                        "{what}: {count} elements without a buffer view (at most {MAX_VIEWLESS_ELEMENTS})"
                    )));
                }
                vec![0.0; count * ncomp]
            }
        };
        if let Some(sparse) = &acc.sparse {
            let n = usize::try_from(sparse.count.0)
                .map_err(|_| self.err(format!("{what}: sparse count is too large")))?;
            let Checked::Valid(json::accessor::IndexComponentType(it)) =
                sparse.indices.component_type
            else {
                return Err(self.err(format!("{what}: invalid sparse index type")));
            };
            let as_usize = |o: USize64| usize::try_from(o.0).unwrap_or(usize::MAX);
            let indices = self.strided(
                sparse.indices.buffer_view.value(),
                as_usize(sparse.indices.byte_offset),
                Some(it.size()),
                n,
                it,
                1,
                false,
                &format!("{what}, sparse indices"),
            )?;
            let replacements = self.strided(
                sparse.values.buffer_view.value(),
                as_usize(sparse.values.byte_offset),
                Some(ct.size() * ncomp),
                n,
                ct,
                ncomp,
                normalized,
                &format!("{what}, sparse values"),
            )?;
            for (&i, new) in indices.iter().zip(replacements.chunks_exact(ncomp)) {
                let slot = (i as usize)
                    .checked_mul(ncomp)
                    .and_then(|s| values.get_mut(s..s.checked_add(ncomp)?))
                    .ok_or_else(|| {
                        self.err(format!("{what}: sparse index {i} is not below {count}"))
                    })?;
                slot.copy_from_slice(new);
            }
        }
        Ok((values, ct))
    }

    fn walk(&mut self) -> Result<(), ReadError> {
        let root = self.root;
        let scenes: Vec<Vec<usize>> = if let Some(s) = root.scene {
            let scene = root
                .scenes
                .get(s.value())
                .ok_or_else(|| self.err(format!("the default scene {s} does not exist")))?;
            vec![scene.nodes.iter().map(|n| n.value()).collect()]
        } else if !root.scenes.is_empty() {
            root.scenes
                .iter()
                .map(|s| s.nodes.iter().map(|n| n.value()).collect())
                .collect()
        } else if !root.nodes.is_empty() {
            let mut is_child = vec![false; root.nodes.len()];
            for c in root.nodes.iter().flat_map(|n| n.children.iter().flatten()) {
                if let Some(slot) = is_child.get_mut(c.value()) {
                    *slot = true;
                }
            }
            vec![
                (0..root.nodes.len())
                    .filter(|&n| !is_child.get(n).copied().unwrap_or(true))
                    .collect(),
            ]
        } else {
            for m in 0..root.meshes.len() {
                self.mesh(m, &DMat4::IDENTITY)?;
            }
            return Ok(());
        };
        for roots in scenes {
            let mut seen = vec![false; root.nodes.len()];
            let mut stack: Vec<(usize, DMat4)> =
                roots.iter().rev().map(|&n| (n, DMat4::IDENTITY)).collect();
            while let Some((n, parent)) = stack.pop() {
                let node = root
                    .nodes
                    .get(n)
                    .ok_or_else(|| self.err(format!("node {n} does not exist")))?;
                if let Some(slot) = seen.get_mut(n) {
                    if *slot {
                        return Err(self.err(format!(
                            "node {n} is reached twice: the node hierarchy is not a tree"
                        )));
                    }
                    *slot = true;
                }
                let world = parent * node_matrix(node);
                if let Some(m) = node.mesh {
                    self.mesh(m.value(), &world)?;
                }
                for c in node.children.iter().flatten().rev() {
                    stack.push((c.value(), world));
                }
            }
        }
        Ok(())
    }

    fn mesh(&mut self, m: usize, world: &DMat4) -> Result<(), ReadError> {
        let root = self.root;
        let mesh = root
            .meshes
            .get(m)
            .ok_or_else(|| self.err(format!("mesh {m} does not exist")))?;
        let flip = DMat3::from_mat4(*world).determinant() < 0.0;
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let what = format!("mesh {m} primitive {p}");
            let Checked::Valid(mode) = primitive.mode else {
                return Err(self.err(format!("{what}: invalid mode")));
            };
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                self.skipped += 1;
                continue;
            }
            self.found_triangles = true;
            let pos = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
                .ok_or_else(|| self.err(format!("{what}: no POSITION attribute")))?;
            let (positions, _) =
                self.accessor(pos.value(), Type::Vec3, false, &format!("{what} POSITION"))?;
            let n = positions.len() / 3;
            let (Some(base), Some(n32)) = (
                u32::try_from(self.coords.len() / 3).ok(),
                u32::try_from(n).ok(),
            ) else {
                return Err(self.err("more than 2^32 vertices"));
            };
            if base.checked_add(n32).is_none() {
                return Err(self.err("more than 2^32 vertices"));
            }
            let indices: Vec<u32> = match primitive.indices {
                Some(i) => {
                    let (values, _) =
                        self.accessor(i.value(), Type::Scalar, true, &format!("{what} indices"))?;
                    // Integer components: exact, non-negative, below 2^32.
                    values.into_iter().map(|x| x as u32).collect()
                }
                None => (0..n32).collect(),
            };
            let mut triangles: Vec<([u32; 3], usize)> = Vec::new();
            match mode {
                Mode::Triangles => {
                    if !indices.len().is_multiple_of(3) {
                        return Err(self.err(format!(
                            "{what}: {} indices, not a multiple of 3",
                            indices.len()
                        )));
                    }
                    for (t, c) in indices.chunks_exact(3).enumerate() {
                        if let [a, b, c] = *c {
                            triangles.push(([a, b, c], t));
                        }
                    }
                }
                Mode::TriangleStrip => {
                    for (t, w) in indices.windows(3).enumerate() {
                        if let [a, b, c] = *w {
                            let tri = if t % 2 == 0 { [a, b, c] } else { [a, c, b] };
                            triangles.push((tri, t));
                        }
                    }
                }
                _ => {
                    if let Some((&first, rest)) = indices.split_first() {
                        for (t, w) in rest.windows(2).enumerate() {
                            if let [b, c] = *w {
                                triangles.push(([b, c, first], t));
                            }
                        }
                    }
                }
            }
            if mode != Mode::Triangles {
                triangles.retain(|([a, b, c], _)| a != b && b != c && a != c);
            }
            for chunk in positions.chunks_exact(3) {
                if let [x, y, z] = *chunk {
                    let q = world.transform_point3(DVec3::new(x, y, z));
                    self.coords.extend_from_slice(&[q.x, q.y, q.z]);
                }
            }
            self.prov
                .vertex_lines
                .extend((1..=n).map(|i| u32::try_from(i).unwrap_or(u32::MAX)));
            for ([a, b, c], t) in triangles {
                let shifted = [a, b, c].map(|v| v.checked_add(base));
                let [Some(a), Some(b), Some(c)] = shifted else {
                    return Err(self.err(format!("{what}: vertex index out of the 32-bit range")));
                };
                self.faces.push(if flip { [a, c, b] } else { [a, b, c] });
                self.prov
                    .face_lines
                    .push(u32::try_from(t + 1).unwrap_or(u32::MAX));
            }
        }
        Ok(())
    }
}

/// A node's local transform, in `f64`.
fn node_matrix(node: &json::Node) -> DMat4 {
    if let Some(m) = node.matrix {
        return DMat4::from_cols_array(&m.map(f64::from));
    }
    let t = node.translation.unwrap_or([0.0; 3]).map(f64::from);
    let s = node.scale.unwrap_or([1.0; 3]).map(f64::from);
    let [x, y, z, w] = node
        .rotation
        .map_or([0.0, 0.0, 0.0, 1.0], |q| q.0)
        .map(f64::from);
    let q = DQuat::from_xyzw(x, y, z, w);
    let q = if q.is_finite() && q.length() > 0.0 {
        q.normalize()
    } else {
        DQuat::IDENTITY
    };
    DMat4::from_scale_rotation_translation(DVec3::from(s), q, DVec3::from(t))
}

// ---------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------

/// The linear value glTF wants for an sRGB colour channel.
fn srgb_to_linear(c: u8) -> f32 {
    let c = f64::from(c) / 255.0;
    (if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }) as f32
}

/// The binary buffer under construction, with its views and accessors.
struct Builder {
    root: json::Root,
    bin: Vec<u8>,
}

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
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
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
}

fn value_f32(v: &Values, i: usize) -> f32 {
    match v {
        Values::F64(x) => x.get(i).copied().unwrap_or(0.0) as f32,
        Values::I32(x) => x.get(i).copied().unwrap_or(0) as f32,
    }
}

/// Builds a glTF 2.0 document (GLB when `binary`, else `.gltf` JSON with the buffer as a
/// base64 data URI). `path` names the target in errors.
pub(crate) fn gltf_bytes(
    positions: &[glam::DVec3],
    faces: &[[u32; 3]],
    attributes: &Attributes,
    binary: bool,
    path: &Path,
) -> Result<Vec<u8>, WriteError> {
    let bad = |message: String| WriteError::BadAttribute { message };
    let io_err = |message: String| WriteError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(message),
    };
    // Output vertices: the input's, or one per face corner when face data must show flat.
    let unweld = attributes.face_colors.is_some() || !attributes.face_values.is_empty();
    let (source, face_of): (Vec<u32>, Vec<usize>) = if unweld {
        faces
            .iter()
            .enumerate()
            .flat_map(|(f, face)| face.iter().map(move |&v| (v, f)))
            .unzip()
    } else {
        (
            (0..positions.len())
                .map(|v| u32::try_from(v).unwrap_or(u32::MAX))
                .collect(),
            Vec::new(),
        )
    };
    let n = source.len();
    let vertex = |k: usize| source.get(k).map_or(usize::MAX, |&v| v as usize);
    let face = |k: usize| face_of.get(k).copied().unwrap_or(usize::MAX);

    // Attribute names must stay distinct once upper-cased.
    let mut names: BTreeMap<String, &str> = BTreeMap::new();
    for (name, _) in attributes
        .vertex_values
        .iter()
        .chain(&attributes.face_values)
    {
        if let Some(other) = names.insert(name.to_ascii_uppercase(), name) {
            return Err(bad(format!(
                "properties `{other}` and `{name}` would both be the glTF attribute `_{}`",
                name.to_ascii_uppercase()
            )));
        }
    }

    let mut b = Builder {
        root: json::Root::default(),
        bin: Vec::new(),
    };
    b.root.asset.generator = Some("icvt".into());
    let mut scene_nodes = Vec::new();
    if n > 0 {
        let mut attrs = BTreeMap::new();
        let p32: Vec<[f32; 3]> = (0..n)
            .map(|k| {
                let p = positions.get(vertex(k)).copied().unwrap_or(DVec3::ZERO);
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
        let pos = b.accessor(
            data,
            n,
            ComponentType::F32,
            Type::Vec3,
            json::buffer::Target::ArrayBuffer,
            Some((lo.to_vec(), hi.to_vec())),
        );
        attrs.insert(Checked::Valid(Semantic::Positions), pos);

        let mut color_sets = Vec::new();
        if let Some(fc) = &attributes.face_colors {
            color_sets.push(
                (0..n)
                    .map(|k| fc.get(face(k)).copied().unwrap_or_default())
                    .collect::<Vec<_>>(),
            );
        }
        if let Some(vc) = &attributes.vertex_colors {
            color_sets.push(
                (0..n)
                    .map(|k| vc.get(vertex(k)).copied().unwrap_or_default())
                    .collect(),
            );
        }
        for (set, colors) in color_sets.iter().enumerate() {
            let acc = b.floats(
                colors.iter().flatten().map(|&c| srgb_to_linear(c)),
                n,
                Type::Vec3,
            );
            attrs.insert(Checked::Valid(Semantic::Colors(set as u32)), acc);
        }
        for (name, values) in &attributes.vertex_values {
            let acc = b.floats(
                (0..n).map(|k| value_f32(values, vertex(k))),
                n,
                Type::Scalar,
            );
            attrs.insert(
                Checked::Valid(Semantic::Extras(name.to_ascii_uppercase())),
                acc,
            );
        }
        for (name, values) in &attributes.face_values {
            let acc = b.floats((0..n).map(|k| value_f32(values, face(k))), n, Type::Scalar);
            attrs.insert(
                Checked::Valid(Semantic::Extras(name.to_ascii_uppercase())),
                acc,
            );
        }

        let index_count = 3 * faces.len();
        let (indices, mode) = if faces.is_empty() {
            (None, Mode::Points)
        } else {
            let data: Vec<u8> = if unweld {
                (0..index_count as u32).flat_map(u32::to_le_bytes).collect()
            } else {
                faces
                    .iter()
                    .flatten()
                    .flat_map(|v| v.to_le_bytes())
                    .collect()
            };
            let acc = b.accessor(
                data,
                index_count,
                ComponentType::U32,
                Type::Scalar,
                json::buffer::Target::ElementArrayBuffer,
                None,
            );
            (Some(acc), Mode::Triangles)
        };
        let mesh = b.root.push(json::Mesh {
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
        scene_nodes.push(b.root.push(json::Node {
            mesh: Some(mesh),
            ..Default::default()
        }));
        while !b.bin.len().is_multiple_of(4) {
            b.bin.push(0);
        }
        b.root.push(json::Buffer {
            byte_length: USize64::from(b.bin.len()),
            extensions: None,
            extras: Default::default(),
            name: None,
            uri: (!binary).then(|| {
                format!(
                    "data:application/octet-stream;base64,{}",
                    base64::encode(&b.bin)
                )
            }),
        });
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
    let mut json_chunk = json::serialize::to_vec(&b.root)
        .map_err(|e| io_err(format!("cannot serialize glTF JSON: {e}")))?;
    while json_chunk.len() % 4 != 0 {
        json_chunk.push(b' ');
    }
    let bin = b.bin; // Already padded to 4 bytes with zeros.
    let total = 12 + 8 + json_chunk.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let as_u32 = |x: usize| {
        u32::try_from(x).map_err(|_| {
            io_err(format!(
                "a GLB file is limited to 4 GiB, this one needs {total} bytes"
            ))
        })
    };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&as_u32(total)?.to_le_bytes());
    out.extend_from_slice(&as_u32(json_chunk.len())?.to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_chunk);
    if !bin.is_empty() {
        out.extend_from_slice(&as_u32(bin.len())?.to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{Format, read_bytes, read_path, write_path};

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
        let text = hand_written(&uri)
            .replace("\"byteLength\": 48, \"uri\"", "\"byteLength\": 24, \"uri\"");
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
}
