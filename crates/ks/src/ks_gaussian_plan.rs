//! The KS + Gaussian plan: one KS inversion and two smoothings per realisation.

use std::borrow::Cow;

use ndarray::{Array2, Array3, ArrayView2, ArrayViewMut2, Axis};
use wlmap_core::{Error, NoiseSigma, Plan, Plane, Quantity, Reconstruction, Result, ShearMaps};
use wlmap_fourier::{Complex64, GaussianSmoother, KaiserSquires, SmoothBorder, SmoothingWorkspace};

/// A [`crate::KsGaussian`] bound to a survey: the KS plan, the smoother and the noise factor,
/// built once; [`Plan::reconstruct`] is cheap and takes `&self` (thread-safe).
///
/// Output: `map` = G_σ * κ_E, `kappa_b` = G_σ * κ_B, `noise_sigma` = f σ_data with f from
/// [`crate::smoothed_noise_factor`] and σ_data the data's per-component pixel σ (homogeneous
/// noise) or, for per-pixel noise, the root mean square of σ(x) over the unmasked pixels
/// (masked pixels: σ = ∞, shear set to 0 — zero-filling). Away from masks, where the data
/// are, the map noise is then exact for uniform σ (the operator is circulant and its row sees
/// only unmasked pixels); next to a mask the true map noise is lower, so a kσ threshold is
/// conservative there. (The pixel average over the whole map, masked pixels counted as 0,
/// under-states the noise where the data are by √(unmasked fraction) and raised the
/// false-detection rate outside a 12.5 % strip by 37 %: docs/real-data.md §Masks.)
///
/// Fast path: with a `Periodic` border and no padding the smoothing is a circular convolution
/// with the folded kernel g, so it is applied in Fourier space inside the KS inversion,
/// κ_s = F⁻¹[Ĝ D* F(γ1 + iγ2)], with Ĝ = F(g) tabulated at plan time from the smoother's own
/// response to a Dirac at the origin (g is even, so Ĝ is real and the E/B split of the real and
/// imaginary parts is kept). One FFT pair per realisation instead of an FFT pair and two
/// direct convolutions; equal to KS-then-smoothing up to rounding. Otherwise (`Symmetric`
/// border, padding) the KS map is smoothed directly.
#[derive(Debug, Clone)]
pub struct KsGaussianPlan {
    ks: KaiserSquires,
    smoother: GaussianSmoother,
    /// Ĝ(k) on the FFT grid for the periodic unpadded fast path.
    fourier_kernel: Option<Vec<f64>>,
    factor: f64,
    survey_sigma: f64,
    z_hi: f64,
}

/// Ĝ = F(g) of the periodic smoother: the response to a Dirac at pixel (0, 0) is the folded
/// kernel centred on the origin; its FFT is real up to rounding (g(−x) = g(x)).
fn fourier_kernel(ks: &KaiserSquires, smoother: &GaussianSmoother) -> Result<Vec<f64>> {
    let (ny, nx) = smoother.shape();
    let mut dirac = Array2::<f64>::zeros((ny, nx));
    dirac[[0, 0]] = 1.0;
    let g = smoother.apply(dirac.view())?;
    let mut buf: Vec<Complex64> = g.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    ks.fft()
        .forward_slice(&mut buf, &mut ks.fft().workspace())?;
    Ok(buf.iter().map(|c| c.re).collect())
}

impl KsGaussianPlan {
    pub(crate) fn new(
        ks: KaiserSquires,
        smoother: GaussianSmoother,
        factor: f64,
        survey_sigma: f64,
        z_hi: f64,
    ) -> Result<Self> {
        let fourier_kernel = (!ks.is_padded() && smoother.border() == SmoothBorder::Periodic)
            .then(|| fourier_kernel(&ks, &smoother))
            .transpose()?;
        Ok(KsGaussianPlan {
            ks,
            smoother,
            fourier_kernel,
            factor,
            survey_sigma,
            z_hi,
        })
    }

