//! The GLIMPSE plan: everything that depends only on the survey, computed once, and
//! `reconstruct` for one realisation.

use crate::fast_gradient::normal_apply_fast;
use crate::fft_operator::{complex_shear, FftOperator, Weights};
use crate::noise_levels::{
    analytic_levels, analytic_levels_per_pixel, monte_carlo_levels, NoiseLevels,
};
use crate::power_iteration::{power_iteration, PowerIteration};
use crate::support_fit::{DataTerm, SupportFit};
use crate::{
    equal_risk_factors, AtomDictionary, GlimpseParams, LineOfSight, MaskThresholds, Operator,
    Thresholds,
};
use ndarray::{Array2, Array3, Axis};
use wlmap_core::{
    Error, Grid, LastCache, NoiseSigma, Plan, Plane, Quantity, Reconstruction, Result, ShearMaps,
    Survey,
};
use wlmap_cosmo::{efficiency_matrix, pdf_integral, Distances, LensPlanes};
use wlmap_starlet::{coarse_norm_mean_removed, Border, Generation, Starlet};

/// Power-iteration stopping rule of `docs/methods/glimpse.md` §8.1.
const POWER_TOL: f64 = 1e-9;
const POWER_MAX_ITER: usize = 1000;
/// Relative agreement below which per-bin σ of the data count as the survey's.
const SIGMA_MATCH: f64 = 1e-12;

/// The survey-dependent part of GLIMPSE (`docs/methods/glimpse.md` §11): Q and the line-of-sight
/// algebra, the starlet plan and its exact noise norms, the synthesis atoms and their overlap
/// tables, the FFT operator, the step size from power iteration and the noise levels of the
/// significance test. Immutable and `Send + Sync`: one plan serves many threads.
#[derive(Debug, Clone)]
pub struct GlimpsePlan {
    params: GlimpseParams,
    grid: Grid,
    planes: Vec<Plane>,
    sigma: Vec<f64>,
    los: LineOfSight,
    starlet: Starlet,
    nu: Vec<f64>,
    nu_coarse_mean_removed: f64,
    dict: AtomDictionary,
    op: FftOperator,
    power: PowerIteration,
    analytic: Array2<f64>,
    levels: NoiseLevels,
    mc_standard_error: Option<Array2<f64>>,
    /// The per-pixel test levels (with the equal-risk factors) and the largest k' of the last
    /// per-pixel noise seen, keyed by its weights: a campaign reconstructs many realisations
    /// with the same mask, and the levels depend on the weights alone (deterministically, so
    /// a hit returns exactly what a recomputation would).
    masked_levels: LastCache<Array3<f64>, (NoiseLevels, f64)>,
}

/// The noise model of one call: the plan's own, or one rebuilt for the data's noise.
struct NoiseModel<'a> {
    los: std::borrow::Cow<'a, LineOfSight>,
    op: std::borrow::Cow<'a, FftOperator>,
    levels: std::borrow::Cow<'a, NoiseLevels>,
    fast: bool,
    monte_carlo: bool,
    approximate_sigma: bool,
    /// Largest k' of the equal-risk test next to masks (k when nothing is raised).
    k_max: f64,
}

