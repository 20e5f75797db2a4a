//! The Wiener plan: KS operator, signal prior and cached filter, built once per survey.

use std::borrow::Cow;

use ndarray::{Array3, Axis};
use wlmap_core::{Error, NoiseSigma, Plan, Plane, Quantity, Reconstruction, Result, ShearMaps};
use wlmap_fourier::{Complex64, KaiserSquires};

use crate::estimated_spectrum::SpectrumEstimator;
use crate::iterative_wiener::{iterate, IterationBuffers, IterationOutcome, Schedule};
use crate::wiener_filter::WienerFilter;
use crate::wiener_params::{DcPolicy, WienerMode};

/// The signal prior of a plan.
#[derive(Debug, Clone)]
pub(crate) enum SignalPrior {
    /// A data-independent P_s on the FFT grid (pixel units), used for E and B.
    Fixed(Vec<f64>),
    /// Estimated from each realisation's KS map (`docs/methods/reconstruction-2d.md` §4.4), E and B
    /// separately.
    Estimated(SpectrumEstimator),
}

/// A [`crate::Wiener`] bound to a survey. Built once: the `Complex` KS plan, the −k index
/// table, the signal prior and — for data-independent spectra — the filter and its noise
/// factor for the survey's noise level. [`Plan::reconstruct`] takes `&self` (thread-safe) and
/// allocates a few FFT-grid buffers per call, none inside the iterations.
///
/// Output: `map` = filtered κ_E, `kappa_b` = filtered κ_B, `noise_sigma` = σ sqrt((1/N) Σ_{k≠0}
/// W_E(k)²) (exact for white noise of σ per component, see `WienerFilter::noise_factor`) for
/// the direct filter and for the iterative one with uniform weights (where it equals the
/// direct filter). With masks or non-uniform noise the output noise is neither white nor known
/// in closed form; `noise_sigma` is then the direct filter's σ for the root-mean-square σ of
/// the unmasked pixels — the map noise away from masks when σ is uniform there (lower next to
/// a mask, so a kσ threshold is conservative there) — flagged by the diagnostic
/// `noise_sigma_approximate` = 1.
///
/// Mode `auto` runs the direct filter for homogeneous noise (`NoiseSigma::PerBin`) and the
/// iterative one for per-pixel noise; `direct` refuses per-pixel noise; `iterative` runs the
/// solver in both cases (w ≡ 1 for homogeneous noise). Noise powers: the direct filter uses
/// P_n = σ²; the iterative one uses τ = min_x σ²(x) in W = P_s/(P_s + τ). With the estimated
/// spectrum, P_s = max(P̂ − P_n, 0) subtracts the expected noise power of the KS map of the
/// data with masked shear set to 0: P_n = σ² (homogeneous) or mean_x σ²(x) with masked
/// pixels counted as 0 (per-pixel); for circular noise that is exactly E|κ̂_E(k)|²/N_pix at
/// k ≠ 0. The signal power of a masked map is not rescaled for the lost area.
#[derive(Debug, Clone)]
pub struct WienerPlan {
    ks: KaiserSquires,
    mirror: Vec<usize>,
    prior: SignalPrior,
    mode: WienerMode,
    schedule: Schedule,
    dc: DcPolicy,
    survey_noise_power: f64,
    /// Filter for P_n = survey σ² (fixed priors only).
    cached: Option<WienerFilter>,
    z_hi: f64,
}

/// Whether `a` equals the cached noise power `b` (to rounding).
fn same_power(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b
}

/// What the iterative solver used (the filter and the weights w), for tests of its objective.
type SolverState<'a> = (Cow<'a, WienerFilter>, Vec<f64>);

/// The 2D data of one realisation, as used by the filters.
struct Input {
    /// γ1 + iγ2, 0 where masked.
    gamma: Vec<Complex64>,
    noise: InputNoise,
}

enum InputNoise {
    /// Homogeneous σ per component.
    Uniform(f64),
    /// Per-pixel σ (∞ = masked).
    PerPixel(Vec<f64>),
}

impl WienerPlan {
    pub(crate) fn new(
        ks: KaiserSquires,
        prior: SignalPrior,
        mode: WienerMode,
        schedule: Schedule,
        dc: DcPolicy,
        survey_sigma: f64,
        z_hi: f64,
    ) -> Self {
        let (ny, nx) = ks.shape();
        let survey_noise_power = survey_sigma * survey_sigma;
        let cached = match &prior {
            SignalPrior::Fixed(ps) => Some(WienerFilter::new(ps, None, survey_noise_power, dc)),
            SignalPrior::Estimated(_) => None,
        };
        WienerPlan {
            ks,
            mirror: crate::wiener_filter::mirror_indices(ny, nx),
            prior,
            mode,
            schedule,
            dc,
            survey_noise_power,
            cached,
            z_hi,
        }
    }

    /// The (`Complex`) Kaiser–Squires plan H.
    pub fn kaiser_squires(&self) -> &KaiserSquires {
        &self.ks
    }

