//! Masks and per-pixel noise in MRLens (the general, non-homogeneous path).
//!
//! The paper's MRLens assumes white κ noise, σ_b(x) = σ ν_b(x). With per-pixel shear noise
//! σ(q) (`NoiseSigma::PerPixel`, σ = +∞ at masked pixels, whose shear is set to 0 — the
//! zero-filling of `wlmap-ks`), the band coefficients are still a linear function of the
//! shear, w_b = T_b K_E γ, with T_b the starlet band and K_E the KS E-mode operator (both
//! circulant for the `periodic` starlet border and any Nyquist policy). Writing h_{b,1},
//! h_{b,2} for the responses of band b to a unit γ1 or γ2 at pixel 0, independent noise of
//! variance σ²(q) per component gives the exact per-pixel band noise
//!
//! **σ_b²(x) = Σ_q [h_{b,1}(x − q)² + h_{b,2}(x − q)²] σ²(q) = (H_b ⊛ σ²)(x)**,
//! H_b = h_{b,1}² + h_{b,2}², σ² = 0 where masked,
//!
//! a circular convolution done with one FFT of σ² and one inverse FFT per band; Ĥ_b is
//! tabulated at plan time. For uniform unmasked noise it reduces to σ ν_b (the wavelet bands
//! have no k = 0 response, so removing the mean mode changes nothing there).
//!
//! Deep inside large masks σ_b → 0 while the zero-filled data still leak signal there, so
//! every band map is floored at [`SIGMA_FLOOR_FRACTION`] of its maximum (the rule of
//! `docs/methods/glimpse.md` §7.2), and the α search of `docs/methods/reconstruction-2d.md`
//! §5.5 measures s_b over the unmasked pixels only (masked pixels carry no noise to match).
//!
//! Non-periodic borders (`cont`, `mirror`, …; the compat preset's `cont`) are not circulant:
//! their exact σ_b(x) would need one transform per pixel. There the band noise is estimated by
//! Monte Carlo with a control variate: `noise_mc` Gaussian shear-noise maps with the data's
//! σ(q) (0 where masked) go through the KS E mode and then through both the plan's starlet
//! (border B) and the periodic one, and
//!
//! **σ̂_b²(x) = σ_b,per²(x) · Σ_r w_{b,r}^B(x)² / Σ_r w_{b,r}^per(x)²**,
//!
//! σ_b,per the exact periodic propagation above. Where band b's filter does not reach the
//! border the two transforms coincide, the ratio is exactly 1 and σ̂_b is exact; near the
//! border the common draws cancel most of the Monte-Carlo scatter (a plain Monte-Carlo σ has
//! relative error 1/√(2N), 3.5 % at the default N = 400, and such jitter of the kσ thresholds
//! raises the false-detection rate measurably). Realisation r draws from the wlmap-core stream
//! `(noise_seed, 0, r, MonteCarloThresholds)`, so the estimate does not depend on threads.

use crate::plan::MrLensPlan;
use ndarray::{Array2, Array3, Axis};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use wlmap_core::{stream_seed, Error, Purpose, Result};
use wlmap_fourier::{Complex64, KaiserSquires};
use wlmap_starlet::{Border, Generation, Starlet};

/// Floor of the per-pixel band noise, as a fraction of the band's maximum over the map.
pub const SIGMA_FLOOR_FRACTION: f64 = 0.1;

/// Ĥ_b for every band (wavelet bands and coarse plane), `[N_s][npix]` in FFT order, of the
/// periodic starlet (kept for the control variate of non-periodic borders).
#[derive(Debug, Clone)]
pub(crate) struct NoiseKernels {
    h_hat: Vec<Vec<Complex64>>,
    periodic: Starlet,
}

