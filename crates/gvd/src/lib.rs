//! `gvd`: the exact geodesic Voronoi diagram of sites on a triangle mesh, its cells as
//! exact pieces of mesh triangles, and its dual (the intrinsic Delaunay triangulation of
//! the sites).
//!
//! Input: a [`halfedge::Mesh`] with its [`halfedge::IntrinsicGeometry`] and an
//! [`ich::DistanceField`] from the sites, propagated in one run **with kept windows**
//! ([`ich::Options::keep_windows`]). [`compute`] then:
//!
//! 1. labels every vertex with its nearest site;
//! 2. on every edge where the nearest site changes, finds the bisector point by bisecting
//!    the nearest-site label of the field's exact point distances to rounding (never by
//!    interpolating vertex distances), sampling each edge so that a cell crossing an edge
//!    between two same-labelled ends is found too (more densely wherever a site that is
//!    nearest at neither of two neighbouring samples comes close enough to the nearest
//!    distance at both to be nearest somewhere between them);
//! 3. inside each face, from the label sequence around its boundary: one cell (the face
//!    is a piece), two cells (one bisector curve, a line or hyperbola piece per window
//!    pair, represented by exact points on it refined until every chord is within
//!    [`Options::chord_tolerance`] of the curve), or three or more cells (branch points
//!    solved by Newton's method on the three exact distance functions, from several starts
//!    in the order of their residuals, each accepted only as a true tie of its three sites
//!    as the nearest ones; where a site's candidate is missing on part of the neighbourhood
//!    (its window pruned along a ray through the junction), Newton runs instead on each
//!    site's distance frozen as the one unfolded path `σ + |x − S|` it has at the bisector
//!    points, and the solution is checked the same way on the true distances; with more
//!    than three cells the network is built ear by ear, each
//!    ear a branch point of three consecutive cells that solves, and bays of a cell between
//!    two of another joined by a curve). Where
//!    the labels pair up in more than one way (the same two cells crossing the face twice:
//!    a thin band of one, or two bays of it), each pairing is traced and the first whose
//!    curves can be followed and have the right cell on either side is kept. A face
//!    holding more, or whose curves do not check out, is split at its centroid into three
//!    triangles solved the same way (never splitting the face's own edges, so
//!    neighbouring faces agree point for point);
//! 4. assembles cells (area, pieces, boundary loops, Euler characteristic, disk test) and
//!    offers the dual ([`Diagram::dual`]) with a typed validity report.
//!
//! Faces whose kept windows and corners all come from one site are one piece without any
//! evaluation, so the cost is concentrated on the faces the bisectors cross.
//!
//! ```
//! use halfedge::{FaceId, SurfacePoint, TriangleSoup};
//! use ich::{GeodesicSolver, Options};
//! // A flat 2 x 1 rectangle, two sites: the bisector is the line x = 1.
//! let soup = TriangleSoup::from_positions(
//!     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0],
//!       [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [2.0, 1.0, 0.0]],
//!     vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]],
//! );
//! let (mesh, geometry) = soup.to_mesh()?;
//! let sites = [
//!     SurfacePoint::new(&mesh, FaceId(0), [0.5, 0.25, 0.25])?,
//!     SurfacePoint::new(&mesh, FaceId(2), [0.25, 0.5, 0.25])?,
//! ];
//! let options = Options { keep_windows: true, ..Options::default() };
//! let field = GeodesicSolver::new(&mesh, &geometry).solve(&sites, &options)?;
//! let diagram = gvd::compute(&mesh, &geometry, &field, &gvd::Options::default())?;
//! let total: f64 = diagram.cells.iter().map(|c| c.area).sum();
//! assert!((total - 2.0).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod adjacency;
mod assemble;
mod dual;
mod edge;
mod eval;
mod face;

pub use adjacency::greedy_coloring;
pub use dual::{Dual, DualProblem};

use eval::Eval;
use face::{FaceCtx, FaceOut, FacePoint, PointId, SiteSwitch};
use halfedge::{EdgeId, FaceId, IntrinsicGeometry, Location, Mesh, SurfacePoint};
use ich::DistanceField;
use rayon::prelude::*;
use rustc_hash::FxHashMap as HashMap;

