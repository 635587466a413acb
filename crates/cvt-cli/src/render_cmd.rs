//! `icvt render`: a picture of any mesh file, with its colours, a scalar or plain shading.

use crate::render::{self, SURFACE, Scene, TriPaint, ViewArgs};
use anyhow::{Context, bail, ensure};
use clap::Args;
use halfedge::io::read_path;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `icvt render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Mesh file (OBJ, OFF, PLY, STL, glTF/GLB); it need not be a valid manifold.
    pub mesh: PathBuf,
    /// The picture to write (PNG), atomically.
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
    /// Colour the surface by a scalar per vertex: a file of one number per line in vertex
    /// order (blank and `#` lines skipped; `inf`/`nan` drawn grey), or the CSV of
    /// `icvt geodesic --out` (`vertex,distance,source`: the second column is used).
    #[arg(long, value_name = "FILE")]
    pub scalar: Option<PathBuf>,
    /// Number of iso-lines of --scalar, evenly spaced inside its range (0 for none).
    #[arg(long, default_value_t = 10)]
    pub iso: usize,
    /// Draw every edge of the mesh over the surface.
    #[arg(long)]
    pub wireframe: bool,
    /// Ignore the colours stored in the file (PLY) and shade in plain grey.
    #[arg(long = "no-colors")]
    pub no_colors: bool,
    /// Camera and size.
    #[command(flatten)]
    pub view: ViewArgs,
}

/// Runs `icvt render`.
pub fn run(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    render::check_png(&args.out, "--out")?;
    let view = args.view.options()?;
    ensure!(
        args.iso <= 1000,
        "--iso {}: at most 1000 iso-lines",
        args.iso
    );
    let soup = read_path(&args.mesh).with_context(|| format!("reading {}", args.mesh.display()))?;
    let positions = soup.positions();
    let n = positions.len();
    let faces: Vec<[u32; 3]> = soup
        .faces
        .iter()
        .copied()
        .filter(|f| f.iter().all(|&v| (v as usize) < n))
        .collect();
    ensure!(
        !faces.is_empty(),
        "{}: no triangle to draw",
        args.mesh.display()
    );
    let mut what = "plain shading";
    let mut scene = if let Some(path) = &args.scalar {
        let values = read_scalar(path, n)?;
        let mut scene = render::scalar_scene(&positions, &faces, &values);
        scene.add_iso_lines(args.iso, 0.9);
        what = "scalar colour map";
        scene
    } else {
        let mut scene = Scene::surface(&positions, &faces, SURFACE);
        let colors = if args.no_colors || !is_ply(&args.mesh) {
            None
        } else {
            ply_colors(&args.mesh).ok()
        };
        if let Some(c) = colors
            && c.apply(&soup.faces, n, &mut scene)
        {
            what = "file colours";
        }
        scene
    };
    if args.wireframe {
        scene.add_wireframe(&positions, &faces, [40, 40, 40], 0.6);
    }
    render::preview(&args.out, &scene, &view)?;
    outln!(
        "wrote {} ({}x{}, {} views, {what})",
        args.out.display(),
        view.width,
        view.height,
        view.views
    );
    Ok(ExitCode::SUCCESS)
}

fn is_ply(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"))
}

/// Reads one scalar per vertex.
fn read_scalar(path: &Path, n_vertices: usize) -> anyhow::Result<Vec<f64>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--scalar {}: cannot read the file", path.display()))?;
    let mut values = Vec::with_capacity(n_vertices);
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let field = if t.contains(',') {
            t.split(',').nth(1).unwrap_or("").trim()
        } else {
            t
        };
        match field.parse::<f64>() {
            Ok(v) => values.push(v),
            Err(_) if first => {} // a header line
            Err(_) => bail!(
                "--scalar {}: line {}: `{field}` is not a number",
                path.display(),
                i + 1
            ),
        }
        first = false;
    }
    ensure!(
        values.len() == n_vertices,
        "--scalar {}: {} values for {} vertices",
        path.display(),
        values.len(),
        n_vertices
    );
    Ok(values)
}

/// Colours read from a PLY file.
#[derive(Debug, Default, PartialEq)]
struct PlyColors {
    vertex: Option<Vec<[u8; 3]>>,
    /// Per polygon (before triangulation), with its corner count.
    face: Option<Vec<([u8; 3], usize)>>,
}

