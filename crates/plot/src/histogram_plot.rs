//! Step histograms with optional Gaussian curves: centroid histograms, the per-field
//! false-detection rates with their Gaussian fit, redshift distributions of detections.

use crate::axis::{validate_range, Axis};
use crate::clip::clipped_polylines;
use crate::error::{Failure, InvalidOption, PlotError};
use crate::figure::{render_png, Canvas, FigureSize};
use crate::frame::build_frame;
use crate::legend::{choose_corner, draw_legend_box, Glyph, LegendEntry, LegendPosition};
use crate::panel_layout::{title_and_grid, PanelLayout};
use crate::series::HistSeries;
use crate::style::{draw_note, series_style, SeriesStyle, TextSizes};
use crate::tick_label::format_significant;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Points at which a Gaussian curve is sampled across the x range.
const CURVE_SAMPLES: usize = 400;

/// Options of [`histogram_plot`] and [`histogram_panels`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HistogramOptions {
    /// Figure size ([`histogram_plot`] only; panels take it from their [`PanelLayout`]).
    pub size: FigureSize,
    /// Logarithmic y axis: empty bins sit on the bottom of the axis.
    pub log_y: bool,
    /// Fixed x range; `None` spans all bin edges.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` is [0, 1.08 × the highest bin or curve] (log: fitted, padded).
    pub y_range: Option<(f64, f64)>,
    /// Legend placement. Default `Auto`.
    pub legend: LegendPosition,
}

impl HistogramOptions {
    /// Checks the size and the fixed ranges (finite, increasing, positive on a log y axis).
    pub fn validate(&self) -> Result<(), InvalidOption> {
        self.size.validate()?;
        validate_range("x_range", self.x_range, false)?;
        validate_range("y_range", self.y_range, self.log_y)
    }
}

fn fit_label(h: &HistSeries) -> Option<String> {
    let f = h.fit.as_ref().filter(|f| f.is_drawable())?;
    Some(if f.label.is_empty() {
        format!(
            "Gaussian fit: μ = {}, σ = {}",
            format_significant(f.mu, 3),
            format_significant(f.sigma, 3)
        )
    } else {
        f.label.clone()
    })
}

/// Axes for histograms: x over the drawable bins (or μ ± 3σ of a curve without bins), y from
/// zero (linear) to the highest bin or curve peak.
fn fit_axes<'a>(
    hists: impl Iterator<Item = &'a HistSeries> + Clone,
    opts: &HistogramOptions,
) -> (Axis, Axis) {
    let edges: Vec<f64> = hists
        .clone()
        .flat_map(|h| h.bins().flat_map(|(a, b, _)| [a, b]))
        .collect();
    let curves = hists
        .clone()
        .filter_map(|h| h.fit.as_ref().filter(|f| f.is_drawable()));
    let x = match opts.x_range {
        Some((a, b)) => Axis::new(a, b, false),
        None if !edges.is_empty() => {
            let (lo, hi) = edges
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &e| {
                    (l.min(e), h.max(e))
                });
            Axis::new(lo, hi, false)
        }
        None => {
            let ends = curves
                .clone()
                .flat_map(|f| [f.mu - 3.0 * f.sigma, f.mu + 3.0 * f.sigma]);
            Axis::fit(None, ends, false).unwrap_or_else(|| Axis::new(0.0, 1.0, false))
        }
    };
    let heights = hists
        .clone()
        .flat_map(|h| h.bins().map(|b| b.2))
        .chain(curves.map(|f| f.peak()));
    let y = match opts.y_range {
        Some((a, b)) => Axis::new(a, b, opts.log_y),
        None if opts.log_y => {
            Axis::fit(None, heights, true).unwrap_or_else(|| Axis::new(1.0, 10.0, true))
        }
        None => {
            let (lo, hi) = heights.fold((0.0f64, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
            if hi > lo {
                Axis::new(
                    if lo < 0.0 { lo * 1.08 } else { 0.0 },
                    if hi > 0.0 { hi * 1.08 } else { 0.0 },
                    false,
                )
            } else {
                Axis::new(0.0, 1.0, false)
            }
        }
    };
    (x, y)
}

struct HistPanel<'a> {
    caption: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    hists: &'a [HistSeries],
    styles: &'a [SeriesStyle],
    x: &'a Axis,
    y: &'a Axis,
    legend: LegendPosition,
}

