//! MEM filtering of a whole coefficient cube with the MRLens rule, one `(k_b, α_b)` per band
//! (`docs/methods/reconstruction-2d.md` §5.4), and the residual statistic `s_b` of the α search
//! (§5.5).
//!
//! The α search filters the same coefficients 21 times with changing `α_b`, so each
//! coefficient keeps its `y`-only terms, its last root `x₀` and `dx*/dα` at `x₀`: the next
//! solve starts from the first-order prediction `x₀ + (dx*/dα) Δα_eff` and usually needs a
//! single Halley step. Results agree with a cold solve to the root finder's tolerance.
//!
//! The clean root finder goes through the per-pass tables of [`crate::mem_table`] instead
//! (same results to 10⁻¹⁰ σ_b) whenever `(k_b, α_b)` is in their verified range.

use crate::mem::{
    bisection_replay, bisection_replay_lanes, root_finder, MemSolver, YTerms, MIN_SNR_FRACTION,
    REPLAY_LANES,
};
use crate::mem_table::BandTables;

/// Per-coefficient state of the MEM solves across passes, wavelet bands `[J · npix]`.
pub(crate) struct MemState {
    y_terms: Vec<YTerms>,
    x: Vec<f64>,
    slope: Vec<f64>,
    /// α_b of the previous pass per band (NaN: no previous pass).
    alpha_prev: Vec<f64>,
    /// Compat bisections waiting for their replay: band index, y, α_eff, root (one band).
    pending: Vec<(usize, f64, f64, f64)>,
    /// Whether `y_terms` holds the current map's terms (filled at the first exact solve).
    y_terms_ready: bool,
    /// Tabulated filter of the clean root finder.
    tables: BandTables,
}

impl MemState {
    pub(crate) fn new(j_planes: usize, npix: usize) -> Self {
        MemState {
            y_terms: Vec::new(),
            x: vec![f64::NAN; j_planes * npix],
            slope: vec![0.0; j_planes * npix],
            alpha_prev: vec![f64::NAN; j_planes],
            pending: Vec::with_capacity(npix),
            y_terms_ready: false,
            tables: BandTables::new(j_planes),
        }
    }

    /// Forgets the previous map: y-only terms, roots and tables. Call once per map, before the
    /// first [`filter_coefficients`].
    pub(crate) fn prepare(&mut self, _w: &[f64], _sigma_b: &[f64]) {
        self.y_terms_ready = false;
        self.tables.reset();
        self.x.fill(f64::NAN);
        self.alpha_prev.fill(f64::NAN);
    }

    /// Computes the y-only terms of every wavelet coefficient (`y = |w|/σ_b`, wavelet bands
    /// `[J · npix]`), once per map, when the first coefficient is solved without a table.
    fn ensure_y_terms(&mut self, w: &[f64], sigma_b: &[f64]) {
        if !self.y_terms_ready {
            self.y_terms.clear();
            self.y_terms.extend(
                w.iter()
                    .zip(sigma_b)
                    .map(|(&c, &s)| YTerms::new(c.abs() / s)),
            );
            self.y_terms_ready = true;
        }
    }
}

/// Filters `w` (`[N_s][npix]`, flattened) into `out`: bands below `first_detect` are zeroed,
/// wavelet bands `first_detect … J−1` go through the MRLens rule
/// (`docs/methods/reconstruction-2d.md` §5.4, as [`crate::MrLensRule::apply`]) with
/// `(k_b[b], α_b[b])` and noise `sigma_b` (`[N_s][npix]`), and the coarse plane is copied. `state`
/// must have been prepared for this `w`.
///
/// `Bisection` results are the literal compat bisection, obtained by replaying its midpoints
/// against the accurate root (`bisection_replay`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn filter_coefficients(
    w: &[f64],
    sigma_b: &[f64],
    k_b: &[f64],
    alpha_b: &[f64],
    first_detect: usize,
    solver: MemSolver,
    state: &mut MemState,
    out: &mut [f64],
) {
    let j_planes = k_b.len();
    let npix = state.x.len() / j_planes;
    for b in 0..j_planes {
        let r = b * npix..(b + 1) * npix;
        if b < first_detect {
            out[r].fill(0.0);
            continue;
        }
        let (k, alpha) = (k_b[b], alpha_b[b]);
        if solver == MemSolver::RootFinder
            && state.tables.filter_band(
                b,
                k,
                alpha,
                &w[r.clone()],
                &sigma_b[r.clone()],
                &mut out[r.clone()],
            )
        {
            continue;
        }
        state.ensure_y_terms(&w[..j_planes * npix], &sigma_b[..j_planes * npix]);
        let d_alpha = alpha - state.alpha_prev[b];
        state.alpha_prev[b] = alpha;
        state.pending.clear();
        for (i, ((((o, &c), &s), yt), (x, slope))) in out[r.clone()]
            .iter_mut()
            .zip(&w[r.clone()])
            .zip(&sigma_b[r.clone()])
            .zip(&state.y_terms[r.clone()])
            .zip(
                state.x[r.clone()]
                    .iter_mut()
                    .zip(&mut state.slope[r.clone()]),
            )
            .enumerate()
        {
            let y = c.abs() / s;
            let a = y / k;
            if a >= 1.0 || alpha == 0.0 {
                *o = c;
                continue;
            }
            if a < MIN_SNR_FRACTION {
                *o = 0.0;
                continue;
            }
            let ratio = (1.0 - a) / a;
            let alpha_eff = alpha * ratio;
            // NaN (no previous root) makes the solver start from its lower bracket.
            let guess = *x + *slope * d_alpha * ratio;
            let (root, sl) = root_finder(y, alpha_eff, *yt, guess);
            *x = root;
            *slope = sl;
            match solver {
                MemSolver::RootFinder => *o = (s * root).copysign(c),
                MemSolver::Bisection => state.pending.push((i, y, alpha_eff, root)),
            }
        }
        if solver == MemSolver::Bisection {
            replay_pending(
                &mut state.pending,
                &w[r.clone()],
                &sigma_b[r.clone()],
                &mut out[r],
            );
        }
    }
    let coarse = j_planes * npix..(j_planes + 1) * npix;
    out[coarse.clone()].copy_from_slice(&w[coarse]);
}

