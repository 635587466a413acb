//! What one picture shows ([`Scene`]): triangles with a flat colour or a scalar per corner,
//! line segments and markers, and the normals they are shaded and offset with.

use super::ISO_COLOR;
use glam::DVec3;

/// How a triangle is painted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TriPaint {
    /// One colour.
    Color([u8; 3]),
    /// A scalar per corner, shown through the colour map of [`Scene::scalar_range`].
    Scalar([f64; 3]),
}

/// A triangle of the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tri {
    /// Corners, counter-clockwise seen from the front.
    pub p: [DVec3; 3],
    /// Its paint.
    pub paint: TriPaint,
}

/// A line segment drawn over the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// End points.
    pub p: [DVec3; 2],
    /// Surface normal where it lies (zero when unknown): on a closed surface a segment
    /// whose normal faces away from the camera is not drawn.
    pub normal: DVec3,
    /// Colour.
    pub color: [u8; 3],
    /// Width in multiples of the base line width (1/400 of the smaller panel side).
    pub width: f32,
}

/// A round marker (a site, a source, an irregular vertex).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marker {
    /// Position.
    pub p: DVec3,
    /// Surface normal there (zero when unknown), culled like [`Segment::normal`].
    pub normal: DVec3,
    /// Fill colour.
    pub color: [u8; 3],
    /// Radius in multiples of the base line width.
    pub radius: f32,
}

/// Everything one picture shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// The surface.
    pub triangles: Vec<Tri>,
    /// Lines over it.
    pub segments: Vec<Segment>,
    /// Markers over it.
    pub markers: Vec<Marker>,
    /// Whether the surface is closed (back faces are then culled).
    pub closed: bool,
    /// Range of the colour map for [`TriPaint::Scalar`] triangles (min, max).
    pub scalar_range: Option<(f64, f64)>,
}

/// Face normal (not normalised: twice the area).
pub fn face_normal(p: &[DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0])
}

/// Whether every edge of the triangles is shared by exactly two of them (index triangles).
pub fn is_closed(faces: &[[u32; 3]]) -> bool {
    let mut count: std::collections::HashMap<(u32, u32), u32> = Default::default();
    for f in faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    !faces.is_empty() && count.values().all(|&c| c == 2)
}

/// Per-vertex normals (area-weighted face normals), zero for unused vertices.
pub fn vertex_normals(positions: &[DVec3], faces: &[[u32; 3]]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; positions.len()];
    for f in faces {
        let p = f.map(|v| positions[v as usize]);
        let fnrm = face_normal(&p);
        for &v in f {
            n[v as usize] += fnrm;
        }
    }
    n
}

impl Scene {
    /// A scene of a plain indexed surface, every triangle in `color` (faces with an index
    /// out of range are skipped). `closed` is found from the faces.
    pub fn surface(positions: &[DVec3], faces: &[[u32; 3]], color: [u8; 3]) -> Scene {
        let valid: Vec<[u32; 3]> = faces
            .iter()
            .copied()
            .filter(|f| f.iter().all(|&v| (v as usize) < positions.len()))
            .collect();
        Scene {
            triangles: valid
                .iter()
                .map(|f| Tri {
                    p: f.map(|v| positions[v as usize]),
                    paint: TriPaint::Color(color),
                })
                .collect(),
            closed: is_closed(&valid),
            ..Scene::default()
        }
    }

    /// Signed volume enclosed by the triangles, times six (negative when a closed surface
    /// faces inwards).
    pub(super) fn orientation(&self) -> f64 {
        let c = self.triangles.first().map_or(DVec3::ZERO, |t| t.p[0]);
        self.triangles
            .iter()
            .map(|t| (t.p[0] - c).dot((t.p[1] - c).cross(t.p[2] - c)))
            .filter(|v| v.is_finite())
            .sum()
    }

    /// Adds every edge of the indexed triangles once, as a wireframe.
    pub fn add_wireframe(
        &mut self,
        positions: &[DVec3],
        faces: &[[u32; 3]],
        color: [u8; 3],
        width: f32,
    ) {
        let mut edges: std::collections::BTreeMap<(u32, u32), DVec3> = Default::default();
        for f in faces {
            if f.iter().any(|&v| v as usize >= positions.len()) {
                continue;
            }
            let n = face_normal(&f.map(|v| positions[v as usize])).normalize_or_zero();
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += n;
            }
        }
        for ((a, b), n) in edges {
            self.segments.push(Segment {
                p: [positions[a as usize], positions[b as usize]],
                normal: n,
                color,
                width,
            });
        }
    }

    /// Sets the colour map's range to the finite values of the scalar triangles (when not
    /// set already) and adds `levels` iso-lines evenly spaced inside it.
    pub fn add_iso_lines(&mut self, levels: usize, width: f32) {
        let range = self.scalar_range.or_else(|| {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for t in &self.triangles {
                if let TriPaint::Scalar(s) = t.paint {
                    for x in s.into_iter().filter(|x| x.is_finite()) {
                        lo = lo.min(x);
                        hi = hi.max(x);
                    }
                }
            }
            (lo <= hi).then_some((lo, hi))
        });
        self.scalar_range = range;
        let Some((lo, hi)) = range else { return };
        if levels == 0 || !(hi > lo) {
            return;
        }
        let mut new = Vec::new();
        for t in &self.triangles {
            let TriPaint::Scalar(s) = t.paint else {
                continue;
            };
            if s.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let normal = face_normal(&t.p);
            for l in 1..=levels {
                let level = lo + (hi - lo) * l as f64 / (levels + 1) as f64;
                let mut cut = Vec::with_capacity(2);
                for k in 0..3 {
                    let (a, b) = (k, (k + 1) % 3);
                    let (sa, sb) = (s[a], s[b]);
                    if (sa < level) != (sb < level) {
                        let u = (level - sa) / (sb - sa);
                        cut.push(t.p[a].lerp(t.p[b], u));
                    }
                }
                if let [a, b] = cut[..] {
                    new.push(Segment {
                        p: [a, b],
                        normal,
                        color: ISO_COLOR,
                        width,
                    });
                }
            }
        }
        self.segments.extend(new);
    }
}

/// A scene of an indexed surface coloured by a scalar per vertex (infinite or NaN values
/// in grey); faces with an index out of range of `positions` or `values` are skipped.
pub fn scalar_scene(positions: &[DVec3], faces: &[[u32; 3]], values: &[f64]) -> Scene {
    let n = positions.len().min(values.len());
    let valid: Vec<[u32; 3]> = faces
        .iter()
        .copied()
        .filter(|f| f.iter().all(|&v| (v as usize) < n))
        .collect();
    Scene {
        triangles: valid
            .iter()
            .map(|f| Tri {
                p: f.map(|v| positions[v as usize]),
                paint: TriPaint::Scalar(f.map(|v| values[v as usize])),
            })
            .collect(),
        closed: is_closed(&valid),
        ..Scene::default()
    }
}
