//! Intrinsic geometry: edge lengths and what follows from them alone.

use crate::error::Error;
use crate::ids::{EdgeId, FaceId, HalfedgeId, VertexId};
use crate::mesh::Mesh;
use std::f64::consts::PI;

/// Intrinsic geometry of a [`Mesh`]: edge lengths, and the corner angles, face areas and
/// vertex angle sums derived from them with numerically stable formulas (Kahan's).
///
/// Algorithms use only this (the metric), never positions, so a mesh given in any
/// dimension or by edge lengths alone is handled the same way.
///
/// **Invariant:** every edge length is finite and positive and every face satisfies the
/// strict triangle inequality (positive area).
#[derive(Clone, Debug, PartialEq)]
pub struct IntrinsicGeometry {
    edge_lengths: Vec<f64>,
    corner_angles: Vec<f64>,
    face_areas: Vec<f64>,
    angle_sums: Vec<f64>,
}

impl IntrinsicGeometry {
    /// Edge lengths from vertex coordinates in any dimension: `coords` holds `dim` values
    /// per vertex, vertex after vertex.
    ///
    /// # Errors
    /// [`Error::WrongLength`] if `coords` does not hold `dim` values per vertex,
    /// [`Error::NonFiniteCoordinate`] for a NaN or infinite coordinate of a referenced
    /// vertex, and the errors of [`IntrinsicGeometry::from_edge_lengths`].
    pub fn from_coords(mesh: &Mesh, coords: &[f64], dim: usize) -> Result<Self, Error> {
        let expected = mesh.n_vertices() * dim;
        if dim == 0 || coords.len() != expected {
            return Err(Error::WrongLength {
                expected,
                got: coords.len(),
            });
        }
        for v in mesh.vertices() {
            if !mesh.is_isolated(v)
                && coords[v.idx() * dim..(v.idx() + 1) * dim]
                    .iter()
                    .any(|x| !x.is_finite())
            {
                return Err(Error::NonFiniteCoordinate { vertex: v.idx() });
            }
        }
        let lengths = mesh
            .edges()
            .map(|e| {
                let [a, b] = mesh.edge_vertices(e);
                let pa = &coords[a.idx() * dim..(a.idx() + 1) * dim];
                let pb = &coords[b.idx() * dim..(b.idx() + 1) * dim];
                distance(pa, pb)
            })
            .collect();
        Self::from_edge_lengths(mesh, lengths)
    }

    /// Edge lengths from 3D positions.
    ///
    /// # Errors
    /// As [`IntrinsicGeometry::from_coords`].
    pub fn from_positions(mesh: &Mesh, positions: &[glam::DVec3]) -> Result<Self, Error> {
        let coords: Vec<f64> = positions.iter().flat_map(|p| p.to_array()).collect();
        Self::from_coords(mesh, &coords, 3)
    }

    /// Geometry given directly by one length per edge (indexed by [`EdgeId`]).
    ///
    /// # Errors
    /// [`Error::WrongLength`], [`Error::InvalidEdgeLength`] for a length that is not finite
    /// and positive, [`Error::DegenerateFace`] for a face of zero area.
    pub fn from_edge_lengths(mesh: &Mesh, edge_lengths: Vec<f64>) -> Result<Self, Error> {
        if edge_lengths.len() != mesh.n_edges() {
            return Err(Error::WrongLength {
                expected: mesh.n_edges(),
                got: edge_lengths.len(),
            });
        }
        if let Some((e, &l)) = edge_lengths
            .iter()
            .enumerate()
            .find(|&(_, &l)| !(l.is_finite() && l > 0.0))
        {
            return Err(Error::InvalidEdgeLength { edge: e, length: l });
        }
        let mut corner_angles = vec![0.0; mesh.n_halfedges()];
        let mut face_areas = vec![0.0; mesh.n_faces()];
        for f in mesh.faces() {
            // l[i] is the length of half-edge 3f+i (corner i -> corner i+1).
            let l = [0, 1, 2].map(|i| edge_lengths[mesh.edge(f.halfedge(i)).idx()]);
            let area = triangle_area(l[0], l[1], l[2]);
            if area.is_nan() || area <= 0.0 {
                return Err(Error::DegenerateFace { face: f.idx() });
            }
            face_areas[f.idx()] = area;
            for i in 0..3 {
                // The angle at corner i is opposite the half-edge from corner i+1 to i+2.
                corner_angles[f.halfedge(i).idx()] =
                    corner_angle(l[(i + 1) % 3], l[i], l[(i + 2) % 3]);
            }
        }
        let mut angle_sums = vec![0.0; mesh.n_vertices()];
        for h in mesh.halfedges() {
            angle_sums[mesh.tail(h).idx()] += corner_angles[h.idx()];
        }
        Ok(IntrinsicGeometry {
            edge_lengths,
            corner_angles,
            face_areas,
            angle_sums,
        })
    }

