//! A reusable 2D complex FFT plan on top of `rustfft`.

use ndarray::ArrayViewMut2;
use num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;
use wlmap_core::{Error, Result};

/// A 2D complex FFT of fixed shape `(ny, nx)` on row-major `[y][x]` data.
///
/// Forward: `F[k2][k1] = Σ_{y,x} f[y][x] e^{−2πi (k1 x/nx + k2 y/ny)}` (unnormalised).
/// Inverse: the conjugate sum with the `1/(nx·ny)` factor, so `inverse(forward(f)) = f`
/// (`docs/methods/reconstruction-2d.md` §0). Frequencies are in numpy `fftfreq` order on both axes
/// ([`crate::fftfreq`]).
///
/// The rustfft plans are built once; the plan is `Send + Sync` and cheap to share. Each call
/// takes an [`Fft2Workspace`] (one per thread) and does not allocate once the workspace has
/// been used with a plan of this size. Rows are transformed in place, columns through a
/// transposed copy.
#[derive(Clone)]
pub struct Fft2 {
    ny: usize,
    nx: usize,
    fwd_x: Arc<dyn Fft<f64>>,
    inv_x: Arc<dyn Fft<f64>>,
    fwd_y: Arc<dyn Fft<f64>>,
    inv_y: Arc<dyn Fft<f64>>,
    scratch_len: usize,
}

impl std::fmt::Debug for Fft2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fft2")
            .field("ny", &self.ny)
            .field("nx", &self.nx)
            .finish()
    }
}

/// Scratch buffers of an [`Fft2`]: rustfft scratch and the transposed copy for the column
/// pass. `Fft2Workspace::default()` works with any plan (buffers grow on first use).
#[derive(Debug, Clone, Default)]
pub struct Fft2Workspace {
    scratch: Vec<Complex64>,
    transposed: Vec<Complex64>,
}

impl Fft2Workspace {
    fn ensure(&mut self, npix: usize, scratch_len: usize) {
        if self.scratch.len() < scratch_len {
            self.scratch.resize(scratch_len, Complex64::new(0.0, 0.0));
        }
        if self.transposed.len() != npix {
            self.transposed.clear();
            self.transposed.resize(npix, Complex64::new(0.0, 0.0));
        }
    }
}

/// Transposes the row-major `rows × cols` block `src` into `dst` (`cols × rows`), in tiles.
fn transpose(src: &[Complex64], dst: &mut [Complex64], rows: usize, cols: usize) {
    const TILE: usize = 16;
    for r0 in (0..rows).step_by(TILE) {
        for c0 in (0..cols).step_by(TILE) {
            for r in r0..(r0 + TILE).min(rows) {
                for c in c0..(c0 + TILE).min(cols) {
                    dst[c * rows + r] = src[r * cols + c];
                }
            }
        }
    }
}

impl Fft2 {
    /// A plan for `ny × nx` arrays (`ny, nx ≥ 1`).
    pub fn new(ny: usize, nx: usize) -> Result<Self> {
        if ny == 0 || nx == 0 {
            return Err(Error::Shape(format!(
                "FFT shape ({ny}, {nx}) must have both sizes ≥ 1"
            )));
        }
        let mut planner = FftPlanner::<f64>::new();
        let fwd_x = planner.plan_fft_forward(nx);
        let inv_x = planner.plan_fft_inverse(nx);
        let fwd_y = planner.plan_fft_forward(ny);
        let inv_y = planner.plan_fft_inverse(ny);
        let scratch_len = [&fwd_x, &inv_x, &fwd_y, &inv_y]
            .iter()
            .map(|p| p.get_inplace_scratch_len())
            .max()
            .unwrap_or(0);
        Ok(Fft2 {
            ny,
            nx,
            fwd_x,
            inv_x,
            fwd_y,
            inv_y,
            scratch_len,
        })
    }

