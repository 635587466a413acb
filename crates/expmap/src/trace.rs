//! The discrete exponential map: trace a straightest geodesic from a surface point.
//!
//! The trace is a straight line in the planar layout of the current face
//! ([`IntrinsicGeometry::face_layout`]). Where it leaves the face through an edge, the
//! neighbouring face is unfolded across that edge (its own layout, rotated so the shared
//! edge matches) and the line continues there. Where it meets a mesh vertex (passes within
//! [`VERTEX_SNAP`] times the face's longest edge of it), it leaves by Polthier and Schmies' rule for
//! straightest geodesics: with `Θ` the vertex's angle sum, the outgoing direction makes the
//! angle `Θ/2` with the incoming one on both sides (straight at a flat vertex, `Θ = 2π`).
//! The trace stops when the length is used up, or early on the boundary (a boundary edge
//! or vertex in its way), which [`Trace::hit_boundary`] reports.
//!
//! Only the metric is used (edge lengths, corner angles, layouts), never positions.
//! Positions are carried as barycentric coordinates, so every crossing lies exactly on its
//! edge, and the direction is carried as a unit vector in the current face's layout.

use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Location, Mesh, SurfacePoint, VertexId};
use std::f64::consts::TAU;

/// Distance from the traced line, relative to the longest edge of the face being crossed,
/// under which a vertex ahead counts as on the line: the trace then passes *through* the
/// vertex. Rounding in the unfolding is about 1e-16 relative per face, so a line aimed
/// exactly at a vertex lands well inside this; a line that truly misses a vertex by less
/// is moved onto it (by at most this distance).
pub const VERTEX_SNAP: f64 = 1e-12;

/// Angular slack (radians) for start directions along a boundary edge (from a boundary
/// vertex or from a point on the edge): within this of the edge, the direction counts as
/// along the edge rather than out of the surface.
const ANGLE_SLACK: f64 = 1e-12;

/// Result of tracing the exponential map ([`exp_map`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// The end point. Its `face` is the face the trace ended in; for an end on an edge or
    /// a vertex, the face the trace was in when it stopped.
    pub end: SurfacePoint,
    /// The start point (as given), every edge crossing and every vertex passed, in order,
    /// and the end point. A crossing is expressed in the face the trace leaves there. A
    /// trace of length 0 has the start as its only point; otherwise the last point is
    /// [`Trace::end`].
    pub path: Vec<SurfacePoint>,
    /// Length traced: the sum of the straight pieces. Equal to `|v|` (up to rounding)
    /// unless [`Trace::hit_boundary`], or the iteration guard stopped a degenerate trace.
    pub length: f64,
    /// The trace stopped on a boundary edge or boundary vertex before using the whole
    /// length (or could not start, the direction pointing out of the surface).
    pub hit_boundary: bool,
    /// The trace passed through at least one mesh vertex, where Polthier and Schmies' rule
    /// chose the outgoing direction.
    pub through_vertex: bool,
    /// Unit tangent of the geodesic at the end, in the end point's tangent frame
    /// ([`halfedge::tangent`]): the end face's layout, or, for an end exactly at a vertex,
    /// the vertex's polar frame. At a vertex it is the direction opposite to the one the
    /// trace arrived from (in the rescaled frame; at an interior vertex that is the
    /// straightest continuation, angle `Θ/2` on both sides). For a trace of length 0 it is
    /// the start direction (`[1, 0]` for a zero vector).
    pub end_direction: [f64; 2],
    start_direction: [f64; 2],
}

impl Trace {
    /// Unit direction of the geodesic at the start, in the start point's tangent frame
    /// (the normalised input vector; `[1, 0]` for a zero or invalid vector).
    pub fn start_direction(&self) -> [f64; 2] {
        self.start_direction
    }

    /// Parallel transport along the trace of `u`, a vector in the start point's tangent
    /// frame, to the end point's tangent frame: the result keeps `u`'s length and its angle
    /// to the geodesic's direction. Angles are those of the frames' coordinates (at a
    /// vertex, the rescaled polar angles of [`halfedge::tangent`]).
    pub fn transport(&self, u: [f64; 2]) -> [f64; 2] {
        let [s0, s1] = self.start_direction;
        // u in the basis (start direction, its left normal).
        let along = u[0] * s0 + u[1] * s1;
        let left = s0 * u[1] - s1 * u[0];
        let [e0, e1] = self.end_direction;
        [along * e0 - left * e1, along * e1 + left * e0]
    }

