//! Exact noise level of a Kaiser–Squires + Gaussian map for white shear noise.

use ndarray::Array2;
use wlmap_core::{Error, Result};
use wlmap_fourier::{GaussianSmoother, KaiserSquires, NyquistPolicy, SmoothBorder};

/// The factor f such that, for white shear noise of standard deviation σ per component and
/// pixel, the smoothed KS E-mode map has pixel standard deviation f σ (the B-mode map has the
/// same f).
///
/// **Unitary case** (`Complex` policy, no padding, `Periodic` smoothing): with γ = γ1 + iγ2 the
/// KS map is κ = Uγ, U = F⁻¹ D* F, |D| = 1 except D(0) = 0, so UU† = I − J/N (J the all-ones
/// matrix, N = N_pix). γ is circular white noise, E[γγ†] = 2σ²I, E[γγᵀ] = 0, hence
/// E[κκ†] = 2σ²(I − J/N), E[κκᵀ] = 0 and κ_E = Re κ has covariance σ²(I − J/N): white, of
/// variance σ²(1 − 1/N) — the k = 0 mode is removed. The periodic smoothing G is circulant
/// with unit row and column sums (GJ = JGᵀ = J), so Cov(Gκ_E) = σ²(GGᵀ − J/N) and
///
///   f² = Σ_x g(x)² − 1/N = (Σ_t kₓ(t)²)(Σ_u k_y(u)²) − 1/N = (1/N) Σ_{k≠0} |Ĝ(k)|²,
///
/// with kₓ, k_y the 1D kernels folded onto the periodic axes (the unfolded Σ_t k(t)² when
/// 2r + 1 ≤ n, i.e. `GaussianSmoother::noise_factor`). For the paper's 64² grid and σ = 2
/// pixels: f² = 0.1410524² − 1/4096.
///
/// **Any other case** (`ZeroP2`, padding, `Symmetric` border) the noise is not stationary, or
/// not white before smoothing; f is then computed exactly **at the map centre** c =
/// (ny/2, nx/2) (the cluster position) by the adjoint: the map value at c is rᵀγ with
/// rᵀ = e_cᵀ G M_E (M_E: shear → κ_E), so f² = ‖M_Eᵀ Gᵀ e_c‖² = ‖KS⁻¹(Gᵀe_c, 0)‖², using that
/// the fourier crate's convergence → shear operator is the exact transpose of its shear →
/// convergence operator (for both policies and with padding). The row Gᵀe_c of the separable
/// smoother is obtained from nx + ny + 1 Dirac responses. Near the edges of a `Symmetric` map
/// the σ is larger (reflected taps).
pub fn smoothed_noise_factor(ks: &KaiserSquires, smoother: &GaussianSmoother) -> Result<f64> {
    if ks.shape() != smoother.shape() {
        return Err(Error::Shape(format!(
            "KS plan shape {:?} differs from the smoother's {:?}",
            ks.shape(),
            smoother.shape()
        )));
    }
    if ks.policy() == NyquistPolicy::Complex
        && !ks.is_padded()
        && smoother.border() == SmoothBorder::Periodic
    {
        Ok(unitary_periodic_noise_factor(smoother))
    } else {
        centre_noise_factor_by_adjoint(ks, smoother)
    }
}

/// Closed form of the unitary periodic case: f = sqrt(F² − 1/N_pix), F the smoother's
/// (folded) kernel l2 norm `noise_factor()`.
pub(crate) fn unitary_periodic_noise_factor(smoother: &GaussianSmoother) -> f64 {
    let (ny, nx) = smoother.shape();
    let f = smoother.noise_factor();
    (f * f - 1.0 / (nx * ny) as f64).max(0.0).sqrt()
}

/// f at the map centre from the adjoint (see [`smoothed_noise_factor`]).
pub(crate) fn centre_noise_factor_by_adjoint(
    ks: &KaiserSquires,
    smoother: &GaussianSmoother,
) -> Result<f64> {
    let row = smoother_row_at_centre(smoother)?;
    let zero = Array2::<f64>::zeros(row.dim());
    let (a1, a2) = ks.kappa_to_shear(row.view(), zero.view())?;
    let f2: f64 = a1.iter().chain(a2.iter()).map(|v| v * v).sum();
    Ok(f2.sqrt())
}

