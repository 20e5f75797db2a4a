//! Noise levels of the significance test (`docs/methods/glimpse.md` §7): the standard deviation of
//! each starlet coefficient of R†Wn for pure noise n, per (plane, band), analytically for
//! homogeneous noise and by Monte-Carlo propagation through the operator actually used.
//!
//! Internally the levels are in units of b = R†Wγ; those of the gradient step z = y − μ∇f
//! (the σ_{j,ℓ} of the spec) are μ times these. The kσ test is the same in either unit.

use crate::fft_operator::FftOperator;
use crate::seeds::{stream_seed, PURPOSE_MC_THRESHOLDS};
use crate::LineOfSight;
use ndarray::{Array2, Array3, Array4, Axis};
use num_complex::Complex64;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use wlmap_core::Result;
use wlmap_fourier::{Fft2, KaiserSquires, NyquistPolicy};
use wlmap_starlet::Starlet;

/// σ of the coefficient of band j, plane ℓ (b-units), uniform over the map or per pixel.
#[derive(Debug, Clone, PartialEq)]
pub enum NoiseLevels {
    /// `[plane][band]`.
    Uniform(Array2<f64>),
    /// `[plane][band][y][x]`.
    PerPixel(Array4<f64>),
}

impl NoiseLevels {
    /// σ at flat pixel index `p` of `(plane, band)`.
    #[inline]
    pub fn at(&self, plane: usize, band: usize, p: usize) -> f64 {
        match self {
            NoiseLevels::Uniform(a) => a[[plane, band]],
            NoiseLevels::PerPixel(a) => {
                let nx = a.shape()[3];
                a[[plane, band, p / nx, p % nx]]
            }
        }
    }

    /// The uniform table, if uniform.
    pub fn uniform(&self) -> Option<&Array2<f64>> {
        match self {
            NoiseLevels::Uniform(a) => Some(a),
            NoiseLevels::PerPixel(_) => None,
        }
    }
}

/// Analytic levels for homogeneous noise (`docs/methods/glimpse.md` §7.1): b_n is white in each
/// plane with plane-to-plane covariance M, so σ_{j,ℓ} = sqrt(M_ℓℓ) ν_j with ν_j the periodic-grid
/// starlet norms (`nu` holds the J wavelet bands). `[plane][band]`.
pub fn analytic_levels(los: &LineOfSight, nu: &[f64]) -> Array2<f64> {
    let s = los.sqrt_diagonal();
    Array2::from_shape_fn((s.len(), nu.len()), |(l, j)| s[l] * nu[j])
}

/// Exact per-pixel levels for per-pixel weights W_i(θ) (masks, variable counts): the
/// expectation of the Monte-Carlo estimate of `docs/methods/glimpse.md` §7.2, without its sampling
/// noise.
///
/// For independent Gaussian components of variance σ_i(θ)² = 1/W_i(θ), W_i n_i has
/// per-component variance W_i(θ), and band j of κ_E[W_i n_i] is C_j ⊛ (W_i n_i) (real part)
/// with the complex kernel C_j = F⁻¹(ψ̂_j D*), ψ_j the band-j starlet filter. Hence
/// Var α_{j,ℓ}(θ) = Σ_i Q_iℓ² (G_j ⊛ W_i)(θ) = (G_j ⊛ V_ℓ)(θ), G_j = |C_j|²,
/// V_ℓ = Σ_i Q_iℓ² W_i. For homogeneous weights this reduces to M_ℓℓ ν_j²
/// (`docs/methods/glimpse.md` §7.1). Each (plane, band) map is floored at 10 % of its maximum, as
/// the Monte-Carlo maps. `weights` is `[bin][y][x]`, `q` is `[bin][plane]`. `[plane][band][y][x]`.
pub fn analytic_levels_per_pixel(
    weights: &Array3<f64>,
    q: &Array2<f64>,
    starlet: &Starlet,
) -> Result<Array4<f64>> {
    let (_, ny, nx) = weights.dim();
    let (n_s, _, _) = starlet.coeff_shape();
    // Band filters: the analysis of a Dirac at the origin.
    let mut dirac = Array2::<f64>::zeros((ny, nx));
    dirac[[0, 0]] = 1.0;
    let psi = starlet.analysis(dirac.view())?;
    let filters: Vec<Array2<f64>> = (0..n_s - 1)
        .map(|j| psi.index_axis(Axis(0), j).to_owned())
        .collect();
    let mut out = weighted_filter_energy(weights, q, &filters)?;
    for mut pl in out.outer_iter_mut() {
        for mut band in pl.outer_iter_mut() {
            band.mapv_inplace(|v| v.max(0.0).sqrt());
            let max = band.iter().cloned().fold(0.0, f64::max);
            band.mapv_inplace(|t| t.max(0.1 * max));
        }
    }
    Ok(out)
}