/// Label of a vertex, face or piece that no site reaches (another component).
pub const UNREACHED: u32 = u32::MAX;

/// Settings of the diagram extraction.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Largest distance between a chord of a bisector polyline and the curve, relative to
    /// the mesh's mean edge length.
    pub chord_tolerance: f64,
    /// Points sampled inside each segment a face split adds when looking for label
    /// changes, besides its ends; more are added between two samples where another cell
    /// could lie unseen (at most 96 per segment). (Mesh edges need none: their bisector
    /// points come exactly from the candidate paths along them.)
    pub edge_samples: usize,
    /// How many times a face may be split at a centroid before its remaining triangles are
    /// labelled by their centroid (counted in [`Stats::approximate_triangles`]). Default 9:
    /// only a triangle that fits no pattern splits again, so a deeper limit costs nothing
    /// where the diagram is solved sooner (most faces need no split); 6 left triangles
    /// unsolved with several hundred sites in one face (10,000 sites on a 12-triangle cube).
    pub max_depth: u32,
    /// Give up at this instant with [`Error::Deadline`] (checked before each edge and
    /// face): a bound on the work of one call. `None` (the default): no limit.
    pub deadline: Option<std::time::Instant>,
    /// Give up with [`Error::Interrupted`] once this token is triggered (looked at as often
    /// as the deadline). `None` (the default): never.
    pub interrupt: Option<ich::Interrupt>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            chord_tolerance: 1e-6,
            edge_samples: 7,
            max_depth: 9,
            deadline: None,
            interrupt: None,
        }
    }
}

/// Why a diagram cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The distance field was computed without kept windows.
    #[error("the distance field has no kept windows (propagate with keep_windows = true)")]
    NoWindows,
    /// The chord tolerance is not finite and positive.
    #[error("invalid diagram option: chord_tolerance {chord_tolerance} (must be > 0)")]
    InvalidChordTolerance {
        /// The value given.
        chord_tolerance: f64,
    },
    /// The refinement depth is above 12.
    #[error("invalid diagram option: max_depth {max_depth} (at most 12)")]
    InvalidMaxDepth {
        /// The value given.
        max_depth: u32,
    },
    /// The extraction reached [`Options::deadline`] before it was complete (nothing is
    /// returned).
    #[error("stopped at the deadline before the diagram was complete")]
    Deadline,
    /// [`Options::interrupt`] was triggered before the extraction was complete (nothing
    /// is returned).
    #[error("interrupted before the diagram was complete")]
    Interrupted,
}

/// A triangle inside one face and one cell: the unit the later stages integrate over.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// The mesh face it lies in.
    pub face: FaceId,
    /// Its corners' barycentric coordinates in that face, counter-clockwise.
    pub bary: [[f64; 3]; 3],
    /// Its corners as indices into [`Diagram::points`].
    pub points: [u32; 3],
    /// The cell (site index), or [`UNREACHED`].
    pub cell: u32,
    /// Its area.
    pub area: f64,
}

impl Piece {
    /// The piece's centroid, as a point of its face.
    pub fn centroid(&self) -> SurfacePoint {
        SurfacePoint {
            face: self.face,
            bary: std::array::from_fn(|j| {
                (self.bary[0][j] + self.bary[1][j] + self.bary[2][j]) / 3.0
            }),
        }
    }
}

/// A Voronoi vertex: a point equidistant to three (or more) sites.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchPoint {
    /// Index into [`Diagram::points`].
    pub point: u32,
    /// The sites around it, counter-clockwise.
    pub sites: Vec<u32>,
    /// Whether it was solved exactly (false: a triangle at the split limit holding
    /// several cells, placed at its centroid).
    pub exact: bool,
}

/// A piece of bisector inside one face, as a polyline of diagram points.
#[derive(Clone, Debug, PartialEq)]
pub struct Bisector {
    /// The cell on its left (walking along `points`).
    pub left: u32,
    /// The cell on its right.
    pub right: u32,
    /// Indices into [`Diagram::points`]; the ends are on face edges or branch points.
    pub points: Vec<u32>,
}

