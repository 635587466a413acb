//! Every source's candidate distance at points of a face, for the Voronoi stage:
//! [`DistanceField::candidates`], [`FaceCandidates`] and the sources with a candidate in
//! a face.

use super::{bary_in_face, edge_frames, normalized, point_in_layout, unfolded_source};
use crate::NONE;
use crate::field::DistanceField;
use crate::window::Window;
use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Mesh, SurfacePoint};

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
    /// Every source with a path into the face, sorted: the candidates' order.
    ids: Vec<u32>,
    /// The position in `ids` of each entry of `sources`, `corners` and `windows`, in that
    /// order ([`NONE`] for a corner without a source), so that a point's candidates take
    /// one pass over the paths, with no search.
    slots: Vec<u32>,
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
        // One entry per source, in source order; each keeps its first strictly shortest
        // offer. `direction` holds the path's last start point (`origin`) until the end.
        out.extend(self.ids.iter().map(|&k| Candidate {
            source: k as usize,
            distance: f64::INFINITY,
            direction: [0.0; 2],
            origin: [0.0; 2],
        }));
        let mut slots = self.slots.iter();
        let mut offer = |d: f64, slot: Option<&u32>, from: [f64; 2]| {
            let Some(&slot) = slot else { return };
            if slot == NONE || !d.is_finite() {
                return;
            }
            let e = &mut out[slot as usize];
            if d < e.distance {
                e.distance = d;
                e.direction = from;
                e.origin = from;
            }
        };
        for &(_, s) in &self.sources {
            offer(
                crate::window::norm2d(x[0] - s[0], x[1] - s[1]),
                slots.next(),
                s,
            );
        }
        for (i, &(dv, _)) in self.corners.iter().enumerate() {
            offer(
                dv + crate::window::norm2d(x[0] - c[i][0], x[1] - c[i][1]),
                slots.next(),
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
                let slot = slots.next();
                let p = xl[*corner as usize];
                if w.crosses_within(p[0], p[1], *lo, *hi) {
                    offer(w.distance_at(p[0], p[1]), slot, *s);
                }
            }
        }
        out.retain(|e| e.distance.is_finite());
        for e in out.iter_mut() {
            let from = e.direction;
            e.direction = normalized([x[0] - from[0], x[1] - from[1]]);
        }
    }

    /// Numbers the sources with a path into the face (`ids`, `slots`), after the paths
    /// were gathered.
    fn number_sources(&mut self) {
        self.ids.clear();
        self.ids.extend(self.sources.iter().map(|e| e.0));
        self.ids
            .extend(self.corners.iter().map(|e| e.1).filter(|&k| k != NONE));
        self.ids.extend(self.windows.iter().map(|w| w.1.source));
        self.ids.retain(|&k| k != NONE);
        self.ids.sort_unstable();
        self.ids.dedup();
        let ids = &self.ids;
        let slot = |k: u32| ids.binary_search(&k).map_or(NONE, |i| i as u32);
        self.slots.clear();
        self.slots.extend(self.sources.iter().map(|e| slot(e.0)));
        self.slots.extend(self.corners.iter().map(|e| slot(e.1)));
        self.slots
            .extend(self.windows.iter().map(|w| slot(w.1.source)));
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

impl DistanceField {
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
            ids: Vec::new(),
            slots: Vec::new(),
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
        fc.ids.clear();
        fc.slots.clear();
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
        fc.number_sources();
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
}
