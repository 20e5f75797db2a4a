//! Lens planes: a regular grid of redshift slabs (`docs/methods/glimpse.md` §2).

use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Plane, Result};

/// `n` slabs of equal width Δz = (z_max − z_min)/n: plane ℓ covers [z_min + ℓΔz, z_min + (ℓ+1)Δz).
/// Project default: 20 planes on [0, 2] (Δz = 0.1), which puts every study field redshift
/// (0.05, 0.15, …) at a plane centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LensPlanes {
    /// Lower edge of the first plane (≥ 0).
    pub z_min: f64,
    /// Upper edge of the last plane (> z_min).
    pub z_max: f64,
    /// Number of planes (≥ 1).
    pub n: usize,
}

impl Default for LensPlanes {
    fn default() -> Self {
        LensPlanes {
            z_min: 0.0,
            z_max: 2.0,
            n: 20,
        }
    }
}

impl LensPlanes {
    /// Checks n ≥ 1 and 0 ≤ z_min < z_max, finite.
    pub fn validate(&self) -> Result<()> {
        if self.n < 1 {
            return Err(Error::param("lens_planes.n", self.n, "must be ≥ 1"));
        }
        if !(self.z_min.is_finite() && self.z_min >= 0.0) {
            return Err(Error::param(
                "lens_planes.z_min",
                self.z_min,
                "must be finite and ≥ 0",
            ));
        }
        if !(self.z_max.is_finite() && self.z_max > self.z_min) {
            return Err(Error::param(
                "lens_planes.z_max",
                self.z_max,
                "must be finite and > lens_planes.z_min",
            ));
        }
        Ok(())
    }

    /// Slab width Δz.
    pub fn delta_z(&self) -> f64 {
        (self.z_max - self.z_min) / self.n as f64
    }

    /// The n + 1 edges z_min + (z_max − z_min) ℓ/n (computed so that e.g. 0.3 is exact).
    pub fn edges(&self) -> Vec<f64> {
        (0..=self.n).map(|l| self.edge(l)).collect()
    }

    fn edge(&self, l: usize) -> f64 {
        if l == self.n {
            self.z_max
        } else {
            self.z_min + (self.z_max - self.z_min) * l as f64 / self.n as f64
        }
    }

    /// Plane centres (z_ℓ⁻ + z_ℓ⁺)/2.
    pub fn centres(&self) -> Vec<f64> {
        (0..self.n)
            .map(|l| 0.5 * (self.edge(l) + self.edge(l + 1)))
            .collect()
    }

    /// The planes as [`Plane`] values (for a `Reconstruction`).
    pub fn planes(&self) -> Vec<Plane> {
        (0..self.n)
            .map(|l| Plane {
                z_lo: self.edge(l),
                z_hi: self.edge(l + 1),
            })
            .collect()
    }

    /// The plane containing z, floor((z − z_min)/Δz), checked against the edges so that a
    /// redshift equal to an edge belongs to the plane above it; `None` outside [z_min, z_max).
    pub fn plane_of(&self, z: f64) -> Option<usize> {
        if !(z >= self.z_min && z < self.z_max) {
            return None;
        }
        let guess = ((z - self.z_min) * self.n as f64 / (self.z_max - self.z_min)).floor();
        let mut l = (guess.max(0.0) as usize).min(self.n - 1);
        while l > 0 && z < self.edge(l) {
            l -= 1;
        }
        while l + 1 < self.n && z >= self.edge(l + 1) {
            l += 1;
        }
        Some(l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_planes_have_exact_edges_and_contain_the_field_redshifts() {
        let p = LensPlanes::default();
        let e = p.edges();
        assert_eq!(e.len(), 21);
        assert_eq!(e[3], 0.3);
        assert_eq!(e[20], 2.0);
        assert_eq!(p.plane_of(0.35), Some(3));
        assert_eq!(p.plane_of(0.3), Some(3));
        assert_eq!(p.plane_of(0.05), Some(0));
        assert_eq!(p.plane_of(1.9999), Some(19));
        assert_eq!(p.plane_of(2.0), None);
        assert_eq!(p.plane_of(-0.1), None);
        for (l, z) in p.centres().iter().enumerate() {
            assert_eq!(p.plane_of(*z), Some(l));
        }
        for (l, edge) in e.iter().enumerate().take(20) {
            assert_eq!(p.plane_of(*edge), Some(l), "edge {l}");
        }
    }

    #[test]
    fn invalid_planes_are_rejected_with_the_parameter_name() {
        let p = LensPlanes {
            n: 0,
            ..LensPlanes::default()
        };
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("lens_planes.n"));
        let p = LensPlanes {
            z_max: 0.0,
            ..LensPlanes::default()
        };
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("lens_planes.z_max"));
    }
}
