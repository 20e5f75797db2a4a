//! The multiresolution support: which wavelet coefficients are significant (spec
//! `docs/methods/reconstruction-2d.md` §5.2).

use crate::fdr::{fdr_band_alpha, fdr_cut, two_sided_p_value, FdrRule};
use serde::{Deserialize, Serialize};

/// How significant coefficients are detected (`docs/methods/reconstruction-2d.md` §5.2). Serialised
/// as `"k_sigma"` / `"fdr"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Detection {
    /// `|w_b(x)| > k_b σ_b(x)` (strict), the paper's rule.
    #[default]
    KSigma,
    /// Benjamini–Hochberg false-discovery-rate control per band.
    Fdr,
}

/// k-sigma support of one band (`docs/methods/reconstruction-2d.md` §5.2):
/// `mask[i] = |w[i]| > k σ_b[i]` (strict), or `w[i] > k σ_b[i]` when `positive_only`. Returns the
/// number of significant coefficients. `w`, `sigma_b` and `mask` are the band's pixels in the same
/// order.
pub fn ksigma_band_support(
    w: &[f64],
    sigma_b: &[f64],
    k: f64,
    positive_only: bool,
    mask: &mut [bool],
) -> usize {
    let mut n = 0;
    for ((m, &c), &s) in mask.iter_mut().zip(w).zip(sigma_b) {
        let v = if positive_only { c } else { c.abs() };
        *m = v > k * s;
        n += usize::from(*m);
    }
    n
}

/// FDR support of band `band` (`docs/methods/reconstruction-2d.md` §5.2): p-values
/// `erfc(|w|/(√2 σ_b))`, Benjamini–Hochberg at `α_b = min(α g^b, 0.5)` with `rule`; with
/// `positive_only` a coefficient must also be > 0. `scratch` (length ≥ the band's pixel count)
/// holds the sorted p-values. Returns the number of significant coefficients and the equivalent
/// threshold `k_b` for the MEM rule (`Φ⁻¹(1 − p_cut/2)`, 5 when undefined or outside `(0, 5)`).
#[allow(clippy::too_many_arguments)]
pub fn fdr_band_support(
    w: &[f64],
    sigma_b: &[f64],
    band: usize,
    alpha: f64,
    growth: f64,
    rule: FdrRule,
    positive_only: bool,
    mask: &mut [bool],
    scratch: &mut [f64],
) -> (usize, f64) {
    let n = w.len();
    let p = &mut scratch[..n];
    for ((pi, &c), &s) in p.iter_mut().zip(w).zip(sigma_b) {
        *pi = two_sided_p_value(c, s, rule);
    }
    let cut = fdr_cut(p, fdr_band_alpha(alpha, growth, band), rule);
    let mut count = 0;
    for ((m, &c), &s) in mask.iter_mut().zip(w).zip(sigma_b) {
        *m = cut.is_significant(two_sided_p_value(c, s, rule), rule) && (!positive_only || c > 0.0);
        count += usize::from(*m);
    }
    (count, cut.equivalent_k())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ksigma_is_strict_and_two_sided_unless_positive_only() {
        let w = [3.0, 3.0000001, -3.5, 1.0];
        let s = [1.0; 4];
        let mut m = [false; 4];
        assert_eq!(ksigma_band_support(&w, &s, 3.0, false, &mut m), 2);
        assert_eq!(m, [false, true, true, false]);
        assert_eq!(ksigma_band_support(&w, &s, 3.0, true, &mut m), 1);
        assert_eq!(m, [false, true, false, false]);
    }

    #[test]
    fn fdr_support_agrees_with_its_cut() {
        // Ten coefficients whose p-values are the spec's example: textbook BH keeps 2.
        let p = [
            0.001, 0.008, 0.039, 0.041, 0.042, 0.06, 0.074, 0.205, 0.212, 0.216,
        ];
        let w: Vec<f64> = p.iter().map(|&q| crate::fdr::equivalent_k(q)).collect();
        let s = [1.0; 10];
        let mut m = [false; 10];
        let mut scratch = [0.0; 10];
        let (n, k) = fdr_band_support(
            &w,
            &s,
            0,
            0.05,
            2.0,
            FdrRule::Textbook,
            false,
            &mut m,
            &mut scratch,
        );
        assert_eq!(n, 2);
        assert!(m[0] && m[1] && !m[2]);
        // k_b = Φ⁻¹(1 − p_cut/2) with p_cut = 0.008 recovers w[1] (round trip to 1e-12).
        assert!((k - w[1]).abs() < 1e-9);
    }
}
