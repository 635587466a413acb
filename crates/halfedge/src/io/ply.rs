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

use super::{ReadError, push_polygon};
use crate::soup::{Provenance, TriangleSoup};

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    /// Header line of the `element` record.
    line: u64,
    properties: Vec<Property>,
}

impl Element {
    /// How a record of this element is called in messages, singular and plural.
    fn names(&self) -> (String, String) {
        match self.name.as_str() {
            "vertex" => ("vertex".into(), "vertices".into()),
            "face" => ("face".into(), "faces".into()),
            n => (format!("`{n}` element"), format!("`{n}` elements")),
        }
    }
    /// Bytes of the smallest possible binary record (lists empty).
    fn min_binary_size(&self) -> usize {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => s.size(),
                Kind::List { count, .. } => count.size(),
            })
            .sum()
    }
    /// Bytes of every binary record, when it has no lists.
    fn fixed_binary_size(&self) -> Option<usize> {
        self.properties
            .iter()
            .all(|p| matches!(p.kind, Kind::Scalar(_)))
            .then(|| self.min_binary_size())
    }
}

/// What the reader does with each property of the element being read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Skip,
    Coord(usize),
    Corners,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the first data byte.
    data_start: usize,
    /// Line number of `end_header`.
    end_line: u64,
}

fn line_u32(n: u64) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

fn parse_header(bytes: &[u8]) -> Result<Header, ReadError> {
    let mut offset = 0usize;
    let mut line_no = 0u64;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if offset >= bytes.len() && line_no > 0 {
            return Err(ReadError::truncated(
                line_no,
                "the PLY header has no `end_header` line",
            ));
        }
        let rest = bytes.get(offset..).unwrap_or(&[]);
        let (raw, next) = match rest.iter().position(|&b| b == b'\n') {
            Some(p) => (rest.get(..p).unwrap_or(rest), offset + p + 1),
            None => (rest, bytes.len()),
        };
        offset = next;
        line_no += 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        if line_no == 1 {
            if raw.trim_ascii() != b"ply" {
                return Err(ReadError::parse(1, "not a PLY file (expected `ply`)"));
            }
            continue;
        }
        let trimmed = raw.trim_ascii();
        let keyword = trimmed
            .split(|b| b.is_ascii_whitespace())
            .next()
            .unwrap_or(b"");
        if keyword.is_empty() || keyword == b"comment" || keyword == b"obj_info" {
            continue;
        }
        let text = std::str::from_utf8(trimmed)
            .map_err(|_| ReadError::parse(line_no, "invalid UTF-8 in the PLY header"))?;
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        let bad = |m: String| ReadError::parse(line_no, m);
        match words.as_slice() {
            ["format", format, ..] => {
                encoding = Some(match *format {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::LittleEndian,
                    "binary_big_endian" => Encoding::BigEndian,
                    f => return Err(bad(format!("unknown PLY format `{f}`"))),
                });
            }
            ["element", name, count] => {
                let count: u64 = count
                    .parse()
                    .map_err(|_| bad(format!("element count `{count}` is not an integer")))?;
                elements.push(Element {
                    name: (*name).to_string(),
                    count,
                    line: line_no,
                    properties: Vec::new(),
                });
            }
            ["property", "list", count, item, name] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element".into()))?;
                let count = Scalar::from_name(count)
                    .ok_or_else(|| bad(format!("unknown PLY type `{count}`")))?;
                let item = Scalar::from_name(item)
                    .ok_or_else(|| bad(format!("unknown PLY type `{item}`")))?;
                if !count.is_integer() {
                    return Err(bad(format!("list `{name}` has a non-integer count type")));
                }
                element.properties.push(Property {
                    name: (*name).to_string(),
                    kind: Kind::List { count, item },
                });
            }
            ["property", ty, name] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element".into()))?;
                let ty =
                    Scalar::from_name(ty).ok_or_else(|| bad(format!("unknown PLY type `{ty}`")))?;
                element.properties.push(Property {
                    name: (*name).to_string(),
                    kind: Kind::Scalar(ty),
                });
            }
            ["end_header"] => {
                let encoding =
                    encoding.ok_or_else(|| bad("`end_header` before any `format` line".into()))?;
                return Ok(Header {
                    encoding,
                    elements,
                    data_start: offset,
                    end_line: line_no,
                });
            }
            _ => return Err(bad(format!("unexpected PLY header line `{text}`"))),
        }
    }
}