/// Row c = (ny/2, nx/2) of the smoothing matrix G, i.e. the weights with which each input
/// pixel enters output pixel c. G is separable, G = G_y ⊗ G_x, so with d(y′, x′) = (G e_{y′x′})(c):
/// d(y′, x_c) = G_y(y_c, y′) G_x(x_c, x_c), d(y_c, x′) = G_y(y_c, y_c) G_x(x_c, x′) and
/// row(y′, x′) = d(y′, x_c) d(y_c, x′) / d(y_c, x_c) (the centre weight is > 0).
fn smoother_row_at_centre(smoother: &GaussianSmoother) -> Result<Array2<f64>> {
    let (ny, nx) = smoother.shape();
    let (yc, xc) = (ny / 2, nx / 2);
    let mut dirac = Array2::<f64>::zeros((ny, nx));
    let mut out = Array2::<f64>::zeros((ny, nx));
    let mut ws = wlmap_fourier::SmoothingWorkspace::default();
    let mut response = |y: usize, x: usize| -> Result<f64> {
        dirac[[y, x]] = 1.0;
        smoother.apply_into(dirac.view(), out.view_mut(), &mut ws)?;
        dirac[[y, x]] = 0.0;
        Ok(out[[yc, xc]])
    };
    let column: Vec<f64> = (0..ny).map(|y| response(y, xc)).collect::<Result<_>>()?;
    let line: Vec<f64> = (0..nx).map(|x| response(yc, x)).collect::<Result<_>>()?;
    let centre = column[yc];
    if centre.is_nan() || centre <= 0.0 {
        return Err(Error::Numerical(format!(
            "smoothing kernel has centre weight {centre}"
        )));
    }
    Ok(Array2::from_shape_fn((ny, nx), |(y, x)| {
        column[y] * line[x] / centre
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlmap_fourier::PadPlacement;

    #[test]
    fn adjoint_route_equals_the_closed_form_in_the_unitary_case() {
        // Both are exact expressions of the same variance; they differ by rounding in
        // O(N_pix) sums of squares: relative 1e-13. Includes odd sizes and a grid smaller than
        // the kernel (folded taps).
        for &(ny, nx, s) in &[(64, 64, 2.0), (33, 47, 1.3), (8, 8, 3.0), (5, 6, 0.7)] {
            let ks = KaiserSquires::new(ny, nx, NyquistPolicy::Complex).unwrap();
            let g = GaussianSmoother::new(ny, nx, s, SmoothBorder::Periodic).unwrap();
            let closed = unitary_periodic_noise_factor(&g);
            let adj = centre_noise_factor_by_adjoint(&ks, &g).unwrap();
            assert!(
                (adj / closed - 1.0).abs() < 1e-13,
                "{ny}×{nx} σ={s}: {adj} vs {closed}"
            );
        }
    }

    #[test]
    fn paper_grid_factor_is_the_kernel_norm_with_the_mean_removed() {
        // 64², σ = 2 px: the kernel (radius 8) fits, F = Σ_t k(t)² = 0.14105235638774066
        // (reference JSON); f² = F² − 1/4096. Rounding only.
        let g = GaussianSmoother::new(64, 64, 2.0, SmoothBorder::Periodic).unwrap();
        let ks = KaiserSquires::new(64, 64, NyquistPolicy::Complex).unwrap();
        let f = 0.14105235638774066f64;
        let want = (f * f - 1.0 / 4096.0).sqrt();
        assert!((smoothed_noise_factor(&ks, &g).unwrap() - want).abs() < 1e-14);
    }

    #[test]
    fn zero_p2_loses_noise_on_the_nyquist_lines() {
        // ZeroP2 drops P2 on the Nyquist row/column (|D|² = P1² < 1 there), so the unsmoothed
        // κ_E variance is strictly below the unitary σ²(1 − 1/N); odd sizes coincide (1e-13).
        let tiny = 1e-9;
        let g = GaussianSmoother::new(16, 16, tiny, SmoothBorder::Periodic).unwrap();
        let c = KaiserSquires::new(16, 16, NyquistPolicy::Complex).unwrap();
        let z = KaiserSquires::new(16, 16, NyquistPolicy::ZeroP2).unwrap();
        let fc = smoothed_noise_factor(&c, &g).unwrap();
        let fz = smoothed_noise_factor(&z, &g).unwrap();
        assert!(
            (fc - (1.0 - 1.0 / 256.0f64).sqrt()).abs() < 1e-14,
            "identity kernel: {fc}"
        );
        assert!(fz < fc - 1e-3, "{fz} vs {fc}");
        let g = GaussianSmoother::new(15, 15, 1.0, SmoothBorder::Periodic).unwrap();
        let c = KaiserSquires::new(15, 15, NyquistPolicy::Complex).unwrap();
        let z = KaiserSquires::new(15, 15, NyquistPolicy::ZeroP2).unwrap();
        let (fc, fz) = (
            smoothed_noise_factor(&c, &g).unwrap(),
            smoothed_noise_factor(&z, &g).unwrap(),
        );
        assert!((fz / fc - 1.0).abs() < 1e-13);
    }

    #[test]
    fn padding_and_symmetric_border_use_the_centre_value() {
        // Interior of a Symmetric map far from the borders: same taps as periodic, so f equals
        // the unitary value (1e-13). Padding changes it.
        let g = GaussianSmoother::new(64, 64, 2.0, SmoothBorder::Symmetric).unwrap();
        let gp = GaussianSmoother::new(64, 64, 2.0, SmoothBorder::Periodic).unwrap();
        let ks = KaiserSquires::new(64, 64, NyquistPolicy::Complex).unwrap();
        let fs = smoothed_noise_factor(&ks, &g).unwrap();
        let fp = smoothed_noise_factor(&ks, &gp).unwrap();
        assert!((fs / fp - 1.0).abs() < 1e-13, "{fs} vs {fp}");
        let kp = KaiserSquires::with_padding(
            64,
            64,
            NyquistPolicy::Complex,
            (128, 128),
            PadPlacement::Centred,
        )
        .unwrap();
        let fpad = smoothed_noise_factor(&kp, &gp).unwrap();
        assert!(
            fpad.is_finite() && fpad > 0.0 && (fpad / fp - 1.0).abs() > 1e-6,
            "{fpad}"
        );
    }
}
