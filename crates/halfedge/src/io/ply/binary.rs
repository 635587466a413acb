//! PLY binary data (little or big endian): records read by byte offset, errors naming
//! the byte.

use super::header::{Header, Kind, Role, Scalar};
use super::{Out, corner_index, line_u32};
use crate::io::{ReadError, push_polygon};

/// Reads one binary scalar at `pos`, as `f64` (exact for every PLY type).
fn read_scalar(bytes: &[u8], pos: usize, ty: Scalar, big: bool) -> Option<f64> {
    let end = pos.checked_add(ty.size())?;
    let b = bytes.get(pos..end)?;
    macro_rules! num {
        ($t:ty) => {{
            let arr: [u8; std::mem::size_of::<$t>()] = b.try_into().ok()?;
            if big {
                <$t>::from_be_bytes(arr)
            } else {
                <$t>::from_le_bytes(arr)
            }
        }};
    }
    Some(match ty {
        Scalar::I8 => f64::from(num!(i8)),
        Scalar::U8 => f64::from(num!(u8)),
        Scalar::I16 => f64::from(num!(i16)),
        Scalar::U16 => f64::from(num!(u16)),
        Scalar::I32 => f64::from(num!(i32)),
        Scalar::U32 => f64::from(num!(u32)),
        Scalar::F32 => f64::from(num!(f32)),
        Scalar::F64 => num!(f64),
    })
}

/// Reads the binary records of every element (`big`: big endian).
pub(super) fn read_binary(
    bytes: &[u8],
    header: &Header,
    all_roles: &[Vec<Role>],
    vertex_el: Option<usize>,
    face_el: Option<usize>,
    big: bool,
    out: &mut Out,
) -> Result<(), ReadError> {
    let len = bytes.len();
    let mut pos = header.data_start;
    for (e, element) in header.elements.iter().enumerate() {
        if element.properties.is_empty() {
            continue;
        }
        let (one, many) = element.names();
        let truncated = |rec: u64| {
            ReadError::truncated_at_byte(
                len as u64,
                format!(
                    "expected {} {many}, data ends in {one} {}",
                    element.count,
                    rec + 1
                ),
            )
        };
        let is_vertex = Some(e) == vertex_el;
        let is_face = Some(e) == face_el;
        // Fast path: skipping an element of fixed-size records.
        if !is_vertex
            && !is_face
            && let Some(size) = element.fixed_binary_size()
        {
            let available = (len.saturating_sub(pos) / size) as u64;
            if available < element.count {
                return Err(truncated(available));
            }
            // `count * size <= len - pos`, so this cannot overflow.
            pos += (element.count as usize) * size;
            continue;
        }
        let roles = all_roles.get(e).map_or(&[][..], |r| r.as_slice());
        for rec in 0..element.count {
            let mut xyz = [0.0f64; 3];
            for (p, prop) in element.properties.iter().enumerate() {
                let role = roles.get(p).copied().unwrap_or(Role::Skip);
                match prop.kind {
                    Kind::Scalar(ty) => {
                        if let Role::Coord(axis) = role {
                            let v =
                                read_scalar(bytes, pos, ty, big).ok_or_else(|| truncated(rec))?;
                            if let Some(slot) = xyz.get_mut(axis) {
                                *slot = v;
                            }
                        }
                        pos = pos
                            .checked_add(ty.size())
                            .filter(|&end| end <= len)
                            .ok_or_else(|| truncated(rec))?;
                    }
                    Kind::List { count, item } => {
                        let at = pos;
                        let n =
                            read_scalar(bytes, pos, count, big).ok_or_else(|| truncated(rec))?;
                        if n < 0.0 {
                            return Err(ReadError::parse_at_byte(
                                at as u64,
                                format!("negative list count {n} in `{}`", prop.name),
                            ));
                        }
                        pos += count.size();
                        let n = n as usize;
                        let end = n
                            .checked_mul(item.size())
                            .and_then(|s| pos.checked_add(s))
                            .filter(|&end| end <= len)
                            .ok_or_else(|| truncated(rec))?;
                        if role == Role::Corners {
                            if n < 3 {
                                return Err(ReadError::parse_at_byte(
                                    at as u64,
                                    format!("face has {n} corners, expected at least 3"),
                                ));
                            }
                            out.corners.clear();
                            for k in 0..n {
                                let item_at = pos + k * item.size();
                                let v = read_scalar(bytes, item_at, item, big)
                                    .ok_or_else(|| truncated(rec))?;
                                out.corners
                                    .push(corner_index(v).map_err(|m| {
                                        ReadError::parse_at_byte(item_at as u64, m)
                                    })?);
                            }
                        }
                        pos = end;
                    }
                }
            }
            let record = line_u32(rec + 1);
            if is_vertex {
                out.coords.extend_from_slice(&xyz);
                out.prov.vertex_lines.push(record);
            } else if is_face {
                push_polygon(&mut out.faces, &mut out.prov, &out.corners, record);
            }
        }
    }
    Ok(())
}
