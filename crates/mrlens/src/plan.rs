//! The MRLens plan: everything that depends only on the survey, and the per-realisation
//! pipeline of `docs/methods/reconstruction-2d.md` §5.1.

use crate::band_filter::MemState;
use crate::fdr::FdrRule;
use crate::isolated_pixels::remove_isolated_pixels;
use crate::masked_noise::NoiseKernels;
use crate::params::{MrLensParams, NoiseLevel, Switches};
use crate::support::{fdr_band_support, ksigma_band_support, Detection};
use ndarray::{s, Array2, Array3, Array4, ArrayView2, Axis};
use wlmap_core::{
    Error, Grid, LastCache, NoiseSigma, Plan, Plane, Quantity, Reconstruction, Result, ShearMaps,
};
use wlmap_fourier::{KaiserSquires, KsWorkspace};
use wlmap_starlet::{
    finest_band_norm, mad_sigma, median_residual_sigma, Border, Generation, Starlet,
    StarletWorkspace,
};

/// MRLens bound to one grid: the KS plan, the gen-1 starlet plan and the band noise norms
/// `ν_b(x)` (`docs/methods/reconstruction-2d.md` §1.7), with validated parameters. `Send + Sync`;
/// [`MrLensPlan::reconstruct`] (via [`Plan`]) and [`MrLensPlan::filter_kappa`] take `&self` and
/// allocate a fixed set of scratch arrays once per call.
#[derive(Debug, Clone)]
pub struct MrLensPlan {
    pub(crate) params: MrLensParams,
    pub(crate) switches: Switches,
    pub(crate) grid: Grid,
    pub(crate) z_hi: f64,
    pub(crate) ks: KaiserSquires,
    pub(crate) starlet: Starlet,
    /// `ν_b(x)`, `[N_s][ny][nx]` (uniform norms broadcast).
    pub(crate) norms: Array3<f64>,
    /// Ĥ_b of the exact per-pixel noise propagation with the periodic starlet (exact for the
    /// periodic border, the control variate of the others; see [`crate::masked_noise`]).
    pub(crate) noise_kernels: NoiseKernels,
    /// The per-pixel band σ of the last per-pixel noise map seen, keyed by that map (σ, 0 where
    /// masked): a campaign filters many realisations with the same mask, and the band σ depend
    /// on the noise map alone (deterministically, also the seeded Monte Carlo of non-periodic
    /// borders), so a hit returns exactly what a recomputation would.
    pub(crate) band_sigma_cache: LastCache<Vec<f64>, Vec<f64>>,
}

/// Everything MRLens computes for one map (`docs/methods/reconstruction-2d.md` §5.7).
#[derive(Debug, Clone, PartialEq)]
pub struct MrLensOutput {
    /// The filtered convergence, `[ny][nx]`.
    pub kappa: Array2<f64>,
    /// Multiresolution support after isolated-pixel removal, wavelet bands only:
    /// `[J][ny][nx]` with `J = scales − 1`.
    pub support: Array3<bool>,
    /// Noise σ of the input κ map (the estimator of `noise_level`).
    pub noise_sigma: f64,
    /// Band noise `σ_b = σ ν_b` per wavelet band (root mean square over the pixels where the
    /// norms are per pixel).
    pub sigma_b: Vec<f64>,
    /// Threshold `k_b` per wavelet band (k-sigma: `k_sigma`, plus `finest_extra` on band 0;
    /// FDR: the equivalent threshold).
    pub k_b: Vec<f64>,
    /// Final `α_b` per wavelet band, `α_user` included (0 for bands below
    /// `first_detect_scale`, which are zeroed).
    pub alpha_b: Vec<f64>,
    /// `s_b` per wavelet band from the last pass of the α search.
    pub s_b: Vec<f64>,
    /// Passes made by the α search (≤ 20).
    pub alpha_steps: usize,
    /// Whether the α search stopped on `max |s_b − 1| ≤ 0.01`.
    pub alpha_converged: bool,
    /// Support pixels removed as isolated.
    pub isolated_removed: usize,
    /// Iterations of the support-constrained reconstruction.
    pub iterations: usize,
}