/// E_{f,ℓ}(θ) = Σ_i Q_iℓ² Σ_θ' |C_f(θ − θ')|² W_i(θ'), C_f = F⁻¹(f̂ D*), for each real
/// filter f (`[y][x]`, centred at pixel (0, 0), periodic) and plane ℓ: the weighted energy of
/// the filter seen through the KS kernel, at every centre θ. For a starlet band filter it is
/// the variance of that band's coefficient of R†Wn (see [`analytic_levels_per_pixel`]); for a
/// synthesis atom φ (even, so C_f(−u) = C_f(u)) it is the Fisher information
/// H_pp = ⟨φ_p, R†WR φ_p⟩ of the atom's amplitude. No floor. `[plane][filter][y][x]`.
pub fn weighted_filter_energy(
    weights: &Array3<f64>,
    q: &Array2<f64>,
    filters: &[Array2<f64>],
) -> Result<Array4<f64>> {
    let (n_bins, ny, nx) = weights.dim();
    let n_planes = q.ncols();
    let npix = ny * nx;
    let fft = Fft2::new(ny, nx)?;
    let mut fws = fft.workspace();
    let ks = KaiserSquires::new(ny, nx, NyquistPolicy::Complex)?;
    let d = ks.kernel();
    let d = d.as_slice().expect("standard layout");
    let mut g_hat: Vec<Vec<Complex64>> = Vec::with_capacity(filters.len());
    let mut buf = vec![Complex64::new(0.0, 0.0); npix];
    for f in filters {
        for (b, &v) in buf.iter_mut().zip(f.iter()) {
            *b = Complex64::new(v, 0.0);
        }
        fft.forward_slice(&mut buf, &mut fws)?;
        for (b, dk) in buf.iter_mut().zip(d) {
            *b *= dk.conj();
        }
        fft.inverse_slice(&mut buf, &mut fws)?;
        for b in buf.iter_mut() {
            *b = Complex64::new(b.norm_sqr(), 0.0);
        }
        fft.forward_slice(&mut buf, &mut fws)?;
        g_hat.push(buf.clone());
    }
    let mut out = Array4::<f64>::zeros((n_planes, filters.len(), ny, nx));
    let mut v_hat = vec![Complex64::new(0.0, 0.0); npix];
    for l in 0..n_planes {
        v_hat.fill(Complex64::new(0.0, 0.0));
        for i in 0..n_bins {
            let c = q[[i, l]] * q[[i, l]];
            if c == 0.0 {
                continue;
            }
            let w = weights.index_axis(Axis(0), i);
            for (v, &wi) in v_hat.iter_mut().zip(w.iter()) {
                v.re += c * wi;
            }
        }
        fft.forward_slice(&mut v_hat, &mut fws)?;
        for (j, g) in g_hat.iter().enumerate() {
            for ((b, &v), &gk) in buf.iter_mut().zip(&v_hat).zip(g) {
                *b = v * gk;
            }
            fft.inverse_slice(&mut buf, &mut fws)?;
            let mut o = out.index_axis_mut(Axis(0), l);
            let mut o = o.index_axis_mut(Axis(0), j);
            let o = o.as_slice_mut().expect("standard layout");
            for (t, b) in o.iter_mut().zip(&buf) {
                *t = b.re.max(0.0);
            }
        }
    }
    Ok(out)
}

/// Monte-Carlo levels and, for pooled levels, their standard errors.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloLevels {
    /// The levels.
    pub levels: NoiseLevels,
    /// Standard error of each pooled level (`[plane][band]`) from the scatter between
    /// realisations; `None` for per-pixel maps.
    pub standard_error: Option<Array2<f64>>,
}

/// Draws noise realisation `r`: per bin, γ1 then γ2, rows then columns, N(0, σ²) with σ from
/// `sigma(bin, pixel)` (0 for masked pixels: the draw is still consumed so that the stream does
/// not depend on the mask). Seed: `stream_seed(seed, 0, r, 2)` (`docs/conventions.md`).
pub fn draw_noise(
    seed: u64,
    r: u64,
    sigma: &dyn Fn(usize, usize) -> f64,
    out: &mut Array3<Complex64>,
) {
    let mut rng = Pcg64::seed_from_u64(stream_seed(seed, 0, r, PURPOSE_MC_THRESHOLDS));
    let (nb, ny, nx) = out.dim();
    let npix = ny * nx;
    for b in 0..nb {
        let mut plane = out.index_axis_mut(Axis(0), b);
        let s = plane.as_slice_mut().expect("standard layout");
        for (p, z) in s.iter_mut().enumerate().take(npix) {
            let v: f64 = StandardNormal.sample(&mut rng);
            z.re = v * sigma(b, p);
        }
        for (p, z) in s.iter_mut().enumerate().take(npix) {
            let v: f64 = StandardNormal.sample(&mut rng);
            z.im = v * sigma(b, p);
        }
    }
}