    /// Length of edge `e`.
    #[inline]
    pub fn edge_length(&self, e: EdgeId) -> f64 {
        self.edge_lengths[e.idx()]
    }
    /// All edge lengths, indexed by [`EdgeId`].
    pub fn edge_lengths(&self) -> &[f64] {
        &self.edge_lengths
    }
    /// Length of the edge of half-edge `h`.
    #[inline]
    pub fn halfedge_length(&self, mesh: &Mesh, h: HalfedgeId) -> f64 {
        self.edge_lengths[mesh.edge(h).idx()]
    }
    /// Interior angle of `face(h)` at the tail of `h`, in radians.
    #[inline]
    pub fn corner_angle(&self, h: HalfedgeId) -> f64 {
        self.corner_angles[h.idx()]
    }
    /// Area of face `f`.
    #[inline]
    pub fn face_area(&self, f: FaceId) -> f64 {
        self.face_areas[f.idx()]
    }
    /// Sum of the corner angles at `v` (2π at a flat interior vertex, more at a saddle).
    #[inline]
    pub fn angle_sum(&self, v: VertexId) -> f64 {
        self.angle_sums[v.idx()]
    }
    /// Angle defect 2π − angle sum (interior) or π − angle sum (boundary): the discrete
    /// Gaussian (resp. geodesic) curvature at `v`.
    pub fn angle_defect(&self, mesh: &Mesh, v: VertexId) -> f64 {
        let full = if mesh.is_boundary_vertex(v) {
            PI
        } else {
            2.0 * PI
        };
        full - self.angle_sums[v.idx()]
    }
    /// Whether `v` is a saddle: an interior vertex whose angle sum exceeds 2π.
    /// Geodesics can pass through saddle (and boundary) vertices and bend there.
    pub fn is_saddle(&self, mesh: &Mesh, v: VertexId) -> bool {
        !mesh.is_boundary_vertex(v) && !mesh.is_isolated(v) && self.angle_sums[v.idx()] > 2.0 * PI
    }
    /// Total surface area (summed in face order).
    pub fn total_area(&self) -> f64 {
        self.face_areas.iter().sum()
    }
    /// Mean edge length.
    pub fn mean_edge_length(&self) -> f64 {
        if self.edge_lengths.is_empty() {
            return 0.0;
        }
        self.edge_lengths.iter().sum::<f64>() / self.edge_lengths.len() as f64
    }
    /// Lays face `f` out in the plane: corner 0 at the origin, corner 1 on the positive
    /// x axis, corner 2 above it (the face's counter-clockwise orientation).
    ///
    /// Corner 2 is `((l0² + l2² − l1²) / (2·l0), 2·area / l0)` with `l_i` the length of
    /// half-edge `i`: no trigonometry, and the height from the stable area formula, so
    /// thin faces keep their relative accuracy.
    pub fn face_layout(&self, mesh: &Mesh, f: FaceId) -> [[f64; 2]; 3] {
        let l0 = self.halfedge_length(mesh, f.halfedge(0));
        let l1 = self.halfedge_length(mesh, f.halfedge(1));
        let l2 = self.halfedge_length(mesh, f.halfedge(2));
        let x = (l0 * l0 + l2 * l2 - l1 * l1) / (2.0 * l0);
        let y = 2.0 * self.face_area(f) / l0;
        [[0.0, 0.0], [l0, 0.0], [x, y]]
    }
}

/// Euclidean distance between two points of any dimension, scaled against overflow.
pub(crate) fn distance(a: &[f64], b: &[f64]) -> f64 {
    // Scaled to avoid overflow and underflow, like `hypot`.
    let scale = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    if scale == 0.0 || !scale.is_finite() {
        return scale;
    }
    let s: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| {
            let d = (x - y) / scale;
            d * d
        })
        .sum();
    scale * s.sqrt()
}

/// Whether the triangle with these corner coordinates (any dimension) has zero area by the
/// same test [`IntrinsicGeometry`] applies (strict triangle inequality on the lengths).
pub(crate) fn has_zero_area(a: &[f64], b: &[f64], c: &[f64]) -> bool {
    let area = triangle_area(distance(a, b), distance(b, c), distance(c, a));
    area.is_nan() || area <= 0.0
}

/// Whether a face uses one vertex twice.
pub(crate) fn has_repeated_index(face: &[u32; 3]) -> bool {
    face[0] == face[1] || face[1] == face[2] || face[0] == face[2]
}

/// The power of two `2^e` nearest below `m`'s binade and its inverse, for scaling lengths
/// exactly (multiplying by a power of two only moves the exponent): `(2^-e, 2^e)` with
/// `2^e <= m < 2^(e+1)`. `(1, 1)` when `m` is zero, subnormal, not finite, or so large or
/// small that the factors would not be normal numbers.
fn pow2_scale(m: f64) -> (f64, f64) {
    if !(m.is_normal() && m > 0.0) {
        return (1.0, 1.0);
    }
    let e = ((m.to_bits() >> 52) & 0x7ff) as i64 - 1023;
    if !(-1022..=1022).contains(&e) {
        return (1.0, 1.0);
    }
    let pow = |k: i64| f64::from_bits(((k + 1023) as u64) << 52);
    (pow(-e), pow(e))
}

