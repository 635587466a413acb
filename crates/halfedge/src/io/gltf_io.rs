//! Placeholder, replaced by the real reader/writer in this same change.
use super::ReadError;
use super::write::{Attributes, WriteError};
use crate::soup::TriangleSoup;
use std::path::Path;
pub(crate) fn read_gltf_path(_path: &Path) -> Result<TriangleSoup, ReadError> {
    Err(ReadError::Unsupported {
        message: "gltf reader not written yet".into(),
    })
}
pub(crate) fn read_gltf_bytes(_bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    Err(ReadError::Unsupported {
        message: "gltf reader not written yet".into(),
    })
}
pub(crate) fn gltf_bytes(
    _positions: &[glam::DVec3],
    _faces: &[[u32; 3]],
    _attributes: &Attributes,
    _binary: bool,
    path: &Path,
) -> Result<Vec<u8>, WriteError> {
    Err(WriteError::UnknownFormat {
        path: path.to_path_buf(),
    })
}
