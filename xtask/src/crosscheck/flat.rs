//! On a planar mesh the geodesic Voronoi diagram is the Euclidean one: each site's cell is
//! its Euclidean Voronoi cell clipped to the mesh's rectangle, whose area, centroid and
//! second moment about the site have closed forms. `cvt_opt::evaluate` must give them as
//! mass, moment (a tangent vector at the site, turned into the plane through the site's
//! tangent frame) and energy, and the Lloyd step `expmap::exp_map(site, moment / mass)`
//! must land on the centroid.

use super::{Inputs, Row, guarded, uniform_sites};
use anyhow::{Result, ensure};
use glam::DVec3;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint, TangentFrame};

/// Everything here is exact up to rounding: the pieces are exact polygons of the straight
/// bisectors, and the degree-2 rule integrates the quadratic `|y − s|²` exactly.
const TOL: f64 = 1e-12;

/// Site sets on each grid: (count, seed).
const SITE_SETS: [(usize, u64); 2] = [(12, 3), (60, 5)];

pub fn rows(inputs: &Inputs) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for name in ["flat_grid", "flat_grid_jittered"] {
        rows.extend(guarded("flat Voronoi", name, || grid(inputs, name)));
    }
    Ok(rows)
}

/// Area, centroid and second moment of a convex polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolygonMoments {
    /// Area.
    pub area: f64,
    /// Centroid.
    pub centroid: [f64; 2],
    /// `∫ |y − about|² dy`, the polar second moment about the given point.
    pub polar: f64,
}

/// The Euclidean Voronoi cell of `sites[i]` inside the rectangle `[lo, hi]`, by clipping the
/// rectangle with the half-plane of every other site (Sutherland–Hodgman), counter-clockwise.
pub fn clipped_voronoi_cell(
    lo: [f64; 2],
    hi: [f64; 2],
    sites: &[[f64; 2]],
    i: usize,
) -> Vec<[f64; 2]> {
    let mut poly = vec![lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]];
    let p = sites[i];
    for (j, q) in sites.iter().enumerate() {
        if j == i || poly.is_empty() {
            continue;
        }
        // Keep y with (y − m)·(q − p) ≤ 0, m the midpoint of p and q.
        let n = [q[0] - p[0], q[1] - p[1]];
        let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let f = |y: [f64; 2]| (y[0] - m[0]) * n[0] + (y[1] - m[1]) * n[1];
        let mut out = Vec::with_capacity(poly.len() + 1);
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let (fa, fb) = (f(a), f(b));
            if fa <= 0.0 {
                out.push(a);
            }
            if (fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0) {
                let t = fa / (fa - fb);
                out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
        }
        poly = out;
    }
    poly
}

/// Area, centroid and polar second moment about `about` of a simple counter-clockwise
/// polygon, by the fan of triangles (about, a, b) over its edges: a triangle with corners
/// 0, u, v has `∫ |y|² = area · (|u|² + |v|² + u·v) / 6` and centroid `(u + v) / 3`.
pub fn polygon_moments(poly: &[[f64; 2]], about: [f64; 2]) -> PolygonMoments {
    let (mut area, mut cx, mut cy, mut polar) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        let u = [a[0] - about[0], a[1] - about[1]];
        let v = [b[0] - about[0], b[1] - about[1]];
        let t = 0.5 * (u[0] * v[1] - u[1] * v[0]);
        area += t;
        cx += t * (u[0] + v[0]) / 3.0;
        cy += t * (u[1] + v[1]) / 3.0;
        polar += t
            * (u[0] * u[0] + u[1] * u[1] + v[0] * v[0] + v[1] * v[1] + u[0] * v[0] + u[1] * v[1])
            / 6.0;
    }
    let centroid = if area > 0.0 {
        [about[0] + cx / area, about[1] + cy / area]
    } else {
        about
    };
    PolygonMoments {
        area,
        centroid,
        polar,
    }
}

