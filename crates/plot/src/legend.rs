//! Legends: a boxed legend in a corner of a plot, placed automatically where the data are
//! sparsest, and a legend strip shared by all panels of a grid.

use crate::error::Failure;
use crate::figure::Canvas;
use crate::style::{text, Marker, MarkerShape, TextSizes};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

/// Where a plot's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LegendPosition {
    /// The corner of the plot that holds the fewest data points (upper right on ties,
    /// then upper left, lower right, lower left).
    #[default]
    Auto,
    /// Upper-left corner.
    UpperLeft,
    /// Upper-right corner.
    UpperRight,
    /// Lower-left corner.
    LowerLeft,
    /// Lower-right corner.
    LowerRight,
    /// No legend.
    Hidden,
}

/// What an entry's sample looks like.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Glyph {
    /// A line and/or a marker, as in a line plot.
    Line {
        line: bool,
        marker: Option<MarkerShape>,
    },
    /// A filled box with an outline, as a histogram.
    Patch,
    /// A dashed line, as a fitted curve.
    Dashed,
}

#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub label: String,
    pub color: RGBColor,
    pub glyph: Glyph,
}

/// Resolves `Auto` to the corner with the fewest of `points` (axis fractions in [0, 1]²,
/// y up): each corner region is 45 % of the width by 40 % of the height.
pub(crate) fn choose_corner(pos: LegendPosition, points: &[(f64, f64)]) -> LegendPosition {
    if pos != LegendPosition::Auto {
        return pos;
    }
    let count = |right: bool, upper: bool| {
        points
            .iter()
            .filter(|(tx, ty)| {
                let in_x = if right { *tx > 0.55 } else { *tx < 0.45 };
                let in_y = if upper { *ty > 0.6 } else { *ty < 0.4 };
                in_x && in_y
            })
            .count()
    };
    [
        (LegendPosition::UpperRight, count(true, true)),
        (LegendPosition::UpperLeft, count(false, true)),
        (LegendPosition::LowerRight, count(true, false)),
        (LegendPosition::LowerLeft, count(false, false)),
    ]
    .into_iter()
    .min_by_key(|(_, n)| *n)
    .map(|(p, _)| p)
    .unwrap_or(LegendPosition::UpperRight)
}

/// Width of a glyph sample in pixels (at scale 1).
const GLYPH_W: f64 = 30.0;

fn draw_glyph(
    area: &Canvas,
    (x, y): (i32, i32),
    e: &LegendEntry,
    t: &TextSizes,
) -> Result<(), Failure> {
    let w = t.px(GLYPH_W);
    let lw = t.px(2.0).max(1) as u32;
    match e.glyph {
        Glyph::Line { line, marker } => {
            if line {
                area.draw(&PathElement::new(
                    vec![(x, y), (x + w, y)],
                    e.color.stroke_width(lw),
                ))?;
            }
            if let Some(shape) = marker {
                area.draw(&Marker::new(
                    (x + w / 2, y),
                    shape,
                    t.px(4.5),
                    e.color.filled(),
                ))?;
            }
        }
        Glyph::Patch => {
            let h = t.px(6.0);
            area.draw(&Rectangle::new(
                [(x, y - h), (x + w, y + h)],
                e.color.mix(0.2).filled(),
            ))?;
            area.draw(&Rectangle::new(
                [(x, y - h), (x + w, y + h)],
                e.color.stroke_width(lw),
            ))?;
        }
        Glyph::Dashed => {
            let d = t.px(6.0);
            let mut x0 = x;
            while x0 < x + w {
                let x1 = (x0 + d).min(x + w);
                area.draw(&PathElement::new(
                    vec![(x0, y), (x1, y)],
                    e.color.stroke_width(lw),
                ))?;
                x0 += 2 * d - d / 2;
            }
        }
    }
    Ok(())
}

fn text_width(area: &Canvas, s: &str, t: &TextSizes) -> i32 {
    area.estimate_text_size(s, &text(t.legend))
        .map(|(w, _)| w as i32)
        .unwrap_or(0)
}

