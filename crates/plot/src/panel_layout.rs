//! The grid of a multi-panel figure.

use crate::error::{Failure, InvalidOption};
use crate::figure::{Canvas, FigureSize};
use crate::style::{bold, TextSizes};
use serde::{Deserialize, Serialize};

/// How a multi-panel figure is laid out: panels fill a grid row by row, left to right.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PanelLayout {
    /// Panels per row; 0 chooses ⌈√n⌉ for n panels. At most 64.
    pub columns: usize,
    /// Size of the whole figure. Default 1200 × 800.
    pub size: FigureSize,
}

impl Default for PanelLayout {
    fn default() -> Self {
        Self {
            columns: 0,
            size: FigureSize::new(1200, 800),
        }
    }
}

impl PanelLayout {
    /// `columns` panels per row in a figure of `width × height` pixels.
    pub fn new(columns: usize, width: u32, height: u32) -> Self {
        Self {
            columns,
            size: FigureSize::new(width, height),
        }
    }

    /// Checks the size and `columns ≤ 64`.
    pub fn validate(&self) -> Result<(), InvalidOption> {
        self.size.validate()?;
        if self.columns > 64 {
            return Err(InvalidOption {
                name: "columns",
                reason: format!("{} is outside [0, 64] (0 = automatic)", self.columns),
            });
        }
        Ok(())
    }

    /// (rows, columns) of the grid for `n ≥ 1` panels.
    pub(crate) fn grid(&self, n: usize) -> (usize, usize) {
        let n = n.max(1);
        let cols = if self.columns == 0 {
            (1..=n).find(|c| c * c >= n).unwrap_or(n)
        } else {
            self.columns.min(n)
        };
        (n.div_ceil(cols), cols)
    }
}

/// Splits `root` into a figure title and a grid for `n` panels; returns the areas of the
/// panels (row by row) and the text sizes suited to one panel.
pub(crate) fn title_and_grid<'b>(
    root: &Canvas<'b>,
    title: &str,
    layout: &PanelLayout,
    n: usize,
) -> Result<(Canvas<'b>, (usize, usize), TextSizes), Failure> {
    let fig = TextSizes::for_panel(layout.size.width, layout.size.height);
    let body = if title.is_empty() {
        root.clone()
    } else {
        root.margin(fig.px(8.0), 0, 0, 0)
            .titled(title, bold(fig.title * 1.05))?
    };
    let (rows, cols) = layout.grid(n);
    let (w, h) = body.dim_in_pixel();
    let t = TextSizes::for_panel(w / cols as u32, h / rows as u32);
    Ok((body, (rows, cols), t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_grid_is_nearly_square() {
        let l = PanelLayout::default();
        assert_eq!(l.grid(1), (1, 1));
        assert_eq!(l.grid(4), (2, 2));
        assert_eq!(l.grid(8), (3, 3));
        assert_eq!(PanelLayout::new(4, 1200, 400).grid(4), (1, 4));
        assert_eq!(PanelLayout::new(3, 1200, 400).grid(8), (3, 3));
        assert!(PanelLayout::new(65, 1200, 800).validate().is_err());
    }
}