    /// The inverse of [`Trace::transport`]: a vector given in the end point's frame carried
    /// back to the start frame (its angle to the geodesic and its length kept).
    pub fn transport_back(&self, v: [f64; 2]) -> [f64; 2] {
        let [e0, e1] = self.end_direction;
        // v in the basis (end direction, its left normal).
        let along = v[0] * e0 + v[1] * e1;
        let left = e0 * v[1] - e1 * v[0];
        let [s0, s1] = self.start_direction;
        [along * s0 - left * s1, along * s1 + left * s0]
    }

    /// The trace that does not move from `start`.
    fn stay(start: SurfacePoint, direction: [f64; 2], hit_boundary: bool) -> Trace {
        Trace {
            end: start,
            path: vec![start],
            length: 0.0,
            hit_boundary,
            through_vertex: false,
            end_direction: direction,
            start_direction: direction,
        }
    }
}

/// Traces the exponential map: the straightest geodesic from `start` with initial tangent
/// `v`, of length `|v|`.
///
/// `v` is given in the start point's tangent frame ([`halfedge::tangent`]): the layout of
/// `start.face` for a face or edge point, the rescaled polar frame of the vertex for a
/// vertex point (actual angle = frame angle / [`IntrinsicGeometry::angle_scale`]). From an
/// edge point, a direction pointing out of `start.face` continues in the face across the
/// edge; on a boundary edge the trace then stops at once with
/// [`Trace::hit_boundary`]. The same holds at a boundary vertex for a direction outside
/// its angle range `[0, angle_sum]`.
///
/// A zero, non-finite or infinitely long vector, an invalid start point (face out of
/// range, negative or non-finite coordinates) or a geometry of another mesh returns the
/// start point with length 0. Nothing panics. A trace stops after
/// `(4·faces + 64)·(1 + |v| / shortest edge)` face steps at most, which only degenerate
/// cases reach; its length is then below `|v|` with `hit_boundary` false.
pub fn exp_map(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    start: &SurfacePoint,
    v: [f64; 2],
) -> Trace {
    let len = v[0].hypot(v[1]);
    let valid_start = start.face.idx() < mesh.n_faces()
        && geometry.edge_lengths().len() == mesh.n_edges()
        && start.bary.iter().all(|b| b.is_finite() && *b >= 0.0)
        && start.bary.iter().sum::<f64>() > 0.0;
    if !(len > 0.0 && len.is_finite() && valid_start) {
        return Trace::stay(*start, [1.0, 0.0], false);
    }
    let dir = [v[0] / len, v[1] / len];
    let tracer = Tracer { mesh, geometry };
    let state = match tracer.initial_state(start, dir) {
        Ok(state) => state,
        Err(hit_boundary) => return Trace::stay(*start, dir, hit_boundary),
    };
    tracer.run(*start, dir, len, state)
}

/// Where on its face the current point lies, for the exit search.
#[derive(Clone, Copy, Debug)]
enum On {
    /// Strictly inside: every edge is a candidate exit.
    Face,
    /// On the edge opposite this corner (the edge it entered by): not an exit.
    Edge(usize),
    /// At this corner: only the opposite edge is an exit.
    Vertex(usize),
}

/// What the straight line meets first, ahead of the current point in the current face.
#[derive(Clone, Copy, Debug)]
enum Event {
    /// The vertex at this corner, at this distance.
    Vertex(usize, f64),
    /// The edge opposite this corner, at the point with these coordinates, at this
    /// distance.
    Edge(usize, [f64; 3], f64),
}

/// The trace's state in one face.
#[derive(Clone, Copy, Debug)]
struct State {
    face: FaceId,
    layout: [[f64; 2]; 3],
    /// Distance from the line under which a corner counts as on it.
    snap: f64,
    bary: [f64; 3],
    /// Unit direction in `layout`.
    dir: [f64; 2],
    on: On,
}

struct Tracer<'a> {
    mesh: &'a Mesh,
    geometry: &'a IntrinsicGeometry,
}

