//! Colour maps: a perceptual sequential map (viridis), a diverging map (cool–warm) and a
//! categorical palette for series and label images.
//!
//! The continuous maps are piecewise-linear interpolations, in sRGB, between published anchor
//! colours; the number of anchors is large enough that the interpolation error is invisible
//! at the sizes we draw.

use serde::{Deserialize, Serialize};

/// An sRGB colour, 8 bits per channel: `[red, green, blue]`.
pub type Rgb = [u8; 3];

/// Viridis (van der Walt & Smith 2015, the matplotlib default) at `t = i/9`, i = 0..9: the
/// ten-step sampling published with the map (`viridis(10)` of the R package `viridisLite`).
const VIRIDIS: [Rgb; 10] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x28, 0x78],
    [0x3e, 0x4a, 0x89],
    [0x31, 0x68, 0x8e],
    [0x26, 0x82, 0x8e],
    [0x1f, 0x9e, 0x89],
    [0x35, 0xb7, 0x79],
    [0x6d, 0xcd, 0x59],
    [0xb4, 0xde, 0x2c],
    [0xfd, 0xe7, 0x25],
];

/// Moreland's (2009) "cool to warm" diverging map at `t = 0, 1/4, 1/2, 3/4, 1`: blue, light
/// blue, neutral grey, light red, red.
const COOL_WARM: [Rgb; 5] = [
    [0x3b, 0x4c, 0xc0],
    [0x8d, 0xb0, 0xfe],
    [0xdd, 0xdd, 0xdd],
    [0xf4, 0x9a, 0x7b],
    [0xb4, 0x04, 0x26],
];

/// The Okabe–Ito (2008) colour-blind-safe palette, reordered so that the first colours have
/// the most contrast on white (yellow last).
pub const CATEGORICAL: [Rgb; 8] = [
    [0, 114, 178],   // blue
    [213, 94, 0],    // vermillion
    [0, 158, 115],   // bluish green
    [204, 121, 167], // reddish purple
    [230, 159, 0],   // orange
    [86, 180, 233],  // sky blue
    [0, 0, 0],       // black
    [240, 228, 66],  // yellow
];

/// The colour of label 0 (background) in a label image.
pub const LABEL_BACKGROUND: Rgb = [232, 232, 232];

/// How a heat map turns values into colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Colormap {
    /// Perceptually uniform sequential map, dark blue (low) to yellow (high).
    #[default]
    Viridis,
    /// Diverging map, blue (low) – grey (middle) – red (high); use with a symmetric range.
    CoolWarm,
    /// Integer labels: 0 is the background grey, label k ≥ 1 gets [`categorical`]`(k − 1)`.
    /// Values are rounded to the nearest integer.
    Labels,
}

/// Linear interpolation in a table of anchors spaced evenly on [0, 1].
fn interpolate(table: &[Rgb], t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let last = table.len() - 1;
    let pos = t * last as f64;
    let i = (pos.floor() as usize).min(last - 1);
    let f = pos - i as f64;
    let mut out = [0u8; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let a = table[i][c] as f64;
        let b = table[i + 1][c] as f64;
        *o = (a + f * (b - a)).round() as u8;
    }
    out
}

/// Viridis at `t ∈ [0, 1]` (clamped; NaN gives the low end): dark purple at 0, yellow at 1,
/// with monotonically increasing lightness.
pub fn viridis(t: f64) -> Rgb {
    interpolate(&VIRIDIS, t)
}

/// Moreland's cool–warm diverging map at `t ∈ [0, 1]` (clamped; NaN gives the low end):
/// blue at 0, neutral grey at ½, red at 1.
pub fn coolwarm(t: f64) -> Rgb {
    interpolate(&COOL_WARM, t)
}

/// The `i`-th colour of the categorical palette, cycling after [`CATEGORICAL`]`.len()`.
pub fn categorical(i: usize) -> Rgb {
    CATEGORICAL[i % CATEGORICAL.len()]
}

/// The colour of an integer label: [`LABEL_BACKGROUND`] for 0 (and negative labels), else
/// [`categorical`]`(label − 1)`.
pub fn label_color(label: i64) -> Rgb {
    if label <= 0 {
        LABEL_BACKGROUND
    } else {
        categorical(((label - 1) as u64 % CATEGORICAL.len() as u64) as usize)
    }
}

/// Relative luminance Y of an sRGB colour (IEC 61966-2-1 transfer function, Rec. 709
/// primaries): the quantity that must increase along a sequential colour map.
pub fn relative_luminance(c: Rgb) -> f64 {
    let lin = |u: u8| {
        let v = u as f64 / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_endpoints_are_the_published_anchors() {
        assert_eq!(viridis(0.0), [0x44, 0x01, 0x54]);
        assert_eq!(viridis(1.0), [0xfd, 0xe7, 0x25]);
        // Out-of-range and NaN inputs clamp instead of panicking.
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }

    #[test]
    fn viridis_luminance_increases_monotonically() {
        // Sampled finer than the anchor spacing (1/9) so that a dip inside a segment would
        // show. Rounding to 8 bits moves Y by at most ~0.5/255 per channel, so allow a
        // decrease of that size between neighbouring samples.
        let tol = 0.5 / 255.0;
        let mut prev = relative_luminance(viridis(0.0));
        for i in 1..=512 {
            let y = relative_luminance(viridis(i as f64 / 512.0));
            assert!(
                y >= prev - tol,
                "luminance drops at t = {}: {prev} -> {y}",
                i as f64 / 512.0
            );
            prev = y;
        }
        let span = relative_luminance(viridis(1.0)) - relative_luminance(viridis(0.0));
        assert!(span > 0.7, "viridis spans dark to light, got ΔY = {span}");
    }

    #[test]
    fn coolwarm_is_blue_neutral_red() {
        let lo = coolwarm(0.0);
        let mid = coolwarm(0.5);
        let hi = coolwarm(1.0);
        assert!(lo[2] > lo[0] && lo[2] > lo[1], "low end is blue: {lo:?}");
        assert!(hi[0] > hi[1] && hi[0] > hi[2], "high end is red: {hi:?}");
        assert_eq!(mid[0], mid[1]);
        assert_eq!(mid[1], mid[2]);
        // Both halves get lighter towards the middle, so the sign of a value is the hue and
        // its magnitude the darkness.
        let y = |t| relative_luminance(coolwarm(t));
        assert!(y(0.0) < y(0.25) && y(0.25) < y(0.5));
        assert!(y(1.0) < y(0.75) && y(0.75) < y(0.5));
    }

    #[test]
    fn label_colors_cycle_and_background_is_distinct() {
        assert_eq!(label_color(0), LABEL_BACKGROUND);
        assert_eq!(label_color(-4), LABEL_BACKGROUND);
        assert_eq!(label_color(1), CATEGORICAL[0]);
        assert_eq!(label_color(1 + CATEGORICAL.len() as i64), CATEGORICAL[0]);
        assert!(CATEGORICAL.iter().all(|c| *c != LABEL_BACKGROUND));
        assert_eq!(
            label_color(i64::MAX),
            categorical(((i64::MAX - 1) % 8) as usize)
        );
    }
}
