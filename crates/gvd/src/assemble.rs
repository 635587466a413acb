//! Assembly of the per-face results into the diagram's shared points, pieces, branch
//! points and bisectors: points are numbered by first appearance in face order (pieces,
//! then branch points, then bisector points of each face), so the numbering never depends
//! on the thread count.
//!
//! The work per face (its pieces' areas, the face's own points deduplicated) runs in
//! parallel; the one serial pass numbers each face's distinct points through plain arrays
//! for mesh vertices and edge bisector points, the only points that faces share (a point
//! inside a face belongs to that face alone).

use crate::face::{FaceOut, FacePoint, PointId};
use crate::{Bisector, BranchPoint, Piece, Stats, UNREACHED};
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use rayon::prelude::*;
use rustc_hash::FxHashMap as HashMap;

/// The diagram's parts built from the faces.
pub(crate) struct Assembled {
    pub points: Vec<SurfacePoint>,
    pub pieces: Vec<Piece>,
    pub branch_points: Vec<BranchPoint>,
    pub bisectors: Vec<Bisector>,
    /// Per face, the cell of its largest piece.
    pub face_cell: Vec<u32>,
    /// Splits and approximate triangles summed over the faces (`mixed_faces` is left 0).
    pub stats: Stats,
}

/// One face's points and areas, before the global numbering.
#[derive(Default)]
struct Local {
    /// The face's distinct points, in order of first use.
    points: Vec<FacePoint>,
    /// Every use of a point (pieces' corners, then branch points, then bisector points),
    /// as an index into `points`.
    uses: Vec<u32>,
    /// Per piece, its area.
    areas: Vec<f64>,
    /// The cell of the largest piece.
    cell: u32,
    /// The area of a face that is one piece ([`FaceOut::whole`]).
    whole_area: f64,
}

/// The barycentric coordinates of a face's corners, in corner order.
const CORNERS: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The number of a shared point whose slot is `id`: the slot's, or, for a point seen for
/// the first time, the next one, `p` being added to `points`.
fn number(id: &mut u32, points: &mut Vec<SurfacePoint>, p: SurfacePoint) -> u32 {
    if *id == UNSET {
        *id = points.len() as u32;
        points.push(p);
    }
    *id
}

/// The area of the triangle `a b c` of a face layout.
fn layout_area(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
}

/// Mark of a shared point not numbered yet.
const UNSET: u32 = u32::MAX;

