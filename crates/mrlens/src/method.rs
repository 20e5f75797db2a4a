//! The MRLens reconstructor: validated parameters → plan per survey.

use crate::params::MrLensParams;
use crate::plan::MrLensPlan;
use crate::NAME;
use wlmap_core::{Dimensionality, Documented, ParamDoc, Plan, Reconstructor, Result, Survey};

/// MRLens (Starck, Pires & Réfrégier 2006) with validated parameters. Build with
/// [`MrLens::new`]; [`Reconstructor::plan`] binds it to a survey.
#[derive(Debug, Clone, PartialEq)]
pub struct MrLens {
    params: MrLensParams,
}

impl MrLens {
    /// Validates `params` (errors name the key and its range) and keeps them.
    pub fn new(params: MrLensParams) -> Result<Self> {
        params.validate()?;
        Ok(MrLens { params })
    }

    /// The parameters.
    pub fn params(&self) -> &MrLensParams {
        &self.params
    }

    /// The concrete plan for `survey` (its 2D projection): the same as
    /// [`Reconstructor::plan`] but typed, giving access to [`MrLensPlan::filter_kappa`] and
    /// the full [`crate::MrLensOutput`]. Errors naming `scales` unless
    /// `2^(scales−1) < min(nx, ny)`.
    pub fn plan_mrlens(&self, survey: &Survey) -> Result<MrLensPlan> {
        let survey = survey.projected();
        survey.validate()?;
        let z_hi = survey.bins[0].z.last().copied().unwrap_or(0.0);
        MrLensPlan::new(self.params.clone(), survey.grid, z_hi)
    }
}

impl Reconstructor for MrLens {
    fn name(&self) -> &str {
        NAME
    }

    fn dimensionality(&self) -> Dimensionality {
        Dimensionality::TwoD
    }

    fn parameters(&self) -> Vec<(String, String)> {
        self.params.to_pairs()
    }

    fn plan(&self, survey: &Survey) -> Result<Box<dyn Plan>> {
        Ok(Box::new(self.plan_mrlens(survey)?))
    }
}

impl Documented for MrLens {
    fn parameter_docs() -> Vec<ParamDoc> {
        MrLensParams::docs()
    }
}