    /// Noise σ of the filtered map per unit shear-noise σ, for white noise at the survey level
    /// (`None` for the estimated spectrum, whose filter depends on the data).
    pub fn noise_factor(&self) -> Option<f64> {
        self.cached.as_ref().map(WienerFilter::noise_factor)
    }

    /// The signal spectrum P_s on the unshifted FFT grid (pixel units) for data-independent
    /// spectra, row-major `[ny][nx]`.
    pub fn signal_spectrum(&self) -> Option<&[f64]> {
        match &self.prior {
            SignalPrior::Fixed(ps) => Some(ps),
            SignalPrior::Estimated(_) => None,
        }
    }

    fn prepare(&self, data: &ShearMaps) -> Result<Input> {
        let shape = self.ks.shape();
        if data.shape2() != shape {
            return Err(Error::Shape(format!(
                "shear maps are {:?} (y, x) but the Wiener plan was built for {:?}",
                data.shape2(),
                shape
            )));
        }
        let projected;
        let d = if data.n_bins() == 1 {
            data
        } else {
            projected = data.projected();
            &projected
        };
        let g1 = d.gamma1.index_axis(Axis(0), 0);
        let g2 = d.gamma2.index_axis(Axis(0), 0);
        match &d.noise {
            NoiseSigma::PerBin(s) => Ok(Input {
                gamma: g1
                    .iter()
                    .zip(g2.iter())
                    .map(|(&a, &b)| Complex64::new(a, b))
                    .collect(),
                noise: InputNoise::Uniform(s[0]),
            }),
            NoiseSigma::PerPixel(sig) => {
                let sig: Vec<f64> = sig.index_axis(Axis(0), 0).iter().copied().collect();
                if !sig.iter().any(|s| s.is_finite()) {
                    return Err(Error::InvalidData(
                        "every pixel of the shear maps is masked".into(),
                    ));
                }
                let gamma = g1
                    .iter()
                    .zip(g2.iter())
                    .zip(&sig)
                    .map(|((&a, &b), s)| {
                        if s.is_finite() {
                            Complex64::new(a, b)
                        } else {
                            Complex64::new(0.0, 0.0)
                        }
                    })
                    .collect();
                Ok(Input {
                    gamma,
                    noise: InputNoise::PerPixel(sig),
                })
            }
        }
    }