impl Tracer<'_> {
    /// Layout of `f` and its vertex-snapping distance ([`VERTEX_SNAP`] times its longest
    /// edge).
    fn layout(&self, f: FaceId) -> ([[f64; 2]; 3], f64) {
        let longest = (0..3)
            .map(|i| self.geometry.halfedge_length(self.mesh, f.halfedge(i)))
            .fold(0.0, f64::max);
        (
            self.geometry.face_layout(self.mesh, f),
            VERTEX_SNAP * longest,
        )
    }

    /// Where the line from the current point leaves the current face: through a corner
    /// within the snapping distance of the line (ahead of the point), else through the
    /// edge whose tail lies right of the line and whose tip lies left of it. Decided by
    /// signed distances of the corners from the line, which stay well conditioned even
    /// for a line nearly parallel to an edge. `None` only for a degenerate state.
    fn next_event(&self, state: &State) -> Option<Event> {
        let p = &state.layout;
        let d = state.dir;
        let b = state.bary;
        let at = [
            b[0] * p[0][0] + b[1] * p[1][0] + b[2] * p[2][0],
            b[0] * p[0][1] + b[1] * p[1][1] + b[2] * p[2][1],
        ];
        let rel: [[f64; 2]; 3] = std::array::from_fn(|i| sub(p[i], at));
        // Signed distance of each corner from the line (positive on its left).
        let side: [f64; 3] = std::array::from_fn(|i| cross(d, rel[i]));
        let mut vertex: Option<(usize, f64)> = None;
        for i in 0..3 {
            if matches!(state.on, On::Vertex(c) if c == i) || side[i].abs() > state.snap {
                continue;
            }
            let ahead = dot(d, rel[i]);
            if ahead > 0.0 && vertex.is_none_or(|(_, best)| ahead < best) {
                vertex = Some((i, ahead));
            }
        }
        if let Some((i, t)) = vertex {
            return Some(Event::Vertex(i, t));
        }
        let allowed = |k: usize| match state.on {
            On::Face => true,
            On::Edge(e) => k != e,
            On::Vertex(c) => k == c,
        };
        // The exit edge runs from a corner right of the line to one left of it; if
        // rounding leaves none, the allowed edge closest to that pattern.
        let mut best: Option<(usize, f64)> = None;
        for k in (0..3).filter(|&k| allowed(k)) {
            let (s1, s2) = (side[(k + 1) % 3], side[(k + 2) % 3]);
            let score = (-s1).min(s2);
            if best.is_none_or(|(_, b)| score > b) {
                best = Some((k, score));
            }
        }
        let (k, _) = best?;
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        let (s1, s2) = (side[k1], side[k2]);
        let lambda = if s1 < s2 {
            (-s1 / (s2 - s1)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let mut nb = [0.0; 3];
        nb[k1] = 1.0 - lambda;
        nb[k2] = lambda;
        let t = ((1.0 - lambda) * dot(d, rel[k1]) + lambda * dot(d, rel[k2])).max(0.0);
        t.is_finite().then_some(Event::Edge(k, nb, t))
    }

    /// The state the trace leaves `start` in, or `Err(hit_boundary)` when it cannot move.
    fn initial_state(&self, start: &SurfacePoint, dir: [f64; 2]) -> Result<State, bool> {
        let (mesh, geom) = (self.mesh, self.geometry);
        let sum: f64 = start.bary.iter().sum();
        let bary = start.bary.map(|b| b / sum);
        let point = SurfacePoint {
            face: start.face,
            bary,
        };
        match point.location(mesh) {
            Location::Vertex(vx) => {
                let total = geom.angle_sum(vx);
                let mut phi = dir[1].atan2(dir[0]);
                if phi < 0.0 {
                    phi += TAU;
                }
                let alpha = if mesh.is_boundary_vertex(vx) {
                    // Unscaled angles over [0, total]; beyond is outside the surface.
                    if phi <= total {
                        phi
                    } else if TAU - phi <= ANGLE_SLACK {
                        0.0
                    } else if phi - total <= ANGLE_SLACK {
                        total
                    } else {
                        return Err(true);
                    }
                } else {
                    let a = phi / geom.angle_scale(mesh, vx);
                    if a >= total { a - total } else { a }.max(0.0)
                };
                let (g, inside) = geom.corner_at_angle(mesh, vx, alpha).ok_or(false)?;
                Ok(self.leave_corner(g, inside))
            }
            Location::Edge(..) => {
                let k = bary.iter().position(|&b| b == 0.0).unwrap_or(0);
                let (layout, snap) = self.layout(start.face);
                let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
                // Sine of the angle from the edge (corner k1 -> k2) to the direction:
                // negative when the direction points out of start.face.
                let sine = cross(unit(sub(layout[k2], layout[k1])), dir);
                let state = State {
                    face: start.face,
                    layout,
                    snap,
                    bary,
                    dir,
                    on: On::Edge(k),
                };
                if sine < -ANGLE_SLACK {
                    // Pointing out of start.face: continue across the edge.
                    let h = start.face.halfedge(k1);
                    match mesh.twin(h) {
                        Some(g) => Ok(self.unfold(&state, k, bary, g)),
                        None => Err(true),
                    }
                } else {
                    Ok(state)
                }
            }
            Location::Face(..) => {
                let (layout, snap) = self.layout(start.face);
                Ok(State {
                    face: start.face,
                    layout,
                    snap,
                    bary,
                    dir,
                    on: On::Face,
                })
            }
        }
    }

    /// The state at `tail(g)`, heading into `face(g)` at angle `inside` from `g`.
    fn leave_corner(&self, g: HalfedgeId, inside: f64) -> State {
        let face = g.face();
        let c = g.corner();
        let (layout, snap) = self.layout(face);
        let inside = inside.clamp(0.0, self.geometry.corner_angle(g));
        let u = unit(sub(layout[(c + 1) % 3], layout[c]));
        let (s, co) = inside.sin_cos();
        let mut bary = [0.0; 3];
        bary[c] = 1.0;
        State {
            face,
            layout,
            snap,
            bary,
            dir: [u[0] * co - u[1] * s, u[0] * s + u[1] * co],
            on: On::Vertex(c),
        }
    }

    /// Crosses from `state`'s face through the edge opposite corner `k`, at the point with
    /// coordinates `bary` (`bary[k] == 0`), into `face(g)`, `g` the twin of that edge.
    fn unfold(&self, state: &State, k: usize, bary: [f64; 3], g: HalfedgeId) -> State {
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        let face = g.face();
        let j = g.corner();
        let (layout, snap) = self.layout(face);
        // h runs corner k1 -> k2 of the old face; g runs corner j -> j+1 of the new one,
        // so corner j is the old k2 and corner j+1 the old k1.
        let mut nb = [0.0; 3];
        nb[j] = bary[k2];
        nb[(j + 1) % 3] = bary[k1];
        let e1 = unit(sub(state.layout[k2], state.layout[k1]));
        let e2 = unit(sub(layout[j], layout[(j + 1) % 3]));
        let (c, s) = (dot(e1, e2), cross(e1, e2));
        let d = state.dir;
        State {
            face,
            layout,
            snap,
            bary: nb,
            dir: unit([c * d[0] - s * d[1], s * d[0] + c * d[1]]),
            on: On::Edge((j + 2) % 3),
        }
    }

    /// Polthier–Schmies at the interior vertex at corner `m` of `state.face`, reached
    /// along `state.dir`: the state leaving it at half the angle sum from the incoming
    /// back-direction.
    fn through_vertex(&self, state: &State, m: usize, vx: VertexId) -> State {
        let geom = self.geometry;
        let h = state.face.halfedge(m);
        // The back-direction lies in this corner up to rounding; an angle just outside
        // it is measured on into the neighbouring corners (not clamped), as the line
        // there is the same.
        let back = self.raw_angle(state, m, neg(state.dir));
        let total = geom.angle_sum(vx);
        let out = (geom.corner_start(self.mesh, h) + back + 0.5 * total).rem_euclid(total);
        match geom.corner_at_angle(self.mesh, vx, out) {
            Some((g, inside)) => self.leave_corner(g, inside),
            None => *state,
        }
    }

    /// Angle of `w` from the half-edge leaving corner `m` of `state.face`, counter-clockwise,
    /// in (-π, π].
    fn raw_angle(&self, state: &State, m: usize, w: [f64; 2]) -> f64 {
        let u = sub(state.layout[(m + 1) % 3], state.layout[m]);
        cross(u, w).atan2(dot(u, w))
    }

    /// `state.dir` expressed in the polar frame of the vertex at corner `m`.
    fn vertex_frame_direction(&self, state: &State, m: usize, vx: VertexId) -> [f64; 2] {
        let geom = self.geometry;
        let h = state.face.halfedge(m);
        let alpha = geom.corner_angle(h);
        let start = geom.corner_start(self.mesh, h);
        let scale = geom.angle_scale(self.mesh, vx);
        let inside = |a: f64| (-1e-9..=alpha + 1e-9).contains(&a);
        let back = self.raw_angle(state, m, neg(state.dir));
        let fwd = self.raw_angle(state, m, state.dir);
        if !inside(back) && inside(fwd) {
            // Leaving the vertex into this face (a trace that hardly moved).
            let a = scale * (start + fwd.clamp(0.0, alpha));
            [a.cos(), a.sin()]
        } else {
            // Arrived from this face: the opposite of the arrival direction.
            let a = scale * (start + back.clamp(0.0, alpha));
            [-a.cos(), -a.sin()]
        }
    }

    fn run(&self, start: SurfacePoint, start_direction: [f64; 2], len: f64, first: State) -> Trace {
        let mesh = self.mesh;
        let mut state = first;
        let mut path = Vec::with_capacity(16);
        path.push(start);
        let mut remaining = len;
        let mut traced = 0.0;
        let mut through_vertex = false;
        let mut hit_boundary = false;
        let base_cap = 4 * mesh.n_faces() as u64 + 64;
        let mut cap = base_cap;
        let mut steps = 0u64;
        loop {
            steps += 1;
            if steps > cap {
                if cap == base_cap {
                    // Only now pay for the shortest edge: allow for long traces.
                    let shortest = self
                        .geometry
                        .edge_lengths()
                        .iter()
                        .copied()
                        .fold(f64::INFINITY, f64::min);
                    let laps = (len / shortest).ceil().min(1e15) as u64;
                    cap = base_cap.saturating_mul(laps.saturating_add(1));
                }
                if steps > cap {
                    break;
                }
            }
            let Some(step) = self.next_event(&state) else {
                break; // degenerate direction: stay where we are
            };
            let t = match step {
                Event::Vertex(_, t) | Event::Edge(_, _, t) => t,
            };
            if t >= remaining {
                // Ends inside this face (or on its far side).
                let db = bary_direction(&state.layout, state.dir);
                state.bary = normalized(std::array::from_fn(|i| state.bary[i] + remaining * db[i]));
                traced += remaining;
                break;
            }
            traced += t;
            remaining -= t;
            let (k, nb) = match step {
                Event::Edge(k, nb, _) => (k, nb),
                Event::Vertex(m, _) => {
                    let mut at = [0.0; 3];
                    at[m] = 1.0;
                    state.bary = at;
                    state.on = On::Vertex(m);
                    let vx = mesh.face_vertices(state.face)[m];
                    path.push(SurfacePoint {
                        face: state.face,
                        bary: at,
                    });
                    if mesh.is_boundary_vertex(vx) {
                        hit_boundary = true;
                        break;
                    }
                    through_vertex = true;
                    state = self.through_vertex(&state, m, vx);
                    continue;
                }
            };
            let k1 = (k + 1) % 3;
            state.bary = nb;
            state.on = On::Edge(k);
            let crossing = SurfacePoint {
                face: state.face,
                bary: nb,
            };
            path.push(crossing);
            match mesh.twin(state.face.halfedge(k1)) {
                Some(g) => state = self.unfold(&state, k, nb, g),
                None => {
                    hit_boundary = true;
                    break;
                }
            }
        }
        let end = SurfacePoint {
            face: state.face,
            bary: state.bary,
        };
        if path.last() != Some(&end) {
            path.push(end);
        }
        let end_direction = match end.location(mesh) {
            Location::Vertex(vx) => {
                let m = state.bary.iter().position(|&b| b != 0.0).unwrap_or(0);
                self.vertex_frame_direction(&state, m, vx)
            }
            _ => state.dir,
        };
        Trace {
            end,
            path,
            length: traced,
            hit_boundary,
            through_vertex,
            end_direction,
            start_direction,
        }
    }
}

/// Rate of change of the barycentric coordinates of a point of the triangle `p` moving
/// along `d` (unit length per unit time): coordinate `i` changes by
/// `cross(edge opposite i, d) / (2·area)`. The three sum to 0.
#[inline]
fn bary_direction(p: &[[f64; 2]; 3], d: [f64; 2]) -> [f64; 3] {
    let twice_area = cross(sub(p[1], p[0]), sub(p[2], p[0]));
    [
        cross(sub(p[2], p[1]), d) / twice_area,
        cross(sub(p[0], p[2]), d) / twice_area,
        cross(sub(p[1], p[0]), d) / twice_area,
    ]
}

/// Negative values clamped to 0, then divided by the sum.
#[inline]
fn normalized(b: [f64; 3]) -> [f64; 3] {
    let b = b.map(|x| x.max(0.0));
    let s = b[0] + b[1] + b[2];
    if s > 0.0 { b.map(|x| x / s) } else { b }
}

#[inline]
fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
fn neg(a: [f64; 2]) -> [f64; 2] {
    [-a[0], -a[1]]
}

#[inline]
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[inline]
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

#[inline]
fn unit(a: [f64; 2]) -> [f64; 2] {
    let l = (a[0] * a[0] + a[1] * a[1]).sqrt();
    [a[0] / l, a[1] / l]
}
