//! The PLY header: scalar types, elements and their properties, the encoding, and the
//! role each property plays for the reader.

use crate::io::ReadError;

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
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
    pub(super) fn from_name(name: &str) -> Option<Scalar> {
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
    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    pub(super) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

/// How the data is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// A property's type: a scalar, or a list with its count and item types.
#[derive(Clone, Copy, Debug)]
pub(super) enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

/// A property of an element.
#[derive(Debug)]
pub(super) struct Property {
    pub(super) name: String,
    pub(super) kind: Kind,
}

/// An element: its records' count and properties.
#[derive(Debug)]
pub(super) struct Element {
    pub(super) name: String,
    pub(super) count: u64,
    /// Header line of the `element` record.
    pub(super) line: u64,
    pub(super) properties: Vec<Property>,
}

impl Element {
    /// How a record of this element is called in messages, singular and plural.
    pub(super) fn names(&self) -> (String, String) {
        match self.name.as_str() {
            "vertex" => ("vertex".into(), "vertices".into()),
            "face" => ("face".into(), "faces".into()),
            n => (format!("`{n}` element"), format!("`{n}` elements")),
        }
    }
    /// Bytes of the smallest possible binary record (lists empty).
    pub(super) fn min_binary_size(&self) -> usize {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => s.size(),
                Kind::List { count, .. } => count.size(),
            })
            .sum()
    }
    /// Bytes of every binary record, when it has no lists.
    pub(super) fn fixed_binary_size(&self) -> Option<usize> {
        self.properties
            .iter()
            .all(|p| matches!(p.kind, Kind::Scalar(_)))
            .then(|| self.min_binary_size())
    }
}

/// What the reader does with each property of the element being read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Role {
    Skip,
    Coord(usize),
    Corners,
}

/// The parsed header.
pub(super) struct Header {
    pub(super) encoding: Encoding,
    pub(super) elements: Vec<Element>,
    /// Byte offset of the first data byte.
    pub(super) data_start: usize,
    /// Line number of `end_header`.
    pub(super) end_line: u64,
}

/// Parses the header up to `end_header`.
pub(super) fn parse_header(bytes: &[u8]) -> Result<Header, ReadError> {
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
pub(super) fn roles(
    element: &Element,
    is_vertex: bool,
    is_face: bool,
) -> Result<Vec<Role>, ReadError> {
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
