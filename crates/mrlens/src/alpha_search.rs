//! Choosing the regularisation α_b of each wavelet band (`docs/methods/reconstruction-2d.md` §5.5).

use crate::band_filter::{filter_coefficients, normalised_residual_rms};
use crate::params::IsolatedCoefficients;
use crate::plan::{MrLensPlan, Scratch};
use wlmap_core::Result;

/// Bracket of the α search, `[0, 100]` (`docs/methods/reconstruction-2d.md` §5.5).
pub const ALPHA_BRACKET: (f64, f64) = (0.0, 100.0);
/// Maximum number of bisection passes (`docs/methods/reconstruction-2d.md` §5.5).
pub const ALPHA_MAX_STEPS: usize = 20;
/// The search stops when `max_b |s_b − 1|` is at most this (`docs/methods/reconstruction-2d.md`
/// §5.5).
pub const ALPHA_S_TOLERANCE: f64 = 0.01;

/// Outcome of the α search.
pub(crate) struct AlphaSearch {
    /// Final α_b per wavelet band, `α_user` included.
    pub alpha: Vec<f64>,
    /// s_b of the last pass.
    pub s: Vec<f64>,
    /// Passes made.
    pub steps: usize,
    /// Whether `max |s_b − 1| ≤ 0.01` was reached.
    pub converged: bool,
}

impl MrLensPlan {
    /// With `isolated_coefficients = "zero"`, sets to 0 the filtered coefficients of the
    /// support pixels that the isolated-pixel rule removed (`sc.support_before` holds the
    /// support as detected, `sc.support` after the removal).
    fn apply_isolated_rule(&self, sc: &mut Scratch) {
        if !(self.params.remove_isolated
            && self.switches.isolated_coefficients == IsolatedCoefficients::Zero)
        {
            return;
        }
        let j_planes = self.params.scales - 1;
        let n = j_planes * self.npix();
        let before = sc.support_before.as_slice().expect("standard layout");
        let after = sc.support.as_slice().expect("standard layout");
        let wf = sc.wf.as_slice_mut().expect("standard layout");
        for ((v, &b), &a) in wf[..n].iter_mut().zip(before).zip(after) {
            if b && !a {
                *v = 0.0;
            }
        }
    }

    /// `docs/methods/reconstruction-2d.md` §5.5. Each wavelet band `b ≥ first_detect_scale` keeps a
    /// bracket `[α_min, α_max] = [0, 100]`; at most 20 times: `α_b` = bracket midpoint, `W̃` = MEM
    /// filtering of `W` (`docs/methods/reconstruction-2d.md` §5.4), `I` = gen-1 sum of `W̃`
    /// (clipped at 0 if `positivity`), `W̃′ = T I`, `s_b = sqrt(mean_x [(W_b − W̃′_b)/σ_b]²)` over
    /// all pixels (over the unmasked pixels when the data have masks, [`crate::masked_noise`]), and
    /// `α_max = α_b` if `s_b ≥ 1` else `α_min = α_b`; stop once `max_b |s_b − 1| ≤ 0.01`.
    /// Then `α_b = (α_min + α_max)/2 × α_user` and one final MEM filtering of `W` is left in
    /// `sc.wf`. Bands below `first_detect_scale` are zeroed whatever α is: they take no part in
    /// the search or in its stopping rule, and report α_b = 0.
    pub(crate) fn choose_alpha(&self, k_b: &[f64], sc: &mut Scratch) -> Result<AlphaSearch> {
        let p = &self.params;
        let j_planes = p.scales - 1;
        let fds = p.first_detect_scale;
        let npix = self.npix();
        let solver = self.switches.mem_solver;
        let mut lo = vec![ALPHA_BRACKET.0; j_planes];
        let mut hi = vec![ALPHA_BRACKET.1; j_planes];
        let mut alpha = vec![0.0; j_planes];
        let mut s = vec![0.0; j_planes];
        let mut steps = 0;
        let mut converged = false;
        while steps < ALPHA_MAX_STEPS {
            steps += 1;
            for b in fds..j_planes {
                alpha[b] = 0.5 * (lo[b] + hi[b]);
            }
            filter_coefficients(
                sc.w.as_slice().expect("standard layout"),
                &sc.sigma_b,
                k_b,
                &alpha,
                fds,
                solver,
                &mut sc.mem,
                sc.wf.as_slice_mut().expect("standard layout"),
            );
            self.apply_isolated_rule(sc);
            self.starlet
                .synthesis_sum_into(sc.wf.view(), sc.image.view_mut())?;
            if p.positivity {
                sc.image.mapv_inplace(|v| v.max(0.0));
            }
            self.starlet
                .analysis_into(sc.image.view(), sc.wt.view_mut(), &mut sc.ws)?;
            let w = sc.w.as_slice().expect("standard layout");
            let wt = sc.wt.as_slice().expect("standard layout");
            let mut worst: f64 = 0.0;
            for b in 0..j_planes {
                s[b] =
                    normalised_residual_rms(w, wt, &sc.inv_sigma_b, b, npix, sc.valid.as_deref());
                if b < fds {
                    continue;
                }
                if s[b] >= 1.0 {
                    hi[b] = alpha[b];
                } else {
                    lo[b] = alpha[b];
                }
                worst = worst.max((s[b] - 1.0).abs());
            }
            if worst <= ALPHA_S_TOLERANCE {
                converged = true;
                break;
            }
        }
        for b in fds..j_planes {
            alpha[b] = 0.5 * (lo[b] + hi[b]) * p.alpha_user;
        }
        filter_coefficients(
            sc.w.as_slice().expect("standard layout"),
            &sc.sigma_b,
            k_b,
            &alpha,
            fds,
            solver,
            &mut sc.mem,
            sc.wf.as_slice_mut().expect("standard layout"),
        );
        self.apply_isolated_rule(sc);
        Ok(AlphaSearch {
            alpha,
            s,
            steps,
            converged,
        })
    }
}
