//! Simulation configuration: survey geometry, sources, halo model and options.

use serde::{Deserialize, Serialize};
use wlmap_core::{Cosmology, Error, Grid, Result};
use wlmap_cosmo::{SmailNz, TomographyConfig};
use wlmap_halo::{Concentration, ConcentrationModel, Overdensity};

/// Where the sources are.
#[derive(Debug, Clone, PartialEq)]
pub enum Sources {
    /// Equal-count photo-z bins drawn from a Smail n(z) (the paper: 30 bins, model A).
    Tomographic {
        /// The source redshift distribution.
        nz: SmailNz,
        /// Binning.
        bins: TomographyConfig,
    },
    /// Every galaxy at one true redshift (tests, single-plane examples), with the given total
    /// density in arcmin⁻².
    SinglePlane {
        /// Source redshift.
        z_s: f64,
        /// Galaxies per arcmin².
        n_gal_per_arcmin2: f64,
    },
}

/// Everything the simulator needs besides the field itself. [`SimConfig::paper`] is the
/// protocol of Leonard, Lanusse & Starck (2015).
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Pixel grid.
    pub grid: Grid,
    /// Cosmology.
    pub cosmology: Cosmology,
    /// Per-component intrinsic ellipticity dispersion σ_e.
    pub sigma_e: f64,
    /// Source galaxies.
    pub sources: Sources,
    /// Halo concentration (the Coupon et al. form by default, or a fixed c).
    pub concentration: Concentration,
    /// Virial overdensity definition.
    pub overdensity: Overdensity,
    /// n × n sub-pixel sampling of κ and γ (1 = pixel centres).
    pub supersample: usize,
    /// Use reduced shear g = γ / (1 − κ) instead of γ (default off).
    pub reduced_shear: bool,
    /// Draw Poisson galaxy counts per pixel and bin instead of the expected count (default off).
    pub poisson_counts: bool,
}

/// Serde mirror of the user-facing survey options (TOML `[survey]`), with the paper's defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurveyOptions {
    /// Grid.
    pub grid: Grid,
    /// Total galaxies per arcmin².
    pub galaxies_per_arcmin2: f64,
    /// σ_e per component.
    pub sigma_e: f64,
    /// σ_z(z) = photo_z_sigma0 (1 + z).
    pub photo_z_sigma0: f64,
    /// Number of equal-count photo-z bins.
    pub source_bins: usize,
    /// Upper end of the sources' true-redshift range (default [`PAPER_SOURCE_Z_MAX`] = 4,
    /// untruncated; `docs/results.md` §8): n(z) is cut there and renormalised, the galaxy
    /// density staying `galaxies_per_arcmin2`.
    pub source_z_max: f64,
    /// Sub-pixel sampling.
    pub supersample: usize,
    /// Reduced shear.
    pub reduced_shear: bool,
    /// Poisson counts.
    pub poisson_counts: bool,
    /// Cosmology.
    pub cosmology: Cosmology,
}

impl Default for SurveyOptions {
    fn default() -> Self {
        SurveyOptions {
            grid: Grid::paper(),
            galaxies_per_arcmin2: 30.0,
            sigma_e: 0.25,
            photo_z_sigma0: 0.05,
            source_bins: 30,
            source_z_max: PAPER_SOURCE_Z_MAX,
            supersample: 1,
            reduced_shear: false,
            poisson_counts: false,
            cosmology: Cosmology::paper(),
        }
    }
}

impl SurveyOptions {
    /// The simulation configuration these options describe (paper halo model).
    pub fn to_config(&self) -> Result<SimConfig> {
        let bins = TomographyConfig {
            n_bins: self.source_bins,
            sigma_z0: self.photo_z_sigma0,
            n_gal_per_arcmin2: self.galaxies_per_arcmin2,
            ..TomographyConfig::default()
        };
        let c = SimConfig {
            grid: self.grid,
            cosmology: self.cosmology,
            sigma_e: self.sigma_e,
            sources: Sources::Tomographic {
                nz: SmailNz {
                    z_max: self.source_z_max,
                    ..SmailNz::paper()
                },
                bins,
            },
            supersample: self.supersample,
            reduced_shear: self.reduced_shear,
            poisson_counts: self.poisson_counts,
            ..SimConfig::paper()
        };
        c.validate()?;
        Ok(c)
    }
}

