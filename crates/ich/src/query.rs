//! Exact point queries and geodesic paths from the kept windows.

use crate::NONE;
use crate::field::{DistanceField, Via};
use crate::window::{Window, to_frame};
use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Location, Mesh, SurfacePoint, VertexId};
use std::collections::BTreeMap;

/// The answer at one surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointQuery {
    /// Exact geodesic distance to the nearest source.
    pub distance: f64,
    /// Index of the nearest source.
    pub source: usize,
    /// Unit direction of the geodesic at the point, pointing away from the source (the
    /// distance gradient), in the frame of the point's face: corner 0 at the origin,
    /// corner 1 on the positive x axis, corner 2 at positive y. Zero at a source.
    pub direction: [f64; 2],
}

/// One source's shortest candidate distance at a point; see [`DistanceField::candidates`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// Index of the source.
    pub source: usize,
    /// Length of its shortest path to the point among the candidates.
    pub distance: f64,
    /// Unit direction of that path at the point (away from the source, the gradient of
    /// the source's distance), in the point's face layout frame.
    pub direction: [f64; 2],
    /// Where that path's last straight piece starts, in the face layout frame: the
    /// (unfolded) source, pseudo-source or corner it comes straight from, so that near the
    /// point the distance is `distance − |point − origin| + |y − origin|`.
    pub origin: [f64; 2],
}

/// One candidate path restricted to a mesh edge; see [`DistanceField::edge_paths`].
///
/// Along the half-edge, at arc length `t` from its tail, the path's length is
/// `sigma + sqrt((t − p)² + q²)` for `t` in `[lo, hi]` (where the path reaches the edge).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgePath {
    /// Index of the source.
    pub source: usize,
    /// Length of the path up to the point it comes straight from (a source: 0; a corner:
    /// its distance; a window: its pseudo-source's distance).
    pub sigma: f64,
    /// That point's position along the half-edge (from its tail).
    pub p: f64,
    /// That point's distance from the edge's line.
    pub q: f64,
    /// Start of the stretch of the edge the path reaches.
    pub lo: f64,
    /// End of that stretch.
    pub hi: f64,
}

impl EdgePath {
    /// The path's length at arc length `t` (inside `[lo, hi]`).
    #[inline]
    pub fn distance_at(&self, t: f64) -> f64 {
        let d = t - self.p;
        self.sigma + (d * d + self.q * self.q).sqrt()
    }
}

/// The candidate paths into one face, ready to be evaluated at many of its points; see
/// [`DistanceField::face_candidates`].
#[derive(Clone, Debug)]
pub struct FaceCandidates {
    face: FaceId,
    /// The face's layout (corners in the plane).
    layout: [[f64; 2]; 3],
    /// Per edge of the face: origin and unit x axis of its half-edge frame.
    frames: [([f64; 2], [f64; 2]); 3],
    /// Sources lying in the face: index and position in the layout.
    sources: Vec<(u32, [f64; 2])>,
    /// Per corner: its distance and nearest source.
    corners: [(f64, u32); 3],
    /// Kept windows lighting the face: the edge they enter through, the window, its
    /// unfolded source in the layout, and its interval widened by [`Window::sees`]'s slack.
    windows: Vec<(u8, Window, [f64; 2], [f64; 2])>,
}

impl FaceCandidates {
    /// The face these candidates enter.
    pub fn face(&self) -> FaceId {
        self.face
    }