/// Per-call scratch: allocated once per reconstruction, reused by every pass.
pub(crate) struct Scratch {
    /// `W = T κ_n`, `[N_s][ny][nx]`.
    pub w: Array3<f64>,
    /// Filtered coefficients `W̃`.
    pub wf: Array3<f64>,
    /// `T(I)`.
    pub wt: Array3<f64>,
    /// Residual coefficients `E` of `docs/methods/reconstruction-2d.md` §5.6.
    pub e: Array3<f64>,
    /// The image `I`.
    pub image: Array2<f64>,
    /// The correction `Δ`.
    pub delta: Array2<f64>,
    /// `σ_b(x)` and `1/σ_b(x)`, `[N_s · npix]`.
    pub sigma_b: Vec<f64>,
    pub inv_sigma_b: Vec<f64>,
    /// Per-coefficient state of the MEM solves (warm starts).
    pub mem: MemState,
    /// Support `[J][ny][nx]` and a copy for the isolated-pixel rule.
    pub support: Array3<bool>,
    pub support_before: Array3<bool>,
    /// p-values of one band (FDR).
    pub p_values: Vec<f64>,
    pub ws: StarletWorkspace,
    /// Pixels with data (`None`: all); the α search measures s_b over them only.
    pub valid: Option<Vec<bool>>,
}

impl MrLensPlan {
    /// Builds the plan for `grid` (`z_hi`: top of the source redshift table, for the output
    /// plane). Errors naming `scales` unless `2^(scales−1) < min(nx, ny)`.
    pub(crate) fn new(params: MrLensParams, grid: Grid, z_hi: f64) -> Result<Self> {
        params.validate()?;
        let switches = params.switches();
        let starlet = Starlet::new(
            grid.nx,
            grid.ny,
            params.scales,
            switches.border,
            Generation::First,
        )?;
        let norms = starlet
            .noise_norms(switches.noise_norms)?
            .to_array(grid.ny, grid.nx);
        let ks = KaiserSquires::new(grid.ny, grid.nx, switches.ks_nyquist)?;
        let noise_kernels = NoiseKernels::new(&ks, params.scales)?;
        let plan = MrLensPlan {
            params,
            switches,
            grid,
            z_hi,
            ks,
            starlet,
            norms,
            noise_kernels,
            band_sigma_cache: LastCache::default(),
        };

        Ok(plan)
    }

    /// The validated parameters.
    pub fn params(&self) -> &MrLensParams {
        &self.params
    }

    /// The switches in force (preset plus overrides).
    pub fn switches(&self) -> Switches {
        self.switches
    }

    /// The grid.
    pub fn grid(&self) -> Grid {
        self.grid
    }

    /// Band noise norms `ν_b(x)` for unit white noise, `[N_s][ny][nx]`.
    pub fn noise_norms(&self) -> &Array3<f64> {
        &self.norms
    }

    /// J, the number of wavelet planes.
    pub fn n_wavelet_planes(&self) -> usize {
        self.params.scales - 1
    }

    pub(crate) fn npix(&self) -> usize {
        self.grid.nx * self.grid.ny
    }

    pub(crate) fn scratch(&self) -> Scratch {
        let (ny, nx) = (self.grid.ny, self.grid.nx);
        let ns = self.params.scales;
        let j = ns - 1;
        let npix = nx * ny;
        Scratch {
            w: Array3::zeros((ns, ny, nx)),
            wf: Array3::zeros((ns, ny, nx)),
            wt: Array3::zeros((ns, ny, nx)),
            e: Array3::zeros((ns, ny, nx)),
            image: Array2::zeros((ny, nx)),
            delta: Array2::zeros((ny, nx)),
            sigma_b: vec![0.0; ns * npix],
            inv_sigma_b: vec![0.0; ns * npix],
            mem: MemState::new(j, npix),
            support: Array3::from_elem((j, ny, nx), false),
            support_before: Array3::from_elem((j, ny, nx), false),
            p_values: vec![0.0; npix],
            ws: self.starlet.workspace(),
            valid: None,
        }
    }

    fn check_map(&self, shape: &[usize], what: &str) -> Result<()> {
        if shape != [self.grid.ny, self.grid.nx] {
            return Err(Error::Shape(format!(
                "{what} has shape {shape:?}, the MRLens plan expects [{}, {}] ([ny, nx])",
                self.grid.ny, self.grid.nx
            )));
        }
        Ok(())
    }

