//! Exact point queries, candidate paths, log maps and geodesic paths from the kept
//! windows; this file holds what they share: a face's view (its layout, sources, corners
//! and the windows lighting it) and the best candidate at a point.

mod candidates;
mod edge;
mod log;
mod path;

pub use candidates::{Candidate, FaceCandidates};
pub use edge::EdgePath;
pub use log::{FaceLog, LogQuery};
pub use path::{GeodesicPath, PointQuery};

use crate::NONE;
use crate::field::DistanceField;
use crate::window::Window;
use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Location, Mesh, SurfacePoint};
use std::collections::BTreeMap;

/// The sources lying inside each face or on its edges (vertex sources are answered through
/// the vertex distances).
pub(crate) fn face_sources(mesh: &Mesh, sources: &[SurfacePoint]) -> BTreeMap<u32, Vec<u32>> {
    let mut map: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for (k, s) in sources.iter().enumerate() {
        match s.location(mesh) {
            Location::Vertex(_) => {}
            Location::Edge(h, _) => {
                map.entry(h.face().0).or_default().push(k as u32);
                if let Some(t) = mesh.twin(h) {
                    map.entry(t.face().0).or_default().push(k as u32);
                }
            }
            Location::Face(f, _) => map.entry(f.0).or_default().push(k as u32),
        }
    }
    map
}

/// Barycentric coordinates of `s` as a point of face `f` (which must contain it).
pub(crate) fn bary_in_face(mesh: &Mesh, s: &SurfacePoint, f: FaceId) -> Option<[f64; 3]> {
    if s.face == f {
        return Some(s.bary);
    }
    let fv = mesh.face_vertices(f);
    let sv = mesh.face_vertices(s.face);
    let mut b = [0.0; 3];
    for (i, &v) in sv.iter().enumerate() {
        if s.bary[i] != 0.0 {
            let j = fv.iter().position(|&u| u == v)?;
            b[j] = s.bary[i];
        }
    }
    Some(b)
}

pub(crate) fn point_in_layout(c: &[[f64; 2]; 3], b: [f64; 3]) -> [f64; 2] {
    [
        b[0] * c[0][0] + b[1] * c[1][0] + b[2] * c[2][0],
        b[0] * c[0][1] + b[1] * c[1][1] + b[2] * c[2][1],
    ]
}

