//! # wlmap-core
//!
//! The foundation of wlmap: the value types every other crate exchanges and the two-phase
//! [`Reconstructor`] → [`Plan`] trait that every mass-mapping method implements.
//!
//! Conventions (see `docs/conventions.md`):
//! - arrays are `[plane][y][x]` (row = y, x fastest in memory); pixel `(i, j)` has its centre at
//!   `(x, y) = (i, j)`, 0-based;
//! - angles are arcmin at interfaces ([`Grid::pixel_arcmin`]);
//! - shear follows γ1 = −γ_t cos 2φ, γ2 = −γ_t sin 2φ with φ from +x towards +y.
//!
//! ```
//! use wlmap_core::{Grid, Survey, Cosmology, RedshiftBin};
//! let grid = Grid::new(64, 64, 1.0).unwrap();
//! let bin = RedshiftBin::single_plane(1.0, 30.0);
//! let survey = Survey::new(grid, vec![bin], 0.25, Cosmology::paper()).unwrap();
//! assert!((survey.pixel_noise_sigma(0) - 0.25 / 30f64.sqrt()).abs() < 1e-15);
//! ```

mod cosmology;
mod error;
mod grid;
mod last_cache;
mod params;
mod reconstruction;
mod reconstructor;
mod redshift_bin;
mod seeds;
mod shear_maps;
mod survey;

pub use cosmology::Cosmology;
pub use error::{Error, Result};
pub use grid::Grid;
pub use last_cache::LastCache;
pub use params::ParamDoc;
pub use reconstruction::{Plane, Quantity, Reconstruction};
pub use reconstructor::{Dimensionality, Documented, Plan, Reconstructor};
pub use redshift_bin::RedshiftBin;
pub use seeds::{splitmix64, stream_seed, stream_seed_raw, Purpose};
pub use shear_maps::{NoiseSigma, ShearMaps, MAX_ABS_SHEAR, NOISE_SIGMA_RANGE};
pub use survey::Survey;

/// The shear sign convention used throughout, as recorded in output headers (`SHEARCNV`).
pub const SHEAR_CONVENTION: &str = "g1=-gt*cos2phi";

/// The code version recorded in every output (`CODEVER`).
pub const CODE_VERSION: &str = env!("CARGO_PKG_VERSION");
