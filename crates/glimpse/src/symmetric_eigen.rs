//! Eigen-decomposition of a small dense symmetric matrix (cyclic Jacobi rotations), for the
//! N_lp × N_lp line-of-sight matrix M = QᵀS⁻¹Q. Jacobi is backward stable with small
//! *relative* errors for positive semi-definite matrices, which matters because M has a
//! condition number of ~10¹⁶.

/// Eigenvalues (ascending) and eigenvectors of the symmetric `n × n` row-major matrix `a`:
/// returns `(λ, V)` with `V` row-major and column k the unit eigenvector of `λ[k]`, so that
/// A = V diag(λ) Vᵀ. Only the upper triangle is used. Sweeps until every off-diagonal
/// element is negligible against its diagonal pair (at most 100 sweeps).
pub fn symmetric_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(a.len(), n * n, "symmetric_eigen: matrix must be n × n");
    let mut m = vec![0.0; n * n];
    for i in 0..n {
        for j in i..n {
            m[i * n + j] = a[i * n + j];
            m[j * n + i] = a[i * n + j];
        }
    }
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _sweep in 0..100 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let apq = m[p * n + q];
                let (app, aqq) = (m[p * n + p], m[q * n + q]);
                // Negligible against both diagonal entries: skip (relative criterion).
                if apq == 0.0 || apq.abs() <= 1e-18 * (app.abs() * aqq.abs()).sqrt() {
                    m[p * n + q] = 0.0;
                    m[q * n + p] = 0.0;
                    continue;
                }
                rotated = true;
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (mkp, mkq) = (m[k * n + p], m[k * n + q]);
                    m[k * n + p] = c * mkp - s * mkq;
                    m[k * n + q] = s * mkp + c * mkq;
                }
                for k in 0..n {
                    let (mpk, mqk) = (m[p * n + k], m[q * n + k]);
                    m[p * n + k] = c * mpk - s * mqk;
                    m[q * n + k] = s * mpk + c * mqk;
                }
                m[p * n + q] = 0.0;
                m[q * n + p] = 0.0;
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| m[i * n + i].total_cmp(&m[j * n + j]));
    let values: Vec<f64> = order.iter().map(|&i| m[i * n + i]).collect();
    let mut vectors = vec![0.0; n * n];
    for (new, &old) in order.iter().enumerate() {
        for k in 0..n {
            vectors[k * n + new] = v[k * n + old];
        }
    }
    (values, vectors)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_psd(n: usize, seed: u64) -> Vec<f64> {
        // B Bᵀ with a deterministic pseudo-random B.
        let mut s = seed;
        let mut next = || {
            s = crate::seeds::splitmix64(s);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let b: Vec<f64> = (0..n * n).map(|_| next()).collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum();
            }
        }
        a
    }

    #[test]
    fn eigen_decomposition_reconstructs_the_matrix() {
        let n = 12;
        let a = random_psd(n, 7);
        let (l, v) = symmetric_eigen(&a, n);
        // A = V Λ Vᵀ and VᵀV = I to rounding (n ≤ 20: errors ~ n ε ‖A‖ ≈ 1e-14).
        let norm: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        for i in 0..n {
            for j in 0..n {
                let r: f64 = (0..n).map(|k| v[i * n + k] * l[k] * v[j * n + k]).sum();
                assert!((r - a[i * n + j]).abs() < 1e-13 * norm);
                let o: f64 = (0..n).map(|k| v[k * n + i] * v[k * n + j]).sum();
                assert!((o - if i == j { 1.0 } else { 0.0 }).abs() < 1e-13);
            }
        }
        assert!(l.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn diagonal_matrix_is_its_own_decomposition() {
        let a = vec![3.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0];
        let (l, _) = symmetric_eigen(&a, 3);
        assert_eq!(l, vec![1.0, 2.0, 3.0]);
    }
}
