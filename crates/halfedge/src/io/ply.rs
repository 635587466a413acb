//! Placeholder, replaced by the real reader in this same change.
use super::ReadError;
use crate::soup::TriangleSoup;
pub(crate) fn read_ply(_bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    Err(ReadError::Unsupported {
        message: "ply reader not written yet".into(),
    })
}
