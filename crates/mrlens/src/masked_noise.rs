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
//! `glimpse.md` §7.2), and the α search of §5.5 measures s_b over the unmasked pixels only
//! (masked pixels carry no noise to match). Non-periodic borders are not circulant: their
//! exact σ_b(x) would need one transform per pixel, so they are refused with per-pixel noise.

use crate::plan::MrLensPlan;
use ndarray::{Array2, Axis};
use wlmap_core::{Error, Result};
use wlmap_fourier::Complex64;
use wlmap_starlet::Border;

/// Floor of the per-pixel band noise, as a fraction of the band's maximum over the map.
pub const SIGMA_FLOOR_FRACTION: f64 = 0.1;

/// Ĥ_b for every band (wavelet bands and coarse plane), `[N_s][npix]` in FFT order.
#[derive(Debug, Clone)]
pub(crate) struct NoiseKernels {
    h_hat: Vec<Vec<Complex64>>,
}

impl NoiseKernels {
    /// Tabulates Ĥ_b for the plan's KS policy and (periodic) starlet.
    pub(crate) fn new(plan: &MrLensPlan) -> Result<Self> {
        let (ny, nx) = (plan.grid.ny, plan.grid.nx);
        let ns = plan.params.scales;
        let mut h = vec![Array2::<f64>::zeros((ny, nx)); ns];
        for component in 0..2 {
            let mut g1 = Array2::<f64>::zeros((ny, nx));
            let mut g2 = Array2::<f64>::zeros((ny, nx));
            if component == 0 {
                g1[[0, 0]] = 1.0;
            } else {
                g2[[0, 0]] = 1.0;
            }
            let (ke, _) = plan.ks.shear_to_kappa(g1.view(), g2.view())?;
            let w = plan.starlet.analysis(ke.view())?;
            for (b, hb) in h.iter_mut().enumerate() {
                *hb += &w.index_axis(Axis(0), b).mapv(|v| v * v);
            }
        }
        let fft = plan.ks.fft();
        let mut ws = fft.workspace();
        let h_hat = h
            .iter()
            .map(|hb| {
                let mut buf: Vec<Complex64> = hb.iter().map(|&v| Complex64::new(v, 0.0)).collect();
                fft.forward_slice(&mut buf, &mut ws).map(|_| buf)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(NoiseKernels { h_hat })
    }

    /// σ_b(x) for every band, `[N_s · npix]`, from the per-pixel variance `var` (`[npix]`, 0
    /// where masked), each band floored at [`SIGMA_FLOOR_FRACTION`] of its maximum.
    pub(crate) fn band_sigma(&self, plan: &MrLensPlan, var: &[f64]) -> Result<Vec<f64>> {
        let fft = plan.ks.fft();
        let mut ws = fft.workspace();
        let npix = var.len();
        let mut v_hat: Vec<Complex64> = var.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        fft.forward_slice(&mut v_hat, &mut ws)?;
        let mut out = Vec::with_capacity(self.h_hat.len() * npix);
        let mut buf = vec![Complex64::new(0.0, 0.0); npix];
        for h in &self.h_hat {
            for ((o, a), b) in buf.iter_mut().zip(&v_hat).zip(h) {
                *o = a * b;
            }
            fft.inverse_slice(&mut buf, &mut ws)?;
            // Rounding can make a zero variance slightly negative.
            let s: Vec<f64> = buf.iter().map(|c| c.re.max(0.0).sqrt()).collect();
            let floor = SIGMA_FLOOR_FRACTION * s.iter().cloned().fold(0.0, f64::max);
            if floor <= 0.0 {
                return Err(Error::InvalidData(
                    "MRLens: the band noise is zero everywhere (no unmasked pixel)".into(),
                ));
            }
            out.extend(s.into_iter().map(|v| v.max(floor)));
        }
        Ok(out)
    }
}

impl MrLensPlan {
    /// Checks that the configuration can use per-pixel noise: `noise_level = "known"` and the
    /// `periodic` border. `first_masked` names a masked pixel for the message, if any.
    pub(crate) fn check_per_pixel_support(
        &self,
        first_masked: Option<(usize, usize)>,
    ) -> Result<()> {
        let what = match first_masked {
            Some((x, y)) => format!("masked pixels (e.g. pixel (x={x}, y={y}))"),
            None => "per-pixel noise".to_string(),
        };
        if self.switches.border != Border::Periodic {
            return Err(Error::InvalidData(format!(
                "MRLens with {what} needs border = \"periodic\" (the exact per-pixel noise propagation is circulant); this plan uses {:?}",
                self.switches.border
            )));
        }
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
        let survey = Survey::new(
            Grid::new(n, n, 1.0).unwrap(),
            vec![RedshiftBin::single_plane(1.0, 30.0)],
            0.25,
            Cosmology::paper(),
        )
        .unwrap();
        MrLens::new(MrLensParams {
            scales,
            ..MrLensParams::default()
        })
        .unwrap()
        .plan_mrlens(&survey)
        .unwrap()
    }

    #[test]
    fn uniform_noise_gives_sigma_times_the_band_norms() {
        // Unit-variance white shear noise: the unitary KS E map is white with variance 1 except
        // for the mean mode, to which the wavelet bands do not respond, so σ_b = ν_b exactly
        // (rounding of FFTs of 64² values: 1e-12 relative).
        let p = plan(64, 6);
        let k = p.noise_kernels.as_ref().unwrap();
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
        let mut want = vec![0.0; 3 * n * n];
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
        for b in 0..3 {
            let band = &mut want[b * n * n..(b + 1) * n * n];
            let max = band.iter().cloned().fold(0.0, f64::max).sqrt();
            for v in band.iter_mut() {
                *v = v.sqrt().max(SIGMA_FLOOR_FRACTION * max);
            }
        }
        let got = p
            .noise_kernels
            .as_ref()
            .unwrap()
            .band_sigma(&p, &var)
            .unwrap();
        for (a, b) in got.iter().zip(&want) {
            assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn masks_need_the_periodic_border_and_the_known_noise_level() {
        let mut p = plan(32, 4);
        p.switches.border = Border::Cont;
        let e = p.check_per_pixel_support(Some((3, 4))).unwrap_err();
        assert!(e.to_string().contains("x=3, y=4") && e.to_string().contains("periodic"));
        let mut p = plan(32, 4);
        p.switches.noise_level = crate::NoiseLevel::Mad;
        assert!(p
            .check_per_pixel_support(None)
            .unwrap_err()
            .to_string()
            .contains("known"));
    }
}
