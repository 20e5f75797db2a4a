//! Concentration–mass relation (`docs/methods/simulation.md` §4).

use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// The project's non-linear mass M* in h⁻¹ M☉: δ_c(0)/σ(M*) = 1 for the z = 0 EH98 no-wiggle
/// spectrum with σ8 = 0.80, n_s = 0.96, Ω_b = 0.044 (`docs/methods/simulation.md` §4, a documented
/// constant).
pub const M_STAR_PAPER: f64 = 2_804_142_842_187.479_5;

/// Power-law concentration c(M, z) = c0/(1+z) · (M/M*)^{−β} (Coupon et al. 2012 form, as in
/// NICAEA's `halomodel.c`). Project values: c0 = 11, β = 0.13, M* = [`M_STAR_PAPER`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConcentrationModel {
    /// Normalisation c0 (> 0).
    pub c0: f64,
    /// Mass slope β (finite).
    pub beta: f64,
    /// Pivot (non-linear) mass M* in h⁻¹ M☉ (> 0).
    pub m_star: f64,
}

impl Default for ConcentrationModel {
    fn default() -> Self {
        ConcentrationModel {
            c0: 11.0,
            beta: 0.13,
            m_star: M_STAR_PAPER,
        }
    }
}

impl ConcentrationModel {
    /// Checks c0 > 0, β finite, M* > 0.
    pub fn validate(&self) -> Result<()> {
        if !(self.c0.is_finite() && self.c0 > 0.0) {
            return Err(Error::param(
                "concentration.c0",
                self.c0,
                "must be finite and > 0",
            ));
        }
        if !self.beta.is_finite() {
            return Err(Error::param(
                "concentration.beta",
                self.beta,
                "must be finite",
            ));
        }
        if !(self.m_star.is_finite() && self.m_star > 0.0) {
            return Err(Error::param(
                "concentration.m_star",
                self.m_star,
                "must be finite and > 0 (h^-1 Msun)",
            ));
        }
        Ok(())
    }

    /// c(M, z) = c0/(1+z) · (M/M*)^{−β}, M in h⁻¹ M☉.
    pub fn concentration(&self, mass: f64, z: f64) -> f64 {
        self.c0 / (1.0 + z) * (mass / self.m_star).powf(-self.beta)
    }
}

/// How a halo's concentration is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Concentration {
    /// From the mass–concentration relation (default).
    Model(ConcentrationModel),
    /// A fixed value (tests and the spec's reference cases use c = 4).
    Fixed(f64),
}

impl Default for Concentration {
    fn default() -> Self {
        Concentration::Model(ConcentrationModel::default())
    }
}

impl Concentration {
    /// The concentration of a halo of mass `mass` (h⁻¹ M☉) at redshift `z`; errors if the
    /// model is invalid or the result is not finite and positive.
    pub fn value(&self, mass: f64, z: f64) -> Result<f64> {
        let c = match self {
            Concentration::Model(m) => {
                m.validate()?;
                m.concentration(mass, z)
            }
            Concentration::Fixed(c) => *c,
        };
        if !(c.is_finite() && c > 0.0) {
            return Err(Error::param("concentration", c, "must be finite and > 0"));
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn concentrations_match_the_reference_table() {
        let r = wlmap_testdata::reference_json("simulation_values.json");
        let c = &r["concentration"];
        let model = ConcentrationModel::default();
        assert_eq!(model.m_star, c["Mstar_h-1Msun"].as_f64().unwrap());
        assert_eq!(model.c0, c["c0"].as_f64().unwrap());
        assert_eq!(model.beta, c["beta"].as_f64().unwrap());
        for row in c["rows"].as_array().unwrap() {
            let (m, z, want) = (
                row[0].as_f64().unwrap(),
                row[1].as_f64().unwrap(),
                row[2].as_f64().unwrap(),
            );
            // Closed formula: relative 1e-12 (spec test 4).
            let got = model.concentration(m, z);
            assert!(
                (got / want - 1.0).abs() < 1e-12,
                "M = {m:e}, z = {z}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn invalid_concentrations_are_rejected() {
        assert!(Concentration::Fixed(-1.0).value(1e14, 0.3).is_err());
        let bad = Concentration::Model(ConcentrationModel {
            m_star: 0.0,
            ..ConcentrationModel::default()
        });
        let e = bad.value(1e14, 0.3).unwrap_err();
        assert!(e.to_string().contains("concentration.m_star"));
        assert_eq!(Concentration::Fixed(4.0).value(1e14, 0.3).unwrap(), 4.0);
    }
}
