//! One realisation of binned shear data.

use crate::{Error, Result};
use ndarray::{Array2, Array3, Axis};

/// Per-component noise standard deviation of the shear data.
#[derive(Debug, Clone, PartialEq)]
pub enum NoiseSigma {
    /// One σ per bin, the same at every pixel.
    PerBin(Vec<f64>),
    /// σ per bin and pixel, `[bin][y][x]`; `f64::INFINITY` marks a pixel without galaxies
    /// (masked: weight 0).
    PerPixel(Array3<f64>),
}

/// Binned shear of one realisation: `gamma1`, `gamma2` are `[bin][y][x]`; `noise` gives the
/// per-component σ of each value. Sign convention: γ1 = −γ_t cos 2φ, γ2 = −γ_t sin 2φ.
#[derive(Debug, Clone, PartialEq)]
pub struct ShearMaps {
    /// First shear component, `[bin][y][x]`.
    pub gamma1: Array3<f64>,
    /// Second shear component, `[bin][y][x]`.
    pub gamma2: Array3<f64>,
    /// Noise σ per component.
    pub noise: NoiseSigma,
}

impl ShearMaps {
    /// Validated data: equal shapes, finite shear where the noise is finite, σ > 0.
    pub fn new(gamma1: Array3<f64>, gamma2: Array3<f64>, noise: NoiseSigma) -> Result<Self> {
        let m = ShearMaps {
            gamma1,
            gamma2,
            noise,
        };
        m.validate()?;
        Ok(m)
    }

    /// Number of bins.
    pub fn n_bins(&self) -> usize {
        self.gamma1.shape()[0]
    }

    /// `(ny, nx)`.
    pub fn shape2(&self) -> (usize, usize) {
        (self.gamma1.shape()[1], self.gamma1.shape()[2])
    }

    /// σ of bin `b` at pixel `(y, x)`.
    pub fn sigma(&self, b: usize, y: usize, x: usize) -> f64 {
        match &self.noise {
            NoiseSigma::PerBin(s) => s[b],
            NoiseSigma::PerPixel(a) => a[[b, y, x]],
        }
    }

    /// The per-bin σ if the noise is homogeneous in each bin.
    pub fn homogeneous_sigma(&self) -> Option<&[f64]> {
        match &self.noise {
            NoiseSigma::PerBin(s) => Some(s),
            NoiseSigma::PerPixel(_) => None,
        }
    }

    /// Checks shapes, that σ > 0 (∞ allowed for masked pixels) and that the shear is finite
    /// wherever σ is finite.
    pub fn validate(&self) -> Result<()> {
        if self.gamma1.shape() != self.gamma2.shape() {
            return Err(Error::Shape(format!(
                "GAMMA1 has shape {:?} but GAMMA2 has {:?}",
                self.gamma1.shape(),
                self.gamma2.shape()
            )));
        }
        let nb = self.n_bins();
        if nb == 0 {
            return Err(Error::Shape("shear data have no bins".into()));
        }
        match &self.noise {
            NoiseSigma::PerBin(s) => {
                if s.len() != nb {
                    return Err(Error::Shape(format!(
                        "NOISE has {} values for {} bins",
                        s.len(),
                        nb
                    )));
                }
                if let Some((b, v)) = s
                    .iter()
                    .enumerate()
                    .find(|(_, v)| !(v.is_finite() && **v > 0.0))
                {
                    return Err(Error::InvalidData(format!(
                        "noise sigma of bin {b} is {v}; it must be finite and > 0"
                    )));
                }
            }
            NoiseSigma::PerPixel(a) => {
                if a.shape() != self.gamma1.shape() {
                    return Err(Error::Shape(format!(
                        "per-pixel NOISE has shape {:?} but the shear has {:?}",
                        a.shape(),
                        self.gamma1.shape()
                    )));
                }
                if let Some(v) = a.iter().find(|v| v.is_nan() || **v <= 0.0) {
                    return Err(Error::InvalidData(format!(
                        "per-pixel noise sigma {v} found; it must be > 0 (inf = masked)"
                    )));
                }
            }
        }
        let (_, ny, nx) = self.gamma1.dim();
        let npix = ny * nx;
        // Contiguous fast path (the common case); ndarray's iteration order is [b][y][x] either way.
        let g1 = self.gamma1.as_slice();
        let g2 = self.gamma2.as_slice();
        let sig_pp = match &self.noise {
            NoiseSigma::PerPixel(a) => a.as_slice(),
            NoiseSigma::PerBin(_) => None,
        };
        if let (Some(g1), Some(g2)) = (g1, g2) {
            for (i, (a, b)) in g1.iter().zip(g2).enumerate() {
                if !(a.is_finite() && b.is_finite()) {
                    let (bin, y, x) = (i / npix, (i % npix) / nx, i % nx);
                    let finite_sigma = match sig_pp {
                        Some(s) => s[i].is_finite(),
                        None => self.sigma(bin, y, x).is_finite(),
                    };
                    if finite_sigma {
                        return Err(Error::InvalidData(format!(
                            "non-finite shear ({a}, {b}) in bin {bin} at pixel (x={x}, y={y})"
                        )));
                    }
                }
            }
        } else {
            for (((b, y, x), g1), g2) in self.gamma1.indexed_iter().zip(self.gamma2.iter()) {
                let g1 = *g1;
                if !(g1.is_finite() && g2.is_finite()) && self.sigma(b, y, x).is_finite() {
                    return Err(Error::InvalidData(format!(
                        "non-finite shear ({g1}, {g2}) in bin {b} at pixel (x={x}, y={y})"
                    )));
                }
            }
        }
        Ok(())
    }