    /// The noise level σ of the κ map (`docs/methods/reconstruction-2d.md` §1.9) by the configured
    /// estimator. `known` is the data's per-component pixel σ (used by `Known`); `w0` the finest
    /// gen-1 band of the map.
    fn noise_level(
        &self,
        kappa: ArrayView2<f64>,
        w0: ArrayView2<f64>,
        known: Option<f64>,
    ) -> Result<f64> {
        let sigma = match self.switches.noise_level {
            NoiseLevel::Known => known.ok_or_else(|| {
                Error::InvalidData(
                    "noise_level = \"known\" needs the pixel noise σ of the data".into(),
                )
            })?,
            NoiseLevel::Mad => mad_sigma(w0, finest_band_norm(Generation::First))?,
            NoiseLevel::MedianResidual => median_residual_sigma(kappa)?,
            NoiseLevel::MapStd => {
                // Population standard deviation (1/N), as Sparse2D's image sigma.
                let n = kappa.len() as f64;
                let mean = kappa.sum() / n;
                (kappa.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
            }
        };
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(Error::InvalidData(format!(
                "noise level σ of the κ map is {sigma} (estimator {:?}); it must be finite and > 0",
                self.switches.noise_level
            )));
        }
        Ok(sigma)
    }

    /// MRLens on a convergence map (`docs/methods/reconstruction-2d.md` §5.1 steps 1–6): `kappa_n`
    /// is the unsmoothed KS E-mode map `[ny][nx]`; `known_sigma` its per-pixel noise σ, needed when
    /// `noise_level = "known"` (ignored otherwise).
    pub fn filter_kappa(
        &self,
        kappa_n: ArrayView2<f64>,
        known_sigma: Option<f64>,
    ) -> Result<MrLensOutput> {
        self.check_map(kappa_n.shape(), "κ map")?;
        if let Some(v) = kappa_n.iter().find(|v| !v.is_finite()) {
            return Err(Error::InvalidData(format!("κ map contains {v}")));
        }
        let mut sc = self.scratch();
        self.run(kappa_n, known_sigma, None, &mut sc)
    }

    /// The pipeline; `band_sigma` (`[N_s · npix]`) replaces σ ν_b(x) by per-pixel band noise
    /// (the masked / per-pixel path of [`crate::masked_noise`]).
    fn run(
        &self,
        kappa_n: ArrayView2<f64>,
        known_sigma: Option<f64>,
        band_sigma: Option<Vec<f64>>,
        sc: &mut Scratch,
    ) -> Result<MrLensOutput> {
        let p = &self.params;
        let ns = p.scales;
        let j_planes = ns - 1;
        let npix = self.npix();
        let fds = p.first_detect_scale;

        // 1. W = T κ_n (gen 1).
        self.starlet
            .analysis_into(kappa_n, sc.w.view_mut(), &mut sc.ws)?;
        // 2. σ and σ_b(x) = σ ν_b(x).
        let sigma = self.noise_level(kappa_n, sc.w.index_axis(Axis(0), 0), known_sigma)?;
        match band_sigma {
            Some(b) => {
                for ((s, is), v) in sc.sigma_b.iter_mut().zip(sc.inv_sigma_b.iter_mut()).zip(b) {
                    *s = v;
                    *is = 1.0 / v;
                }
            }
            None => {
                for ((s, is), &nu) in sc
                    .sigma_b
                    .iter_mut()
                    .zip(sc.inv_sigma_b.iter_mut())
                    .zip(self.norms.iter())
                {
                    *s = sigma * nu;
                    *is = 1.0 / *s;
                }
            }
        }
        // 3. Support and thresholds k_b.
        let w = sc.w.as_slice().expect("standard layout");
        sc.mem
            .prepare(&w[..j_planes * npix], &sc.sigma_b[..j_planes * npix]);
        let mut k_b = vec![p.k_sigma; j_planes];
        {
            let support = sc.support.as_slice_mut().expect("standard layout");
            for b in 0..j_planes {
                let r = b * npix..(b + 1) * npix;
                let mask = &mut support[r.clone()];
                if b < fds {
                    mask.fill(false);
                    continue;
                }
                match p.detection {
                    Detection::KSigma => {
                        if b == 0 {
                            k_b[0] += p.finest_extra;
                        }
                        ksigma_band_support(
                            &w[r.clone()],
                            &sc.sigma_b[r],
                            k_b[b],
                            p.positive_only,
                            mask,
                        );
                    }
                    Detection::Fdr => {
                        let (_, k) = fdr_band_support(
                            &w[r.clone()],
                            &sc.sigma_b[r],
                            b,
                            p.fdr_alpha,
                            p.fdr_growth,
                            self.fdr_rule(),
                            p.positive_only,
                            mask,
                            &mut sc.p_values,
                        );
                        k_b[b] = k;
                    }
                }
            }
        }
        let isolated_removed = if p.remove_isolated {
            remove_isolated_pixels(sc.support.view_mut(), &mut sc.support_before)
        } else {
            0
        };
        // 4. α_b per band and the final MEM filtering (W̃ in sc.wf).
        let search = self.choose_alpha(&k_b, sc)?;
        // 5. Support-constrained reconstruction (image in sc.image).
        self.support_constrained_reconstruction(sc)?;

        let sigma_b = (0..j_planes)
            .map(|b| {
                let r = b * npix..(b + 1) * npix;
                (sc.sigma_b[r].iter().map(|s| s * s).sum::<f64>() / npix as f64).sqrt()
            })
            .collect();
        Ok(MrLensOutput {
            kappa: sc.image.clone(),
            support: sc.support.clone(),
            noise_sigma: sigma,
            sigma_b,
            k_b,
            alpha_b: search.alpha,
            s_b: search.s,
            alpha_steps: search.steps,
            alpha_converged: search.converged,
            isolated_removed,
            iterations: p.n_iter,
        })
    }