    /// The Kaiser–Squires plan.
    pub fn kaiser_squires(&self) -> &KaiserSquires {
        &self.ks
    }

    /// The Gaussian smoother (σ in pixels).
    pub fn smoother(&self) -> &GaussianSmoother {
        &self.smoother
    }

    /// f: the map's noise σ per unit of per-component shear noise σ.
    pub fn noise_factor(&self) -> f64 {
        self.factor
    }

    /// Shear → (smoothed κ_E, smoothed κ_B) for 2D views `[y][x]`, written into `kappa_e` and
    /// `kappa_b`. Allocates its scratch (one FFT buffer, or a KS workspace and two maps off the
    /// fast path) once per call.
    pub fn smoothed_kappa_into(
        &self,
        gamma1: ArrayView2<f64>,
        gamma2: ArrayView2<f64>,
        mut kappa_e: ArrayViewMut2<f64>,
        mut kappa_b: ArrayViewMut2<f64>,
    ) -> Result<()> {
        let shape = self.ks.shape();
        for (s, what) in [
            (gamma1.dim(), "gamma1"),
            (gamma2.dim(), "gamma2"),
            (kappa_e.dim(), "kappa_e"),
            (kappa_b.dim(), "kappa_b"),
        ] {
            if s != shape {
                return Err(Error::Shape(format!(
                    "{what} has shape {s:?}, the KS + Gaussian plan expects {shape:?}"
                )));
            }
        }
        if let Some(g_hat) = &self.fourier_kernel {
            let fft = self.ks.fft();
            let mut buf: Vec<Complex64> = gamma1
                .iter()
                .zip(gamma2.iter())
                .map(|(&a, &b)| Complex64::new(a, b))
                .collect();
            let mut ws = fft.workspace();
            fft.forward_slice(&mut buf, &mut ws)?;
            self.ks.apply_kernel_fourier(&mut buf, true)?;
            for (v, g) in buf.iter_mut().zip(g_hat) {
                *v *= *g;
            }
            fft.inverse_slice(&mut buf, &mut ws)?;
            for ((e, b), v) in kappa_e.iter_mut().zip(kappa_b.iter_mut()).zip(&buf) {
                *e = v.re;
                *b = v.im;
            }
            return Ok(());
        }
        let mut ke = Array2::<f64>::zeros(shape);
        let mut kb = Array2::<f64>::zeros(shape);
        let mut ws = self.ks.workspace();
        self.ks
            .shear_to_kappa_into(gamma1, gamma2, ke.view_mut(), kb.view_mut(), &mut ws)?;
        let mut sws = SmoothingWorkspace::default();
        self.smoother.apply_into(ke.view(), kappa_e, &mut sws)?;
        self.smoother.apply_into(kb.view(), kappa_b, &mut sws)
    }
}

/// The 2D data of a realisation: shear with masked values set to 0, and the effective
/// per-component σ (see [`KsGaussianPlan`]).
struct Input<'a> {
    gamma1: Cow<'a, Array3<f64>>,
    gamma2: Cow<'a, Array3<f64>>,
    sigma: f64,
}

