//! The output of a reconstruction.

use ndarray::{Array3, Array4};

/// What a reconstructed map represents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Convergence κ (2D methods; dimensionless).
    Convergence,
    /// Slab-averaged density contrast δ on lens planes (3D methods; dimensionless).
    DensityContrast,
}

impl Quantity {
    /// The FITS `QUANTITY`/`BUNIT` keyword value.
    pub fn keyword(&self) -> &'static str {
        match self {
            Quantity::Convergence => "KAPPA",
            Quantity::DensityContrast => "DELTA",
        }
    }
}

/// A plane of a reconstruction: its redshift range. 2D maps have one plane spanning the sources
/// (`z_lo = 0`, `z_hi` = the top of the source distribution).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Lower redshift edge.
    pub z_lo: f64,
    /// Upper redshift edge.
    pub z_hi: f64,
}

impl Plane {
    /// Centre of the redshift range.
    pub fn z_mid(&self) -> f64 {
        0.5 * (self.z_lo + self.z_hi)
    }
}

/// A reconstructed map with everything a detector or a file writer needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Reconstruction {
    /// κ or δ.
    pub quantity: Quantity,
    /// One entry per plane of `map`.
    pub planes: Vec<Plane>,
    /// The map, `[plane][y][x]`.
    pub map: Array3<f64>,
    /// B-mode map where the method yields one, `[plane][y][x]`.
    pub kappa_b: Option<Array3<f64>>,
    /// Multiresolution support, union over scales, `[plane][y][x]` (what a detector uses).
    pub support: Option<Array3<bool>>,
    /// Support per scale, `[plane][scale][y][x]`.
    pub support_per_scale: Option<Array4<bool>>,
    /// Per-plane noise σ of the map (pixel standard deviation of pure-noise input), where known.
    pub noise_sigma: Option<Vec<f64>>,
    /// Named diagnostics (iterations, residuals, α per band, …), in a stable order.
    pub diagnostics: Vec<(String, f64)>,
}

impl Reconstruction {
    /// A reconstruction with only a map: no support, B mode, noise or diagnostics.
    pub fn new(quantity: Quantity, planes: Vec<Plane>, map: Array3<f64>) -> Self {
        Reconstruction {
            quantity,
            planes,
            map,
            kappa_b: None,
            support: None,
            support_per_scale: None,
            noise_sigma: None,
            diagnostics: Vec::new(),
        }
    }

    /// Number of planes.
    pub fn n_planes(&self) -> usize {
        self.map.shape()[0]
    }

    /// Looks up a diagnostic by name.
    pub fn diagnostic(&self, name: &str) -> Option<f64> {
        self.diagnostics
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| *v)
    }
}