/// One site's region.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Cell {
    /// Its area.
    pub area: f64,
    /// Indices into [`Diagram::pieces`].
    pub pieces: Vec<u32>,
    /// Its boundary loops, each counter-clockwise around the cell (the cell on the left),
    /// as indices into [`Diagram::points`].
    pub boundary: Vec<Vec<u32>>,
    /// The branch points on its boundary (indices into [`Diagram::branch_points`]).
    pub corners: Vec<u32>,
    /// V − E + F of its pieces.
    pub euler_characteristic: i64,
    /// Whether the cell is a topological disk: one boundary loop and χ = 1.
    pub is_disk: bool,
}

/// Counters of one extraction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Faces where more than one site has candidate paths.
    pub mixed_faces: usize,
    /// Centroid splits made.
    pub splits: usize,
    /// Triangles labelled by their centroid at the split limit (not exact).
    pub approximate_triangles: usize,
}

/// The geodesic Voronoi diagram.
#[derive(Clone, Debug)]
pub struct Diagram {
    /// The sites, as in the distance field.
    pub sites: Vec<SurfacePoint>,
    /// Every point the pieces, bisectors and branch points use.
    pub points: Vec<SurfacePoint>,
    /// Nearest site of every vertex ([`UNREACHED`] if none).
    pub vertex_cell: Vec<u32>,
    /// The cell holding the largest part of every face.
    pub face_cell: Vec<u32>,
    /// The pieces, face by face.
    pub pieces: Vec<Piece>,
    /// Voronoi vertices.
    pub branch_points: Vec<BranchPoint>,
    /// Bisector polylines, face by face.
    pub bisectors: Vec<Bisector>,
    /// One cell per site.
    pub cells: Vec<Cell>,
    /// Pairs of sites at the same location (the second has an empty cell).
    pub coincident_sites: Vec<[u32; 2]>,
    /// Counters.
    pub stats: Stats,
}

impl Diagram {
    /// Sites whose cell is empty (covered by a coincident or nearer site).
    pub fn empty_cells(&self) -> Vec<u32> {
        (0..self.cells.len() as u32)
            .filter(|&i| self.cells[i as usize].pieces.is_empty())
            .collect()
    }

    /// Sites whose non-empty cell is not a topological disk.
    pub fn non_disk_cells(&self) -> Vec<u32> {
        (0..self.cells.len() as u32)
            .filter(|&i| {
                let c = &self.cells[i as usize];
                !c.pieces.is_empty() && !c.is_disk
            })
            .collect()
    }

    /// A cell's boundary loops as surface points.
    pub fn boundary_points(&self, cell: u32) -> Vec<Vec<SurfacePoint>> {
        self.cells[cell as usize]
            .boundary
            .iter()
            .map(|l| l.iter().map(|&p| self.points[p as usize]).collect())
            .collect()
    }
}

fn edge_key(mesh: &Mesh, s: &SurfacePoint) -> Option<(EdgeId, f64)> {
    let (h, t) = s.as_edge(mesh)?;
    let e = mesh.edge(h);
    let c = mesh.edge_halfedge(e);
    Some((e, if c == h { t } else { 1.0 - t }))
}

