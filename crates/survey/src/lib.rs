//! # wlmap-survey
//!
//! Real-survey analyses built on the other wlmap crates: catalogues are read and binned by
//! `wlmap-io`, methods and detectors come from the `wlmap-study` registry, figures from
//! `wlmap-plot`. This crate holds the science of the two worked examples of
//! `docs/real-data.md`; the `wlmap cosmos` and `wlmap glimpse-example` commands (and
//! `cargo xtask cosmos`) only parse arguments and call it.
//!
//! - **COSMOS X-ray cross-match** ([`run_cosmos`], [`CosmosConfig`]): the COSMOS HST shape
//!   catalogue binned on a TAN grid; KS + Gaussian, Wiener and MRLens mass maps; S/N maps from
//!   random-rotation noise realisations ([`significance_maps`]); the shear-sign test at the
//!   massive X-ray groups ([`mean_snr_at`]); peaks ([`sky_peaks`]) cross-matched with the
//!   X-ray groups ([`match_xray_groups`]). Writes `shear.fits`, `kappa_<method>.fits` (TAN
//!   WCS), `snr_<method>.png`, `peaks_<method>.csv`, `matches.csv`, `summary.md`.
//! - **GLIMPSE tomographic-catalogue example** ([`run_glimpse_example`],
//!   [`GlimpseExampleConfig`]): a catalogue with photo-z binned into equal-count bins and
//!   reconstructed in 3D with GLIMPSE, from noisy and from noiseless ellipticities.
//!
//! Every configuration is a serde struct with documented defaults and a `validate()`; every
//! error is a [`SurveyError`] naming the field, file or row; every output is written
//! atomically once all computations have succeeded, and the same configuration gives the same
//! files (seeded noise, `docs/conventions.md`).
//!
//! ```no_run
//! use wlmap_survey::{run_cosmos, CosmosConfig};
//!
//! let cfg = CosmosConfig {
//!     data_dir: "data/cosmos".into(),
//!     out_dir: "results/cosmos".into(),
//!     realisations: 20,
//!     ..CosmosConfig::default()
//! };
//! let report = run_cosmos(&cfg, &mut |line| eprintln!("{line}"))?;
//! println!("{}", report.summary_markdown);
//! # Ok::<(), wlmap_survey::SurveyError>(())
//! ```

mod cosmos;
mod cosmos_config;
mod error;
mod example_data;
mod glimpse_example;
mod method_setup;
pub mod sign_test;
pub mod significance;
mod sky_peaks;
#[cfg(test)]
mod synthetic;
mod xray_groups;
pub mod xray_matches;

pub use cosmos::{cosmos_catalog_config, run_cosmos, CosmosReport, MethodSummary};
pub use cosmos_config::{
    CosmosConfig, COSMOS_CATALOGUE, COSMOS_CATALOGUE_UNCOMPRESSED, XRAY_TABLE,
};
pub use error::{Result, SurveyError};
pub use example_data::{
    example_data_candidates, find_example_data, COSMOS_DATA_DIR, GLIMPSE_EXAMPLE_CATALOGUE,
};
pub use glimpse_example::{
    glimpse_catalog_config, run_glimpse_example, GlimpseExampleConfig, GlimpseExampleReport,
};
pub use method_setup::{build_detector, build_method};
pub use sign_test::{mean_snr_at, SignTestRow, SIGN_CASES};
pub use significance::{noise_seed, significance_maps, SignificanceMaps};
pub use sky_peaks::{peaks_csv, sky_peaks, snr_as_reconstruction, SkyPeak};
pub use xray_groups::{read_xray_groups, XrayGroup};
pub use xray_matches::{groups_inside, match_xray_groups, MethodPeaks, XrayMatches};