/// Runs the compat bisections of one band (`(index, y, α_eff, root)`) in lanes of
/// [`REPLAY_LANES`] and writes `sign(w) σ_b x` into `out`.
fn replay_pending(
    pending: &mut Vec<(usize, f64, f64, f64)>,
    w: &[f64],
    sigma_b: &[f64],
    out: &mut [f64],
) {
    let mut chunks = pending.chunks_exact(REPLAY_LANES);
    for chunk in &mut chunks {
        let mut y = [0.0; REPLAY_LANES];
        let mut alpha = [0.0; REPLAY_LANES];
        let mut root = [0.0; REPLAY_LANES];
        for (l, &(_, yy, a, x)) in chunk.iter().enumerate() {
            y[l] = yy;
            alpha[l] = a;
            root[l] = x;
        }
        let mid = bisection_replay_lanes(&y, &alpha, &root);
        for (&(i, ..), m) in chunk.iter().zip(mid) {
            out[i] = (sigma_b[i] * m).copysign(w[i]);
        }
    }
    for &(i, y, a, x) in chunks.remainder() {
        out[i] = (sigma_b[i] * bisection_replay(y, a, x)).copysign(w[i]);
    }
    pending.clear();
}

/// `s_b = sqrt(mean_x [(a_b(x) − c_b(x)) / σ_b(x)]²)` over all pixels of band `band`
/// (`docs/methods/reconstruction-2d.md` §5.5 step 4), or over the pixels where `valid` is true
/// (masked data); arrays are `[N_s][npix]` flattened, `valid` is `[npix]`.
pub(crate) fn normalised_residual_rms(
    a: &[f64],
    c: &[f64],
    inv_sigma_b: &[f64],
    band: usize,
    npix: usize,
    valid: Option<&[bool]>,
) -> f64 {
    let r = band * npix..(band + 1) * npix;
    let terms = a[r.clone()]
        .iter()
        .zip(&c[r.clone()])
        .zip(&inv_sigma_b[r])
        .map(|((&u, &v), &is)| {
            let d = (u - v) * is;
            d * d
        });
    match valid {
        None => (terms.sum::<f64>() / npix as f64).sqrt(),
        Some(ok) => {
            let (sum, n) = terms
                .zip(ok)
                .filter(|(_, &k)| k)
                .fold((0.0, 0usize), |(s, n), (t, _)| (s + t, n + 1));
            (sum / n.max(1) as f64).sqrt()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mem::MrLensRule;
    use rand::{Rng, SeedableRng};

    #[test]
    fn cube_filtering_equals_the_rule_coefficient_by_coefficient() {
        // Three wavelet bands + coarse, 50 pixels, passes with changing α (warm starts).
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let (j, npix) = (3, 50);
        let w: Vec<f64> = (0..(j + 1) * npix)
            .map(|_| rng.random_range(-5.0..5.0))
            .collect();
        let sigma: Vec<f64> = (0..(j + 1) * npix)
            .map(|_| rng.random_range(0.5..2.0))
            .collect();
        let k_b = [3.0, 3.5, 4.0];
        for solver in [MemSolver::RootFinder, MemSolver::Bisection] {
            let mut state = MemState::new(j, npix);
            state.prepare(&w[..j * npix], &sigma[..j * npix]);
            let mut out = vec![0.0; (j + 1) * npix];
            for pass in 0..6 {
                let alpha_b = [
                    50.0 / (pass + 1) as f64,
                    0.3 * pass as f64,
                    100.0 - pass as f64,
                ];
                filter_coefficients(&w, &sigma, &k_b, &alpha_b, 1, solver, &mut state, &mut out);
                for b in 0..=j {
                    for i in 0..npix {
                        let n = b * npix + i;
                        let want = if b == 0 {
                            0.0
                        } else if b == j {
                            w[n]
                        } else {
                            MrLensRule {
                                k: k_b[b],
                                alpha: alpha_b[b],
                                solver,
                            }
                            .apply(w[n], sigma[n])
                        };
                        // Root finder: two solves to 1e-10 in noise units, σ ≤ 2 → 4e-10.
                        // Bisection: the replay is the literal bisection, bit for bit.
                        match solver {
                            MemSolver::RootFinder => {
                                assert!((out[n] - want).abs() <= 4e-10, "pass {pass} n {n}")
                            }
                            MemSolver::Bisection => assert_eq!(out[n], want, "pass {pass} n {n}"),
                        }
                    }
                }
            }
        }
    }
}