/// Assembles the faces' results; `switch_counts[e]` is the number of bisector points of
/// mesh edge `e` (the range of `i` in its points' `PointId::Edge(e, i)`).
pub(crate) fn assemble(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    outs: &[FaceOut],
    switch_counts: &[usize],
) -> Assembled {
    let locals: Vec<Local> = outs
        .par_iter()
        .enumerate()
        .map_init(HashMap::default, |seen, (fi, out)| {
            local(geometry, mesh, FaceId(fi as u32), out, seen)
        })
        .collect();

    // Shared points: mesh vertices, and edge bisector points by a prefix sum over edges.
    let mut edge_start = Vec::with_capacity(switch_counts.len() + 1);
    let mut total = 0usize;
    edge_start.push(0);
    for &n in switch_counts {
        total += n;
        edge_start.push(total);
    }
    let mut vertex_id = vec![UNSET; mesh.n_vertices()];
    let mut edge_id = vec![UNSET; total];
    // A shared key out of the arrays' range (none is expected) by hash.
    let mut other: HashMap<PointId, u32> = HashMap::default();

    let n_pieces: usize = outs
        .iter()
        .map(|o| o.pieces.len() + usize::from(o.whole.is_some()))
        .sum();
    let mut points: Vec<SurfacePoint> = Vec::new();
    let mut pieces = Vec::with_capacity(n_pieces);
    let mut branch_points = Vec::new();
    let mut bisectors = Vec::new();
    let mut stats = Stats::default();
    let mut face_cell = vec![UNREACHED; outs.len()];
    let mut global: Vec<u32> = Vec::new();
    for (fi, (out, loc)) in outs.iter().zip(&locals).enumerate() {
        let f = FaceId(fi as u32);
        stats.splits += out.splits;
        stats.approximate_triangles += out.approximate;
        if let Some(cell) = out.whole {
            // The face's corners, numbered as a piece's corners would be.
            let corners = mesh.face_vertices(f);
            let pts = std::array::from_fn(|k| {
                let p = SurfacePoint {
                    face: f,
                    bary: CORNERS[k],
                };
                number(&mut vertex_id[corners[k].idx()], &mut points, p)
            });
            pieces.push(Piece {
                face: f,
                bary: CORNERS,
                points: pts,
                cell,
                area: loc.whole_area,
            });
            face_cell[fi] = cell;
            continue;
        }
        global.clear();
        for p in &loc.points {
            let slot = match p.key {
                PointId::Vertex(v) => vertex_id.get_mut(v as usize),
                PointId::Edge(e, i) => edge_start
                    .get(e as usize)
                    .filter(|_| (i as usize) < switch_counts.get(e as usize).copied().unwrap_or(0))
                    .and_then(|&s| edge_id.get_mut(s + i as usize)),
                PointId::Face(..) => {
                    // Deduplicated within its face already, and in no other face.
                    global.push(points.len() as u32);
                    points.push(SurfacePoint {
                        face: f,
                        bary: p.bary,
                    });
                    continue;
                }
            };
            let id = match slot {
                Some(id) => number(
                    id,
                    &mut points,
                    SurfacePoint {
                        face: f,
                        bary: p.bary,
                    },
                ),
                None => *other.entry(p.key).or_insert_with(|| {
                    points.push(SurfacePoint {
                        face: f,
                        bary: p.bary,
                    });
                    (points.len() - 1) as u32
                }),
            };
            global.push(id);
        }
        let mut uses = loc.uses.iter().map(|&u| global[u as usize]);
        for (p, &area) in out.pieces.iter().zip(&loc.areas) {
            let pts = [(); 3].map(|_| uses.next().unwrap_or(UNSET));
            pieces.push(Piece {
                face: f,
                bary: p.corners.map(|q| q.bary),
                points: pts,
                cell: p.cell,
                area,
            });
        }
        face_cell[fi] = loc.cell;
        for b in &out.branches {
            branch_points.push(BranchPoint {
                point: uses.next().unwrap_or(UNSET),
                sites: b.sites.clone(),
                exact: b.exact,
            });
        }
        for cv in &out.curves {
            bisectors.push(Bisector {
                left: cv.left,
                right: cv.right,
                points: uses.by_ref().take(cv.pts.len()).collect(),
            });
        }
    }
    Assembled {
        points,
        pieces,
        branch_points,
        bisectors,
        face_cell,
        stats,
    }
}

/// One face's distinct points, their uses and its pieces' areas.
fn local(
    geometry: &IntrinsicGeometry,
    mesh: &Mesh,
    f: FaceId,
    out: &FaceOut,
    seen: &mut HashMap<PointId, u32>,
) -> Local {
    let c = geometry.face_layout(mesh, f);
    if out.whole.is_some() {
        return Local {
            whole_area: layout_area(c[0], c[1], c[2]),
            ..Local::default()
        };
    }
    seen.clear();
    let n_uses = 3 * out.pieces.len()
        + out.branches.len()
        + out.curves.iter().map(|c| c.pts.len()).sum::<usize>();
    let mut loc = Local {
        uses: Vec::with_capacity(n_uses),
        areas: Vec::with_capacity(out.pieces.len()),
        cell: UNREACHED,
        ..Local::default()
    };
    let mut add = |loc: &mut Local, p: &FacePoint| {
        let id = *seen.entry(p.key).or_insert_with(|| {
            loc.points.push(*p);
            (loc.points.len() - 1) as u32
        });
        loc.uses.push(id);
    };
    let at = |b: [f64; 3]| {
        [
            b[0] * c[0][0] + b[1] * c[1][0] + b[2] * c[2][0],
            b[0] * c[0][1] + b[1] * c[1][1] + b[2] * c[2][1],
        ]
    };
    let mut best = (-1.0, UNREACHED);
    for p in &out.pieces {
        for q in &p.corners {
            add(&mut loc, q);
        }
        let [a, b, cc] = p.corners.map(|q| at(q.bary));
        let area = layout_area(a, b, cc);
        if area > best.0 {
            best = (area, p.cell);
        }
        loc.areas.push(area);
    }
    loc.cell = best.1;
    for b in &out.branches {
        add(&mut loc, &b.pt);
    }
    for cv in &out.curves {
        for q in &cv.pts {
            add(&mut loc, q);
        }
    }
    loc
}
