//! `cvt_opt::evaluate`'s per-cell integrals (mass, tangent first moment, energy) against an
//! independent adaptive quadrature of the same exact pieces.
//!
//! The reference integrates over each cell's pieces (`gvd::Piece`: face, barycentric
//! corners, cell) with the edge-midpoint rule (degree 2, a different rule from
//! `evaluate`'s interior points), the integrands read from point queries
//! `DistanceField::log_from(site)`: 1, the log vector and its squared length. It is
//! *globally* adaptive per cell: every triangle carries the rule on itself and on its four
//! midpoint children, their difference is its error estimate, and the triangle with the
//! largest estimate (energy over its target plus moment over its target) is split into its
//! children, until the cell's integrals, summed over the children of every leaf, differ
//! from the same sums one level coarser (each leaf's own rule) by less than 1e-9 of the
//! energy and 1e-7 · mass^1.5 of the moment (checked whenever the leaves have grown by an
//! eighth), or the cell has spent its budget of point queries. This last-level change is
//! what the tables report as the reference's accuracy: on five bunny cells (300 sites),
//! stopped at 30k queries, the energy then moved by 0.15 to 1.2 times it when the budget
//! was raised 256-fold, while the sum of the leaves' absolute changes overestimates the
//! error by one to three orders of magnitude (the errors along a cut ray alternate in sign). Piece areas are recomputed as the face area times the barycentric
//! determinant, so the mass also checks `gvd`'s piece areas.

use super::{Inputs, Loaded, Row, guarded, uniform_sites};
use anyhow::Result;
use halfedge::{FaceId, SurfacePoint};
use ich::DistanceField;
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Target of the adaptive reference: the cell's energy changes by less than this, relative,
/// from the previous level of every leaf to now.
const REF_ENERGY: f64 = 1e-9;
/// Target of the adaptive reference for the moment, over mass^1.5. The log vector jumps
/// across the cut rays behind vertices, where any rule converges only linearly.
const REF_MOMENT: f64 = 1e-7;
/// Deepest subdivision of a piece.
const MAX_DEPTH: u8 = 24;
/// Point queries one cell may spend; a cell stopped by it keeps its last-level change, which
/// must still be 10× below the comparison's tolerance (the "reference" rows).
const BUDGET: usize = 400_000;

/// `evaluate`'s mass against the diagram's cell area: both sum the same piece areas.
const TOL_MASS: f64 = 1e-12;
/// The reference's mass (face area × barycentric determinant of each piece) against the
/// cell area: the pieces' corners carry ~1e-16 absolute rounding in barycentrics, so a
/// piece of barycentric extent h has its area to ~1e-16 / h relative (1e-12 at h = 1e-4);
/// summed over a cell, 1e-10.
const TOL_MASS_REF: f64 = 1e-10;
/// Energy, total and per cell, relative. An exactness target, not a measured bound: the
/// degree-2 rule is exact on a piece inside one window's region (the log map is affine
/// there) and the code states no accuracy for the pieces crossed by a cut ray behind a
/// vertex or by a saddle's shadow; 1e-6 is the relative accuracy the diagram is built to
/// (bisector chords within 1e-6 mean edges).
const TOL_ENERGY: f64 = 1e-6;
/// Moment per cell over mass^1.5, i.e. the error of the centre `moment / mass` in cell
/// sizes √mass: Lloyd stops when the sites move less than 1e-4 of the mean cell size, so a
/// centre wrong by more than that moves the fixed point by more than the stopping test.
const TOL_MOMENT: f64 = 1e-4;

pub fn rows(inputs: &Inputs) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    // (mesh, sites, seed); fixtures first.
    rows.extend(guarded("quadrature", "flat_grid", || {
        mesh_rows("flat_grid", &inputs.fixture("flat_grid")?, 40, 31)
    }));
    rows.extend(guarded("quadrature", "icosphere", || {
        mesh_rows("icosphere", &inputs.fixture("icosphere")?, 30, 31)
    }));
    rows.extend(guarded("quadrature", "torus", || {
        mesh_rows("torus", &inputs.fixture("torus")?, 60, 31)
    }));
    if inputs.shared.is_some() {
        let meshes: &[(&str, usize)] = if inputs.quick {
            &[("bunny", 300)]
        } else {
            &[("bunny", 300), ("kitten", 300), ("fertility", 300)]
        };
        for &(name, n) in meshes {
            rows.extend(guarded("quadrature", name, || {
                mesh_rows(name, &inputs.shared_mesh(name)?, n, 7)
            }));
        }
    }
    Ok(rows)
}