fn draw_hist_panel(area: &Canvas, p: &HistPanel, t: &TextSizes) -> Result<(), Failure> {
    let chart = build_frame(area, Some(p.caption), p.x_label, p.y_label, p.x, p.y, t)?;
    let (x, y) = (p.x, p.y);
    let base = if y.is_log() { y.lo() } else { y.clamp(0.0) };
    let lw = t.px(2.0).max(1) as u32;
    let mut occupied = Vec::new();
    let mut any = false;
    let plot = chart.plotting_area();
    for (h, st) in p.hists.iter().zip(p.styles) {
        // Light fill first, so that outlines of all histograms stay visible.
        for (a, b, c) in h.bins() {
            if b <= x.lo() || a >= x.hi() {
                continue;
            }
            any = true;
            let top = y.clamp(c);
            let (xa, xb) = (x.clamp(a), x.clamp(b));
            plot.draw(&Rectangle::new(
                [(xa, base), (xb, top)],
                st.color.mix(0.16).filled(),
            ))?;
            let tx = x.fraction((xa + xb) / 2.0);
            let ty = y.fraction(top);
            // A bin occupies its whole column below its top for legend placement.
            occupied.extend((0..=4).map(|k| (tx, ty * k as f64 / 4.0)));
        }
        // The step outline: up at each bin's left edge, across, down where the run ends.
        let mut outline: Vec<(f64, f64)> = Vec::new();
        let mut last_edge: Option<f64> = None;
        let level = |c: f64| if y.is_log() && c <= y.lo() { y.lo() } else { c };
        for (e, &c) in h.edges.windows(2).zip(&h.counts) {
            let ok = e[0].is_finite() && e[1].is_finite() && c.is_finite();
            if !ok || last_edge != Some(e[0]) {
                if let Some(le) = last_edge {
                    outline.push((le, base));
                    outline.push((f64::NAN, f64::NAN));
                }
                last_edge = None;
            }
            if !ok {
                continue;
            }
            if last_edge.is_none() {
                outline.push((e[0], base));
            }
            outline.push((e[0], level(c)));
            outline.push((e[1], level(c)));
            last_edge = Some(e[1]);
        }
        if let Some(le) = last_edge {
            outline.push((le, base));
        }
        for piece in clipped_polylines(outline.into_iter(), x, y) {
            plot.draw(&PathElement::new(piece, st.color.stroke_width(lw)))?;
        }
        if let Some(f) = h.fit.as_ref().filter(|f| f.is_drawable()) {
            let samples = (0..=CURVE_SAMPLES).map(|i| {
                let xv = x.value_at(i as f64 / CURVE_SAMPLES as f64);
                (xv, f.value(xv))
            });
            for piece in clipped_polylines(samples, x, y) {
                occupied.extend(
                    piece
                        .iter()
                        .step_by(10)
                        .map(|(a, b)| (x.fraction(*a), y.fraction(*b))),
                );
                let style = st.color.stroke_width(lw);
                plot.draw(&DashedPathElement::new(piece, t.px(9.0), t.px(5.0), style))?;
            }
            any = true;
        }
    }
    let plot = plot.strip_coord_spec();
    if !any {
        draw_note(&plot, "no data", t.label)?;
    }
    let entries = legend_entries(p.hists, p.styles);
    draw_legend_box(&plot, &entries, choose_corner(p.legend, &occupied), t)
}

fn legend_entries(hists: &[HistSeries], styles: &[SeriesStyle]) -> Vec<LegendEntry> {
    let mut out = Vec::new();
    for (h, st) in hists.iter().zip(styles) {
        if !h.label.is_empty() {
            out.push(LegendEntry {
                label: h.label.clone(),
                color: st.color,
                glyph: Glyph::Patch,
            });
        }
        if let Some(label) = fit_label(h) {
            out.push(LegendEntry {
                label,
                color: st.color,
                glyph: Glyph::Dashed,
            });
        }
    }
    out
}