    /// The filter for noise power `pn_filter` in the denominator, estimating P_s from the KS
    /// spectrum `ks_spec` with noise power `pn_data` if the prior is `Estimated`.
    fn filter_for(
        &self,
        pn_filter: f64,
        pn_data: f64,
        ks_spec: &[Complex64],
    ) -> Cow<'_, WienerFilter> {
        match &self.prior {
            SignalPrior::Fixed(ps) => match &self.cached {
                Some(f) if same_power(pn_filter, self.survey_noise_power) => Cow::Borrowed(f),
                _ => Cow::Owned(WienerFilter::new(ps, None, pn_filter, self.dc)),
            },
            SignalPrior::Estimated(est) => {
                let (pe, pb) = est.measured_power(ks_spec, &self.mirror);
                let (mut ge, mut gb) = (Vec::new(), Vec::new());
                est.signal_grid(&pe, pn_data, &mut ge);
                est.signal_grid(&pb, pn_data, &mut gb);
                Cow::Owned(WienerFilter::new(&ge, Some(&gb), pn_filter, self.dc))
            }
        }
    }

    /// FFT of the complex KS map of `gamma`: D* FFT(γ), in place.
    fn ks_spectrum(
        &self,
        buf: &mut [Complex64],
        ws: &mut wlmap_fourier::Fft2Workspace,
    ) -> Result<()> {
        self.ks.fft().forward_slice(buf, ws)?;
        self.ks.apply_kernel_fourier(buf, true)
    }

    fn output(
        &self,
        mut xhat: Vec<Complex64>,
        ws: &mut wlmap_fourier::Fft2Workspace,
    ) -> Result<Reconstruction> {
        self.ks.fft().inverse_slice(&mut xhat, ws)?;
        let (ny, nx) = self.ks.shape();
        let map = Array3::from_shape_fn((1, ny, nx), |(_, y, x)| xhat[y * nx + x].re);
        let kappa_b = Array3::from_shape_fn((1, ny, nx), |(_, y, x)| xhat[y * nx + x].im);
        let mut r = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: self.z_hi,
            }],
            map,
        );
        r.kappa_b = Some(kappa_b);
        Ok(r)
    }

    /// Direct Wiener filter (`docs/methods/reconstruction-2d.md` §4.2) of homogeneous-noise data.
    fn direct(&self, input: Input, sigma: f64) -> Result<Reconstruction> {
        let mut ws = self.ks.fft().workspace();
        let mut buf = input.gamma;
        self.ks_spectrum(&mut buf, &mut ws)?;
        let pn = sigma * sigma;
        let filter = self.filter_for(pn, pn, &buf);
        filter.apply(&mut buf, &self.mirror);
        let mut r = self.output(buf, &mut ws)?;
        r.noise_sigma = Some(vec![sigma * filter.noise_factor()]);
        r.diagnostics = vec![("iterative".into(), 0.0), ("noise_power".into(), pn)];
        Ok(r)
    }

    /// Iterative Wiener filter (`docs/methods/reconstruction-2d.md` §4.5); `observer` sees x̂ after
    /// each iteration.
    fn iterative(
        &self,
        input: Input,
        observer: impl FnMut(usize, &[Complex64]),
    ) -> Result<(Reconstruction, SolverState<'_>)> {
        let n = input.gamma.len();
        let (weights, tau, pn_data, uniform, pn_unmasked) = match &input.noise {
            InputNoise::Uniform(s) => (vec![1.0; n], s * s, s * s, true, s * s),
            InputNoise::PerPixel(sig) => {
                let tau = sig
                    .iter()
                    .filter(|s| s.is_finite())
                    .map(|s| s * s)
                    .fold(f64::INFINITY, f64::min);
                let w: Vec<f64> = sig
                    .iter()
                    .map(|s| if s.is_finite() { tau / (s * s) } else { 0.0 })
                    .collect();
                let mean_var = sig
                    .iter()
                    .filter(|s| s.is_finite())
                    .map(|s| s * s)
                    .sum::<f64>()
                    / n as f64;
                let uniform = w.iter().all(|&v| v == 1.0);
                let unmasked = sig.iter().filter(|s| s.is_finite()).count();
                (
                    w,
                    tau,
                    mean_var,
                    uniform,
                    mean_var * n as f64 / unmasked as f64,
                )
            }
        };
        let mut ws = self.ks.fft().workspace();
        let mut work = vec![Complex64::new(0.0, 0.0); n];
        // The solver's filter (noise power τ) and, for the reported σ, the direct filter at
        // the unmasked pixels' mean noise power.
        let (filter, far_factor) = match &self.prior {
            SignalPrior::Fixed(_) => (
                self.filter_for(tau, pn_data, &[]),
                self.filter_for(pn_unmasked, pn_data, &[]).noise_factor(),
            ),
            SignalPrior::Estimated(_) => {
                work.copy_from_slice(&input.gamma);
                self.ks_spectrum(&mut work, &mut ws)?;
                (
                    self.filter_for(tau, pn_data, &work),
                    self.filter_for(pn_unmasked, pn_data, &work).noise_factor(),
                )
            }
        };
        let mut xhat = vec![Complex64::new(0.0, 0.0); n];
        let IterationOutcome {
            iterations,
            relative_change,
        } = iterate(
            &self.ks,
            &filter,
            &self.mirror,
            self.schedule,
            IterationBuffers {
                gamma: &input.gamma,
                weights: &weights,
                xhat: &mut xhat,
                work: &mut work,
            },
            &mut ws,
            observer,
        )?;
        let mut r = self.output(xhat, &mut ws)?;
        r.noise_sigma = Some(vec![if uniform {
            tau.sqrt() * filter.noise_factor()
        } else {
            pn_unmasked.sqrt() * far_factor
        }]);
        r.diagnostics = vec![
            ("iterative".into(), 1.0),
            (
                "noise_sigma_approximate".into(),
                if uniform { 0.0 } else { 1.0 },
            ),
            ("iterations".into(), iterations as f64),
            ("relative_change".into(), relative_change),
            ("tau".into(), tau),
            ("noise_power".into(), pn_data),
        ];
        Ok((r, (filter, weights)))
    }

    fn reconstruct_observed(
        &self,
        data: &ShearMaps,
        observer: impl FnMut(usize, &[Complex64]),
    ) -> Result<(Reconstruction, Option<SolverState<'_>>)> {
        let input = self.prepare(data)?;
        match (self.mode, &input.noise) {
            (WienerMode::Direct | WienerMode::Auto, InputNoise::Uniform(s)) => {
                let s = *s;
                Ok((self.direct(input, s)?, None))
            }
            (WienerMode::Direct, InputNoise::PerPixel(_)) => Err(Error::InvalidData(
                "mode = \"direct\" needs homogeneous noise but the data have per-pixel σ; \
                 use mode = \"auto\" or \"iterative\""
                    .into(),
            )),
            (WienerMode::Iterative, _) | (WienerMode::Auto, InputNoise::PerPixel(_)) => {
                let (r, state) = self.iterative(input, observer)?;
                Ok((r, Some(state)))
            }
        }
    }
}

impl Plan for WienerPlan {
    fn reconstruct(&self, data: &ShearMaps) -> Result<Reconstruction> {
        Ok(self.reconstruct_observed(data, |_, _| {})?.0)
    }

    fn map_noise_sigma(&self) -> Option<Vec<f64>> {
        self.noise_factor()
            .map(|f| vec![f * self.survey_noise_power.sqrt()])
    }
}

#[cfg(test)]
mod tests;
