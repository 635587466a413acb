//! Point evaluations on a face: which site is nearest, and the difference of two sites'
//! exact distances, read off the `ich` distance field's candidates.

use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use ich::{Candidate, DistanceField};

/// Reusable evaluator for points of one face (barycentric coordinates).
pub(crate) struct Eval<'a> {
    pub mesh: &'a Mesh,
    pub geometry: &'a IntrinsicGeometry,
    pub field: &'a DistanceField,
    buf: Vec<Candidate>,
    /// The two distances of the last `difference` / `difference_edge` call.
    last_pair: (f64, f64),
    /// The smallest distance of any site at the last evaluated point.
    last_min: f64,
}

/// Site distances and gradients at a point (for the branch point solve).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SiteValue {
    pub distance: f64,
    pub gradient: [f64; 2],
}

impl<'a> Eval<'a> {
    pub fn new(mesh: &'a Mesh, geometry: &'a IntrinsicGeometry, field: &'a DistanceField) -> Self {
        Eval {
            mesh,
            geometry,
            field,
            buf: Vec::new(),
            last_pair: (f64::NAN, f64::NAN),
            last_min: f64::NAN,
        }
    }

    fn fill(&mut self, face: FaceId, bary: [f64; 3]) {
        let p = SurfacePoint { face, bary };
        self.field
            .candidates(self.mesh, self.geometry, &p, &mut self.buf);
        self.last_min = self
            .buf
            .iter()
            .map(|c| c.distance)
            .fold(f64::INFINITY, f64::min);
    }

    /// Whether the last `difference` point is a true tie of the two sites as the nearest
    /// ones (both within `tol` of the smallest distance of any site there).
    pub fn last_is_tie(&self, tol: f64) -> bool {
        let (da, db) = self.last_pair;
        (da - self.last_min).abs() <= tol && (db - self.last_min).abs() <= tol
    }

    /// The nearest site at a point (ties to the smaller index); `u32::MAX` if none.
    pub fn label(&mut self, face: FaceId, bary: [f64; 3]) -> u32 {
        self.fill(face, bary);
        let mut best = (f64::INFINITY, u32::MAX);
        for c in &self.buf {
            if c.distance < best.0 {
                best = (c.distance, c.source as u32);
            }
        }
        best.1
    }

    /// The distance and gradient (face layout frame) of site `k` at a point, if the face
    /// holds a candidate for it.
    pub fn value(&mut self, face: FaceId, bary: [f64; 3], k: u32) -> Option<SiteValue> {
        self.fill(face, bary);
        self.buf
            .iter()
            .find(|c| c.source == k as usize)
            .map(|c| SiteValue {
                distance: c.distance,
                gradient: c.direction,
            })
    }

    /// `d_a − d_b` at a point, with `+∞`/`−∞` when only one of the two reaches it.
    pub fn difference(&mut self, face: FaceId, bary: [f64; 3], a: u32, b: u32) -> f64 {
        self.fill(face, bary);
        let mut da = f64::INFINITY;
        let mut db = f64::INFINITY;
        for c in &self.buf {
            if c.source == a as usize {
                da = c.distance;
            } else if c.source == b as usize {
                db = c.distance;
            }
        }
        self.last_pair = (da, db);
        if da.is_infinite() && db.is_infinite() {
            return f64::NAN;
        }
        if da.is_infinite() {
            return f64::INFINITY;
        }
        if db.is_infinite() {
            return f64::NEG_INFINITY;
        }
        da - db
    }

    /// The smallest distance of any site at a point.
    pub fn nearest_distance(&mut self, face: FaceId, bary: [f64; 3]) -> f64 {
        self.fill(face, bary);
        self.buf
            .iter()
            .map(|c| c.distance)
            .fold(f64::INFINITY, f64::min)
    }
}

impl Eval<'_> {
    /// The nearest site at parameter `t` of half-edge `h` (tail to tip), from the
    /// candidates of both faces along the edge.
    pub fn label_edge(
        &mut self,
        h: halfedge::HalfedgeId,
        twin: Option<halfedge::HalfedgeId>,
        t: f64,
    ) -> u32 {
        let mut best = (f64::INFINITY, u32::MAX);
        let mut scan = |ev: &mut Self, g: halfedge::HalfedgeId, s: f64| {
            let p = SurfacePoint::on_edge(g, s);
            ev.fill(p.face, p.bary);
            for c in &ev.buf {
                let k = c.source as u32;
                if c.distance < best.0 || (c.distance == best.0 && k < best.1) {
                    best = (c.distance, k);
                }
            }
        };
        scan(self, h, t);
        if let Some(g) = twin {
            scan(self, g, 1.0 - t);
        }
        best.1
    }

    /// `d_a − d_b` at parameter `t` of half-edge `h`, each the smaller over both faces
    /// along the edge (infinite when a site has no candidate there).
    pub fn difference_edge(
        &mut self,
        h: halfedge::HalfedgeId,
        twin: Option<halfedge::HalfedgeId>,
        t: f64,
        a: u32,
        b: u32,
    ) -> f64 {
        let (mut da, mut db) = (f64::INFINITY, f64::INFINITY);
        let mut lowest = f64::INFINITY;
        let mut scan = |ev: &mut Self, g: halfedge::HalfedgeId, s: f64| {
            let p = SurfacePoint::on_edge(g, s);
            ev.fill(p.face, p.bary);
            lowest = lowest.min(ev.last_min);
            for c in &ev.buf {
                if c.source == a as usize {
                    da = da.min(c.distance);
                } else if c.source == b as usize {
                    db = db.min(c.distance);
                }
            }
        };
        scan(self, h, t);
        if let Some(g) = twin {
            scan(self, g, 1.0 - t);
        }
        self.last_pair = (da, db);
        self.last_min = lowest;
        match (da.is_finite(), db.is_finite()) {
            (true, true) => da - db,
            (true, false) => f64::NEG_INFINITY,
            (false, true) => f64::INFINITY,
            (false, false) => f64::NAN,
        }
    }
}
