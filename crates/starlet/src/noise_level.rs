//! Noise level of a map from the data themselves (`docs/methods/reconstruction-2d.md` §1.9, `Mad`
//! and `MedianResidual`).

use crate::noise_norms::infinite_grid_noise_norms;
use crate::{Generation, Starlet};
use ndarray::{Array2, ArrayView2, Axis};
use wlmap_core::{Error, Result};

/// Φ⁻¹(3/4): the MAD of a unit normal.
pub const MAD_TO_SIGMA: f64 = 0.6744897502;

/// Sparse2D's correction factor of the median-residual estimator (σ of `x − med₃ₓ₃(x)` per
/// unit input σ).
pub const MEDIAN_RESIDUAL_FACTOR: f64 = 0.972463;

fn finite_values(map: ArrayView2<f64>, what: &str) -> Result<Vec<f64>> {
    if map.is_empty() {
        return Err(Error::InvalidData(format!("{what} is empty")));
    }
    if map.iter().any(|v| !v.is_finite()) {
        return Err(Error::InvalidData(format!(
            "{what} contains non-finite values"
        )));
    }
    Ok(map.iter().copied().collect())
}

/// Median of `v` (mean of the two middle values for even length); reorders `v`.
fn median_in_place(v: &mut [f64]) -> f64 {
    let n = v.len();
    let mid = n / 2;
    let (lower, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    let m = *m;
    if n % 2 == 1 {
        m
    } else {
        let below = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (below + m)
    }
}

/// MAD noise estimate from the finest starlet band (`docs/methods/reconstruction-2d.md` §1.9,
/// `Mad`):
///
/// `σ̂ = median(|w_0 − median(w_0)|) / (0.6744897502 · ν_0)`,
///
/// with `ν_0` the band-0 noise norm of the generation that produced `w_0` (for a map,
/// [`Starlet::mad_sigma`] picks it). Medians of even-length samples are the mean of the two
/// middle values. Errors on an empty band, non-finite values or `ν_0 ≤ 0`.
pub fn mad_sigma(finest_band: ArrayView2<f64>, nu0: f64) -> Result<f64> {
    if !(nu0.is_finite() && nu0 > 0.0) {
        return Err(Error::param("nu0", nu0, "band-0 noise norm must be > 0"));
    }
    let mut v = finite_values(finest_band, "finest band")?;
    let med = median_in_place(&mut v);
    for x in v.iter_mut() {
        *x = (*x - med).abs();
    }
    Ok(median_in_place(&mut v) / (MAD_TO_SIGMA * nu0))
}

impl Starlet {
    /// MAD noise estimate of `image` (`docs/methods/reconstruction-2d.md` §1.9): computes the
    /// finest band `w_0` of this plan's generation and border and applies [`mad_sigma`] with the
    /// infinite-grid `ν_0` of that generation (0.8907963103 for gen 1, 0.9428834569 for gen 2) —
    /// the interior value; edge pixels of non-periodic borders are a small fraction of a large map
    /// (the spec quotes a ~0.3% low bias for `Cont` on 256²).
    pub fn mad_sigma(&self, image: ArrayView2<f64>) -> Result<f64> {
        let coarse = Starlet::new(self.nx(), self.ny(), 2, self.border(), self.generation())?;
        let c = coarse.analysis(image)?;
        let nu0 = infinite_grid_noise_norms(self.generation(), 2)?[0];
        mad_sigma(c.index_axis(Axis(0), 0), nu0)
    }
}

/// Median-residual noise estimate (`docs/methods/reconstruction-2d.md` §1.9, `MedianResidual`):
/// `r = map − med₃ₓ₃(map)` with a clamped (`Cont`) border, then an iterated 3σ clip — iteration 1
/// takes mean and standard deviation (population, 1/n) of all `r`, iterations 2 and 3 of the `r`
/// with `|r − mean| < 3σ` of the previous iteration — and `σ̂ = σ_3 / 0.972463` (Sparse2D's
/// factor). Errors on an empty or non-finite map.
pub fn median_residual_sigma(map: ArrayView2<f64>) -> Result<f64> {
    finite_values(map, "map")?;
    let (ny, nx) = map.dim();
    let mut residual = Array2::zeros((ny, nx));
    let mut win = [0.0f64; 9];
    for y in 0..ny {
        for x in 0..nx {
            let mut k = 0;
            for dy in -1isize..=1 {
                let yy = (y as isize + dy).clamp(0, ny as isize - 1) as usize;
                for dx in -1isize..=1 {
                    let xx = (x as isize + dx).clamp(0, nx as isize - 1) as usize;
                    win[k] = map[[yy, xx]];
                    k += 1;
                }
            }
            residual[[y, x]] = map[[y, x]] - median_in_place(&mut win);
        }
    }
    let mut mean = 0.0;
    let mut sigma = f64::INFINITY;
    for _ in 0..3 {
        let (mut n, mut s, mut s2) = (0usize, 0.0, 0.0);
        for &r in residual.iter() {
            if (r - mean).abs() < 3.0 * sigma {
                n += 1;
                s += r;
            }
        }
        let m = s / n as f64;
        for &r in residual.iter() {
            if (r - mean).abs() < 3.0 * sigma {
                s2 += (r - m) * (r - m);
            }
        }
        mean = m;
        sigma = (s2 / n as f64).sqrt();
        if sigma == 0.0 {
            break;
        }
    }
    Ok(sigma / MEDIAN_RESIDUAL_FACTOR)
}

/// Shorthand for the infinite-grid `ν_0` of a generation (the MAD normalisation).
pub fn finest_band_norm(generation: Generation) -> f64 {
    infinite_grid_noise_norms(generation, 2).expect("2 scales are valid")[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Border;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use rand_pcg::Pcg64;

    fn noise(n: usize, sigma: f64, seed: u64) -> Array2<f64> {
        let mut rng = Pcg64::seed_from_u64(seed);
        Array2::from_shape_fn((n, n), |_| {
            sigma * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut rng)
        })
    }

    #[test]
    fn median_of_odd_and_even_samples() {
        assert_eq!(median_in_place(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median_in_place(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
    }

    #[test]
    fn mad_estimator_recovers_white_noise_sigma_within_1_5_percent() {
        // Spec test 5: 256² white noise, σ = 0.3, gen 1, Cont. Scatter between realisations
        // is 0.4% (MAD of N values: relative s.e. 1.17/sqrt(N), inflated by the correlation of
        // neighbouring w_0) and the clamped border biases low by ~0.3%: 1.5% is > 3 s.e.
        let t = Starlet::new(256, 256, 2, Border::Cont, Generation::First).unwrap();
        for seed in [1u64, 2, 3] {
            let s = t.mad_sigma(noise(256, 0.3, seed).view()).unwrap();
            assert!((s / 0.3 - 1.0).abs() < 0.015, "seed {seed}: {s}");
        }
    }

    #[test]
    fn mad_estimator_scales_linearly_with_the_map() {
        let t = Starlet::new(64, 64, 3, Border::Periodic, Generation::Second).unwrap();
        let x = noise(64, 1.0, 9);
        let a = t.mad_sigma(x.view()).unwrap();
        let b = t.mad_sigma((&x * 2.5).view()).unwrap();
        // Medians commute with positive scaling exactly up to rounding.
        assert!((b - 2.5 * a).abs() < 1e-14 * b);
    }

    #[test]
    fn median_residual_estimator_has_its_known_bias_on_white_noise() {
        // The 0.972463 factor calibrates the *unclipped* std of r = x − med₃ₓ₃(x)
        // (Var r = σ²(1 − 2/9 + Var med₉/σ²) ≈ (0.9717σ)², with Cov(x_i, med) = σ²/9 by Basu's
        // theorem). r is heavier-tailed than a Gaussian, so the two 3σ clips remove ~3% more:
        // on Gaussian noise the estimator returns 0.9682 σ (independent numpy/scipy
        // implementation, 20 realisations of 256²: mean 0.96823, sd 0.00242). Bound: 4 sd.
        for seed in [4u64, 5, 6] {
            let s = median_residual_sigma(noise(256, 0.3, seed).view()).unwrap();
            assert!((s / 0.3 - 0.9682).abs() < 4.0 * 0.00242, "seed {seed}: {s}");
        }
    }

    #[test]
    fn estimators_reject_bad_input() {
        let mut x = noise(8, 1.0, 1);
        x[[2, 2]] = f64::NAN;
        assert!(median_residual_sigma(x.view()).is_err());
        assert!(mad_sigma(x.view(), 0.89).is_err());
        assert!(mad_sigma(noise(8, 1.0, 1).view(), 0.0).is_err());
    }
}
