//! The plain data the drawing functions take: curves with optional error bars, and binned
//! histograms with an optional Gaussian curve.

/// One curve of a line plot: points `(x[i], y[i])`, joined in order, with optional vertical
/// error bars. Points with a non-finite coordinate (or a non-positive one on a log axis) are
/// not drawn and break the line.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates, as many as `x`.
    pub y: Vec<f64>,
    /// Error bars as absolute `(lower, upper)` bounds of y (not offsets), as many as `x`;
    /// a bar with a non-finite bound is not drawn.
    pub y_err: Option<Vec<(f64, f64)>>,
}

impl Series {
    /// A curve without error bars.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            y_err: None,
        }
    }

    /// The same curve with error bars given as absolute `(lower, upper)` bounds.
    pub fn with_errors(mut self, y_err: Vec<(f64, f64)>) -> Self {
        self.y_err = Some(y_err);
        self
    }

    /// Checks that `x`, `y` and `y_err` have the same length.
    pub(crate) fn check(&self) -> Result<(), String> {
        if self.x.len() != self.y.len() {
            return Err(format!(
                "series `{}`: x has {} values, y has {}",
                self.label,
                self.x.len(),
                self.y.len()
            ));
        }
        if let Some(e) = &self.y_err {
            if e.len() != self.x.len() {
                return Err(format!(
                    "series `{}`: {} points but {} error bars",
                    self.label,
                    self.x.len(),
                    e.len()
                ));
            }
        }
        Ok(())
    }

    /// The values that set the y range: the ordinates and the error-bar bounds of the points
    /// whose abscissa can be placed (finite, and positive on a log x axis). Unusable values
    /// come out as NaN, which range fitting ignores.
    pub(crate) fn y_extent_values(&self, log_x: bool) -> impl Iterator<Item = f64> + '_ {
        let ok = move |x: f64| x.is_finite() && (!log_x || x > 0.0);
        let errs = self
            .y_err
            .iter()
            .flatten()
            .zip(&self.x)
            .flat_map(move |(&(lo, hi), &x)| {
                if ok(x) {
                    [lo, hi]
                } else {
                    [f64::NAN, f64::NAN]
                }
            });
        self.x
            .iter()
            .zip(&self.y)
            .map(move |(x, y)| if ok(*x) { *y } else { f64::NAN })
            .chain(errs)
    }
}

/// A Gaussian curve drawn over a histogram:
/// y(x) = scale · exp(−(x − μ)² / 2σ²) / (σ √(2π)).
///
/// With `scale` = (number of entries) × (bin width), y(x) is the expected count per bin of a
/// normal distribution N(μ, σ²), i.e. the curve lies on the histogram it was fitted to.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianOverlay {
    /// Legend text; empty gives "Gaussian fit: μ = …, σ = …".
    pub label: String,
    /// Mean μ.
    pub mu: f64,
    /// Standard deviation σ > 0; a non-positive or non-finite σ draws nothing.
    pub sigma: f64,
    /// Area under the curve (entries × bin width for counts per bin).
    pub scale: f64,
}

impl GaussianOverlay {
    /// The curve's value at `x`.
    pub fn value(&self, x: f64) -> f64 {
        let z = (x - self.mu) / self.sigma;
        self.scale * (-0.5 * z * z).exp() / (self.sigma * (2.0 * std::f64::consts::PI).sqrt())
    }

    /// Whether the curve can be drawn (finite μ, scale; finite positive σ).
    pub(crate) fn is_drawable(&self) -> bool {
        self.mu.is_finite() && self.sigma.is_finite() && self.sigma > 0.0 && self.scale.is_finite()
    }

    /// The curve's maximum, scale / (σ √(2π)).
    pub(crate) fn peak(&self) -> f64 {
        self.value(self.mu)
    }
}