impl NoiseKernels {
    /// Tabulates Ĥ_b for the KS policy of `ks` and the periodic gen-1 starlet of `scales` bands.
    pub(crate) fn new(ks: &KaiserSquires, scales: usize) -> Result<Self> {
        let (ny, nx) = ks.shape();
        let ns = scales;
        let periodic = Starlet::new(nx, ny, scales, Border::Periodic, Generation::First)?;
        let mut h = vec![Array2::<f64>::zeros((ny, nx)); ns];
        for component in 0..2 {
            let mut g1 = Array2::<f64>::zeros((ny, nx));
            let mut g2 = Array2::<f64>::zeros((ny, nx));
            if component == 0 {
                g1[[0, 0]] = 1.0;
            } else {
                g2[[0, 0]] = 1.0;
            }
            let (ke, _) = ks.shear_to_kappa(g1.view(), g2.view())?;
            let w = periodic.analysis(ke.view())?;
            for (b, hb) in h.iter_mut().enumerate() {
                *hb += &w.index_axis(Axis(0), b).mapv(|v| v * v);
            }
        }
        let fft = ks.fft();
        let mut ws = fft.workspace();
        let h_hat = h
            .iter()
            .map(|hb| {
                let mut buf: Vec<Complex64> = hb.iter().map(|&v| Complex64::new(v, 0.0)).collect();
                fft.forward_slice(&mut buf, &mut ws).map(|_| buf)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(NoiseKernels { h_hat, periodic })
    }

    /// σ_b(x) for every band, `[N_s · npix]`, from the per-pixel variance `var` (`[npix]`, 0
    /// where masked), each band floored at [`SIGMA_FLOOR_FRACTION`] of its maximum.
    pub(crate) fn band_sigma(&self, plan: &MrLensPlan, var: &[f64]) -> Result<Vec<f64>> {
        let mut out = Vec::with_capacity(self.h_hat.len() * var.len());
        for band in self.band_variance(plan, var)? {
            push_floored(&mut out, band.into_iter().map(f64::sqrt).collect())?;
        }
        Ok(out)
    }

    /// σ_b,per²(x) of the periodic starlet, unfloored, one `[npix]` vector per band.
    fn band_variance(&self, plan: &MrLensPlan, var: &[f64]) -> Result<Vec<Vec<f64>>> {
        let fft = plan.ks.fft();
        let mut ws = fft.workspace();
        let npix = var.len();
        let mut v_hat: Vec<Complex64> = var.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        fft.forward_slice(&mut v_hat, &mut ws)?;
        let mut out = Vec::with_capacity(self.h_hat.len());
        let mut buf = vec![Complex64::new(0.0, 0.0); npix];
        for h in &self.h_hat {
            for ((o, a), b) in buf.iter_mut().zip(&v_hat).zip(h) {
                *o = a * b;
            }
            fft.inverse_slice(&mut buf, &mut ws)?;
            // Rounding can make a zero variance slightly negative.
            out.push(buf.iter().map(|c| c.re.max(0.0)).collect());
        }
        Ok(out)
    }

    /// σ̂_b(x) for the plan's (non-periodic) border by the control-variate Monte Carlo of the
    /// module doc, `[N_s · npix]`, floored as [`NoiseKernels::band_sigma`]. `sigma` is the
    /// per-component σ(q), 0 where masked. Realisation r draws γ1 then γ2 in pixel order from
    /// `Pcg64(stream_seed(seed, 0, r, MonteCarloThresholds))`.
    pub(crate) fn control_variate_band_sigma(
        &self,
        plan: &MrLensPlan,
        sigma: &[f64],
        n: usize,
        seed: u64,
    ) -> Result<Vec<f64>> {
        let var: Vec<f64> = sigma.iter().map(|s| s * s).collect();
        let exact = self.band_variance(plan, &var)?;
        let border = monte_carlo_sums(plan, &plan.starlet, sigma, n, seed)?;
        let periodic = monte_carlo_sums(plan, &self.periodic, sigma, n, seed)?;
        let npix = sigma.len();
        let mut out = Vec::with_capacity(exact.len() * npix);
        for (b, ex) in exact.iter().enumerate() {
            let r = b * npix..(b + 1) * npix;
            let band = ex
                .iter()
                .zip(&border[r.clone()])
                .zip(&periodic[r])
                .map(|((e, sb), sp)| if *sp > 0.0 { (e * sb / sp).sqrt() } else { 0.0 })
                .collect();
            push_floored(&mut out, band)?;
        }
        Ok(out)
    }
}

/// Appends one band's σ_b(x), floored at [`SIGMA_FLOOR_FRACTION`] of its maximum.
fn push_floored(out: &mut Vec<f64>, band: Vec<f64>) -> Result<()> {
    let floor = SIGMA_FLOOR_FRACTION * band.iter().cloned().fold(0.0, f64::max);
    if floor <= 0.0 {
        return Err(Error::InvalidData(
            "MRLens: the band noise is zero everywhere (no unmasked pixel)".into(),
        ));
    }
    out.extend(band.into_iter().map(|v| v.max(floor)));
    Ok(())
}

/// Σ_r w_{b,r}(x)² over `n` shear-noise maps with per-component σ(q) (`sigma`, 0 where
/// masked) through the plan's KS E mode and `starlet`, `[N_s · npix]`; realisation r draws γ1
/// then γ2 in pixel order from `Pcg64(stream_seed(seed, 0, r, MonteCarloThresholds))`.
pub(crate) fn monte_carlo_sums(
    plan: &MrLensPlan,
    starlet: &Starlet,
    sigma: &[f64],
    n: usize,
    seed: u64,
) -> Result<Vec<f64>> {
    let (ny, nx) = (plan.grid.ny, plan.grid.nx);
    let (ns, _, _) = starlet.coeff_shape();
    let mut g1 = Array2::<f64>::zeros((ny, nx));
    let mut g2 = Array2::<f64>::zeros((ny, nx));
    let mut ke = Array2::<f64>::zeros((ny, nx));
    let mut kb = Array2::<f64>::zeros((ny, nx));
    let mut w = Array3::<f64>::zeros((ns, ny, nx));
    let mut ks_ws = plan.ks.workspace();
    let mut st_ws = starlet.workspace();
    let mut acc = vec![0.0; ns * ny * nx];
    for r in 0..n {
        let stream = stream_seed(seed, 0, r as u64, Purpose::MonteCarloThresholds);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(stream);
        for g in [&mut g1, &mut g2] {
            for (v, &s) in g.iter_mut().zip(sigma) {
                let z: f64 = StandardNormal.sample(&mut rng);
                *v = s * z;
            }
        }
        plan.ks.shear_to_kappa_into(
            g1.view(),
            g2.view(),
            ke.view_mut(),
            kb.view_mut(),
            &mut ks_ws,
        )?;
        starlet.analysis_into(ke.view(), w.view_mut(), &mut st_ws)?;
        for (a, v) in acc.iter_mut().zip(w.iter()) {
            *a += v * v;
        }
    }
    Ok(acc)
}

impl MrLensPlan {
    /// Checks that the configuration can use per-pixel noise: `noise_level = "known"` (the
    /// per-pixel σ of the data). `first_masked` names a masked pixel for the message, if any.
    pub(crate) fn check_per_pixel_support(
        &self,
        first_masked: Option<(usize, usize)>,
    ) -> Result<()> {
        let what = match first_masked {
            Some((x, y)) => format!("masked pixels (e.g. pixel (x={x}, y={y}))"),
            None => "per-pixel noise".to_string(),
        };
        if self.switches.noise_level != crate::NoiseLevel::Known {
            return Err(Error::InvalidData(format!(
                "MRLens with {what} needs noise_level = \"known\" (the per-pixel σ of the data); this plan uses {:?}",
                self.switches.noise_level
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MrLens, MrLensParams};
    use rand::{Rng, SeedableRng};
    use wlmap_core::{Cosmology, Grid, RedshiftBin, Survey};

    fn plan(n: usize, scales: usize) -> MrLensPlan {
        plan_with_border(n, scales, None)
    }

    fn plan_with_border(
        n: usize,
        scales: usize,
        border: Option<wlmap_starlet::Border>,
    ) -> MrLensPlan {
        let survey = Survey::new(
            Grid::new(n, n, 1.0).unwrap(),
            vec![RedshiftBin::single_plane(1.0, 30.0)],
            0.25,
            Cosmology::paper(),
        )
        .unwrap();
        MrLens::new(MrLensParams {
            scales,
            border,
            ..MrLensParams::default()
        })
        .unwrap()
        .plan_mrlens(&survey)
        .unwrap()
    }

    /// σ_b²(x) = Σ_q [r1_q(x)² + r2_q(x)²] σ²(q) with r_q the band response (plan's KS and
    /// starlet, any border) to a unit γ1 or γ2 at pixel q: one transform per pixel and
    /// component, `[N_s · n²]`, unfloored.
    fn explicit_band_variance(p: &MrLensPlan, n: usize, var: &[f64]) -> Vec<f64> {
        let (ns, _, _) = p.starlet.coeff_shape();
        let mut want = vec![0.0; ns * n * n];
        for q in 0..n * n {
            for comp in 0..2 {
                let mut g = [Array2::<f64>::zeros((n, n)), Array2::<f64>::zeros((n, n))];
                g[comp][[q / n, q % n]] = 1.0;
                let (ke, _) = p.ks.shear_to_kappa(g[0].view(), g[1].view()).unwrap();
                let w = p.starlet.analysis(ke.view()).unwrap();
                for (i, v) in w.iter().enumerate() {
                    want[i] += v * v * var[q];
                }
            }
        }
        want
    }

    #[test]
    fn uniform_noise_gives_sigma_times_the_band_norms() {
        // Unit-variance white shear noise: the unitary KS E map is white with variance 1 except
        // for the mean mode, to which the wavelet bands do not respond, so σ_b = ν_b exactly
        // (rounding of FFTs of 64² values: 1e-12 relative).
        let p = plan(64, 6);
        let k = &p.noise_kernels;
        let s = k.band_sigma(&p, &vec![0.04; 64 * 64]).unwrap();
        for b in 0..5 {
            let nu = p.noise_norms()[[b, 0, 0]];
            for x in [0, 777, 4095] {
                let got = s[b * 4096 + x];
                assert!(
                    (got / (0.2 * nu) - 1.0).abs() < 1e-12,
                    "band {b}: {got} vs {}",
                    0.2 * nu
                );
            }
        }
    }

    #[test]
    fn masked_band_noise_is_the_explicit_sum_over_pixels() {
        // σ_b²(x) = Σ_q [r1_q(x)² + r2_q(x)²] σ²(q), with r_q the band response to a unit γ1 or
        // γ2 at pixel q, computed one pixel at a time (16² × 2 transforms), against the FFT
        // convolution; random σ² with a masked strip. Rounding only: 1e-12 relative.
        let n = 16;
        let p = plan(n, 3);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let var: Vec<f64> = (0..n * n)
            .map(|i| {
                if (5..8).contains(&(i % n)) {
                    0.0
                } else {
                    rng.random_range(0.5..2.0)
                }
            })
            .collect();
        let mut want = explicit_band_variance(&p, n, &var);
        for b in 0..3 {
            let band = &mut want[b * n * n..(b + 1) * n * n];
            let max = band.iter().cloned().fold(0.0, f64::max).sqrt();
            for v in band.iter_mut() {
                *v = v.sqrt().max(SIGMA_FLOOR_FRACTION * max);
            }
        }
        let got = p.noise_kernels.band_sigma(&p, &var).unwrap();
        for (a, b) in got.iter().zip(&want) {
            assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn masks_need_the_known_noise_level() {
        let mut p = plan(32, 4);
        p.switches.noise_level = crate::NoiseLevel::Mad;
        let e = p
            .check_per_pixel_support(Some((3, 4)))
            .unwrap_err()
            .to_string();
        assert!(e.contains("x=3, y=4") && e.contains("known"), "{e}");
        assert!(p
            .check_per_pixel_support(None)
            .unwrap_err()
            .to_string()
            .contains("known"));
    }

    /// Per-pixel variance with a masked strip (columns 5 … 7) and random σ² ∈ [0.5, 2) elsewhere.
    fn strip_variance(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..n * n)
            .map(|i| {
                if (5..8).contains(&(i % n)) {
                    0.0
                } else {
                    rng.random_range(0.5..2.0)
                }
            })
            .collect()
    }

    /// Largest |σ̂/σ − 1| in units of the Monte-Carlo standard error 1/√(2N) (the relative SE of
    /// a standard deviation estimated from N zero-mean Gaussian draws).
    fn worst_deviation(mc: &[f64], exact: &[f64], n_mc: usize) -> f64 {
        let se = 1.0 / (2.0 * n_mc as f64).sqrt();
        mc.iter()
            .zip(exact)
            .map(|(a, b)| (a / b - 1.0).abs() / se)
            .fold(0.0, f64::max)
    }

    #[test]
    fn plain_monte_carlo_band_noise_matches_the_exact_periodic_propagation() {
        // The Monte-Carlo sums through the periodic starlet estimate the exact convolution:
        // 32² pixels × 4 bands ≈ 4100 values; the largest of that many normal deviates stays
        // below ~4.2, so 5 SE (the floors of both maps move with their maxima, within the same
        // few SE).
        let p = plan(32, 4);
        let var = strip_variance(32, 11);
        let sigma: Vec<f64> = var.iter().map(|v| v.sqrt()).collect();
        let exact = p.noise_kernels.band_sigma(&p, &var).unwrap();
        let n_mc = 400;
        let sums = monte_carlo_sums(&p, &p.starlet, &sigma, n_mc, 5).unwrap();
        let mut mc = Vec::new();
        for band in sums.chunks(32 * 32) {
            push_floored(
                &mut mc,
                band.iter().map(|a| (a / n_mc as f64).sqrt()).collect(),
            )
            .unwrap();
        }
        let worst = worst_deviation(&mc, &exact, n_mc);
        assert!(worst < 5.0, "worst deviation {worst:.2} SE");
        // Same seed → the same sums; another seed → other ones.
        assert_eq!(
            sums,
            monte_carlo_sums(&p, &p.starlet, &sigma, n_mc, 5).unwrap()
        );
        assert_ne!(
            sums,
            monte_carlo_sums(&p, &p.starlet, &sigma, n_mc, 6).unwrap()
        );
    }

    #[test]
    fn control_variate_band_noise_matches_the_explicit_sum_for_the_cont_border() {
        // Non-periodic (cont) border: σ_b²(x) = Σ_q [r1_q(x)² + r2_q(x)²] σ²(q) computed one
        // pixel at a time (24² × 2 transforms) is exact for any linear transform. The
        // control-variate estimate is exact (to rounding, 1e-12) wherever the band's filter does
        // not reach the border, and within 5 plain-Monte-Carlo SE elsewhere.
        let n = 24;
        let p = plan_with_border(n, 3, Some(Border::Cont));
        let var = strip_variance(n, 3);
        let want = explicit_band_variance(&p, n, &var);
        let mut exact = Vec::new();
        for band in want.chunks(n * n) {
            push_floored(&mut exact, band.iter().map(|v| v.sqrt()).collect()).unwrap();
        }
        let sigma: Vec<f64> = var.iter().map(|v| v.sqrt()).collect();
        let n_mc = 400;
        let cv = p
            .noise_kernels
            .control_variate_band_sigma(&p, &sigma, n_mc, 9)
            .unwrap();
        let worst = worst_deviation(&cv, &exact, n_mc);
        assert!(worst < 5.0, "worst deviation {worst:.2} SE");
        // Band j = c_j − c_{j+1} uses the smoothings 0 … j, of half-widths 2·2^i, so it sees the
        // border only within h_j = 2 (2^(j+1) − 1) px of an edge: 2 px for band 0, 6 for band 1.
        let mut interior = 0;
        for (band, h) in [(0usize, 2usize), (1, 6)] {
            for y in h..n - h {
                for x in h..n - h {
                    let i = band * n * n + y * n + x;
                    assert!(
                        (cv[i] / exact[i] - 1.0).abs() < 1e-12,
                        "band {band} ({x}, {y}): {} vs {}",
                        cv[i],
                        exact[i]
                    );
                    interior += 1;
                }
            }
        }
        assert!(interior > 0);
        // The border matters: the cont-border σ differs from the periodic one near the edges
        // by much more than the Monte-Carlo error.
        let per = plan(n, 3);
        let periodic = per.noise_kernels.band_sigma(&per, &var).unwrap();
        assert!(worst_deviation(&cv, &periodic, n_mc) > 10.0);
    }

    #[test]
    fn estimated_noise_levels_ignore_per_pixel_sigma_but_refuse_masks() {
        // The compat preset (cont border, map_std): inhomogeneous unmasked σ runs the
        // homogeneous path (the level is measured on the map, the data's σ unused), exactly as
        // with the same shear declared homogeneous; a masked pixel is refused, naming it.
        use wlmap_core::{NoiseSigma, Plan, ShearMaps};
        let survey = wlmap_core::Survey::new(
            Grid::new(32, 32, 1.0).unwrap(),
            vec![RedshiftBin::single_plane(1.0, 30.0)],
            0.25,
            Cosmology::paper(),
        )
        .unwrap();
        let p = MrLens::new(MrLensParams {
            scales: 4,
            preset: crate::Preset::Compat,
            ..MrLensParams::default()
        })
        .unwrap()
        .plan_mrlens(&survey)
        .unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(8);
        let g = |rng: &mut rand_pcg::Pcg64| {
            ndarray::Array3::from_shape_fn((1, 32, 32), |_| rng.random_range(-0.1..0.1))
        };
        let (g1, g2) = (g(&mut rng), g(&mut rng));
        let sig = ndarray::Array3::from_shape_fn((1, 32, 32), |(_, y, _)| 0.04 + 0.001 * y as f64);
        let per_pixel =
            ShearMaps::new(g1.clone(), g2.clone(), NoiseSigma::PerPixel(sig.clone())).unwrap();
        let homogeneous =
            ShearMaps::new(g1.clone(), g2.clone(), NoiseSigma::PerBin(vec![0.05])).unwrap();
        assert_eq!(
            p.reconstruct(&per_pixel).unwrap().map,
            p.reconstruct(&homogeneous).unwrap().map
        );
        let mut masked = sig;
        masked[[0, 7, 3]] = f64::INFINITY;
        let e = p
            .reconstruct(&ShearMaps::new(g1, g2, NoiseSigma::PerPixel(masked)).unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("x=3, y=7") && e.contains("known"), "{e}");
    }

    #[test]
    fn the_per_mask_band_sigma_cache_returns_what_a_recomputation_gives() {
        // Same masked data twice (hit), another mask (miss), the first again: each equal to a
        // fresh plan's reconstruction, for the exact (periodic) and Monte-Carlo (cont) borders.
        use wlmap_core::{NoiseSigma, Plan, ShearMaps};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let g = |rng: &mut rand_pcg::Pcg64| {
            ndarray::Array3::from_shape_fn((1, 32, 32), |_| rng.random_range(-0.1..0.1))
        };
        let (g1, g2) = (g(&mut rng), g(&mut rng));
        let data = |cols: std::ops::Range<usize>| {
            let mut sig = ndarray::Array3::from_elem((1, 32, 32), 0.05);
            sig.slice_mut(ndarray::s![.., .., cols]).fill(f64::INFINITY);
            ShearMaps::new(g1.clone(), g2.clone(), NoiseSigma::PerPixel(sig)).unwrap()
        };
        let (a, b) = (data(4..9), data(20..22));
        for border in [None, Some(wlmap_starlet::Border::Cont)] {
            let p = plan_with_border(32, 4, border);
            let first = p.reconstruct(&a).unwrap().map;
            assert_eq!(p.reconstruct(&a).unwrap().map, first);
            let other = p.reconstruct(&b).unwrap().map;
            assert_ne!(other, first);
            let fresh = plan_with_border(32, 4, border);
            assert_eq!(fresh.reconstruct(&b).unwrap().map, other);
            assert_eq!(p.reconstruct(&a).unwrap().map, first);
        }
    }
}
