//! Separable Gaussian smoothing of a map (the KS + Gaussian baseline,
//! `docs/methods/reconstruction-2d.md` §3).

use ndarray::{Array2, ArrayView2, ArrayViewMut2};
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// Border of the Gaussian smoothing (`docs/methods/reconstruction-2d.md` §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothBorder {
    /// Periodic wrap (default; consistent with the periodic KS map). `"periodic"`.
    #[default]
    Periodic,
    /// Half-sample reflection `−1 ↦ 0`, `N ↦ N − 1`, repeated with period 2N: scipy
    /// `gaussian_filter(mode='reflect')`. `"symmetric"`.
    Symmetric,
}

impl SmoothBorder {
    fn index(self, i: isize, n: usize) -> usize {
        let n = n as isize;
        match self {
            SmoothBorder::Periodic => i.rem_euclid(n) as usize,
            SmoothBorder::Symmetric => {
                let m = i.rem_euclid(2 * n);
                (if m < n { m } else { 2 * n - 1 - m }) as usize
            }
        }
    }
}

/// Truncation radius `r = floor(4σ + 0.5)` of the discrete kernel (scipy `truncate = 4`).
pub fn kernel_radius(sigma_pix: f64) -> usize {
    (4.0 * sigma_pix + 0.5).floor() as usize
}

/// The normalised 1D kernel `k(t) ∝ exp(−t²/2σ²)`, `|t| ≤ r = floor(4σ + 0.5)`, `Σ_t k(t) = 1`
/// (index `t + r`). σ = 0 gives the single tap `[1]` (the σ → 0 limit: no smoothing).
pub fn gaussian_kernel_1d(sigma_pix: f64) -> Vec<f64> {
    if sigma_pix == 0.0 {
        return vec![1.0];
    }
    let r = kernel_radius(sigma_pix) as isize;
    let mut k: Vec<f64> = (-r..=r)
        .map(|t| (-0.5 * (t * t) as f64 / (sigma_pix * sigma_pix)).exp())
        .collect();
    let sum: f64 = k.iter().sum();
    for v in k.iter_mut() {
        *v /= sum;
    }
    k
}

/// Per-axis tables: padded-line extension (x) and merged row-gather taps (y).
#[derive(Debug, Clone)]
struct AxisTable {
    /// `(m, src)` for padded samples `m ∉ [r, r + n)` of a line padded to `n + 2r`.
    ext: Vec<(usize, usize)>,
    /// For each output index, the merged `(source, weight)` taps.
    rows: Vec<Vec<(usize, f64)>>,
}

impl AxisTable {
    fn new(n: usize, kernel: &[f64], border: SmoothBorder) -> Self {
        let r = kernel.len() / 2;
        let ext = (0..n + 2 * r)
            .filter(|m| !(r..r + n).contains(m))
            .map(|m| (m, border.index(m as isize - r as isize, n)))
            .collect();
        let rows = (0..n)
            .map(|i| {
                let mut row: Vec<(usize, f64)> = Vec::new();
                for (t, &w) in kernel.iter().enumerate() {
                    let src = border.index(i as isize + t as isize - r as isize, n);
                    match row.iter_mut().find(|(k, _)| *k == src) {
                        Some(e) => e.1 += w,
                        None => row.push((src, w)),
                    }
                }
                row
            })
            .collect();
        AxisTable { ext, rows }
    }

    /// `Σ_t k_eff(t)²` of output index `i` (the folded kernel's squared l2 norm).
    fn sum_sq(&self, i: usize) -> f64 {
        self.rows[i].iter().map(|(_, w)| w * w).sum()
    }
}

/// A Gaussian smoothing plan for `[ny][nx]` maps: σ in pixels, separable normalised 1D
/// kernels truncated at `r = floor(4σ + 0.5)`, applied along x then y, with a periodic or
/// half-sample-symmetric border (`docs/methods/reconstruction-2d.md` §3). `Send + Sync`; each
/// thread owns a [`SmoothingWorkspace`].
#[derive(Debug, Clone)]
pub struct GaussianSmoother {
    ny: usize,
    nx: usize,
    sigma_pix: f64,
    border: SmoothBorder,
    kernel: Vec<f64>,
    x: AxisTable,
    y: AxisTable,
}

