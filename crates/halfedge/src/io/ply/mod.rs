//! Order-preserving Stanford PLY reader (ascii, binary little endian, binary big endian).
//!
//! Hand-written rather than a crate so that errors name the line (ascii) or byte offset
//! (binary), a file shorter than its header announces is reported as truncated with what
//! was expected, and coordinates of any type are read into `f64` exactly.
//!
//! - Element `vertex`: the scalar properties `x`, `y`, `z` (any PLY type) give the
//!   position; every other property, scalar or list, is skipped.
//! - Element `face`: the list property `vertex_indices` (or `vertex_index`) gives the
//!   corners; polygons are fan-triangulated, other properties skipped.
//! - Any other element is skipped, record by record, in ascii and binary alike. Elements
//!   without properties hold no data.
//! - Ascii records are line based (one record per non-blank line, extra values at the end
//!   of a line are ignored); [`Provenance`] has unit `"line"`. Binary files have unit
//!   `"record"`: the 1-based record number within its element; their errors name the
//!   0-based byte offset in the file.
//!
//! # Files
//!
//! - `header.rs`: the header (types, elements, properties, encoding) and each property's
//!   role;
//! - `ascii.rs`: ascii records;
//! - `binary.rs`: binary records, little or big endian;
//! - `tests.rs`: the tests. The writer is `write_ply` in `io/write.rs`.

mod ascii;
mod binary;
mod header;

#[cfg(test)]
mod tests;

use super::ReadError;
use crate::soup::{Provenance, TriangleSoup};
use ascii::read_ascii;
use binary::read_binary;
use header::{Encoding, parse_header, roles};

/// A line or record number as stored in [`Provenance`] (saturating).
fn line_u32(n: u64) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// A face corner value as a vertex index.
fn corner_index(v: f64) -> Result<u32, String> {
    if v < 0.0 {
        Err(format!("negative vertex index {v}"))
    } else if v > u32::MAX as f64 || v.fract() != 0.0 {
        Err(format!("vertex index {v} is not a 32-bit index"))
    } else {
        Ok(v as u32)
    }
}

/// Collected output.
pub(super) struct Out {
    pub(super) coords: Vec<f64>,
    pub(super) faces: Vec<[u32; 3]>,
    pub(super) prov: Provenance,
    pub(super) corners: Vec<u32>,
}

/// Reads a PLY file (see the module documentation).
pub(crate) fn read_ply(bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    let header = parse_header(bytes)?;
    let remaining = bytes.len().saturating_sub(header.data_start);
    let vertex_el = header.elements.iter().position(|e| e.name == "vertex");
    let face_el = header.elements.iter().position(|e| e.name == "face");
    let mut all_roles = Vec::with_capacity(header.elements.len());
    for (i, element) in header.elements.iter().enumerate() {
        all_roles.push(roles(element, Some(i) == vertex_el, Some(i) == face_el)?);
    }
    // Capacity hints, capped by what the data could hold.
    let (min_record, unit) = match header.encoding {
        Encoding::Ascii => (2usize, "line"),
        _ => (1usize, "record"),
    };
    let cap = |e: Option<usize>| {
        e.and_then(|i| header.elements.get(i)).map_or(0, |el| {
            let per = match header.encoding {
                Encoding::Ascii => min_record,
                _ => el.min_binary_size().max(1),
            };
            usize::try_from(el.count)
                .unwrap_or(usize::MAX)
                .min(remaining / per)
        })
    };
    let (nv_cap, nf_cap) = (cap(vertex_el), cap(face_el));
    let mut out = Out {
        coords: Vec::with_capacity(nv_cap.saturating_mul(3)),
        faces: Vec::with_capacity(nf_cap),
        prov: Provenance {
            unit,
            vertex_lines: Vec::with_capacity(nv_cap),
            face_lines: Vec::with_capacity(nf_cap),
            ..Provenance::default()
        },
        corners: Vec::with_capacity(8),
    };
    match header.encoding {
        Encoding::Ascii => read_ascii(bytes, &header, &all_roles, vertex_el, face_el, &mut out)?,
        enc => read_binary(
            bytes,
            &header,
            &all_roles,
            vertex_el,
            face_el,
            enc == Encoding::BigEndian,
            &mut out,
        )?,
    }
    Ok(TriangleSoup {
        dim: 3,
        coords: out.coords,
        faces: out.faces,
        provenance: Some(out.prov),
    })
}