/// A binned histogram, drawn as a step outline over a light fill: bin i spans
/// `[edges[i], edges[i+1])` with height `counts[i]`. Bins with a non-finite edge or count are
/// not drawn.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HistSeries {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Bin edges, `counts.len() + 1` of them, strictly increasing where finite.
    pub edges: Vec<f64>,
    /// Height of each bin (counts, or rates: any non-negative quantity).
    pub counts: Vec<f64>,
    /// An optional Gaussian drawn as a dashed curve in the histogram's colour.
    pub fit: Option<GaussianOverlay>,
}

impl HistSeries {
    /// A histogram without a fitted curve.
    pub fn new(label: impl Into<String>, edges: Vec<f64>, counts: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            edges,
            counts,
            fit: None,
        }
    }

    /// The same histogram with a Gaussian curve.
    pub fn with_fit(mut self, fit: GaussianOverlay) -> Self {
        self.fit = Some(fit);
        self
    }

    /// Checks the edge count and that finite edges increase.
    pub(crate) fn check(&self) -> Result<(), String> {
        if self.edges.is_empty() && self.counts.is_empty() {
            return Ok(());
        }
        if self.edges.len() != self.counts.len() + 1 {
            return Err(format!(
                "histogram `{}`: {} bins need {} edges, got {}",
                self.label,
                self.counts.len(),
                self.counts.len() + 1,
                self.edges.len()
            ));
        }
        let finite: Vec<f64> = self
            .edges
            .iter()
            .copied()
            .filter(|e| e.is_finite())
            .collect();
        if let Some(w) = finite.windows(2).find(|w| w[1] <= w[0]) {
            return Err(format!(
                "histogram `{}`: bin edges must increase, found {} then {}",
                self.label, w[0], w[1]
            ));
        }
        Ok(())
    }

    /// The drawable bins `(lo, hi, count)`.
    pub(crate) fn bins(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.edges
            .windows(2)
            .zip(&self.counts)
            .map(|(e, &c)| (e[0], e[1], c))
            .filter(|(a, b, c)| a.is_finite() && b.is_finite() && c.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_overlay_integrates_to_scale() {
        let g = GaussianOverlay {
            label: String::new(),
            mu: 0.7,
            sigma: 0.2,
            scale: 12.5,
        };
        // Midpoint rule over ±8σ with 1600 steps: the truncated tails are < 1e-14 of the
        // mass and the midpoint error is O(h²·f'') ≈ 1e-7 relative.
        let (a, b, n) = (0.7 - 1.6, 0.7 + 1.6, 1600);
        let h = (b - a) / n as f64;
        let sum: f64 = (0..n).map(|i| g.value(a + (i as f64 + 0.5) * h) * h).sum();
        assert!((sum - 12.5).abs() < 1e-5, "{sum}");
        assert_eq!(g.peak(), g.value(0.7));
    }

    #[test]
    fn mismatched_lengths_are_reported_with_the_label() {
        let s = Series::new("MRLens 3σ", vec![1.0, 2.0], vec![1.0]);
        assert!(s.check().unwrap_err().contains("MRLens 3σ"));
        let s = Series::new("a", vec![1.0], vec![1.0]).with_errors(vec![]);
        assert!(s.check().is_err());
        let h = HistSeries::new("h", vec![0.0, 1.0], vec![1.0, 2.0]);
        assert!(h.check().is_err());
        let h = HistSeries::new("h", vec![0.0, 2.0, 1.0], vec![1.0, 2.0]);
        assert!(h.check().unwrap_err().contains("increase"));
        assert!(HistSeries::new("h", vec![], vec![]).check().is_ok());
    }

    #[test]
    fn bins_with_non_finite_parts_are_skipped() {
        let h = HistSeries::new(
            "h",
            vec![0.0, 1.0, f64::NAN, 3.0, 4.0],
            vec![1.0, 2.0, 3.0, f64::INFINITY],
        );
        assert_eq!(h.bins().collect::<Vec<_>>(), vec![(0.0, 1.0, 1.0)]);
    }
}
