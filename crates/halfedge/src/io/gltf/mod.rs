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
//!
//! # Files
//!
//! - `read.rs`: the entry points, the document checks and the scene walk (node
//!   transforms, primitives and their triangles);
//! - `glb.rs`: the GLB container (splitting a file into its JSON and `BIN` chunks, framing
//!   them on writing) and the position of a JSON error;
//! - `buffers.rs`: loading the buffers the meshes use (GLB chunk, data URI, side file);
//! - `accessors.rs`: an accessor's values, every index, offset and length checked;
//! - `write.rs`: the writer.

mod accessors;
mod buffers;
mod glb;
mod read;
mod write;

#[cfg(test)]
mod tests;

pub(crate) use read::{read_gltf_bytes, read_gltf_path};
pub(crate) use write::gltf_bytes;