fn prepare(data: &ShearMaps, shape: (usize, usize)) -> Result<Input<'_>> {
    if data.shape2() != shape {
        return Err(Error::Shape(format!(
            "shear maps are {:?} (y, x) but the KS plan was built for {:?}",
            data.shape2(),
            shape
        )));
    }
    let (g1, g2, noise) = if data.n_bins() == 1 {
        (
            Cow::Borrowed(&data.gamma1),
            Cow::Borrowed(&data.gamma2),
            Cow::Borrowed(&data.noise),
        )
    } else {
        let p = data.projected();
        (
            Cow::Owned(p.gamma1),
            Cow::Owned(p.gamma2),
            Cow::Owned(p.noise),
        )
    };
    match noise.as_ref() {
        NoiseSigma::PerBin(s) => Ok(Input {
            gamma1: g1,
            gamma2: g2,
            sigma: s[0],
        }),
        NoiseSigma::PerPixel(sig) => {
            let mut g1 = g1.into_owned();
            let mut g2 = g2.into_owned();
            let mut sum = 0.0;
            let mut unmasked = 0usize;
            for ((s, a), b) in sig.iter().zip(g1.iter_mut()).zip(g2.iter_mut()) {
                if s.is_finite() {
                    sum += s * s;
                    unmasked += 1;
                } else {
                    *a = 0.0;
                    *b = 0.0;
                }
            }
            if unmasked == 0 {
                return Err(Error::InvalidData(
                    "every pixel of the shear maps is masked".into(),
                ));
            }
            let sigma = (sum / unmasked as f64).sqrt();
            Ok(Input {
                gamma1: Cow::Owned(g1),
                gamma2: Cow::Owned(g2),
                sigma,
            })
        }
    }
}

