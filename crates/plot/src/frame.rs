//! The frame of an x–y plot: caption, label areas sized to the tick labels, light grid,
//! axis descriptions and a box around the plotting area.

use crate::axis::Axis;
use crate::error::Failure;
use crate::figure::Canvas;
use crate::style::{bold, text, TextSizes};
use plotters::prelude::*;

/// Labelled ticks requested per axis.
pub(crate) const TICKS: usize = 8;

pub(crate) type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<Axis, Axis>>;

/// Builds the frame on `area` for axes `x`, `y` and draws the grid, ticks and descriptions.
pub(crate) fn build_frame<'a, 'b>(
    area: &'a Canvas<'b>,
    caption: Option<&str>,
    x_label: &str,
    y_label: &str,
    x: &Axis,
    y: &Axis,
    t: &TextSizes,
) -> Result<Chart<'a, 'b>, Failure> {
    let tick_style = text(t.tick);
    // The y label area must hold the widest tick label plus the rotated description.
    let widest = y
        .ticks(TICKS)
        .iter()
        .map(|v| {
            area.estimate_text_size(&y.label(*v), &tick_style)
                .map(|(w, _)| w)
                .unwrap_or(0)
        })
        .max()
        .unwrap_or(0) as f64;
    let y_area = widest + t.label * 1.3 + t.px(14.0) as f64;
    let x_area = t.tick * 1.3 + t.label * 1.3 + t.px(12.0) as f64;

    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(t.px(8.0))
        .margin_bottom(t.px(6.0))
        .margin_left(t.px(6.0))
        .margin_right(t.px(24.0))
        .x_label_area_size(x_area.round() as i32)
        .y_label_area_size(y_area.round() as i32);
    if let Some(c) = caption.filter(|c| !c.is_empty()) {
        builder.caption(c, bold(t.title));
    }
    let mut chart = builder.build_cartesian_2d(x.clone(), y.clone())?;
    chart
        .configure_mesh()
        .x_labels(TICKS)
        .y_labels(TICKS)
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(tick_style)
        .axis_desc_style(text(t.label))
        .bold_line_style(BLACK.mix(0.10))
        .light_line_style(BLACK.mix(0.04))
        .axis_style(BLACK.mix(0.8))
        .draw()?;
    let frame = Rectangle::new([(x.lo(), y.lo()), (x.hi(), y.hi())], BLACK.mix(0.8));
    chart.plotting_area().draw(&frame)?;
    Ok(chart)
}
