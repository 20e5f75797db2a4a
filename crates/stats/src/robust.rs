//! Summaries of a sample: mean, median, MAD, Gaussian fit.

use serde::{Deserialize, Serialize};

/// Arithmetic mean, `None` for an empty sample.
pub fn mean(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        None
    } else {
        Some(xs.iter().sum::<f64>() / xs.len() as f64)
    }
}

/// Median (mean of the two central values for an even count), `None` for an empty sample.
pub fn median(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    let mut v = xs.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Median absolute deviation, median(|x − median(x)|), **unscaled** (the paper's convention;
/// multiply by 1.4826 for a Gaussian σ estimate).
pub fn mad(xs: &[f64]) -> Option<f64> {
    let m = median(xs)?;
    let d: Vec<f64> = xs.iter().map(|x| (x - m).abs()).collect();
    median(&d)
}

/// Maximum-likelihood Gaussian fit of a sample: μ = mean, σ = sqrt(mean((x − μ)²)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaussianFit {
    /// Fitted mean.
    pub mu: f64,
    /// Fitted standard deviation (ML, divisor n).
    pub sigma: f64,
}

/// Fits a Gaussian to a sample by maximum likelihood. The paper fits a Gaussian to the
/// histogram of per-field false-detection rates; the ML fit is the binning-independent
/// equivalent (identical in the limit of fine bins). `None` for an empty sample.
pub fn gaussian_fit(xs: &[f64]) -> Option<GaussianFit> {
    let mu = mean(xs)?;
    let var = xs.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / xs.len() as f64;
    Some(GaussianFit {
        mu,
        sigma: var.sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_mad_of_small_samples() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[5.0, 1.0, 3.0, 2.0]), Some(2.5));
        // |x − 3| = 2, 1, 0, 1, 6 → median 1
        assert_eq!(mad(&[1.0, 2.0, 3.0, 4.0, 9.0]), Some(1.0));
    }

    #[test]
    fn gaussian_fit_is_the_ml_estimate() {
        let f = gaussian_fit(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(f.mu, 2.5);
        assert!((f.sigma - 1.25f64.sqrt()).abs() < 1e-15);
    }
}
