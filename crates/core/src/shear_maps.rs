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

/// The largest |γ| a shear map may hold (either component). Weak-lensing shears are ≪ 1 and
/// even the reduced shear of a strong-lensing core stays of order 1; a value above 10 is a
/// corrupt file or a unit error, not data, and would only make the methods run long on
/// nonsense.
pub const MAX_ABS_SHEAR: f64 = 10.0;

/// The range of a finite per-pixel or per-bin noise σ: outside it the inverse-variance weights
/// 1/σ² overflow or underflow f64 arithmetic (σ = 5.7×10⁻²⁰⁴ makes a weight of 3×10⁴⁰⁶), and
/// no survey has a shear noise below 10⁻⁸ (σ_e/√N with N ≤ 10¹⁴ galaxies per pixel) or a
/// finite one above 10⁸ (use σ = ∞ for a masked pixel).
pub const NOISE_SIGMA_RANGE: (f64, f64) = (1e-8, 1e8);

fn sigma_in_range(v: f64) -> bool {
    v >= NOISE_SIGMA_RANGE.0 && v <= NOISE_SIGMA_RANGE.1
}

fn absurd_shear(g1: f64, g2: f64, bin: usize, y: usize, x: usize) -> Error {
    let (ext, v) = if g1.abs() > MAX_ABS_SHEAR {
        ("GAMMA1", g1)
    } else {
        ("GAMMA2", g2)
    };
    Error::InvalidData(format!(
        "{ext} = {v:e} in bin {bin} at pixel (x={x}, y={y}): |γ| > {MAX_ABS_SHEAR} is not a \
         shear a survey can produce (corrupt file or wrong units?)"
    ))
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

    /// Checks shapes, that σ lies in [`NOISE_SIGMA_RANGE`] (∞ allowed for masked pixels) and that
    /// the shear is finite and at most [`MAX_ABS_SHEAR`] in absolute value wherever σ is finite.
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
                if let Some((b, v)) = s.iter().enumerate().find(|(_, v)| !sigma_in_range(**v)) {
                    return Err(Error::InvalidData(format!(
                        "NOISE sigma of bin {b} is {v:e}; it must be finite and in {:e} … {:e}",
                        NOISE_SIGMA_RANGE.0, NOISE_SIGMA_RANGE.1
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
                if let Some(((b, y, x), v)) = a
                    .indexed_iter()
                    .find(|(_, v)| !(sigma_in_range(**v) || **v == f64::INFINITY))
                {
                    return Err(Error::InvalidData(format!(
                        "NOISE sigma {v:e} in bin {b} at pixel (x={x}, y={y}); it must be in \
                         {:e} … {:e}, or inf for a masked pixel",
                        NOISE_SIGMA_RANGE.0, NOISE_SIGMA_RANGE.1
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
            // A branch-free screen first (it vectorises; NaN fails `<=`): the common case, every
            // value in bounds, costs a fraction of the locating loop below.
            let in_bounds = |v: &[f64]| {
                v.chunks(256)
                    .all(|c| c.iter().fold(true, |ok, x| ok & (x.abs() <= MAX_ABS_SHEAR)))
            };
            if in_bounds(g1) && in_bounds(g2) {
                return Ok(());
            }
            for (i, (a, b)) in g1.iter().zip(g2).enumerate() {
                // One comparison per value in the common case: NaN fails `<=`.
                if !(a.abs() <= MAX_ABS_SHEAR && b.abs() <= MAX_ABS_SHEAR) {
                    let (bin, y, x) = (i / npix, (i % npix) / nx, i % nx);
                    let finite_sigma = match sig_pp {
                        Some(s) => s[i].is_finite(),
                        None => self.sigma(bin, y, x).is_finite(),
                    };
                    if !finite_sigma {
                        continue;
                    }
                    if !(a.is_finite() && b.is_finite()) {
                        return Err(Error::InvalidData(format!(
                            "non-finite shear ({a}, {b}) in bin {bin} at pixel (x={x}, y={y})"
                        )));
                    }
                    return Err(absurd_shear(*a, *b, bin, y, x));
                }
            }
        } else {
            for (((b, y, x), g1), g2) in self.gamma1.indexed_iter().zip(self.gamma2.iter()) {
                let g1 = *g1;
                if !(g1.abs() <= MAX_ABS_SHEAR && g2.abs() <= MAX_ABS_SHEAR)
                    && self.sigma(b, y, x).is_finite()
                {
                    if !(g1.is_finite() && g2.is_finite()) {
                        return Err(Error::InvalidData(format!(
                            "non-finite shear ({g1}, {g2}) in bin {b} at pixel (x={x}, y={y})"
                        )));
                    }
                    return Err(absurd_shear(g1, *g2, b, y, x));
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
    fn shear_no_survey_can_produce_is_rejected_naming_extension_and_pixel() {
        // 10 itself is allowed (the bound is inclusive), 10.5 and 1e80 are not; a masked pixel
        // (σ = ∞) may hold anything.
        let mk = |g1v: f64, g2v: f64, masked: bool| {
            let mut g1 = Array3::zeros((2, 2, 3));
            let mut g2 = Array3::zeros((2, 2, 3));
            g1[[1, 0, 2]] = g1v;
            g2[[1, 0, 2]] = g2v;
            let noise = if masked {
                let mut s = Array3::from_elem((2, 2, 3), 0.1);
                s[[1, 0, 2]] = f64::INFINITY;
                NoiseSigma::PerPixel(s)
            } else {
                NoiseSigma::PerBin(vec![0.1, 0.1])
            };
            ShearMaps::new(g1, g2, noise)
        };
        assert!(mk(MAX_ABS_SHEAR, -MAX_ABS_SHEAR, false).is_ok());
        let e = mk(1e80, 0.0, false).unwrap_err().to_string();
        assert!(
            e.contains("GAMMA1") && e.contains("1e80") && e.contains("bin 1"),
            "{e}"
        );
        assert!(e.contains("x=2, y=0"), "{e}");
        let e = mk(0.0, -10.5, false).unwrap_err().to_string();
        assert!(e.contains("GAMMA2") && e.contains("-1.05e1"), "{e}");
        assert!(mk(1e80, f64::NAN, true).is_ok());
        // The non-standard-layout path says the same: an owned [x][y][b] array with reversed
        // axes is [b][y][x] but not in standard order, so `as_slice` is None.
        let mut xyb = Array3::zeros((3, 2, 1));
        xyb[[0, 1, 0]] = 1e80;
        let g1 = xyb.reversed_axes();
        assert!(g1.as_slice().is_none());
        let e = ShearMaps::new(g1, Array3::zeros((1, 2, 3)), NoiseSigma::PerBin(vec![0.1]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("GAMMA1") && e.contains("x=0, y=1"), "{e}");
    }

    #[test]
    fn noise_sigma_outside_the_arithmetic_range_is_rejected() {
        let zero = || Array3::zeros((1, 2, 2));
        for bad in [0.0, -1.0, 5.7e-204, 1e9, f64::NAN, f64::INFINITY] {
            let e = ShearMaps::new(zero(), zero(), NoiseSigma::PerBin(vec![bad])).unwrap_err();
            assert!(e.to_string().contains("NOISE sigma of bin 0"), "{bad}: {e}");
        }
        let mut s = Array3::from_elem((1, 2, 2), 0.1);
        s[[0, 1, 0]] = 5.7e-204;
        let e = ShearMaps::new(zero(), zero(), NoiseSigma::PerPixel(s.clone())).unwrap_err();
        assert!(e.to_string().contains("x=0, y=1"), "{e}");
        s[[0, 1, 0]] = f64::INFINITY; // masked: fine
        assert!(ShearMaps::new(zero(), zero(), NoiseSigma::PerPixel(s)).is_ok());
        assert!(ShearMaps::new(zero(), zero(), NoiseSigma::PerBin(vec![1e-8])).is_ok());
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
