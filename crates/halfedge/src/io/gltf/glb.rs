//! The GLB container: a file split into its JSON text and `BIN` chunk (reading), the two
//! framed into a file (writing), and the line or byte of a JSON error.

use crate::io::ReadError;
use gltf::json;

/// The JSON text and binary chunk of a file.
pub(super) struct Container<'a> {
    pub(super) json: &'a [u8],
    /// Byte offset of the JSON text in the file, for GLB.
    pub(super) glb_json_offset: Option<usize>,
    pub(super) bin: Option<&'a [u8]>,
}

/// The little-endian `u32` at `at`, if the bytes are there.
pub(super) fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes(b.try_into().ok()?))
}

/// A `.gltf` file is all JSON (a UTF-8 byte order mark dropped); a GLB file is split into
/// its chunks.
pub(super) fn split_container(bytes: &[u8]) -> Result<Container<'_>, ReadError> {
    if !bytes.starts_with(b"glTF") {
        let json = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        return Ok(Container {
            json,
            glb_json_offset: None,
            bin: None,
        });
    }
    let length = glb_length(bytes)?;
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

/// The length the GLB header announces, checked against the version and the file.
fn glb_length(bytes: &[u8]) -> Result<usize, ReadError> {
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
    Ok(length)
}

/// Maps a JSON error to a line (`.gltf`) or byte offset (`.glb`).
pub(super) fn json_error(e: &json::Error, c: &Container<'_>) -> ReadError {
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

/// A GLB file: the 12-byte header, the JSON chunk (padded with spaces to 4 bytes) and,
/// when not empty, the `BIN` chunk (already padded to 4 bytes). The error is the message
/// for a file over the format's 4 GiB.
pub(super) fn frame(mut json_chunk: Vec<u8>, bin: &[u8]) -> Result<Vec<u8>, String> {
    while !json_chunk.len().is_multiple_of(4) {
        json_chunk.push(b' ');
    }
    let total = 12 + 8 + json_chunk.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let as_u32 = |x: usize| {
        u32::try_from(x)
            .map_err(|_| format!("a GLB file is limited to 4 GiB, this one needs {total} bytes"))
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
        out.extend_from_slice(bin);
    }
    Ok(out)
}
