//! The two-phase method trait: build a plan once per survey, then reconstruct many realisations.

use crate::{ParamDoc, Reconstruction, Result, ShearMaps, Survey};

/// Whether a method works on the projected (2D) data or on the tomographic bins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimensionality {
    /// Uses `Survey::projected()` and `ShearMaps::projected()`; returns one κ plane.
    TwoD,
    /// Uses the tomographic bins; returns δ on lens planes.
    ThreeD,
}

/// A mass-mapping method with validated parameters. Constructing one checks the parameters
/// (a bad value is an error at configuration time); [`Reconstructor::plan`] then precomputes
/// everything that depends only on the survey.
pub trait Reconstructor: Send + Sync {
    /// Registry name (`"ks"`, `"wiener"`, `"mrlens"`, `"glimpse"`, …).
    fn name(&self) -> &str;

    /// 2D or 3D.
    fn dimensionality(&self) -> Dimensionality;

    /// The parameter values in force, as `(key, value)` pairs, for output headers and
    /// manifests.
    fn parameters(&self) -> Vec<(String, String)>;

    /// Precomputes FFT plans, operators, noise levels and thresholds for `survey`. 2D methods
    /// plan on `survey.projected()` whatever they are given.
    fn plan(&self, survey: &Survey) -> Result<Box<dyn Plan>>;
}

/// A method bound to a survey: cheap to call once per realisation, shareable across threads.
pub trait Plan: Send + Sync {
    /// Reconstructs one realisation. 2D plans accept tomographic data and project it
    /// (`ShearMaps::projected`); 1-bin data are used as they are.
    fn reconstruct(&self, data: &ShearMaps) -> Result<Reconstruction>;

    /// Per-plane pixel noise σ of the output map for pure-noise input, where the method knows it
    /// (linear filters know it analytically). Detectors threshold in units of this.
    fn map_noise_sigma(&self) -> Option<Vec<f64>> {
        None
    }
}

/// Documentation of a method's parameters, for `wlmap methods`.
pub trait Documented {
    /// One entry per parameter.
    fn parameter_docs() -> Vec<ParamDoc>;
}
