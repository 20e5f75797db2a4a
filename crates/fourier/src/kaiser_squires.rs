//! Kaiser–Squires inversion between shear and convergence on a periodic grid
//! (`docs/methods/reconstruction-2d.md` §2).

use crate::fft2::{Fft2, Fft2Workspace};
use crate::frequencies::fftfreq;
use ndarray::{Array2, ArrayView2, ArrayViewMut2};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use wlmap_core::{Error, Result};

/// How the Nyquist row/column of even-sized grids is treated (`docs/methods/reconstruction-2d.md`
/// §2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NyquistPolicy {
    /// One complex FFT of γ1 + iγ2 times D* (pycs, camelus). Unitary on zero-mean fields:
    /// forward and inverse are exact inverses and white noise stays white. Required inside
    /// every iterative method. Serialised `"complex"`.
    #[default]
    Complex,
    /// lenspack / Sparse2D flat-sky: separate FFTs of γ1 and γ2 and real parts of each
    /// inverse, which equals `Complex` with P2 = 0 on the Nyquist row and column except at the
    /// (N/2, N/2) corner. Not unitary on even grids. Serialised `"zero_p2"`.
    ZeroP2,
}

/// Where the data sit inside a zero-padded FFT grid (`docs/methods/reconstruction-2d.md` §2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PadPlacement {
    /// Data in `[0, ny) × [0, nx)` (Sparse2D default). Serialised `"corner"`.
    #[default]
    Corner,
    /// Data centred: offset `((py − ny)/2, (px − nx)/2)` (integer division). `"centred"`.
    Centred,
}

/// Kaiser–Squires parameters as configured: the Nyquist policy and optional zero padding to a
/// larger FFT grid `pad = [py, px]` (≥ the map shape; default none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KsParams {
    /// Nyquist policy.
    pub nyquist: NyquistPolicy,
    /// Padded FFT shape `[py, px]`, or none.
    pub pad: Option<[usize; 2]>,
    /// Placement of the data in the padded grid.
    pub placement: PadPlacement,
}

impl KsParams {
    /// Builds the plan for a `[ny][nx]` map (errors if `pad` is smaller than the map).
    pub fn plan(&self, ny: usize, nx: usize) -> Result<KaiserSquires> {
        match self.pad {
            None => KaiserSquires::new(ny, nx, self.nyquist),
            Some([py, px]) => {
                KaiserSquires::with_padding(ny, nx, self.nyquist, (py, px), self.placement)
            }
        }
    }
}

/// A Kaiser–Squires plan for `[ny][nx]` maps: the FFT plan and the kernel
/// `D(k) = (k1 + i k2)²/|k|² = P1 + i P2`, `P1 = (k1² − k2²)/|k|²`, `P2 = 2 k1 k2/|k|²`,
/// `D(0) = 0`, tabulated once in unshifted order (k1 along x, k2 along y, cycles per pixel).
///
/// - Forward (shear → convergence, `docs/methods/reconstruction-2d.md` §2.1): `κ̂ = D* γ̂`, i.e.
///   `κ̂_E = P1 γ̂1 + P2 γ̂2`, `κ̂_B = P1 γ̂2 − P2 γ̂1` (B-mode sign of lenspack and pycs). Outputs
///   have zero mean.
/// - Inverse (convergence → shear, `docs/methods/reconstruction-2d.md` §2.2): `γ̂ = D κ̂`, i.e.
///   `γ̂1 = P1 κ̂_E − P2 κ̂_B`, `γ̂2 = P2 κ̂_E + P1 κ̂_B`. As a real linear map on (E, B) ↔ (γ1,
///   γ2) the inverse is the exact transpose (adjoint) of the forward for both policies and with
///   padding.
///
/// Both policies run one complex FFT pair: `ZeroP2` uses the modified kernel (P2 = 0 where
/// exactly one of k1, k2 is a Nyquist frequency). That is identical to lenspack's separate
/// real FFTs because P2 is odd under `k → −k` there, so its contribution to a real input is
/// purely imaginary and dropped by the real part.
///
/// The plan is `Send + Sync`; each thread owns a [`KsWorkspace`]. `*_into` and `*_complex`
/// methods do not allocate; plain-named ones allocate their outputs.
#[derive(Debug, Clone)]
pub struct KaiserSquires {
    ny: usize,
    nx: usize,
    policy: NyquistPolicy,
    /// FFT grid (padded or not) and the data offset inside it.
    py: usize,
    px: usize,
    oy: usize,
    ox: usize,
    padded: bool,
    fft: Fft2,
    kernel: Array2<Complex64>,
    /// `D / (py·px)`: the kernel with the inverse-FFT normalisation folded in.
    kernel_scaled: Vec<Complex64>,
}

