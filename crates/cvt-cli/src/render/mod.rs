//! Offscreen pictures of surfaces: camera, projection, headlight shading, colour maps and
//! drawing, shared by `icvt render` and the `--preview` option of `geodesic`, `voronoi`
//! and `remesh`.
//!
//! A [`Scene`] holds triangles (each with a flat colour or a scalar per corner), line
//! segments and point markers in 3D. [`raster::render`] projects it orthographically, sorts every
//! primitive by depth and paints them far to near with `tiny-skia` (the painter's
//! algorithm): triangles facing away from the camera are culled when the surface is closed
//! and drawn darker (both sides shown) when it has a boundary. Painting is exact for convex
//! and nearly convex shapes and good for the usual surfaces; where two surfaces interpenetrate
//! or a long triangle overlaps a nearer one the order can be wrong. Lines and markers are
//! painted a little in front of the surface they lie on, so that they are not hidden by
//! their own triangles. The image is drawn at twice its size without anti-aliasing (no
//! seams between triangles) and averaged down, which anti-aliases everything.
//!
//! The camera (orthographic) looks at the centre of the surface's bounding box along a
//! direction given by an azimuth about the up axis (+Y by default, `--up`; with +Y up, 0°
//! looks from +Z towards -Z and 90° from +X) and an elevation above the plane across it,
//! and fits the screen-space bounding box of the surface with a small margin; the default
//! single view is azimuth 30°, elevation 20°.
//!
//! Files: `options.rs` (the command-line camera and size options and their validated
//! form), `scene.rs` (what a picture shows: triangles, segments, markers, normals),
//! `colour.rs` (the viridis map and shading), `raster.rs` (camera, painter's algorithm,
//! supersampling, PNG).

mod colour;
mod options;
mod raster;
mod scene;

pub use options::{RenderOptions, ViewArgs, check_png};
pub use raster::preview;
pub use scene::{
    Marker, Scene, Segment, Tri, TriPaint, face_normal, is_closed, scalar_scene, vertex_normals,
};

/// Default azimuth and elevation (degrees) of a single view.
pub const DEFAULT_VIEW: (f64, f64) = (30.0, 20.0);
/// Background colour of every picture.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
/// Colour of the plain shaded surface.
pub const SURFACE: [u8; 3] = [200, 200, 200];
/// Colour of the colour map's iso-lines.
pub const ISO_COLOR: [u8; 3] = [0, 0, 0];
/// Colour of unreached (infinite or NaN) scalar values.
pub const UNREACHED: [u8; 3] = [128, 128, 128];

#[cfg(test)]
mod tests {
    use super::colour::{VIRIDIS, colormap};
    use super::options::{RenderOptions, parse_size, parse_view};
    use super::raster::render;
    use super::scene::Scene;
    use glam::DVec3;

    #[test]
    fn sizes_and_views_parse_or_explain() {
        assert_eq!(parse_size("640x480").unwrap(), (640, 480));
        assert!(parse_size("640").is_err());
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("axb").is_err());
        assert_eq!(parse_view("-45,10").unwrap(), (-45.0, 10.0));
        assert!(parse_view("10,95").is_err());
        assert!(parse_view("nan,0").is_err());
        assert!(parse_view("10").is_err());
    }

    #[test]
    fn colormap_ends_and_clamps() {
        assert_eq!(colormap(0.0), VIRIDIS[0]);
        assert_eq!(colormap(1.0), VIRIDIS[8]);
        assert_eq!(colormap(2.0), VIRIDIS[8]);
        assert_eq!(colormap(f64::NAN), VIRIDIS[0]);
    }

    #[test]
    fn a_triangle_facing_the_camera_is_drawn_and_centred() {
        let p = [
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let scene = Scene::surface(&p, &[[0, 1, 2]], [255, 0, 0]);
        let options = RenderOptions {
            width: 64,
            height: 64,
            azimuth: 0.0,
            elevation: 0.0,
            ..RenderOptions::default()
        };
        let img = render(&scene, &options).unwrap();
        let px = img.pixel(32, 40).unwrap();
        assert!(px.red() > 200 && px.green() < 30, "{px:?}");
        let corner = img.pixel(1, 1).unwrap();
        assert_eq!(corner.red(), 255);
        assert_eq!(corner.green(), 255);
    }
}
