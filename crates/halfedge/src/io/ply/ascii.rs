//! PLY ascii data: one record per non-blank line, errors naming the line.

use super::header::{Header, Kind, Role};
use super::{Out, corner_index, line_u32};
use crate::io::{ReadError, push_polygon};

/// Reads the ascii records of every element, one per non-blank line.
pub(super) fn read_ascii(
    bytes: &[u8],
    header: &Header,
    all_roles: &[Vec<Role>],
    vertex_el: Option<usize>,
    face_el: Option<usize>,
    out: &mut Out,
) -> Result<(), ReadError> {
    let data = bytes.get(header.data_start..).unwrap_or(&[]);
    let mut lines = data.split(|&b| b == b'\n').enumerate();
    let newlines = data.iter().filter(|&&b| b == b'\n').count() as u64;
    let last_line =
        header.end_line + newlines + u64::from(!data.is_empty() && !data.ends_with(b"\n"));
    let mut tokens: Vec<&[u8]> = Vec::with_capacity(16);
    for (e, element) in header.elements.iter().enumerate() {
        if element.properties.is_empty() {
            continue;
        }
        let roles = all_roles.get(e).map_or(&[][..], |r| r.as_slice());
        let is_vertex = Some(e) == vertex_el;
        let is_face = Some(e) == face_el;
        for rec in 0..element.count {
            // The next non-blank line.
            let line = loop {
                let Some((i, raw)) = lines.next() else {
                    let (one, many) = element.names();
                    return Err(ReadError::truncated(
                        last_line,
                        format!(
                            "expected {} {many}, data ends before {one} {}",
                            element.count,
                            rec + 1
                        ),
                    ));
                };
                tokens.clear();
                tokens.extend(
                    raw.split(|b| b.is_ascii_whitespace())
                        .filter(|t| !t.is_empty()),
                );
                if !tokens.is_empty() {
                    break header.end_line + i as u64 + 1;
                }
            };
            let mut it = tokens.iter();
            let mut xyz = [0.0f64; 3];
            let short = |what: &str| ReadError::parse(line, format!("record ends before {what}"));
            for (p, prop) in element.properties.iter().enumerate() {
                let role = roles.get(p).copied().unwrap_or(Role::Skip);
                match prop.kind {
                    Kind::Scalar(_) => {
                        let tok = it
                            .next()
                            .ok_or_else(|| short(&format!("property `{}`", prop.name)))?;
                        if let Role::Coord(axis) = role {
                            let v = parse_f64(tok).ok_or_else(|| {
                                ReadError::parse(line, format!("`{}` is not a number", shown(tok)))
                            })?;
                            if let Some(slot) = xyz.get_mut(axis) {
                                *slot = v;
                            }
                        }
                    }
                    Kind::List { .. } => {
                        let tok = it
                            .next()
                            .ok_or_else(|| short(&format!("the count of list `{}`", prop.name)))?;
                        let n = parse_f64(tok)
                            .filter(|n| *n >= 0.0 && n.fract() == 0.0)
                            .ok_or_else(|| {
                                ReadError::parse(
                                    line,
                                    format!(
                                        "list count `{}` is not a non-negative integer",
                                        shown(tok)
                                    ),
                                )
                            })?;
                        let n = n as u64;
                        if role == Role::Corners {
                            if n < 3 {
                                return Err(ReadError::parse(
                                    line,
                                    format!("face has {n} corners, expected at least 3"),
                                ));
                            }
                            out.corners.clear();
                            for _ in 0..n {
                                let tok = it.next().ok_or_else(|| {
                                    ReadError::parse(
                                        line,
                                        format!("face record ends before its {n} indices"),
                                    )
                                })?;
                                let v = parse_f64(tok).ok_or_else(|| {
                                    ReadError::parse(
                                        line,
                                        format!("`{}` is not a vertex index", shown(tok)),
                                    )
                                })?;
                                out.corners
                                    .push(corner_index(v).map_err(|m| ReadError::parse(line, m))?);
                            }
                        } else {
                            for _ in 0..n {
                                it.next().ok_or_else(|| {
                                    short(&format!("the {n} items of list `{}`", prop.name))
                                })?;
                            }
                        }
                    }
                }
            }
            if is_vertex {
                out.coords.extend_from_slice(&xyz);
                out.prov.vertex_lines.push(line_u32(line));
            } else if is_face {
                push_polygon(&mut out.faces, &mut out.prov, &out.corners, line_u32(line));
            }
        }
    }
    Ok(())
}

/// A token as a number (`None` if it is not one).
fn parse_f64(token: &[u8]) -> Option<f64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

/// A token as text, for messages.
fn shown(token: &[u8]) -> String {
    String::from_utf8_lossy(token).into_owned()
}
