//! Scatter plots: unconnected points, e.g. the (M_vir, z_cl) grid of the 96 cluster fields.

use crate::error::{InvalidOption, PlotError};
use crate::figure::FigureSize;
use crate::legend::LegendPosition;
use crate::line_plot::{line_plot, LineOptions};
use crate::series::Series;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Options of [`scatter_plot`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScatterOptions {
    /// Figure size.
    pub size: FigureSize,
    /// Logarithmic x axis (non-positive x are not drawn).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive y are not drawn).
    pub log_y: bool,
    /// Fixed x range; `None` fits the data with 5 % padding.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data with 5 % padding.
    pub y_range: Option<(f64, f64)>,
}

impl ScatterOptions {
    /// Checks the size and the fixed ranges (finite, increasing, positive on log axes).
    pub fn validate(&self) -> Result<(), InvalidOption> {
        self.line_options().validate()
    }

    fn line_options(&self) -> LineOptions {
        LineOptions {
            size: self.size,
            log_x: self.log_x,
            log_y: self.log_y,
            x_range: self.x_range,
            y_range: self.y_range,
            lines: false,
            markers: true,
            legend: LegendPosition::Hidden,
        }
    }
}

/// Draws `points` `(x, y)` as markers (no lines, no legend) into the PNG `path`.
///
/// Points with a non-finite coordinate, or a non-positive one on a log axis, are skipped;
/// with none left the figure carries a "no data" note. Errors as in
/// [`line_plot`](crate::line_plot).
pub fn scatter_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64)],
    opts: &ScatterOptions,
) -> Result<(), PlotError> {
    let (x, y) = points.iter().copied().unzip();
    let series = [Series::new("", x, y)];
    line_plot(path, title, x_label, y_label, &series, &opts.line_options())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::png_check::assert_figure;

    #[test]
    fn scatter_plot_on_a_log_axis_skips_non_positive_points() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fields.png");
        let mut points: Vec<(f64, f64)> = (0..96)
            .map(|i| (0.05 + 0.1 * (i % 8) as f64, 3e13 * 1.37f64.powi(i / 8)))
            .collect();
        points.push((0.3, 0.0));
        points.push((0.3, -1e14));
        points.push((f64::NAN, 1e14));
        let opts = ScatterOptions {
            log_y: true,
            ..Default::default()
        };
        scatter_plot(
            &path,
            "Cluster fields",
            "z_cl",
            "M_vir [h⁻¹ M☉]",
            &points,
            &opts,
        )
        .unwrap();
        assert_figure(&path, 900, 600);
        scatter_plot(&path, "none", "z", "M", &[], &opts).unwrap();
        assert_figure(&path, 900, 600);
    }
}
