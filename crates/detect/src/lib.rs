//! # wlmap-detect
//!
//! Cluster detection on reconstructed maps: ClumpFind (CLFIND) on 2D κ maps and 3D δ cubes
//! with CUPID-exact semantics (`docs/methods/clumpfind.md`), the study's detectors
//! (`docs/methods/study.md` §1.1, §2) behind the [`Detector`] trait, and the true/false
//! classification of detections (`docs/methods/study.md` §1.2).
//!
//! - [`clumpfind_2d`], [`clumpfind_3d`] with [`ClumpFindParams`] → [`ClumpResult`];
//!   [`ClumpFindParams::cupid`] is the CUPID-parity preset.
//! - Detectors: [`SupportClumps`] (`"support-clumps"`, MRLens; intermediate mask from
//!   [`support_mask`]), [`Clumps`] (`"clumps"`, GLIMPSE δ ≥ δ_min), [`SnrClumps`]
//!   (`"snr-clumps"`, k·σ baselines); [`DetectorSpec`] builds one from configuration.
//! - [`Classifier`]: true / false / discarded detections.
//!
//! ```
//! use ndarray::Array2;
//! use wlmap_detect::{clumpfind_2d, ClumpFindParams, Levels};
//! // One Gaussian blob of amplitude 10 and width 2 px centred on (12, 9).
//! let map = Array2::from_shape_fn((20, 24), |(y, x)| {
//!     let r2 = (x as f64 - 12.0).powi(2) + (y as f64 - 9.0).powi(2);
//!     10.0 * (-r2 / 8.0).exp()
//! });
//! let params = ClumpFindParams::new(Levels::Linear { tlow: 1.0, delta: 1.0 }, 5);
//! let result = clumpfind_2d(map.view(), None, &params).unwrap();
//! assert_eq!(result.clumps.len(), 1);
//! let c = &result.clumps[0];
//! assert_eq!(c.peak_pos, [12, 9, 0]);
//! assert!((c.centroid[0] - 12.0).abs() < 1e-12 && (c.centroid[1] - 9.0).abs() < 1e-12);
//! ```

mod classify;
mod clump;
mod clumpfind;
mod clumpfind_options;
mod clumpfind_params;
mod clumps_detector;
mod detector;
mod detector_spec;
mod levels;
mod neighbourhood;
mod snr_clumps;
mod structure_peaks;
mod support_clumps;
mod support_mask;

pub use classify::{Classified, Classifier, ClassifierParams, DetectionClass, TruthBox};
pub use clump::{Clump, ClumpResult};
pub use clumpfind::{clumpfind_2d, clumpfind_3d};
pub use clumpfind_options::ClumpFindOptions;
pub use clumpfind_params::{
    connectivity_axes, cupid_default_min_pix, CentroidWeight, ClumpFindParams, CupidChecks,
    TieBreak, Variant,
};
pub use clumps_detector::{Clumps, ClumpsParams};
pub use detector::{plane_redshift, Detection, Detector};
pub use detector_spec::DetectorSpec;
pub use levels::{Levels, MAX_LEVELS};
pub use snr_clumps::{SnrClumps, SnrClumpsParams};
pub use structure_peaks::structure_peaks;
pub use support_clumps::{SubPeaks, SupportClumps, SupportClumpsParams};
pub use support_mask::{support_mask, support_mask_with, KappaLim, SupportMask};