/// Upper end of the sources' true redshifts in the paper's protocol: the paper's
/// n(z) ∝ z² exp[−(z/z0)^1.5] has no cut-off, and above z = 4 it holds 2.5 × 10⁻⁵ of the
/// galaxies, so this is the untruncated distribution to that precision (`docs/results.md` §8:
/// a cut at z = 2 removes the 5.25 % of galaxies that carry the most signal of distant
/// clusters). [`SmailNz::paper`] keeps the [0, 2] range of the reference tables
/// (`docs/methods/simulation.md` §7).
pub const PAPER_SOURCE_Z_MAX: f64 = 4.0;

impl SimConfig {
    /// The paper's protocol: 64 × 64 pixels of 1′, 30 galaxies/arcmin² in 30 equal-count
    /// bins (model A) with true redshifts up to [`PAPER_SOURCE_Z_MAX`], σ_e = 0.25 per
    /// component, c0 = 11, β = 0.13, WK03 virial overdensity, pixel-centre sampling, shear
    /// (not reduced), expected counts.
    pub fn paper() -> Self {
        SimConfig {
            grid: Grid::paper(),
            cosmology: Cosmology::paper(),
            sigma_e: 0.25,
            sources: Sources::Tomographic {
                nz: SmailNz {
                    z_max: PAPER_SOURCE_Z_MAX,
                    ..SmailNz::paper()
                },
                bins: TomographyConfig::default(),
            },
            concentration: Concentration::Model(ConcentrationModel::default()),
            overdensity: Overdensity::Wk03Mean,
            supersample: 1,
            reduced_shear: false,
            poisson_counts: false,
        }
    }

    /// Checks every option; errors name the option.
    pub fn validate(&self) -> Result<()> {
        self.grid.validate()?;
        self.cosmology.validate()?;
        if !(self.sigma_e.is_finite() && self.sigma_e > 0.0) {
            return Err(Error::param(
                "sigma_e",
                self.sigma_e,
                "must be finite and > 0",
            ));
        }
        if self.supersample == 0 || self.supersample > 64 {
            return Err(Error::param(
                "supersample",
                self.supersample,
                "must be in 1 … 64",
            ));
        }
        match &self.sources {
            Sources::Tomographic { bins, nz } => {
                if !(nz.z_max.is_finite() && (0.1..=10.0).contains(&nz.z_max)) {
                    return Err(Error::param(
                        "source_z_max",
                        nz.z_max,
                        "must be in 0.1 … 10 (true redshift)",
                    ));
                }
                if bins.n_bins == 0 {
                    return Err(Error::param("source_bins", bins.n_bins, "must be ≥ 1"));
                }
                if !(bins.n_gal_per_arcmin2.is_finite() && bins.n_gal_per_arcmin2 > 0.0) {
                    return Err(Error::param(
                        "galaxies_per_arcmin2",
                        bins.n_gal_per_arcmin2,
                        "must be finite and > 0",
                    ));
                }
                if !(bins.sigma_z0.is_finite() && bins.sigma_z0 > 0.0) {
                    return Err(Error::param(
                        "photo_z_sigma0",
                        bins.sigma_z0,
                        "must be finite and > 0",
                    ));
                }
            }
            Sources::SinglePlane {
                z_s,
                n_gal_per_arcmin2,
            } => {
                if !(z_s.is_finite() && *z_s > 0.0) {
                    return Err(Error::param("z_s", z_s, "must be finite and > 0"));
                }
                if !(n_gal_per_arcmin2.is_finite() && *n_gal_per_arcmin2 > 0.0) {
                    return Err(Error::param(
                        "galaxies_per_arcmin2",
                        n_gal_per_arcmin2,
                        "must be finite and > 0",
                    ));
                }
            }
        }
        Ok(())
    }
}
