//! The straightforward forward operator of the binned 3D lensing model and its adjoint, with
//! FFTs (`docs/methods/glimpse.md` §4): (Rδ)_i = P(Σ_ℓ Q_iℓ δ_ℓ), (R†g)_ℓ = Σ_i Q_iℓ κ_E[g_i], and
//! the weighted data term f(δ) = ½ Σ_i Σ_θ W_i(θ) |γ_i(θ) − (Rδ)_i(θ)|².

use ndarray::{Array2, Array3, ArrayView3, ArrayViewMut3, Axis};
use num_complex::Complex64;
use wlmap_core::{Error, NoiseSigma, Result, ShearMaps};
use wlmap_fourier::{KaiserSquires, KsWorkspace, NyquistPolicy};

/// Inverse-variance weights W_i(θ) = 1/σ_i(θ)² of the shear components (0 = masked).
#[derive(Debug, Clone, PartialEq)]
pub enum Weights {
    /// The same weight at every pixel of a bin.
    PerBin(Vec<f64>),
    /// `[bin][y][x]`.
    PerPixel(Array3<f64>),
}

impl Weights {
    /// W = σ⁻² from the data's noise (σ = ∞ gives 0).
    pub fn from_noise(noise: &NoiseSigma) -> Weights {
        match noise {
            NoiseSigma::PerBin(s) => Weights::PerBin(s.iter().map(|v| 1.0 / (v * v)).collect()),
            NoiseSigma::PerPixel(a) => {
                Weights::PerPixel(a.mapv(|v| if v.is_finite() { 1.0 / (v * v) } else { 0.0 }))
            }
        }
    }

    /// Weight of bin `b` at flat pixel index `p`.
    #[inline]
    pub fn at(&self, b: usize, p: usize) -> f64 {
        match self {
            Weights::PerBin(w) => w[b],
            Weights::PerPixel(a) => a
                .index_axis(Axis(0), b)
                .as_slice()
                .expect("standard layout")[p],
        }
    }
}

/// The complex shear γ1 + iγ2 of the data, `[bin][y][x]`, with masked values (σ = ∞, which
/// may hold any number) set to 0 so that they cannot leak through a zero weight as NaN.
pub fn complex_shear(data: &ShearMaps) -> Array3<Complex64> {
    let mut g = Array3::from_shape_fn(data.gamma1.dim(), |(b, y, x)| {
        Complex64::new(data.gamma1[[b, y, x]], data.gamma2[[b, y, x]])
    });
    if let NoiseSigma::PerPixel(s) = &data.noise {
        ndarray::Zip::from(&mut g).and(s).for_each(|v, &sig| {
            if !sig.is_finite() {
                *v = Complex64::new(0.0, 0.0);
            }
        });
    }
    g
}

/// R with per-bin or per-pixel weights on a periodic grid (`Complex` Nyquist policy, no
/// padding). Immutable and shareable; scratch lives in an [`OperatorWorkspace`].
#[derive(Debug, Clone)]
pub struct FftOperator {
    ks: KaiserSquires,
    q: Array2<f64>,
    weights: Weights,
    ny: usize,
    nx: usize,
}

/// Scratch of an [`FftOperator`]: the KS workspace, one complex map and one real map.
#[derive(Debug, Clone)]
pub struct OperatorWorkspace {
    ks: KsWorkspace,
    buf: Array2<Complex64>,
    kappa: Vec<f64>,
}

impl FftOperator {
    /// An operator for `[ny][nx]` maps, efficiency `q` (`[bin][plane]`) and weights.
    pub fn new(ny: usize, nx: usize, q: Array2<f64>, weights: Weights) -> Result<Self> {
        let n_bins = q.nrows();
        match &weights {
            Weights::PerBin(w) if w.len() != n_bins => {
                return Err(Error::Shape(format!(
                    "{} weights for {} bins",
                    w.len(),
                    n_bins
                )))
            }
            Weights::PerPixel(a) if a.dim() != (n_bins, ny, nx) => {
                return Err(Error::Shape(format!(
                    "per-pixel weights have shape {:?}, expected ({n_bins}, {ny}, {nx})",
                    a.dim()
                )))
            }
            _ => {}
        }
        Ok(FftOperator {
            ks: KaiserSquires::new(ny, nx, NyquistPolicy::Complex)?,
            q,
            weights,
            ny,
            nx,
        })
    }