    fn fdr_rule(&self) -> FdrRule {
        self.switches.fdr_rule
    }

    /// The per-component pixel σ of (projected, 1-bin) data: the root mean square of the
    /// pixel σ over the unmasked pixels.
    fn data_sigma(data: &ShearMaps) -> Result<f64> {
        match &data.noise {
            NoiseSigma::PerBin(s) => Ok(s[0]),
            NoiseSigma::PerPixel(a) => {
                let (sum, n) = a
                    .iter()
                    .filter(|v| v.is_finite())
                    .fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
                if n == 0 {
                    return Err(Error::InvalidData(
                        "every pixel of the shear maps is masked".into(),
                    ));
                }
                Ok((sum / n as f64).sqrt())
            }
        }
    }
}

impl MrLensPlan {
    /// [`Plan::reconstruct`] with the full [`MrLensOutput`]: validates the data, projects
    /// tomographic data to 2D, checks the shape, computes the KS E-mode map (`ks_nyquist`
    /// policy) and runs the pipeline of [`MrLensPlan::filter_kappa`] with the data's pixel σ.
    pub fn reconstruct_detailed(&self, data: &ShearMaps) -> Result<MrLensOutput> {
        data.validate()?;
        let projected;
        let d = if data.n_bins() == 1 {
            data
        } else {
            projected = data.projected();
            &projected
        };
        let (ny, nx) = d.shape2();
        if (ny, nx) != (self.grid.ny, self.grid.nx) {
            return Err(Error::Shape(format!(
                "shear maps are {ny}×{nx} ([ny, nx]) but the MRLens plan is for {}×{}",
                self.grid.ny, self.grid.nx
            )));
        }
        let known = Self::data_sigma(d)?;
        let mut sc = self.scratch();
        // Per-pixel noise (masks, or inhomogeneous σ with noise_level = "known"): the exact band
        // noise for the periodic border, Monte Carlo for the others (crate::masked_noise);
        // masked shear set to 0. Uniform per-pixel noise without masks is the homogeneous case,
        // and so is unmasked inhomogeneous noise with a noise level estimated from the map
        // (that estimator ignores the data's σ, as Sparse2D does).
        let mut band_sigma = None;
        let mut filled = None;
        if let NoiseSigma::PerPixel(a) = &d.noise {
            let first_masked = a
                .indexed_iter()
                .find(|(_, v)| !v.is_finite())
                .map(|((_, y, x), _)| (x, y));
            let uniform = first_masked.is_none() && a.iter().all(|v| *v == a[[0, 0, 0]]);
            if !uniform
                && (first_masked.is_some() || self.switches.noise_level == NoiseLevel::Known)
            {
                self.check_per_pixel_support(first_masked)?;
                let sigma: Vec<f64> = a
                    .iter()
                    .map(|&s| if s.is_finite() { s } else { 0.0 })
                    .collect();
                band_sigma = Some(self.per_pixel_band_sigma(sigma)?);
                sc.valid = Some(a.iter().map(|s| s.is_finite()).collect());
                let zero = |g: &Array3<f64>| {
                    let mut g = g.index_axis(Axis(0), 0).to_owned();
                    for (v, s) in g.iter_mut().zip(a.iter()) {
                        if !s.is_finite() {
                            *v = 0.0;
                        }
                    }
                    g
                };
                filled = Some((zero(&d.gamma1), zero(&d.gamma2)));
            }
        }
        let mut kappa_e = Array2::zeros((ny, nx));
        // κ_B goes into the scratch image (overwritten later): MRLens filters the E mode only.
        let mut ks_ws = KsWorkspace::default();
        let (g1, g2) = match &filled {
            Some((a, b)) => (a.view(), b.view()),
            None => (
                d.gamma1.index_axis(Axis(0), 0),
                d.gamma2.index_axis(Axis(0), 0),
            ),
        };
        self.ks
            .shear_to_kappa_into(g1, g2, kappa_e.view_mut(), sc.image.view_mut(), &mut ks_ws)?;
        self.run(kappa_e.view(), Some(known), band_sigma, &mut sc)
    }
}

