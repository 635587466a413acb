//! The buffers a glTF document's meshes use: the GLB `BIN` chunk, base64 `data:` URIs or
//! side files relative to the `.gltf` file, each cut to its `byteLength`.

use super::read::structural;
use crate::io::ReadError;
use gltf::json;
use json::mesh::Semantic;
use json::validation::Checked;
use std::borrow::Cow;
use std::io::Read;
use std::path::Path;

/// The buffers the meshes' accessors use (`None` for the others).
pub(super) fn load_buffers<'a>(
    root: &json::Root,
    base: Option<&Path>,
    bin: Option<&'a [u8]>,
    glb: bool,
) -> Result<Vec<Option<Cow<'a, [u8]>>>, ReadError> {
    let needed = needed_buffers(root);
    let mut out = Vec::with_capacity(root.buffers.len());
    for (i, (buffer, &needed)) in root.buffers.iter().zip(&needed).enumerate() {
        if !needed {
            out.push(None);
            continue;
        }
        let want = buffer.byte_length.0;
        let data = match buffer.uri.as_deref() {
            None => match bin {
                Some(b) if i == 0 => Cow::Borrowed(b),
                _ => {
                    return Err(structural(
                        glb,
                        format!("buffer {i} has no uri and is not the GLB binary chunk"),
                    ));
                }
            },
            Some(uri) => match uri.strip_prefix("data:") {
                Some(data) => Cow::Owned(data_uri(i, data, glb)?),
                None => Cow::Owned(side_file(i, uri, want, base, glb)?),
            },
        };
        out.push(Some(within_byte_length(i, data, want)?));
    }
    Ok(out)
}

/// Which buffers hold the views of the meshes' positions and indices (sparse parts
/// included).
fn needed_buffers(root: &json::Root) -> Vec<bool> {
    let mut needed = vec![false; root.buffers.len()];
    let mut need_view = |v: usize| {
        if let Some(view) = root.buffer_views.get(v)
            && let Some(n) = needed.get_mut(view.buffer.value())
        {
            *n = true;
        }
    };
    for primitive in root.meshes.iter().flat_map(|m| &m.primitives) {
        let used = primitive
            .attributes
            .get(&Checked::Valid(Semantic::Positions))
            .into_iter()
            .chain(primitive.indices.as_ref());
        for a in used.filter_map(|a| root.accessors.get(a.value())) {
            if let Some(v) = a.buffer_view {
                need_view(v.value());
            }
            if let Some(s) = &a.sparse {
                need_view(s.indices.buffer_view.value());
                need_view(s.values.buffer_view.value());
            }
        }
    }
    needed
}

/// The bytes of buffer `i`'s `data:` URI (`data` follows the scheme), which must be
/// base64.
fn data_uri(i: usize, data: &str, glb: bool) -> Result<Vec<u8>, ReadError> {
    let Some((_, payload)) = data.split_once(";base64,") else {
        return Err(ReadError::Unsupported {
            message: format!("buffer {i}: data URI without base64"),
        });
    };
    base64::decode(payload)
        .map_err(|e| structural(glb, format!("buffer {i}: invalid base64 data: {e}")))
}

/// The first `want` bytes of buffer `i`'s side file `uri` (relative, or `file:`), found
/// from the folder `base` of the `.gltf` file.
fn side_file(
    i: usize,
    uri: &str,
    want: u64,
    base: Option<&Path>,
    glb: bool,
) -> Result<Vec<u8>, ReadError> {
    let relative = if let Some(p) = uri.strip_prefix("file:") {
        p.strip_prefix("//").unwrap_or(p).to_string()
    } else if uri.split('/').next().is_some_and(|s| s.contains(':')) {
        return Err(ReadError::Unsupported {
            message: format!("buffer {i}: URI scheme of `{uri}`"),
        });
    } else {
        percent_decode(uri)
            .ok_or_else(|| structural(glb, format!("buffer {i}: invalid URI `{uri}`")))?
    };
    let Some(base) = base else {
        return Err(ReadError::Unsupported {
            message: format!("buffer {i} is in the side file `{uri}`; read the file by path"),
        });
    };
    read_side_file(&base.join(relative), want)
}

/// Buffer `i`'s bytes cut to its `byteLength` `want`, which they must reach: views must
/// lie within `byteLength`, any padding beyond it is dropped.
fn within_byte_length(
    i: usize,
    data: Cow<'_, [u8]>,
    want: u64,
) -> Result<Cow<'_, [u8]>, ReadError> {
    let want_usize = usize::try_from(want).unwrap_or(usize::MAX);
    if data.len() < want_usize {
        return Err(ReadError::truncated_at_byte(
            data.len() as u64,
            format!(
                "buffer {i} holds {} bytes, its byteLength is {want}",
                data.len()
            ),
        ));
    }
    Ok(match data {
        Cow::Borrowed(b) => Cow::Borrowed(b.get(..want_usize).unwrap_or(b)),
        Cow::Owned(mut v) => {
            v.truncate(want_usize);
            Cow::Owned(v)
        }
    })
}

/// Decodes `%XX` escapes of a relative URI.
fn percent_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while let Some(&c) = b.get(i) {
        let hex = |k: usize| b.get(k).and_then(|&h| (h as char).to_digit(16));
        match (c, hex(i + 1), hex(i + 2)) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            _ => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// Reads the first `want` bytes of a buffer file, which must be a regular file.
fn read_side_file(path: &Path, want: u64) -> Result<Vec<u8>, ReadError> {
    let io_err = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io_err)?;
    let meta = file.metadata().map_err(io_err)?;
    if !meta.is_file() {
        return Err(ReadError::Unsupported {
            message: format!("buffer `{}` is not a regular file", path.display()),
        });
    }
    if meta.len() < want {
        return Err(ReadError::truncated_at_byte(
            meta.len(),
            format!(
                "buffer file `{}` has {} bytes, its byteLength is {want}",
                path.display(),
                meta.len()
            ),
        ));
    }
    let mut data = Vec::with_capacity(usize::try_from(want).unwrap_or(0));
    file.take(want).read_to_end(&mut data).map_err(io_err)?;
    Ok(data)
}