    /// The same operator with other weights.
    pub fn with_weights(&self, weights: Weights) -> Result<Self> {
        FftOperator::new(self.ny, self.nx, self.q.clone(), weights)
    }

    /// A workspace for this operator.
    pub fn workspace(&self) -> OperatorWorkspace {
        OperatorWorkspace {
            ks: self.ks.workspace(),
            buf: Array2::zeros((self.ny, self.nx)),
            kappa: vec![0.0; self.ny * self.nx],
        }
    }

    /// The weights.
    pub fn weights(&self) -> &Weights {
        &self.weights
    }

    fn n_bins(&self) -> usize {
        self.q.nrows()
    }

    fn n_planes(&self) -> usize {
        self.q.ncols()
    }

    /// κ_i = Σ_ℓ Q_iℓ δ_ℓ into `ws.kappa`, skipping planes flagged empty.
    fn mix_planes(&self, i: usize, delta: &[f64], nonzero: &[bool], ws: &mut OperatorWorkspace) {
        let npix = self.ny * self.nx;
        ws.kappa.fill(0.0);
        for (l, plane) in delta.chunks_exact(npix).enumerate() {
            let c = self.q[[i, l]];
            if !nonzero[l] || c == 0.0 {
                continue;
            }
            for (k, &d) in ws.kappa.iter_mut().zip(plane) {
                *k += c * d;
            }
        }
    }

    /// out_ℓ += Q_iℓ Re(buf) for every plane (the real part is first copied into a contiguous
    /// buffer so that the plane updates are plain vectorisable axpys).
    fn scatter_planes(&self, i: usize, out: &mut [f64], ws: &mut OperatorWorkspace) {
        let npix = self.ny * self.nx;
        let buf = ws.buf.as_slice().expect("standard layout");
        for (k, z) in ws.kappa.iter_mut().zip(buf) {
            *k = z.re;
        }
        for (l, plane) in out.chunks_exact_mut(npix).enumerate() {
            let c = self.q[[i, l]];
            if c == 0.0 {
                continue;
            }
            for (o, &k) in plane.iter_mut().zip(&ws.kappa) {
                *o += c * k;
            }
        }
    }

    fn check_delta(&self, shape: &[usize]) -> Result<()> {
        if shape != [self.n_planes(), self.ny, self.nx] {
            return Err(Error::Shape(format!(
                "δ has shape {shape:?}, expected [{}, {}, {}]",
                self.n_planes(),
                self.ny,
                self.nx
            )));
        }
        Ok(())
    }

    fn check_shear(&self, shape: &[usize]) -> Result<()> {
        if shape != [self.n_bins(), self.ny, self.nx] {
            return Err(Error::Shape(format!(
                "shear has shape {shape:?}, expected [{}, {}, {}]",
                self.n_bins(),
                self.ny,
                self.nx
            )));
        }
        Ok(())
    }

    /// (Rδ)_i = IFFT[D · FFT(Σ_ℓ Q_iℓ δ_ℓ)] for every bin (`docs/methods/glimpse.md` §4).
    pub fn forward(
        &self,
        delta: ArrayView3<f64>,
        mut out: ArrayViewMut3<Complex64>,
        ws: &mut OperatorWorkspace,
    ) -> Result<()> {
        self.check_delta(delta.shape())?;
        self.check_shear(out.shape())?;
        let delta = delta.as_standard_layout();
        let d = delta.as_slice().expect("standard layout");
        let nonzero = vec![true; self.n_planes()];
        for i in 0..self.n_bins() {
            self.mix_planes(i, d, &nonzero, ws);
            for (z, &k) in ws.buf.iter_mut().zip(&ws.kappa) {
                *z = Complex64::new(k, 0.0);
            }
            self.ks
                .kappa_to_shear_complex(ws.buf.view_mut(), &mut ws.ks)?;
            out.index_axis_mut(Axis(0), i).assign(&ws.buf);
        }
        Ok(())
    }