/// Scratch of a [`KaiserSquires`] plan: one complex FFT-grid buffer and the FFT workspace.
/// `KsWorkspace::default()` works with any plan (sized on first use).
#[derive(Debug, Clone, Default)]
pub struct KsWorkspace {
    buf: Vec<Complex64>,
    fft: Fft2Workspace,
}

/// The KS kernel D on a `py × px` FFT grid with the policy applied.
fn ks_kernel(py: usize, px: usize, policy: NyquistPolicy) -> Array2<Complex64> {
    let (f1, f2) = (fftfreq(px), fftfreq(py));
    let nyq_x = (px % 2 == 0).then_some(px / 2);
    let nyq_y = (py % 2 == 0).then_some(py / 2);
    Array2::from_shape_fn((py, px), |(y, x)| {
        let (k1, k2) = (f1[x], f2[y]);
        let k_sq = k1 * k1 + k2 * k2;
        if k_sq == 0.0 {
            return Complex64::new(0.0, 0.0);
        }
        let p1 = (k1 * k1 - k2 * k2) / k_sq;
        let mut p2 = 2.0 * k1 * k2 / k_sq;
        if policy == NyquistPolicy::ZeroP2 && ((nyq_x == Some(x)) != (nyq_y == Some(y))) {
            p2 = 0.0;
        }
        Complex64::new(p1, p2)
    })
}

impl KaiserSquires {
    /// A plan for `[ny][nx]` maps without padding (`ny, nx ≥ 1`; note the order, y first).
    pub fn new(ny: usize, nx: usize, policy: NyquistPolicy) -> Result<Self> {
        Self::build(ny, nx, policy, (ny, nx), PadPlacement::Corner, false)
    }

    /// A plan that embeds the `[ny][nx]` map in a zero array of shape `pad = (py, px)`
    /// (`py ≥ ny`, `px ≥ nx`), inverts there, and crops back (`docs/methods/reconstruction-2d.md`
    /// §2.4). Padding breaks unitarity: noise is no longer white, so its levels must come from
    /// Monte-Carlo.
    pub fn with_padding(
        ny: usize,
        nx: usize,
        policy: NyquistPolicy,
        pad: (usize, usize),
        placement: PadPlacement,
    ) -> Result<Self> {
        if pad.0 < ny || pad.1 < nx {
            return Err(Error::param(
                "pad",
                format!("{pad:?}"),
                &format!("padded shape must be ≥ the map shape ({ny}, {nx})"),
            ));
        }
        Self::build(ny, nx, policy, pad, placement, true)
    }

    fn build(
        ny: usize,
        nx: usize,
        policy: NyquistPolicy,
        (py, px): (usize, usize),
        placement: PadPlacement,
        padded: bool,
    ) -> Result<Self> {
        let fft = Fft2::new(py, px)?;
        let kernel = ks_kernel(py, px, policy);
        let scale = 1.0 / (py * px) as f64;
        let (oy, ox) = match placement {
            PadPlacement::Corner => (0, 0),
            PadPlacement::Centred => ((py - ny) / 2, (px - nx) / 2),
        };
        Ok(KaiserSquires {
            ny,
            nx,
            policy,
            py,
            px,
            oy,
            ox,
            padded: padded && (py, px) != (ny, nx),
            fft,
            kernel_scaled: kernel.iter().map(|d| d * scale).collect(),
            kernel,
        })
    }