/// A tangent vector at `p` (in its frame, [`halfedge::tangent`]) as a 3D vector.
fn tangent_to_3d(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    positions: &[DVec3],
    p: &SurfacePoint,
    v: [f64; 2],
) -> Option<DVec3> {
    match p.tangent_frame(mesh, geometry) {
        TangentFrame::Face(f) => {
            let (h0, h1) = (f.halfedge(0), f.halfedge(1));
            let a = positions[mesh.tail(h0).idx()];
            let b = positions[mesh.tip(h0).idx()];
            let c = positions[mesh.tip(h1).idx()];
            let ex = (b - a).normalize();
            let ey = (b - a).cross(c - a).normalize().cross(ex);
            Some(ex * v[0] + ey * v[1])
        }
        TangentFrame::Vertex { vertex, scale } => {
            // Angle 0 along the first outgoing half-edge, counter-clockwise about the
            // normal of its face, frame angles = actual angles × scale.
            let h = mesh.outgoing(vertex).next()?;
            let f = h.face();
            let (g0, g1) = (f.halfedge(0), f.halfedge(1));
            let n = (positions[mesh.tip(g0).idx()] - positions[mesh.tail(g0).idx()])
                .cross(positions[mesh.tip(g1).idx()] - positions[mesh.tail(g0).idx()])
                .normalize();
            let ex = (positions[mesh.tip(h).idx()] - positions[vertex.idx()]).normalize();
            let ey = n.cross(ex);
            let r = v[0].hypot(v[1]);
            let angle = v[1].atan2(v[0]) / scale;
            Some(r * (ex * angle.cos() + ey * angle.sin()))
        }
    }
}

/// Worst errors over the cells of one grid.
#[derive(Default)]
struct Worst {
    area: f64,
    centroid: f64,
    energy: f64,
    lloyd: f64,
    cells: usize,
}

fn nan_max(a: f64, b: f64) -> f64 {
    if b.is_nan() { f64::INFINITY } else { a.max(b) }
}