    /// (R†g)_ℓ = Σ_i Q_iℓ κ_E[g_i], κ_E[g] = Re IFFT[D* FFT(g)]: the adjoint of
    /// [`FftOperator::forward`] for the real inner product ⟨a, b⟩ = Re Σ a b̄. With
    /// `weighted`, g is first multiplied by W (then this is b = R†Wγ).
    pub fn adjoint(
        &self,
        g: ArrayView3<Complex64>,
        mut out: ArrayViewMut3<f64>,
        weighted: bool,
        ws: &mut OperatorWorkspace,
    ) -> Result<()> {
        self.check_shear(g.shape())?;
        self.check_delta(out.shape())?;
        out.fill(0.0);
        let o = out
            .as_slice_mut()
            .ok_or_else(|| Error::Shape("δ output must be contiguous".into()))?;
        for i in 0..self.n_bins() {
            ws.buf.assign(&g.index_axis(Axis(0), i));
            if weighted {
                self.apply_weight(i, ws);
            }
            self.ks
                .shear_to_kappa_complex(ws.buf.view_mut(), &mut ws.ks)?;
            self.scatter_planes(i, o, ws);
        }
        Ok(())
    }

    fn apply_weight(&self, i: usize, ws: &mut OperatorWorkspace) {
        match &self.weights {
            Weights::PerBin(w) => {
                let wi = w[i];
                ws.buf.mapv_inplace(|z| z * wi);
            }
            Weights::PerPixel(a) => {
                ndarray::Zip::from(&mut ws.buf)
                    .and(&a.index_axis(Axis(0), i))
                    .for_each(|z, &w| *z *= w);
            }
        }
    }

    /// R†WRδ, the Hessian of the data term applied to δ (planes that are identically zero
    /// are skipped).
    pub fn normal_apply(
        &self,
        delta: ArrayView3<f64>,
        mut out: ArrayViewMut3<f64>,
        ws: &mut OperatorWorkspace,
    ) -> Result<()> {
        self.check_delta(delta.shape())?;
        self.check_delta(out.shape())?;
        let delta = delta.as_standard_layout();
        let d = delta.as_slice().expect("standard layout");
        let npix = self.ny * self.nx;
        let nonzero: Vec<bool> = d
            .chunks_exact(npix)
            .map(|p| p.iter().any(|&v| v != 0.0))
            .collect();
        out.fill(0.0);
        let o = out
            .as_slice_mut()
            .ok_or_else(|| Error::Shape("δ output must be contiguous".into()))?;
        if !nonzero.iter().any(|&b| b) {
            return Ok(());
        }
        for i in 0..self.n_bins() {
            self.mix_planes(i, d, &nonzero, ws);
            for (z, &k) in ws.buf.iter_mut().zip(&ws.kappa) {
                *z = Complex64::new(k, 0.0);
            }
            self.ks
                .kappa_to_shear_complex(ws.buf.view_mut(), &mut ws.ks)?;
            self.apply_weight(i, ws);
            self.ks
                .shear_to_kappa_complex(ws.buf.view_mut(), &mut ws.ks)?;
            self.scatter_planes(i, o, ws);
        }
        Ok(())
    }

    /// Σ_i Σ_θ W_i(θ) |g_i(θ)|².
    pub fn weighted_norm2(&self, g: ArrayView3<Complex64>) -> f64 {
        match &self.weights {
            Weights::PerBin(w) => g
                .axis_iter(Axis(0))
                .zip(w)
                .map(|(plane, &wi)| wi * plane.iter().map(|z| z.norm_sqr()).sum::<f64>())
                .sum(),
            Weights::PerPixel(a) => g.iter().zip(a.iter()).map(|(z, &w)| w * z.norm_sqr()).sum(),
        }
    }

