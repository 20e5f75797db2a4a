//! Line plots (markers joined by lines, with error bars) and grids of them: selection
//! functions (detection rate against mass, log x) and ROC curves (detection rate against
//! false detections per map).

use crate::axis::{default_range, validate_range, Axis};
use crate::clip::clipped_polylines;
use crate::error::{Failure, InvalidOption, PlotError};
use crate::figure::{render_png, Canvas, FigureSize};
use crate::frame::build_frame;
use crate::legend::{
    choose_corner, draw_legend_box, draw_legend_strip, strip_height, Glyph, LegendEntry,
    LegendPosition,
};
use crate::panel_layout::{title_and_grid, PanelLayout};
use crate::series::Series;
use crate::style::{draw_note, series_style, Marker, SeriesStyle, TextSizes};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// Options of [`line_plot`] and [`panel_line_plots`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LineOptions {
    /// Figure size ([`line_plot`] only; panels take it from their [`PanelLayout`]).
    pub size: FigureSize,
    /// Logarithmic x axis (non-positive x are not drawn).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive y are not drawn; error bars reaching below the axis
    /// are cut at its bottom).
    pub log_y: bool,
    /// Fixed x range; `None` fits the data with 5 % padding.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range, e.g. `Some((0.0, 1.0))` for rates; `None` fits the data and error bars.
    pub y_range: Option<(f64, f64)>,
    /// Join the points of a series with lines. Default true.
    pub lines: bool,
    /// Draw a marker at each point. Default true.
    pub markers: bool,
    /// Legend placement (panel grids draw one shared legend above the panels unless
    /// `Hidden`). Default `Auto`.
    pub legend: LegendPosition,
}

impl Default for LineOptions {
    fn default() -> Self {
        Self {
            size: FigureSize::default(),
            log_x: false,
            log_y: false,
            x_range: None,
            y_range: None,
            lines: true,
            markers: true,
            legend: LegendPosition::Auto,
        }
    }
}

impl LineOptions {
    /// Checks the size and that fixed ranges are finite, increasing, and positive on log axes.
    pub fn validate(&self) -> Result<(), InvalidOption> {
        self.size.validate()?;
        validate_range("x_range", self.x_range, self.log_x)?;
        validate_range("y_range", self.y_range, self.log_y)
    }
}

/// One panel's content and look, ready to draw.
pub(crate) struct LinePanel<'a> {
    pub caption: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series],
    pub styles: &'a [SeriesStyle],
    pub x: &'a Axis,
    pub y: &'a Axis,
    pub lines: bool,
    pub markers: bool,
    pub legend: LegendPosition,
}

/// Whether a point can be drawn at all on these scales.
fn placeable(p: (f64, f64), log_x: bool, log_y: bool) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!log_x || p.0 > 0.0) && (!log_y || p.1 > 0.0)
}

/// The axes shared by all `series`: fixed ranges from `opts`, else fitted to the placeable
/// points (x) and to those points' ordinates and error bars (y).
pub(crate) fn fit_axes<'a>(
    series: impl Iterator<Item = &'a Series> + Clone,
    opts: &LineOptions,
) -> (Axis, Axis) {
    let (lx, ly) = (opts.log_x, opts.log_y);
    let xs = series.clone().flat_map(|s| {
        s.x.iter()
            .zip(&s.y)
            .map(|(x, y)| (*x, *y))
            .filter(move |p| placeable(*p, lx, ly))
            .map(|p| p.0)
    });
    let ys = series.flat_map(|s| s.y_extent_values(lx));
    let x = Axis::fit(opts.x_range, xs, lx).unwrap_or_else(|| {
        let (a, b) = default_range(lx);
        Axis::new(a, b, lx)
    });
    let y = Axis::fit(opts.y_range, ys, ly).unwrap_or_else(|| {
        let (a, b) = default_range(ly);
        Axis::new(a, b, ly)
    });
    (x, y)
}

