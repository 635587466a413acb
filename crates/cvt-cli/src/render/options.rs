//! The camera and image options of every command that draws: the clap arguments
//! ([`ViewArgs`]), their parsers, and the validated [`RenderOptions`].

use super::DEFAULT_VIEW;
use anyhow::{Context, ensure};
use clap::Args;
use glam::DVec3;
use std::path::Path;

/// Camera and image options shared by every command that draws a picture.
#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    /// Picture size in pixels, `WIDTHxHEIGHT` (16 to 4096 each); with --views the panels
    /// share it.
    #[arg(long, default_value = "800x800", value_name = "WxH")]
    pub size: String,
    /// Camera direction `AZIMUTH,ELEVATION` in degrees: azimuth about the +Y axis (0 looks
    /// from +Z, 90 from +X), elevation above the XZ plane (-90 to 90). Default 30,20 for
    /// one view; with --views N the panels turn by 360/N degrees from this azimuth (0 when
    /// --view is not given).
    #[arg(long, value_name = "AZ,EL", allow_hyphen_values = true)]
    pub view: Option<String>,
    /// Number of views in one picture (1 to 16), in a grid (4: 2x2 at azimuths 0, 90, 180,
    /// 270).
    #[arg(long, default_value_t = 1)]
    pub views: u32,
    /// Magnification about the centre of each view (0.1 to 100; 1 fits the surface).
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f64,
    /// The axis shown pointing up; the azimuth turns about it (with `z`, azimuth 0 looks
    /// from +X and 90 from +Y; with `x`, 0 looks from +Y).
    #[arg(long, value_enum, default_value = "y")]
    pub up: Up,
}

/// The world axis drawn pointing up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Up {
    /// +X up.
    X,
    /// +Y up (the usual for OBJ files).
    #[default]
    Y,
    /// +Z up (CAD and scanner files).
    Z,
}

impl Up {
    /// Maps a direction of the Y-up camera frame to the world (a cyclic permutation of the
    /// axes, so handedness is kept).
    pub(super) fn to_world(self, v: DVec3) -> DVec3 {
        match self {
            Up::Y => v,
            Up::Z => DVec3::new(v.z, v.x, v.y),
            Up::X => DVec3::new(v.y, v.z, v.x),
        }
    }
}

impl ViewArgs {
    /// The validated options.
    ///
    /// # Errors
    /// A message naming the bad option and what is expected.
    pub fn options(&self) -> anyhow::Result<RenderOptions> {
        let (width, height) = parse_size(&self.size)?;
        let explicit = self.view.as_deref().map(parse_view).transpose()?;
        ensure!(
            (1..=16).contains(&self.views),
            "--views {}: expected 1 to 16 views",
            self.views
        );
        ensure!(
            self.zoom.is_finite() && (0.1..=100.0).contains(&self.zoom),
            "--zoom {}: expected a number from 0.1 to 100",
            self.zoom
        );
        let (azimuth, elevation) = match explicit {
            Some(v) => v,
            None if self.views > 1 => (0.0, DEFAULT_VIEW.1),
            None => DEFAULT_VIEW,
        };
        Ok(RenderOptions {
            width,
            height,
            azimuth,
            elevation,
            views: self.views,
            zoom: self.zoom,
            up: self.up,
        })
    }
}

/// Parses `WxH`.
///
/// # Errors
/// When it is not two whole numbers from 16 to 4096 joined by `x`.
pub fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let bad = || format!("--size {s}: expected WIDTHxHEIGHT in pixels, e.g. 800x800");
    let (w, h) = s.trim().split_once(['x', 'X']).with_context(bad)?;
    let w: u32 = w.trim().parse().with_context(bad)?;
    let h: u32 = h.trim().parse().with_context(bad)?;
    ensure!(
        (16..=4096).contains(&w) && (16..=4096).contains(&h),
        "--size {s}: width and height must be from 16 to 4096 pixels"
    );
    Ok((w, h))
}

/// Parses `AZ,EL` in degrees.
///
/// # Errors
/// When it is not two finite numbers, or the elevation is outside -90..=90.
pub fn parse_view(s: &str) -> anyhow::Result<(f64, f64)> {
    let bad = || format!("--view {s}: expected AZIMUTH,ELEVATION in degrees, e.g. 30,20");
    let (a, e) = s.split_once(',').with_context(bad)?;
    let a: f64 = a.trim().parse().with_context(bad)?;
    let e: f64 = e.trim().parse().with_context(bad)?;
    ensure!(a.is_finite() && e.is_finite(), "{}", bad());
    ensure!(
        (-90.0..=90.0).contains(&e),
        "--view {s}: the elevation must be from -90 to 90 degrees"
    );
    Ok((a, e))
}

/// Checks that a picture path ends in `.png`.
///
/// # Errors
/// When it does not.
pub fn check_png(path: &Path, option: &str) -> anyhow::Result<()> {
    let ok = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    ensure!(
        ok,
        "{option} {}: pictures are written as PNG (the name must end in .png)",
        path.display()
    );
    Ok(())
}

/// Validated camera and image options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Azimuth of the (first) view, degrees.
    pub azimuth: f64,
    /// Elevation, degrees.
    pub elevation: f64,
    /// Number of views in a grid.
    pub views: u32,
    /// Magnification.
    pub zoom: f64,
    /// The axis drawn pointing up.
    pub up: Up,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 800,
            height: 800,
            azimuth: DEFAULT_VIEW.0,
            elevation: DEFAULT_VIEW.1,
            views: 1,
            zoom: 1.0,
            up: Up::Y,
        }
    }
}
