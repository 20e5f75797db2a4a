//! Shared look of all figures: text sizes that scale with the panel, fonts, the colour and
//! marker shape of the i-th series, and the "no data" note.

use crate::colormap::{categorical, Rgb};
use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::drawing::DrawingArea;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// Font sizes (plotters units, ≈ 1.24 × the em height in pixels) for one panel.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TextSizes {
    pub title: f64,
    pub label: f64,
    pub tick: f64,
    pub legend: f64,
    /// The factor applied to the 900 × 600 sizes; also scales line widths and margins.
    pub scale: f64,
}

impl TextSizes {
    /// Sizes for a panel of `w × h` pixels: the 900 × 600 sizes times
    /// √(min(w/900, h/600)), clamped to [0.8, 2.5], so small panels keep readable text.
    pub(crate) fn for_panel(w: u32, h: u32) -> Self {
        let s = (w as f64 / 900.0)
            .min(h as f64 / 600.0)
            .sqrt()
            .clamp(0.8, 2.5);
        Self {
            title: 24.0 * s,
            label: 20.0 * s,
            tick: 16.0 * s,
            legend: 16.0 * s,
            scale: s,
        }
    }

    /// `px` pixels at the 900 × 600 scale, scaled to this panel.
    pub(crate) fn px(&self, px: f64) -> i32 {
        (px * self.scale).round() as i32
    }
}

pub(crate) fn text(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(
        FontFamily::SansSerif,
        size,
        FontStyle::Normal,
    ))
    .color(&BLACK)
}

pub(crate) fn bold(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(FontFamily::SansSerif, size, FontStyle::Bold)).color(&BLACK)
}

pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// The shape of a data marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum MarkerShape {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    /// An "×" (stroked, for overlays on images).
    Cross,
}

/// The shapes cycled through by series; five shapes against eight colours give 40 distinct
/// (colour, shape) pairs, and series stay distinguishable in grey-scale print.
const SHAPES: [MarkerShape; 5] = [
    MarkerShape::Circle,
    MarkerShape::Square,
    MarkerShape::TriangleUp,
    MarkerShape::Diamond,
    MarkerShape::TriangleDown,
];

/// The colour and marker of one series.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SeriesStyle {
    pub color: RGBColor,
    pub shape: MarkerShape,
}

/// The style of the `i`-th series of a figure.
pub(crate) fn series_style(i: usize) -> SeriesStyle {
    SeriesStyle {
        color: rgb(categorical(i)),
        shape: SHAPES[i % SHAPES.len()],
    }
}

/// A marker of a given shape and radius (pixels) centred on a point.
pub(crate) struct Marker<C> {
    at: C,
    shape: MarkerShape,
    radius: i32,
    style: ShapeStyle,
}

impl<C> Marker<C> {
    pub(crate) fn new(at: C, shape: MarkerShape, radius: i32, style: ShapeStyle) -> Self {
        Self {
            at,
            shape,
            radius,
            style,
        }
    }
}

impl<'a, C> PointCollection<'a, C> for &'a Marker<C> {
    type Point = &'a C;
    type IntoIter = std::iter::Once<&'a C>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for Marker<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let r = self.radius.max(1);
        let s = &self.style;
        match self.shape {
            MarkerShape::Circle => backend.draw_circle((x, y), r as u32, s, true),
            MarkerShape::Square => {
                // A square of the same area as the circle looks the same size.
                let h = (r as f64 * 0.89).round() as i32;
                backend.draw_rect((x - h, y - h), (x + h, y + h), s, true)
            }
            MarkerShape::TriangleUp | MarkerShape::TriangleDown => {
                let d = if self.shape == MarkerShape::TriangleUp {
                    1
                } else {
                    -1
                };
                let r = (r as f64 * 1.25).round() as i32;
                let h = (r as f64 * 0.87).round() as i32;
                backend.fill_polygon(
                    vec![
                        (x, y - d * r),
                        (x - h, y + d * r / 2),
                        (x + h, y + d * r / 2),
                    ],
                    s,
                )
            }
            MarkerShape::Diamond => {
                let r = (r as f64 * 1.2).round() as i32;
                backend.fill_polygon(vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)], s)
            }
            MarkerShape::Cross => {
                backend.draw_line((x - r, y - r), (x + r, y + r), s)?;
                backend.draw_line((x - r, y + r), (x + r, y - r), s)
            }
        }
    }
}

/// Writes a short note (e.g. "no data") in the centre of `area`.
pub(crate) fn draw_note(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    note: &str,
    size: f64,
) -> Result<(), crate::error::Failure> {
    let (w, h) = area.dim_in_pixel();
    let style = text(size)
        .color(&RGBColor(110, 110, 110))
        .pos(Pos::new(HPos::Center, VPos::Center));
    area.draw_text(note, &style, (w as i32 / 2, h as i32 / 2))?;
    Ok(())
}