    /// [`DistanceField::candidates`] at the point of barycentric coordinates `bary` in
    /// this face: per source its shortest candidate distance and direction, in source
    /// order, written to `out` (cleared first).
    pub fn candidates(&self, bary: [f64; 3], out: &mut Vec<Candidate>) {
        out.clear();
        let c = &self.layout;
        let x = point_in_layout(c, bary);
        // Keeps, per source, the first strictly shortest offer; `direction` holds the
        // path's last start point (`origin`) until the end.
        let mut offer = |d: f64, k: u32, from: [f64; 2]| {
            if k == NONE || !d.is_finite() {
                return;
            }
            match out.iter_mut().find(|e| e.source == k as usize) {
                Some(e) => {
                    if d < e.distance {
                        e.distance = d;
                        e.direction = from;
                        e.origin = from;
                    }
                }
                None => out.push(Candidate {
                    source: k as usize,
                    distance: d,
                    direction: from,
                    origin: from,
                }),
            }
        };
        for &(k, s) in &self.sources {
            offer(crate::window::norm2d(x[0] - s[0], x[1] - s[1]), k, s);
        }
        for (i, &(dv, k)) in self.corners.iter().enumerate() {
            offer(
                dv + crate::window::norm2d(x[0] - c[i][0], x[1] - c[i][1]),
                k,
                c[i],
            );
        }
        if !self.windows.is_empty() {
            // The point in each edge's frame.
            let xl: [[f64; 2]; 3] = std::array::from_fn(|i| {
                let (a, u) = self.frames[i];
                let r = [x[0] - a[0], x[1] - a[1]];
                [
                    r[0] * u[0] + r[1] * u[1],
                    (-r[0] * u[1] + r[1] * u[0]).max(0.0),
                ]
            });
            for (corner, w, s, [lo, hi]) in &self.windows {
                let p = xl[*corner as usize];
                if w.crosses_within(p[0], p[1], *lo, *hi) {
                    offer(w.distance_at(p[0], p[1]), w.source, *s);
                }
            }
        }
        out.sort_unstable_by_key(|e| e.source);
        for e in out.iter_mut() {
            let from = e.direction;
            e.direction = normalized([x[0] - from[0], x[1] - from[1]]);
        }
    }

    /// Per source, the least of its paths' distance functions into the face (the sources
    /// in it, the corners it is nearest to, its windows: `σ + |c − x|`, light cones ignored)
    /// at the point `x` at fraction `at` of the face's side from corner `side` to corner
    /// `side + 1`. By source, into `out` (cleared first).
    ///
    /// Each path's function is convex along the side, so its excess over any concave
    /// function there is smallest where that one peaks: compared at the peak of an upper
    /// bound of the nearest distance (a tent from the side's two ends), these values prove
    /// a source nearest nowhere on the side.
    pub fn side_values_at(&self, side: usize, at: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        let c = &self.layout;
        let (a, b) = (c[side % 3], c[(side + 1) % 3]);
        let x = [a[0] + at * (b[0] - a[0]), a[1] + at * (b[1] - a[1])];
        let mut offer = |k: u32, d: f64| {
            if k == NONE || !d.is_finite() {
                return;
            }
            match out.iter_mut().find(|e| e.0 == k as usize) {
                Some(e) => e.1 = e.1.min(d),
                None => out.push((k as usize, d)),
            }
        };
        let dist = |s: [f64; 2]| crate::window::norm2d(x[0] - s[0], x[1] - s[1]);
        for &(k, s) in &self.sources {
            offer(k, dist(s));
        }
        for (i, &(dv, k)) in self.corners.iter().enumerate() {
            offer(k, dv + dist(c[i]));
        }
        for (_, w, s, _) in &self.windows {
            offer(w.source, w.sigma + dist(*s));
        }
        out.sort_unstable_by_key(|e| e.0);
    }
}

/// The log map at one surface point; see [`DistanceField::log`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogQuery {
    /// Geodesic distance to the source.
    pub distance: f64,
    /// Index of the source.
    pub source: usize,
    /// Departure angle of the geodesic at the source, in the source's tangent frame.
    pub angle: f64,
}

impl LogQuery {
    /// The point as a tangent vector at the source: `distance · (cos angle, sin angle)`.
    pub fn vector(&self) -> [f64; 2] {
        let (s, c) = self.angle.sin_cos();
        [self.distance * c, self.distance * s]
    }
}

/// A geodesic from a surface point back to its nearest source.
#[derive(Clone, Debug, PartialEq)]
pub struct GeodesicPath {
    /// The points where the path crosses edges or passes vertices, from the query point
    /// (first) to the source (last). Consecutive points share a face.
    pub points: Vec<SurfacePoint>,
    /// Length of the path (equals the queried distance up to rounding).
    pub length: f64,
    /// Index of the source reached.
    pub source: usize,
}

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