/// Integrals of one cell: mass, moment (2), energy.
type Sums = [f64; 4];

fn add(a: &mut Sums, b: &Sums) {
    for k in 0..4 {
        a[k] += b[k];
    }
}

/// One triangle of the subdivision: its corners in face barycentrics, the rule on it and on
/// each of its four children.
struct Tri {
    b: [[f64; 3]; 3],
    area: f64,
    depth: u8,
    own: Sums,
    kids: [Sums; 4],
}

impl Tri {
    fn fine(&self) -> Sums {
        let mut s = [0.0; 4];
        for k in &self.kids {
            add(&mut s, k);
        }
        s
    }

    /// |fine − own| for the energy and for the moment vector.
    fn change(&self) -> (f64, f64) {
        let f = self.fine();
        let o = &self.own;
        ((f[3] - o[3]).abs(), (f[1] - o[1]).hypot(f[2] - o[2]))
    }
}

fn mid(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|j| 0.5 * (a[j] + b[j]))
}

fn children(b: &[[f64; 3]; 3]) -> [[[f64; 3]; 3]; 4] {
    let (ab, bc, ca) = (mid(b[0], b[1]), mid(b[1], b[2]), mid(b[2], b[0]));
    [[b[0], ab, ca], [ab, b[1], bc], [ca, bc, b[2]], [ab, bc, ca]]
}

/// What one cell's quadrature produced.
#[derive(Default)]
struct CellRef {
    sums: Sums,
    /// Signed change of the integrals at the last level, relative (energy, moment).
    estimate: [f64; 2],
    /// Sum of the leaves' absolute changes, relative: a bound ignoring cancellation.
    bound: [f64; 2],
    evaluations: usize,
    /// Points where `log_from` had no answer.
    missing: usize,
    converged: bool,
}

/// The point-query integrator of one cell.
struct Integrator<'a> {
    loaded: &'a Loaded,
    field: &'a DistanceField,
    cell: usize,
    face: FaceId,
    evaluations: usize,
    missing: usize,
}

impl Integrator<'_> {
    /// The edge-midpoint rule on triangle `b` of area `area`.
    fn rule(&mut self, b: &[[f64; 3]; 3], area: f64) -> Sums {
        let mut s = [0.0; 4];
        for k in 0..3 {
            let p = SurfacePoint {
                face: self.face,
                bary: mid(b[k], b[(k + 1) % 3]),
            };
            self.evaluations += 1;
            match self
                .field
                .log_from(&self.loaded.mesh, &self.loaded.geometry, &p, self.cell)
            {
                Some(l) => {
                    let u = l.vector();
                    let w = area / 3.0;
                    add(
                        &mut s,
                        &[w, w * u[0], w * u[1], w * l.distance * l.distance],
                    );
                }
                None => self.missing += 1,
            }
        }
        s
    }

    fn tri(&mut self, b: [[f64; 3]; 3], area: f64, depth: u8, own: Option<Sums>) -> Tri {
        let own = own.unwrap_or_else(|| self.rule(&b, area));
        let kids = children(&b).map(|c| self.rule(&c, area / 4.0));
        Tri {
            b,
            area,
            depth,
            own,
            kids,
        }
    }
}

/// A leaf of the refinement (its index in `leaves`) with its score: the max-heap's entry,
/// ordered by score, then index.
struct ScoredLeaf(f64, usize);
impl PartialEq for ScoredLeaf {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for ScoredLeaf {}
impl PartialOrd for ScoredLeaf {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for ScoredLeaf {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0).then(self.1.cmp(&o.1))
    }
}

