//! # wlmap-plot
//!
//! The figure-drawing layer of wlmap's study report. It knows nothing of the study: it takes
//! plain data (curves, binned histograms, 2D arrays, points) and writes PNG figures with a
//! title, labelled axes, legends and colour bars.
//!
//! Rendering is pure Rust (plotters' bitmap backend, text by `ab_glyph`) with DejaVu Sans
//! compiled in, so figures render the same on a bare machine without system fonts. Each
//! function writes to a temporary file in the destination directory and renames it onto the
//! destination when complete. Non-finite values are skipped rather than drawn, empty input
//! gives a figure with a "no data" note, and degenerate ranges are padded; only inconsistent
//! input (e.g. `x` and `y` of different lengths) is an error, and every error names the file.
//!
//! | function | figure |
//! |---|---|
//! | [`line_plot`] | selection function (rate vs mass, log x, error bars), ROC curve |
//! | [`panel_line_plots`] | one selection-function panel per cluster redshift |
//! | [`histogram_plot`], [`histogram_panels`] | centroid, false-rate and redshift histograms, Gaussian fits |
//! | [`heatmap`], [`heatmap_panels`] | maps (log colour scale, labels, overlays), pipeline stages, cube slices |
//! | [`scatter_plot`] | the (M_vir, z_cl) grid of the cluster fields |
//!
//! ```
//! use wlmap_plot::{line_plot, LineOptions, Series};
//! let dir = tempfile::tempdir().unwrap();
//! let mass = vec![3e13, 1e14, 3e14, 1e15];
//! let rate = vec![0.02, 0.31, 0.85, 1.0];
//! let bars = vec![(0.0, 0.06), (0.22, 0.41), (0.77, 0.91), (0.97, 1.0)];
//! let series = [Series::new("MRLens 3σ", mass, rate).with_errors(bars)];
//! let opts = LineOptions { log_x: true, y_range: Some((0.0, 1.0)), ..Default::default() };
//! let path = dir.path().join("selection.png");
//! line_plot(&path, "z = 0.25", "M_vir [h⁻¹ M☉]", "detection rate", &series, &opts).unwrap();
//! assert!(std::fs::metadata(&path).unwrap().len() > 0);
//! ```

mod axis;
mod clip;
mod colormap;
mod error;
mod figure;
mod font;
mod frame;
mod heatmap;
mod histogram_plot;
mod legend;
mod line_plot;
mod panel_layout;
mod scatter_plot;
mod series;
mod style;
mod tick_label;

#[cfg(test)]
mod png_check;
#[cfg(test)]
mod robustness;

pub use colormap::{
    categorical, coolwarm, label_color, relative_luminance, viridis, Colormap, Rgb, CATEGORICAL,
    LABEL_BACKGROUND,
};
pub use error::{InvalidOption, PlotError};
pub use figure::FigureSize;
pub use heatmap::{heatmap, heatmap_panels, HeatmapOptions};
pub use histogram_plot::{histogram_panels, histogram_plot, HistogramOptions};
pub use legend::LegendPosition;
pub use line_plot::{line_plot, panel_line_plots, LineOptions};
pub use panel_layout::PanelLayout;
pub use scatter_plot::{scatter_plot, ScatterOptions};
pub use series::{GaussianOverlay, HistSeries, Series};