    /// The 2D data: inverse-variance (= galaxy-count, for a common σ_e) weighted mean over bins,
    /// γ_2D = Σ_b w_b γ_b / Σ_b w_b with w_b = σ_b⁻², and σ_2D = (Σ_b w_b)^(−1/2). Masked values
    /// (σ = ∞) get weight 0; a pixel masked in every bin stays masked (γ = 0, σ = ∞).
    pub fn projected(&self) -> ShearMaps {
        if self.n_bins() == 1 {
            return self.clone();
        }
        let (ny, nx) = self.shape2();
        match &self.noise {
            NoiseSigma::PerBin(s) => {
                let w: Vec<f64> = s.iter().map(|v| 1.0 / (v * v)).collect();
                let wsum: f64 = w.iter().sum();
                let mut g1 = Array2::<f64>::zeros((ny, nx));
                let mut g2 = Array2::<f64>::zeros((ny, nx));
                let equal = w.iter().all(|v| *v == w[0]);
                for (b, wb) in w.iter().enumerate() {
                    let f = if equal { 1.0 } else { *wb };
                    g1.scaled_add(f, &self.gamma1.index_axis(Axis(0), b));
                    g2.scaled_add(f, &self.gamma2.index_axis(Axis(0), b));
                }
                let norm = if equal { self.n_bins() as f64 } else { wsum };
                g1.mapv_inplace(|v| v / norm);
                g2.mapv_inplace(|v| v / norm);
                ShearMaps {
                    gamma1: g1.insert_axis(Axis(0)),
                    gamma2: g2.insert_axis(Axis(0)),
                    noise: NoiseSigma::PerBin(vec![1.0 / wsum.sqrt()]),
                }
            }
            NoiseSigma::PerPixel(sig) => {
                let mut g1 = Array3::<f64>::zeros((1, ny, nx));
                let mut g2 = Array3::<f64>::zeros((1, ny, nx));
                let mut sp = Array3::<f64>::from_elem((1, ny, nx), f64::INFINITY);
                for y in 0..ny {
                    for x in 0..nx {
                        let mut ws = 0.0;
                        let mut a1 = 0.0;
                        let mut a2 = 0.0;
                        for b in 0..self.n_bins() {
                            let s = sig[[b, y, x]];
                            if s.is_finite() {
                                let w = 1.0 / (s * s);
                                ws += w;
                                a1 += w * self.gamma1[[b, y, x]];
                                a2 += w * self.gamma2[[b, y, x]];
                            }
                        }
                        if ws > 0.0 {
                            g1[[0, y, x]] = a1 / ws;
                            g2[[0, y, x]] = a2 / ws;
                            sp[[0, y, x]] = 1.0 / ws.sqrt();
                        }
                    }
                }
                ShearMaps {
                    gamma1: g1,
                    gamma2: g2,
                    noise: NoiseSigma::PerPixel(sp),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array3;

    #[test]
    fn projection_with_equal_noise_is_the_plain_mean() {
        let g1 = Array3::from_shape_fn((3, 2, 2), |(b, y, x)| (b * 7 + y * 3 + x) as f64 * 0.01);
        let g2 = g1.mapv(|v| -v);
        let m = ShearMaps::new(g1.clone(), g2, NoiseSigma::PerBin(vec![0.25; 3])).unwrap();
        let p = m.projected();
        let mean = g1.mean_axis(Axis(0)).unwrap();
        for ((y, x), v) in mean.indexed_iter() {
            assert!((p.gamma1[[0, y, x]] - v).abs() <= 1e-15 * v.abs().max(1e-300));
        }
        assert_eq!(p.homogeneous_sigma().unwrap(), &[0.25 / 3f64.sqrt()]);
    }

    #[test]
    fn nan_shear_is_rejected_with_its_position() {
        let mut g1 = Array3::zeros((1, 2, 3));
        g1[[0, 1, 2]] = f64::NAN;
        let e = ShearMaps::new(g1, Array3::zeros((1, 2, 3)), NoiseSigma::PerBin(vec![0.1]))
            .unwrap_err();
        assert!(e.to_string().contains("x=2, y=1"), "{e}");
    }

    #[test]
    fn mismatched_shapes_are_rejected() {
        let e = ShearMaps::new(
            Array3::zeros((1, 2, 3)),
            Array3::zeros((1, 3, 2)),
            NoiseSigma::PerBin(vec![0.1]),
        )
        .unwrap_err();
        assert!(matches!(e, Error::Shape(_)));
    }
}
