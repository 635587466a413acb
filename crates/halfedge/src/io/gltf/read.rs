//! Reading a glTF document into a [`TriangleSoup`]: the entry points, the required
//! extensions, and the scene walk (node transforms, primitives and their triangles).

use super::accessors::Accessors;
use super::buffers::load_buffers;
use super::glb::{json_error, split_container};
use crate::io::ReadError;
use crate::soup::{Provenance, TriangleSoup};
use glam::{DMat3, DMat4, DQuat, DVec3};
use gltf::json;
use json::accessor::Type;
use json::mesh::{Mode, Semantic};
use json::validation::Checked;
use std::path::Path;

/// Reads a `.gltf` or `.glb` file, loading side-file buffers relative to it.
pub(crate) fn read_gltf_path(path: &Path) -> Result<TriangleSoup, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let base = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    read_gltf(&bytes, Some(base))
}

/// Reads glTF JSON or GLB from memory; buffers must be embedded (GLB chunk or data URI).
pub(crate) fn read_gltf_bytes(bytes: &[u8]) -> Result<TriangleSoup, ReadError> {
    read_gltf(bytes, None)
}

/// Whether a required extension leaves the geometry readable by this reader.
fn extension_supported(name: &str) -> bool {
    name == "KHR_mesh_quantization"
        || name == "KHR_lights_punctual"
        || name.starts_with("KHR_materials_")
        || name.starts_with("KHR_texture_")
        || name.starts_with("EXT_texture_")
}

fn read_gltf(bytes: &[u8], base: Option<&Path>) -> Result<TriangleSoup, ReadError> {
    let container = split_container(bytes)?;
    let root: json::Root =
        json::deserialize::from_slice(container.json).map_err(|e| json_error(&e, &container))?;
    if let Some(ext) = root
        .extensions_required
        .iter()
        .find(|e| !extension_supported(e))
    {
        return Err(ReadError::Unsupported {
            message: format!("the glTF file requires extension {ext}"),
        });
    }
    let glb = container.glb_json_offset.is_some();
    let buffers = load_buffers(&root, base, container.bin, glb)?;
    let mut reader = Gather {
        data: Accessors {
            root: &root,
            buffers: &buffers,
            glb,
        },
        coords: Vec::new(),
        faces: Vec::new(),
        prov: Provenance {
            unit: "record",
            ..Provenance::default()
        },
        found_triangles: false,
        skipped: 0,
    };
    reader.walk()?;
    if !reader.found_triangles && reader.skipped > 0 {
        return Err(ReadError::Unsupported {
            message: format!(
                "the glTF file has no triangles, only {} point or line primitives",
                reader.skipped
            ),
        });
    }
    Ok(TriangleSoup {
        dim: 3,
        coords: reader.coords,
        faces: reader.faces,
        provenance: Some(reader.prov),
    })
}

/// A structural error: its position in the file is unknown (line 0 or byte 0).
pub(super) fn structural(glb: bool, message: impl Into<String>) -> ReadError {
    if glb {
        ReadError::parse_at_byte(0, message)
    } else {
        ReadError::parse(0, message)
    }
}

/// Gathers the triangles of the scene(s).
struct Gather<'r, 'b> {
    data: Accessors<'r, 'b>,
    coords: Vec<f64>,
    faces: Vec<[u32; 3]>,
    prov: Provenance,
    found_triangles: bool,
    skipped: usize,
}

impl Gather<'_, '_> {
    fn err(&self, message: impl Into<String>) -> ReadError {
        self.data.err(message)
    }

    /// Walks the scenes (see the module documentation for which), adding each mesh
    /// instance under its world transform.
    fn walk(&mut self) -> Result<(), ReadError> {
        let Some(scenes) = self.scene_roots()? else {
            for m in 0..self.data.root.meshes.len() {
                self.mesh(m, &DMat4::IDENTITY)?;
            }
            return Ok(());
        };
        for roots in scenes {
            self.walk_tree(&roots)?;
        }
        Ok(())
    }