fn check_all<'a>(
    path: &Path,
    panels: impl Iterator<Item = (&'a str, &'a [HistSeries])>,
) -> Result<(), PlotError> {
    for (name, hists) in panels {
        for h in hists {
            h.check().map_err(|r| {
                let r = if name.is_empty() {
                    r
                } else {
                    format!("panel `{name}`: {r}")
                };
                Failure::Data(r).at(path)
            })?;
        }
    }
    Ok(())
}

/// Draws step histograms, each over a light fill of its colour, with each histogram's
/// optional Gaussian curve ([`HistSeries::fit`]) dashed in the same colour, into the PNG
/// `path`, with a legend of the labelled histograms and curves.
///
/// Bin i spans `[edges[i], edges[i+1])`; bins with a non-finite edge or count are skipped
/// (the outline is broken there); on a log y axis, empty bins sit on the bottom of the axis.
/// A curve without a label is labelled "Gaussian fit: μ = …, σ = …" (3 significant digits).
/// With nothing drawable the figure carries a "no data" note.
///
/// # Errors
/// [`PlotError::Data`] when `edges.len() != counts.len() + 1` or finite edges do not
/// increase; invalid options, I/O and drawing errors. All name `path`.
pub fn histogram_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    hists: &[HistSeries],
    opts: &HistogramOptions,
) -> Result<(), PlotError> {
    opts.validate().map_err(|e| Failure::from(e).at(path))?;
    check_all(path, std::iter::once(("", hists)))?;
    let styles: Vec<SeriesStyle> = (0..hists.len()).map(series_style).collect();
    let (x, y) = fit_axes(hists.iter(), opts);
    render_png(path, opts.size, |root| {
        let t = TextSizes::for_panel(opts.size.width, opts.size.height);
        let panel = HistPanel {
            caption: title,
            x_label,
            y_label,
            hists,
            styles: &styles,
            x: &x,
            y: &y,
            legend: opts.legend,
        };
        draw_hist_panel(root, &panel, &t)
    })
}

