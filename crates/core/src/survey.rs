//! Everything static about a data set: grid, source bins, shape noise, cosmology.

use crate::{Cosmology, Error, Grid, RedshiftBin, Result};
use serde::{Deserialize, Serialize};

/// A survey: the grid, the source bins (one for 2D data, several for tomography), the
/// per-component shape-noise dispersion σ_e and the cosmology. Methods build their plans from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Survey {
    /// Pixel grid.
    pub grid: Grid,
    /// Source bins, in increasing photo-z order.
    pub bins: Vec<RedshiftBin>,
    /// Intrinsic ellipticity dispersion **per component**.
    pub sigma_e: f64,
    /// Cosmological parameters.
    pub cosmology: Cosmology,
}

impl Survey {
    /// A validated survey.
    pub fn new(
        grid: Grid,
        bins: Vec<RedshiftBin>,
        sigma_e: f64,
        cosmology: Cosmology,
    ) -> Result<Self> {
        let s = Survey {
            grid,
            bins,
            sigma_e,
            cosmology,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks grid, cosmology, σ_e > 0 and every bin.
    pub fn validate(&self) -> Result<()> {
        self.grid.validate()?;
        self.cosmology.validate()?;
        if !(self.sigma_e.is_finite() && self.sigma_e > 0.0) {
            return Err(Error::param(
                "sigma_e",
                self.sigma_e,
                "must be finite and > 0",
            ));
        }
        if self.bins.is_empty() {
            return Err(Error::InvalidData("survey has no source bins".into()));
        }
        for (i, b) in self.bins.iter().enumerate() {
            b.validate(i)?;
        }
        Ok(())
    }

    /// Number of source bins.
    pub fn n_bins(&self) -> usize {
        self.bins.len()
    }

    /// Expected galaxies of bin `b` per pixel.
    pub fn galaxies_per_pixel(&self, b: usize) -> f64 {
        self.bins[b].n_gal_per_arcmin2 * self.grid.pixel_area_arcmin2()
    }

    /// Per-component noise σ of one pixel of bin `b` with the expected count:
    /// σ_e / sqrt(N_b).
    pub fn pixel_noise_sigma(&self, b: usize) -> f64 {
        self.sigma_e / self.galaxies_per_pixel(b).sqrt()
    }

    /// The single-bin (2D) view of the same galaxies: one bin holding every galaxy, whose true-z
    /// distribution is the galaxy-weighted mean of the bins' distributions,
    /// p(z) = Σ_b n_b p_b(z) / Σ_b n_b. Bins tabulated on different z nodes are resampled
    /// (linear interpolation) onto the union of the nodes.
    pub fn projected(&self) -> Survey {
        if self.bins.len() == 1 {
            return self.clone();
        }
        let same_nodes = self.bins.iter().all(|b| b.z == self.bins[0].z);
        let z: Vec<f64> = if same_nodes {
            self.bins[0].z.clone()
        } else {
            let mut all: Vec<f64> = self.bins.iter().flat_map(|b| b.z.iter().copied()).collect();
            all.sort_by(|a, b| a.total_cmp(b));
            all.dedup();
            all
        };
        let n_total: f64 = self.bins.iter().map(|b| b.n_gal_per_arcmin2).sum();
        let mut pdf = vec![0.0; z.len()];
        for b in &self.bins {
            let wgt = b.n_gal_per_arcmin2 / n_total;
            if same_nodes {
                for (p, q) in pdf.iter_mut().zip(&b.pdf) {
                    *p += wgt * q;
                }
            } else {
                for (p, &zz) in pdf.iter_mut().zip(&z) {
                    *p += wgt * interp(&b.z, &b.pdf, zz);
                }
            }
        }
        let lo = self
            .bins
            .iter()
            .map(|b| b.z_phot_lo)
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .bins
            .iter()
            .map(|b| b.z_phot_hi)
            .fold(f64::NEG_INFINITY, f64::max);
        Survey {
            grid: self.grid,
            bins: vec![RedshiftBin {
                z_phot_lo: lo,
                z_phot_hi: hi,
                z,
                pdf,
                n_gal_per_arcmin2: n_total,
            }],
            sigma_e: self.sigma_e,
            cosmology: self.cosmology,
        }
    }
}

/// Linear interpolation in a table, 0 outside it.
fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x < xs[0] || x > xs[xs.len() - 1] {
        return 0.0;
    }
    let i = xs.partition_point(|&v| v <= x).clamp(1, xs.len() - 1);
    let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
    ys[i - 1] + t * (ys[i] - ys[i - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bin(z0: f64, n: f64) -> RedshiftBin {
        RedshiftBin {
            z_phot_lo: z0,
            z_phot_hi: z0 + 0.5,
            z: vec![0.0, 0.5, 1.0, 1.5, 2.0],
            pdf: if z0 < 0.5 {
                vec![0.0, 2.0, 0.0, 0.0, 0.0]
            } else {
                vec![0.0, 0.0, 0.0, 2.0, 0.0]
            },
            n_gal_per_arcmin2: n,
        }
    }

    #[test]
    fn projected_survey_is_the_galaxy_weighted_mixture() {
        let s = Survey::new(
            Grid::paper(),
            vec![bin(0.0, 10.0), bin(1.0, 30.0)],
            0.25,
            Cosmology::paper(),
        )
        .unwrap();
        let p = s.projected();
        assert_eq!(p.n_bins(), 1);
        assert_eq!(p.bins[0].n_gal_per_arcmin2, 40.0);
        assert!((p.bins[0].pdf[1] - 0.5).abs() < 1e-15);
        assert!((p.bins[0].pdf[3] - 1.5).abs() < 1e-15);
        // 2D noise per pixel = σ_e / sqrt(total galaxies per pixel)
        assert!((p.pixel_noise_sigma(0) - 0.25 / 40f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn invalid_sigma_e_is_rejected() {
        let e =
            Survey::new(Grid::paper(), vec![bin(0.0, 1.0)], -1.0, Cosmology::paper()).unwrap_err();
        assert!(e.to_string().contains("sigma_e"));
    }
}
