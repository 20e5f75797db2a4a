//! The fast data term on periodic, unmasked grids (`docs/methods/glimpse.md` §5): with homogeneous
//! noise per bin and the unitary `Complex` KS operator, R†WRδ = M(δ − δ̄) pixel by pixel, so the
//! gradient and the objective need no FFT once b = R†Wγ is known.

use crate::LineOfSight;

/// out(θ) = M [δ(θ) − δ̄] for every pixel θ (δ̄_ℓ the spatial mean of plane ℓ): the Hessian
/// R†WR of the data term applied to δ. `delta` and `out` are `[plane][y][x]` flat slices of
/// `n_planes · npix` values. Planes of δ that are identically zero are skipped, so the cost is
/// N_lp · (non-zero planes) · npix multiply–adds.
pub fn normal_apply_fast(los: &LineOfSight, npix: usize, delta: &[f64], out: &mut [f64]) {
    let n = los.n_planes();
    assert_eq!(delta.len(), n * npix);
    assert_eq!(out.len(), n * npix);
    let mut active = Vec::with_capacity(n);
    let mut means = vec![0.0; n];
    for (k, plane) in delta.chunks_exact(npix).enumerate() {
        if plane.iter().any(|&v| v != 0.0) {
            active.push(k);
            means[k] = plane.iter().sum::<f64>() / npix as f64;
        }
    }
    for (l, o) in out.chunks_exact_mut(npix).enumerate() {
        o.fill(0.0);
        let mut offset = 0.0;
        for &k in &active {
            let c = los.m(l, k);
            offset += c * means[k];
            let plane = &delta[k * npix..(k + 1) * npix];
            for (v, &d) in o.iter_mut().zip(plane) {
                *v += c * d;
            }
        }
        if offset != 0.0 {
            for v in o.iter_mut() {
                *v -= offset;
            }
        }
    }
}

/// ∇f(δ) = M[δ(θ) − δ̄] − b(θ) (`docs/methods/glimpse.md` §5).
pub fn gradient_fast(los: &LineOfSight, npix: usize, delta: &[f64], b: &[f64], out: &mut [f64]) {
    normal_apply_fast(los, npix, delta, out);
    for (o, &bv) in out.iter_mut().zip(b) {
        *o -= bv;
    }
}

/// f(δ) = ½ Σ_i σ_i⁻² ‖γ_i‖² − ⟨b, δ⟩ + ½ Σ_θ (δ(θ) − δ̄)ᵀ M (δ(θ) − δ̄), with
/// `gamma_norm2 = Σ_i σ_i⁻² ‖γ_i‖²` (both components) (`docs/methods/glimpse.md` §5). `scratch`
/// holds `n_planes · npix` values.
pub fn data_term_fast(
    los: &LineOfSight,
    npix: usize,
    delta: &[f64],
    b: &[f64],
    gamma_norm2: f64,
    scratch: &mut [f64],
) -> f64 {
    normal_apply_fast(los, npix, delta, scratch);
    // Σ_θ (δ − δ̄)ᵀ M (δ − δ̄) = ⟨δ, M(δ − δ̄)⟩ because Σ_θ M(δ(θ) − δ̄) = 0.
    let quad: f64 = delta.iter().zip(scratch.iter()).map(|(d, h)| d * h).sum();
    let lin: f64 = delta.iter().zip(b).map(|(d, bv)| d * bv).sum();
    0.5 * gamma_norm2 - lin + 0.5 * quad
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fft_operator::{FftOperator, Weights};
    use ndarray::{Array2, Array3};
    use num_complex::Complex64;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use rand_pcg::Pcg64;

    #[test]
    fn fast_gradient_and_objective_equal_the_fft_operator() {
        // `docs/methods/glimpse.md` §5: the fast path must reproduce −R†W(γ − Rδ) and f to rounding
        // on random δ (with non-zero plane means) and γ. Both sides are O(1) sums of ~10⁵ terms
        // through FFTs of unit-modulus kernels: rounding ~1e-15 relative, so 1e-12 is the spec
        // bound.
        let mut rng = Pcg64::seed_from_u64(5);
        let (nb, nl, ny, nx) = (6, 4, 16, 16);
        let q = Array2::from_shape_fn((nb, nl), |(i, l)| 1e-3 * (1.0 + i as f64 + (i * l) as f64));
        let sigma: Vec<f64> = (0..nb).map(|i| 0.2 + 0.02 * i as f64).collect();
        let los = LineOfSight::new(q.clone(), &sigma);
        let w = Weights::PerBin(sigma.iter().map(|s| 1.0 / (s * s)).collect());
        let op = FftOperator::new(ny, nx, q, w).unwrap();
        let mut ws = op.workspace();
        let npix = ny * nx;
        let delta = Array3::from_shape_fn((nl, ny, nx), |_| {
            let v: f64 = StandardNormal.sample(&mut rng);
            v + 0.5
        });
        let gamma = Array3::from_shape_fn((nb, ny, nx), |_| {
            Complex64::new(
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            )
        });
        let mut b = Array3::zeros((nl, ny, nx));
        op.adjoint(gamma.view(), b.view_mut(), true, &mut ws)
            .unwrap();
        // Straightforward gradient −R†W(γ − Rδ).
        let mut rd = Array3::zeros((nb, ny, nx));
        op.forward(delta.view(), rd.view_mut(), &mut ws).unwrap();
        let resid = &gamma - &rd;
        let mut g_ref = Array3::zeros((nl, ny, nx));
        op.adjoint(resid.view(), g_ref.view_mut(), true, &mut ws)
            .unwrap();
        g_ref.mapv_inplace(|v| -v);
        let mut g_fast = vec![0.0; nl * npix];
        gradient_fast(
            &los,
            npix,
            delta.as_slice().unwrap(),
            b.as_slice().unwrap(),
            &mut g_fast,
        );
        let scale = g_ref.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let err = g_ref
            .iter()
            .zip(&g_fast)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err <= 1e-12 * scale, "gradient error {err} / {scale}");
        let f_ref = op.data_term(delta.view(), gamma.view(), &mut ws).unwrap();
        let mut scratch = vec![0.0; nl * npix];
        let f_fast = data_term_fast(
            &los,
            npix,
            delta.as_slice().unwrap(),
            b.as_slice().unwrap(),
            op.weighted_norm2(gamma.view()),
            &mut scratch,
        );
        assert!(
            (f_ref - f_fast).abs() <= 1e-12 * f_ref.abs(),
            "{f_ref} {f_fast}"
        );
    }
}