/// One source's log map at many points of one face, with what every query reads of the
/// face computed once; see [`DistanceField::face_log`].
#[derive(Clone, Debug)]
pub struct FaceLog<'a> {
    field: &'a DistanceField,
    view: FaceView,
    source: u32,
}

impl FaceLog<'_> {
    /// The face.
    pub fn face(&self) -> FaceId {
        self.view.face
    }

    /// Moves the view to face `f` (same source), reusing its buffers: the same as a new
    /// [`DistanceField::face_log`] there. `false`, leaving the view as it was, for a face
    /// out of range.
    pub fn move_to(&mut self, mesh: &Mesh, geometry: &IntrinsicGeometry, f: FaceId) -> bool {
        if f.idx() >= mesh.n_faces() {
            return false;
        }
        self.field
            .face_view_into(mesh, geometry, f, Some(self.source), &mut self.view);
        true
    }

    /// [`DistanceField::log_from`] of this source at the point of barycentric coordinates
    /// `bary` of the face: the same answer, bit for bit.
    pub fn log(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        bary: [f64; 3],
    ) -> Option<LogQuery> {
        self.field
            .log_in_view(mesh, geometry, &self.view, bary, Some(self.source))
    }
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

    /// The shortest candidate distance of every source that reaches `p` through its face
    /// (its sources, corners and kept windows), in source order, appended to `out` after
    /// clearing it. The nearest source's entry is the exact distance; another source's
    /// entry is exact wherever that source is nearest or tied (on the bisectors), and an
    /// upper bound elsewhere (its windows there may have been pruned). This is what the
    /// Voronoi stage compares to find bisectors.
    pub fn candidates(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
        out: &mut Vec<Candidate>,
    ) {
        out.clear();
        if p.face.idx() >= mesh.n_faces() {
            return;
        }
        self.face_candidates(mesh, geometry, p.face)
            .candidates(p.bary, out);
    }

    /// The candidate paths into face `f` (sources in it, its corners, the kept windows
    /// lighting it), laid out once, so that [`FaceCandidates::candidates`] answers
    /// [`DistanceField::candidates`] at many points of the face without looking anything up
    /// again. It owns its data (it does not borrow the field), so callers can keep one per
    /// face they are working on.
    pub fn face_candidates(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        f: FaceId,
    ) -> FaceCandidates {
        let mut fc = FaceCandidates {
            face: f,
            layout: [[0.0; 2]; 3],
            frames: [([0.0; 2], [0.0; 2]); 3],
            sources: Vec::new(),
            corners: [(f64::INFINITY, NONE); 3],
            windows: Vec::new(),
        };
        self.face_candidates_into(mesh, geometry, f, &mut fc);
        fc
    }

    /// [`DistanceField::face_candidates`] written over `fc`, reusing its buffers (for a
    /// caller that moves from face to face).
    pub fn face_candidates_into(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        f: FaceId,
        fc: &mut FaceCandidates,
    ) {
        fc.face = f;
        fc.layout = [[0.0; 2]; 3];
        fc.frames = [([0.0; 2], [0.0; 2]); 3];
        fc.sources.clear();
        fc.corners = [(f64::INFINITY, NONE); 3];
        fc.windows.clear();
        if f.idx() >= mesh.n_faces() {
            return;
        }
        let c = geometry.face_layout(mesh, f);
        fc.layout = c;
        if let Some(ks) = self.face_sources.get(&f.0) {
            for &k in ks {
                if let Some(b) = bary_in_face(mesh, &self.sources[k as usize], f) {
                    fc.sources.push((k, point_in_layout(&c, b)));
                }
            }
        }
        for (i, v) in mesh.face_vertices(f).into_iter().enumerate() {
            fc.corners[i] = (self.dist(v.0), self.src(v.0));
        }
        if self.kept {
            fc.frames = edge_frames(&c);
            for &wi in self.windows_of(f) {
                let w = self.windows[wi as usize];
                let corner = HalfedgeId(w.he).corner();
                let s = unfolded_source(fc.frames[corner], &w);
                let slack = w.slack();
                fc.windows
                    .push((corner as u8, w, s, [w.b0 - slack, w.b1 + slack]));
            }
        }
    }

    /// Every candidate path of [`DistanceField::candidates`] at the points of half-edge
    /// `h`'s edge, from both faces along it, as functions of the arc length from `h`'s tail
    /// (`0..=length`): the sources lying in either face, the faces' corners and the kept
    /// windows lighting them, each with the stretch of the edge it reaches (a window's by
    /// the same light-cone test as [`FaceCandidates::candidates`], which is affine in the
    /// arc length along a line). The smallest of them at a point is the candidates' nearest
    /// distance there, to rounding; appended to `out` after clearing it.
    pub fn edge_paths(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        h: HalfedgeId,
        out: &mut Vec<EdgePath>,
    ) {
        out.clear();
        if h.face().idx() >= mesh.n_faces() {
            return;
        }
        let length = geometry.halfedge_length(mesh, h);
        for (g, flip) in std::iter::once((h, false)).chain(mesh.twin(h).map(|t| (t, true))) {
            let start = out.len();
            self.edge_paths_in_face(mesh, geometry, g, out);
            if flip {
                // Arc length along the twin runs from h's tip.
                for e in &mut out[start..] {
                    e.p = length - e.p;
                    (e.lo, e.hi) = (length - e.hi, length - e.lo);
                }
            }
        }
    }

    /// [`DistanceField::edge_paths`] from the one face of half-edge `g`, in `g`'s arc
    /// length.
    fn edge_paths_in_face(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        g: HalfedgeId,
        out: &mut Vec<EdgePath>,
    ) {
        let f = g.face();
        let i = g.corner();
        let c = geometry.face_layout(mesh, f);
        let length = geometry.halfedge_length(mesh, g);
        let a = c[i];
        let b = c[(i + 1) % 3];
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = crate::window::norm2d(d[0], d[1]);
        if !(len > 0.0) {
            return;
        }
        let u = [d[0] / len, d[1] / len];
        // A point of the layout in the edge's frame: along, and off the line.
        let local = |x: [f64; 2]| {
            let r = [x[0] - a[0], x[1] - a[1]];
            (r[0] * u[0] + r[1] * u[1], r[0] * u[1] - r[1] * u[0])
        };
        let whole = |k: u32, sigma: f64, x: [f64; 2], out: &mut Vec<EdgePath>| {
            if k == NONE || !sigma.is_finite() {
                return;
            }
            let (p, q) = local(x);
            out.push(EdgePath {
                source: k as usize,
                sigma,
                p,
                q,
                lo: 0.0,
                hi: length,
            });
        };
        if let Some(ks) = self.face_sources.get(&f.0) {
            for &k in ks {
                if let Some(bary) = bary_in_face(mesh, &self.sources[k as usize], f) {
                    whole(k, 0.0, point_in_layout(&c, bary), out);
                }
            }
        }
        for (j, v) in mesh.face_vertices(f).into_iter().enumerate() {
            whole(self.src(v.0), self.dist(v.0), c[j], out);
        }
        if !self.kept {
            return;
        }
        let frames = edge_frames(&c);
        for &wi in self.windows_of(f) {
            let w = &self.windows[wi as usize];
            if w.source == NONE || !w.sigma.is_finite() {
                continue;
            }
            let j = HalfedgeId(w.he).corner();
            let (o, uj) = frames[j];
            // The edge's point at arc length t in the window's frame, affine in t:
            // xl = x0 + x1·t, yl = y0 + y1·t (yl is clamped at 0 by the point test, which
            // only moves points of the face a rounding off its side).
            let r0 = [a[0] - o[0], a[1] - o[1]];
            let (x0, x1) = (r0[0] * uj[0] + r0[1] * uj[1], u[0] * uj[0] + u[1] * uj[1]);
            let (y0, y1) = (-r0[0] * uj[1] + r0[1] * uj[0], -u[0] * uj[1] + u[1] * uj[0]);
            // dy = yl − sy > 0; m = sx·dy − sy·(xl − sx) within [lo·dy, hi·dy].
            let slack = w.slack();
            let (wlo, whi) = (w.b0 - slack, w.b1 + slack);
            let dy = (y0 - w.sy, y1);
            let m = (w.sx * dy.0 - w.sy * (x0 - w.sx), w.sx * dy.1 - w.sy * x1);
            let mut lo = 0.0f64;
            let mut hi = length;
            let mut keep = |g0: f64, g1: f64, strict: bool| {
                // g0 + g1·t >= 0 (> 0 when strict).
                if g1 == 0.0 {
                    if g0 < 0.0 || (strict && g0 <= 0.0) || g0.is_nan() {
                        hi = f64::NEG_INFINITY;
                    }
                } else {
                    let t = -g0 / g1;
                    if g1 > 0.0 {
                        lo = lo.max(t);
                    } else {
                        hi = hi.min(t);
                    }
                }
            };
            keep(dy.0, dy.1, true);
            keep(m.0 - wlo * dy.0, m.1 - wlo * dy.1, false);
            keep(whi * dy.0 - m.0, whi * dy.1 - m.1, false);
            if !(lo <= hi) {
                continue;
            }
            let s = unfolded_source((o, uj), w);
            let (p, q) = local(s);
            out.push(EdgePath {
                source: w.source as usize,
                sigma: w.sigma,
                p,
                q,
                lo,
                hi,
            });
        }
    }

    /// Every source with a candidate path to some point of face `f` (its corners'
    /// nearest sources, the sources lying in it, and the sources of the kept windows
    /// lighting it), sorted and deduplicated into `out`. A face with a single entry lies
    /// entirely inside that source's Voronoi cell.
    pub fn face_candidate_sources(&self, mesh: &Mesh, f: FaceId, out: &mut Vec<usize>) {
        out.clear();
        if f.idx() >= mesh.n_faces() {
            return;
        }
        for v in mesh.face_vertices(f) {
            if self.src(v.0) != NONE {
                out.push(self.src(v.0) as usize);
            }
        }
        if let Some(ks) = self.face_sources.get(&f.0) {
            out.extend(ks.iter().map(|&k| k as usize));
        }
        if self.kept {
            out.extend(
                self.windows_of(f)
                    .iter()
                    .map(|&wi| self.windows[wi as usize].source as usize),
            );
        }
        out.sort_unstable();
        out.dedup();
    }

    /// The log map of the nearest source at `p`: distance, source and the departure angle
    /// of the geodesic at the source, in the source's tangent frame ([`halfedge::tangent`]),
    /// so that `distance · (cos angle, sin angle)` is `p`'s tangent vector at the source.
    /// Requires kept windows; `None` where unreachable. A geodesic through a pseudo-source
    /// vertex (saddle or boundary corner) gets that vertex's departure angle.
    pub fn log(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
    ) -> Option<LogQuery> {
        self.log_filtered(mesh, geometry, p, None)
    }

    /// [`DistanceField::log`] restricted to one source's paths: the log map of source
    /// `source` at `p`, exact wherever that source is nearest or tied.
    pub fn log_from(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
        source: usize,
    ) -> Option<LogQuery> {
        if source >= self.sources.len() {
            return None;
        }
        self.log_filtered(mesh, geometry, p, Some(source as u32))
    }

    /// Departure angle at its nearest source of the geodesic to vertex `v` (kept windows
    /// only; `None` at a source vertex or where unreached).
    pub fn vertex_angle(&self, v: VertexId) -> Option<f64> {
        if v.idx() >= self.n_vertices {
            return None;
        }
        Some(self.angles.vertex_at(v.0)).filter(|a| a.is_finite())
    }

    /// One source's paths (with `only`) into face `f`, for [`FaceLog::log`]; `None` without
    /// kept windows, for a face or source out of range.
    pub fn face_log(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        f: FaceId,
        source: usize,
    ) -> Option<FaceLog<'_>> {
        if !self.kept || f.idx() >= mesh.n_faces() || source >= self.sources.len() {
            return None;
        }
        let source = source as u32;
        Some(FaceLog {
            field: self,
            view: self.face_view(mesh, geometry, f, Some(source)),
            source,
        })
    }

    fn log_filtered(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
        only: Option<u32>,
    ) -> Option<LogQuery> {
        if !self.kept || p.face.idx() >= mesh.n_faces() {
            return None;
        }
        let view = self.face_view(mesh, geometry, p.face, only);
        self.log_in_view(mesh, geometry, &view, p.bary, only)
    }

    /// [`DistanceField::log_filtered`] at a point of the view's face.
    fn log_in_view(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        view: &FaceView,
        bary: [f64; 3],
        only: Option<u32>,
    ) -> Option<LogQuery> {
        let (distance, source, _, how, x, c) = self.best_in_view(view, bary, only)?;
        let f = view.face;
        let angle = match how {
            Best::Source(k) => {
                let s = &self.sources[k as usize];
                let b = bary_in_face(mesh, s, f)?;
                let sp = point_in_layout(&c, b);
                if distance == 0.0 {
                    0.0
                } else {
                    (x[1] - sp[1]).atan2(x[0] - sp[0])
                        + crate::angles::face_to_source(mesh, geometry, s, f)
                }
            }
            Best::Vertex(v) => {
                let vid = VertexId(v);
                let k = self.src(v) as usize;
                if self.dist(v) == 0.0 && self.sources[k].as_vertex(mesh) == Some(vid) {
                    // p is in a face around the source vertex: its direction there.
                    let i = mesh.face_vertices(f).iter().position(|&u| u == vid)?;
                    let h = f.halfedge(i);
                    let e = [c[(i + 1) % 3][0] - c[i][0], c[(i + 1) % 3][1] - c[i][1]];
                    let d = [x[0] - c[i][0], x[1] - c[i][1]];
                    let inside = (e[0] * d[1] - e[1] * d[0]).atan2(e[0] * d[0] + e[1] * d[1]);
                    if distance == 0.0 {
                        0.0
                    } else {
                        (geometry.corner_start(mesh, h) + inside.max(0.0))
                            * geometry.angle_scale(mesh, vid)
                    }
                } else {
                    self.angles.vertex_at(v)
                }
            }
            Best::Window(wi, _) => {
                let w = &self.windows[wi as usize];
                let i = HalfedgeId(w.he).corner();
                let xl = to_frame(x, c[i], c[(i + 1) % 3]);
                self.angles.window_angle_in(
                    mesh,
                    geometry,
                    &self.windows,
                    &self.sources,
                    wi,
                    [xl[0], xl[1].max(0.0)],
                )
            }
        };
        let angle = if angle.is_finite() { angle } else { 0.0 };
        Some(LogQuery {
            distance,
            source,
            angle,
        })
    }

    /// Distance, nearest source and geodesic direction at any surface point, exactly, from
    /// the windows kept on its face (requires [`crate::Options::keep_windows`]; without
    /// windows the answer is the upper bound through the face's vertices and sources).
    /// `None` where no source is reachable.
    pub fn query(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
    ) -> Option<PointQuery> {
        if p.face.idx() >= mesh.n_faces() {
            return None;
        }
        self.best_at(mesh, geometry, p)
            .map(|(distance, source, direction, _)| PointQuery {
                distance,
                source,
                direction,
            })
    }

    /// The geodesic from `p` back to its nearest source, as edge crossings and vertices
    /// (requires [`crate::Options::keep_windows`]). `None` where no source is reachable or
    /// windows were not kept.
    pub fn path(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
    ) -> Option<GeodesicPath> {
        if !self.kept || p.face.idx() >= mesh.n_faces() {
            return None;
        }
        let (_, mut source, _, how) = self.best_at(mesh, geometry, p)?;
        let mut points = vec![*p];
        let mut step = Some(how);
        let mut guard = self.windows.len() + 2 * mesh.n_vertices() + 8;
        while let Some(s) = step {
            guard = guard.checked_sub(1)?;
            step = match s {
                Best::Source(k) => {
                    points.push(self.sources[k as usize]);
                    source = k as usize;
                    None
                }
                Best::Vertex(v) => {
                    let pt = SurfacePoint::at_vertex(mesh, VertexId(v))?;
                    points.push(pt);
                    match self.via_of(v) {
                        Via::None => return None,
                        Via::Source(k) => {
                            if self.dist(v) > 0.0 {
                                points.push(self.sources[k as usize]);
                            }
                            source = k as usize;
                            None
                        }
                        Via::Vertex(u) => Some(Best::Vertex(u)),
                        Via::Window(wi) => {
                            let w = &self.windows[wi as usize];
                            let h = HalfedgeId(w.he);
                            let len = geometry.halfedge_length(mesh, h);
                            let at = if mesh.tail(h).0 == v {
                                [0.0, 0.0]
                            } else if mesh.tip(h).0 == v {
                                [len, 0.0]
                            } else {
                                let c = geometry.face_layout(mesh, h.face());
                                let i = h.corner();
                                to_frame(c[(i + 2) % 3], c[i], c[(i + 1) % 3])
                            };
                            let xc = w.sees(at[0], at[1].max(0.0)).unwrap_or(at[0]);
                            if at[1] == 0.0 {
                                // The vertex is an end of the window's own interval.
                                self.parent_step(
                                    mesh,
                                    geometry,
                                    wi,
                                    at[0],
                                    &mut points,
                                    &mut source,
                                )
                            } else {
                                Some(Best::Window(wi, xc))
                            }
                        }
                    }
                }
                Best::Window(wi, xc) => {
                    let w = &self.windows[wi as usize];
                    let h = HalfedgeId(w.he);
                    let len = geometry.halfedge_length(mesh, h);
                    let t = (xc / len).clamp(0.0, 1.0);
                    points.push(SurfacePoint::on_edge(h, t));
                    self.parent_step(mesh, geometry, wi, xc, &mut points, &mut source)
                }
            };
        }
        let mut length = 0.0;
        let positions = |q: &SurfacePoint, f: FaceId| -> Option<[f64; 2]> {
            let b = bary_in_face(mesh, q, f)?;
            Some(point_in_layout(&geometry.face_layout(mesh, f), b))
        };
        for pair in points.windows(2) {
            let f = common_face(mesh, &pair[0], &pair[1]).unwrap_or(pair[0].face);
            if let (Some(a), Some(b)) = (positions(&pair[0], f), positions(&pair[1], f)) {
                length += (a[0] - b[0]).hypot(a[1] - b[1]);
            }
        }
        Some(GeodesicPath {
            points,
            length,
            source,
        })
    }

    /// From the point at `x` on window `wi`'s edge, the next step back: into the parent
    /// window, the pseudo-source vertex, or the source (then pushed, and its index put in
    /// `source`).
    fn parent_step(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        wi: u32,
        x: f64,
        points: &mut Vec<SurfacePoint>,
        source: &mut usize,
    ) -> Option<Best> {
        let w = &self.windows[wi as usize];
        if w.parent == NONE {
            if w.pseudo != NONE {
                return Some(Best::Vertex(w.pseudo));
            }
            points.push(self.sources[w.source as usize]);
            *source = w.source as usize;
            return None;
        }
        let pw = &self.windows[w.parent as usize];
        let ph = HalfedgeId(pw.he);
        let len = geometry.halfedge_length(mesh, ph);
        let c = geometry.face_layout(mesh, ph.face());
        let i = ph.corner();
        let apex = to_frame(c[(i + 2) % 3], c[i], c[(i + 1) % 3]);
        let g = HalfedgeId(w.he);
        let lg = geometry.halfedge_length(mesh, g);
        let t = (x / lg).clamp(0.0, 1.0);
        // g is the twin of prev(ph) (edge A -> C) or of next(ph) (edge C -> B).
        let pos = if mesh.twin(ph.prev()) == Some(g) {
            [apex[0] * t, apex[1] * t]
        } else {
            [apex[0] + (len - apex[0]) * t, apex[1] * (1.0 - t)]
        };
        let xc = pw.sees(pos[0], pos[1].max(0.0)).unwrap_or(pos[0]);
        Some(Best::Window(w.parent, xc))
    }
}

fn common_face(mesh: &Mesh, a: &SurfacePoint, b: &SurfacePoint) -> Option<FaceId> {
    let faces_of = |p: &SurfacePoint| -> Vec<FaceId> {
        match p.location(mesh) {
            Location::Vertex(v) => mesh.vertex_faces(v).collect(),
            Location::Edge(h, _) => {
                let mut f = vec![h.face()];
                if let Some(t) = mesh.twin(h) {
                    f.push(t.face());
                }
                f
            }
            Location::Face(f, _) => vec![f],
        }
    };
    let fb = faces_of(b);
    faces_of(a).into_iter().find(|f| fb.contains(f))
}