fn det3(b: &[[f64; 3]; 3]) -> f64 {
    b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
        - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0])
}

/// The adaptive reference of cell `cell` over its pieces, spending at most `budget` point
/// queries.
fn integrate_cell(
    loaded: &Loaded,
    field: &DistanceField,
    diagram: &gvd::Diagram,
    cell: usize,
    budget: usize,
) -> CellRef {
    let mut it = Integrator {
        loaded,
        field,
        cell,
        face: FaceId(0),
        evaluations: 0,
        missing: 0,
    };
    // Leaves with their face (a leaf's face is its piece's).
    let mut leaves: Vec<(FaceId, Tri)> = Vec::new();
    for &pi in &diagram.cells[cell].pieces {
        let p = &diagram.pieces[pi as usize];
        // The piece's share of its face: the determinant of its corners' barycentrics.
        let area = loaded.geometry.face_area(p.face) * det3(&p.bary).abs();
        if !(area > 0.0) {
            continue;
        }
        it.face = p.face;
        leaves.push((p.face, it.tri(p.bary, area, 0, None)));
    }
    let mut total = [0.0; 4];
    for (_, t) in &leaves {
        add(&mut total, &t.fine());
    }
    let mut out = CellRef::default();
    if !(total[0] > 0.0) {
        out.converged = true;
        out.evaluations = it.evaluations;
        out.missing = it.missing;
        return out;
    }
    let tol_e = REF_ENERGY * total[3].abs();
    let tol_m = REF_MOMENT * total[0].powf(1.5);
    let score = |t: &Tri| {
        let (e, m) = t.change();
        e / tol_e + m / tol_m
    };
    let mut heap: BinaryHeap<ScoredLeaf> = leaves
        .iter()
        .enumerate()
        .map(|(i, (_, t))| ScoredLeaf(score(t), i))
        .collect();
    // Signed change of the integrals over all leaves (fine − own): how much the cell's
    // integrals moved from one level coarser to now.
    let signed = |leaves: &[(FaceId, Tri)]| {
        let mut d = [0.0; 4];
        for (_, t) in leaves {
            let f = t.fine();
            for k in 0..4 {
                d[k] += f[k] - t.own[k];
            }
        }
        (d[3].abs(), d[1].hypot(d[2]))
    };
    let mut next_check = leaves.len();
    loop {
        if leaves.len() >= next_check {
            let (e, m) = signed(&leaves);
            if e <= tol_e && m <= tol_m {
                out.converged = true;
                break;
            }
            next_check = leaves.len() + leaves.len() / 8 + 1;
        }
        if it.evaluations >= budget {
            break;
        }
        let Some(ScoredLeaf(_, i)) = heap.pop() else {
            break;
        };
        let (face, t) = &leaves[i];
        if t.depth >= MAX_DEPTH {
            continue; // leave it as it is
        }
        let (face, b, area, depth, kids) = (*face, t.b, t.area, t.depth, t.kids);
        it.face = face;
        for (k, c) in children(&b).into_iter().enumerate() {
            let child = it.tri(c, area / 4.0, depth + 1, Some(kids[k]));
            let s = score(&child);
            let idx = if k == 0 {
                leaves[i] = (face, child);
                i
            } else {
                leaves.push((face, child));
                leaves.len() - 1
            };
            heap.push(ScoredLeaf(s, idx));
        }
    }
    for (_, t) in &leaves {
        add(&mut out.sums, &t.fine());
    }
    let (e, m) = signed(&leaves);
    let abs = leaves.iter().fold((0.0, 0.0), |(a, b), (_, t)| {
        let (e, m) = t.change();
        (a + e, b + m)
    });
    out.estimate = [e / total[3].abs(), m / total[0].powf(1.5)];
    out.bound = [abs.0 / total[3].abs(), abs.1 / total[0].powf(1.5)];
    out.evaluations = it.evaluations;
    out.missing = it.missing;
    out
}

fn nan_max(a: f64, b: f64) -> f64 {
    if b.is_nan() { f64::INFINITY } else { a.max(b) }
}