impl GlimpsePlan {
    /// Builds the plan (validating the survey against the parameters).
    pub fn new(params: &GlimpseParams, survey: &Survey) -> Result<Self> {
        params.validate()?;
        survey.validate()?;
        let grid = survey.grid;
        let n_bins = survey.n_bins();
        if n_bins < 2 {
            return Err(Error::InvalidData(format!(
                "GLIMPSE needs ≥ 2 tomographic bins (the survey has {n_bins}); use a 2D method \
                 for single-bin data"
            )));
        }
        for (i, bin) in survey.bins.iter().enumerate() {
            let norm = pdf_integral(bin);
            if !(norm.is_finite() && norm > 0.0) {
                return Err(Error::InvalidData(format!(
                    "source bin {i} has no usable n(z) (its table integrates to {norm})"
                )));
            }
        }
        if params.lens_planes > n_bins {
            return Err(Error::param(
                "lens_planes",
                params.lens_planes,
                &format!(
                    "more lens planes than the {n_bins} source bins can support: M = QᵀS⁻¹Q \
                     would be rank-deficient by construction; use ≤ {n_bins}"
                ),
            ));
        }
        let n_min = grid.nx.min(grid.ny);
        if params.scales > 31 || (1usize << (params.scales - 1)) >= n_min {
            return Err(Error::param(
                "scales",
                params.scales,
                &format!("2^(scales−1) must be < min(nx, ny) = {n_min}"),
            ));
        }
        let lens = LensPlanes {
            z_min: params.z_min,
            z_max: params.z_max,
            n: params.lens_planes,
        };
        lens.validate()?;
        let planes = lens.planes();
        let dist = Distances::new(&survey.cosmology)?;
        let q = efficiency_matrix(&dist, &survey.bins, &lens);
        if q.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(
                "lensing-efficiency matrix Q is not finite".into(),
            ));
        }
        let sigma: Vec<f64> = (0..n_bins).map(|b| survey.pixel_noise_sigma(b)).collect();
        let los = LineOfSight::new(q.clone(), &sigma);
        if let Some(l) = los.blind_plane() {
            return Err(Error::param(
                "z_max",
                params.z_max,
                &format!(
                    "lens plane {l} [{}, {}) is seen by no source bin (its column of Q is zero); \
                     lower z_max or use fewer lens planes",
                    planes[l].z_lo, planes[l].z_hi
                ),
            ));
        }
        let starlet = Starlet::new(
            grid.nx,
            grid.ny,
            params.scales,
            Border::Periodic,
            Generation::First,
        )?;
        let norms = starlet.exact_noise_norms();
        let all = norms
            .uniform()
            .ok_or_else(|| Error::Numerical("periodic starlet norms are not uniform".into()))?
            .to_vec();
        let n_bands = params.scales - 1;
        let nu = all[..n_bands].to_vec();
        let nu_coarse_mean_removed = coarse_norm_mean_removed(all[n_bands], grid.npix());
        let dict = AtomDictionary::new(grid.nx, grid.ny, n_bands, params.atom_lattice);
        let op = FftOperator::new(
            grid.ny,
            grid.nx,
            q,
            Weights::PerBin(los.inverse_variances().to_vec()),
        )?;
        let n = params.lens_planes * grid.npix();
        let power = match params.operator {
            Operator::Auto => {
                power_iteration(n, params.seed, POWER_TOL, POWER_MAX_ITER, |v, out| {
                    normal_apply_fast(&los, grid.npix(), v, out);
                    Ok(())
                })?
            }
            Operator::Fft => {
                let mut ws = op.workspace();
                let shape = (params.lens_planes, grid.ny, grid.nx);
                power_iteration(n, params.seed, POWER_TOL, POWER_MAX_ITER, |v, out| {
                    let vin = ndarray::ArrayView3::from_shape(shape, v).expect("shape");
                    let vout = ndarray::ArrayViewMut3::from_shape(shape, out).expect("shape");
                    op.normal_apply(vin, vout, &mut ws)
                })?
            }
        };
        let analytic = analytic_levels(&los, &nu);
        let (levels, mc_standard_error) = match params.thresholds {
            Thresholds::Auto | Thresholds::Analytic => {
                (NoiseLevels::Uniform(analytic.clone()), None)
            }
            Thresholds::MonteCarlo => {
                let s = sigma.clone();
                let mc = monte_carlo_levels(
                    &op,
                    &starlet,
                    params.lens_planes,
                    &move |b, _| s[b],
                    n_bins,
                    params.n_mc,
                    params.seed,
                    true,
                )?;
                (mc.levels, mc.standard_error)
            }
        };
        Ok(GlimpsePlan {
            params: params.clone(),
            grid,
            planes,
            sigma,
            los,
            starlet,
            nu,
            nu_coarse_mean_removed,
            dict,
            op,
            power,
            analytic,
            levels,
            mc_standard_error,
            masked_levels: LastCache::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &GlimpseParams {
        &self.params
    }

    /// The lens planes with their redshift edges.
    pub fn planes(&self) -> &[Plane] {
        &self.planes
    }

    /// The line-of-sight algebra (Q, M, eigenvalues) for the survey's noise.
    pub fn line_of_sight(&self) -> &LineOfSight {
        &self.los
    }

    /// The power iteration on R†WR (the operator actually used).
    pub fn power_iteration(&self) -> PowerIteration {
        self.power
    }

    /// Step size μ = 1/L with L from the power iteration.
    pub fn step(&self) -> f64 {
        1.0 / self.power.lambda
    }

    /// Periodic-grid starlet norms ν_j of the wavelet bands, and ν_J,eff of the mean-removed
    /// coarse band (not tested; for reference).
    pub fn band_norms(&self) -> (&[f64], f64) {
        (&self.nu, self.nu_coarse_mean_removed)
    }

    /// Analytic σ_{j,ℓ} of the gradient step (μ sqrt(M_ℓℓ) ν_j, `docs/methods/glimpse.md` §7.1),
    /// `[plane][band]`.
    pub fn analytic_thresholds(&self) -> Array2<f64> {
        self.analytic.mapv(|v| v * self.step())
    }

    /// The σ_{j,ℓ} of the gradient step in use (analytic or Monte-Carlo pooled),
    /// `[plane][band]`, and the Monte-Carlo standard errors where computed.
    pub fn thresholds(&self) -> (Array2<f64>, Option<Array2<f64>>) {
        let mu = self.step();
        let t = self
            .levels
            .uniform()
            .expect("plan levels are uniform")
            .mapv(|v| v * mu);
        (
            t,
            self.mc_standard_error.as_ref().map(|s| s.mapv(|v| v * mu)),
        )
    }

    /// Per-plane pixel noise of the gradient step for pure-noise input, μ sqrt(M_ℓℓ)
    /// (`docs/methods/glimpse.md` §10; this is what is reported as `noise_sigma`).
    pub fn gradient_step_noise(&self) -> Vec<f64> {
        let mu = self.step();
        self.los.sqrt_diagonal().iter().map(|s| mu * s).collect()
    }

    /// The synthesis atoms.
    pub fn atoms(&self) -> &AtomDictionary {
        &self.dict
    }

    /// The FFT operator with the survey's weights.
    pub fn fft_operator(&self) -> &FftOperator {
        &self.op
    }

    fn noise_model<'a>(&'a self, data: &ShearMaps) -> Result<NoiseModel<'a>> {
        use std::borrow::Cow;
        let homogeneous: Option<Vec<f64>> = match &data.noise {
            NoiseSigma::PerBin(s) => Some(s.clone()),
            NoiseSigma::PerPixel(a) => {
                let mut out = Vec::with_capacity(a.shape()[0]);
                for plane in a.axis_iter(Axis(0)) {
                    let v0 = plane[[0, 0]];
                    if v0.is_finite() && plane.iter().all(|&v| v == v0) {
                        out.push(v0);
                    } else {
                        break;
                    }
                }
                (out.len() == a.shape()[0]).then_some(out)
            }
        };
        let fast_allowed = self.params.operator == Operator::Auto;
        if let Some(s) = homogeneous {
            let same = s
                .iter()
                .zip(&self.sigma)
                .all(|(a, b)| (a - b).abs() <= SIGMA_MATCH * b);
            if same {
                return Ok(NoiseModel {
                    los: Cow::Borrowed(&self.los),
                    op: Cow::Borrowed(&self.op),
                    levels: Cow::Borrowed(&self.levels),
                    fast: fast_allowed,
                    monte_carlo: self.params.thresholds == Thresholds::MonteCarlo,
                    approximate_sigma: false,
                    k_max: self.params.k_sigma,
                });
            }
            let los = LineOfSight::new(self.los.efficiency().clone(), &s);
            let op = self
                .op
                .with_weights(Weights::PerBin(los.inverse_variances().to_vec()))?;
            let (levels, mc) = match self.params.thresholds {
                Thresholds::Auto | Thresholds::Analytic => {
                    (NoiseLevels::Uniform(analytic_levels(&los, &self.nu)), false)
                }
                Thresholds::MonteCarlo => {
                    let s2 = s.clone();
                    let m = monte_carlo_levels(
                        &op,
                        &self.starlet,
                        los.n_planes(),
                        &move |b, _| s2[b],
                        los.n_bins(),
                        self.params.n_mc,
                        self.params.seed,
                        true,
                    )?;
                    (m.levels, true)
                }
            };
            return Ok(NoiseModel {
                los: Cow::Owned(los),
                op: Cow::Owned(op),
                levels: Cow::Owned(levels),
                fast: fast_allowed,
                monte_carlo: mc,
                approximate_sigma: false,
                k_max: self.params.k_sigma,
            });
        }
        // Per-pixel noise (masks, variable counts): FFT operator with the data's weights and
        // per-pixel thresholds (exact variance, or Monte-Carlo if asked).
        let NoiseSigma::PerPixel(sig) = &data.noise else {
            unreachable!("per-bin noise is homogeneous")
        };
        let weights = Weights::from_noise(&data.noise);
        let Weights::PerPixel(w) = &weights else {
            unreachable!("per-pixel noise gives per-pixel weights")
        };
        // Scaling only: the line-of-sight algebra of each bin's mean weight.
        let mean_sigma: Vec<f64> = w
            .axis_iter(Axis(0))
            .map(|p| {
                let m = p.mean().unwrap_or(0.0);
                if m > 0.0 {
                    1.0 / m.sqrt()
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        let finite = mean_sigma
            .iter()
            .map(|&s| if s.is_finite() { s } else { 1e300 })
            .collect::<Vec<_>>();
        let los = LineOfSight::new(self.los.efficiency().clone(), &finite);
        let op = self.op.with_weights(weights.clone())?;
        let monte_carlo = self.params.thresholds == Thresholds::MonteCarlo;
        let computed = self.masked_levels.get_or_try_compute(w, || {
            self.per_pixel_levels(w, sig, &op, los.n_planes(), los.n_bins())
        })?;
        let (levels, k_max) = (computed.0.clone(), computed.1);
        Ok(NoiseModel {
            los: Cow::Owned(los),
            op: Cow::Owned(op),
            levels: Cow::Owned(levels),
            fast: false,
            monte_carlo,
            approximate_sigma: true,
            k_max,
        })
    }

    /// Per-pixel levels of the test for weights `w` (σ `sig`, operator `op` with those
    /// weights): exact or Monte-Carlo, then raised to equal risk next to masked pixels; with
    /// the largest k' used.
    fn per_pixel_levels(
        &self,
        w: &Array3<f64>,
        sig: &Array3<f64>,
        op: &FftOperator,
        n_planes: usize,
        n_bins: usize,
    ) -> Result<(NoiseLevels, f64)> {
        let mut levels = if self.params.thresholds == Thresholds::MonteCarlo {
            let nx = self.grid.nx;
            let sig = sig.clone();
            monte_carlo_levels(
                op,
                &self.starlet,
                n_planes,
                &move |b, p| {
                    let v = sig[[b, p / nx, p % nx]];
                    if v.is_finite() {
                        v
                    } else {
                        0.0
                    }
                },
                n_bins,
                self.params.n_mc,
                self.params.seed,
                false,
            )?
            .levels
        } else {
            let a = analytic_levels_per_pixel(w, self.los.efficiency(), &self.starlet)?;
            NoiseLevels::PerPixel(a)
        };
        // Equal risk next to masks: the test k σ becomes k' σ = k (f σ), f = k'/k ≥ 1.
        let mut k_max = self.params.k_sigma;
        if self.params.mask_thresholds == MaskThresholds::EqualRisk {
            if let (Some(f), NoiseLevels::PerPixel(a)) = (
                equal_risk_factors(w, self.los.efficiency(), &self.dict, self.params.k_sigma)?,
                &mut levels,
            ) {
                *a *= &f;
                k_max *= f.iter().cloned().fold(1.0, f64::max);
            }
        }
        Ok((levels, k_max))
    }

    fn check_data(&self, data: &ShearMaps) -> Result<()> {
        data.validate()?;
        let (nb, ny, nx) = data.gamma1.dim();
        if nb != self.sigma.len() || (ny, nx) != self.grid.shape2() {
            return Err(Error::Shape(format!(
                "data have {nb} bins of {ny} × {nx} pixels; the plan expects {} bins of {} × {}",
                self.sigma.len(),
                self.grid.ny,
                self.grid.nx
            )));
        }
        Ok(())
    }
}

impl Plan for GlimpsePlan {
    fn reconstruct(&self, data: &ShearMaps) -> Result<Reconstruction> {
        self.check_data(data)?;
        let model = self.noise_model(data)?;
        let (ny, nx) = self.grid.shape2();
        let npix = ny * nx;
        let n_lp = self.params.lens_planes;
        let gamma = complex_shear(data);
        let mut b = Array3::<f64>::zeros((n_lp, ny, nx));
        let mut ws = model.op.workspace();
        model
            .op
            .adjoint(gamma.view(), b.view_mut(), true, &mut ws)?;
        let f0 = 0.5 * model.op.weighted_norm2(gamma.view());
        let term = if model.fast {
            DataTerm::Fast(&model.los)
        } else {
            DataTerm::Fft(&model.op)
        };
        let fit = SupportFit {
            dict: &self.dict,
            starlet: &self.starlet,
            levels: &model.levels,
            term,
            scaling: &model.los,
            params: &self.params,
        }
        .run(&b)?;

        // Support: the voxels covered by the footprint of some atom of Ω (δ ≠ 0 only there).
        let mut support = ndarray::Array3::from_elem((n_lp, ny, nx), false);
        {
            let s = support.as_slice_mut().expect("standard layout");
            for a in &fit.atoms {
                self.dict
                    .mark_footprint(a, &mut s[a.plane * npix..(a.plane + 1) * npix]);
            }
        }
        let n_data: usize = match &data.noise {
            NoiseSigma::PerBin(s) => 2 * s.len() * npix,
            NoiseSigma::PerPixel(a) => 2 * a.iter().filter(|v| v.is_finite()).count(),
        };
        let active = fit.amplitudes.iter().filter(|&&a| a != 0.0).count();
        let nonzero = fit.delta.iter().filter(|&&v| v != 0.0).count();
        let f = f0 + fit.q;
        let lambda = if model.fast && matches!(model.los, std::borrow::Cow::Borrowed(_)) {
            self.power.lambda
        } else {
            model.los.lambda_max()
        };
        let mu = 1.0 / lambda;
        let noise_sigma: Vec<f64> = model.los.sqrt_diagonal().iter().map(|s| mu * s).collect();
        let bool_f = |b: bool| if b { 1.0 } else { 0.0 };
        let diagnostics: Vec<(String, f64)> = vec![
            ("rounds", fit.rounds as f64),
            ("max_rounds", self.params.max_rounds as f64),
            ("support_converged", bool_f(fit.support_converged)),
            ("max_atoms", self.params.max_atoms as f64),
            ("atom_cap_reached", bool_f(fit.atom_cap_reached)),
            ("completion_atoms", fit.completion_atoms as f64),
            (
                "significant_coefficients",
                fit.significant.iter().filter(|&&s| s).count() as f64,
            ),
            ("atoms", fit.atoms.len() as f64),
            ("active_atoms", active as f64),
            ("fit_iterations", fit.iterations as f64),
            ("max_fit_iterations", self.params.max_fit_iterations as f64),
            ("fit_removals", fit.removals as f64),
            ("fit_dependent_atoms", fit.dependent as f64),
            ("fit_restarts", fit.restarts as f64),
            ("fit_converged", bool_f(fit.fit_converged)),
            ("kkt_residual", fit.kkt),
            ("objective_initial", f0),
            ("objective", f),
            (
                "chi2_per_dof",
                2.0 * f / (n_data.saturating_sub(active)).max(1) as f64,
            ),
            ("nonzero_voxels", nonzero as f64),
            ("nonzero_fraction", nonzero as f64 / (n_lp * npix) as f64),
            ("delta_max", fit.delta.iter().cloned().fold(0.0, f64::max)),
            ("lambda_max", lambda),
            ("step_mu", mu),
            ("fast_path", bool_f(model.fast)),
            ("monte_carlo_thresholds", bool_f(model.monte_carlo)),
            ("noise_sigma_is_gradient_step_noise", 1.0),
            ("noise_sigma_approximate", bool_f(model.approximate_sigma)),
            ("k_sigma", self.params.k_sigma),
            ("k_sigma_max_equal_risk", model.k_max),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        Ok(Reconstruction {
            quantity: Quantity::DensityContrast,
            planes: self.planes.clone(),
            map: fit.delta,
            kappa_b: None,
            support: Some(support),
            support_per_scale: Some(fit.significant),
            noise_sigma: Some(noise_sigma),
            diagnostics,
        })
    }

    fn map_noise_sigma(&self) -> Option<Vec<f64>> {
        Some(self.gradient_step_noise())
    }
}
