//! Equal-risk significance thresholds next to masks (`mask_thresholds = "equal_risk"`, the
//! default; docs/real-data.md §Masks).
//!
//! With a mask, a coefficient next to it is measured with less information: the Fisher
//! information of the atom it brings into the support, H_pp = ⟨φ_p, R†WR φ_p⟩, drops. The
//! fit has no shrinkage (`docs/methods/glimpse.md` §14), so a false atom's amplitude is its
//! coefficient divided by H_pp, and its expected contribution to the squared map error, at a test
//! of significance k, is ∝ h(k)/H_pp with
//!
//! h(t) = ∫_t^∞ u² φ(u) du = t φ(t) + Q(t)   (φ, Q: standard normal density and upper tail).
//!
//! The plain test (same k everywhere) therefore makes the map *worse* next to a mask than
//! without it — measured 1.50 ± 0.13 × the unmasked error 1–4 px from a masked strip — even
//! though the false-detection rate is the same. The equal-risk test keeps k where the data are
//! complete and raises it to k' ≥ k where information is lost, so that a noise atom's expected
//! error is what it would be without the mask:
//!
//! h(k') = r h(k),   r = H_pp(masked) / H_pp(filled) ∈ (0, 1],
//!
//! "filled" being the same weights with every masked pixel (W_i = 0 in a bin that has data
//! elsewhere) given its bin's mean weight over its unmasked pixels. Without masked pixels the
//! thresholds are exactly the plain ones. Inside a wide mask r → 0 and k' is capped at
//! [`K_MAX`] (a coefficient of ≥ 20σ is still let in).

use crate::noise_levels::weighted_filter_energy;
use crate::{Atom, AtomDictionary};
use ndarray::{Array2, Array3, Array4, Axis};
use std::f64::consts::{FRAC_1_SQRT_2, PI};
use wlmap_core::Result;

/// Largest significance the equal-risk rule raises a threshold to.
pub const K_MAX: f64 = 20.0;

fn density(t: f64) -> f64 {
    (-0.5 * t * t).exp() / (2.0 * PI).sqrt()
}

/// h(t) = ∫_t^∞ u² φ(u) du = t φ(t) + Q(t): the expected u² 1{u > t} of a standard normal u
/// (the mean squared amplitude a one-sided test at t lets through from pure noise).
pub fn tail_risk(t: f64) -> f64 {
    t * density(t) + 0.5 * libm::erfc(t * FRAC_1_SQRT_2)
}

/// k' ≥ k with h(k') = r h(k) (`r` clamped to [0, 1]), capped at [`K_MAX`]; k' = k for r = 1.
/// Safeguarded Newton on ln h (h' = −t² φ), to 1e-13 in t. For many r at one k, use
/// [`EqualRisk`] (the same numbers, with h(k) and h(K_MAX) computed once).
pub fn equal_risk_k(k: f64, r: f64) -> f64 {
    EqualRisk::new(k).k_prime(r)
}

/// The solver of [`equal_risk_k`] for one k: h(k), its logarithm, the Newton slope at k and
/// h(K_MAX), computed once.
#[derive(Debug, Clone, Copy)]
pub struct EqualRisk {
    k: f64,
    h_k: f64,
    ln_h_k: f64,
    slope_k: f64,
    h_max: f64,
}

impl EqualRisk {
    /// The solver for significance `k`.
    pub fn new(k: f64) -> Self {
        let h_k = tail_risk(k);
        EqualRisk {
            k,
            h_k,
            ln_h_k: h_k.ln(),
            slope_k: -k * k * density(k) / h_k,
            h_max: tail_risk(K_MAX),
        }
    }

