//! Scale-freeness, bit for bit: floating-point arithmetic commutes exactly with a power-of-two
//! scaling (away from overflow and subnormals), so a mesh scaled by 2^k must give the very
//! same evaluation scaled: every vertex distance times 2^k, every cell area times 4^k, the
//! energy times 16^k, the same dual. Any absolute constant hidden in a tolerance of the
//! propagation, the diagram or the integrals breaks this.
//!
//! This test found one: the edge envelope's test for a vanishing leading coefficient of its
//! quadratic compared coefficients of different degrees in the lengths, so meshes larger
//! than about 2^20 times these took another branch (and at 2^40 the face solver needed
//! splits and labelled two triangles by centroid).

use cvt_opt::evaluate;
use halfedge::{IntrinsicGeometry, SurfacePoint, VertexId};
use ich::GeodesicSolver;
use test_support::{SplitMix64, fixture_positions};

#[test]
fn an_evaluation_of_a_mesh_scaled_by_a_power_of_two_is_the_unit_evaluation_scaled_bit_for_bit() {
    for name in ["torus.obj", "icosphere.obj", "double_torus.obj"] {
        let (pos, mesh, geom) = fixture_positions(name);
        let mut rng = SplitMix64::new(17);
        let sites: Vec<SurfacePoint> = (0..30).map(|_| rng.face_point(&mesh)).collect();
        let diagram = gvd::Options::default();
        let unit = {
            let mut solver = GeodesicSolver::new(&mesh, &geom);
            evaluate(&mesh, &geom, &mut solver, &sites, None, &diagram).unwrap()
        };
        let unit_dual = unit.last_dual();
        for k in [-100i32, -40, -7, 3, 20, 40, 100] {
            let s = 2f64.powi(k);
            let scaled: Vec<_> = pos.iter().map(|p| *p * s).collect();
            let g = IntrinsicGeometry::from_positions(&mesh, &scaled).unwrap();
            let mut solver = GeodesicSolver::new(&mesh, &g);
            let ev = evaluate(&mesh, &g, &mut solver, &sites, None, &diagram).unwrap();
            for v in 0..mesh.n_vertices() {
                let v = VertexId(v as u32);
                assert_eq!(
                    ev.field.distance(v),
                    unit.field.distance(v) * s,
                    "{name} 2^{k}: distance at {v:?}"
                );
                assert_eq!(ev.field.nearest_source(v), unit.field.nearest_source(v));
            }
            for (i, (a, b)) in ev.diagram.cells.iter().zip(&unit.diagram.cells).enumerate() {
                assert_eq!(a.area, b.area * s * s, "{name} 2^{k}: area of cell {i}");
            }
            assert_eq!(ev.energy, unit.energy * s.powi(4), "{name} 2^{k}: energy");
            assert_eq!(ev.last_dual(), unit_dual, "{name} 2^{k}: dual");
        }
    }
}

/// The dual's triangles of an evaluation.
trait LastDual {
    fn last_dual(&self) -> Vec<[u32; 3]>;
}

impl LastDual for cvt_opt::Evaluation {
    fn last_dual(&self) -> Vec<[u32; 3]> {
        self.diagram.dual().triangles
    }
}
