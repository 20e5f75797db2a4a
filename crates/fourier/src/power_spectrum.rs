//! Isotropic (annulus-averaged) power spectrum of a map (`docs/methods/reconstruction-2d.md` §0,
//! §4.4).

use crate::fft2::{Fft2, Fft2Workspace};
use crate::frequencies::signed_index;
use ndarray::{ArrayView2, Zip};
use num_complex::Complex64;
use wlmap_core::{Error, Result};

/// Annuli of width `1/N` in |k| (cycles per pixel) on a `[ny][nx]` FFT grid, `N = max(nx, ny)`:
/// frequency `k` falls in bin `floor(|k| N)` (the pycs `Nearest` index,
/// `docs/methods/reconstruction-2d.md` §4.3–§4.4). Bin `i` covers `i/N ≤ |k| < (i + 1)/N`. The
/// index is computed from the integer frequency indices with an exact integer square root, so
/// lattice points on a bin edge (e.g. `(3, 4)/N` → bin 5) are never misplaced by rounding.
#[derive(Debug, Clone)]
pub struct IsotropicBinning {
    ny: usize,
    nx: usize,
    n_ref: usize,
    /// Bin of each FFT index, row-major unshifted.
    bins: Vec<usize>,
    counts: Vec<usize>,
}

/// `floor(sqrt(q))` for a non-negative real `q`, corrected to be exact when `q` is an integer.
fn floor_sqrt(q: f64) -> usize {
    let mut m = q.sqrt().floor() as usize;
    while ((m + 1) * (m + 1)) as f64 <= q {
        m += 1;
    }
    while m > 0 && (m * m) as f64 > q {
        m -= 1;
    }
    m
}

impl IsotropicBinning {
    /// Binning for a `[ny][nx]` grid (`ny, nx ≥ 1`).
    pub fn new(ny: usize, nx: usize) -> Result<Self> {
        if ny == 0 || nx == 0 {
            return Err(Error::Shape(format!(
                "spectrum shape ({ny}, {nx}) must have both sizes ≥ 1"
            )));
        }
        let n_ref = nx.max(ny);
        let mut bins = Vec::with_capacity(nx * ny);
        for y in 0..ny {
            // |k| N = sqrt((a N/nx)² + (b N/ny)²); integer when nx = ny.
            let b = signed_index(y, ny) as f64 * n_ref as f64 / ny as f64;
            for x in 0..nx {
                let a = signed_index(x, nx) as f64 * n_ref as f64 / nx as f64;
                bins.push(floor_sqrt(a * a + b * b));
            }
        }
        let n_bins = bins.iter().max().map_or(1, |m| m + 1);
        let mut counts = vec![0; n_bins];
        for &b in &bins {
            counts[b] += 1;
        }
        Ok(IsotropicBinning {
            ny,
            nx,
            n_ref,
            bins,
            counts,
        })
    }

    /// `N = max(nx, ny)`: bins have width `1/N` cycles per pixel.
    pub fn n_ref(&self) -> usize {
        self.n_ref
    }

    /// Number of bins (`floor(max |k| N) + 1`).
    pub fn n_bins(&self) -> usize {
        self.counts.len()
    }

    /// Number of FFT samples in each bin (0 for an empty annulus).
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// The bin of FFT index `(y, x)` (unshifted order).
    pub fn bin_of(&self, y: usize, x: usize) -> usize {
        self.bins[y * self.nx + x]
    }

