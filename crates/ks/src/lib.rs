//! # wlmap-ks
//!
//! The Kaiser–Squires + Gaussian baseline mass map (`docs/methods/reconstruction-2d.md` §2–§3):
//! invert the projected shear with Kaiser–Squires (`Complex` or `ZeroP2` Nyquist policy, optional
//! zero padding), smooth κ_E and κ_B with a truncated Gaussian (σ in arcmin, periodic or symmetric
//! border), and report the exact pixel noise σ of the smoothed map so that detectors can
//! threshold in units of it. The operators are those of `wlmap-fourier`; this crate only binds
//! them to a survey ([`KsGaussian`] → [`KsGaussianPlan`]) and derives the noise level
//! ([`smoothed_noise_factor`]).
//!
//! Noise: for white shear noise σ per component, the unitary KS E-mode map is white with
//! variance σ²(1 − 1/N_pix) (the k = 0 mode is removed), and the periodic smoothing gives
//! σ_map² = σ² (Σ_x g(x)² − 1/N_pix), g the (folded) 2D kernel.
//!
//! ```
//! use ndarray::Array3;
//! use wlmap_core::{Cosmology, Grid, NoiseSigma, Reconstructor, RedshiftBin, ShearMaps, Survey};
//! use wlmap_ks::{KsGaussian, KsParams};
//! let survey = Survey::new(Grid::paper(), vec![RedshiftBin::single_plane(1.0, 30.0)], 0.25,
//!     Cosmology::paper()).unwrap();
//! let method = KsGaussian::new(KsParams { smoothing_arcmin: Some(1.5), ..KsParams::default() })
//!     .unwrap();
//! let plan = method.plan(&survey).unwrap();
//! let g1 = Array3::from_shape_fn((1, 64, 64), |(_, y, x)| 0.01 * ((x + y) % 3) as f64);
//! let data = ShearMaps::new(g1, Array3::zeros((1, 64, 64)),
//!     NoiseSigma::PerBin(vec![0.25 / 30f64.sqrt()])).unwrap();
//! let rec = plan.reconstruct(&data).unwrap();
//! assert_eq!(rec.map.shape(), &[1, 64, 64]);
//! assert_eq!(rec.noise_sigma, plan.map_noise_sigma());
//! ```

mod ks_gaussian;
mod ks_gaussian_plan;
mod ks_params;
mod smoothed_noise;

pub use ks_gaussian::KsGaussian;
pub use ks_gaussian_plan::KsGaussianPlan;
pub use ks_params::{KsParams, DEFAULT_SMOOTHING_ARCMIN};
pub use smoothed_noise::smoothed_noise_factor;
pub use wlmap_fourier::{NyquistPolicy, PadPlacement, SmoothBorder};

/// Registry name of the method.
pub const NAME: &str = "ks";