    /// f(δ) = ½ Σ_i Σ_θ W_i(θ) |γ_i(θ) − (Rδ)_i(θ)|² (`docs/methods/glimpse.md` §4).
    pub fn data_term(
        &self,
        delta: ArrayView3<f64>,
        gamma: ArrayView3<Complex64>,
        ws: &mut OperatorWorkspace,
    ) -> Result<f64> {
        self.check_shear(gamma.shape())?;
        let mut r = Array3::<Complex64>::zeros(gamma.raw_dim());
        self.forward(delta, r.view_mut(), ws)?;
        r.zip_mut_with(&gamma, |a, &g| *a = g - *a);
        Ok(0.5 * self.weighted_norm2(r.view()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use rand_pcg::Pcg64;

    fn random_q(nb: usize, nl: usize, rng: &mut Pcg64) -> Array2<f64> {
        Array2::from_shape_fn((nb, nl), |_| {
            let v: f64 = StandardNormal.sample(rng);
            1e-2 * v.abs()
        })
    }

    fn random_real(shape: (usize, usize, usize), rng: &mut Pcg64) -> Array3<f64> {
        Array3::from_shape_fn(shape, |_| StandardNormal.sample(rng))
    }

    fn random_complex(shape: (usize, usize, usize), rng: &mut Pcg64) -> Array3<Complex64> {
        Array3::from_shape_fn(shape, |_| {
            Complex64::new(StandardNormal.sample(rng), StandardNormal.sample(rng))
        })
    }

    #[test]
    fn forward_adjoint_inner_products_agree() {
        // ⟨Rδ, g⟩ = ⟨δ, R†g⟩: both sides are sums of ~10⁴ terms of size ~1 computed through
        // FFTs, so rounding is ~10⁻¹⁵ relative; 10⁻¹² leaves a wide margin.
        let mut rng = Pcg64::seed_from_u64(11);
        let (nb, nl, ny, nx) = (4, 3, 16, 12);
        let q = random_q(nb, nl, &mut rng);
        let w = Weights::PerPixel(Array3::from_shape_fn((nb, ny, nx), |(b, y, x)| {
            if (b + y + x) % 7 == 0 {
                0.0
            } else {
                1.0 + 0.1 * b as f64
            }
        }));
        let op = FftOperator::new(ny, nx, q, w).unwrap();
        let mut ws = op.workspace();
        for _ in 0..3 {
            let d = random_real((nl, ny, nx), &mut rng);
            let g = random_complex((nb, ny, nx), &mut rng);
            let mut rd = Array3::zeros((nb, ny, nx));
            op.forward(d.view(), rd.view_mut(), &mut ws).unwrap();
            let mut rg = Array3::zeros((nl, ny, nx));
            op.adjoint(g.view(), rg.view_mut(), false, &mut ws).unwrap();
            let lhs: f64 = rd
                .iter()
                .zip(g.iter())
                .map(|(a, b)| (a * b.conj()).re)
                .sum();
            let rhs: f64 = d.iter().zip(rg.iter()).map(|(a, b)| a * b).sum();
            assert!(
                (lhs - rhs).abs() <= 1e-12 * lhs.abs().max(rhs.abs()),
                "{lhs} {rhs}"
            );
            // R†WR is symmetric: ⟨R†WR x, y⟩ = ⟨x, R†WR y⟩.
            let e = random_real((nl, ny, nx), &mut rng);
            let mut nd = Array3::zeros((nl, ny, nx));
            let mut ne = Array3::zeros((nl, ny, nx));
            op.normal_apply(d.view(), nd.view_mut(), &mut ws).unwrap();
            op.normal_apply(e.view(), ne.view_mut(), &mut ws).unwrap();
            let a: f64 = nd.iter().zip(e.iter()).map(|(x, y)| x * y).sum();
            let b: f64 = d.iter().zip(ne.iter()).map(|(x, y)| x * y).sum();
            assert!((a - b).abs() <= 1e-12 * a.abs().max(b.abs()));
        }
    }

    #[test]
    fn masked_shear_values_are_ignored() {
        let g1 = Array3::from_elem((1, 4, 4), f64::NAN);
        let mut s = Array3::from_elem((1, 4, 4), f64::INFINITY);
        s[[0, 0, 0]] = 0.3;
        let mut g1b = g1.clone();
        g1b[[0, 0, 0]] = 0.1;
        let data = ShearMaps::new(g1b, Array3::zeros((1, 4, 4)), NoiseSigma::PerPixel(s)).unwrap();
        let g = complex_shear(&data);
        assert!(g.iter().all(|z| z.re.is_finite()));
        assert_eq!(g[[0, 0, 0]].re, 0.1);
        let _ = g1;
    }
}