    /// The root nodes of each scene to walk: the default scene's, or every scene's, or
    /// (without scenes) the nodes that are nobody's child; `None` when there are no nodes
    /// either.
    fn scene_roots(&self) -> Result<Option<Vec<Vec<usize>>>, ReadError> {
        let root = self.data.root;
        Ok(Some(if let Some(s) = root.scene {
            let scene = root
                .scenes
                .get(s.value())
                .ok_or_else(|| self.err(format!("the default scene {s} does not exist")))?;
            vec![scene.nodes.iter().map(|n| n.value()).collect()]
        } else if !root.scenes.is_empty() {
            root.scenes
                .iter()
                .map(|s| s.nodes.iter().map(|n| n.value()).collect())
                .collect()
        } else if !root.nodes.is_empty() {
            let mut is_child = vec![false; root.nodes.len()];
            for c in root.nodes.iter().flat_map(|n| n.children.iter().flatten()) {
                if let Some(slot) = is_child.get_mut(c.value()) {
                    *slot = true;
                }
            }
            vec![
                (0..root.nodes.len())
                    .filter(|&n| !is_child.get(n).copied().unwrap_or(true))
                    .collect(),
            ]
        } else {
            return Ok(None);
        }))
    }

    /// Walks the node trees under `roots` depth first, in order, composing transforms;
    /// a node reached twice is an error.
    fn walk_tree(&mut self, roots: &[usize]) -> Result<(), ReadError> {
        let root = self.data.root;
        let mut seen = vec![false; root.nodes.len()];
        let mut stack: Vec<(usize, DMat4)> =
            roots.iter().rev().map(|&n| (n, DMat4::IDENTITY)).collect();
        while let Some((n, parent)) = stack.pop() {
            let node = root
                .nodes
                .get(n)
                .ok_or_else(|| self.err(format!("node {n} does not exist")))?;
            if let Some(slot) = seen.get_mut(n) {
                if *slot {
                    return Err(self.err(format!(
                        "node {n} is reached twice: the node hierarchy is not a tree"
                    )));
                }
                *slot = true;
            }
            let world = parent * node_matrix(node);
            if let Some(m) = node.mesh {
                self.mesh(m.value(), &world)?;
            }
            for c in node.children.iter().flatten().rev() {
                stack.push((c.value(), world));
            }
        }
        Ok(())
    }