/// Scratch of a [`GaussianSmoother`]; `SmoothingWorkspace::default()` works with any plan.
#[derive(Debug, Clone, Default)]
pub struct SmoothingWorkspace {
    tmp: Vec<f64>,
    out: Vec<f64>,
    line: Vec<f64>,
}

impl GaussianSmoother {
    /// A plan for `[ny][nx]` maps (note the order, y first) with `sigma_pix ≥ 0` (pixels);
    /// σ = 0 is the identity (no smoothing, noise factor 1).
    pub fn new(ny: usize, nx: usize, sigma_pix: f64, border: SmoothBorder) -> Result<Self> {
        if !(sigma_pix.is_finite() && sigma_pix >= 0.0) {
            return Err(Error::param(
                "sigma",
                sigma_pix,
                "Gaussian smoothing scale must be finite and ≥ 0 (pixels; 0 = no smoothing)",
            ));
        }
        if ny == 0 || nx == 0 {
            return Err(Error::Shape(format!(
                "smoothing shape ({ny}, {nx}) must have both sizes ≥ 1"
            )));
        }
        let kernel = gaussian_kernel_1d(sigma_pix);
        Ok(GaussianSmoother {
            ny,
            nx,
            sigma_pix,
            border,
            x: AxisTable::new(nx, &kernel, border),
            y: AxisTable::new(ny, &kernel, border),
            kernel,
        })
    }