/// Area of a triangle from its side lengths (Kahan's stable Heron formula). Returns 0 for
/// lengths that violate the triangle inequality.
///
/// The lengths are first scaled by the power of two of the largest (exact), so that the
/// product of four lengths neither overflows nor underflows: the area is the same, to the
/// bit, as that of the triangle scaled by any power of two, scaled back, for every triangle
/// whose lengths and area are normal doubles (edges of 1e-150 or 1e150 included).
pub fn triangle_area(a: f64, b: f64, c: f64) -> f64 {
    let mut s = [a, b, c];
    s.sort_by(|x, y| y.total_cmp(x));
    let (down, up) = pow2_scale(s[0]);
    let [a, b, c] = s.map(|x| x * down);
    let p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    if p > 0.0 {
        0.25 * p.sqrt() * up * up
    } else {
        0.0
    }
}

/// The angle between sides `b` and `c` of a triangle, opposite side `a` (Kahan's stable
/// formula, accurate for needle-like triangles). Lengths violating the triangle inequality
/// give 0 or π.
///
/// Scale-free to the bit under power-of-two scaling: the lengths are scaled by the power of
/// two of the largest first (exact), so that no product overflows or underflows.
pub fn corner_angle(a: f64, b: f64, c: f64) -> f64 {
    let (down, _) = pow2_scale(a.max(b).max(c));
    let (a, b, c) = (a * down, b * down, c * down);
    // Kahan: with b >= c, mu = c - (b - a) if a >= c, else a - (b - c).
    let (b, c) = if b >= c { (b, c) } else { (c, b) };
    let mu = if a >= c {
        c - (b - a)
    } else if a >= 0.0 {
        a - (b - c)
    } else {
        return f64::NAN;
    };
    let num = ((b - c) + a) * mu;
    let den = (b + (c + a)) * ((b - a) + c);
    if num <= 0.0 {
        return 0.0;
    }
    if den <= 0.0 {
        return PI;
    }
    2.0 * (num / den).sqrt().atan()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_angle_matches_law_of_cosines_on_well_shaped_triangles() {
        for &(a, b, c) in &[
            (1.0, 1.0, 1.0),
            (3.0, 4.0, 5.0),
            (5.0, 3.0, 4.0),
            (2.0, 1.5, 1.2),
        ] {
            let cos = (b * b + c * c - a * a) / (2.0 * b * c);
            let f: f64 = corner_angle(a, b, c);
            assert!((f - cos.acos()).abs() < 1e-14, "{a} {b} {c}: {f}");
        }
    }

    #[test]
    fn corner_angles_of_needle_triangle_sum_to_pi() {
        let (a, b, c) = (1e-9, 1.0, 1.0 - 1e-10);
        let s = corner_angle(a, b, c) + corner_angle(b, c, a) + corner_angle(c, a, b);
        assert!((s - PI).abs() < 1e-14, "{s}");
    }

    #[test]
    fn triangle_area_is_zero_for_collinear_lengths_and_exact_for_right_triangle() {
        assert_eq!(triangle_area(1.0, 2.0, 3.0), 0.0);
        assert_eq!(triangle_area(3.0, 4.0, 5.0), 6.0);
        assert_eq!(triangle_area(1.0, 1.0, 3.0), 0.0);
    }

    #[test]
    fn areas_and_angles_are_bit_identical_under_power_of_two_scaling_at_any_scale() {
        // A needle, a right triangle and a near-equilateral one.
        for [a, b, c] in [[1.0, 1.0, 1e-7], [3.0, 4.0, 5.0], [1.0, 1.1, 0.95]] {
            let area = triangle_area(a, b, c);
            let angle = corner_angle(a, b, c);
            assert!(area > 0.0 && angle > 0.0);
            for k in (-450..=450).step_by(15) {
                let s = 2f64.powi(k);
                // Wherever the scaled area is a normal double, it is the unit one scaled.
                let expected = area * s * s;
                if expected.is_normal() {
                    assert_eq!(
                        triangle_area(a * s, b * s, c * s),
                        expected,
                        "area at 2^{k}"
                    );
                }
                assert_eq!(corner_angle(a * s, b * s, c * s), angle, "angle at 2^{k}");
            }
            // Powers of ten far from 1: within rounding of the unit answer.
            for s in [1e150, 1e-150, 1e100, 1e-100] {
                let r = triangle_area(a * s, b * s, c * s) / (s * s) / area;
                assert!((r - 1.0).abs() < 1e-9, "area at {s:e}: ratio {r}");
                assert!((corner_angle(a * s, b * s, c * s) / angle - 1.0).abs() < 1e-9);
            }
        }
    }
}