/// Draws a boxed legend in a corner of `plot` (the plotting area, in pixels).
pub(crate) fn draw_legend_box(
    plot: &Canvas,
    entries: &[LegendEntry],
    pos: LegendPosition,
    t: &TextSizes,
) -> Result<(), Failure> {
    if entries.is_empty() || pos == LegendPosition::Hidden {
        return Ok(());
    }
    let (pw, ph) = plot.dim_in_pixel();
    let (pad, gap, row) = (t.px(8.0), t.px(8.0), (t.legend * 1.35).round() as i32);
    let text_w = entries
        .iter()
        .map(|e| text_width(plot, &e.label, t))
        .max()
        .unwrap_or(0);
    let bw = 2 * pad + t.px(GLYPH_W) + gap + text_w;
    let bh = 2 * pad + row * entries.len() as i32;
    let m = t.px(10.0);
    let x0 = match pos {
        LegendPosition::UpperLeft | LegendPosition::LowerLeft => m,
        _ => pw as i32 - m - bw,
    };
    let y0 = match pos {
        LegendPosition::LowerLeft | LegendPosition::LowerRight => ph as i32 - m - bh,
        _ => m,
    };
    plot.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        WHITE.mix(0.88).filled(),
    ))?;
    plot.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        BLACK.mix(0.35),
    ))?;
    for (i, e) in entries.iter().enumerate() {
        let cy = y0 + pad + row * i as i32 + row / 2;
        draw_glyph(plot, (x0 + pad, cy), e, t)?;
        let style = text(t.legend).pos(Pos::new(HPos::Left, VPos::Center));
        plot.draw_text(&e.label, &style, (x0 + pad + t.px(GLYPH_W) + gap, cy))?;
    }
    Ok(())
}

/// Rows of a legend strip of width `width`: entries are laid out left to right and wrap.
fn strip_rows(
    area: &Canvas,
    entries: &[LegendEntry],
    width: i32,
    t: &TextSizes,
) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = 0;
    for (i, e) in entries.iter().enumerate() {
        let w = entry_width(area, e, t);
        if rows.is_empty() || (used + w > width && !rows.last().unwrap().is_empty()) {
            rows.push(Vec::new());
            used = 0;
        }
        rows.last_mut().unwrap().push(i);
        used += w;
    }
    rows
}

fn entry_width(area: &Canvas, e: &LegendEntry, t: &TextSizes) -> i32 {
    t.px(GLYPH_W) + t.px(8.0) + text_width(area, &e.label, t) + t.px(28.0)
}

/// The height a legend strip across `area` needs (0 without entries).
pub(crate) fn strip_height(area: &Canvas, entries: &[LegendEntry], t: &TextSizes) -> u32 {
    let (w, _) = area.dim_in_pixel();
    let rows = strip_rows(area, entries, w as i32, t).len() as f64;
    if rows == 0.0 {
        0
    } else {
        (rows * t.legend * 1.4 + t.legend * 0.6).round() as u32
    }
}

/// Draws the entries in centred rows across `area` (of the height [`strip_height`] gave).
pub(crate) fn draw_legend_strip(
    area: &Canvas,
    entries: &[LegendEntry],
    t: &TextSizes,
) -> Result<(), Failure> {
    let (w, _) = area.dim_in_pixel();
    let row_h = (t.legend * 1.4).round() as i32;
    for (r, row) in strip_rows(area, entries, w as i32, t).iter().enumerate() {
        let total: i32 = row.iter().map(|&i| entry_width(area, &entries[i], t)).sum();
        let mut x = ((w as i32 - total) / 2).max(0) + t.px(14.0);
        let cy = (t.legend * 0.3).round() as i32 + row_h * r as i32 + row_h / 2;
        for &i in row {
            let e = &entries[i];
            draw_glyph(area, (x, cy), e, t)?;
            let style = text(t.legend).pos(Pos::new(HPos::Left, VPos::Center));
            area.draw_text(&e.label, &style, (x + t.px(GLYPH_W) + t.px(8.0), cy))?;
            x += entry_width(area, e, t);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_legend_avoids_the_data() {
        // A rising curve (a selection function) fills lower-left and upper-right.
        let rising: Vec<_> = (0..20)
            .map(|i| (i as f64 / 19.0, i as f64 / 19.0))
            .collect();
        assert_eq!(
            choose_corner(LegendPosition::Auto, &rising),
            LegendPosition::UpperLeft
        );
        // An ROC curve hugging the top-left: lower right is free.
        let roc: Vec<_> = (0..20)
            .map(|i| (i as f64 / 19.0, 1.0 - (-(i as f64) / 2.0).exp()))
            .collect();
        let c = choose_corner(LegendPosition::Auto, &roc);
        assert!(c == LegendPosition::LowerRight, "{c:?}");
        assert_eq!(
            choose_corner(LegendPosition::LowerLeft, &roc),
            LegendPosition::LowerLeft
        );
    }
}
