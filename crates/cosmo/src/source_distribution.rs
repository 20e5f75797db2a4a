//! The source redshift distribution n(z) ∝ z^α exp[−(z/z0)^β] on [0, z_max].

use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

use crate::incomplete_gamma::lower_incomplete_gamma;
use crate::root_finding::brent;

/// Smail-type source distribution n(z) ∝ z^α exp[−(z/z0)^β], truncated to true redshifts
/// [0, z_max] and normalised there (`docs/methods/simulation.md` §7; NICAEA's "ludo" form).
///
/// Every integral is closed-form through the lower incomplete gamma function:
/// ∫₀^z t^α e^{−(t/z0)^β} dt = (z0^{α+1}/β) γ((α+1)/β, (z/z0)^β).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SmailNz {
    /// Scale redshift z0 (> 0).
    pub z0: f64,
    /// Power-law index α (> −1).
    pub alpha: f64,
    /// Exponential index β (> 0).
    pub beta: f64,
    /// Upper end of the true-redshift range (> 0): sources above it are not in the sample.
    pub z_max: f64,
}

impl Default for SmailNz {
    fn default() -> Self {
        Self::paper()
    }
}

impl SmailNz {
    /// The paper's distribution, z0 = 1/1.4, α = 2, β = 1.5, on the [0, 2] range of the reference
    /// tables (`docs/methods/simulation.md` §7). The study's simulation uses it untruncated
    /// (`wlmap_sim::PAPER_SOURCE_Z_MAX`).
    pub fn paper() -> Self {
        SmailNz {
            z0: 1.0 / 1.4,
            alpha: 2.0,
            beta: 1.5,
            z_max: 2.0,
        }
    }

    /// Checks z0 > 0, α > −1, β > 0 and 0 < z_max, all finite, and that the truncated
    /// distribution has a positive integral.
    pub fn validate(&self) -> Result<()> {
        if !(self.z0.is_finite() && self.z0 > 0.0) {
            return Err(Error::param("nz.z0", self.z0, "must be finite and > 0"));
        }
        if !(self.alpha.is_finite() && self.alpha > -1.0) {
            return Err(Error::param(
                "nz.alpha",
                self.alpha,
                "must be finite and > -1",
            ));
        }
        if !(self.beta.is_finite() && self.beta > 0.0) {
            return Err(Error::param("nz.beta", self.beta, "must be finite and > 0"));
        }
        if !(self.z_max.is_finite() && self.z_max > 0.0) {
            return Err(Error::param(
                "nz.z_max",
                self.z_max,
                "must be finite and > 0",
            ));
        }
        let norm = self.normalisation();
        if norm.is_nan() || norm <= 0.0 {
            return Err(Error::param(
                "nz.z_max",
                self.z_max,
                "gives a distribution with zero integral (z_max/z0 too small or too large)",
            ));
        }
        Ok(())
    }

    /// Unnormalised n(z) = z^α exp[−(z/z0)^β] (no truncation).
    pub fn unnormalised(&self, z: f64) -> f64 {
        if z <= 0.0 {
            return if z == 0.0 && self.alpha == 0.0 {
                1.0
            } else {
                0.0
            };
        }
        (self.alpha * z.ln() - (z / self.z0).powf(self.beta)).exp()
    }

    /// ∫₀^z t^α e^{−(t/z0)^β} dt (no truncation), closed form.
    fn partial_integral(&self, z: f64, extra_power: f64) -> f64 {
        if z <= 0.0 {
            return 0.0;
        }
        let s = (self.alpha + 1.0 + extra_power) / self.beta;
        self.z0.powf(self.alpha + 1.0 + extra_power) / self.beta
            * lower_incomplete_gamma(s, (z / self.z0).powf(self.beta))
    }

    /// N = ∫₀^{z_max} z^α e^{−(z/z0)^β} dz = (z0^{α+1}/β) γ((α+1)/β, (z_max/z0)^β).
    pub fn normalisation(&self) -> f64 {
        self.partial_integral(self.z_max, 0.0)
    }

    /// p(z) = n(z)/N on [0, z_max], 0 outside.
    pub fn pdf(&self, z: f64) -> f64 {
        if !(0.0..=self.z_max).contains(&z) {
            return 0.0;
        }
        self.unnormalised(z) / self.normalisation()
    }

    /// P(< z) = ∫₀^z p (0 below 0, 1 above z_max).
    pub fn cdf(&self, z: f64) -> f64 {
        if z >= self.z_max {
            return 1.0;
        }
        self.partial_integral(z, 0.0) / self.normalisation()
    }

    /// The quantile z with P(< z) = u, u ∈ [0, 1], by Brent's method to 10⁻¹³ in z.
    pub fn quantile(&self, u: f64) -> Result<f64> {
        if !(0.0..=1.0).contains(&u) {
            return Err(Error::param("quantile", u, "must be in [0, 1]"));
        }
        if u == 0.0 {
            return Ok(0.0);
        }
        if u == 1.0 {
            return Ok(self.z_max);
        }
        brent(|z| self.cdf(z) - u, 0.0, self.z_max, 1e-13)
    }

    /// Median of the truncated distribution (0.975483 for the paper's).
    pub fn median(&self) -> f64 {
        self.quantile(0.5).unwrap_or(f64::NAN)
    }

    /// Mean of the truncated distribution, z0 γ((α+2)/β, T)/γ((α+1)/β, T), T = (z_max/z0)^β.
    pub fn mean(&self) -> f64 {
        self.partial_integral(self.z_max, 1.0) / self.normalisation()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GaussLegendre;

    fn sources() -> serde_json::Value {
        wlmap_testdata::reference_json("simulation_values.json")["sources"].clone()
    }

    #[test]
    fn smail_normalisation_median_and_mean_match_the_reference() {
        let nz = SmailNz::paper();
        let r = sources();
        // Closed form (incomplete gamma, ~1e-15): spec tolerance 1e-10.
        let n = r["integral_0_2"].as_f64().unwrap();
        assert!((nz.normalisation() / n - 1.0).abs() < 1e-10);
        let full = SmailNz { z_max: 60.0, ..nz };
        let ninf = r["integral_0_inf"].as_f64().unwrap();
        assert!((full.normalisation() / ninf - 1.0).abs() < 1e-10);
        // Median by Brent to 1e-13; spec tolerance 1e-6.
        let med = r["median_0_2"].as_f64().unwrap();
        assert!((nz.median() - med).abs() < 1e-6);
        assert!((nz.mean() - r["mean_0_2"].as_f64().unwrap()).abs() < 1e-9);
    }

    #[test]
    fn smail_pdf_integrates_to_one_by_quadrature() {
        // Substituting z = u² makes z²e^{−(z/z0)^1.5} = u⁴e^{−u³/z0^1.5} analytic, so a
        // 48-point rule on 4 pieces is exact to rounding: relative 1e-13.
        let nz = SmailNz::paper();
        let gl = GaussLegendre::new(48);
        let root = nz.z_max.sqrt();
        let i = gl.integrate_composite(0.0, root, 4, |u| 2.0 * u * nz.pdf(u * u));
        assert!((i - 1.0).abs() < 1e-13, "∫p = {i}");
        let m = gl.integrate_composite(0.0, root, 4, |u| 2.0 * u * u * u * nz.pdf(u * u));
        assert!((m / nz.mean() - 1.0).abs() < 1e-13);
    }

    #[test]
    fn smail_validation_names_the_parameter() {
        let bad = SmailNz {
            z0: -1.0,
            ..SmailNz::paper()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("nz.z0"));
        assert!(SmailNz::paper().validate().is_ok());
    }
}