    /// Map shape `(ny, nx)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.ny, self.nx)
    }

    /// FFT grid shape `(py, px)` (the map shape when not padded).
    pub fn fft_shape(&self) -> (usize, usize) {
        (self.py, self.px)
    }

    /// The Nyquist policy.
    pub fn policy(&self) -> NyquistPolicy {
        self.policy
    }

    /// Whether the plan zero-pads.
    pub fn is_padded(&self) -> bool {
        self.padded
    }

    /// The FFT plan on the FFT grid.
    pub fn fft(&self) -> &Fft2 {
        &self.fft
    }

    /// The kernel `D(k) = P1 + i P2` (policy applied, `D(0) = 0`) on the FFT grid, unshifted.
    /// Multiply an FFT by `D*` for shear → convergence, by `D` for convergence → shear.
    pub fn kernel(&self) -> ArrayView2<'_, Complex64> {
        self.kernel.view()
    }

    /// A workspace sized for this plan.
    pub fn workspace(&self) -> KsWorkspace {
        KsWorkspace {
            buf: vec![Complex64::new(0.0, 0.0); self.py * self.px],
            fft: self.fft.workspace(),
        }
    }

    /// Multiplies an FFT-grid spectrum (row-major, unshifted) in place by `D*` (`conjugate`)
    /// or `D`.
    pub fn apply_kernel_fourier(&self, spectrum: &mut [Complex64], conjugate: bool) -> Result<()> {
        if spectrum.len() != self.py * self.px {
            return Err(Error::Shape(format!(
                "spectrum has {} samples, the KS FFT grid is {} × {}",
                spectrum.len(),
                self.py,
                self.px
            )));
        }
        let k = self.kernel.as_slice().expect("standard layout");
        if conjugate {
            for (s, d) in spectrum.iter_mut().zip(k) {
                *s *= d.conj();
            }
        } else {
            for (s, d) in spectrum.iter_mut().zip(k) {
                *s *= d;
            }
        }
        Ok(())
    }

    fn check(&self, shape: &[usize], what: &str) -> Result<()> {
        if shape != [self.ny, self.nx] {
            return Err(Error::Shape(format!(
                "{what} has shape {shape:?}, the Kaiser–Squires plan expects [{}, {}]",
                self.ny, self.nx
            )));
        }
        Ok(())
    }

    /// Prepares the FFT-grid buffer (zeroed when padded) and returns it.
    fn buffer<'a>(&self, ws: &'a mut KsWorkspace) -> &'a mut [Complex64] {
        let len = self.py * self.px;
        if ws.buf.len() != len {
            ws.buf.clear();
            ws.buf.resize(len, Complex64::new(0.0, 0.0));
        }
        if self.padded {
            ws.buf.fill(Complex64::new(0.0, 0.0));
        }
        &mut ws.buf
    }

    /// The data row `y` of the FFT-grid buffer.
    #[inline]
    fn data_row<'a>(&self, buf: &'a [Complex64], y: usize) -> &'a [Complex64] {
        &buf[(y + self.oy) * self.px + self.ox..][..self.nx]
    }

    #[inline]
    fn data_row_mut<'a>(&self, buf: &'a mut [Complex64], y: usize) -> &'a mut [Complex64] {
        &mut buf[(y + self.oy) * self.px + self.ox..][..self.nx]
    }

    /// Loads `a + i b` into the buffer (row by row, plain slices where the inputs are
    /// contiguous rows).
    fn load_real(&self, ws: &mut KsWorkspace, a: ArrayView2<f64>, b: ArrayView2<f64>) {
        let buf = self.buffer(ws);
        for (y, (ra, rb)) in a.rows().into_iter().zip(b.rows()).enumerate() {
            let dst = self.data_row_mut(buf, y);
            match (ra.as_slice(), rb.as_slice()) {
                (Some(ra), Some(rb)) => {
                    for ((d, &u), &v) in dst.iter_mut().zip(ra).zip(rb) {
                        *d = Complex64::new(u, v);
                    }
                }
                _ => {
                    for ((d, &u), &v) in dst.iter_mut().zip(ra.iter()).zip(rb.iter()) {
                        *d = Complex64::new(u, v);
                    }
                }
            }
        }
    }

    /// Writes the real and imaginary parts of the buffer's data region.
    fn store_real(&self, ws: &KsWorkspace, mut re: ArrayViewMut2<f64>, mut im: ArrayViewMut2<f64>) {
        for (y, (mut rr, mut ri)) in re.rows_mut().into_iter().zip(im.rows_mut()).enumerate() {
            let src = self.data_row(&ws.buf, y);
            match (rr.as_slice_mut(), ri.as_slice_mut()) {
                (Some(rr), Some(ri)) => {
                    for ((r, i), c) in rr.iter_mut().zip(ri.iter_mut()).zip(src) {
                        *r = c.re;
                        *i = c.im;
                    }
                }
                _ => {
                    for ((r, i), c) in rr.iter_mut().zip(ri.iter_mut()).zip(src) {
                        *r = c.re;
                        *i = c.im;
                    }
                }
            }
        }
    }

    /// FFT, kernel (with the 1/N of the inverse folded in), unnormalised inverse FFT of the
    /// loaded buffer.
    fn filter(&self, ws: &mut KsWorkspace, conjugate: bool) -> Result<()> {
        self.fft.forward_slice(&mut ws.buf, &mut ws.fft)?;
        if conjugate {
            for (s, d) in ws.buf.iter_mut().zip(&self.kernel_scaled) {
                *s *= d.conj();
            }
        } else {
            for (s, d) in ws.buf.iter_mut().zip(&self.kernel_scaled) {
                *s *= d;
            }
        }
        self.fft
            .inverse_unnormalised_slice(&mut ws.buf, &mut ws.fft)
    }

    fn run_real(
        &self,
        a: ArrayView2<f64>,
        b: ArrayView2<f64>,
        out_re: ArrayViewMut2<f64>,
        out_im: ArrayViewMut2<f64>,
        ws: &mut KsWorkspace,
        conjugate: bool,
    ) -> Result<()> {
        self.check(a.shape(), "first input")?;
        self.check(b.shape(), "second input")?;
        self.check(out_re.shape(), "first output")?;
        self.check(out_im.shape(), "second output")?;
        self.load_real(ws, a, b);
        self.filter(ws, conjugate)?;
        self.store_real(ws, out_re, out_im);
        Ok(())
    }

    /// Shear → convergence (`docs/methods/reconstruction-2d.md` §2.1): `κ̂ = D* γ̂` with
    /// `γ = γ1 + iγ2`; `κ_E`, `κ_B` are the real and imaginary parts of the inverse FFT. Outputs
    /// are written into `kappa_e`, `kappa_b` (any layout); no allocation.
    pub fn shear_to_kappa_into(
        &self,
        gamma1: ArrayView2<f64>,
        gamma2: ArrayView2<f64>,
        kappa_e: ArrayViewMut2<f64>,
        kappa_b: ArrayViewMut2<f64>,
        ws: &mut KsWorkspace,
    ) -> Result<()> {
        self.run_real(gamma1, gamma2, kappa_e, kappa_b, ws, true)
    }

    /// Allocating form of [`KaiserSquires::shear_to_kappa_into`]: returns `(κ_E, κ_B)`.
    pub fn shear_to_kappa(
        &self,
        gamma1: ArrayView2<f64>,
        gamma2: ArrayView2<f64>,
    ) -> Result<(Array2<f64>, Array2<f64>)> {
        let mut ke = Array2::zeros((self.ny, self.nx));
        let mut kb = Array2::zeros((self.ny, self.nx));
        let mut ws = self.workspace();
        self.shear_to_kappa_into(gamma1, gamma2, ke.view_mut(), kb.view_mut(), &mut ws)?;
        Ok((ke, kb))
    }

    /// Convergence → shear (`docs/methods/reconstruction-2d.md` §2.2): `γ̂ = D κ̂` with
    /// `κ = κ_E + iκ_B`; `γ1`, `γ2` are the real and imaginary parts of the inverse FFT. The
    /// adjoint of [`KaiserSquires::shear_to_kappa_into`].
    pub fn kappa_to_shear_into(
        &self,
        kappa_e: ArrayView2<f64>,
        kappa_b: ArrayView2<f64>,
        gamma1: ArrayViewMut2<f64>,
        gamma2: ArrayViewMut2<f64>,
        ws: &mut KsWorkspace,
    ) -> Result<()> {
        self.run_real(kappa_e, kappa_b, gamma1, gamma2, ws, false)
    }

    /// Allocating form of [`KaiserSquires::kappa_to_shear_into`]: returns `(γ1, γ2)`.
    pub fn kappa_to_shear(
        &self,
        kappa_e: ArrayView2<f64>,
        kappa_b: ArrayView2<f64>,
    ) -> Result<(Array2<f64>, Array2<f64>)> {
        let mut g1 = Array2::zeros((self.ny, self.nx));
        let mut g2 = Array2::zeros((self.ny, self.nx));
        let mut ws = self.workspace();
        self.kappa_to_shear_into(kappa_e, kappa_b, g1.view_mut(), g2.view_mut(), &mut ws)?;
        Ok((g1, g2))
    }

    fn run_complex(
        &self,
        mut field: ArrayViewMut2<Complex64>,
        ws: &mut KsWorkspace,
        conjugate: bool,
    ) -> Result<()> {
        self.check(field.shape(), "complex field")?;
        let buf = self.buffer(ws);
        for (y, row) in field.rows().into_iter().enumerate() {
            let dst = self.data_row_mut(buf, y);
            match row.as_slice() {
                Some(src) => dst.copy_from_slice(src),
                None => {
                    for (d, &v) in dst.iter_mut().zip(row.iter()) {
                        *d = v;
                    }
                }
            }
        }
        self.filter(ws, conjugate)?;
        for (y, mut row) in field.rows_mut().into_iter().enumerate() {
            let src = self.data_row(&ws.buf, y);
            match row.as_slice_mut() {
                Some(dst) => dst.copy_from_slice(src),
                None => {
                    for (d, &v) in row.iter_mut().zip(src) {
                        *d = v;
                    }
                }
            }
        }
        Ok(())
    }

    /// In place, complex shear `γ1 + iγ2` → complex convergence `κ_E + iκ_B`
    /// (`κ = IFFT(D* FFT(γ))`, `docs/methods/reconstruction-2d.md` §2.1). For complex fields that
    /// are not of the form (real, real) — e.g. inside Wiener or GLIMPSE iterations — this is the
    /// linear operator `γ ↦ F⁻¹ D* F γ` itself.
    pub fn shear_to_kappa_complex(
        &self,
        field: ArrayViewMut2<Complex64>,
        ws: &mut KsWorkspace,
    ) -> Result<()> {
        self.run_complex(field, ws, true)
    }

    /// In place, complex convergence → complex shear (`γ = IFFT(D FFT(κ))`,
    /// `docs/methods/reconstruction-2d.md` §2.2); the adjoint (and, for `Complex` without padding,
    /// the inverse on zero-mean fields) of [`KaiserSquires::shear_to_kappa_complex`].
    pub fn kappa_to_shear_complex(
        &self,
        field: ArrayViewMut2<Complex64>,
        ws: &mut KsWorkspace,
    ) -> Result<()> {
        self.run_complex(field, ws, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fft2::Fft2;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use rand_pcg::Pcg64;
    use std::f64::consts::PI;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("reconstruction_2d_values.json")
    }

    fn grid(n: usize, f: impl Fn(f64, f64) -> f64) -> Array2<f64> {
        Array2::from_shape_fn((n, n), |(y, x)| f(x as f64, y as f64))
    }

    pub(crate) fn ks32() -> (Array2<f64>, Array2<f64>) {
        (
            grid(32, |x, y| {
                (2.0 * PI * x / 16.0).cos() * (2.0 * PI * y / 8.0).sin()
            }),
            grid(32, |x, y| {
                0.5 * (2.0 * PI * (x + y) / 32.0).sin() + 0.001 * x
            }),
        )
    }

    fn ks33() -> (Array2<f64>, Array2<f64>) {
        (
            grid(33, |x, y| {
                (2.0 * PI * x / 11.0).cos() * (2.0 * PI * y / 3.0).sin()
            }),
            grid(33, |x, y| {
                0.5 * (2.0 * PI * (x + 2.0 * y) / 33.0).sin() + 0.001 * x
            }),
        )
    }

    fn ks32_nyquist() -> (Array2<f64>, Array2<f64>) {
        (
            grid(32, |x, y| {
                (PI * x).cos() * (2.0 * PI * y / 8.0).sin()
                    + (2.0 * PI * x / 16.0).cos() * (2.0 * PI * y / 8.0).sin()
            }),
            grid(32, |x, y| {
                0.3 * (PI * y).cos() * (2.0 * PI * x / 16.0).cos()
            }),
        )
    }

    fn noise(ny: usize, nx: usize, seed: u64) -> Array2<f64> {
        let mut rng = Pcg64::seed_from_u64(seed);
        Array2::from_shape_fn((ny, nx), |_| StandardNormal.sample(&mut rng))
    }

    fn sumsq(a: &Array2<f64>) -> f64 {
        a.iter().map(|v| v * v).sum()
    }

    fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
        a.iter()
            .zip(b.iter())
            .fold(0.0f64, |m, (u, v)| m.max((u - v).abs()))
    }

    /// Checks a map against a JSON block: `sumsq` to 1e-12 relative, `v_Y_X` to 1e-12
    /// absolute (spec test 6; independent implementations agree to ≤ 1e-15).
    fn check_block(map: &Array2<f64>, block: &serde_json::Value, label: &str) {
        for (key, want) in block.as_object().unwrap() {
            let want = want.as_f64().unwrap();
            if key == "sumsq" {
                let got = sumsq(map);
                assert!(
                    (got - want).abs() <= 1e-12 * want,
                    "{label} sumsq {got} vs {want}"
                );
            } else if let Some(rest) = key.strip_prefix("v_") {
                let mut it = rest.split('_').map(|s| s.parse::<usize>().unwrap());
                let (y, x) = (it.next().unwrap(), it.next().unwrap());
                let got = map[[y, x]];
                assert!(
                    (got - want).abs() <= 1e-12,
                    "{label} {key}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn ks32_and_ks33_goldens_hold_for_both_policies() {
        let r = reference();
        for policy in [NyquistPolicy::Complex, NyquistPolicy::ZeroP2] {
            for (name, (g1, g2)) in [("ks32", ks32()), ("ks33", ks33())] {
                let n = g1.nrows();
                let ks = KaiserSquires::new(n, n, policy).unwrap();
                let (ke, kb) = ks.shear_to_kappa(g1.view(), g2.view()).unwrap();
                let block = &r["kaiser_squires"][name];
                check_block(&ke, &block["kappa_E"], &format!("{name} {policy:?} E"));
                check_block(&kb, &block["kappa_B"], &format!("{name} {policy:?} B"));
            }
        }
    }

    #[test]
    fn ks32_nyquist_goldens_differ_between_policies() {
        let r = &reference()["kaiser_squires"]["ks32_nyquist"];
        let (g1, g2) = ks32_nyquist();
        for (policy, key) in [
            (NyquistPolicy::Complex, "Complex"),
            (NyquistPolicy::ZeroP2, "ZeroP2"),
        ] {
            let ks = KaiserSquires::new(32, 32, policy).unwrap();
            let (ke, kb) = ks.shear_to_kappa(g1.view(), g2.view()).unwrap();
            check_block(&ke, &r[key]["kappa_E"], &format!("nyquist {key} E"));
            check_block(&kb, &r[key]["kappa_B"], &format!("nyquist {key} B"));
            let energy = sumsq(&ke) + sumsq(&kb);
            let want = r["energy"][format!("{key}_output_sum_sq")]
                .as_f64()
                .unwrap();
            assert!((energy - want).abs() <= 1e-12 * want, "{key} energy");
        }
    }

    /// lenspack's formulation, written from the definition: separate complex FFTs of γ1 and
    /// γ2 with the raw P1, P2, real parts of the inverses.
    fn zero_p2_by_separate_ffts(g1: &Array2<f64>, g2: &Array2<f64>) -> (Array2<f64>, Array2<f64>) {
        let (ny, nx) = g1.dim();
        let fft = Fft2::new(ny, nx).unwrap();
        let mut ws = fft.workspace();
        let to_c = |a: &Array2<f64>| a.mapv(|v| Complex64::new(v, 0.0));
        let (mut f1, mut f2) = (to_c(g1), to_c(g2));
        fft.forward(f1.view_mut(), &mut ws).unwrap();
        fft.forward(f2.view_mut(), &mut ws).unwrap();
        let raw = ks_kernel(ny, nx, NyquistPolicy::Complex);
        let mut e = Array2::from_shape_fn((ny, nx), |i| raw[i].re * f1[i] + raw[i].im * f2[i]);
        let mut b = Array2::from_shape_fn((ny, nx), |i| raw[i].re * f2[i] - raw[i].im * f1[i]);
        fft.inverse(e.view_mut(), &mut ws).unwrap();
        fft.inverse(b.view_mut(), &mut ws).unwrap();
        (e.mapv(|v| v.re), b.mapv(|v| v.re))
    }

    #[test]
    fn zero_p2_equals_separate_real_ffts() {
        // The modified-kernel single FFT and the two-FFT definition differ only by rounding
        // (≤ a few ε × Σ|γ| / N ~ 1e-15 on unit noise).
        for &(ny, nx) in &[(16usize, 16usize), (12, 9), (9, 10), (15, 15)] {
            let (g1, g2) = (noise(ny, nx, 1), noise(ny, nx, 2));
            let ks = KaiserSquires::new(ny, nx, NyquistPolicy::ZeroP2).unwrap();
            let (ke, kb) = ks.shear_to_kappa(g1.view(), g2.view()).unwrap();
            let (we, wb) = zero_p2_by_separate_ffts(&g1, &g2);
            assert!(max_abs_diff(&ke, &we) < 1e-13, "{ny}x{nx} E");
            assert!(max_abs_diff(&kb, &wb) < 1e-13, "{ny}x{nx} B");
        }
    }

    #[test]
    fn ks_inverse_is_exact_on_even_and_odd_grids() {
        // Complex policy: D D* = 1 for k ≠ 0, so KS⁻¹(KS(γ)) = γ − mean(γ) up to FFT rounding
        // (~ε log N per pass, ≪ 1e-13 on unit noise) — spec test 7.
        for &(ny, nx) in &[(32usize, 32usize), (33, 33), (20, 31), (64, 64)] {
            let ks = KaiserSquires::new(ny, nx, NyquistPolicy::Complex).unwrap();
            let (g1, g2) = (noise(ny, nx, 3), noise(ny, nx, 4));
            let (ke, kb) = ks.shear_to_kappa(g1.view(), g2.view()).unwrap();
            let (r1, r2) = ks.kappa_to_shear(ke.view(), kb.view()).unwrap();
            let c1 = &g1 - g1.mean().unwrap();
            let c2 = &g2 - g2.mean().unwrap();
            assert!(max_abs_diff(&r1, &c1) < 1e-13, "{ny}x{nx}");
            assert!(max_abs_diff(&r2, &c2) < 1e-13, "{ny}x{nx}");
            // Parseval: |D| = 1 off k = 0 ⇒ Σ|κ|² = Σ|γ − mean γ|² (relative rounding ~1e-15).
            let lhs = sumsq(&ke) + sumsq(&kb);
            let rhs = sumsq(&c1) + sumsq(&c2);
            assert!((lhs - rhs).abs() < 1e-12 * rhs, "Parseval {ny}x{nx}");
            // zero mean (mass-sheet degeneracy), spec: 1e-14
            assert!(ke.mean().unwrap().abs() < 1e-14 && kb.mean().unwrap().abs() < 1e-14);
        }
    }

    #[test]
    fn zero_p2_is_not_unitary_on_even_grids() {
        // `docs/methods/reconstruction-2d.md` §2.3: round-trip errors of 0.1–0.4 on white unit
        // noise, on the Nyquist lines.
        let ks = KaiserSquires::new(32, 32, NyquistPolicy::ZeroP2).unwrap();
        let (g1, g2) = (noise(32, 32, 5), noise(32, 32, 6));
        let (ke, kb) = ks.shear_to_kappa(g1.view(), g2.view()).unwrap();
        let (r1, _) = ks.kappa_to_shear(ke.view(), kb.view()).unwrap();
        let c1 = &g1 - g1.mean().unwrap();
        assert!(max_abs_diff(&r1, &c1) > 0.05);
    }

    #[test]
    fn zero_p2_equals_complex_on_odd_grids() {
        for &(ny, nx) in &[(33usize, 33usize), (15, 21)] {
            let (g1, g2) = (noise(ny, nx, 7), noise(ny, nx, 8));
            let a = KaiserSquires::new(ny, nx, NyquistPolicy::Complex).unwrap();
            let b = KaiserSquires::new(ny, nx, NyquistPolicy::ZeroP2).unwrap();
            let (ae, ab) = a.shear_to_kappa(g1.view(), g2.view()).unwrap();
            let (be, bb) = b.shear_to_kappa(g1.view(), g2.view()).unwrap();
            // Same kernel (no Nyquist index on odd axes): bitwise-identical arithmetic.
            assert!(max_abs_diff(&ae, &be) < 1e-15 && max_abs_diff(&ab, &bb) < 1e-15);
        }
    }

    #[test]
    fn tangential_shear_is_positive_around_a_blob() {
        let r = &reference()["kaiser_squires"]["blob65_inverse"];
        let ke = grid(65, |x, y| {
            (-((x - 32.0).powi(2) + (y - 32.0).powi(2)) / (2.0 * 9.0)).exp()
        });
        let kb = Array2::zeros((65, 65));
        let ks = KaiserSquires::new(65, 65, NyquistPolicy::Complex).unwrap();
        let (g1, g2) = ks.kappa_to_shear(ke.view(), kb.view()).unwrap();
        for (key, map, y, x) in [
            ("gamma1_v_32_42", &g1, 32, 42),
            ("gamma1_v_42_32", &g1, 42, 32),
            ("gamma2_v_42_42", &g2, 42, 42),
            ("gamma2_v_42_22", &g2, 42, 22),
        ] {
            let want = r[key].as_f64().unwrap();
            assert!((map[[y, x]] - want).abs() <= 1e-12, "{key}");
        }
        // γ_t = −(γ1 cos 2φ + γ2 sin 2φ) > 0 on a ring of radius 6–12 px around (32, 32).
        for ((y, x), &a) in g1.indexed_iter() {
            let (dx, dy) = (x as f64 - 32.0, y as f64 - 32.0);
            let rr = dx.hypot(dy);
            if (6.0..=12.0).contains(&rr) {
                let phi = dy.atan2(dx);
                let gt = -(a * (2.0 * phi).cos() + g2[[y, x]] * (2.0 * phi).sin());
                assert!(gt > 0.0, "γ_t ≤ 0 at ({y}, {x})");
            }
        }
    }

    #[test]
    fn ks_is_linear() {
        let ks = KaiserSquires::new(24, 18, NyquistPolicy::ZeroP2).unwrap();
        let (a1, a2, b1, b2) = (
            noise(24, 18, 1),
            noise(24, 18, 2),
            noise(24, 18, 3),
            noise(24, 18, 4),
        );
        let (ae, ab) = ks.shear_to_kappa(a1.view(), a2.view()).unwrap();
        let (be, bb) = ks.shear_to_kappa(b1.view(), b2.view()).unwrap();
        let (ce, cb) = ks
            .shear_to_kappa((&a1 * 2.0 + &b1).view(), (&a2 * 2.0 + &b2).view())
            .unwrap();
        assert!(max_abs_diff(&ce, &(&ae * 2.0 + &be)) < 1e-13);
        assert!(max_abs_diff(&cb, &(&ab * 2.0 + &bb)) < 1e-13);
    }

    #[test]
    fn complex_variants_equal_the_real_ones() {
        let ks = KaiserSquires::new(16, 20, NyquistPolicy::Complex).unwrap();
        let mut ws = ks.workspace();
        let (g1, g2) = (noise(16, 20, 9), noise(16, 20, 10));
        let (ke, kb) = ks.shear_to_kappa(g1.view(), g2.view()).unwrap();
        let mut f = Array2::from_shape_fn((16, 20), |i| Complex64::new(g1[i], g2[i]));
        ks.shear_to_kappa_complex(f.view_mut(), &mut ws).unwrap();
        assert_eq!(f.mapv(|c| c.re), ke);
        assert_eq!(f.mapv(|c| c.im), kb);
        ks.kappa_to_shear_complex(f.view_mut(), &mut ws).unwrap();
        let (r1, r2) = ks.kappa_to_shear(ke.view(), kb.view()).unwrap();
        assert_eq!(f.mapv(|c| c.re), r1);
        assert_eq!(f.mapv(|c| c.im), r2);
    }

    #[test]
    fn padding_to_the_same_shape_changes_nothing_and_padding_crops() {
        let (g1, g2) = ks32();
        let plain = KaiserSquires::new(32, 32, NyquistPolicy::Complex).unwrap();
        let same = KaiserSquires::with_padding(
            32,
            32,
            NyquistPolicy::Complex,
            (32, 32),
            PadPlacement::Centred,
        )
        .unwrap();
        assert!(!same.is_padded());
        assert_eq!(
            plain.shear_to_kappa(g1.view(), g2.view()).unwrap(),
            same.shear_to_kappa(g1.view(), g2.view()).unwrap()
        );
        let padded = KaiserSquires::with_padding(
            32,
            32,
            NyquistPolicy::Complex,
            (64, 48),
            PadPlacement::Corner,
        )
        .unwrap();
        let (ke, _) = padded.shear_to_kappa(g1.view(), g2.view()).unwrap();
        assert_eq!(ke.dim(), (32, 32));
        assert!(max_abs_diff(&ke, &plain.shear_to_kappa(g1.view(), g2.view()).unwrap().0) > 1e-3);
        assert!(KaiserSquires::with_padding(
            32,
            32,
            NyquistPolicy::Complex,
            (16, 64),
            PadPlacement::Corner
        )
        .is_err());
        let p: KsParams = serde_json::from_str(
            r#"{"nyquist": "zero_p2", "pad": [64, 64], "placement": "centred"}"#,
        )
        .unwrap();
        assert_eq!(p.plan(32, 32).unwrap().fft_shape(), (64, 64));
    }

    #[test]
    fn plan_is_send_and_sync() {
        fn assert_send_sync<T: Send + Sync>() {}
        assert_send_sync::<KaiserSquires>();
        assert_send_sync::<KsWorkspace>();
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// ⟨KS γ, κ⟩ = ⟨γ, KSᵀ κ⟩ with KSᵀ = kappa_to_shear, real inner products over both
        /// components; every policy, padded or not. Rounding of the two O(N) sums of O(1)
        /// products: 1e-12 of Σ|products| is a safe bound.
        #[test]
        fn ks_adjoint_matches_inner_product(
            ny in 2usize..14, nx in 2usize..14, seed in 0u64..1000,
            zero_p2 in any::<bool>(), pad in 0usize..3, centred in any::<bool>(),
        ) {
            let policy = if zero_p2 { NyquistPolicy::ZeroP2 } else { NyquistPolicy::Complex };
            let placement = if centred { PadPlacement::Centred } else { PadPlacement::Corner };
            let ks = KaiserSquires::with_padding(ny, nx, policy, (ny + pad, nx + 2 * pad), placement).unwrap();
            let (g1, g2) = (noise(ny, nx, seed), noise(ny, nx, seed + 1));
            let (k1, k2) = (noise(ny, nx, seed + 2), noise(ny, nx, seed + 3));
            let (ae, ab) = ks.shear_to_kappa(g1.view(), g2.view()).unwrap();
            let (t1, t2) = ks.kappa_to_shear(k1.view(), k2.view()).unwrap();
            let dot = |a: &Array2<f64>, b: &Array2<f64>| a.iter().zip(b.iter()).map(|(u, v)| u * v).sum::<f64>();
            let absdot = |a: &Array2<f64>, b: &Array2<f64>| a.iter().zip(b.iter()).map(|(u, v)| (u * v).abs()).sum::<f64>();
            let lhs = dot(&ae, &k1) + dot(&ab, &k2);
            let rhs = dot(&g1, &t1) + dot(&g2, &t2);
            let scale = absdot(&ae, &k1) + absdot(&ab, &k2) + absdot(&g1, &t1) + absdot(&g2, &t2);
            prop_assert!((lhs - rhs).abs() <= 1e-12 * scale, "{} vs {}", lhs, rhs);
        }
    }
}
