//! The field simulator: noiseless signal computed once per field, noise drawn per realisation.

use crate::config::{SimConfig, Sources};
use crate::field::FieldSpec;
use ndarray::{Array2, Array3, Axis};
use rand::{Rng, SeedableRng};
use rand_distr::{Poisson, StandardNormal};
use rand_pcg::Pcg64;
use wlmap_core::{stream_seed, Error, NoiseSigma, Purpose, RedshiftBin, Result, ShearMaps, Survey};
use wlmap_cosmo::Distances;
use wlmap_halo::{Concentration, TruncatedNfw};

/// One cluster field, ready to produce noise realisations.
///
/// Construction computes, once: the distances, the halo (Δ_vir, r_vir, r_s, c, ρ_s), the
/// source-independent Σ(R) and ΔΣ(R)·(−cos 2φ, −sin 2φ) on the grid (with sub-pixel sampling if
/// asked), the per-bin lensing efficiencies ⟨Σ_cr⁻¹⟩_b and the noiseless tomographic shear.
/// Because γ_b(θ) = ΔΣ(R)⟨Σ_cr⁻¹⟩_b, no redshift integral is done per pixel
/// (`docs/methods/simulation.md` §9.1). Each realisation then only draws noise.
#[derive(Debug, Clone)]
pub struct FieldSimulator {
    field: FieldSpec,
    survey: Survey,
    halo: TruncatedNfw,
    sigma_crit_inv: Vec<f64>,
    sigma_crit_inv_2d: f64,
    surface_density: Array2<f64>,
    signal: ShearMaps,
    config: SimConfig,
}

impl FieldSimulator {
    /// Builds the simulator of `field` under `config` (both validated first).
    pub fn new(config: &SimConfig, field: &FieldSpec) -> Result<Self> {
        config.validate()?;
        field.validate()?;
        let dist = Distances::new(&config.cosmology)?;
        let bins: Vec<RedshiftBin> = match &config.sources {
            Sources::Tomographic { nz, bins } => wlmap_cosmo::equal_count_bins(nz, bins)?,
            Sources::SinglePlane {
                z_s,
                n_gal_per_arcmin2,
            } => vec![RedshiftBin::single_plane(*z_s, *n_gal_per_arcmin2)],
        };
        let survey = Survey::new(config.grid, bins, config.sigma_e, config.cosmology)?;
        let halo = TruncatedNfw::new(
            &dist,
            field.mass_msun_h,
            field.z,
            &config.concentration,
            config.overdensity,
        )?;
        let sigma_crit_inv: Vec<f64> = match &config.sources {
            Sources::Tomographic { .. } => survey
                .bins
                .iter()
                .map(|b| wlmap_cosmo::mean_sigma_crit_inv(&dist, b, field.z))
                .collect(),
            Sources::SinglePlane { z_s, .. } => vec![dist.sigma_crit_inv(field.z, *z_s)],
        };
        let n_total: f64 = survey.bins.iter().map(|b| b.n_gal_per_arcmin2).sum();
        let sigma_crit_inv_2d = survey
            .bins
            .iter()
            .zip(&sigma_crit_inv)
            .map(|(b, s)| b.n_gal_per_arcmin2 * s)
            .sum::<f64>()
            / n_total;

        let (sigma, ds1, ds2) = profile_on_grid(&halo, config, field);
        let nb = survey.n_bins();
        let (ny, nx) = config.grid.shape2();
        let mut g1 = Array3::<f64>::zeros((nb, ny, nx));
        let mut g2 = Array3::<f64>::zeros((nb, ny, nx));
        for (b, sci) in sigma_crit_inv.iter().enumerate() {
            let mut p1 = g1.index_axis_mut(Axis(0), b);
            let mut p2 = g2.index_axis_mut(Axis(0), b);
            if config.reduced_shear {
                // Reduced shear of the bin-averaged fields, g = γ / (1 − κ): exact for a single
                // source plane, an approximation for a bin (documented in the user guide).
                ndarray::Zip::from(&mut p1)
                    .and(&mut p2)
                    .and(&ds1)
                    .and(&ds2)
                    .and(&sigma)
                    .for_each(|a, b2, &d1, &d2, &s| {
                        let k = s * sci;
                        *a = d1 * sci / (1.0 - k);
                        *b2 = d2 * sci / (1.0 - k);
                    });
            } else {
                p1.assign(&ds1.mapv(|v| v * sci));
                p2.assign(&ds2.mapv(|v| v * sci));
            }
        }
        let sig: Vec<f64> = (0..nb).map(|b| survey.pixel_noise_sigma(b)).collect();
        let signal = ShearMaps::new(g1, g2, NoiseSigma::PerBin(sig))?;
        Ok(FieldSimulator {
            field: *field,
            survey,
            halo,
            sigma_crit_inv,
            sigma_crit_inv_2d,
            surface_density: sigma,
            signal,
            config: config.clone(),
        })
    }

