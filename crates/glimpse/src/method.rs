//! The GLIMPSE reconstructor: validated parameters and the registry interface.

use crate::{GlimpseParams, GlimpsePlan, NAME};
use wlmap_core::{Dimensionality, Documented, ParamDoc, Plan, Reconstructor, Result, Survey};

/// GLIMPSE 3D sparse mass mapping with validated parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Glimpse {
    params: GlimpseParams,
}

impl Glimpse {
    /// Validates `params` (errors name the key and its range).
    pub fn new(params: GlimpseParams) -> Result<Self> {
        params.validate()?;
        Ok(Glimpse { params })
    }

    /// The parameters.
    pub fn params(&self) -> &GlimpseParams {
        &self.params
    }

    /// The concrete plan (the trait's [`Reconstructor::plan`] boxes it).
    pub fn plan_glimpse(&self, survey: &Survey) -> Result<GlimpsePlan> {
        GlimpsePlan::new(&self.params, survey)
    }
}

impl Reconstructor for Glimpse {
    fn name(&self) -> &str {
        NAME
    }

    fn dimensionality(&self) -> Dimensionality {
        Dimensionality::ThreeD
    }

    fn parameters(&self) -> Vec<(String, String)> {
        self.params.pairs()
    }

    fn plan(&self, survey: &Survey) -> Result<Box<dyn Plan>> {
        Ok(Box::new(self.plan_glimpse(survey)?))
    }
}

impl Documented for Glimpse {
    fn parameter_docs() -> Vec<ParamDoc> {
        GlimpseParams::docs()
    }
}