    /// Mean of a per-frequency quantity (row-major, unshifted `[ny][nx]`) over each annulus;
    /// empty annuli give 0.
    pub fn average(&self, values: &[f64]) -> Result<Vec<f64>> {
        if values.len() != self.nx * self.ny {
            return Err(Error::Shape(format!(
                "{} values for a {} × {} binning",
                values.len(),
                self.ny,
                self.nx
            )));
        }
        let mut sum = vec![0.0; self.n_bins()];
        for (&b, &v) in self.bins.iter().zip(values) {
            sum[b] += v;
        }
        Ok(sum
            .iter()
            .zip(&self.counts)
            .map(|(&s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
            .collect())
    }

    /// Isotropic spectrum `P_i = mean_{k ∈ annulus i} |F[k]|² / N_pix` from an already
    /// computed unnormalised FFT `fourier` (`[ny][nx]`, unshifted). With this normalisation
    /// white noise of variance σ² has `P = σ²` (`docs/methods/reconstruction-2d.md` §0).
    pub fn power_of_fourier(&self, fourier: ArrayView2<Complex64>) -> Result<Vec<f64>> {
        if fourier.dim() != (self.ny, self.nx) {
            return Err(Error::Shape(format!(
                "spectrum has shape {:?}, the binning expects [{}, {}]",
                fourier.shape(),
                self.ny,
                self.nx
            )));
        }
        let inv_npix = 1.0 / (self.nx * self.ny) as f64;
        let mut sum = vec![0.0; self.n_bins()];
        Zip::indexed(&fourier).for_each(|(y, x), f| {
            sum[self.bin_of(y, x)] += f.norm_sqr() * inv_npix;
        });
        Ok(sum
            .iter()
            .zip(&self.counts)
            .map(|(&s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
            .collect())
    }
}

/// Isotropic power spectrum of a real map (`docs/methods/reconstruction-2d.md` §4.4 `Estimated`):
/// `P_i` = mean over the annulus `floor(|k| N) = i` of `|F[k]|²/N_pix` (forward FFT unnormalised,
/// `N = max(nx, ny)`). Index `i` ↔ `|k| ∈ [i/N, (i+1)/N)` cycles per pixel. Allocating convenience
/// (plans an FFT); for repeated use, keep an [`Fft2`] and an [`IsotropicBinning`] and call
/// [`isotropic_power_spectrum_with`].
pub fn isotropic_power_spectrum(map: ArrayView2<f64>) -> Result<Vec<f64>> {
    let (ny, nx) = map.dim();
    let fft = Fft2::new(ny, nx)?;
    let binning = IsotropicBinning::new(ny, nx)?;
    let mut buf = Vec::new();
    isotropic_power_spectrum_with(map, &fft, &binning, &mut buf, &mut fft.workspace())
}

/// [`isotropic_power_spectrum`] with a caller-held FFT plan, binning and buffers (`buf` is
/// resized to `ny·nx` on first use).
pub fn isotropic_power_spectrum_with(
    map: ArrayView2<f64>,
    fft: &Fft2,
    binning: &IsotropicBinning,
    buf: &mut Vec<Complex64>,
    ws: &mut Fft2Workspace,
) -> Result<Vec<f64>> {
    let (ny, nx) = map.dim();
    if fft.shape() != (ny, nx) {
        return Err(Error::Shape(format!(
            "map shape {:?} does not match the FFT plan {:?}",
            map.shape(),
            fft.shape()
        )));
    }
    buf.clear();
    buf.extend(map.iter().map(|&v| Complex64::new(v, 0.0)));
    fft.forward_slice(buf, ws)?;
    binning.power_of_fourier(ArrayView2::from_shape((ny, nx), buf).expect("shape"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn bins_follow_floor_of_k_times_n() {
        let b = IsotropicBinning::new(64, 64).unwrap();
        assert_eq!(b.bin_of(0, 0), 0);
        assert_eq!(b.bin_of(0, 1), 1);
        assert_eq!(b.bin_of(4, 3), 5); // (3, 4) lies exactly on |k| N = 5
        assert_eq!(b.bin_of(63, 0), 1); // index 63 ↦ −1
        assert_eq!(b.bin_of(32, 32), 45); // |k| = √2/2, 45.25
        assert_eq!(b.counts().iter().sum::<usize>(), 64 * 64);
        assert_eq!(b.n_bins(), 46);
    }

    #[test]
    fn white_noise_has_flat_spectrum_equal_to_its_variance() {
        // E|F|²/N_pix = σ² at every k ≠ 0. Averaging over all 64² − 1 modes (each |F|²/N is
        // exponential-ish with unit relative s.d.) gives relative s.e. ≈ 1/64 ≈ 1.6%; 4 s.e.
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        let sigma = 0.7;
        let x = Array2::from_shape_fn((64, 64), |_| {
            sigma * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut rng)
        });
        let p = isotropic_power_spectrum(x.view()).unwrap();
        let b = IsotropicBinning::new(64, 64).unwrap();
        let total: f64 = p[1..]
            .iter()
            .zip(&b.counts()[1..])
            .map(|(v, &c)| v * c as f64)
            .sum::<f64>()
            / (64.0 * 64.0 - b.counts()[0] as f64);
        assert!((total / (sigma * sigma) - 1.0).abs() < 0.064, "{total}");
    }

    #[test]
    fn parseval_total_power_equals_sum_of_squares() {
        // Σ_k |F|²/N_pix = Σ_x |f|² exactly (rounding ~1e-15 relative).
        let x = Array2::from_shape_fn((9, 14), |(y, x)| ((x * 5 + y * 3) % 7) as f64 - 3.0);
        let p = isotropic_power_spectrum(x.view()).unwrap();
        let b = IsotropicBinning::new(9, 14).unwrap();
        let total: f64 = p.iter().zip(b.counts()).map(|(v, &c)| v * c as f64).sum();
        let want: f64 = x.iter().map(|v| v * v).sum();
        assert!((total - want).abs() < 1e-12 * want);
    }
}
