//! # wlmap-glimpse
//!
//! GLIMPSE 3D sparse mass mapping (Leonard, Lanusse & Starck 2014, 2015): the density contrast
//! δ on lens planes (default 20 over 0 < z < 2) from shear in tomographic bins, with the
//! binned linear lensing model γ_i = P(Σ_ℓ Q_iℓ δ_ℓ) + n_i (`docs/methods/glimpse.md` §1–§5) and a
//! starlet-per-plane × Dirac-in-z dictionary.
//!
//! Following `docs/methods/glimpse.md` §14 (which supersedes the plain FISTA scheme of §8–§9), the
//! paper's kσ is a **significance test**, not an ℓ1 weight:
//! 1. the starlet coefficients of the gradient step (the residual R†W(γ − Rδ)) are tested
//!    against k σ_{j,ℓ} per band and plane (σ analytic for homogeneous noise, Monte-Carlo
//!    otherwise), the coarse band excluded; significant coefficients accumulate into the
//!    multiresolution support;
//! 2. each significant coefficient of band j contributes one non-negative B-spline atom of
//!    width ~2^j ([`AtomDictionary`]); the amplitudes are fitted to the data on the support by
//!    exact non-negative least squares ([`ActiveSet`], Lawson–Hanson with a rank-revealing
//!    incremental Cholesky — no shrinkage, positivity exact, the line of sight factorised);
//! 3. the residual is re-tested until no new coefficient is significant.
//!
//! δ is therefore ≥ 0 exactly and exactly 0.0 outside the footprints of the support's atoms.
//! On periodic, unmasked grids the data term is the per-pixel line-of-sight matrix
//! M = QᵀS⁻¹Q (§5, [`normal_apply_fast`]); masks and per-pixel noise use the FFT operator
//! ([`FftOperator`]) with exact per-pixel noise levels ([`analytic_levels_per_pixel`]) or
//! Monte-Carlo ones; next to masked pixels the test is raised to equal risk
//! ([`equal_risk_factors`], `mask_thresholds`), so that a mask does not make the map worse
//! where the data are.
//!
//! ```
//! use wlmap_core::{Cosmology, Grid, NoiseSigma, Plan, Reconstructor, ShearMaps, Survey};
//! use wlmap_cosmo::{equal_count_bins, SmailNz, TomographyConfig};
//! use wlmap_glimpse::{Glimpse, GlimpseParams};
//! use ndarray::Array3;
//!
//! let bins = equal_count_bins(&SmailNz::paper(), &TomographyConfig::default()).unwrap();
//! let survey = Survey::new(Grid::new(32, 32, 1.0).unwrap(), bins, 0.25, Cosmology::paper()).unwrap();
//! let glimpse = Glimpse::new(GlimpseParams { scales: 5, ..Default::default() }).unwrap();
//! let plan = glimpse.plan(&survey).unwrap();
//! let zero = Array3::zeros((30, 32, 32));
//! let data = ShearMaps::new(zero.clone(), zero, NoiseSigma::PerBin(vec![0.25; 30])).unwrap();
//! let rec = plan.reconstruct(&data).unwrap();
//! assert_eq!(rec.map.shape(), &[20, 32, 32]);
//! assert!(rec.map.iter().all(|&d| d == 0.0)); // nothing significant: exactly zero
//! ```

mod active_set;
mod atoms;
mod fast_gradient;
mod fft_operator;
mod gram;
mod line_of_sight;
mod mask_risk;
mod method;
mod noise_levels;
mod params;
mod plan;
mod power_iteration;
mod projected_gradient;
mod seeds;
mod support_fit;
mod symmetric_eigen;

pub use active_set::{ActiveSet, FitReport};
pub use atoms::{scaling_kernel_1d, Atom, AtomDictionary};
pub use fast_gradient::{data_term_fast, gradient_fast, normal_apply_fast};
pub use fft_operator::{complex_shear, FftOperator, OperatorWorkspace, Weights};
pub use gram::{FastGram, FftGram, GramColumns};
pub use line_of_sight::LineOfSight;
pub use mask_risk::{
    equal_risk_factors, equal_risk_k, filled_weights, tail_risk, EqualRisk, K_MAX,
};
pub use method::Glimpse;
pub use noise_levels::{
    analytic_levels, analytic_levels_per_pixel, draw_noise, monte_carlo_levels,
    weighted_filter_energy, MonteCarloLevels, NoiseLevels,
};
pub use params::{
    AtomLattice, Completion, FitSelection, GlimpseParams, MaskThresholds, Operator, Preconditioner,
    Solver, Thresholds,
};
pub use plan::GlimpsePlan;
pub use power_iteration::{power_iteration, PowerIteration};
pub use projected_gradient::{projected_gradient, PgReport};
pub use seeds::{splitmix64, stream_seed, PURPOSE_MC_THRESHOLDS, PURPOSE_POWER_ITERATION};
pub use support_fit::{synthesise, DataTerm, FitOutcome, SupportFit};
pub use symmetric_eigen::symmetric_eigen;

/// Registry name.
pub const NAME: &str = "glimpse";