/// Computes the diagram of the field's sources.
///
/// The steps: the options checked, the tolerances scaled to the mesh, every vertex
/// labelled by its nearest site, the mixed faces found, the bisector points on the edges
/// next to them, every face cut into pieces, the pieces assembled, the cells gathered,
/// and coincident sites listed.
///
/// # Errors
/// [`Error::NoWindows`] when the field has no kept windows; [`Error::InvalidChordTolerance`],
/// [`Error::InvalidMaxDepth`].
pub fn compute(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    field: &DistanceField,
    options: &Options,
) -> Result<Diagram, Error> {
    check_options(field, options)?;
    let sites = field.sources().to_vec();
    let n_sites = sites.len();
    let tolerances = Tolerances::new(geometry.mean_edge_length(), options);
    let vertex_cell: Vec<u32> = mesh
        .vertices()
        .map(|v| field.nearest_source(v).map_or(UNREACHED, |k| k as u32))
        .collect();
    let mixed = mixed_faces(mesh, field);
    let located = SitesOnSimplices::of(mesh, &sites);
    let input = Input {
        mesh,
        geometry,
        field,
        vertex_cell: &vertex_cell,
        mixed: &mixed,
        located: &located,
        tolerances,
        deadline: options.deadline,
        interrupt: options.interrupt.as_ref(),
    };
    let (edge_switches, edge_ties) = edge_switches(&input);
    // The vertices of those edges: a tie along an edge reaches the faces around its ends.
    let mut vertex_ties = vec![false; mesh.n_vertices()];
    for e in mesh.edges().filter(|e| edge_ties[e.idx()]) {
        for v in mesh.edge_vertices(e) {
            vertex_ties[v.idx()] = true;
        }
    }
    if input.past_deadline() {
        return Err(input.given_up());
    }
    let outs = face_outs(&input, &edge_switches, &vertex_ties, options.max_depth);
    if input.past_deadline() {
        return Err(input.given_up());
    }

    let switch_counts: Vec<usize> = edge_switches.iter().map(Vec::len).collect();
    let assemble::Assembled {
        points,
        pieces,
        branch_points,
        bisectors,
        face_cell,
        mut stats,
    } = assemble::assemble(mesh, geometry, &outs, &switch_counts);
    stats.mixed_faces = mixed.iter().filter(|&&m| m).count();
    let cells = cells(n_sites, &pieces, &branch_points);
    let coincident_sites = coincident_sites(mesh, &sites);
    Ok(Diagram {
        sites,
        points,
        vertex_cell,
        face_cell,
        pieces,
        branch_points,
        bisectors,
        cells,
        coincident_sites,
        stats,
    })
}

/// Checks that the field kept its windows and that the options are in range.
fn check_options(field: &DistanceField, options: &Options) -> Result<(), Error> {
    if !field.has_windows() {
        return Err(Error::NoWindows);
    }
    if !(options.chord_tolerance > 0.0) || !options.chord_tolerance.is_finite() {
        return Err(Error::InvalidChordTolerance {
            chord_tolerance: options.chord_tolerance,
        });
    }
    if options.max_depth > 12 {
        return Err(Error::InvalidMaxDepth {
            max_depth: options.max_depth,
        });
    }
    Ok(())
}

/// The tolerances of one computation, scaled by the mesh's mean edge length.
#[derive(Clone, Copy, Debug)]
struct Tolerances {
    /// Largest allowed distance between a chord's midpoint and the bisector.
    chord: f64,
    /// Tolerance on distance ties.
    tie: f64,
    /// Samples per segment: [`Options::edge_samples`] plus one.
    samples: usize,
    /// Margin of an edge's bound over a candidate's evaluation: rounding between the two
    /// is far below it.
    bound_margin: f64,
}

impl Tolerances {
    /// The tolerances of `options` on a mesh of mean edge length `edge_len`.
    fn new(edge_len: f64, options: &Options) -> Tolerances {
        Tolerances {
            chord: options.chord_tolerance * edge_len,
            tie: 1e-10 * edge_len,
            samples: options.edge_samples + 1,
            bound_margin: 1e-9 * edge_len,
        }
    }
}

/// Faces where more than one site has candidates.
fn mixed_faces(mesh: &Mesh, field: &DistanceField) -> Vec<bool> {
    (0..mesh.n_faces())
        .into_par_iter()
        .map_init(Vec::new, |buf, f| {
            field.face_candidate_sources(mesh, FaceId(f as u32), buf);
            buf.len() > 1
        })
        .collect()
}

/// The sites that lie on edges and inside faces (sites on vertices need nothing more).
struct SitesOnSimplices {
    /// Edges holding a site.
    edges: rustc_hash::FxHashSet<u32>,
    /// Per face holding sites inside: each site's index and barycentric coordinates.
    faces: HashMap<u32, Vec<(u32, [f64; 3])>>,
}

impl SitesOnSimplices {
    /// Where `sites` lie.
    fn of(mesh: &Mesh, sites: &[SurfacePoint]) -> SitesOnSimplices {
        let mut edges: rustc_hash::FxHashSet<u32> = Default::default();
        let mut faces: HashMap<u32, Vec<(u32, [f64; 3])>> = HashMap::default();
        for (k, s) in sites.iter().enumerate() {
            match s.location(mesh) {
                Location::Edge(..) => {
                    if let Some((e, _)) = edge_key(mesh, s) {
                        edges.insert(e.0);
                    }
                }
                Location::Face(f, b) => faces.entry(f.0).or_default().push((k as u32, b)),
                Location::Vertex(_) => {}
            }
        }
        SitesOnSimplices { edges, faces }
    }
}

