//! False-discovery-rate multiresolution support (`docs/methods/reconstruction-2d.md` §5.2;
//! Benjamini & Hochberg 1995).
//!
//! Each coefficient gets a two-sided Gaussian p-value `p = erfc(|w|/(√2 σ_b))`; the
//! Benjamini–Hochberg procedure at level `α_b = min(α g^b, 0.5)` then picks a cut `p_cut` per
//! band, and the band's equivalent threshold for the MEM rule (§5.4) is
//! `k_b = Φ⁻¹(1 − p_cut/2)`, set to 5 outside `(0, 5)`.

use serde::{Deserialize, Serialize};

/// Threshold used when the FDR cut gives no usable equivalent threshold
/// (`docs/methods/reconstruction-2d.md` §5.2).
pub const FDR_FALLBACK_K: f64 = 5.0;

/// Which Benjamini–Hochberg variant (`docs/methods/reconstruction-2d.md` §5.2, §5.8). Serialised as
/// `"textbook"` / `"sparse2d_compat"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FdrRule {
    /// Benjamini–Hochberg: with `p_(1) ≤ … ≤ p_(N)`, `k_max = max{k : p_(k) ≤ α k/N}`
    /// (1-based); ranks `≤ k_max` are significant; `p_cut = p_(k_max)`.
    #[default]
    Textbook,
    /// Sparse2D's variant: 0-based ranks, `p_cut` = the largest `p_(i)` with `p_(i) < α i/N`,
    /// significant iff `p < p_cut` (strict); p-values are forced to 0 when
    /// `|w|/(√2 σ_b) > 3.5` and to 1 when `|w| < 10⁻⁷`. Off by one relative to BH.
    Sparse2dCompat,
}

/// The per-band FDR level `α_b = min(α g^b, 0.5)` (`docs/methods/reconstruction-2d.md` §5.2),
/// `band` 0-based.
pub fn fdr_band_alpha(alpha: f64, growth: f64, band: usize) -> f64 {
    (alpha * growth.powi(band as i32)).min(0.5)
}

/// Two-sided Gaussian p-value of coefficient `w` with noise `sigma_b`:
/// `p = erfc(|w|/(√2 σ_b))`; with [`FdrRule::Sparse2dCompat`], `p = 0` when
/// `|w|/(√2 σ_b) > 3.5` and `p = 1` when `|w| < 10⁻⁷` (`docs/methods/reconstruction-2d.md` §5.2).
pub fn two_sided_p_value(w: f64, sigma_b: f64, rule: FdrRule) -> f64 {
    let z = w.abs() / (std::f64::consts::SQRT_2 * sigma_b);
    match rule {
        FdrRule::Textbook => libm::erfc(z),
        FdrRule::Sparse2dCompat => {
            if w.abs() < 1e-7 {
                1.0
            } else if z > 3.5 {
                0.0
            } else {
                libm::erfc(z)
            }
        }
    }
}

/// Result of the FDR procedure on one band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FdrCut {
    /// The cut p-value, `None` when nothing passes.
    pub p_cut: Option<f64>,
    /// Number of p-values declared significant.
    pub n_significant: usize,
}

impl FdrCut {
    /// Whether a coefficient with p-value `p` is significant under `rule` (`p ≤ p_cut` for
    /// `Textbook`, `p < p_cut` for `Sparse2dCompat`).
    pub fn is_significant(&self, p: f64, rule: FdrRule) -> bool {
        match (self.p_cut, rule) {
            (None, _) => false,
            (Some(c), FdrRule::Textbook) => p <= c,
            (Some(c), FdrRule::Sparse2dCompat) => p < c,
        }
    }

    /// The equivalent k-sigma threshold `k_b = Φ⁻¹(1 − p_cut/2)`
    /// (`docs/methods/reconstruction-2d.md` §5.2), set to [`FDR_FALLBACK_K`] = 5 when it is not in
    /// `(0, 5)` or when there is no cut.
    pub fn equivalent_k(&self) -> f64 {
        self.p_cut.map_or(FDR_FALLBACK_K, equivalent_k)
    }
}

/// Benjamini–Hochberg cut of the p-values in `sorted` at level `alpha`. `sorted` is sorted in
/// place (ascending, total order); it is the caller's scratch buffer.
pub fn fdr_cut(sorted: &mut [f64], alpha: f64, rule: FdrRule) -> FdrCut {
    sorted.sort_unstable_by(f64::total_cmp);
    let n = sorted.len() as f64;
    match rule {
        FdrRule::Textbook => {
            // k_max = max{k : p_(k) ≤ α k / N}, 1-based.
            let k_max = sorted
                .iter()
                .enumerate()
                .rev()
                .find(|(i, &p)| p <= alpha * (*i as f64 + 1.0) / n)
                .map(|(i, _)| i + 1);
            match k_max {
                None => FdrCut {
                    p_cut: None,
                    n_significant: 0,
                },
                Some(k) => {
                    let p_cut = sorted[k - 1];
                    FdrCut {
                        p_cut: Some(p_cut),
                        n_significant: sorted.partition_point(|&p| p <= p_cut),
                    }
                }
            }
        }
        FdrRule::Sparse2dCompat => {
            // p_cut = largest p_(i) with p_(i) < α i / N, 0-based; significant iff p < p_cut.
            let cut = sorted
                .iter()
                .enumerate()
                .filter(|(i, &p)| p < alpha * *i as f64 / n)
                .map(|(_, &p)| p)
                .fold(None, |m: Option<f64>, p| Some(m.map_or(p, |m| m.max(p))));
            match cut {
                None => FdrCut {
                    p_cut: None,
                    n_significant: 0,
                },
                Some(c) => FdrCut {
                    p_cut: Some(c),
                    n_significant: sorted.partition_point(|&p| p < c),
                },
            }
        }
    }
}