/// Propagates `n_mc` noise realisations through b_n = R†Wn (`op`, whose weights must be
/// σ⁻² of the same `sigma`) and the starlet analysis of every plane (`docs/methods/glimpse.md`
/// §7.2). `pooled`: one level per (plane, band), σ² = mean over realisations and pixels of α², with
/// standard errors from the scatter of the per-realisation means; otherwise per-pixel maps
/// sqrt(mean_r α_r(θ)²), each (plane, band) map floored at 10 % of its maximum.
#[allow(clippy::too_many_arguments)]
pub fn monte_carlo_levels(
    op: &FftOperator,
    starlet: &Starlet,
    n_planes: usize,
    sigma: &dyn Fn(usize, usize) -> f64,
    n_bins: usize,
    n_mc: usize,
    seed: u64,
    pooled: bool,
) -> Result<MonteCarloLevels> {
    let (n_s, ny, nx) = starlet.coeff_shape();
    let n_bands = n_s - 1;
    let npix = ny * nx;
    let mut noise = Array3::<Complex64>::zeros((n_bins, ny, nx));
    let mut bn = Array3::<f64>::zeros((n_planes, ny, nx));
    let mut coeffs = Array3::<f64>::zeros((n_s, ny, nx));
    let mut ws = op.workspace();
    let mut sws = starlet.workspace();
    let mut sum = Array2::<f64>::zeros((n_planes, n_bands));
    let mut sum2 = Array2::<f64>::zeros((n_planes, n_bands));
    let mut acc = if pooled {
        Array4::<f64>::zeros((0, 0, 0, 0))
    } else {
        Array4::<f64>::zeros((n_planes, n_bands, ny, nx))
    };
    for r in 0..n_mc {
        draw_noise(seed, r as u64, sigma, &mut noise);
        op.adjoint(noise.view(), bn.view_mut(), true, &mut ws)?;
        for l in 0..n_planes {
            starlet.analysis_into(bn.index_axis(Axis(0), l), coeffs.view_mut(), &mut sws)?;
            for j in 0..n_bands {
                let band = coeffs.index_axis(Axis(0), j);
                let band = band.as_slice().expect("standard layout");
                if pooled {
                    let m = band.iter().map(|v| v * v).sum::<f64>() / npix as f64;
                    sum[[l, j]] += m;
                    sum2[[l, j]] += m * m;
                } else {
                    let mut a = acc.index_axis_mut(Axis(0), l);
                    let mut a = a.index_axis_mut(Axis(0), j);
                    for (t, &v) in a
                        .as_slice_mut()
                        .expect("standard layout")
                        .iter_mut()
                        .zip(band)
                    {
                        *t += v * v;
                    }
                }
            }
        }
    }
    let nmc = n_mc as f64;
    if pooled {
        let levels = sum.mapv(|s| (s / nmc).sqrt());
        let se = Array2::from_shape_fn((n_planes, n_bands), |(l, j)| {
            let mean = sum[[l, j]] / nmc;
            let var = (sum2[[l, j]] / nmc - mean * mean).max(0.0) * nmc / (nmc - 1.0);
            // SE(σ²) = sd/√n; SE(σ) = SE(σ²)/(2σ).
            (var / nmc).sqrt() / (2.0 * levels[[l, j]].max(f64::MIN_POSITIVE))
        });
        Ok(MonteCarloLevels {
            levels: NoiseLevels::Uniform(levels),
            standard_error: Some(se),
        })
    } else {
        acc.mapv_inplace(|s| (s / nmc).sqrt());
        for mut pl in acc.outer_iter_mut() {
            for mut band in pl.outer_iter_mut() {
                let max = band.iter().cloned().fold(0.0, f64::max);
                band.mapv_inplace(|v| v.max(0.1 * max));
            }
        }
        Ok(MonteCarloLevels {
            levels: NoiseLevels::PerPixel(acc),
            standard_error: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fft_operator::Weights;
    use wlmap_starlet::{Border, Generation};

    fn setup() -> (Array2<f64>, Starlet) {
        let q = Array2::from_shape_fn((3, 2), |(i, l)| {
            1e-2 * (1.0 + i as f64) * (1.0 + 0.5 * l as f64)
        });
        let st = Starlet::new(16, 16, 3, Border::Periodic, Generation::First).unwrap();
        (q, st)
    }

    #[test]
    fn per_pixel_levels_reduce_to_the_uniform_formula_for_homogeneous_noise() {
        // Σ_θ G_j(θ) = ‖ψ̂_j D*‖²/N = ν_j² because |D| = 1 off k = 0 and ψ̂_j(0) = 0:
        // both sides are the same sum computed two ways, to rounding (~1e-15).
        let (q, st) = setup();
        let sigma = [0.2, 0.3, 0.25];
        let w = Array3::from_shape_fn((3, 16, 16), |(i, _, _)| 1.0 / (sigma[i] * sigma[i]));
        let px = analytic_levels_per_pixel(&w, &q, &st).unwrap();
        let los = LineOfSight::new(q.clone(), &sigma);
        let nu: Vec<f64> = st.exact_noise_norms().uniform().unwrap()[..2].to_vec();
        let un = analytic_levels(&los, &nu);
        for ((l, j, _, _), &v) in px.indexed_iter() {
            assert!(
                (v - un[[l, j]]).abs() < 1e-12 * un[[l, j]],
                "{v} {}",
                un[[l, j]]
            );
        }
    }

    #[test]
    fn per_pixel_levels_match_monte_carlo_under_a_mask() {
        // 400 realisations: the per-pixel σ̂ has relative standard error 1/sqrt(2·400) = 3.5 %;
        // allow 5 standard errors at every pixel (max over ~500 pixel × band values of a
        // roughly normal deviate stays below ~3.5 SE), on the 10 %-floored maps of both.
        let (q, st) = setup();
        let mut sig = Array3::from_elem((3, 16, 16), 0.25);
        sig.slice_mut(ndarray::s![.., 0..5, ..]).fill(f64::INFINITY);
        sig.slice_mut(ndarray::s![1, .., 8..]).fill(0.5);
        let w = sig.mapv(|s: f64| if s.is_finite() { 1.0 / (s * s) } else { 0.0 });
        let an = analytic_levels_per_pixel(&w, &q, &st).unwrap();
        let op = FftOperator::new(16, 16, q, Weights::PerPixel(w)).unwrap();
        let sg = sig.clone();
        let f = move |b: usize, p: usize| {
            let v = sg[[b, p / 16, p % 16]];
            if v.is_finite() {
                v
            } else {
                0.0
            }
        };
        let mc = monte_carlo_levels(&op, &st, 2, &f, 3, 400, 7, false).unwrap();
        let NoiseLevels::PerPixel(mc) = mc.levels else {
            panic!("per-pixel")
        };
        let se = 1.0 / (2.0f64 * 400.0).sqrt();
        let mut worst = 0.0f64;
        for (a, m) in an.iter().zip(mc.iter()) {
            worst = worst.max((m / a - 1.0).abs() / se);
        }
        assert!(worst < 5.0, "worst deviation {worst:.2} standard errors");
        // The mask is visible: masked rows have a lower σ than open rows in band 0.
        assert!(an[[0, 0, 2, 8]] < 0.8 * an[[0, 0, 12, 3]]);
    }

    #[test]
    fn masking_pixels_never_raises_a_noise_level() {
        // Var α_{j,ℓ} = (G_j ⊛ V_ℓ) with G_j ≥ 0, so lowering weights pointwise (masking) lowers
        // every variance, and the 10 % floor (of a maximum that also drops) keeps the order:
        // max(a, 0.1 M_a) ≤ max(b, 0.1 M_b) when a ≤ b and M_a ≤ M_b. Exact up to FFT rounding
        // (~1e-15 relative; 1e-12 allowed). This is why GLIMPSE's masked reconstructions are
        // noisier next to a mask (docs/real-data.md §Masks): a significant coefficient there is
        // measured with less information.
        let (q, st) = setup();
        let full = Array3::from_shape_fn((3, 16, 16), |(i, y, x)| {
            1.0 / (0.2 + 0.01 * ((i * 7 + y * 3 + x) % 5) as f64).powi(2)
        });
        let mut masked = full.clone();
        masked.slice_mut(ndarray::s![.., .., 4..7]).fill(0.0);
        masked.slice_mut(ndarray::s![2, 10..13, ..]).fill(0.0);
        let a = analytic_levels_per_pixel(&full, &q, &st).unwrap();
        let b = analytic_levels_per_pixel(&masked, &q, &st).unwrap();
        let mut lower = 0;
        for (f, m) in a.iter().zip(b.iter()) {
            assert!(*m <= f * (1.0 + 1e-12), "masked {m} > unmasked {f}");
            lower += (*m < 0.99 * f) as usize;
        }
        // The mask is felt: a good share of the (plane, band, pixel) levels drop by > 1 %.
        assert!(lower > a.len() / 10, "{lower} of {}", a.len());
    }
}