/// What the per-edge and per-face steps read.
struct Input<'a> {
    mesh: &'a Mesh,
    geometry: &'a IntrinsicGeometry,
    field: &'a DistanceField,
    /// Nearest site of every vertex.
    vertex_cell: &'a [u32],
    /// Per face, whether more than one site has candidates there.
    mixed: &'a [bool],
    located: &'a SitesOnSimplices,
    tolerances: Tolerances,
    /// [`Options::deadline`].
    deadline: Option<std::time::Instant>,
    /// [`Options::interrupt`].
    interrupt: Option<&'a ich::Interrupt>,
}

impl<'a> Input<'a> {
    /// A fresh evaluator of the field.
    fn evaluator(&self) -> Eval<'a> {
        Eval::new(self.mesh, self.geometry, self.field)
    }

    /// Whether the deadline has passed or the interrupt was triggered (the edges and
    /// faces left are then skipped, and `compute` gives up).
    fn past_deadline(&self) -> bool {
        self.interrupt.is_some_and(ich::Interrupt::is_triggered)
            || self
                .deadline
                .is_some_and(|d| std::time::Instant::now() >= d)
    }

    /// Why `compute` gave up: the interrupt, else the deadline.
    fn given_up(&self) -> Error {
        if self.interrupt.is_some_and(ich::Interrupt::is_triggered) {
            Error::Interrupted
        } else {
            Error::Deadline
        }
    }
}

/// One edge's bisector points: `(parameter, site before, site after)` along its canonical
/// half-edge.
type EdgeSwitches = Vec<(f64, u32, u32)>;

/// Bisector points on every edge next to a mixed face, along its canonical half-edge:
/// the site changes of the lower envelope of the candidate paths along it, exactly
/// (`edge.rs`), as `(parameter, site before, site after)`. Evaluators live per worker
/// across items: their cached face candidates (a function of the face alone) serve the
/// next edge or face of the same face. With them, per edge, whether two sites have paths
/// of the same function along it (a bisector on the edge, [`edge::switches`]).
fn edge_switches(input: &Input<'_>) -> (Vec<EdgeSwitches>, Vec<bool>) {
    let Input {
        mesh,
        geometry,
        field,
        vertex_cell,
        mixed,
        located,
        tolerances,
        ..
    } = *input;
    (0..mesh.n_edges())
        .into_par_iter()
        .map_init(
            || {
                let mut scratch = edge::Scratch::default();
                scratch.deadline = input.deadline;
                scratch.interrupt = input.interrupt.cloned();
                (input.evaluator(), Vec::new(), scratch)
            },
            |(ev, paths, scratch), e| {
                let e = EdgeId(e as u32);
                let h = mesh.edge_halfedge(e);
                let twin = mesh.twin(h);
                if input.past_deadline() {
                    return (Vec::new(), false);
                }
                let any_mixed =
                    mixed[h.face().idx()] || twin.is_some_and(|t| mixed[t.face().idx()]);
                if !any_mixed {
                    return (Vec::new(), false);
                }
                let la = vertex_cell[mesh.tail(h).idx()];
                let lb = vertex_cell[mesh.tip(h).idx()];
                // An edge provably inside one cell has no bisector point.
                if la == lb
                    && la != UNREACHED
                    && !located.edges.contains(&e.0)
                    && ev.edge_in_one_cell(h, twin, la, tolerances.bound_margin)
                {
                    return (Vec::new(), false);
                }
                let length = geometry.halfedge_length(mesh, h);
                field.edge_paths(mesh, geometry, h, paths);
                let mut out = Vec::new();
                let tied = edge::switches(
                    paths,
                    length,
                    [la, lb],
                    tolerances.tie,
                    UNREACHED,
                    scratch,
                    &mut out,
                );
                (out, tied)
            },
        )
        .unzip()
}

