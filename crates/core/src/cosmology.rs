//! Cosmological parameters (values only; the computations live in `wlmap-cosmo`).

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Flat (or curved, if `omega_m + omega_lambda ≠ 1`, though only flat models are supported by
/// `wlmap-cosmo`) ΛCDM / wCDM parameters. Radiation is neglected.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Cosmology {
    /// Matter density parameter Ω_m today.
    pub omega_m: f64,
    /// Dark-energy density parameter Ω_Λ today.
    pub omega_lambda: f64,
    /// Dimensionless Hubble parameter h = H0 / (100 km/s/Mpc); lengths are in h⁻¹ Mpc anyway.
    pub h: f64,
    /// Dark-energy equation of state w (constant).
    pub w: f64,
}

impl Default for Cosmology {
    fn default() -> Self {
        Self::paper()
    }
}

impl Cosmology {
    /// The cosmology of Leonard, Lanusse & Starck (2015): Ω_m = 0.264, Ω_Λ = 0.736, h = 0.71,
    /// w = −1.
    pub fn paper() -> Self {
        Cosmology {
            omega_m: 0.264,
            omega_lambda: 0.736,
            h: 0.71,
            w: -1.0,
        }
    }

    /// Checks that the parameters describe a flat model with positive densities.
    pub fn validate(&self) -> Result<()> {
        if !(self.omega_m.is_finite() && self.omega_m > 0.0 && self.omega_m <= 1.0) {
            return Err(Error::param(
                "cosmology.omega_m",
                self.omega_m,
                "must be in (0, 1]",
            ));
        }
        if !(self.omega_lambda.is_finite() && self.omega_lambda >= 0.0) {
            return Err(Error::param(
                "cosmology.omega_lambda",
                self.omega_lambda,
                "must be finite and ≥ 0",
            ));
        }
        if (self.omega_m + self.omega_lambda - 1.0).abs() > 1e-9 {
            return Err(Error::param(
                "cosmology.omega_lambda",
                self.omega_lambda,
                "only flat models are supported: omega_m + omega_lambda must be 1",
            ));
        }
        if !(self.h.is_finite() && self.h > 0.0) {
            return Err(Error::param("cosmology.h", self.h, "must be > 0"));
        }
        if !(self.w.is_finite() && self.w < 0.0) {
            return Err(Error::param("cosmology.w", self.w, "must be < 0"));
        }
        Ok(())
    }
}
