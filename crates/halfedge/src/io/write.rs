//! Atomic writers: OBJ, PLY (binary little endian, with colours and scalar properties) and
//! glTF/GLB (see `gltf`).

use super::Format;
use glam::DVec3;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Values of one named per-vertex or per-face property.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// Floating-point values (written as `double` in PLY).
    F64(Vec<f64>),
    /// Integer values (written as `int` in PLY), e.g. a cell label.
    I32(Vec<i32>),
}

impl Values {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::I32(v) => v.len(),
        }
    }
    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Optional per-vertex and per-face data written beside the geometry. Formats that cannot
/// hold an attribute skip it: OBJ keeps only vertex colours (as `v x y z r g b`); glTF keeps
/// colours and stores scalars as `_NAME` vertex attributes (face data by unwelding).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Attributes {
    /// One RGB colour per vertex.
    pub vertex_colors: Option<Vec<[u8; 3]>>,
    /// One RGB colour per face.
    pub face_colors: Option<Vec<[u8; 3]>>,
    /// Named per-vertex properties.
    pub vertex_values: Vec<(String, Values)>,
    /// Named per-face properties.
    pub face_values: Vec<(String, Values)>,
}

impl Attributes {
    fn check(&self, n_vertices: usize, n_faces: usize) -> Result<(), WriteError> {
        let bad = |what: &str, got: usize, want: usize| {
            Err(WriteError::BadAttribute {
                message: format!("{what} has {got} values for {want} elements"),
            })
        };
        if let Some(c) = &self.vertex_colors
            && c.len() != n_vertices
        {
            return bad("vertex colours", c.len(), n_vertices);
        }
        if let Some(c) = &self.face_colors
            && c.len() != n_faces
        {
            return bad("face colours", c.len(), n_faces);
        }
        for (name, v) in &self.vertex_values {
            if v.len() != n_vertices {
                return bad(&format!("vertex property `{name}`"), v.len(), n_vertices);
            }
        }
        for (name, v) in &self.face_values {
            if v.len() != n_faces {
                return bad(&format!("face property `{name}`"), v.len(), n_faces);
            }
        }
        for (name, _) in self.vertex_values.iter().chain(&self.face_values) {
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(WriteError::BadAttribute {
                    message: format!("property name `{name}` must be ASCII letters, digits or _"),
                });
            }
        }
        Ok(())
    }
}

/// Why a file could not be written. The target is left untouched in every case.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// Creating, writing or renaming failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The target file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The extension names no writable format.
    #[error("{path}: unknown output format (expected .obj, .ply, .gltf or .glb)")]
    UnknownFormat {
        /// The target file.
        path: PathBuf,
    },
    /// An attribute does not fit the mesh.
    #[error("bad attribute: {message}")]
    BadAttribute {
        /// What is wrong.
        message: String,
    },
}

/// Writes `path` atomically: `fill` writes into a temporary file in the same folder, which
/// is flushed, synced and renamed over `path` only if `fill` succeeds.
///
/// The temporary file is named `.icvt-NAME-PID-XXXXXX.tmp` (NAME the target's file name,
/// PID this process). A process killed while writing cannot remove its own; the next write
/// to the same target removes those whose process no longer runs (on Linux, where
/// `/proc/PID` tells; elsewhere they stay, recognisable by their name).
///
/// # Errors
/// [`WriteError::Io`]; on any error the temporary file is removed and `path` untouched.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let io_err = |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    remove_stale_temporaries(dir, &name);
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".icvt-{name}-{}-", std::process::id()))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(io_err)?;
    {
        let mut w = BufWriter::new(tmp.as_file());
        fill(&mut w).map_err(io_err)?;
        w.flush().map_err(io_err)?;
    }
    // The temporary file is created 0600; give the result the target's permissions, or
    // the usual 0644 for a new file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path)
            .map(|m| m.permissions().mode() & 0o7777)
            .unwrap_or(0o644);
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(mode))
            .map_err(io_err)?;
    }
    tmp.as_file().sync_all().map_err(io_err)?;
    tmp.persist(path).map_err(|e| io_err(e.error))?;
    Ok(())
}

