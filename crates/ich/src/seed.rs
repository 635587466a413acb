//! Seeding: the first windows and vertex distances of each source (vertex, edge or face
//! point).

use halfedge::{FaceId, Location, SurfacePoint};

use crate::NONE;
use crate::field::Via;
use crate::run::Run;
use crate::solver::corner_distances;
use crate::window::{Window, to_frame_len};

impl Run<'_, '_> {
    /// Starts the propagation from source `k`.
    pub(crate) fn seed(&mut self, k: u32, p: &SurfacePoint) {
        let mesh = self.tables.mesh;
        match p.location(mesh) {
            Location::Vertex(v) => {
                if self.source[v.idx()] != NONE && self.distance[v.idx()] == 0.0 {
                    // Another source at the same vertex came first and wins the tie.
                    return;
                }
                if self.distance[v.idx()] == f64::INFINITY {
                    self.touched_v.push(v.0);
                }
                self.distance[v.idx()] = 0.0;
                self.source[v.idx()] = k;
                self.via[v.idx()] = Via::Source(k);
                self.emit_from_vertex(v.0, 0.0, k, NONE, None);
            }
            Location::Edge(h, t) => {
                let faces = [Some(h), mesh.twin(h)];
                for g in faces.into_iter().flatten() {
                    // Express the point in face(g); the twin runs the other way.
                    let q = SurfacePoint::on_edge(g, if g == h { t } else { 1.0 - t });
                    self.seed_in_face(k, g.face(), q.bary);
                }
            }
            Location::Face(f, bary) => self.seed_in_face(k, f, bary),
        }
    }

    /// Windows from a point of face `f` (inside it or on its boundary) onto its edges.
    fn seed_in_face(&mut self, k: u32, f: FaceId, bary: [f64; 3]) {
        let mesh = self.tables.mesh;
        let (corners, p) = self.tables.face_point(f, bary);
        for (v, d) in mesh
            .face_vertices(f)
            .into_iter()
            .zip(corner_distances(corners, p))
        {
            self.update_vertex(v.0, d, k, Via::Source(k), &Window::EMPTY);
        }
        for i in 0..3 {
            let h = f.halfedge(i);
            if bary[(i + 2) % 3] == 0.0 {
                // The point lies on this edge: no window crosses it.
                continue;
            }
            let Some(g) = mesh.twin(h) else { continue };
            let (a, b) = (corners[i], corners[(i + 1) % 3]);
            // In h's frame (tail a, tip b) the point is above; g's frame is flipped.
            let len = self.tables.len(h);
            let ph = to_frame_len(p, a, b, len);
            self.add_window(Window {
                he: g.0,
                b0: 0.0,
                b1: len,
                sx: len - ph[0],
                sy: (-ph[1]).min(0.0),
                sigma: 0.0,
                source: k,
                parent: NONE,
                pseudo: NONE,
            });
        }
    }
}
