//! The colour map (viridis) and the headlight shading of a flat colour.

use tiny_skia::Color;

/// Viridis, sampled at nine evenly spaced stops.
pub(super) const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// The colour map (viridis) at `t` in 0..=1 (clamped).
pub fn colormap(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|k| (a[k] as f64 * (1.0 - f) + b[k] as f64 * f).round() as u8)
}

pub(super) fn shade(c: [u8; 3], k: f64) -> Color {
    let [r, g, b] = c.map(|x| (x as f64 * k).round().clamp(0.0, 255.0) as u8);
    Color::from_rgba8(r, g, b, 255)
}