/// `Φ⁻¹(1 − p/2) = √2 erfc⁻¹(p)`, the two-sided Gaussian quantile of `p`, or
/// [`FDR_FALLBACK_K`] = 5 when it is not in `(0, 5)` (`docs/methods/reconstruction-2d.md` §5.2),
/// i.e. when `p ≥ 1` or `p ≤ erfc(5/√2) ≈ 5.73×10⁻⁷`. Solved by safeguarded Newton iteration on
/// `ln erfc(z/√2) = ln p` over `z ∈ (0, 5)` to 10⁻¹⁴ (libm `erfc`).
pub fn equivalent_k(p: f64) -> f64 {
    let g = |z: f64| libm::erfc(z * std::f64::consts::FRAC_1_SQRT_2);
    if !(p < 1.0 && p > g(FDR_FALLBACK_K)) {
        return FDR_FALLBACK_K;
    }
    let target = p.ln();
    let (mut lo, mut hi) = (0.0_f64, FDR_FALLBACK_K);
    let mut z = 1.0_f64;
    for _ in 0..200 {
        let e = g(z);
        let r = e.ln() - target; // decreasing in z
        if r > 0.0 {
            lo = z;
        } else {
            hi = z;
        }
        // d/dz ln erfc(z/√2) = −√(2/π) e^{−z²/2} / erfc(z/√2).
        let d = -0.797_884_560_802_865_4 * (-0.5 * z * z).exp() / e;
        let mut next = z - r / d;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - z).abs() < 1e-14 {
            return next;
        }
        z = next;
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("reconstruction_2d_values.json")
    }

    #[test]
    fn ten_p_value_example_gives_two_textbook_and_zero_compat_detections() {
        let r = &reference()["fdr"];
        let alpha = r["alpha"].as_f64().unwrap();
        let p: Vec<f64> = serde_json::from_value(r["p_values"].clone()).unwrap();
        let count = |rule| {
            let cut = fdr_cut(&mut p.clone(), alpha, rule);
            let n = p.iter().filter(|&&q| cut.is_significant(q, rule)).count();
            assert_eq!(n, cut.n_significant);
            n as u64
        };
        assert_eq!(
            count(FdrRule::Textbook),
            r["detections_textbook_BH"].as_u64().unwrap()
        );
        assert_eq!(
            count(FdrRule::Sparse2dCompat),
            r["detections_sparse2d_compat"].as_u64().unwrap()
        );
    }

    #[test]
    fn textbook_rule_rejects_every_rank_up_to_the_last_crossing() {
        // Sorted: 0.001, 0.025, 0.029, 0.03, 0.5. p_(2) = 0.025 > 0.05·2/5 fails its own line but
        // p_(4) = 0.03 ≤ 0.05·4/5 passes: BH rejects ranks 1–4.
        let mut p = vec![0.001, 0.5, 0.03, 0.029, 0.025];
        let cut = fdr_cut(&mut p, 0.05, FdrRule::Textbook);
        assert_eq!(cut.n_significant, 4);
        assert_eq!(cut.p_cut, Some(0.03));
    }

    #[test]
    fn compat_rule_detects_nothing_when_only_zero_p_values_pass() {
        // Rank 0 can never pass (p < 0); rank 1 needs p < α/N.
        let mut p = vec![0.0, 0.5, 0.6, 0.7];
        let cut = fdr_cut(&mut p, 0.05, FdrRule::Sparse2dCompat);
        assert_eq!(cut.n_significant, 0);
        assert_eq!(cut.equivalent_k(), FDR_FALLBACK_K);
    }

    #[test]
    fn equivalent_k_inverts_the_two_sided_p_value() {
        for &k in &[0.1, 1.0, 2.0, 3.0, 4.0, 4.9] {
            let p = two_sided_p_value(k, 1.0, FdrRule::Textbook);
            // Newton converged to 1e-14 on a well-conditioned (|d ln erfc/dz| ≥ 0.8) equation.
            assert!((equivalent_k(p) - k).abs() < 1e-12, "k={k}");
        }
        assert_eq!(equivalent_k(1.0), FDR_FALLBACK_K);
        assert_eq!(equivalent_k(1e-9), FDR_FALLBACK_K);
        assert_eq!(equivalent_k(0.0), FDR_FALLBACK_K);
        // Φ⁻¹(0.975) = 1.959963984540054.
        assert!((equivalent_k(0.05) - 1.959963984540054).abs() < 1e-12);
    }

    #[test]
    fn band_alpha_grows_geometrically_and_is_capped_at_one_half() {
        assert_eq!(fdr_band_alpha(0.05, 2.0, 0), 0.05);
        assert_eq!(fdr_band_alpha(0.05, 2.0, 2), 0.2);
        assert_eq!(fdr_band_alpha(0.05, 2.0, 4), 0.5);
    }

    #[test]
    fn compat_p_values_are_forced_at_both_ends() {
        assert_eq!(
            two_sided_p_value(5.0 * 1.0, 1.0, FdrRule::Sparse2dCompat),
            0.0
        );
        assert_eq!(two_sided_p_value(1e-8, 1.0, FdrRule::Sparse2dCompat), 1.0);
        let p = two_sided_p_value(1.0, 1.0, FdrRule::Sparse2dCompat);
        assert_eq!(p, two_sided_p_value(1.0, 1.0, FdrRule::Textbook));
    }
}