    /// k' for the information ratio `r` (see [`equal_risk_k`]).
    pub fn k_prime(&self, r: f64) -> f64 {
        let k = self.k;
        if r >= 1.0 || k >= K_MAX {
            return k;
        }
        let target = r.max(0.0) * self.h_k;
        if target <= self.h_max {
            return K_MAX;
        }
        let ln_target = target.ln();
        let (mut lo, mut hi) = (k, K_MAX);
        let mut t = k;
        for i in 0..100 {
            let (ln_h, dg) = if i == 0 {
                (self.ln_h_k, self.slope_k)
            } else {
                let h = tail_risk(t);
                (h.ln(), -t * t * density(t) / h)
            };
            let g = ln_h - ln_target;
            if g > 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let mut next = t - g / dg;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - t).abs() <= 1e-13 * t.max(1.0) || hi - lo <= 1e-13 * hi {
                return next;
            }
            t = next;
        }
        t
    }
}

/// The reference weights of the equal-risk rule: `weights` with every zero weight of a bin
/// that has data elsewhere replaced by that bin's mean weight over its pixels with data.
/// `None` when no pixel is masked (nothing to equalise). `[bin][y][x]`.
pub fn filled_weights(weights: &Array3<f64>) -> Option<Array3<f64>> {
    let mut filled = weights.clone();
    let mut any = false;
    for mut bin in filled.outer_iter_mut() {
        let (sum, n) = bin
            .iter()
            .filter(|&&w| w > 0.0)
            .fold((0.0, 0usize), |(s, n), &w| (s + w, n + 1));
        if n == 0 || n == bin.len() {
            continue;
        }
        any = true;
        let mean = sum / n as f64;
        bin.mapv_inplace(|w| if w > 0.0 { w } else { mean });
    }
    any.then_some(filled)
}