/// The frame of each of a face layout's three edges: origin (corner `i`) and unit x axis
/// (towards corner `i + 1`), the frames the kept windows are stored in.
fn edge_frames(c: &[[f64; 2]; 3]) -> [([f64; 2], [f64; 2]); 3] {
    std::array::from_fn(|i| {
        let (a, b) = (c[i], c[(i + 1) % 3]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = crate::window::norm2d(d[0], d[1]);
        (a, [d[0] / len, d[1] / len])
    })
}

/// A window's unfolded source in the face layout, from the frame of the edge it enters
/// through.
fn unfolded_source((a, u): ([f64; 2], [f64; 2]), w: &Window) -> [f64; 2] {
    [
        a[0] + w.sx * u[0] - w.sy * u[1],
        a[1] + w.sx * u[1] + w.sy * u[0],
    ]
}

fn normalized(d: [f64; 2]) -> [f64; 2] {
    let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if n > 0.0 {
        [d[0] / n, d[1] / n]
    } else {
        [0.0, 0.0]
    }
}

/// Distance, source, unit direction, winning candidate, the point in the face layout, and
/// that layout.
type BestAt = (f64, usize, [f64; 2], Best, [f64; 2], [[f64; 2]; 3]);

/// What the point queries read of one face for any of its points; see
/// [`DistanceField::face_view`].
#[derive(Clone, Debug)]
struct FaceView {
    face: FaceId,
    /// The face's layout (corners in the plane).
    layout: [[f64; 2]; 3],
    /// Sources lying in the face: index and position in the layout.
    sources: Vec<(u32, [f64; 2])>,
    /// Per corner: its distance, nearest source and vertex.
    corners: [(f64, u32, u32); 3],
    /// Per edge of the face: origin and unit x axis of its half-edge frame.
    frames: [([f64; 2], [f64; 2]); 3],
    /// Kept windows lighting the face: index, the corner of the edge they enter through,
    /// and their unfolded source in the layout.
    windows: Vec<(u32, u8, [f64; 2])>,
}

/// The winning candidate at a point.
#[derive(Clone, Copy, Debug)]
enum Best {
    Source(u32),
    Vertex(u32),
    Window(u32, f64),
}

impl DistanceField {
    /// What the point queries read of face `f` for any point of it: its layout, the
    /// sources lying in it, its corners, its edges' frames and the kept windows lighting
    /// it (only those of source `only`, with `only`), in the order in which they are
    /// offered ([`DistanceField::for_each_in_view`]).
    fn face_view(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        f: FaceId,
        only: Option<u32>,
    ) -> FaceView {
        let mut view = FaceView {
            face: f,
            layout: [[0.0; 2]; 3],
            sources: Vec::new(),
            corners: [(0.0, 0, 0); 3],
            frames: [([0.0; 2], [0.0; 2]); 3],
            windows: Vec::new(),
        };
        self.face_view_into(mesh, geometry, f, only, &mut view);
        view
    }

    /// [`DistanceField::face_view`] written over `view`, reusing its buffers.
    fn face_view_into(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        f: FaceId,
        only: Option<u32>,
        view: &mut FaceView,
    ) {
        let c = geometry.face_layout(mesh, f);
        view.face = f;
        view.layout = c;
        view.sources.clear();
        if let Some(ks) = self.face_sources.get(&f.0) {
            for &k in ks {
                if let Some(b) = bary_in_face(mesh, &self.sources[k as usize], f) {
                    view.sources.push((k, point_in_layout(&c, b)));
                }
            }
        }
        let vertices = mesh.face_vertices(f);
        view.corners = std::array::from_fn(|i| {
            let v = vertices[i].0;
            (self.dist(v), self.src(v), v)
        });
        view.frames = [([0.0; 2], [0.0; 2]); 3];
        view.windows.clear();
        if self.kept {
            view.frames = edge_frames(&c);
            for &wi in self.windows_of(f) {
                let w: &Window = &self.windows[wi as usize];
                if only.is_some_and(|o| o != w.source) {
                    // Another source's window: not even its light cone is needed.
                    continue;
                }
                let corner = HalfedgeId(w.he).corner();
                let s = unfolded_source(view.frames[corner], w);
                view.windows.push((wi, corner as u8, s));
            }
        }
    }

    /// Calls `offer(distance, source, from, how)` for every candidate path to the point of
    /// barycentric coordinates `bary` of the view's face: sources in the face, its corners,
    /// and the view's kept windows lighting it. `from` is where the last straight piece
    /// starts, in the face's layout; returns the point there.
    fn for_each_in_view(
        &self,
        view: &FaceView,
        bary: [f64; 3],
        mut offer: impl FnMut(f64, u32, [f64; 2], Best),
    ) -> [f64; 2] {
        let c = &view.layout;
        let x = point_in_layout(c, bary);
        for &(k, s) in &view.sources {
            offer(
                crate::window::norm2d(x[0] - s[0], x[1] - s[1]),
                k,
                s,
                Best::Source(k),
            );
        }
        for (i, &(dv, k, v)) in view.corners.iter().enumerate() {
            let d = dv + crate::window::norm2d(x[0] - c[i][0], x[1] - c[i][1]);
            offer(d, k, c[i], Best::Vertex(v));
        }
        if !view.windows.is_empty() {
            // The point in each edge's frame, once.
            let xl: [[f64; 2]; 3] = std::array::from_fn(|i| {
                let (a, u) = view.frames[i];
                let r = [x[0] - a[0], x[1] - a[1]];
                [r[0] * u[0] + r[1] * u[1], -r[0] * u[1] + r[1] * u[0]]
            });
            for &(wi, corner, s) in &view.windows {
                let w: &Window = &self.windows[wi as usize];
                let xl = xl[corner as usize];
                if let Some(xc) = w.sees(xl[0], xl[1].max(0.0)) {
                    let d = w.distance_at(xl[0], xl[1].max(0.0));
                    offer(d, w.source, s, Best::Window(wi, xc));
                }
            }
        }
        x
    }

    /// The best candidate at `p`, over all sources or only source `only`. Ties go to the
    /// smaller source index.
    fn best_at_filtered(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
        only: Option<u32>,
    ) -> Option<BestAt> {
        let view = self.face_view(mesh, geometry, p.face, only);
        self.best_in_view(&view, p.bary, only)
    }

    /// [`DistanceField::best_at_filtered`] at a point of the view's face.
    fn best_in_view(&self, view: &FaceView, bary: [f64; 3], only: Option<u32>) -> Option<BestAt> {
        let mut best: Option<(f64, usize, [f64; 2], Best)> = None;
        let x = self.for_each_in_view(view, bary, |d, k, from, how| {
            if k == NONE || !d.is_finite() || only.is_some_and(|o| o != k) {
                return;
            }
            let better = match best {
                None => true,
                Some((bd, bk, _, _)) => d < bd || (d == bd && (k as usize) < bk),
            };
            if better {
                best = Some((d, k as usize, from, how));
            }
        });
        let c = view.layout;
        best.map(|(d, k, from, how)| {
            let dir = normalized([x[0] - from[0], x[1] - from[1]]);
            (d, k, dir, how, x, c)
        })
    }

    fn best_at(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
    ) -> Option<(f64, usize, [f64; 2], Best)> {
        self.best_at_filtered(mesh, geometry, p, None)
            .map(|(d, k, dir, how, _, _)| (d, k, dir, how))
    }
}