fn mesh_rows(name: &str, m: &Loaded, n: usize, seed: u64) -> Result<Vec<Row>> {
    let sites = uniform_sites(&m.mesh, &m.geometry, n, seed);
    let mut solver = ich::GeodesicSolver::new(&m.mesh, &m.geometry);
    let ev = cvt_opt::evaluate(
        &m.mesh,
        &m.geometry,
        &mut solver,
        &sites,
        None,
        &gvd::Options::default(),
    )?;
    let t = std::time::Instant::now();
    let refs: Vec<CellRef> = (0..n)
        .into_par_iter()
        .map(|i| integrate_cell(m, &ev.field, &ev.diagram, i, BUDGET))
        .collect();
    let secs = t.elapsed().as_secs_f64();
    let (mut mass, mut mass_ref, mut energy, mut moment, mut est) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, [0.0f64; 2]);
    let (mut total_ref, mut unconverged, mut missing, mut evals) = (0.0, 0, 0, 0);
    for (i, r) in refs.iter().enumerate() {
        let c = &ev.cells[i];
        let area = ev.diagram.cells[i].area;
        total_ref += r.sums[3];
        evals += r.evaluations;
        missing += r.missing;
        unconverged += usize::from(!r.converged);
        est = [est[0].max(r.estimate[0]), est[1].max(r.estimate[1])];
        if !(r.sums[0] > 0.0) && !(c.mass > 0.0) && !(area > 0.0) {
            continue; // an empty cell, empty in all three
        }
        mass = nan_max(mass, (c.mass - area).abs() / area);
        mass_ref = nan_max(mass_ref, (r.sums[0] - area).abs() / area);
        energy = nan_max(energy, (c.energy - r.sums[3]).abs() / r.sums[3]);
        let dm = (c.moment[0] - r.sums[1]).hypot(c.moment[1] - r.sums[2]);
        moment = nan_max(moment, dm / r.sums[0].powf(1.5));
    }
    let total = nan_max(0.0, (ev.energy - total_ref).abs() / total_ref);
    let bound = refs.iter().fold([0.0f64; 2], |b, r| {
        [b[0].max(r.bound[0]), b[1].max(r.bound[1])]
    });
    eprintln!(
        "  {name}: {n} sites, {} pieces, reference {evals} point queries in {secs:.1} s ({:.0} per piece), \
         {unconverged} cells short of the targets, worst last-level change: energy {:.1e}, centre {:.1e} \
         (sum of absolute changes {:.1e}, {:.1e})",
        ev.diagram.pieces.len(),
        evals as f64 / ev.diagram.pieces.len().max(1) as f64,
        est[0],
        est[1],
        bound[0],
        bound[1]
    );
    let cells = format!("{n} cells");
    let missing_note = if missing > 0 {
        format!(", {missing} points without log_from")
    } else {
        String::new()
    };
    Ok(vec![
        Row::new(
            "evaluate vs adaptive: total energy (rel)",
            name,
            cells.clone(),
            total,
            TOL_ENERGY,
        ),
        Row::new(
            "evaluate vs adaptive: cell energy (rel)",
            name,
            cells.clone(),
            energy,
            TOL_ENERGY,
        ),
        Row::new(
            "evaluate mass = diagram cell area (rel)",
            name,
            cells.clone(),
            mass,
            TOL_MASS,
        ),
        Row::new(
            "adaptive mass vs diagram cell area (rel)",
            name,
            format!("{n} cells{missing_note}"),
            mass_ref,
            TOL_MASS_REF,
        ),
        Row::new(
            "evaluate vs adaptive: cell centre moment/mass (/√mass)",
            name,
            cells.clone(),
            moment,
            TOL_MOMENT,
        ),
        Row::new(
            "adaptive reference: last-level change of cell energy (rel)",
            name,
            format!("{n} cells, {unconverged} short of 1e-9/1e-7, {evals} queries"),
            est[0],
            TOL_ENERGY / 10.0,
        ),
        Row::new(
            "adaptive reference: last-level change of cell centre (/√mass)",
            name,
            cells.clone(),
            est[1],
            TOL_MOMENT / 10.0,
        ),
    ])
}