/// The role of each property of `element`, checking that the vertex and face elements
/// carry what this reader needs.
fn roles(element: &Element, is_vertex: bool, is_face: bool) -> Result<Vec<Role>, ReadError> {
    let mut roles = vec![Role::Skip; element.properties.len()];
    if is_vertex {
        for (axis, want) in ["x", "y", "z"].into_iter().enumerate() {
            let found = element.properties.iter().position(|p| p.name == want);
            match found.and_then(|i| element.properties.get(i).map(|p| (i, p.kind))) {
                Some((i, Kind::Scalar(_))) => {
                    if let Some(r) = roles.get_mut(i) {
                        *r = Role::Coord(axis);
                    }
                }
                Some((_, Kind::List { .. })) => {
                    return Err(ReadError::parse(
                        element.line,
                        format!("vertex property `{want}` is a list, expected a scalar"),
                    ));
                }
                None => {
                    return Err(ReadError::parse(
                        element.line,
                        format!("element vertex has no property `{want}`"),
                    ));
                }
            }
        }
    }
    if is_face {
        let found = element
            .properties
            .iter()
            .position(|p| p.name == "vertex_indices")
            .or_else(|| {
                element
                    .properties
                    .iter()
                    .position(|p| p.name == "vertex_index")
            });
        match found.and_then(|i| element.properties.get(i).map(|p| (i, p.kind))) {
            Some((i, Kind::List { item, .. })) if item.is_integer() => {
                if let Some(r) = roles.get_mut(i) {
                    *r = Role::Corners;
                }
            }
            Some(_) => {
                return Err(ReadError::parse(
                    element.line,
                    "face property `vertex_indices` must be a list of integers",
                ));
            }
            None => {
                return Err(ReadError::parse(
                    element.line,
                    "element face has no list property `vertex_indices` (or `vertex_index`)",
                ));
            }
        }
    }
    Ok(roles)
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
struct Out {
    coords: Vec<f64>,
    faces: Vec<[u32; 3]>,
    prov: Provenance,
    corners: Vec<u32>,
}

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

fn read_ascii(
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

fn parse_f64(token: &[u8]) -> Option<f64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

fn shown(token: &[u8]) -> String {
    String::from_utf8_lossy(token).into_owned()
}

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

fn read_binary(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{Attributes, Format, Values, read_bytes, read_path, write_path};
    use glam::DVec3;

    const ASCII: &[u8] = b"ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1.5 0 0\n\n0 2.25 0\n-1 -1 0.001\n3 0 1 2\n4 0 1 3 2\n";

    #[test]
    fn ply_ascii_keeps_positions_order_and_lines() {
        let soup = read_ply(ASCII).unwrap();
        assert_eq!(soup.dim, 3);
        assert_eq!(
            soup.coords,
            vec![
                0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 2.25, 0.0, -1.0, -1.0, 0.001
            ]
        );
        assert_eq!(soup.faces, vec![[0, 1, 2], [0, 1, 3], [0, 3, 2]]);
        let p = soup.provenance.unwrap();
        assert_eq!(p.unit, "line");
        assert_eq!(p.vertex_lines, vec![11, 12, 14, 15]);
        assert_eq!(p.face_lines, vec![16, 17, 17]);
        assert_eq!(p.triangulated_polygons, 1);
    }

    #[test]
    fn ply_ascii_skips_extra_elements_and_vertex_properties_including_lists() {
        let text = b"ply\r\nformat ascii 1.0\r\nobj_info x\r\nelement vertex 3\r\nproperty uchar red\r\nproperty double x\r\nproperty list uchar float extra\r\nproperty double y\r\nproperty double z\r\nelement material 2\r\nproperty list int int stuff\r\nelement face 1\r\nproperty uchar flags\r\nproperty list uint8 uint32 vertex_index\r\nproperty int cell\r\nelement edge 1\r\nproperty int a\r\nproperty int b\r\nend_header\r\n7 0.5 2 9 9 1 2\r\n7 1 0 0 3\r\n7 2 1 1 4 5\r\n3 1 2 3\r\n0\r\n1 3 2 0 1 42\r\n0 1\r\n";
        let soup = read_ply(text).unwrap();
        assert_eq!(
            soup.coords,
            vec![0.5, 1.0, 2.0, 1.0, 0.0, 3.0, 2.0, 4.0, 5.0]
        );
        assert_eq!(soup.faces, vec![[2, 0, 1]]);
        let p = soup.provenance.unwrap();
        assert_eq!(p.vertex_lines, vec![20, 21, 22]);
        assert_eq!(p.face_lines, vec![25]);
    }

    /// Builds a binary PLY: 4 vertices (`uchar flag`, `float x`, list, `double y`,
    /// `double z`), an extra element, 2 faces (a triangle and a quad) with a colour.
    fn binary_ply(big: bool) -> Vec<u8> {
        let fmt = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let mut b = format!(
            "ply\nformat {fmt} 1.0\nelement vertex 4\nproperty uchar flag\nproperty float x\nproperty list uchar short extra\nproperty double y\nproperty double z\nelement junk 2\nproperty list ushort uint v\nproperty float w\nelement face 2\nproperty list uchar int vertex_indices\nproperty uchar red\nend_header\n"
        )
        .into_bytes();
        macro_rules! put {
            ($v:expr) => {
                if big {
                    b.extend_from_slice(&$v.to_be_bytes())
                } else {
                    b.extend_from_slice(&$v.to_le_bytes())
                }
            };
        }
        let verts: [[f64; 3]; 4] = [
            [0.0, 0.0, 0.0],
            [1.5, 0.0, 0.0],
            [1.0, 1.0, 0.1],
            [0.0, 2.25, -3.0],
        ];
        for (i, v) in verts.iter().enumerate() {
            put!(7u8);
            put!(v[0] as f32);
            put!(i as u8); // list of i shorts
            for k in 0..i {
                put!(k as i16);
            }
            put!(v[1]);
            put!(v[2]);
        }
        for n in [1u16, 3] {
            put!(n);
            for k in 0..n {
                put!(k as u32);
            }
            put!(0.5f32);
        }
        put!(3u8);
        for i in [0i32, 1, 2] {
            put!(i);
        }
        put!(200u8);
        put!(4u8);
        for i in [0i32, 2, 3, 1] {
            put!(i);
        }
        put!(100u8);
        b
    }

    #[test]
    fn ply_binary_little_and_big_endian_read_the_same() {
        for big in [false, true] {
            let soup = read_ply(&binary_ply(big)).unwrap();
            assert_eq!(
                soup.coords,
                vec![0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 1.0, 1.0, 0.1, 0.0, 2.25, -3.0],
                "big endian: {big}"
            );
            assert_eq!(soup.faces, vec![[0, 1, 2], [0, 2, 3], [0, 3, 1]]);
            let p = soup.provenance.unwrap();
            assert_eq!(p.unit, "record");
            assert_eq!(p.vertex_lines, vec![1, 2, 3, 4]);
            assert_eq!(p.face_lines, vec![1, 2, 2]);
        }
    }

    #[test]
    fn ply_binary_truncated_says_what_was_expected() {
        let full = binary_ply(false);
        // Cut inside the second face's index list.
        let cut = &full[..full.len() - 6];
        let e = read_ply(cut).unwrap_err();
        assert_eq!(e.kind_name(), "truncated_file");
        assert_eq!(e.line(), Some(cut.len() as u64));
        assert!(
            e.to_string()
                .contains("expected 2 faces, data ends in face 2"),
            "{e}"
        );
        // Cut inside the vertices.
        let header_len = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        let e = read_ply(&full[..header_len + 30]).unwrap_err();
        assert!(
            e.to_string()
                .contains("expected 4 vertices, data ends in vertex 2"),
            "{e}"
        );
        // A header announcing far more vertices than the data holds.
        let text = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0";
        let e = read_ply(text).unwrap_err();
        assert!(e.to_string().contains("data ends in vertex 1"), "{e}");
        // Skipped fixed-size element.
        let text = b"ply\nformat binary_big_endian 1.0\nelement junk 5\nproperty int a\nend_header\n\0\0\0\0\0\0\0\0\0\0";
        let e = read_ply(text).unwrap_err();
        assert!(
            e.to_string()
                .contains("expected 5 `junk` elements, data ends in `junk` element 3"),
            "{e}"
        );
    }

    #[test]
    fn ply_ascii_truncated_says_what_was_expected() {
        let e = read_ply(&ASCII[..ASCII.len() - 10]).unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("truncated_file", Some(16)));
        assert!(
            e.to_string()
                .contains("expected 2 faces, data ends before face 2"),
            "{e}"
        );
        let e = read_ply(b"ply\nformat ascii 1.0\nelement vertex 3\n").unwrap_err();
        assert_eq!(e.kind_name(), "truncated_file");
    }

    #[test]
    fn ply_parse_errors_name_the_line_or_byte() {
        let bad = String::from_utf8(ASCII.to_vec())
            .unwrap()
            .replace("1.5 0 0", "1.5 zero 0");
        let e = read_ply(bad.as_bytes()).unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(12)));
        let bad = String::from_utf8(ASCII.to_vec())
            .unwrap()
            .replace("3 0 1 2", "3 0 -1 2");
        let e = read_ply(bad.as_bytes()).unwrap_err();
        assert_eq!(e.line(), Some(16));
        assert!(e.to_string().contains("negative"), "{e}");
        let bad = String::from_utf8(ASCII.to_vec())
            .unwrap()
            .replace("3 0 1 2", "2 0 1");
        assert_eq!(read_ply(bad.as_bytes()).unwrap_err().line(), Some(16));
        let bad = String::from_utf8(ASCII.to_vec())
            .unwrap()
            .replace("property float y\n", "");
        let e = read_ply(bad.as_bytes()).unwrap_err();
        assert_eq!(e.line(), Some(4));
        assert!(e.to_string().contains("`y`"), "{e}");
        let bad = String::from_utf8(ASCII.to_vec())
            .unwrap()
            .replace("vertex_indices", "corners");
        assert_eq!(read_ply(bad.as_bytes()).unwrap_err().line(), Some(8));
        let bad = String::from_utf8(ASCII.to_vec())
            .unwrap()
            .replace("float z", "quad z");
        assert_eq!(read_ply(bad.as_bytes()).unwrap_err().line(), Some(7));
        assert_eq!(read_ply(b"plx\n").unwrap_err().line(), Some(1));

        // Binary: a negative face index names its byte offset.
        let mut full = binary_ply(false);
        let at = full.len() - 1 - 4 * 4;
        full[at..at + 4].copy_from_slice(&(-5i32).to_le_bytes());
        let e = read_ply(&full).unwrap_err();
        assert_eq!((e.kind_name(), e.line()), ("parse_error", Some(at as u64)));
        let ReadError::Parse { unit, .. } = e else {
            unreachable!()
        };
        assert_eq!(unit, "byte");
    }

    #[test]
    fn ply_round_trip_through_the_writer_with_attributes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.ply");
        let positions = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.1, 0.2, 1.0 / 3.0),
        ];
        let faces = vec![[0, 1, 2], [0, 3, 1], [1, 3, 2]];
        let attributes = Attributes {
            vertex_colors: Some(vec![[255, 0, 0], [0, 255, 0], [0, 0, 255], [9, 9, 9]]),
            face_colors: None,
            vertex_values: vec![("distance".into(), Values::F64(vec![0.0, 1.0, 2.0, 0.5]))],
            face_values: vec![("cell".into(), Values::I32(vec![0, -1, 7]))],
        };
        write_path(&path, &positions, &faces, &attributes).unwrap();
        let soup = read_path(&path).unwrap();
        assert_eq!(soup.positions(), positions);
        assert_eq!(soup.faces, faces);
        let again = read_bytes(&std::fs::read(&path).unwrap(), Format::Ply).unwrap();
        assert_eq!(again, soup);
    }
}
