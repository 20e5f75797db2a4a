//! # wlmap-sim
//!
//! Simulated cluster fields for the detection study of Leonard, Lanusse & Starck (2015):
//! a Takada & Jain (2003) truncated-NFW halo in 30 equal-count photo-z bins on a 64 × 64 grid of
//! 1′ pixels, plus Gaussian shape noise (σ_e = 0.25 per component) drawn from `rand_pcg` streams
//! seeded by (master seed, field id, realisation, purpose). The 2D data of a realisation are the
//! galaxy-weighted projection (`ShearMaps::projected`) of the same galaxies and noise.
//!
//! ```no_run
//! use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};
//! let sim = FieldSimulator::new(&SimConfig::paper(), &FieldSpec::paper(51).unwrap()).unwrap();
//! let tomo = sim.realisation(20150101, 0);   // 30 bins
//! let two_d = tomo.projected();              // 1 bin, σ = 0.25/√30 per pixel
//! assert_eq!(two_d.n_bins(), 1);
//! ```

mod config;
mod field;
mod paper_fields;
mod simulator;

pub use config::{SimConfig, Sources, SurveyOptions, PAPER_SOURCE_Z_MAX};
pub use field::FieldSpec;
pub use paper_fields::PAPER_FIELDS;
pub use simulator::{fixed_concentration, FieldSimulator};
pub use wlmap_core::{splitmix64, stream_seed, Purpose};
