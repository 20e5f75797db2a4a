//! A source redshift bin with its tabulated true-redshift distribution.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// One source (photo-z) bin: the photometric edges that define it, the tabulated, normalised
/// distribution of the true redshifts of its galaxies, and its surface density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RedshiftBin {
    /// Lower photo-z edge (may be −∞ for an open first bin).
    pub z_phot_lo: f64,
    /// Upper photo-z edge (may be +∞ for an open last bin).
    pub z_phot_hi: f64,
    /// True-redshift nodes, increasing (the table of `pdf`).
    pub z: Vec<f64>,
    /// p(z) at the nodes, normalised so that the trapezoid/Simpson integral over `z` is 1.
    pub pdf: Vec<f64>,
    /// Galaxies of this bin per arcmin².
    pub n_gal_per_arcmin2: f64,
}

impl RedshiftBin {
    /// All galaxies at one true redshift `z_s` (a Dirac, tabulated as a narrow triangle of
    /// width 2×10⁻⁶ around `z_s`): the single-source-plane case of tests and examples.
    pub fn single_plane(z_s: f64, n_gal_per_arcmin2: f64) -> Self {
        let h = 1e-6;
        RedshiftBin {
            z_phot_lo: z_s,
            z_phot_hi: z_s,
            z: vec![z_s - h, z_s, z_s + h],
            pdf: vec![0.0, 1.0 / h, 0.0],
            n_gal_per_arcmin2,
        }
    }

    /// Mean true redshift ∫ z p(z) dz (trapezoid rule on the table).
    pub fn mean_z(&self) -> f64 {
        let mut num = 0.0;
        let mut den = 0.0;
        for i in 1..self.z.len() {
            let dz = self.z[i] - self.z[i - 1];
            num += 0.5 * dz * (self.z[i] * self.pdf[i] + self.z[i - 1] * self.pdf[i - 1]);
            den += 0.5 * dz * (self.pdf[i] + self.pdf[i - 1]);
        }
        if den > 0.0 {
            num / den
        } else {
            f64::NAN
        }
    }

    /// Checks the table: equal lengths, ≥ 2 nodes, increasing finite z ≥ 0, finite p ≥ 0 with a
    /// positive integral, and a finite positive galaxy density.
    pub fn validate(&self, index: usize) -> Result<()> {
        let name = format!("bins[{index}]");
        if self.z.len() != self.pdf.len() || self.z.len() < 2 {
            return Err(Error::InvalidData(format!(
                "{name}: n(z) table needs ≥ 2 nodes and equal lengths (z: {}, pdf: {})",
                self.z.len(),
                self.pdf.len()
            )));
        }
        if self.z.iter().any(|z| !z.is_finite() || *z < 0.0)
            || self.z.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(Error::InvalidData(format!(
                "{name}: true-z nodes must be finite, ≥ 0 and strictly increasing"
            )));
        }
        if self.pdf.iter().any(|p| !p.is_finite() || *p < 0.0) || self.pdf.iter().all(|p| *p == 0.0)
        {
            return Err(Error::InvalidData(format!(
                "{name}: n(z) must be finite, ≥ 0 and not identically zero"
            )));
        }
        if !(self.n_gal_per_arcmin2.is_finite() && self.n_gal_per_arcmin2 > 0.0) {
            return Err(Error::param(
                &format!("{name}.n_gal_per_arcmin2"),
                self.n_gal_per_arcmin2,
                "must be finite and > 0",
            ));
        }
        Ok(())
    }
}