fn grid(inputs: &Inputs, name: &str) -> Result<Vec<Row>> {
    let m = inputs.fixture(name)?;
    let (mesh, geometry, pos) = (&m.mesh, &m.geometry, &m.positions);
    ensure!(
        pos.iter().all(|p| p.z == 0.0),
        "{name} is not in the plane z = 0"
    );
    let lo = [
        pos.iter().map(|p| p.x).fold(f64::INFINITY, f64::min),
        pos.iter().map(|p| p.y).fold(f64::INFINITY, f64::min),
    ];
    let hi = [
        pos.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max),
        pos.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max),
    ];
    // The mesh must be exactly its bounding rectangle (corners fixed, sides straight).
    let rect_area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    ensure!(
        (geometry.total_area() - rect_area).abs() <= 1e-12 * rect_area,
        "{name}: area {} is not its bounding rectangle's {rect_area}",
        geometry.total_area()
    );
    let mut w = Worst::default();
    for (n, seed) in SITE_SETS {
        let sites = uniform_sites(mesh, geometry, n, seed);
        let mut solver = ich::GeodesicSolver::new(mesh, geometry);
        let ev = cvt_opt::evaluate(
            mesh,
            geometry,
            &mut solver,
            &sites,
            None,
            &gvd::Options::default(),
        )?;
        let s2: Vec<[f64; 2]> = sites
            .iter()
            .map(|s| {
                let p = s.position(mesh, pos);
                [p.x, p.y]
            })
            .collect();
        for (i, site) in sites.iter().enumerate() {
            let exact = polygon_moments(&clipped_voronoi_cell(lo, hi, &s2, i), s2[i]);
            let size = exact.area.sqrt();
            let cell = &ev.cells[i];
            // Area: the diagram's cell and the integrated mass.
            w.area = nan_max(
                w.area,
                (ev.diagram.cells[i].area - exact.area).abs() / exact.area,
            );
            w.area = nan_max(w.area, (cell.mass - exact.area).abs() / exact.area);
            // Centroid from the tangent moment, in the plane.
            let c = exact.centroid;
            let c3 = DVec3::new(c[0], c[1], 0.0);
            let s3 = site.position(mesh, pos);
            let centre = cell.center();
            let got =
                tangent_to_3d(mesh, geometry, pos, site, centre).map_or(DVec3::NAN, |v| s3 + v);
            w.centroid = nan_max(w.centroid, got.distance(c3) / size);
            // Second moment about the site.
            w.energy = nan_max(w.energy, (cell.energy - exact.polar).abs() / exact.polar);
            // The Lloyd step: the exp map along the centre lands on the centroid (a convex
            // cell holds the segment from its site to its centroid).
            let trace = expmap::exp_map(mesh, geometry, site, centre);
            let end = if trace.hit_boundary {
                DVec3::NAN
            } else {
                trace.end.position(mesh, pos)
            };
            w.lloyd = nan_max(w.lloyd, end.distance(c3) / size);
            w.cells += 1;
        }
    }
    let n = format!("{} cells", w.cells);
    Ok(vec![
        Row::new(
            "flat cells = Euclidean: area & mass (rel)",
            name,
            n.clone(),
            w.area,
            TOL,
        ),
        Row::new(
            "flat cells = Euclidean: centroid from moment (/√area)",
            name,
            n.clone(),
            w.centroid,
            TOL,
        ),
        Row::new(
            "flat cells = Euclidean: energy = 2nd moment (rel)",
            name,
            n.clone(),
            w.energy,
            TOL,
        ),
        Row::new(
            "flat Lloyd step exp(c) = centroid (/√area)",
            name,
            n,
            w.lloyd,
            TOL,
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-15 * b.abs().max(1.0)
    }

    #[test]
    fn two_sites_in_a_square_give_two_rectangles_of_known_moments() {
        // Unit square, sites (0.2, 0.5) and (0.6, 0.5): the bisector is x = 0.4.
        let sites = [[0.2, 0.5], [0.6, 0.5]];
        let left = clipped_voronoi_cell([0.0, 0.0], [1.0, 1.0], &sites, 0);
        let right = clipped_voronoi_cell([0.0, 0.0], [1.0, 1.0], &sites, 1);
        assert_eq!(left.len(), 4);
        assert_eq!(right.len(), 4);
        let l = polygon_moments(&left, sites[0]);
        let r = polygon_moments(&right, sites[1]);
        // A w × h rectangle about a point at offset d from its centre: area (w² + h²) / 12
        // + area · |d|² (parallel axes).
        assert!(close(l.area, 0.4) && close(r.area, 0.6));
        assert!(close(l.centroid[0], 0.2) && close(l.centroid[1], 0.5));
        assert!(close(r.centroid[0], 0.7) && close(r.centroid[1], 0.5));
        assert!(close(l.polar, 0.4 * (0.16 + 1.0) / 12.0));
        assert!(close(r.polar, 0.6 * ((0.36 + 1.0) / 12.0 + 0.01)));
    }

    #[test]
    fn a_site_alone_keeps_the_rectangle_and_three_sites_tile_it() {
        let cell = clipped_voronoi_cell([0.0, 0.0], [2.0, 1.0], &[[0.5, 0.25]], 0);
        let m = polygon_moments(&cell, [0.5, 0.25]);
        // Polar moment of the 2 × 1 rectangle about its centre (1, 0.5), shifted by
        // |(0.5, 0.25)|² = 0.3125 per unit area.
        assert!(close(m.area, 2.0));
        assert!(close(m.polar, 2.0 * (5.0 / 12.0 + 0.3125)));
        let sites = [[0.3, 0.2], [1.7, 0.4], [0.9, 0.8]];
        let total: f64 = (0..3)
            .map(|i| {
                polygon_moments(
                    &clipped_voronoi_cell([0.0, 0.0], [2.0, 1.0], &sites, i),
                    sites[i],
                )
                .area
            })
            .sum();
        assert!(close(total, 2.0));
    }
}