    /// The field.
    pub fn field(&self) -> &FieldSpec {
        &self.field
    }

    /// The survey (tomographic bins, or the single plane) the data belong to.
    pub fn survey(&self) -> &Survey {
        &self.survey
    }

    /// The halo (mass, c, r_vir, r_s, ρ_s).
    pub fn halo(&self) -> &TruncatedNfw {
        &self.halo
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// ⟨Σ_cr⁻¹⟩_b per bin, in (h M☉ Mpc⁻²)⁻¹.
    pub fn sigma_crit_inv(&self) -> &[f64] {
        &self.sigma_crit_inv
    }

    /// Galaxy-weighted ⟨Σ_cr⁻¹⟩ of the projected (2D) data.
    pub fn sigma_crit_inv_2d(&self) -> f64 {
        self.sigma_crit_inv_2d
    }

    /// The noiseless tomographic shear (its `noise` holds the expected per-bin σ).
    pub fn noiseless(&self) -> &ShearMaps {
        &self.signal
    }

    /// True convergence of bin `b`, κ_b = Σ(R)⟨Σ_cr⁻¹⟩_b, `[y][x]`.
    pub fn truth_kappa(&self, b: usize) -> Array2<f64> {
        self.surface_density.mapv(|s| s * self.sigma_crit_inv[b])
    }

    /// True convergence of the projected data, κ_2D = Σ(R)⟨Σ_cr⁻¹⟩_2D, `[y][x]`.
    pub fn truth_kappa_2d(&self) -> Array2<f64> {
        self.surface_density.mapv(|s| s * self.sigma_crit_inv_2d)
    }

    /// Surface density Σ(R) of the halo on the grid [h M☉ Mpc⁻²], `[y][x]`.
    pub fn surface_density(&self) -> &Array2<f64> {
        &self.surface_density
    }

    /// Realisation `r` of the tomographic data under `master_seed`: signal plus Gaussian shape
    /// noise drawn from `Pcg64::seed_from_u64(stream_seed(master, field.id, r, ShapeNoise))` in
    /// the order bin, γ1 before γ2, y, x. Realisation r is the same whatever order or thread
    /// produces it.
    pub fn realisation(&self, master_seed: u64, r: u64) -> ShearMaps {
        let mut out = self.signal.clone();
        self.realisation_into(master_seed, r, &mut out);
        out
    }

    /// As [`FieldSimulator::realisation`], writing into `out` (which must have the signal's
    /// shape, e.g. a clone of [`FieldSimulator::noiseless`]) without allocating in the
    /// expected-count case.
    pub fn realisation_into(&self, master_seed: u64, r: u64, out: &mut ShearMaps) {
        let id = u64::from(self.field.id);
        let mut rng = Pcg64::seed_from_u64(stream_seed(master_seed, id, r, Purpose::ShapeNoise));
        let nb = self.survey.n_bins();
        if self.config.poisson_counts {
            let sig = self.poisson_sigma(master_seed, r);
            draw_noise(&mut rng, &self.signal, out, |b, y, x| sig[[b, y, x]]);
            out.noise = NoiseSigma::PerPixel(sig);
        } else {
            let sig: Vec<f64> = (0..nb).map(|b| self.survey.pixel_noise_sigma(b)).collect();
            draw_noise(&mut rng, &self.signal, out, |b, _, _| sig[b]);
            match &mut out.noise {
                NoiseSigma::PerBin(v) if v.len() == nb => v.copy_from_slice(&sig),
                n => *n = NoiseSigma::PerBin(sig),
            }
        }
    }

    /// Per-pixel σ from Poisson counts N_b ~ Poisson(expected) (purpose `GalaxyCounts`);
    /// σ = σ_e/√N, ∞ where N = 0.
    fn poisson_sigma(&self, master_seed: u64, r: u64) -> Array3<f64> {
        let id = u64::from(self.field.id);
        let mut rng = Pcg64::seed_from_u64(stream_seed(master_seed, id, r, Purpose::GalaxyCounts));
        let nb = self.survey.n_bins();
        let (ny, nx) = self.config.grid.shape2();
        let mut sig = Array3::<f64>::zeros((nb, ny, nx));
        for b in 0..nb {
            let mean = self.survey.galaxies_per_pixel(b);
            let pois = Poisson::new(mean).expect("expected count is finite and > 0 (validated)");
            for v in sig.index_axis_mut(Axis(0), b).iter_mut() {
                let n: f64 = rng.sample(pois);
                *v = if n > 0.0 {
                    self.config.sigma_e / n.sqrt()
                } else {
                    f64::INFINITY
                };
            }
        }
        sig
    }
}

/// Adds σ·N(0, 1) to the signal in the draw order bin, γ1 then γ2, y, x. Pixels with σ = ∞
/// (no galaxies) still consume their draws (so streams stay aligned) and are set to 0.
fn draw_noise(
    rng: &mut Pcg64,
    signal: &ShearMaps,
    out: &mut ShearMaps,
    sigma: impl Fn(usize, usize, usize) -> f64,
) {
    let (nb, ny, nx) = signal.gamma1.dim();
    for b in 0..nb {
        for (src, dst) in [
            (&signal.gamma1, &mut out.gamma1),
            (&signal.gamma2, &mut out.gamma2),
        ] {
            for y in 0..ny {
                for x in 0..nx {
                    let n: f64 = rng.sample(StandardNormal);
                    let s = sigma(b, y, x);
                    dst[[b, y, x]] = if s.is_finite() {
                        src[[b, y, x]] + s * n
                    } else {
                        0.0
                    };
                }
            }
        }
    }
}

/// Σ(R) and ΔΣ(R)·(−cos 2φ), ΔΣ(R)·(−sin 2φ) on the grid, averaged over n × n sub-pixels
/// centred at (i − ½ + (k + ½)/n, j − ½ + (l + ½)/n). At θ = 0 exactly, γ = 0 and Σ is the mean
/// surface density inside the disc of the sampling cell's area (`docs/methods/simulation.md` §6.3).
fn profile_on_grid(
    halo: &TruncatedNfw,
    config: &SimConfig,
    field: &FieldSpec,
) -> (Array2<f64>, Array2<f64>, Array2<f64>) {
    let (ny, nx) = config.grid.shape2();
    let n = config.supersample;
    let pix = config.grid.pixel_rad();
    let d_l = halo.d_l;
    let cell = pix / n as f64;
    let r_cell_disc = d_l * cell / std::f64::consts::PI.sqrt();
    let sigma_centre = halo.mean_sigma_within(r_cell_disc);
    let (xc, yc) = field.position;
    let mut s = Array2::<f64>::zeros((ny, nx));
    let mut a1 = Array2::<f64>::zeros((ny, nx));
    let mut a2 = Array2::<f64>::zeros((ny, nx));
    let inv = 1.0 / (n * n) as f64;
    for j in 0..ny {
        for i in 0..nx {
            let (mut ss, mut s1, mut s2) = (0.0, 0.0, 0.0);
            for l in 0..n {
                for k in 0..n {
                    let sx = i as f64 - 0.5 + (k as f64 + 0.5) / n as f64;
                    let sy = j as f64 - 0.5 + (l as f64 + 0.5) / n as f64;
                    let dx = (sx - xc) * pix;
                    let dy = (sy - yc) * pix;
                    let t2 = dx * dx + dy * dy;
                    if t2 == 0.0 {
                        ss += sigma_centre;
                        continue;
                    }
                    let r = d_l * t2.sqrt();
                    ss += halo.sigma(r);
                    let ds = halo.delta_sigma(r);
                    // cos 2φ = (Δx² − Δy²)/θ², sin 2φ = 2ΔxΔy/θ² (no trigonometry,
                    // `docs/methods/simulation.md` §5.4).
                    s1 -= ds * (dx * dx - dy * dy) / t2;
                    s2 -= ds * (2.0 * dx * dy) / t2;
                }
            }
            s[[j, i]] = ss * inv;
            a1[[j, i]] = s1 * inv;
            a2[[j, i]] = s2 * inv;
        }
    }
    (s, a1, a2)
}

/// Convenience: the fixed-concentration configuration of the spec's grid example.
pub fn fixed_concentration(c: f64) -> Result<Concentration> {
    if !(c.is_finite() && c > 0.0) {
        return Err(Error::param("concentration", c, "must be finite and > 0"));
    }
    Ok(Concentration::Fixed(c))
}