/// Every face cut into pieces, in order: a face with no bisector point on its sides, one
/// label at its corners and no site inside is one piece of that cell; any other face is
/// refined from its corners and the switches on its sides.
fn face_outs(
    input: &Input<'_>,
    edge_switches: &[EdgeSwitches],
    vertex_ties: &[bool],
    max_depth: u32,
) -> Vec<FaceOut> {
    let Input {
        mesh,
        geometry,
        vertex_cell,
        located,
        tolerances,
        ..
    } = *input;
    (0..mesh.n_faces())
        .into_par_iter()
        .map_init(
            || input.evaluator(),
            |ev, fi| {
                let f = FaceId(fi as u32);
                if input.past_deadline() {
                    return FaceOut::default();
                }
                let corners_v = mesh.face_vertices(f);
                let mut corners = [FacePoint {
                    bary: [0.0; 3],
                    key: PointId::Vertex(0),
                }; 3];
                let mut labels = corners_v.map(|v| vertex_cell[v.idx()]);
                let no_switch =
                    (0..3).all(|k| edge_switches[mesh.edge(f.halfedge(k)).idx()].is_empty());
                if no_switch
                    && labels[0] != UNREACHED
                    && labels.iter().all(|&l| l == labels[0])
                    && !located.faces.contains_key(&f.0)
                {
                    return FaceOut {
                        whole: Some(labels[0]),
                        ..FaceOut::default()
                    };
                }
                for k in 0..3 {
                    let mut b = [0.0; 3];
                    b[k] = 1.0;
                    corners[k] = FacePoint {
                        bary: b,
                        key: PointId::Vertex(corners_v[k].0),
                    };
                }
                let mut edges: [Vec<SiteSwitch>; 3] =
                    std::array::from_fn(|k| side_switches(mesh, f, k, edge_switches));
                let mut ctx = FaceCtx {
                    ev,
                    f,
                    layout: geometry.face_layout(mesh, f),
                    chord_tol: tolerances.chord,
                    tie_tol: tolerances.tie,
                    max_depth,
                    samples: tolerances.samples,
                    sites_inside: located.faces.get(&f.0).cloned().unwrap_or_default(),
                    out: FaceOut::default(),
                };
                if corners_v.iter().any(|v| vertex_ties[v.idx()]) {
                    ctx.resolve_edge_ties(&corners, &mut labels, &mut edges);
                }
                ctx.triangle(corners, labels, edges, 0);
                ctx.out
            },
        )
        .collect()
}

/// The bisector points on side `k` of face `f`, in the side's direction: its edge's
/// switches, turned around (parameters and sites before and after) when the side runs
/// against the edge's canonical half-edge.
fn side_switches(
    mesh: &Mesh,
    f: FaceId,
    k: usize,
    edge_switches: &[EdgeSwitches],
) -> Vec<SiteSwitch> {
    let h = f.halfedge(k);
    let e = mesh.edge(h);
    let canonical = mesh.edge_halfedge(e) == h;
    let list = &edge_switches[e.idx()];
    let mut v: Vec<SiteSwitch> = list
        .iter()
        .enumerate()
        .map(|(i, &(t, before, after))| {
            let s = if canonical { t } else { 1.0 - t };
            let mut bary = [0.0; 3];
            bary[k] = 1.0 - s;
            bary[(k + 1) % 3] = s;
            let (before, after) = if canonical {
                (before, after)
            } else {
                (after, before)
            };
            SiteSwitch {
                s,
                pt: FacePoint {
                    bary,
                    key: PointId::Edge(e.0, i as u32),
                },
                before,
                after,
            }
        })
        .collect();
    if !canonical {
        v.reverse();
    }
    v
}

/// The cells of `n_sites` sites: each one's pieces (in order), area and topology.
fn cells(n_sites: usize, pieces: &[Piece], branch_points: &[BranchPoint]) -> Vec<Cell> {
    let mut cells = vec![Cell::default(); n_sites];
    let mut count = vec![0usize; n_sites];
    for p in pieces {
        if let Some(c) = count.get_mut(p.cell as usize) {
            *c += 1;
        }
    }
    for (cell, &n) in cells.iter_mut().zip(&count) {
        cell.pieces.reserve_exact(n);
    }
    for (i, p) in pieces.iter().enumerate() {
        if (p.cell as usize) < n_sites {
            let c = &mut cells[p.cell as usize];
            c.area += p.area;
            c.pieces.push(i as u32);
        }
    }
    let point_branch: HashMap<u32, u32> = branch_points
        .iter()
        .enumerate()
        .map(|(i, b)| (b.point, i as u32))
        .collect();
    cells.par_iter_mut().for_each(|cell| {
        topology(cell, pieces, &point_branch);
    });
    cells
}

