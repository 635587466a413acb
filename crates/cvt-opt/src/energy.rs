//! One evaluation of the CVT energy: the multi-source distance field of the sites, the
//! exact Voronoi diagram, and per cell the mass, the tangent-plane first moment and the
//! energy, integrated over the cell's exact pieces.
//!
//! Inside one window's region the log map of a site is an affine function of the point
//! (the unfolding is an isometry), so `|log|²` is a quadratic polynomial there. The
//! integrals use the degree-2 rule with the three interior points (2/3, 1/6, 1/6) on every
//! piece, which is exact for a piece lying in one window's region and for a density that is
//! constant on it; with a linear density the energy term is of degree 3 and the rule's error
//! is of the order of the piece's size cubed. The exactness on a piece is checked by the tests
//! against a finely subdivided integration.

use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};
use ich::{DistanceField, GeodesicSolver};
use rayon::prelude::*;
use std::time::Instant;

/// Per-cell integrals at one configuration of sites.
#[derive(Clone, Debug, Default)]
pub struct CellMoments {
    /// ∫ ρ over the cell.
    pub mass: f64,
    /// ∫ ρ · log_site(y) dy, a tangent vector at the site.
    pub moment: [f64; 2],
    /// ∫ ρ · d(y, site)² dy.
    pub energy: f64,
}

impl CellMoments {
    /// The tangent-plane centre of mass `moment / mass` (zero for an empty cell).
    pub fn center(&self) -> [f64; 2] {
        if self.mass > 0.0 {
            [self.moment[0] / self.mass, self.moment[1] / self.mass]
        } else {
            [0.0, 0.0]
        }
    }

    /// The energy's gradient with respect to the site, in its tangent frame:
    /// `2·m·(x − c) = −2·moment` (the site is the origin of its own tangent plane).
    pub fn gradient(&self) -> [f64; 2] {
        [-2.0 * self.moment[0], -2.0 * self.moment[1]]
    }
}

/// Everything one evaluation produces.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Distance field of the sites (windows kept).
    pub field: DistanceField,
    /// The Voronoi diagram.
    pub diagram: gvd::Diagram,
    /// Per-cell integrals, in site order.
    pub cells: Vec<CellMoments>,
    /// Total energy Σ ∫ ρ d².
    pub energy: f64,
    /// Seconds spent in the propagation, the diagram and the integrals.
    pub time: StageTimes,
}

/// Wall seconds of the three stages of an evaluation (or a sum over evaluations).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// The multi-source propagation with kept windows (`ich`).
    pub geodesic: f64,
    /// The Voronoi diagram (`gvd::compute`).
    pub diagram: f64,
    /// The per-cell integrals (centres, masses, energies).
    pub centers: f64,
}

impl StageTimes {
    /// The three stages together.
    pub fn total(&self) -> f64 {
        self.geodesic + self.diagram + self.centers
    }
}

impl std::ops::AddAssign for StageTimes {
    fn add_assign(&mut self, o: StageTimes) {
        self.geodesic += o.geodesic;
        self.diagram += o.diagram;
        self.centers += o.centers;
    }
}

impl Evaluation {
    /// Euclidean norm of the stacked per-site gradients.
    pub fn gradient_norm(&self) -> f64 {
        self.cells
            .iter()
            .map(|c| {
                let g = c.gradient();
                g[0] * g[0] + g[1] * g[1]
            })
            .sum::<f64>()
            .sqrt()
    }
}

/// Quadrature points of the degree-2 interior rule, as barycentric weights on a piece.
const RULE: [[f64; 3]; 3] = [
    [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
];

/// Evaluates the energy of `sites`. `diagram_options.deadline` and
/// `diagram_options.interrupt` bound the propagation as well as the diagram.
///
/// # Errors
/// Propagation or diagram errors (`Error::Geodesic`, `Error::Diagram`), among them the
/// deadline passed ([`crate::Error::is_deadline`]) and the interrupt triggered
/// ([`crate::Error::is_interrupted`]).
pub fn evaluate(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    solver: &mut GeodesicSolver<'_>,
    sites: &[SurfacePoint],
    density: Option<&[f64]>,
    diagram_options: &gvd::Options,
) -> Result<Evaluation, crate::Error> {
    let t0 = Instant::now();
    let options = ich::Options {
        keep_windows: true,
        deadline: diagram_options.deadline,
        interrupt: diagram_options.interrupt.clone(),
        ..ich::Options::default()
    };
    let field = solver
        .solve(sites, &options)
        .map_err(crate::Error::Geodesic)?;
    let t1 = Instant::now();
    let diagram =
        gvd::compute(mesh, geometry, &field, diagram_options).map_err(crate::Error::Diagram)?;
    let t2 = Instant::now();
    let cells: Vec<CellMoments> = (0..sites.len())
        .into_par_iter()
        .map(|i| moments(mesh, geometry, &field, &diagram, i, density))
        .collect();
    let energy = cells.iter().map(|c| c.energy).sum();
    let t3 = Instant::now();
    Ok(Evaluation {
        field,
        diagram,
        cells,
        energy,
        time: StageTimes {
            geodesic: (t1 - t0).as_secs_f64(),
            diagram: (t2 - t1).as_secs_f64(),
            centers: (t3 - t2).as_secs_f64(),
        },
    })
}

/// Integrals of cell `i` over its pieces, in piece order (deterministic).
fn moments(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    field: &DistanceField,
    diagram: &gvd::Diagram,
    i: usize,
    density: Option<&[f64]>,
) -> CellMoments {
    let mut m = CellMoments::default();
    // The cell's pieces come face by face: one face's view of the site's paths serves
    // every piece in it.
    let mut view: Option<ich::FaceLog<'_>> = None;
    for &pi in &diagram.cells[i].pieces {
        let piece = &diagram.pieces[pi as usize];
        let w = piece.area / 3.0;
        if !(w > 0.0) {
            continue;
        }
        if view.as_ref().is_none_or(|v| v.face() != piece.face) {
            // The previous face's view moves over, keeping its buffers.
            let moved = view
                .as_mut()
                .is_some_and(|v| v.move_to(mesh, geometry, piece.face));
            if !moved {
                view = field.face_log(mesh, geometry, piece.face, i);
            }
        }
        let Some(view) = view.as_ref() else {
            continue;
        };
        for r in RULE {
            let bary: [f64; 3] =
                std::array::from_fn(|j| (0..3).map(|k| r[k] * piece.bary[k][j]).sum());
            let rho = match density {
                Some(d) => {
                    let [a, b, c] = mesh.face_vertices(piece.face);
                    bary[0] * d[a.idx()] + bary[1] * d[b.idx()] + bary[2] * d[c.idx()]
                }
                None => 1.0,
            };
            let Some((distance, u)) = view.log_vector(mesh, geometry, bary) else {
                continue;
            };
            let wr = w * rho;
            m.mass += wr;
            m.moment[0] += wr * u[0];
            m.moment[1] += wr * u[1];
            m.energy += wr * distance * distance;
        }
    }
    m
}