    /// `(ny, nx)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.ny, self.nx)
    }

    /// σ in pixels.
    pub fn sigma_pix(&self) -> f64 {
        self.sigma_pix
    }

    /// The border.
    pub fn border(&self) -> SmoothBorder {
        self.border
    }

    /// Truncation radius r.
    pub fn radius(&self) -> usize {
        self.kernel.len() / 2
    }

    /// The normalised 1D kernel, index `t + r`.
    pub fn kernel(&self) -> &[f64] {
        &self.kernel
    }

    /// Factor by which the smoothing multiplies the standard deviation of white noise:
    /// output variance = `s² Σ_{t,u} k(t)² k(u)²`, so the factor is
    /// `sqrt(Σ_t kₓ(t)² · Σ_u k_y(u)²)`, which is `Σ_t k(t)²` (not its square root: the 2D
    /// kernel's l2 norm is `‖k ⊗ k‖₂ = ‖k‖₂²`) — 0.1410524 for σ = 2, ≈ 1/(2√π σ) for σ ≳ 1.
    /// `Periodic` grids smaller than the kernel fold it; the folded kernel is used then, so the
    /// factor is exact at every pixel. For `Symmetric` this is the interior value (reflected
    /// taps near the edges change it there).
    pub fn noise_factor(&self) -> f64 {
        (self.x.sum_sq(self.nx / 2) * self.y.sum_sq(self.ny / 2)).sqrt()
    }

    /// `output = G_σ * input` (x pass, then y pass). No allocation once `ws` is sized.
    pub fn apply_into(
        &self,
        input: ArrayView2<f64>,
        mut output: ArrayViewMut2<f64>,
        ws: &mut SmoothingWorkspace,
    ) -> Result<()> {
        for (shape, what) in [(input.shape(), "input"), (output.shape(), "output")] {
            if shape != [self.ny, self.nx] {
                return Err(Error::Shape(format!(
                    "smoothing {what} has shape {shape:?}, the plan expects [{}, {}]",
                    self.ny, self.nx
                )));
            }
        }
        let (nx, r) = (self.nx, self.radius());
        let npix = self.ny * nx;
        ws.tmp.resize(npix, 0.0);
        ws.out.resize(npix, 0.0);
        ws.line.resize(nx + 2 * r, 0.0);
        // x pass: pad each row by the border rule, then a dense stencil.
        for (row_in, row_out) in input.rows().into_iter().zip(ws.tmp.chunks_exact_mut(nx)) {
            let line = &mut ws.line[..nx + 2 * r];
            match row_in.as_slice() {
                Some(src) => line[r..r + nx].copy_from_slice(src),
                None => {
                    for (v, &u) in line[r..r + nx].iter_mut().zip(row_in.iter()) {
                        *v = u;
                    }
                }
            }
            for &(m, src) in &self.x.ext {
                line[m] = line[r + src];
            }
            row_out.fill(0.0);
            for (t, &w) in self.kernel.iter().enumerate() {
                for (o, &v) in row_out.iter_mut().zip(&line[t..t + nx]) {
                    *o += w * v;
                }
            }
        }
        // y pass: each output row is a weighted sum of x-smoothed rows.
        let out_buf = match output.as_slice_mut() {
            Some(o) => o,
            None => &mut ws.out[..],
        };
        for (y, row_out) in out_buf.chunks_exact_mut(nx).enumerate() {
            row_out.fill(0.0);
            for &(src, w) in &self.y.rows[y] {
                let row_in = &ws.tmp[src * nx..(src + 1) * nx];
                for (o, &v) in row_out.iter_mut().zip(row_in) {
                    *o += w * v;
                }
            }
        }
        if output.as_slice().is_none() {
            output.assign(&ArrayView2::from_shape((self.ny, nx), &ws.out[..]).expect("shape"));
        }
        Ok(())
    }

    /// Allocating form of [`GaussianSmoother::apply_into`].
    pub fn apply(&self, input: ArrayView2<f64>) -> Result<Array2<f64>> {
        let mut out = Array2::zeros((self.ny, self.nx));
        self.apply_into(input, out.view_mut(), &mut SmoothingWorkspace::default())?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{KaiserSquires, NyquistPolicy};
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use std::f64::consts::PI;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("reconstruction_2d_values.json")
    }

    #[test]
    fn symmetric_smoothing_of_ks32_matches_the_goldens() {
        let r = &reference()["gaussian_smoothing"];
        let g = |f: &dyn Fn(f64, f64) -> f64| {
            Array2::from_shape_fn((32, 32), |(y, x)| f(x as f64, y as f64))
        };
        let g1 = g(&|x, y| (2.0 * PI * x / 16.0).cos() * (2.0 * PI * y / 8.0).sin());
        let g2 = g(&|x, y| 0.5 * (2.0 * PI * (x + y) / 32.0).sin() + 0.001 * x);
        let ks = KaiserSquires::new(32, 32, NyquistPolicy::Complex).unwrap();
        let (ke, _) = ks.shear_to_kappa(g1.view(), g2.view()).unwrap();
        let s = GaussianSmoother::new(32, 32, 2.0, SmoothBorder::Symmetric).unwrap();
        assert_eq!(s.radius(), r["radius_pixels"].as_u64().unwrap() as usize);
        let out = s.apply(ke.view()).unwrap();
        // 1e-12 absolute (spec test 8): sums of 17² products of O(1) terms, rounding ~1e-16.
        for (key, y, x) in [("v_5_7", 5, 7), ("v_0_0", 0, 0)] {
            let want = r[key].as_f64().unwrap();
            assert!(
                (out[[y, x]] - want).abs() < 1e-12,
                "{key}: {} vs {want}",
                out[[y, x]]
            );
        }
        let want = r["kernel_1d_sum_of_squares"].as_f64().unwrap();
        assert!((s.noise_factor() - want).abs() < 1e-14);
    }

    #[test]
    fn kernel_has_unit_sum_and_the_spec_l2_sum() {
        for sigma in [0.3, 1.0, 2.0, 3.7] {
            let k = gaussian_kernel_1d(sigma);
            assert_eq!(k.len(), 2 * kernel_radius(sigma) + 1);
            assert!((k.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        }
        let s2: f64 = gaussian_kernel_1d(2.0).iter().map(|v| v * v).sum();
        assert!((s2 - 0.1410524).abs() < 5e-8, "{s2}");
        // Continuum limit 1/(2√π σ): sampling corrections are ~e^{−π²σ²} (negligible); the
        // truncation at 4σ removes a fraction 2Φ(−4) ≈ 6.3e-5 of the mass, which raises Σk²
        // by about twice that relative, ≈ 1.8e-5 absolute at σ = 2 (measured: 5.0e-6).
        assert!((s2 - 1.0 / (2.0 * PI.sqrt() * 2.0)).abs() < 1.8e-5);
        assert_eq!(kernel_radius(2.0), 8);
        assert_eq!(kernel_radius(0.1), 0);
    }

    #[test]
    fn white_noise_std_is_multiplied_by_the_noise_factor() {
        // Periodic smoothing of unit white noise on 128²: the output std is noise_factor
        // exactly in expectation. Sample variance of n_eff ≈ 128²/(4πσ²) ≈ 326 independent
        // patches has relative s.e. sqrt(2/n_eff) ≈ 7.8%, i.e. 3.9% on σ; two realisations
        // halve the variance → 2.8%. Bound 4 s.e. = 11%.
        let s = GaussianSmoother::new(128, 128, 2.0, SmoothBorder::Periodic).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let mut acc = 0.0;
        for _ in 0..2 {
            let x = Array2::from_shape_fn((128, 128), |_| StandardNormal.sample(&mut rng));
            let y: Array2<f64> = s.apply(x.view()).unwrap();
            acc += y.iter().map(|v| v * v).sum::<f64>();
        }
        let sd = (acc / (2.0 * 128.0 * 128.0)).sqrt();
        assert!((sd / s.noise_factor() - 1.0).abs() < 0.11, "{sd}");
    }

    #[test]
    fn periodic_smoothing_preserves_the_sum_and_constants() {
        let s = GaussianSmoother::new(10, 7, 3.0, SmoothBorder::Periodic).unwrap();
        // r = 12 > both sizes: the kernel folds; sum is still preserved.
        let x = Array2::from_shape_fn((10, 7), |(y, x)| ((3 * x + y) % 4) as f64);
        let y = s.apply(x.view()).unwrap();
        assert!((y.sum() - x.sum()).abs() < 1e-12);
        let c = Array2::from_elem((10, 7), 2.5);
        for border in [SmoothBorder::Periodic, SmoothBorder::Symmetric] {
            let s = GaussianSmoother::new(10, 7, 3.0, border).unwrap();
            let out = s.apply(c.view()).unwrap();
            assert!(out.iter().all(|v| (v - 2.5).abs() < 1e-14));
        }
    }

    #[test]
    fn zero_sigma_is_the_identity_for_both_borders() {
        let map = Array2::from_shape_fn((5, 7), |(y, x)| (y * 7 + x) as f64 * 0.3 - 4.0);
        for border in [SmoothBorder::Periodic, SmoothBorder::Symmetric] {
            let s = GaussianSmoother::new(5, 7, 0.0, border).unwrap();
            assert_eq!(s.kernel(), &[1.0]);
            assert_eq!(s.noise_factor(), 1.0);
            assert_eq!(s.apply(map.view()).unwrap(), map);
        }
    }

    #[test]
    fn invalid_sigma_and_shapes_are_errors() {
        assert!(GaussianSmoother::new(8, 8, -0.5, SmoothBorder::Periodic).is_err());
        assert!(GaussianSmoother::new(8, 8, f64::NAN, SmoothBorder::Periodic).is_err());
        assert!(GaussianSmoother::new(8, 8, f64::INFINITY, SmoothBorder::Periodic).is_err());
        let s = GaussianSmoother::new(8, 8, 1.0, SmoothBorder::Periodic).unwrap();
        assert!(s.apply(Array2::zeros((8, 9)).view()).is_err());
    }
}
