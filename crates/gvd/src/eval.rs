//! Point evaluations on a face: which site is nearest, and the difference of two sites'
//! exact distances, read off the `ich` distance field's candidates.

use crate::face::PairModel;
use halfedge::{FaceId, IntrinsicGeometry, Mesh};
use ich::{Candidate, DistanceField, FaceCandidates};

/// Reusable evaluator for points of one face (barycentric coordinates).
pub(crate) struct Eval<'a> {
    pub mesh: &'a Mesh,
    pub geometry: &'a IntrinsicGeometry,
    pub field: &'a DistanceField,
    buf: Vec<Candidate>,
    /// The candidate paths of the two faces evaluated last (most recent first): points
    /// come face by face, and along an edge from both of its faces.
    cache: [Option<FaceCandidates>; 2],
    /// The two distances of the last `difference` / `difference_edge` call.
    last_pair: (f64, f64),
    /// The smallest distance of any site at the last evaluated point.
    last_min: f64,
    /// Scratch for [`Eval::edge_in_one_cell`].
    bounds: Vec<(usize, f64)>,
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
            cache: [None, None],
            last_pair: (f64::NAN, f64::NAN),
            last_min: f64::NAN,
            bounds: Vec::new(),
        }
    }

    /// Brings face `face`'s candidates to the front of the cache; `false` for a face out
    /// of range.
    fn cache_face(&mut self, face: FaceId) -> bool {
        let cached = |c: &Option<FaceCandidates>| c.as_ref().is_some_and(|c| c.face() == face);
        if !cached(&self.cache[0]) {
            if cached(&self.cache[1]) {
                self.cache.swap(0, 1);
            } else if face.idx() < self.mesh.n_faces() {
                match &mut self.cache[1] {
                    Some(c) => self
                        .field
                        .face_candidates_into(self.mesh, self.geometry, face, c),
                    slot => {
                        *slot = Some(self.field.face_candidates(self.mesh, self.geometry, face))
                    }
                }
                self.cache.swap(0, 1);
            } else {
                return false;
            }
        }
        true
    }

    fn fill(&mut self, face: FaceId, bary: [f64; 3]) {
        if !self.cache_face(face) {
            self.buf.clear();
            self.last_min = f64::INFINITY;
            return;
        }
        if let Some(c) = &self.cache[0] {
            c.candidates(bary, &mut self.buf);
        }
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

    /// The two distances of the last `difference` call (`+∞` for a site without a
    /// candidate there).
    pub fn last_pair_distances(&self) -> (f64, f64) {
        self.last_pair
    }

    /// The unit tangent of the `a | b` bisector at the last evaluated point (normal to the
    /// difference of the two sites' distance gradients), if both reach it and their
    /// gradients differ.
    pub fn last_tangent(&self, a: u32, b: u32) -> Option<[f64; 2]> {
        let ga = self.buf.iter().find(|c| c.source == a as usize)?.direction;
        let gb = self.buf.iter().find(|c| c.source == b as usize)?.direction;
        let n = [ga[0] - gb[0], ga[1] - gb[1]];
        let len = n[0].hypot(n[1]);
        (len > 0.0).then(|| [-n[1] / len, n[0] / len])
    }

    /// Sites `a` and `b`'s winning paths at the last evaluated point `x` (in the face
    /// layout) as a [`PairModel`], if both reach it.
    pub fn last_pair_model(&self, a: u32, b: u32, x: [f64; 2]) -> Option<PairModel> {
        let path = |k: u32| {
            let c = self.buf.iter().find(|c| c.source == k as usize)?;
            let o = c.origin;
            let (dx, dy) = (x[0] - o[0], x[1] - o[1]);
            let sigma = c.distance - (dx * dx + dy * dy).sqrt();
            Some((o, sigma))
        };
        Some(PairModel {
            a: path(a)?,
            b: path(b)?,
        })
    }

    /// The nearest site at a point (ties to the smaller index); `u32::MAX` if none.
    pub fn label(&mut self, face: FaceId, bary: [f64; 3]) -> u32 {
        self.fill(face, bary);
        nearest(self.buf.iter().map(|c| (c.source as u32, c.distance)))
    }

    /// The candidates of three sites at the last evaluated point.
    fn three(&self, k: [u32; 3]) -> [Option<SiteValue>; 3] {
        let mut out = [None; 3];
        for c in &self.buf {
            for (o, &s) in out.iter_mut().zip(&k) {
                if c.source == s as usize {
                    *o = Some(SiteValue {
                        distance: c.distance,
                        gradient: c.direction,
                    });
                }
            }
        }
        out
    }

    /// The distances and gradients of three sites at a point (one candidate evaluation),
    /// if the face holds a candidate for each.
    pub fn values(&mut self, face: FaceId, bary: [f64; 3], k: [u32; 3]) -> Option<[SiteValue; 3]> {
        self.fill(face, bary);
        let [a, b, c] = self.three(k);
        Some([a?, b?, c?])
    }

    /// One site's candidate distance and gradient at a point, if the face holds one, with
    /// the smallest distance of any site there.
    pub fn site(&mut self, face: FaceId, bary: [f64; 3], k: u32) -> Option<(SiteValue, f64)> {
        self.fill(face, bary);
        let c = self.buf.iter().find(|c| c.source == k as usize)?;
        Some((
            SiteValue {
                distance: c.distance,
                gradient: c.direction,
            },
            self.last_min,
        ))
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

    /// The smallest distance of any site at the last evaluated point.
    pub fn last_nearest(&self) -> f64 {
        self.last_min
    }
}

impl Eval<'_> {
    /// Every site's smallest candidate distance at a point of the face, by site, into
    /// `out`; returns the nearest site (ties to the smaller index), `u32::MAX` if none.
    pub fn sites(&mut self, face: FaceId, bary: [f64; 3], out: &mut Vec<(u32, f64)>) -> u32 {
        self.fill(face, bary);
        out.clear();
        out.extend(self.buf.iter().map(|c| (c.source as u32, c.distance)));
        nearest(out.iter().copied())
    }

    /// Every site's smallest candidate distance at parameter `t` of half-edge `h`, over
    /// both faces along the edge, by site, into `out`; returns the nearest site as
    /// [`Eval::label_edge`] does.
    #[cfg(test)]
    pub fn sites_edge(
        &mut self,
        h: halfedge::HalfedgeId,
        twin: Option<halfedge::HalfedgeId>,
        t: f64,
        out: &mut Vec<(u32, f64)>,
    ) -> u32 {
        out.clear();
        for (g, s) in std::iter::once((h, t)).chain(twin.map(|g| (g, 1.0 - t))) {
            let p = halfedge::SurfacePoint::on_edge(g, s);
            self.fill(p.face, p.bary);
            for c in &self.buf {
                let k = c.source as u32;
                match out.binary_search_by_key(&k, |e| e.0) {
                    Ok(i) => out[i].1 = out[i].1.min(c.distance),
                    Err(i) => out.insert(i, (k, c.distance)),
                }
            }
        }
        nearest(out.iter().copied())
    }

    /// The nearest site at parameter `t` of half-edge `h` (tail to tip), from the
    /// candidates of both faces along the edge.
    #[cfg(test)]
    pub fn label_edge(
        &mut self,
        h: halfedge::HalfedgeId,
        twin: Option<halfedge::HalfedgeId>,
        t: f64,
    ) -> u32 {
        let mut best = (f64::INFINITY, u32::MAX);
        let mut scan = |ev: &mut Self, g: halfedge::HalfedgeId, s: f64| {
            let p = halfedge::SurfacePoint::on_edge(g, s);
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
    #[cfg(test)]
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
            let p = halfedge::SurfacePoint::on_edge(g, s);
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

    /// Whether site `l`, nearest at both ends of half-edge `h`'s edge, is provably the
    /// strictly nearest by the candidates all along it ([`Eval::label_edge`] is `l`
    /// everywhere): the candidate distance of `l` is at most the tent `min(d_tail + t,
    /// d_tip + length − t)` there (its paths through the two ends), and every other site's
    /// paths exceed it by more than `margin`. A path's distance `σ + |c − x(t)|` is convex
    /// in `t` and the tent concave, so their difference is smallest where the tent peaks:
    /// one value per path there ([`FaceCandidates::side_values_at`], in both faces, light
    /// cones ignored) decides.
    pub fn edge_in_one_cell(
        &mut self,
        h: halfedge::HalfedgeId,
        twin: Option<halfedge::HalfedgeId>,
        l: u32,
        margin: f64,
    ) -> bool {
        let (u, v) = (self.mesh.tail(h), self.mesh.tip(h));
        if self.field.nearest_source(u) != Some(l as usize)
            || self.field.nearest_source(v) != Some(l as usize)
        {
            return false;
        }
        let length = self.geometry.halfedge_length(self.mesh, h);
        let (du, dv) = (self.field.distance(u), self.field.distance(v));
        let upper = 0.5 * (du + dv + length);
        if !(upper.is_finite() && length > 0.0) {
            return false;
        }
        // The tent's peak, as a fraction of the edge from its tail.
        let peak = (0.5 * (dv + length - du) / length).clamp(0.0, 1.0);
        let mut bounds = std::mem::take(&mut self.bounds);
        let mut clear = true;
        for g in std::iter::once(h).chain(twin) {
            if !self.cache_face(g.face()) {
                clear = false;
                break;
            }
            if let Some(c) = &self.cache[0] {
                let at = if g == h { peak } else { 1.0 - peak };
                c.side_values_at(g.corner(), at, &mut bounds);
            }
            if bounds
                .iter()
                .any(|&(k, b)| k != l as usize && !(b > upper + margin))
            {
                clear = false;
                break;
            }
        }
        self.bounds = bounds;
        clear
    }
}

/// The nearest site of a by-site distance list in site order (ties to the smaller index).
fn nearest(sites: impl IntoIterator<Item = (u32, f64)>) -> u32 {
    let mut best = (f64::INFINITY, u32::MAX);
    for (k, d) in sites {
        if d < best.0 {
            best = (d, k);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::SurfacePoint;
    use halfedge::{EdgeId, FaceId};
    use ich::DistanceField;

    /// The kept field of sites inside every `step`-th face of a fixture.
    fn fixture_field(name: &str, step: usize) -> (Mesh, IntrinsicGeometry, DistanceField) {
        let path = format!("{}/../../fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
        let (mesh, geometry) = halfedge::io::read_path(path).unwrap().to_mesh().unwrap();
        let sites: Vec<SurfacePoint> = (0..mesh.n_faces())
            .step_by(step)
            .map(|f| SurfacePoint::new(&mesh, FaceId(f as u32), [0.2, 0.3, 0.5]).unwrap())
            .collect();
        let options = ich::Options {
            keep_windows: true,
            ..ich::Options::default()
        };
        let field = ich::GeodesicSolver::new(&mesh, &geometry)
            .solve(&sites, &options)
            .unwrap();
        (mesh, geometry, field)
    }

    /// The bisector points of every edge from the lower envelope of its candidate paths
    /// (`edge::switches` on `edge_paths`) against the candidates themselves at 400 points
    /// along it: the envelope's least path is the candidates' nearest distance (to 1e-13
    /// mean edges), the nearest site between two bisector points is the envelope's, and
    /// at each bisector point its two sites tie as the nearest (to 1e-10 mean edges); on
    /// the torus, the icosphere and the jittered flat grid, every edge.
    #[test]
    fn edge_switches_from_the_paths_agree_with_the_candidates_all_along_every_edge() {
        for (name, step) in [
            ("torus.obj", 11),
            ("icosphere.obj", 7),
            ("flat_grid_jittered.obj", 5),
        ] {
            let (mesh, geometry, field) = fixture_field(name, step);
            let mut ev = Eval::new(&mesh, &geometry, &field);
            let unit = geometry.mean_edge_length();
            let (mut paths, mut out, mut buf) = (Vec::new(), Vec::new(), Vec::new());
            let mut scratch = crate::edge::Scratch::default();
            let mut total = 0;
            for e in 0..mesh.n_edges() {
                let h = mesh.edge_halfedge(EdgeId(e as u32));
                let twin = mesh.twin(h);
                let length = geometry.halfedge_length(&mesh, h);
                field.edge_paths(&mesh, &geometry, h, &mut paths);
                let label = |v: halfedge::VertexId| {
                    field
                        .nearest_source(v)
                        .map_or(crate::UNREACHED, |k| k as u32)
                };
                crate::edge::switches(
                    &paths,
                    length,
                    [label(mesh.tail(h)), label(mesh.tip(h))],
                    1e-10 * unit,
                    crate::UNREACHED,
                    &mut scratch,
                    &mut out,
                );
                total += out.len();
                for &(s, before, after) in &out {
                    let g = ev.difference_edge(h, twin, s, before, after);
                    assert!(
                        g.abs() <= 1e-10 * unit && ev.last_is_tie(1e-10 * unit),
                        "{name} edge {e}: {before} | {after} at {s}: gap {g}"
                    );
                }
                for i in 0..=400 {
                    let t = i as f64 / 400.0;
                    let label = ev.sites_edge(h, twin, t, &mut buf);
                    let nearest = buf.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
                    let envelope = paths
                        .iter()
                        .filter(|p| p.lo <= t * length && p.hi >= t * length)
                        .map(|p| p.distance_at(t * length))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        (envelope - nearest).abs() <= 1e-13 * unit,
                        "{name} edge {e} at {t}: paths {envelope}, candidates {nearest}"
                    );
                    if out.iter().any(|w| (w.0 - t).abs() < 1e-9) {
                        continue;
                    }
                    let expected = out
                        .iter()
                        .find(|w| w.0 > t)
                        .map(|w| w.1)
                        .or(out.last().map(|w| w.2));
                    if let Some(l) = expected {
                        assert_eq!(label, l, "{name} edge {e} at {t}: {out:?}");
                    }
                }
            }
            assert!(total > 0, "{name}: no bisector point on any edge");
        }
    }

    /// Every edge that `edge_in_one_cell` claims carries the label asked at 400 points
    /// along it, and the claim is made for some of the edges whose ends share a label but
    /// not all (on the torus fixture with
    /// sites inside every 11th face; every edge is asked with its tail's label).
    #[test]
    fn edges_claimed_inside_one_cell_have_one_label_all_along() {
        let (mesh, geometry, field) = fixture_field("torus.obj", 11);
        let mut ev = Eval::new(&mesh, &geometry, &field);
        let margin = 1e-9 * geometry.mean_edge_length();
        let (mut claimed, mut same_label) = (0, 0);
        for e in 0..mesh.n_edges() {
            let h = mesh.edge_halfedge(EdgeId(e as u32));
            let twin = mesh.twin(h);
            let Some(l) = field.nearest_source(mesh.tail(h)) else {
                continue;
            };
            same_label += usize::from(field.nearest_source(mesh.tip(h)) == Some(l));
            if !ev.edge_in_one_cell(h, twin, l as u32, margin) {
                continue;
            }
            claimed += 1;
            for i in 0..=400 {
                let t = i as f64 / 400.0;
                assert_eq!(ev.label_edge(h, twin, t), l as u32, "edge {e} at {t}");
            }
        }
        assert!(
            claimed > 0 && claimed < same_label,
            "{claimed} of {same_label}"
        );
    }
}