/// Draws one line panel on `area` and returns nothing but errors.
pub(crate) fn draw_line_panel(area: &Canvas, p: &LinePanel, t: &TextSizes) -> Result<(), Failure> {
    let mut chart = build_frame(area, Some(p.caption), p.x_label, p.y_label, p.x, p.y, t)?;
    let (x, y) = (p.x, p.y);
    let lw = t.px(2.0).max(1) as u32;
    let radius = t.px(4.0);
    let mut occupied: Vec<(f64, f64)> = Vec::new();
    let mut any_point = false;
    for (s, st) in p.series.iter().zip(p.styles) {
        if let Some(errs) = &s.y_err {
            let bars =
                s.x.iter()
                    .zip(&s.y)
                    .zip(errs)
                    .filter_map(|((&px, &py), &(lo, hi))| {
                        let (lo, hi) = (lo.min(hi), lo.max(hi));
                        if !(x.contains(px) && lo.is_finite() && y.accepts(hi))
                            || hi < y.lo()
                            || lo > y.hi()
                        {
                            return None;
                        }
                        let (a, b) = (y.clamp(lo), y.clamp(hi));
                        let mid = if y.accepts(py) { y.clamp(py) } else { a };
                        let style = st.color.mix(0.85).stroke_width(lw.max(2) - 1);
                        Some(ErrorBar::new_vertical(
                            px,
                            a,
                            mid,
                            b,
                            style,
                            t.px(8.0).max(2) as u32,
                        ))
                    });
            chart.draw_series(bars)?;
        }
        if p.lines {
            let points = s.x.iter().zip(&s.y).map(|(a, b)| (*a, *b));
            for piece in clipped_polylines(points, x, y) {
                for w in piece.windows(2) {
                    let (a, b) = (
                        (x.fraction(w[0].0), y.fraction(w[0].1)),
                        (x.fraction(w[1].0), y.fraction(w[1].1)),
                    );
                    occupied.push(a);
                    occupied.push(((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0));
                    occupied.push(b);
                }
                chart
                    .plotting_area()
                    .draw(&PathElement::new(piece, st.color.stroke_width(lw)))?;
            }
        }
        let inside: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .map(|(a, b)| (*a, *b))
                .filter(|(a, b)| x.contains(*a) && y.contains(*b))
                .collect();
        any_point |= !inside.is_empty();
        occupied.extend(inside.iter().map(|(a, b)| (x.fraction(*a), y.fraction(*b))));
        if p.markers {
            let marks = inside
                .into_iter()
                .map(|c| Marker::new(c, st.shape, radius, st.color.filled()));
            chart.draw_series(marks)?;
        }
    }
    let plot = chart.plotting_area().strip_coord_spec();
    if !any_point && occupied.is_empty() {
        draw_note(&plot, "no data", t.label)?;
    }
    let entries = legend_entries(p.series, p.styles, p.lines, p.markers);
    draw_legend_box(&plot, &entries, choose_corner(p.legend, &occupied), t)
}

fn legend_entries(
    series: &[Series],
    styles: &[SeriesStyle],
    lines: bool,
    markers: bool,
) -> Vec<LegendEntry> {
    series
        .iter()
        .zip(styles)
        .filter(|(s, _)| !s.label.is_empty())
        .map(|(s, st)| LegendEntry {
            label: s.label.clone(),
            color: st.color,
            glyph: Glyph::Line {
                line: lines,
                marker: markers.then_some(st.shape),
            },
        })
        .collect()
}

/// Draws `series` as lines with markers (and vertical error bars where `y_err` is given)
/// into the PNG `path`, with a bold `title`, axis labels (put the units in them, e.g.
/// `"M_vir [h⁻¹ M☉]"`) and a legend of the labelled series.
///
/// Conventions: series i gets the i-th colour of [`crate::CATEGORICAL`] and the i-th of five
/// marker shapes. Points with a non-finite coordinate, or a non-positive one on a log axis,
/// are skipped and break the line; lines are clipped at the frame when a fixed range cuts
/// them. With no drawable point, the figure is drawn with a "no data" note.
///
/// # Errors
/// [`PlotError::Option`] for invalid options, [`PlotError::Data`] when a series' `x`, `y`
/// and `y_err` lengths differ; I/O and drawing errors. All name `path`.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    opts: &LineOptions,
) -> Result<(), PlotError> {
    opts.validate().map_err(|e| Failure::from(e).at(path))?;
    for s in series {
        s.check().map_err(|r| Failure::Data(r).at(path))?;
    }
    let styles: Vec<SeriesStyle> = (0..series.len()).map(series_style).collect();
    let (x, y) = fit_axes(series.iter(), opts);
    render_png(path, opts.size, |root| {
        let t = TextSizes::for_panel(opts.size.width, opts.size.height);
        let panel = LinePanel {
            caption: title,
            x_label,
            y_label,
            series,
            styles: &styles,
            x: &x,
            y: &y,
            lines: opts.lines,
            markers: opts.markers,
            legend: opts.legend,
        };
        draw_line_panel(root, &panel, &t)
    })
}