/// Threshold factors k'/k of the equal-risk rule, `[plane][band][y][x]`: at each coefficient
/// position, for the lattice atom that coefficient brings into the support. `None` when no
/// pixel is masked. `q` is `[bin][plane]`.
pub fn equal_risk_factors(
    weights: &Array3<f64>,
    q: &Array2<f64>,
    dict: &AtomDictionary,
    k: f64,
) -> Result<Option<Array4<f64>>> {
    let Some(filled) = filled_weights(weights) else {
        return Ok(None);
    };
    let (_, ny, nx) = weights.dim();
    let n_bands = dict.n_bands();
    let filters: Vec<Array2<f64>> = (0..n_bands)
        .map(|band| {
            let mut f = vec![0.0; ny * nx];
            let origin = Atom {
                plane: 0,
                band,
                y: 0,
                x: 0,
            };
            dict.stamp(&origin, 1.0, &mut f);
            Array2::from_shape_vec((ny, nx), f).expect("grid shape")
        })
        .collect();
    let masked = weighted_filter_energy(weights, q, &filters)?;
    let full = weighted_filter_energy(&filled, q, &filters)?;
    let solver = EqualRisk::new(k);
    let mut out = Array4::<f64>::ones(masked.raw_dim());
    let mut node = Array2::<f64>::zeros((ny, nx));
    for (l, mut plane) in out.outer_iter_mut().enumerate() {
        for (j, mut band) in plane.outer_iter_mut().enumerate() {
            let m = masked.index_axis(Axis(0), l);
            let m = m.index_axis(Axis(0), j);
            let f = full.index_axis(Axis(0), l);
            let f = f.index_axis(Axis(0), j);
            // k'/k once per lattice node (the solve is the costly part), then per position.
            let s = dict.spacing(j);
            for y in (0..ny).step_by(s) {
                for x in (0..nx).step_by(s) {
                    let (hm, hf) = (m[[y, x]], f[[y, x]]);
                    let r = if hf > 0.0 { hm / hf } else { 1.0 };
                    node[[y, x]] = solver.k_prime(r) / k;
                }
            }
            for ((y, x), v) in band.indexed_iter_mut() {
                let a = dict.lattice_atom(l, j, y, x);
                *v = node[[a.y, a.x]];
            }
        }
    }
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AtomLattice;

    #[test]
    fn tail_risk_is_the_second_moment_above_t() {
        // h(0) = E[u² 1{u > 0}] = 1/2 exactly; h(t) against a midpoint-rule integral of u² φ(u)
        // over [t, t + 12] (the rest is < 1e-30), step Δ = 2e-5: its error is
        // ≈ Δ²/24 · |f'(t)|/h(t) with f = u²φ, i.e. ≲ Δ² t³/24 ≈ 4e-9 relative at t = 6.
        assert!((tail_risk(0.0) - 0.5).abs() < 1e-15);
        for &t in &[1.0, 3.0, 4.0, 6.0] {
            let n = 600_000;
            let du = 12.0 / n as f64;
            let num: f64 = (0..n)
                .map(|i| {
                    let u = t + (i as f64 + 0.5) * du;
                    u * u * density(u) * du
                })
                .sum();
            let rel = tail_risk(t) / num - 1.0;
            assert!(rel.abs() < 1e-8, "t = {t}: {rel:e}");
        }
    }

    #[test]
    fn equal_risk_k_solves_its_equation_and_is_monotone() {
        let k = 4.0;
        assert_eq!(equal_risk_k(k, 1.0), k);
        assert_eq!(equal_risk_k(k, 1.5), k);
        assert_eq!(equal_risk_k(k, 0.0), K_MAX);
        let mut prev = k;
        for &r in &[0.999, 0.9, 0.7, 0.5, 0.2, 1e-3, 1e-10, 1e-40] {
            let kp = equal_risk_k(k, r);
            // The equation to the solver's 1e-13 in t: relative residual ≲ t² · 1e-13.
            let rel = tail_risk(kp) / (r * tail_risk(k)) - 1.0;
            assert!(rel.abs() < 1e-10, "r = {r}: k' = {kp}, residual {rel:e}");
            assert!(kp > prev, "k' must grow as r falls: {kp} after {prev}");
            prev = kp;
        }
        // Halving the information at k = 4 costs about a quarter of a sigma, not more.
        let half = equal_risk_k(k, 0.5);
        assert!(half > 4.1 && half < 4.3, "{half}");
    }

    #[test]
    fn no_masked_pixel_means_no_factors() {
        let dict = AtomDictionary::new(16, 16, 3, AtomLattice::Decimated);
        let q = Array2::from_elem((2, 2), 0.01);
        let w = Array3::from_shape_fn((2, 16, 16), |(i, y, x)| 1.0 + (i + y + x) as f64);
        assert!(filled_weights(&w).is_none());
        assert!(equal_risk_factors(&w, &q, &dict, 4.0).unwrap().is_none());
        // A bin without any data is absent, not masked.
        let mut w2 = w.clone();
        w2.index_axis_mut(Axis(0), 1).fill(0.0);
        assert!(filled_weights(&w2).is_none());
    }

    #[test]
    fn factors_raise_thresholds_near_a_mask_only() {
        // Columns 4…6 masked in both bins: factors ≥ 1 everywhere (masking only lowers H_pp,
        // r ≤ 1 up to FFT rounding), > 1 next to the strip, and → 1 far from it.
        let dict = AtomDictionary::new(32, 32, 3, AtomLattice::Decimated);
        let q = Array2::from_shape_fn((2, 2), |(i, l)| 0.01 * (1.0 + i as f64 + l as f64));
        let mut w = Array3::from_elem((2, 32, 32), 16.0);
        w.slice_mut(ndarray::s![.., .., 4..7]).fill(0.0);
        let f = equal_risk_factors(&w, &q, &dict, 4.0).unwrap().unwrap();
        assert!(f.iter().all(|&v| v >= 1.0));
        for l in 0..2 {
            for j in 0..3 {
                assert!(
                    f[[l, j, 10, 7]] > 1.01,
                    "next to the strip: {}",
                    f[[l, j, 10, 7]]
                );
                assert!(
                    f[[l, j, 10, 7]] > f[[l, j, 10, 21]],
                    "farther is closer to 1"
                );
                assert!(f[[l, j, 10, 21]] < 1.01, "far: {}", f[[l, j, 10, 21]]);
            }
        }
    }
}
