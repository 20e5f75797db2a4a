//! Cluster field specifications and the built-in paper fields.

use crate::paper_fields::PAPER_FIELDS;
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// One cluster field: a truncated-NFW halo of virial mass `mass_msun_h` (h⁻¹ M☉) at redshift
/// `z`, centred at pixel coordinates `position = (x, y)` (0-based pixel centres; the paper's
/// fields sit at (32, 32)). `id` seeds the noise (fields without an id use 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    /// Field id (the paper's 1 … 96, or a user id); part of every seed.
    #[serde(default)]
    pub id: u32,
    /// Virial mass in h⁻¹ M☉ (Δ_vir × mean density, WK03).
    pub mass_msun_h: f64,
    /// Halo redshift.
    pub z: f64,
    /// Halo centre in pixel coordinates (x, y).
    #[serde(default = "default_position")]
    pub position: (f64, f64),
}

fn default_position() -> (f64, f64) {
    (32.0, 32.0)
}

impl FieldSpec {
    /// A validated field: finite mass > 0, redshift in (0, 2), finite position.
    pub fn new(id: u32, mass_msun_h: f64, z: f64, position: (f64, f64)) -> Result<Self> {
        let f = FieldSpec {
            id,
            mass_msun_h,
            z,
            position,
        };
        f.validate()?;
        Ok(f)
    }

    /// Checks the ranges of [`FieldSpec::new`].
    pub fn validate(&self) -> Result<()> {
        if !(self.mass_msun_h.is_finite() && self.mass_msun_h > 0.0) {
            return Err(Error::param(
                "mass",
                self.mass_msun_h,
                "must be a finite, positive virial mass in h^-1 Msun",
            ));
        }
        if !(self.z.is_finite() && self.z > 0.0 && self.z < 2.0) {
            return Err(Error::param("redshift", self.z, "must be in (0, 2)"));
        }
        if !(self.position.0.is_finite() && self.position.1.is_finite()) {
            return Err(Error::param(
                "position",
                format!("({}, {})", self.position.0, self.position.1),
                "must be finite pixel coordinates",
            ));
        }
        Ok(())
    }

    /// Paper field `id` (1 … 96), centred at (32, 32).
    pub fn paper(id: u32) -> Result<Self> {
        PAPER_FIELDS
            .iter()
            .find(|(i, _, _)| *i == id)
            .map(|&(i, m, z)| FieldSpec {
                id: i,
                mass_msun_h: m,
                z,
                position: default_position(),
            })
            .ok_or_else(|| {
                Error::param(
                    "field",
                    id,
                    "unknown field id: the paper's fields are 1 … 96",
                )
            })
    }

    /// All 96 paper fields, in id order.
    pub fn paper_all() -> Vec<FieldSpec> {
        PAPER_FIELDS
            .iter()
            .map(|&(i, m, z)| FieldSpec {
                id: i,
                mass_msun_h: m,
                z,
                position: default_position(),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_fields_match_the_reference_csv() {
        let text = wlmap_testdata::reference_text("fields.csv");
        let rows: Vec<(u32, f64, f64)> = text
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let c: Vec<&str> = l.split(',').collect();
                (
                    c[0].parse().unwrap(),
                    c[1].parse().unwrap(),
                    c[2].parse().unwrap(),
                )
            })
            .collect();
        assert_eq!(rows.len(), 96);
        for (r, f) in rows.iter().zip(FieldSpec::paper_all()) {
            assert_eq!((r.0, r.1, r.2), (f.id, f.mass_msun_h, f.z));
        }
    }

    #[test]
    fn unknown_field_and_bad_ranges_are_errors() {
        assert!(FieldSpec::paper(97)
            .unwrap_err()
            .to_string()
            .contains("field"));
        assert!(FieldSpec::new(0, -1.0, 0.3, (32.0, 32.0)).is_err());
        assert!(FieldSpec::new(0, f64::NAN, 0.3, (32.0, 32.0)).is_err());
        assert!(FieldSpec::new(0, 1e14, 2.5, (32.0, 32.0))
            .unwrap_err()
            .to_string()
            .contains("redshift"));
        assert!(FieldSpec::new(0, 1e14, 0.0, (32.0, 32.0)).is_err());
    }
}