impl MrLensPlan {
    /// Band σ for the per-pixel noise `sigma` (`[npix]`, 0 where masked): exact for the
    /// periodic border, control-variate Monte Carlo otherwise; cached per noise map.
    fn per_pixel_band_sigma(&self, sigma: Vec<f64>) -> Result<Vec<f64>> {
        let v = self.band_sigma_cache.get_or_try_compute(&sigma, || {
            let kernels = &self.noise_kernels;
            if self.switches.border == Border::Periodic {
                let var: Vec<f64> = sigma.iter().map(|s| s * s).collect();
                kernels.band_sigma(self, &var)
            } else {
                kernels.control_variate_band_sigma(
                    self,
                    &sigma,
                    self.params.noise_mc,
                    self.params.noise_seed,
                )
            }
        })?;
        Ok(v.as_ref().clone())
    }
}

impl Plan for MrLensPlan {
    /// [`MrLensPlan::reconstruct_detailed`] packed by [`MrLensPlan::to_reconstruction`]: one
    /// plane (`z_lo = 0`, `z_hi` = top of the source n(z) table), the support union
    /// `[1][y][x]`, the per-band support `[1][band][y][x]` (wavelet bands), `noise_sigma` = σ
    /// of the input κ map, and the diagnostics listed in the crate docs.
    fn reconstruct(&self, data: &ShearMaps) -> Result<Reconstruction> {
        Ok(self.to_reconstruction(self.reconstruct_detailed(data)?))
    }
}

impl MrLensPlan {
    /// Packs an [`MrLensOutput`] as a [`Reconstruction`] (`docs/methods/reconstruction-2d.md` §5.7;
    /// contract of the method crates).
    pub fn to_reconstruction(&self, out: MrLensOutput) -> Reconstruction {
        let (ny, nx) = (self.grid.ny, self.grid.nx);
        let j_planes = out.support.shape()[0];
        let union = out
            .support
            .map_axis(Axis(0), |v| v.iter().any(|&b| b))
            .insert_axis(Axis(0));
        let support_pixels = union.iter().filter(|&&b| b).count();
        let mut per_scale = Array4::from_elem((1, j_planes, ny, nx), false);
        per_scale.slice_mut(s![0, .., .., ..]).assign(&out.support);
        let mut diagnostics = vec![
            ("noise_sigma".to_string(), out.noise_sigma),
            ("iterations".to_string(), out.iterations as f64),
            ("alpha_steps".to_string(), out.alpha_steps as f64),
            (
                "alpha_converged".to_string(),
                f64::from(u8::from(out.alpha_converged)),
            ),
            ("support_pixels".to_string(), support_pixels as f64),
            ("isolated_removed".to_string(), out.isolated_removed as f64),
        ];
        for b in 0..j_planes {
            diagnostics.push((format!("alpha_b{b}"), out.alpha_b[b]));
        }
        for b in 0..j_planes {
            diagnostics.push((format!("s_b{b}"), out.s_b[b]));
        }
        for b in 0..j_planes {
            diagnostics.push((format!("k_b{b}"), out.k_b[b]));
        }
        for b in 0..j_planes {
            diagnostics.push((format!("sigma_b{b}"), out.sigma_b[b]));
        }
        let mut rec = Reconstruction::new(
            Quantity::Convergence,
            vec![Plane {
                z_lo: 0.0,
                z_hi: self.z_hi,
            }],
            out.kappa.insert_axis(Axis(0)),
        );
        rec.support = Some(union);
        rec.support_per_scale = Some(per_scale);
        rec.noise_sigma = Some(vec![out.noise_sigma]);
        rec.diagnostics = diagnostics;
        rec
    }
}