/// Removes the temporary files that [`write_atomic`] left in `dir` for target `name` from
/// processes that no longer run (killed while writing). Best effort: errors are ignored.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    if !cfg!(target_os = "linux") {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".icvt-{name}-");
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(rest) = file
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .filter(|r| r.ends_with(".tmp"))
        else {
            continue;
        };
        let pid: String = rest.chars().take_while(char::is_ascii_digit).collect();
        let alive = pid.is_empty()
            || pid == std::process::id().to_string()
            || Path::new("/proc").join(&pid).exists();
        if !alive && rest[pid.len()..].starts_with('-') {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Writes a triangle mesh, choosing the format by extension (`.obj`, `.ply`, `.gltf`,
/// `.glb`), atomically.
///
/// # Errors
/// [`WriteError`]; the target is untouched on error.
pub fn write_path(
    path: impl AsRef<Path>,
    positions: &[DVec3],
    faces: &[[u32; 3]],
    attributes: &Attributes,
) -> Result<(), WriteError> {
    let path = path.as_ref();
    attributes.check(positions.len(), faces.len())?;
    if let Some(&v) = faces
        .iter()
        .flatten()
        .find(|&&v| v as usize >= positions.len())
    {
        return Err(WriteError::BadAttribute {
            message: format!("a face refers to vertex {v} of {}", positions.len()),
        });
    }
    let format = Format::from_path(path).ok_or_else(|| WriteError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    match format {
        Format::Obj => write_atomic(path, |w| write_obj(w, positions, faces, attributes)),
        Format::Ply => write_atomic(path, |w| write_ply(w, positions, faces, attributes)),
        Format::Gltf | Format::Glb => {
            let bytes =
                super::gltf::gltf_bytes(positions, faces, attributes, format == Format::Glb, path)?;
            write_atomic(path, |w| w.write_all(&bytes))
        }
        Format::Off | Format::Stl => Err(WriteError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}

fn write_obj(
    w: &mut dyn Write,
    positions: &[DVec3],
    faces: &[[u32; 3]],
    attributes: &Attributes,
) -> std::io::Result<()> {
    writeln!(w, "# written by icvt")?;
    for (i, p) in positions.iter().enumerate() {
        match &attributes.vertex_colors {
            Some(c) => {
                let [r, g, b] = c[i].map(|x| x as f64 / 255.0);
                writeln!(w, "v {} {} {} {r} {g} {b}", p.x, p.y, p.z)?
            }
            None => writeln!(w, "v {} {} {}", p.x, p.y, p.z)?,
        }
    }
    for f in faces {
        writeln!(w, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1)?;
    }
    Ok(())
}

fn write_ply(
    w: &mut dyn Write,
    positions: &[DVec3],
    faces: &[[u32; 3]],
    attributes: &Attributes,
) -> std::io::Result<()> {
    let ty = |v: &Values| match v {
        Values::F64(_) => "double",
        Values::I32(_) => "int",
    };
    writeln!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment written by icvt"
    )?;
    writeln!(w, "element vertex {}", positions.len())?;
    writeln!(w, "property double x\nproperty double y\nproperty double z")?;
    if attributes.vertex_colors.is_some() {
        writeln!(
            w,
            "property uchar red\nproperty uchar green\nproperty uchar blue"
        )?;
    }
    for (name, v) in &attributes.vertex_values {
        writeln!(w, "property {} {name}", ty(v))?;
    }
    writeln!(w, "element face {}", faces.len())?;
    writeln!(w, "property list uchar int vertex_indices")?;
    if attributes.face_colors.is_some() {
        writeln!(
            w,
            "property uchar red\nproperty uchar green\nproperty uchar blue"
        )?;
    }
    for (name, v) in &attributes.face_values {
        writeln!(w, "property {} {name}", ty(v))?;
    }
    writeln!(w, "end_header")?;
    let put = |w: &mut dyn Write, v: &Values, i: usize| match v {
        Values::F64(x) => w.write_all(&x[i].to_le_bytes()),
        Values::I32(x) => w.write_all(&x[i].to_le_bytes()),
    };
    for (i, p) in positions.iter().enumerate() {
        for c in p.to_array() {
            w.write_all(&c.to_le_bytes())?;
        }
        if let Some(c) = &attributes.vertex_colors {
            w.write_all(&c[i])?;
        }
        for (_, v) in &attributes.vertex_values {
            put(w, v, i)?;
        }
    }
    for (i, f) in faces.iter().enumerate() {
        w.write_all(&[3u8])?;
        for &v in f {
            w.write_all(&(v as i32).to_le_bytes())?;
        }
        if let Some(c) = &attributes.face_colors {
            w.write_all(&c[i])?;
        }
        for (_, v) in &attributes.face_values {
            put(w, v, i)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A temporary file of a dead process for the same target is removed by the next
    /// write; one of this (live) process, one for another target and one not named by
    /// `write_atomic` stay; the write leaves no temporary file of its own.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_write_removes_the_temporaries_that_killed_writers_left_for_its_target() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // Linux pids stay below 2^22: this one runs nowhere.
        let dead = d.join(".icvt-m.obj-999999999-Ab12Cd.tmp");
        let live = d.join(format!(".icvt-m.obj-{}-Ef34Gh.tmp", std::process::id()));
        let other = d.join(".icvt-n.obj-999999999-Ij56Kl.tmp");
        let unrelated = d.join(".icvt-m.obj-notapid.tmp");
        for p in [&dead, &live, &other, &unrelated] {
            std::fs::write(p, b"partial").unwrap();
        }
        write_atomic(&d.join("m.obj"), |w| w.write_all(b"v 0 0 0\n")).unwrap();
        assert!(!dead.exists());
        assert!(live.exists() && other.exists() && unrelated.exists());
        assert_eq!(std::fs::read(d.join("m.obj")).unwrap(), b"v 0 0 0\n");
        let left: Vec<_> = std::fs::read_dir(d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert_eq!(left.len(), 3, "{left:?}");
    }
}
