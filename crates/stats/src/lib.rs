//! # wlmap-stats
//!
//! The statistics of a detection study: Wilson intervals for detection rates, Poisson errors
//! for false-detection rates, the summaries of the per-field false-detection rates used by
//! Leonard, Lanusse & Starck (2015) (Gaussian fit, median, median absolute deviation),
//! mergeable integer histograms and ROC points.
//!
//! ```
//! let (lo, hi) = wlmap_stats::wilson_interval(45, 100, 1.959963984540054);
//! assert!(lo < 0.45 && 0.45 < hi);
//! assert_eq!(wlmap_stats::median(&[3.0, 1.0, 2.0]), Some(2.0));
//! ```

mod binomial;
mod histogram;
mod robust;
mod roc;

pub use binomial::{poisson_rate_error, wilson_interval, Z_95};
pub use histogram::Histogram;
pub use robust::{gaussian_fit, mad, mean, median, GaussianFit};
pub use roc::{roc_curve, RocPoint};
