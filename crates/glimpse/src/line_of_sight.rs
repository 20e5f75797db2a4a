//! The line-of-sight algebra of the binned 3D lensing model (`docs/methods/glimpse.md` §3.4, §5,
//! §14): the normal matrix M = QᵀS⁻¹Q, its eigen-decomposition (equivalently the SVD of S^{-1/2}Q),
//! λ_max(M) and the per-plane diagonal.

use crate::symmetric_eigen::symmetric_eigen;
use ndarray::Array2;

/// Q (bins × planes) with the per-bin noise, and everything derived from them that does not
/// depend on the sky: M = QᵀS⁻¹Q (S = diag σ_i², σ_i the per-component pixel noise of bin i),
/// its eigenvalues and eigenvectors.
#[derive(Debug, Clone)]
pub struct LineOfSight {
    q: Array2<f64>,
    inv_var: Vec<f64>,
    n_lp: usize,
    m: Vec<f64>,
    eigenvalues: Vec<f64>,
    eigenvectors: Vec<f64>,
}

impl LineOfSight {
    /// Builds M_ℓℓ' = Σ_i Q_iℓ Q_iℓ' / σ_i² and its eigen-decomposition. `sigma[i]` is the
    /// per-component noise of bin i (finite, > 0).
    pub fn new(q: Array2<f64>, sigma: &[f64]) -> Self {
        let (n_bins, n_lp) = q.dim();
        assert_eq!(sigma.len(), n_bins, "one σ per bin");
        let inv_var: Vec<f64> = sigma.iter().map(|s| 1.0 / (s * s)).collect();
        let mut m = vec![0.0; n_lp * n_lp];
        for l in 0..n_lp {
            for k in l..n_lp {
                let v: f64 = (0..n_bins)
                    .map(|i| q[[i, l]] * q[[i, k]] * inv_var[i])
                    .sum();
                m[l * n_lp + k] = v;
                m[k * n_lp + l] = v;
            }
        }
        let (eigenvalues, eigenvectors) = symmetric_eigen(&m, n_lp);
        LineOfSight {
            q,
            inv_var,
            n_lp,
            m,
            eigenvalues,
            eigenvectors,
        }
    }

    /// Number of lens planes.
    pub fn n_planes(&self) -> usize {
        self.n_lp
    }

    /// Number of source bins.
    pub fn n_bins(&self) -> usize {
        self.q.nrows()
    }

    /// The efficiency matrix Q, `[bin][plane]`.
    pub fn efficiency(&self) -> &Array2<f64> {
        &self.q
    }

    /// 1/σ_i² per bin.
    pub fn inverse_variances(&self) -> &[f64] {
        &self.inv_var
    }

    /// M row-major, `n_planes × n_planes`.
    pub fn normal_matrix(&self) -> &[f64] {
        &self.m
    }

    /// M_ℓk.
    #[inline]
    pub fn m(&self, l: usize, k: usize) -> f64 {
        self.m[l * self.n_lp + k]
    }

    /// Eigenvalues of M, ascending (the squared singular values of S^{-1/2}Q).
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// Eigenvectors of M (row-major, column k belongs to `eigenvalues()[k]`): the right
    /// singular vectors V of S^{-1/2}Q.
    pub fn eigenvectors(&self) -> &[f64] {
        &self.eigenvectors
    }

    /// λ_max(M): the Lipschitz constant L = ‖W^{1/2}R‖² of the data term under the fast-path
    /// conditions (the mean mode has zero gain, `docs/methods/glimpse.md` §8.1).
    pub fn lambda_max(&self) -> f64 {
        *self.eigenvalues.last().expect("at least one plane")
    }

    /// sqrt(M_ℓℓ) per plane: the pixel noise of plane ℓ of R†Wn for white noise n
    /// (`docs/methods/glimpse.md` §7.1).
    pub fn sqrt_diagonal(&self) -> Vec<f64> {
        (0..self.n_lp).map(|l| self.m(l, l).sqrt()).collect()
    }

    /// Number of singular values σ_k of S^{-1/2}Q above `rcond · σ_max` (σ_k² = eigenvalues
    /// of M): how many line-of-sight modes the data constrain at that relative precision.
    pub fn effective_rank(&self, rcond: f64) -> usize {
        let smax = self.lambda_max().max(0.0).sqrt();
        self.eigenvalues
            .iter()
            .filter(|&&l| l.max(0.0).sqrt() > rcond * smax)
            .count()
    }

    /// κ_i(θ) = Σ_ℓ Q_iℓ δ_ℓ(θ): planes `[plane][pixel]` → bins `[bin][pixel]` (flat slices
    /// of `npix` values per plane/bin).
    pub fn planes_to_bins(&self, npix: usize, delta: &[f64], kappa: &mut [f64]) {
        for (i, k) in kappa.chunks_exact_mut(npix).enumerate() {
            k.fill(0.0);
            for (l, d) in delta.chunks_exact(npix).enumerate() {
                let c = self.q[[i, l]];
                for (kv, &dv) in k.iter_mut().zip(d) {
                    *kv += c * dv;
                }
            }
        }
    }

    /// δ_ℓ(θ) = Σ_i Q_iℓ κ_i(θ): the adjoint of [`LineOfSight::planes_to_bins`].
    pub fn bins_to_planes(&self, npix: usize, kappa: &[f64], delta: &mut [f64]) {
        for (l, d) in delta.chunks_exact_mut(npix).enumerate() {
            d.fill(0.0);
            for (i, k) in kappa.chunks_exact(npix).enumerate() {
                let c = self.q[[i, l]];
                for (dv, &kv) in d.iter_mut().zip(k) {
                    *dv += c * kv;
                }
            }
        }
    }

    /// First plane whose column of Q is identically zero (a plane no bin can see).
    pub fn blind_plane(&self) -> Option<usize> {
        (0..self.n_lp).find(|&l| self.q.column(l).iter().all(|&v| v == 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_matrix_is_q_transpose_s_inverse_q_and_its_spectrum_is_consistent() {
        let q = Array2::from_shape_fn((5, 3), |(i, l)| {
            ((i + 1) * (l + 2)) as f64 * 1e-3 + (i * l) as f64 * 1e-4
        });
        let sigma = [0.2, 0.25, 0.3, 0.25, 0.2];
        let los = LineOfSight::new(q.clone(), &sigma);
        for l in 0..3 {
            for k in 0..3 {
                let direct: f64 = (0..5)
                    .map(|i| q[[i, l]] * q[[i, k]] / (sigma[i] * sigma[i]))
                    .sum();
                assert!((los.m(l, k) - direct).abs() <= 1e-15 * direct.abs());
            }
        }
        // trace = Σ eigenvalues (exact arithmetic identity; rounding ~ 1e-16 relative).
        let tr: f64 = (0..3).map(|l| los.m(l, l)).sum();
        let se: f64 = los.eigenvalues().iter().sum();
        assert!((tr - se).abs() < 1e-13 * tr);
        assert_eq!(los.blind_plane(), None);
    }

    #[test]
    fn a_plane_without_efficiency_is_reported() {
        let mut q = Array2::from_elem((4, 3), 1e-3);
        q.column_mut(2).fill(0.0);
        let los = LineOfSight::new(q, &[0.25; 4]);
        assert_eq!(los.blind_plane(), Some(2));
    }
}