/// Draws a grid of histogram panels (e.g. one per method) into the PNG `path`: a figure
/// `title`, then the panels row by row, each with its own title and its own legend (as
/// `opts.legend`). Histogram i of every panel gets the i-th colour.
///
/// Unlike [`crate::panel_line_plots`], each panel fits its own ranges (unless `opts` fixes
/// them), because the quantities histogrammed per method may differ by orders of magnitude
/// (e.g. false-detection rates of 2.1 and 0.056 per map). `opts.size` is ignored: the figure
/// size is `layout.size`. Data conventions and errors as in [`histogram_plot`].
pub fn histogram_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    panels: &[(String, Vec<HistSeries>)],
    layout: &PanelLayout,
    opts: &HistogramOptions,
) -> Result<(), PlotError> {
    let opts = HistogramOptions {
        size: layout.size,
        ..opts.clone()
    };
    opts.validate().map_err(|e| Failure::from(e).at(path))?;
    layout.validate().map_err(|e| Failure::from(e).at(path))?;
    check_all(path, panels.iter().map(|(n, h)| (n.as_str(), h.as_slice())))?;
    render_png(path, layout.size, |root| {
        let (body, (rows, cols), t) = title_and_grid(root, title, layout, panels.len())?;
        if panels.is_empty() {
            return draw_note(&body, "no data", t.label);
        }
        for (area, (name, hists)) in body.split_evenly((rows, cols)).iter().zip(panels) {
            let styles: Vec<SeriesStyle> = (0..hists.len()).map(series_style).collect();
            let (x, y) = fit_axes(hists.iter(), &opts);
            let panel = HistPanel {
                caption: name,
                x_label,
                y_label,
                hists,
                styles: &styles,
                x: &x,
                y: &y,
                legend: opts.legend,
            };
            draw_hist_panel(area, &panel, &t)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::png_check::assert_figure;
    use crate::series::GaussianOverlay;

    fn edges(n: usize, lo: f64, w: f64) -> Vec<f64> {
        (0..=n).map(|i| lo + w * i as f64).collect()
    }

    #[test]
    fn histogram_with_a_gaussian_fit_writes_a_png() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("false_rates.png");
        let counts = vec![1.0, 3.0, 8.0, 15.0, 20.0, 18.0, 12.0, 6.0, 2.0, 1.0];
        let fit = GaussianOverlay {
            label: String::new(),
            mu: 0.78,
            sigma: 0.1,
            scale: 86.0 * 0.05,
        };
        let h = HistSeries::new("GLIMPSE 4σ", edges(10, 0.5, 0.05), counts).with_fit(fit);
        histogram_plot(
            &path,
            "False detections",
            "false detections per map",
            "fields",
            &[h],
            &HistogramOptions::default(),
        )
        .unwrap();
        assert_figure(&path, 900, 600);
    }

    #[test]
    fn log_histogram_with_empty_bins_and_nan_counts() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("centroids.png");
        let mut counts: Vec<f64> = (0..64)
            .map(|i| if i == 32 { 500.0 } else { 10.0 })
            .collect();
        counts[3] = 0.0;
        counts[7] = f64::NAN;
        counts[9] = -2.0;
        let mut e = edges(64, -0.5, 1.0);
        e[20] = f64::INFINITY;
        let h = [
            HistSeries::new("x", e, counts.clone()),
            HistSeries::new("y", edges(64, -0.5, 1.0), counts),
        ];
        let opts = HistogramOptions {
            log_y: true,
            ..Default::default()
        };
        histogram_plot(&path, "Centroids", "x [pixel]", "detections", &h, &opts).unwrap();
        assert_figure(&path, 900, 600);
    }

    #[test]
    fn empty_histograms_give_a_no_data_figure() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.png");
        histogram_plot(
            &path,
            "nothing",
            "x",
            "n",
            &[],
            &HistogramOptions::default(),
        )
        .unwrap();
        assert_figure(&path, 900, 600);
        let h = HistSeries::new("nan", vec![f64::NAN; 4], vec![1.0; 3]);
        histogram_plot(
            &path,
            "nothing",
            "x",
            "n",
            &[h],
            &HistogramOptions {
                log_y: true,
                ..Default::default()
            },
        )
        .unwrap();
        assert_figure(&path, 900, 600);
        // A curve alone (no bins) spans μ ± 3σ; a curve with σ = 0 is not drawable.
        let fit = GaussianOverlay {
            label: "fit".into(),
            mu: 1.0,
            sigma: 0.2,
            scale: 1.0,
        };
        let flat = GaussianOverlay {
            sigma: 0.0,
            ..fit.clone()
        };
        let h = [
            HistSeries::new("", vec![], vec![]).with_fit(fit),
            HistSeries::new("", vec![], vec![]).with_fit(flat),
        ];
        histogram_plot(&path, "curve", "x", "n", &h, &HistogramOptions::default()).unwrap();
        assert_figure(&path, 900, 600);
    }

    #[test]
    fn bad_edges_are_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad_hist.png");
        let h = HistSeries::new("h", vec![0.0, 1.0], vec![1.0, 2.0]);
        let e =
            histogram_plot(&path, "t", "x", "n", &[h], &HistogramOptions::default()).unwrap_err();
        assert!(
            matches!(e, PlotError::Data { .. }) && e.to_string().contains("bad_hist.png"),
            "{e}"
        );
        let opts = HistogramOptions {
            log_y: true,
            y_range: Some((0.0, 10.0)),
            ..Default::default()
        };
        let e = histogram_plot(&path, "t", "x", "n", &[], &opts).unwrap_err();
        assert!(matches!(e, PlotError::Option { .. }), "{e}");
    }

    #[test]
    fn histogram_panels_fit_each_panel() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("hist_panels.png");
        let panels = vec![
            (
                "MRLens 3σ".to_string(),
                vec![HistSeries::new(
                    "",
                    edges(8, 1.0, 0.25),
                    vec![2.0, 5.0, 9.0, 14.0, 12.0, 6.0, 3.0, 1.0],
                )],
            ),
            (
                "MRLens 4σ".to_string(),
                vec![HistSeries::new(
                    "",
                    edges(5, 0.0, 0.02),
                    vec![30.0, 40.0, 15.0, 8.0, 3.0],
                )],
            ),
            ("empty".to_string(), vec![]),
        ];
        histogram_panels(
            &path,
            "False detections",
            "per map",
            "fields",
            &panels,
            &PanelLayout::new(3, 1200, 450),
            &HistogramOptions::default(),
        )
        .unwrap();
        assert_figure(&path, 1200, 450);
    }
}
