//! Iterative Wiener filtering for masks and non-uniform noise (`docs/methods/reconstruction-2d.md`
//! §4.5).

use wlmap_core::Result;
use wlmap_fourier::{Complex64, Fft2Workspace, KaiserSquires};

use crate::wiener_filter::WienerFilter;

/// Result of [`iterate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct IterationOutcome {
    /// Iterations performed.
    pub(crate) iterations: usize,
    /// ‖x_n − x_{n−1}‖/‖x_n‖ of the last iteration (0/0 taken as 0).
    pub(crate) relative_change: f64,
}

/// How many iterations to run: at most `iterations`, stopping early once the relative change
/// falls below `stop` (if given).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Schedule {
    pub(crate) iterations: usize,
    pub(crate) stop: Option<f64>,
}

/// Scratch of one iterative solve (three complex FFT-grid buffers).
pub(crate) struct IterationBuffers<'a> {
    /// Complex shear γ1 + iγ2 (any value where the weight is 0).
    pub(crate) gamma: &'a [Complex64],
    /// w(x) = τ/Σ(x) ∈ [0, 1].
    pub(crate) weights: &'a [f64],
    /// On return, x̂ = FFT of the complex κ (E + iB).
    pub(crate) xhat: &'a mut [Complex64],
    /// Work buffer.
    pub(crate) work: &'a mut [Complex64],
}

/// Proximal-gradient Wiener iterations (`docs/methods/reconstruction-2d.md` §4.5) for
/// min ½‖Σ^{−1/2}(γ − Hκ)‖² + ½ κ† S⁻¹ κ, H the `Complex` KS convergence → shear operator:
///
/// x₀ = 0; r = w ⊙ (γ − H x_n); t = x_n + H† r; x_{n+1} = F⁻¹(W · F t),
///
/// with τ = min Σ, w = τ/Σ (0 where masked) and W = P_s/(P_s + τ) (E/B as in
/// [`WienerFilter::apply`]). This is a gradient step of length τ = 1/L on the data term and the
/// exact proximal step of the prior, so the objective never increases. The iterate is kept in
/// Fourier space: each iteration costs one inverse FFT (H x̂ → space) and one forward FFT (r).
/// With w ≡ 1 the first iteration is the direct filter W D* γ̂. `observer(n, x̂_n)` is called
/// after each iteration (tests use it).
pub(crate) fn iterate(
    ks: &KaiserSquires,
    filter: &WienerFilter,
    mirror: &[usize],
    schedule: Schedule,
    bufs: IterationBuffers<'_>,
    ws: &mut Fft2Workspace,
    mut observer: impl FnMut(usize, &[Complex64]),
) -> Result<IterationOutcome> {
    let IterationBuffers {
        gamma,
        weights,
        xhat,
        work,
    } = bufs;
    let fft = ks.fft();
    xhat.fill(Complex64::new(0.0, 0.0));
    let mut outcome = IterationOutcome {
        iterations: 0,
        relative_change: 0.0,
    };
    for n in 0..schedule.iterations {
        // work ← r = w ⊙ (γ − H x)
        if n == 0 {
            for ((r, g), w) in work.iter_mut().zip(gamma).zip(weights) {
                *r = g * *w;
            }
        } else {
            work.copy_from_slice(xhat);
            ks.apply_kernel_fourier(work, false)?;
            fft.inverse_slice(work, ws)?;
            for ((r, g), w) in work.iter_mut().zip(gamma).zip(weights) {
                *r = (g - *r) * *w;
            }
        }
        // work ← t̂ = x̂ + D* r̂, then the prior's proximal step x̂_new = W t̂
        fft.forward_slice(work, ws)?;
        ks.apply_kernel_fourier(work, true)?;
        for (t, x) in work.iter_mut().zip(xhat.iter()) {
            *t += *x;
        }
        filter.apply(work, mirror);
        let (mut diff, mut norm) = (0.0, 0.0);
        for (x, t) in xhat.iter_mut().zip(work.iter()) {
            diff += (*t - *x).norm_sqr();
            norm += t.norm_sqr();
            *x = *t;
        }
        outcome = IterationOutcome {
            iterations: n + 1,
            relative_change: if norm > 0.0 {
                (diff / norm).sqrt()
            } else {
                0.0
            },
        };
        observer(n + 1, xhat);
        if let Some(tol) = schedule.stop {
            if outcome.relative_change < tol {
                break;
            }
        }
    }
    Ok(outcome)
}