impl PlyColors {
    /// Paints the scene's triangles (made from `soup_faces` in order, the faces with an
    /// index out of range left out) with the face colours, else the mean of their corners'
    /// vertex colours. Returns whether any colour was applied.
    fn apply(&self, soup_faces: &[[u32; 3]], n: usize, scene: &mut Scene) -> bool {
        let valid = |f: &[u32; 3]| f.iter().all(|&v| (v as usize) < n);
        if let Some(face) = &self.face {
            // Polygons are fan-triangulated in order: polygon k gives corners-2 triangles.
            let per_tri: Vec<[u8; 3]> = face
                .iter()
                .flat_map(|&(c, k)| std::iter::repeat_n(c, k.saturating_sub(2)))
                .collect();
            if per_tri.len() == soup_faces.len() {
                let mut tris = scene.triangles.iter_mut();
                for (f, c) in soup_faces.iter().zip(per_tri) {
                    if valid(f)
                        && let Some(t) = tris.next()
                    {
                        t.paint = TriPaint::Color(c);
                    }
                }
                return true;
            }
        }
        if let Some(vc) = &self.vertex
            && vc.len() == n
        {
            let mut tris = scene.triangles.iter_mut();
            for f in soup_faces.iter().filter(|f| valid(f)) {
                if let Some(t) = tris.next() {
                    let mean: [u8; 3] = std::array::from_fn(|k| {
                        let s: u32 = f.iter().map(|&v| u32::from(vc[v as usize][k])).sum();
                        ((s + 1) / 3) as u8
                    });
                    t.paint = TriPaint::Color(mean);
                }
            }
            return true;
        }
        false
    }
}

/// A PLY property: scalar type, or list count and item types.
#[derive(Clone, Debug)]
struct Property {
    name: String,
    ty: &'static str,
    list: Option<&'static str>,
}

fn ply_type(t: &str) -> Option<&'static str> {
    Some(match t {
        "char" | "int8" => "i8",
        "uchar" | "uint8" => "u8",
        "short" | "int16" => "i16",
        "ushort" | "uint16" => "u16",
        "int" | "int32" => "i32",
        "uint" | "uint32" => "u32",
        "float" | "float32" => "f32",
        "double" | "float64" => "f64",
        _ => return None,
    })
}

fn type_size(t: &str) -> usize {
    match t {
        "i8" | "u8" => 1,
        "i16" | "u16" => 2,
        "i32" | "u32" | "f32" => 4,
        _ => 8,
    }
}

/// A reader of one value at a time, ASCII or binary.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
    ascii: bool,
    big_endian: bool,
}

impl Cursor<'_> {
    fn value(&mut self, ty: &str) -> anyhow::Result<f64> {
        if self.ascii {
            while self.at < self.bytes.len() && self.bytes[self.at].is_ascii_whitespace() {
                self.at += 1;
            }
            let start = self.at;
            while self.at < self.bytes.len() && !self.bytes[self.at].is_ascii_whitespace() {
                self.at += 1;
            }
            let word = std::str::from_utf8(&self.bytes[start..self.at])?;
            return word
                .parse()
                .with_context(|| format!("`{word}` is not a number"));
        }
        let size = type_size(ty);
        let raw = self
            .bytes
            .get(self.at..self.at + size)
            .context("the file ends early")?;
        self.at += size;
        let mut b = [0u8; 8];
        b[..size].copy_from_slice(raw);
        if self.big_endian {
            b[..size].reverse();
        }
        Ok(match ty {
            "i8" => f64::from(b[0] as i8),
            "u8" => f64::from(b[0]),
            "i16" => f64::from(i16::from_le_bytes([b[0], b[1]])),
            "u16" => f64::from(u16::from_le_bytes([b[0], b[1]])),
            "i32" => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            "u32" => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            "f32" => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            _ => f64::from_le_bytes(b),
        })
    }
}