    /// `(ny, nx)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.ny, self.nx)
    }

    /// Number of samples `ny · nx`.
    pub fn len(&self) -> usize {
        self.ny * self.nx
    }

    /// Always false (a plan has at least one sample).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// A workspace sized for this plan.
    pub fn workspace(&self) -> Fft2Workspace {
        let mut ws = Fft2Workspace::default();
        ws.ensure(self.len(), self.scratch_len);
        ws
    }

    fn run(
        &self,
        data: &mut [Complex64],
        x: &Arc<dyn Fft<f64>>,
        y: &Arc<dyn Fft<f64>>,
        ws: &mut Fft2Workspace,
    ) -> Result<()> {
        if data.len() != self.len() {
            return Err(Error::Shape(format!(
                "FFT buffer has {} samples, the plan expects {} × {}",
                data.len(),
                self.ny,
                self.nx
            )));
        }
        ws.ensure(self.len(), self.scratch_len);
        let scratch = &mut ws.scratch[..self.scratch_len];
        if self.nx > 1 {
            x.process_with_scratch(data, scratch);
        }
        if self.ny > 1 {
            transpose(data, &mut ws.transposed, self.ny, self.nx);
            y.process_with_scratch(&mut ws.transposed, scratch);
            transpose(&ws.transposed, data, self.nx, self.ny);
        }
        Ok(())
    }

    /// In-place unnormalised forward transform of a row-major `[y][x]` buffer of `ny·nx`
    /// samples.
    pub fn forward_slice(&self, data: &mut [Complex64], ws: &mut Fft2Workspace) -> Result<()> {
        self.run(data, &self.fwd_x, &self.fwd_y, ws)
    }

    /// In-place inverse transform including the `1/(nx·ny)` factor.
    pub fn inverse_slice(&self, data: &mut [Complex64], ws: &mut Fft2Workspace) -> Result<()> {
        self.inverse_unnormalised_slice(data, ws)?;
        let scale = 1.0 / self.len() as f64;
        for v in data.iter_mut() {
            *v *= scale;
        }
        Ok(())
    }

    /// In-place inverse transform **without** the `1/(nx·ny)` factor (for callers that fold
    /// the normalisation into a Fourier-space multiplier).
    pub fn inverse_unnormalised_slice(
        &self,
        data: &mut [Complex64],
        ws: &mut Fft2Workspace,
    ) -> Result<()> {
        self.run(data, &self.inv_x, &self.inv_y, ws)
    }

    fn as_slice<'a>(&self, data: &'a mut ArrayViewMut2<Complex64>) -> Result<&'a mut [Complex64]> {
        if data.dim() != (self.ny, self.nx) {
            return Err(Error::Shape(format!(
                "FFT array has shape {:?}, the plan expects [{}, {}]",
                data.shape(),
                self.ny,
                self.nx
            )));
        }
        data.as_slice_mut()
            .ok_or_else(|| Error::Shape("FFT array must be in standard (row-major) layout".into()))
    }

    /// In-place unnormalised forward transform of a `[ny][nx]` array (standard layout).
    pub fn forward(
        &self,
        mut data: ArrayViewMut2<Complex64>,
        ws: &mut Fft2Workspace,
    ) -> Result<()> {
        let s = self.as_slice(&mut data)?;
        self.forward_slice(s, ws)
    }

    /// In-place inverse transform (with `1/(nx·ny)`) of a `[ny][nx]` array (standard layout).
    pub fn inverse(
        &self,
        mut data: ArrayViewMut2<Complex64>,
        ws: &mut Fft2Workspace,
    ) -> Result<()> {
        let s = self.as_slice(&mut data)?;
        self.inverse_slice(s, ws)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;

    /// Naive O(N²) DFT, the reference the plan is tested against.
    fn naive_dft(f: &Array2<Complex64>, sign: f64) -> Array2<Complex64> {
        let (ny, nx) = f.dim();
        Array2::from_shape_fn((ny, nx), |(k2, k1)| {
            let mut s = Complex64::new(0.0, 0.0);
            for ((y, x), &v) in f.indexed_iter() {
                let ph = sign
                    * 2.0
                    * std::f64::consts::PI
                    * ((k1 * x) as f64 / nx as f64 + (k2 * y) as f64 / ny as f64);
                s += v * Complex64::new(ph.cos(), ph.sin());
            }
            s
        })
    }

    fn field(ny: usize, nx: usize) -> Array2<Complex64> {
        Array2::from_shape_fn((ny, nx), |(y, x)| {
            Complex64::new(
                ((3 * x + 7 * y) % 5) as f64 - 2.0,
                ((x * y) % 3) as f64 * 0.5,
            )
        })
    }

    #[test]
    fn forward_matches_naive_dft_and_inverse_undoes_it() {
        // Both sides are O(N) sums of O(1) terms; rounding of the naive sum is ~N ε ≈ 1e-13
        // for N ≤ 117 terms of size ≤ 3, so 1e-11 absolute is safe.
        for &(ny, nx) in &[(8usize, 8usize), (9, 13), (1, 6), (5, 1), (12, 10)] {
            let f = field(ny, nx);
            let mut g = f.clone();
            let plan = Fft2::new(ny, nx).unwrap();
            let mut ws = Fft2Workspace::default();
            plan.forward(g.view_mut(), &mut ws).unwrap();
            let want = naive_dft(&f, -1.0);
            for (a, b) in g.iter().zip(want.iter()) {
                assert!((a - b).norm() < 1e-11, "{ny}x{nx}");
            }
            plan.inverse(g.view_mut(), &mut ws).unwrap();
            for (a, b) in g.iter().zip(f.iter()) {
                assert!((a - b).norm() < 1e-13, "{ny}x{nx}");
            }
        }
    }

    #[test]
    fn wrong_shapes_are_errors() {
        let plan = Fft2::new(4, 6).unwrap();
        let mut ws = plan.workspace();
        let mut a = Array2::<Complex64>::zeros((6, 4));
        assert!(plan.forward(a.view_mut(), &mut ws).is_err());
        assert!(Fft2::new(0, 3).is_err());
    }

    #[test]
    fn plan_is_send_and_sync() {
        fn assert_send_sync<T: Send + Sync>() {}
        assert_send_sync::<Fft2>();
        assert_send_sync::<Fft2Workspace>();
    }
}
