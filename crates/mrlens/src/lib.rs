//! # wlmap-mrlens
//!
//! MRLens (Starck, Pires & Réfrégier 2006, astro-ph/0503373): multiscale-entropy filtering of
//! the Kaiser–Squires convergence map with a starlet multiresolution support, as specified in
//! `docs/methods/reconstruction-2d.md` §5 and used by Leonard, Lanusse & Starck (2015) with 6
//! scales and k-sigma supports at k = 3, 3.5 and 4.
//!
//! Pipeline per realisation ([`MrLensPlan`], spec §5.1):
//! 1. κ_n = unsmoothed KS E mode of the projected shear (`ks_nyquist` policy), σ its noise level
//!    (`noise_level`), W = gen-1 starlet of κ_n with `scales` bands (`border`);
//! 2. σ_b(x) = σ ν_b(x) (`noise_norms`);
//! 3. the support M_b (k-sigma or FDR) with isolated pixels removed;
//! 4. MEM filtering of every wavelet coefficient with the SNR-modulated rule ([`MrLensRule`]),
//!    α_b chosen per band by a 20-step bisection so that the residual has unit variance in
//!    noise units;
//! 5. 10 support-constrained iterations with `synthesis` and `residual_update`;
//! 6. output: one κ plane, the support union `[1][y][x]` and per scale `[1][band][y][x]`
//!    (wavelet bands), `noise_sigma` = σ of the input κ map, and diagnostics `noise_sigma`,
//!    `iterations`, `alpha_steps`, `alpha_converged`, `support_pixels`, `isolated_removed`,
//!    and per wavelet band `alpha_b{b}`, `s_b{b}`, `k_b{b}`, `sigma_b{b}`.
//!
//! **Masks and per-pixel noise** (see [`SIGMA_FLOOR_FRACTION`]): with
//! `NoiseSigma::PerPixel` data (σ = +∞ = masked), the masked shear is set to 0 and the band
//! noise σ_b(x) is the exact propagation of the per-pixel shear variance through KS and the
//! starlet, (H_b ⊛ σ²)(x), for the `periodic` border, and a control-variate Monte-Carlo
//! estimate (`noise_mc` draws, seed `noise_seed`; exact wherever a band does not reach the
//! border) for the others; floored at 10% of its maximum per band; the α search measures s_b
//! over the unmasked pixels. This general path needs `noise_level = "known"` (the per-pixel σ
//! of the data; the paper and clean presets' default); the compat preset's `map_std` refuses
//! masked data.
//!
//! `preset = "paper"` (default, `docs/methods/reconstruction-2d.md` §5.9), `"clean"` or
//! `"compat"` sets the nine switches of `docs/methods/reconstruction-2d.md` §5.8–§5.9; each of
//! them is also a key of its own that overrides the preset ([`MrLensParams`]).
//!
//! ```
//! use ndarray::Array3;
//! use wlmap_core::{Cosmology, Grid, NoiseSigma, Reconstructor, RedshiftBin, ShearMaps, Survey};
//! use wlmap_mrlens::{MrLens, MrLensParams};
//!
//! let survey = Survey::new(Grid::paper(), vec![RedshiftBin::single_plane(1.0, 30.0)], 0.25,
//!     Cosmology::paper()).unwrap();
//! let mrlens = MrLens::new(MrLensParams::paper_ksigma(4.0)).unwrap();
//! let plan = mrlens.plan(&survey).unwrap();
//! // A deterministic stand-in for noise (a real study draws Gaussian noise).
//! let g = |s: usize| Array3::from_shape_fn((1, 64, 64), |(_, y, x)| {
//!     0.05 * (((x * 7 + y * 13 + s) * 2654435761usize % 1000) as f64 / 500.0 - 1.0)
//! });
//! let data = ShearMaps::new(g(1), g(2), NoiseSigma::PerBin(vec![0.05 / 3f64.sqrt()])).unwrap();
//! let rec = plan.reconstruct(&data).unwrap();
//! assert_eq!(rec.map.shape(), &[1, 64, 64]);
//! assert_eq!(rec.support_per_scale.as_ref().unwrap().shape(), &[1, 5, 64, 64]);
//! assert!(rec.diagnostic("alpha_b0").is_some());
//! ```

mod alpha_search;
mod band_filter;
mod fdr;
mod isolated_pixels;
mod iterative_reconstruction;
mod masked_noise;
mod mem;
mod mem_table;
mod method;
mod params;
mod plan;
mod support;

pub use alpha_search::{ALPHA_BRACKET, ALPHA_MAX_STEPS, ALPHA_S_TOLERANCE};
pub use fdr::{
    equivalent_k, fdr_band_alpha, fdr_cut, two_sided_p_value, FdrCut, FdrRule, FDR_FALLBACK_K,
};
pub use isolated_pixels::remove_isolated_pixels;
pub use masked_noise::SIGMA_FLOOR_FRACTION;
pub use mem::{
    mem_filter, mem_shrink, noise_information_derivative, signal_information_derivative, MemSolver,
    MrLensRule, BISECTION_MAX_ITER, BISECTION_WIDTH, MIN_SNR_FRACTION, ROOT_FINDER_TOL,
};
pub use method::MrLens;
pub use params::{
    IsolatedCoefficients, MrLensParams, NoiseLevel, Preset, ResidualUpdate, Switches, Synthesis,
};
pub use plan::{MrLensOutput, MrLensPlan};
pub use support::{fdr_band_support, ksigma_band_support, Detection};
pub use wlmap_fourier::NyquistPolicy;
pub use wlmap_starlet::{Border, NoiseNorms};

/// Registry name of the method.
pub const NAME: &str = "mrlens";

#[cfg(test)]
mod tests;