    /// Adds the triangle primitives of mesh `m` under the transform `world`, counting the
    /// others as skipped.
    fn mesh(&mut self, m: usize, world: &DMat4) -> Result<(), ReadError> {
        let root = self.data.root;
        let mesh = root
            .meshes
            .get(m)
            .ok_or_else(|| self.err(format!("mesh {m} does not exist")))?;
        let flip = DMat3::from_mat4(*world).determinant() < 0.0;
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let what = format!("mesh {m} primitive {p}");
            let Checked::Valid(mode) = primitive.mode else {
                return Err(self.err(format!("{what}: invalid mode")));
            };
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                self.skipped += 1;
                continue;
            }
            self.found_triangles = true;
            self.primitive(primitive, mode, world, flip, &what)?;
        }
        Ok(())
    }

    /// Adds one triangle primitive's vertices (transformed by `world`) and triangles
    /// (reversed when `flip`).
    fn primitive(
        &mut self,
        primitive: &json::mesh::Primitive,
        mode: Mode,
        world: &DMat4,
        flip: bool,
        what: &str,
    ) -> Result<(), ReadError> {
        let pos = primitive
            .attributes
            .get(&Checked::Valid(Semantic::Positions))
            .ok_or_else(|| self.err(format!("{what}: no POSITION attribute")))?;
        let (positions, _) =
            self.data
                .accessor(pos.value(), Type::Vec3, false, &format!("{what} POSITION"))?;
        let n = positions.len() / 3;
        let (Some(base), Some(n32)) = (
            u32::try_from(self.coords.len() / 3).ok(),
            u32::try_from(n).ok(),
        ) else {
            return Err(self.err("more than 2^32 vertices"));
        };
        if base.checked_add(n32).is_none() {
            return Err(self.err("more than 2^32 vertices"));
        }
        let indices: Vec<u32> = match primitive.indices {
            Some(i) => {
                let (values, _) = self.data.accessor(
                    i.value(),
                    Type::Scalar,
                    true,
                    &format!("{what} indices"),
                )?;
                // Integer components: exact, non-negative, below 2^32.
                values.into_iter().map(|x| x as u32).collect()
            }
            None => (0..n32).collect(),
        };
        let triangles = self.triangles(mode, &indices, what)?;
        for chunk in positions.chunks_exact(3) {
            if let [x, y, z] = *chunk {
                let q = world.transform_point3(DVec3::new(x, y, z));
                self.coords.extend_from_slice(&[q.x, q.y, q.z]);
            }
        }
        self.prov
            .vertex_lines
            .extend((1..=n).map(|i| u32::try_from(i).unwrap_or(u32::MAX)));
        for ([a, b, c], t) in triangles {
            let shifted = [a, b, c].map(|v| v.checked_add(base));
            let [Some(a), Some(b), Some(c)] = shifted else {
                return Err(self.err(format!("{what}: vertex index out of the 32-bit range")));
            };
            self.faces.push(if flip { [a, c, b] } else { [a, b, c] });
            self.prov
                .face_lines
                .push(u32::try_from(t + 1).unwrap_or(u32::MAX));
        }
        Ok(())
    }

    /// The triangles of a primitive of `mode` with these `indices`, each with its 0-based
    /// number in the primitive; degenerate strip and fan triangles are dropped.
    fn triangles(
        &self,
        mode: Mode,
        indices: &[u32],
        what: &str,
    ) -> Result<Vec<([u32; 3], usize)>, ReadError> {
        let mut triangles: Vec<([u32; 3], usize)> = Vec::new();
        match mode {
            Mode::Triangles => {
                if !indices.len().is_multiple_of(3) {
                    return Err(self.err(format!(
                        "{what}: {} indices, not a multiple of 3",
                        indices.len()
                    )));
                }
                for (t, c) in indices.chunks_exact(3).enumerate() {
                    if let [a, b, c] = *c {
                        triangles.push(([a, b, c], t));
                    }
                }
            }
            Mode::TriangleStrip => {
                for (t, w) in indices.windows(3).enumerate() {
                    if let [a, b, c] = *w {
                        let tri = if t % 2 == 0 { [a, b, c] } else { [a, c, b] };
                        triangles.push((tri, t));
                    }
                }
            }
            _ => {
                if let Some((&first, rest)) = indices.split_first() {
                    for (t, w) in rest.windows(2).enumerate() {
                        if let [b, c] = *w {
                            triangles.push(([b, c, first], t));
                        }
                    }
                }
            }
        }
        if mode != Mode::Triangles {
            triangles.retain(|([a, b, c], _)| a != b && b != c && a != c);
        }
        Ok(triangles)
    }
}

/// A node's local transform, in `f64`.
fn node_matrix(node: &json::Node) -> DMat4 {
    if let Some(m) = node.matrix {
        return DMat4::from_cols_array(&m.map(f64::from));
    }
    let t = node.translation.unwrap_or([0.0; 3]).map(f64::from);
    let s = node.scale.unwrap_or([1.0; 3]).map(f64::from);
    let [x, y, z, w] = node
        .rotation
        .map_or([0.0, 0.0, 0.0, 1.0], |q| q.0)
        .map(f64::from);
    let q = DQuat::from_xyzw(x, y, z, w);
    let q = if q.is_finite() && q.length() > 0.0 {
        q.normalize()
    } else {
        DQuat::IDENTITY
    };
    DMat4::from_scale_rotation_translation(DVec3::from(s), q, DVec3::from(t))
}
