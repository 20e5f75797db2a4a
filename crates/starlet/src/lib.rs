//! # wlmap-starlet
//!
//! The isotropic undecimated B3-spline wavelet transform ("starlet", à trous) used by MRLens and
//! GLIMPSE: first and second generation, five border rules, the exact inverses, the true adjoint
//! of the analysis for every border, exact noise norms for the actual grid, and noise
//! estimators (`docs/methods/reconstruction-2d.md` §1; Starck, Fadili & Murtagh 2007).
//!
//! Conventions: maps are `[y][x]`; coefficients are `[N_s][y][x]` with bands `0 … J−1` (0
//! finest) followed by the coarse plane, **N_s counting the coarse plane** (the paper's
//! "6 scales" is `n_scales = 6`, J = 5 wavelet planes).
//!
//! Plan once, transform many: a [`Starlet`] holds only precomputed index tables and is
//! `Send + Sync`; each thread keeps a [`StarletWorkspace`], and the `*_into` methods then do not
//! allocate. Plain-named methods (`analysis`, `adjoint`, …) allocate their outputs for
//! convenience.
//!
//! ```
//! use wlmap_starlet::{Border, Generation, Starlet};
//! use ndarray::{Array2, Array3};
//! let t = Starlet::new(64, 64, 6, Border::Periodic, Generation::First).unwrap();
//! let image = Array2::from_shape_fn((64, 64), |(y, x)| ((x * y) % 7) as f64);
//! let mut ws = t.workspace();
//! let mut coeffs = Array3::zeros(t.coeff_shape()); // [6][64][64]
//! t.analysis_into(image.view(), coeffs.view_mut(), &mut ws).unwrap();
//! let back = t.synthesis_sum(coeffs.view()).unwrap(); // gen-1 exact inverse
//! assert!((&back - &image).iter().all(|d| d.abs() < 1e-12));
//! let nu = t.exact_noise_norms(); // σ of each band for unit white noise
//! assert!((nu.at(0, 0, 0) - 0.8907963103).abs() < 1e-10);
//! ```

mod atrous;
mod border;
mod generation;
mod noise_level;
mod noise_norms;
mod starlet;

pub use border::Border;
pub use generation::Generation;
pub use noise_level::{
    finest_band_norm, mad_sigma, median_residual_sigma, MAD_TO_SIGMA, MEDIAN_RESIDUAL_FACTOR,
};
pub use noise_norms::{
    coarse_norm_mean_removed, infinite_grid_noise_norms, BandNorms, NoiseNorms, SPARSE2D_GEN1_NORMS,
};
pub use starlet::{Starlet, StarletParams, StarletWorkspace};