impl Plan for KsGaussianPlan {
    fn reconstruct(&self, data: &ShearMaps) -> Result<Reconstruction> {
        let shape = self.ks.shape();
        let input = prepare(data, shape)?;
        let mut map = Array3::<f64>::zeros((1, shape.0, shape.1));
        let mut kappa_b = Array3::<f64>::zeros((1, shape.0, shape.1));
        self.smoothed_kappa_into(
            input.gamma1.index_axis(Axis(0), 0),
            input.gamma2.index_axis(Axis(0), 0),
            map.index_axis_mut(Axis(0), 0),
            kappa_b.index_axis_mut(Axis(0), 0),
        )?;
        let mut r = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: self.z_hi,
            }],
            map,
        );
        r.kappa_b = Some(kappa_b);
        r.noise_sigma = Some(vec![self.factor * input.sigma]);
        r.diagnostics = vec![
            ("input_noise_sigma".into(), input.sigma),
            ("smoothing_sigma_pix".into(), self.smoother.sigma_pix()),
        ];
        Ok(r)
    }

    fn map_noise_sigma(&self) -> Option<Vec<f64>> {
        Some(vec![self.factor * self.survey_sigma])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{KsGaussian, KsParams};
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use rand_pcg::Pcg64;
    use wlmap_core::{Cosmology, Grid, RedshiftBin, Survey};
    use wlmap_fourier::{NyquistPolicy, PadPlacement, SmoothBorder};

    fn survey(grid: Grid) -> Survey {
        Survey::new(
            grid,
            vec![RedshiftBin::single_plane(1.0, 30.0)],
            0.25,
            Cosmology::paper(),
        )
        .unwrap()
    }

    fn plan(params: KsParams, grid: Grid) -> KsGaussianPlan {
        KsGaussian::new(params)
            .unwrap()
            .plan_typed(&survey(grid))
            .unwrap()
    }

    fn noise_maps(rng: &mut Pcg64, ny: usize, nx: usize, sigma: f64) -> ShearMaps {
        let mut draw = || {
            Array3::from_shape_fn((1, ny, nx), |_| {
                sigma * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng)
            })
        };
        let g1 = draw();
        let g2 = draw();
        ShearMaps::new(g1, g2, NoiseSigma::PerBin(vec![sigma])).unwrap()
    }

    #[test]
    fn map_equals_fourier_ks_followed_by_smoothing() {
        // Same operators applied in the same order: bit-level agreement expected; 1e-15
        // absolute on O(1) values allows for nothing but rounding.
        for (params, ny, nx) in [
            (KsParams::default(), 64, 64),
            (
                KsParams {
                    smoothing_arcmin: Some(1.3),
                    nyquist: NyquistPolicy::ZeroP2,
                    border: SmoothBorder::Symmetric,
                    ..KsParams::default()
                },
                33,
                40,
            ),
            (
                // Fast path with the ZeroP2 kernel and a kernel folded onto a tiny grid.
                KsParams {
                    smoothing_arcmin: Some(3.0),
                    nyquist: NyquistPolicy::ZeroP2,
                    ..KsParams::default()
                },
                9,
                8,
            ),
            (
                KsParams {
                    pad: Some([64, 64]),
                    pad_placement: PadPlacement::Centred,
                    ..KsParams::default()
                },
                31,
                31,
            ),
        ] {
            let p = plan(params.clone(), Grid::new(nx, ny, 1.0).unwrap());
            let g1 = Array3::from_shape_fn((1, ny, nx), |(_, y, x)| {
                (0.3 * x as f64).cos() * (0.2 * y as f64).sin() + 0.01 * x as f64
            });
            let g2 =
                Array3::from_shape_fn((1, ny, nx), |(_, y, x)| (0.1 * (x + 2 * y) as f64).sin());
            let data =
                ShearMaps::new(g1.clone(), g2.clone(), NoiseSigma::PerBin(vec![0.05])).unwrap();
            let rec = p.reconstruct(&data).unwrap();
            let ks = match params.pad {
                None => KaiserSquires::new(ny, nx, params.nyquist).unwrap(),
                Some([py, px]) => KaiserSquires::with_padding(
                    ny,
                    nx,
                    params.nyquist,
                    (py, px),
                    params.pad_placement,
                )
                .unwrap(),
            };
            let (ke, kb) = ks
                .shear_to_kappa(g1.index_axis(Axis(0), 0), g2.index_axis(Axis(0), 0))
                .unwrap();
            let s = GaussianSmoother::new(ny, nx, params.sigma_arcmin(), params.border).unwrap();
            let want_e = s.apply(ke.view()).unwrap();
            let want_b = s.apply(kb.view()).unwrap();
            let got_e = rec.map.index_axis(Axis(0), 0);
            let got_b = rec
                .kappa_b
                .as_ref()
                .unwrap()
                .index_axis(Axis(0), 0)
                .to_owned();
            for (a, b) in got_e
                .iter()
                .zip(want_e.iter())
                .chain(got_b.iter().zip(want_b.iter()))
            {
                assert!((a - b).abs() <= 1e-15, "{a} vs {b}");
            }
            assert_eq!(
                rec.planes,
                vec![Plane {
                    z_lo: 0.0,
                    z_hi: 1.0 + 1e-6
                }]
            );
            assert_eq!(rec.quantity, Quantity::Convergence);
        }
    }

    #[test]
    fn zero_smoothing_is_plain_kaiser_squires() {
        // smoothing_arcmin = 0 (or fwhm_arcmin = 0): the unsmoothed KS maps (lenspack's ks93
        // with nyquist = "zero_p2"), and the noise of the plain inversion, σ sqrt(1 − 1/N)
        // for the unitary policy (κ_E of circular white noise is white without the k = 0 mode).
        let (ny, nx) = (32, 32);
        let mut rng = Pcg64::seed_from_u64(14);
        let data = noise_maps(&mut rng, ny, nx, 0.3);
        for params in [
            KsParams {
                smoothing_arcmin: Some(0.0),
                ..KsParams::default()
            },
            KsParams {
                fwhm_arcmin: Some(0.0),
                nyquist: NyquistPolicy::ZeroP2,
                ..KsParams::default()
            },
            KsParams {
                smoothing_arcmin: Some(0.0),
                border: SmoothBorder::Symmetric,
                ..KsParams::default()
            },
        ] {
            let p = plan(params.clone(), Grid::new(nx, ny, 1.0).unwrap());
            let rec = p.reconstruct(&data).unwrap();
            let ks = KaiserSquires::new(ny, nx, params.nyquist).unwrap();
            let (ke, kb) = ks
                .shear_to_kappa(
                    data.gamma1.index_axis(Axis(0), 0),
                    data.gamma2.index_axis(Axis(0), 0),
                )
                .unwrap();
            let got_b = rec.kappa_b.as_ref().unwrap().index_axis(Axis(0), 0);
            for (a, b) in rec
                .map
                .index_axis(Axis(0), 0)
                .iter()
                .zip(ke.iter())
                .chain(got_b.iter().zip(kb.iter()))
            {
                assert!((a - b).abs() <= 1e-15, "{params:?}: {a} vs {b}");
            }
            if params.nyquist == NyquistPolicy::Complex {
                let sigma = rec.noise_sigma.as_ref().unwrap()[0];
                let want = 0.3 * (1.0 - 1.0 / (nx * ny) as f64).sqrt();
                assert!((sigma / want - 1.0).abs() < 1e-14, "{sigma} vs {want}");
            }
        }
    }

    /// Mean over realisations of a per-realisation variance estimate, and its standard error
    /// from the scatter between realisations (realisations are independent; pixels are not).
    fn mc_variance(
        p: &KsGaussianPlan,
        n_real: usize,
        sigma: f64,
        seed: u64,
        pixels: impl Fn(usize, usize) -> bool,
    ) -> (f64, f64) {
        let (ny, nx) = p.kaiser_squires().shape();
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut v = Vec::with_capacity(n_real);
        for _ in 0..n_real {
            let rec = p.reconstruct(&noise_maps(&mut rng, ny, nx, sigma)).unwrap();
            let (mut s, mut n) = (0.0, 0usize);
            for ((_, y, x), m) in rec.map.indexed_iter() {
                if pixels(y, x) {
                    s += m * m; // the true mean is 0 (KS maps have zero mean)
                    n += 1;
                }
            }
            v.push(s / n as f64);
        }
        let mean = v.iter().sum::<f64>() / n_real as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n_real - 1) as f64;
        (mean, (var / n_real as f64).sqrt())
    }

    #[test]
    fn analytic_noise_sigma_matches_monte_carlo_on_pure_noise() {
        // 200 realisations of 64² white noise. The per-realisation mean of map² is an unbiased
        // estimate of σ_map² (stationary noise, zero-mean map); realisations are the
        // independent unit, so the standard error of the mean is their sample std / √200
        // (≈ √(2/N_eff) σ², N_eff ~ 200 × 4096 / (correlation area ~ 8πσ²) — about 1%).
        // Tolerance: 4 standard errors (deterministic seed; a 4σ fluctuation has p ≈ 6e-5).
        let sigma = 0.25 / 30f64.sqrt();
        let p = plan(KsParams::default(), Grid::paper());
        let want = p.map_noise_sigma().unwrap()[0].powi(2);
        let (mean, se) = mc_variance(&p, 200, sigma, 7, |_, _| true);
        eprintln!("MC σ² = {mean:.6e} ± {se:.2e}, analytic {want:.6e}");
        assert!(
            se / want < 0.03,
            "standard error {se} too large for a useful test"
        );
        assert!(
            (mean - want).abs() < 4.0 * se,
            "MC {mean} ± {se} vs analytic {want}"
        );
        // The removed mean matters at this precision only marginally; the formula without it
        // (F² σ²) is 1.2% higher — the test cannot separate them, the identity tests in
        // `smoothed_noise` do.
    }

    #[test]
    fn zero_p2_and_symmetric_noise_sigma_match_monte_carlo() {
        // ZeroP2 (periodic smoothing) is stationary: whole-map average. Symmetric border: the
        // interior pixels (more than r = 8 from every edge) all have the centre variance.
        // Same standard-error argument and 4σ tolerance as above.
        let sigma = 1.0;
        let g = Grid::new(48, 48, 1.0).unwrap();
        let zp = plan(
            KsParams {
                nyquist: NyquistPolicy::ZeroP2,
                ..KsParams::default()
            },
            g,
        );
        let want = p_sigma2(&zp, sigma);
        let (mean, se) = mc_variance(&zp, 200, sigma, 11, |_, _| true);
        assert!(
            (mean - want).abs() < 4.0 * se,
            "ZeroP2: {mean} ± {se} vs {want}"
        );
        let sym = plan(
            KsParams {
                border: SmoothBorder::Symmetric,
                ..KsParams::default()
            },
            g,
        );
        let want = p_sigma2(&sym, sigma);
        let r = sym.smoother().radius();
        let (mean, se) = mc_variance(&sym, 200, sigma, 13, |y, x| {
            (r..48 - r).contains(&y) && (r..48 - r).contains(&x)
        });
        assert!(
            (mean - want).abs() < 4.0 * se,
            "Symmetric: {mean} ± {se} vs {want}"
        );
    }

    fn p_sigma2(p: &KsGaussianPlan, sigma: f64) -> f64 {
        (p.noise_factor() * sigma).powi(2)
    }

    #[test]
    fn padded_noise_sigma_matches_monte_carlo_at_the_centre() {
        // Padding makes the noise non-stationary: test the centre pixel alone over 4000
        // realisations of a 16² map padded to 32² (standard error ≈ √(2/4000) = 2.2% of σ²;
        // tolerance 4 standard errors, from the sample scatter).
        let g = Grid::new(16, 16, 1.0).unwrap();
        let p = plan(
            KsParams {
                smoothing_arcmin: Some(1.0),
                pad: Some([32, 32]),
                pad_placement: PadPlacement::Centred,
                ..KsParams::default()
            },
            g,
        );
        let want = p_sigma2(&p, 1.0);
        let (mean, se) = mc_variance(&p, 4000, 1.0, 17, |y, x| y == 8 && x == 8);
        assert!(
            (mean - want).abs() < 4.0 * se,
            "padded: {mean} ± {se} vs {want}"
        );
    }

    #[test]
    fn tomographic_data_are_projected_and_noise_follows_the_data() {
        // Two bins of σ = 0.3: the 2D data are their mean with σ = 0.3/√2 (wlmap-core); the
        // reported σ scales with it (rounding only).
        let g = Grid::new(32, 32, 1.0).unwrap();
        let p = plan(KsParams::default(), g);
        let mut rng = Pcg64::seed_from_u64(3);
        let a = noise_maps(&mut rng, 32, 32, 0.3);
        let b = noise_maps(&mut rng, 32, 32, 0.3);
        let stack = |u: &Array3<f64>, v: &Array3<f64>| {
            ndarray::concatenate(Axis(0), &[u.view(), v.view()]).unwrap()
        };
        let tomo = ShearMaps::new(
            stack(&a.gamma1, &b.gamma1),
            stack(&a.gamma2, &b.gamma2),
            NoiseSigma::PerBin(vec![0.3, 0.3]),
        )
        .unwrap();
        let rec = p.reconstruct(&tomo).unwrap();
        let rec2 = p.reconstruct(&tomo.projected()).unwrap();
        assert_eq!(rec.map, rec2.map);
        let want = p.noise_factor() * 0.3 / 2f64.sqrt();
        assert!((rec.noise_sigma.unwrap()[0] / want - 1.0).abs() < 1e-15);
    }

    #[test]
    fn masked_pixels_carry_no_data_and_keep_the_noise_of_the_unmasked_ones() {
        // Per-pixel σ with a masked (σ = ∞, NaN shear) quarter: the map is that of the shear
        // with zeros there, and σ_data = σ, the RMS over the unmasked pixels (all 0.2).
        let (ny, nx) = (32, 32);
        let p = plan(KsParams::default(), Grid::new(nx, ny, 1.0).unwrap());
        let mut rng = Pcg64::seed_from_u64(5);
        let d = noise_maps(&mut rng, ny, nx, 0.2);
        let masked = |y: usize, x: usize| y < 16 && x < 16;
        let sig =
            Array3::from_shape_fn(
                (1, ny, nx),
                |(_, y, x)| {
                    if masked(y, x) {
                        f64::INFINITY
                    } else {
                        0.2
                    }
                },
            );
        let mut g1 = d.gamma1.clone();
        let mut g2 = d.gamma2.clone();
        let mut z1 = d.gamma1.clone();
        let mut z2 = d.gamma2.clone();
        for ((_, y, x), v) in g1.indexed_iter_mut() {
            if masked(y, x) {
                *v = f64::NAN;
                z1[[0, y, x]] = 0.0;
                g2[[0, y, x]] = f64::NAN;
                z2[[0, y, x]] = 0.0;
            }
        }
        let rec = p
            .reconstruct(&ShearMaps::new(g1, g2, NoiseSigma::PerPixel(sig)).unwrap())
            .unwrap();
        let want = p
            .reconstruct(&ShearMaps::new(z1, z2, NoiseSigma::PerBin(vec![0.2])).unwrap())
            .unwrap();
        assert_eq!(rec.map, want.map);
        let s = rec.noise_sigma.unwrap()[0];
        assert!((s / (p.noise_factor() * 0.2) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn shape_mismatch_is_a_shape_error() {
        let p = plan(KsParams::default(), Grid::paper());
        let d = ShearMaps::new(
            Array3::zeros((1, 32, 64)),
            Array3::zeros((1, 32, 64)),
            NoiseSigma::PerBin(vec![0.1]),
        )
        .unwrap();
        assert!(matches!(p.reconstruct(&d), Err(Error::Shape(_))));
    }

    #[test]
    fn ks_is_linear_in_the_shear() {
        // Linear operators: map(a u + b v) = a map(u) + b map(v) up to rounding (1e-15 on
        // O(1) values), on random inputs.
        let p = plan(KsParams::default(), Grid::new(24, 20, 1.0).unwrap());
        let mut rng = Pcg64::seed_from_u64(9);
        for _ in 0..5 {
            let u = noise_maps(&mut rng, 20, 24, 1.0);
            let v = noise_maps(&mut rng, 20, 24, 1.0);
            let (a, b) = (0.7, -1.9);
            let w = ShearMaps::new(
                &u.gamma1 * a + &v.gamma1 * b,
                &u.gamma2 * a + &v.gamma2 * b,
                NoiseSigma::PerBin(vec![1.0]),
            )
            .unwrap();
            let (mu, mv, mw) = (
                p.reconstruct(&u).unwrap().map,
                p.reconstruct(&v).unwrap().map,
                p.reconstruct(&w).unwrap().map,
            );
            for ((x, y), z) in mu.iter().zip(mv.iter()).zip(mw.iter()) {
                assert!((a * x + b * y - z).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn noiseless_paper_field_peaks_at_the_cluster() {
        // Paper field 51 (5×10¹⁴ h⁻¹M☉ at z = 0.35), noiseless tomographic shear from
        // wlmap-sim, projected by the plan; every policy/border combination must peak within
        // 1 pixel of (32, 32), and the map must be positive there (sign convention).
        let sim = wlmap_sim::FieldSimulator::new(
            &wlmap_sim::SimConfig::paper(),
            &wlmap_sim::FieldSpec::paper(51).unwrap(),
        )
        .unwrap();
        for params in [
            KsParams::default(),
            KsParams {
                nyquist: NyquistPolicy::ZeroP2,
                border: SmoothBorder::Symmetric,
                ..KsParams::default()
            },
            KsParams {
                pad: Some([128, 128]),
                pad_placement: PadPlacement::Centred,
                ..KsParams::default()
            },
        ] {
            let p = KsGaussian::new(params.clone())
                .unwrap()
                .plan_typed(sim.survey())
                .unwrap();
            let r = p.reconstruct(sim.noiseless()).unwrap();
            let mut best = ((0, 0), f64::NEG_INFINITY);
            for ((_, y, x), &v) in r.map.indexed_iter() {
                if v > best.1 {
                    best = ((y, x), v);
                }
            }
            let ((y, x), v) = best;
            assert!(
                x.abs_diff(32) <= 1 && y.abs_diff(32) <= 1,
                "{params:?}: peak at ({x}, {y})"
            );
            assert!(v > 0.0);
        }
    }
}