/// Draws a grid of line plots (e.g. one selection function per cluster redshift) into the
/// PNG `path`: a figure `title`, then one legend strip shared by all panels, then the panels
/// (each with its own title), row by row.
///
/// All panels share the x and y ranges (fixed by `opts` or fitted to all panels together),
/// so they can be compared by eye, and a series label has the same colour and marker in
/// every panel (styles are assigned to labels in order of first appearance; unlabelled
/// series are styled by their position in the panel). `opts.size` is ignored: the figure
/// size is `layout.size`. Data conventions and errors as in [`line_plot`]; a series' error
/// message names its panel.
pub fn panel_line_plots(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    panels: &[(String, Vec<Series>)],
    layout: &PanelLayout,
    opts: &LineOptions,
) -> Result<(), PlotError> {
    let opts = LineOptions {
        size: layout.size,
        ..opts.clone()
    };
    opts.validate().map_err(|e| Failure::from(e).at(path))?;
    layout.validate().map_err(|e| Failure::from(e).at(path))?;
    for (name, series) in panels {
        for s in series {
            s.check()
                .map_err(|r| Failure::Data(format!("panel `{name}`: {r}")).at(path))?;
        }
    }
    // One style per label across the figure.
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut legend: Vec<LegendEntry> = Vec::new();
    let styles: Vec<Vec<SeriesStyle>> = panels
        .iter()
        .map(|(_, series)| {
            series
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let key = if s.label.is_empty() {
                        format!("\u{0}#{i}")
                    } else {
                        s.label.clone()
                    };
                    let next = index.len();
                    let k = *index.entry(key).or_insert(next);
                    let st = series_style(k);
                    if k == next && !s.label.is_empty() {
                        legend.push(LegendEntry {
                            label: s.label.clone(),
                            color: st.color,
                            glyph: Glyph::Line {
                                line: opts.lines,
                                marker: opts.markers.then_some(st.shape),
                            },
                        });
                    }
                    st
                })
                .collect()
        })
        .collect();
    let (x, y) = fit_axes(panels.iter().flat_map(|(_, s)| s.iter()), &opts);
    render_png(path, layout.size, |root| {
        let (body, (rows, cols), t) = title_and_grid(root, title, layout, panels.len())?;
        if panels.is_empty() {
            return draw_note(&body, "no data", t.label);
        }
        let body = if opts.legend == LegendPosition::Hidden || legend.is_empty() {
            body
        } else {
            let h = strip_height(&body, &legend, &t);
            let (strip, rest) = body.split_vertically(h);
            draw_legend_strip(&strip, &legend, &t)?;
            rest
        };
        for (area, ((name, series), st)) in body
            .split_evenly((rows, cols))
            .iter()
            .zip(panels.iter().zip(&styles))
        {
            let panel = LinePanel {
                caption: name,
                x_label,
                y_label,
                series,
                styles: st,
                x: &x,
                y: &y,
                lines: opts.lines,
                markers: opts.markers,
                legend: LegendPosition::Hidden,
            };
            draw_line_panel(area, &panel, &t)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::png_check::assert_figure;

    fn selection_series() -> Vec<Series> {
        let m = vec![3e13, 6e13, 1e14, 2e14, 5e14, 1e15];
        let r = vec![0.01, 0.08, 0.3, 0.7, 0.95, 1.0];
        let e = r
            .iter()
            .map(|p: &f64| ((p - 0.05).max(0.0), (p + 0.05).min(1.0)))
            .collect();
        vec![
            Series::new("MRLens 3σ", m.clone(), r.clone()).with_errors(e),
            Series::new("GLIMPSE 4σ", m, r.iter().map(|p| p * 0.9).collect()),
        ]
    }

    #[test]
    fn line_plot_writes_a_png_of_the_requested_size() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("selection.png");
        let opts = LineOptions {
            log_x: true,
            y_range: Some((0.0, 1.0)),
            ..Default::default()
        };
        line_plot(
            &path,
            "z = 0.25",
            "M_vir [h⁻¹ M☉]",
            "detection rate",
            &selection_series(),
            &opts,
        )
        .unwrap();
        assert_figure(&path, 900, 600);
        let path = dir.path().join("small.png");
        let opts = LineOptions {
            size: FigureSize::new(420, 300),
            ..opts
        };
        line_plot(&path, "", "x", "y", &selection_series(), &opts).unwrap();
        assert_figure(&path, 420, 300);
    }

    #[test]
    fn line_plot_skips_nan_and_infinite_values() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nan.png");
        let s = Series::new(
            "noisy",
            vec![0.0, 1.0, f64::NAN, 3.0, 4.0, f64::INFINITY],
            vec![1.0, f64::NAN, 2.0, 3.0, f64::NEG_INFINITY, 5.0],
        )
        .with_errors(vec![
            (0.5, 1.5),
            (f64::NAN, 2.0),
            (1.0, 3.0),
            (2.5, f64::INFINITY),
            (0.0, 1.0),
            (4.0, 6.0),
        ]);
        line_plot(&path, "NaN", "x", "y", &[s], &LineOptions::default()).unwrap();
        assert_figure(&path, 900, 600);
    }

    #[test]
    fn empty_and_all_nan_series_give_a_no_data_figure() {
        let dir = tempfile::tempdir().unwrap();
        for (name, series) in [
            ("none.png", vec![]),
            ("empty.png", vec![Series::new("a", vec![], vec![])]),
            (
                "nan.png",
                vec![Series::new("a", vec![f64::NAN; 3], vec![1.0; 3])],
            ),
        ] {
            let path = dir.path().join(name);
            line_plot(&path, "nothing", "x", "y", &series, &LineOptions::default()).unwrap();
            assert_figure(&path, 900, 600);
        }
    }

    #[test]
    fn log_axes_skip_non_positive_values() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.png");
        let s = Series::new(
            "a",
            vec![-1.0, 0.0, 1.0, 10.0, 100.0],
            vec![1.0, 2.0, 0.0, -3.0, 4.0],
        )
        .with_errors(vec![(-1.0, 2.0); 5]);
        let opts = LineOptions {
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        line_plot(&path, "log", "x", "y", &[s], &opts).unwrap();
        assert_figure(&path, 900, 600);
        // Only one placeable point: a degenerate range on both axes, padded.
        let s = Series::new("b", vec![0.0, 5.0], vec![1.0, 5.0]);
        line_plot(&path, "one point", "x", "y", &[s], &opts).unwrap();
        assert_figure(&path, 900, 600);
    }

    #[test]
    fn constant_data_are_drawn_on_a_padded_range() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("flat.png");
        let s = Series::new("flat", vec![2.0; 4], vec![0.5; 4]);
        line_plot(&path, "flat", "x", "y", &[s], &LineOptions::default()).unwrap();
        assert_figure(&path, 900, 600);
    }

    #[test]
    fn data_outside_a_fixed_range_are_clipped_not_rejected() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("clip.png");
        let s = Series::new("a", vec![0.0, 1.0, 2.0, 3.0], vec![-0.5, 0.5, 1.5, 0.2]);
        let opts = LineOptions {
            y_range: Some((0.0, 1.0)),
            x_range: Some((0.5, 2.5)),
            ..Default::default()
        };
        line_plot(&path, "clipped", "x", "y", &[s], &opts).unwrap();
        assert_figure(&path, 900, 600);
    }

    #[test]
    fn inconsistent_series_and_bad_options_are_errors_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.png");
        let s = Series::new("short", vec![1.0, 2.0], vec![1.0]);
        let e = line_plot(&path, "t", "x", "y", &[s], &LineOptions::default()).unwrap_err();
        assert!(matches!(e, PlotError::Data { .. }), "{e}");
        assert!(
            e.to_string().contains("bad.png") && e.to_string().contains("short"),
            "{e}"
        );
        for opts in [
            LineOptions {
                y_range: Some((1.0, 0.0)),
                ..Default::default()
            },
            LineOptions {
                log_x: true,
                x_range: Some((0.0, 10.0)),
                ..Default::default()
            },
            LineOptions {
                y_range: Some((0.0, f64::NAN)),
                ..Default::default()
            },
            LineOptions {
                size: FigureSize::new(10, 10),
                ..Default::default()
            },
        ] {
            let e = line_plot(&path, "t", "x", "y", &[], &opts).unwrap_err();
            assert!(matches!(e, PlotError::Option { .. }), "{e}");
            assert!(e.to_string().contains("bad.png"), "{e}");
        }
        assert!(!path.exists());
    }

    #[test]
    fn panel_line_plots_writes_a_grid() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("panels.png");
        let panels: Vec<(String, Vec<Series>)> = (0..5)
            .map(|i| {
                (
                    format!("z_cl = {:.2}", 0.05 + 0.1 * i as f64),
                    selection_series(),
                )
            })
            .chain(std::iter::once(("empty".to_string(), vec![])))
            .collect();
        let opts = LineOptions {
            log_x: true,
            y_range: Some((0.0, 1.0)),
            ..Default::default()
        };
        let layout = PanelLayout::new(3, 1200, 700);
        panel_line_plots(
            &path,
            "Selection functions",
            "M_vir [h⁻¹ M☉]",
            "rate",
            &panels,
            &layout,
            &opts,
        )
        .unwrap();
        assert_figure(&path, 1200, 700);
        // No panels at all: a note, not an error.
        panel_line_plots(&path, "none", "x", "y", &[], &PanelLayout::default(), &opts).unwrap();
        assert_figure(&path, 1200, 800);
        // A bad series names its panel.
        let bad = vec![(
            "z = 0.15".to_string(),
            vec![Series::new("a", vec![1.0], vec![])],
        )];
        let e = panel_line_plots(&path, "t", "x", "y", &bad, &layout, &opts).unwrap_err();
        assert!(e.to_string().contains("z = 0.15"), "{e}");
    }
}
