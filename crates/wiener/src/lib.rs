//! # wlmap-wiener
//!
//! Wiener filtering of the Kaiser–Squires convergence (`docs/methods/reconstruction-2d.md` §4): the
//! direct filter κ̂_W = P_s/(P_s + P_n) κ̂_KS for stationary noise and the iterative
//! proximal-gradient solution for masks and per-pixel noise (§4.5), with the signal spectrum P_s
//! estimated from the data (default), flat, read from a table, or computed from linear theory
//! (flat-sky Limber with the Eisenstein & Hu 1998 no-wiggle matter spectrum normalised to σ8). The
//! plan reports the exact noise σ of the filtered map, σ_W² = (σ²/N_pix) Σ_{k≠0} W(k)².
//!
//! The operators (FFT, `Complex` KS, |k| grid, annulus binning) come from `wlmap-fourier`;
//! distances and lensing efficiencies for the theory spectrum from `wlmap-cosmo`.
//!
//! ```
//! use ndarray::Array3;
//! use wlmap_core::{Cosmology, Grid, NoiseSigma, Reconstructor, RedshiftBin, ShearMaps, Survey};
//! use wlmap_wiener::{Wiener, WienerParams};
//! let survey = Survey::new(Grid::paper(), vec![RedshiftBin::single_plane(1.0, 30.0)], 0.25,
//!     Cosmology::paper()).unwrap();
//! let plan = Wiener::new(WienerParams::default()).unwrap().plan(&survey).unwrap();
//! let g1 = Array3::from_shape_fn((1, 64, 64), |(_, y, x)| 0.01 * ((x * y) % 5) as f64);
//! let data = ShearMaps::new(g1, Array3::zeros((1, 64, 64)),
//!     NoiseSigma::PerBin(vec![0.25 / 30f64.sqrt()])).unwrap();
//! let rec = plan.reconstruct(&data).unwrap();
//! assert_eq!(rec.map.shape(), &[1, 64, 64]);
//! // The estimated spectrum depends on the data: σ comes with each reconstruction.
//! assert!(plan.map_noise_sigma().is_none() && rec.noise_sigma.is_some());
//! ```

mod convergence_spectrum;
mod estimated_spectrum;
mod growth_factor;
mod iterative_wiener;
mod matter_power;
mod signal_prior;
mod spectrum_table;
mod wiener;
mod wiener_filter;
mod wiener_params;
mod wiener_plan;

pub use spectrum_table::SpectrumTable;
pub use wiener::Wiener;
pub use wiener_params::{
    DcPolicy, Interpolation, SpectrumSource, SpectrumUnits, WienerMode, WienerParams,
};
pub use wiener_plan::WienerPlan;

/// Registry name of the method.
pub const NAME: &str = "wiener";