/// The `red`, `green`, `blue` properties of a PLY file's `vertex` and `face` elements
/// (integers 0–255, or floats 0–1), as `icvt` and most tools write them.
fn ply_colors(path: &Path) -> anyhow::Result<PlyColors> {
    let bytes = std::fs::read(path)?;
    let end = bytes
        .windows(10)
        .position(|w| w == b"end_header")
        .context("no end_header")?;
    let mut body = end + 10;
    while body < bytes.len() && bytes[body] != b'\n' {
        body += 1;
    }
    body += 1;
    let header = std::str::from_utf8(&bytes[..end])?;
    let mut format = "";
    let mut elements: Vec<(String, usize, Vec<Property>)> = Vec::new();
    for line in header.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["format", f, ..] => format = f,
            ["element", name, count] => elements.push((name.to_string(), count.parse()?, vec![])),
            ["property", "list", c, t, name] => {
                let e = elements.last_mut().context("property before element")?;
                e.2.push(Property {
                    name: name.to_string(),
                    ty: ply_type(t).context("unknown type")?,
                    list: Some(ply_type(c).context("unknown type")?),
                });
            }
            ["property", t, name] => {
                let e = elements.last_mut().context("property before element")?;
                e.2.push(Property {
                    name: name.to_string(),
                    ty: ply_type(t).context("unknown type")?,
                    list: None,
                });
            }
            _ => {}
        }
    }
    let mut cur = Cursor {
        bytes: &bytes,
        at: body.min(bytes.len()),
        ascii: format == "ascii",
        big_endian: format == "binary_big_endian",
    };
    let mut out = PlyColors::default();
    for (name, count, props) in &elements {
        let rgb: Vec<Option<usize>> = ["red", "green", "blue"]
            .iter()
            .map(|c| props.iter().position(|p| p.name == *c && p.list.is_none()))
            .collect();
        let has_rgb = rgb.iter().all(Option::is_some);
        let (mut colors, mut corners) = (Vec::new(), Vec::new());
        // Guard against absurd counts before allocating.
        ensure!(*count <= bytes.len(), "element count larger than the file");
        for _ in 0..*count {
            let mut c = [0u8; 3];
            let mut k_corners = 0;
            for (j, p) in props.iter().enumerate() {
                if let Some(ct) = p.list {
                    let k = cur.value(ct)?;
                    ensure!((0.0..=1e6).contains(&k), "bad list length");
                    k_corners = k as usize;
                    for _ in 0..k_corners {
                        cur.value(p.ty)?;
                    }
                } else {
                    let v = cur.value(p.ty)?;
                    if let Some(slot) = rgb.iter().position(|&r| r == Some(j)) {
                        let x = if p.ty.starts_with('f') { v * 255.0 } else { v };
                        c[slot] = x.round().clamp(0.0, 255.0) as u8;
                    }
                }
            }
            colors.push(c);
            corners.push(k_corners);
        }
        if has_rgb {
            match name.as_str() {
                "vertex" => out.vertex = Some(colors),
                "face" => out.face = Some(colors.into_iter().zip(corners).collect()),
                _ => {}
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ply_face_colours_written_by_icvt_are_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.ply");
        let p = [
            glam::DVec3::ZERO,
            glam::DVec3::X,
            glam::DVec3::Y,
            glam::DVec3::Z,
        ];
        let attributes = halfedge::io::Attributes {
            face_colors: Some(vec![[1, 2, 3], [250, 100, 0]]),
            vertex_colors: Some(vec![[9, 9, 9]; 4]),
            ..Default::default()
        };
        halfedge::io::write_path(&path, &p, &[[0, 1, 2], [0, 2, 3]], &attributes).unwrap();
        let c = ply_colors(&path).unwrap();
        assert_eq!(c.face, Some(vec![([1, 2, 3], 3), ([250, 100, 0], 3)]));
        assert_eq!(c.vertex, Some(vec![[9, 9, 9]; 4]));
    }

    #[test]
    fn ascii_ply_vertex_colours_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.ply");
        std::fs::write(
            &path,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
             property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
             element face 1\nproperty list uchar int vertex_indices\nend_header\n\
             0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n",
        )
        .unwrap();
        let c = ply_colors(&path).unwrap();
        assert_eq!(c.vertex, Some(vec![[255, 0, 0], [0, 255, 0], [0, 0, 255]]));
        assert_eq!(c.face, None);
    }
}