/// Pairs `[first, later]` of sites at the same location, by the same canonical keys as
/// the points.
fn coincident_sites(mesh: &Mesh, sites: &[SurfacePoint]) -> Vec<[u32; 2]> {
    let mut seen: HashMap<(u8, u32, u64, u64), u32> = HashMap::default();
    let mut coincident_sites = Vec::new();
    for (k, s) in sites.iter().enumerate() {
        let key = match s.location(mesh) {
            Location::Vertex(v) => (0, v.0, 0, 0),
            Location::Edge(..) => {
                let (e, t) = edge_key(mesh, s).unwrap_or((EdgeId(0), 0.0));
                (1, e.0, t.to_bits(), 0)
            }
            Location::Face(f, b) => (2, f.0, b[1].to_bits(), b[2].to_bits()),
        };
        if let Some(&first) = seen.get(&key) {
            coincident_sites.push([first, k as u32]);
        } else {
            seen.insert(key, k as u32);
        }
    }
    coincident_sites
}

/// Boundary loops, Euler characteristic and disk test of one cell from its pieces.
fn topology(cell: &mut Cell, pieces: &[Piece], point_branch: &HashMap<u32, u32>) {
    if cell.pieces.is_empty() {
        return;
    }
    // Directed piece edges as `a << 32 | b`, so that their order is that of the pairs.
    let mut directed: Vec<u64> = Vec::with_capacity(3 * cell.pieces.len());
    let mut faces = 0i64;
    for &pi in &cell.pieces {
        let p = &pieces[pi as usize].points;
        if p[0] == p[1] || p[1] == p[2] || p[0] == p[2] {
            continue;
        }
        faces += 1;
        for k in 0..3 {
            directed.push(u64::from(p[k]) << 32 | u64::from(p[(k + 1) % 3]));
        }
    }
    directed.sort_unstable();
    directed.dedup();
    let has = |e: u64| directed.binary_search(&e).is_ok();
    let reverse = |e: u64| e.rotate_right(32);
    // Every corner of a piece starts one of its edges, so the distinct starts of the
    // sorted edges are the cell's points.
    let n_verts = directed
        .iter()
        .enumerate()
        .filter(|&(i, &e)| i == 0 || directed[i - 1] >> 32 != e >> 32)
        .count();
    // Boundary edges (no reverse), in order, so grouped by their start.
    let boundary: Vec<(u32, u32)> = directed
        .iter()
        .copied()
        .filter(|&e| !has(reverse(e)))
        .map(|e| ((e >> 32) as u32, e as u32))
        .collect();
    // An edge with its reverse counts twice among the directed ones, a boundary edge once.
    let n_undirected = (directed.len() + boundary.len()) / 2;
    let mut used = vec![false; boundary.len()];
    let mut loops = Vec::new();
    for first in 0..boundary.len() {
        if used[first] {
            continue;
        }
        used[first] = true;
        let start = boundary[first].0;
        let mut lp = vec![start];
        let mut cur = boundary[first].1;
        let mut guard = 0;
        while cur != start && guard <= boundary.len() {
            guard += 1;
            lp.push(cur);
            let lo = boundary.partition_point(|e| e.0 < cur);
            let Some(k) = (lo..boundary.len())
                .take_while(|&k| boundary[k].0 == cur)
                .find(|&k| !used[k])
            else {
                break;
            };
            used[k] = true;
            cur = boundary[k].1;
        }
        loops.push(lp);
    }
    cell.euler_characteristic = n_verts as i64 - n_undirected as i64 + faces;
    cell.is_disk = loops.len() == 1 && cell.euler_characteristic == 1;
    let mut corners: Vec<u32> = loops
        .iter()
        .flatten()
        .filter_map(|p| point_branch.get(p).copied())
        .collect();
    corners.dedup();
    cell.corners = corners;
    cell.boundary = loops;
}
