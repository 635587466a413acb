//! Mesh file readers and writers (feature `io`).
//!
//! Readers return a [`TriangleSoup`] with vertices and faces in the file's own order:
//! nothing is welded, dropped or reordered, except that STL (which has no shared vertices)
//! is welded on bit-identical positions, in order of first appearance. Polygons with more
//! than three corners are fan-triangulated from their first corner, and the count is kept
//! in [`Provenance::triangulated_polygons`]. Every parse error names its line (text
//! formats) or byte offset (binary formats).
//!
//! Writers take 3D positions, triangles and optional per-vertex / per-face [`Attributes`]
//! and write atomically: to a temporary file in the target's folder, renamed over the
//! target only once complete, so a failed write never leaves a half-written file.

mod gltf;
mod obj;
mod off;
mod ply;
pub mod sites;
mod stl;
mod write;

use crate::soup::{Provenance, TriangleSoup};
use std::path::{Path, PathBuf};

pub use write::{Attributes, Values, WriteError, write_atomic, write_path};

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// Object File Format (OFF, COFF, NOFF, nOFF, ...).
    Off,
    /// Stanford PLY (ascii, binary little or big endian).
    Ply,
    /// STL (ascii or binary).
    Stl,
    /// glTF 2.0 JSON (with embedded or side-by-side buffers).
    Gltf,
    /// glTF 2.0 binary.
    Glb,
}

impl Format {
    /// The format named by a path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "obj" => Format::Obj,
            "off" => Format::Off,
            "ply" => Format::Ply,
            "stl" => Format::Stl,
            "gltf" => Format::Gltf,
            "glb" => Format::Glb,
            _ => return None,
        })
    }
}

/// Why a file could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The extension names no supported format.
    #[error("{path}: unknown mesh format (expected .obj, .off, .ply, .stl, .gltf or .glb)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// Malformed content.
    #[error("parse error at {unit} {line}: {message}")]
    Parse {
        /// 1-based line for text, byte offset for binary content.
        line: u64,
        /// `"line"` or `"byte"`.
        unit: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The file ends before the data its header announced.
    #[error("truncated file at {unit} {line}: {message}")]
    Truncated {
        /// 1-based line for text, byte offset for binary content, where the data stops.
        line: u64,
        /// `"line"` or `"byte"`.
        unit: &'static str,
        /// What was expected.
        message: String,
    },
    /// A valid file using a feature this reader does not support.
    #[error("unsupported: {message}")]
    Unsupported {
        /// What is not supported.
        message: String,
    },
}

impl ReadError {
    pub(crate) fn parse(line: u64, message: impl Into<String>) -> Self {
        ReadError::Parse {
            line,
            unit: "line",
            message: message.into(),
        }
    }
    pub(crate) fn parse_at_byte(offset: u64, message: impl Into<String>) -> Self {
        ReadError::Parse {
            line: offset,
            unit: "byte",
            message: message.into(),
        }
    }
    pub(crate) fn truncated(line: u64, message: impl Into<String>) -> Self {
        ReadError::Truncated {
            line,
            unit: "line",
            message: message.into(),
        }
    }
    pub(crate) fn truncated_at_byte(offset: u64, message: impl Into<String>) -> Self {
        ReadError::Truncated {
            line: offset,
            unit: "byte",
            message: message.into(),
        }
    }
    /// The stable snake_case problem name: `parse_error`, `truncated_file`, `io_error`,
    /// `unknown_format` or `unsupported`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ReadError::Io { .. } => "io_error",
            ReadError::UnknownFormat { .. } => "unknown_format",
            ReadError::Parse { .. } => "parse_error",
            ReadError::Truncated { .. } => "truncated_file",
            ReadError::Unsupported { .. } => "unsupported",
        }
    }
    /// The line (or byte offset) of a parse or truncation error.
    pub fn line(&self) -> Option<u64> {
        match self {
            ReadError::Parse { line, .. } | ReadError::Truncated { line, .. } => Some(*line),
            _ => None,
        }
    }
}

/// Reads a mesh file, choosing the format by extension.
///
/// # Errors
/// [`ReadError`] naming the file, the line or byte, and what is wrong.
pub fn read_path(path: impl AsRef<Path>) -> Result<TriangleSoup, ReadError> {
    let path = path.as_ref();
    let format = Format::from_path(path).ok_or_else(|| ReadError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    let io_err = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    if format == Format::Gltf {
        return gltf::read_gltf_path(path);
    }
    let bytes = std::fs::read(path).map_err(io_err)?;
    read_bytes(&bytes, format)
}

/// Reads a mesh from memory. glTF JSON read this way may only use embedded (data URI)
/// buffers; use [`read_path`] for buffers in side files.
///
/// # Errors
/// [`ReadError`] naming the line or byte and what is wrong.
pub fn read_bytes(bytes: &[u8], format: Format) -> Result<TriangleSoup, ReadError> {
    match format {
        Format::Obj => obj::read_obj(bytes),
        Format::Off => off::read_off(bytes),
        Format::Ply => ply::read_ply(bytes),
        Format::Stl => stl::read_stl(bytes),
        Format::Gltf | Format::Glb => gltf::read_gltf_bytes(bytes),
    }
}

/// Appends a polygon's triangles (fan from its first corner) to `soup`, recording `line`.
pub(crate) fn push_polygon(
    faces: &mut Vec<[u32; 3]>,
    provenance: &mut Provenance,
    corners: &[u32],
    line: u32,
) {
    for k in 1..corners.len().saturating_sub(1) {
        faces.push([corners[0], corners[k], corners[k + 1]]);
        provenance.face_lines.push(line);
    }
    if corners.len() > 3 {
        provenance.triangulated_polygons += 1;
    }
}
