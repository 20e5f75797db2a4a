//! # wlmap-cosmo
//!
//! The cosmology layer of wlmap: background distances and the critical surface density of a
//! flat ΛCDM/wCDM model without radiation, the source redshift distribution, equal-count
//! tomographic photo-z bins, bin-averaged lensing efficiencies ⟨Σ_cr⁻¹⟩, and the GLIMPSE
//! lens-plane efficiency matrix Q. Everything is in h-units (h⁻¹ Mpc, h⁻¹ M☉, h M☉ Mpc⁻²);
//! see `docs/methods/simulation.md` §2, §7, §8 and `docs/methods/glimpse.md` §2–§3 of the project
//! specs.
//!
//! Tables that depend only on the cosmology or the survey ([`Distances`], the bins,
//! [`SourceBinEfficiency`], Q) are built once and are cheap to evaluate.
//!
//! ```
//! use wlmap_core::Cosmology;
//! use wlmap_cosmo::{equal_count_bins, mean_sigma_crit_inv, Distances, SmailNz, TomographyConfig};
//!
//! let dist = Distances::new(&Cosmology::paper()).unwrap();
//! let sigma_cr = dist.sigma_crit(0.35, 1.0);
//! assert!((sigma_cr / 3.9223365042e15 - 1.0).abs() < 1e-9);
//!
//! let bins = equal_count_bins(&SmailNz::paper(), &TomographyConfig::default()).unwrap();
//! assert_eq!(bins.len(), 30);
//! let eff = mean_sigma_crit_inv(&dist, &bins[15], 0.35);
//! assert!((eff / 2.53294e-16 - 1.0).abs() < 1e-5);
//! ```

mod constants;
mod distances;
mod gauss_legendre;
mod incomplete_gamma;
mod lens_planes;
mod lensing_efficiency;
mod root_finding;
mod source_distribution;
mod source_efficiency;
mod table_quadrature;
mod tomography;

pub use constants::{C2_OVER_4PIG, HUBBLE_DISTANCE, RHO_CRIT0};
pub use distances::Distances;
pub use gauss_legendre::GaussLegendre;
pub use lens_planes::LensPlanes;
pub use lensing_efficiency::{efficiency_matrix, lensing_kernel};
pub use root_finding::brent;
pub use source_distribution::SmailNz;
pub use source_efficiency::{
    mean_dls_over_ds, mean_sigma_crit_inv, mean_true_z, pdf_integral, SourceBinEfficiency,
};
pub use tomography::{
    equal_count_bins, photo_z_cdf, photo_z_edges, PhotoZCdf, PhotoZModel, TomographyConfig,
};
