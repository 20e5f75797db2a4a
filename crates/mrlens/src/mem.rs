//! Multiscale-entropy (MEM) regularisation of one wavelet coefficient
//! (`docs/methods/reconstruction-2d.md` §5.4; Starck, Pires & Réfrégier 2006, sect. 3).
//!
//! In noise units `u = w/σ_b`, the information of a coefficient due to noise and to signal are
//!
//! `h_n(u) = ∫₀^{|u|} t erfc((|u| − t)/√2) dt`,  `h_s(u) = ∫₀^{|u|} t erf((|u| − t)/√2) dt`
//!
//! (`h_n + h_s = u²/2`). The filtered coefficient minimises
//! `J(x) = h_s(y − x) + α h_n(x)` on `[0, y]`, `y = |u|`, i.e. solves
//!
//! `f(x) = α h_n′(x) − h_s′(y − x) = 0`,
//!
//! with `f(0) = −h_s′(y) ≤ 0`, `f(y) = α h_n′(y) ≥ 0`,
//! `f′(x) = α erfc(x/√2) + erf((y − x)/√2) > 0` and
//! `f″(x) = −√(2/π) (α e^{−x²/2} + e^{−(y−x)²/2}) < 0`: `f` is increasing and strictly concave,
//! so the root is unique, and a Newton step taken from any point left of the root lands left of
//! the root again (the tangent of a concave function lies above it). The clean solver exploits
//! this for a free lower bracket; see [`mem_shrink`].

use serde::{Deserialize, Serialize};

/// `sqrt(2/π)`.
const SQRT_2_OVER_PI: f64 = 0.797_884_560_802_865_4;
/// `1/√2`.
const FRAC_1_SQRT_2: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Absolute tolerance (noise units) of the clean root finder (`docs/methods/reconstruction-2d.md`
/// §5.4: 10⁻¹⁰).
pub const ROOT_FINDER_TOL: f64 = 1e-10;
/// Bracket width (noise units) at which the compatibility bisection stops
/// (`docs/methods/reconstruction-2d.md` §5.4: 10⁻³).
pub const BISECTION_WIDTH: f64 = 1e-3;
/// Iteration cap of the compatibility bisection (`docs/methods/reconstruction-2d.md` §5.4: 100).
pub const BISECTION_MAX_ITER: usize = 100;
/// Below this SNR fraction `a = |w|/(k_b σ_b)` the MRLens rule sets a coefficient to 0
/// (`docs/methods/reconstruction-2d.md` §5.4).
pub const MIN_SNR_FRACTION: f64 = 1e-7;

/// How the MEM equation `α h_n′(x) = h_s′(y − x)` is solved (`docs/methods/reconstruction-2d.md`
/// §5.4, §5.8). Serialised as `"root_finder"` / `"bisection"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MemSolver {
    /// Clean default: a bracketing root finder on `[0, y]` (safeguarded Halley iteration, which
    /// falls back to bisection whenever a step leaves the bracket) to an absolute tolerance of
    /// [`ROOT_FINDER_TOL`] = 10⁻¹⁰ in noise units.
    #[default]
    RootFinder,
    /// Compatibility with Sparse2D `CMem`: bisection on `[0, y + 3]`, stopped when the bracket is
    /// narrower than [`BISECTION_WIDTH`] = 10⁻³ or after [`BISECTION_MAX_ITER`] = 100 halvings;
    /// returns the last midpoint.
    Bisection,
}

/// `h_n′(u) = u erfc(u/√2) + √(2/π) (1 − e^{−u²/2})` for `u ≥ 0`, extended as an odd function
/// (`h_n` is even). Derivative of the noise information `h_n(u) = ∫₀^{|u|} t erfc((|u|−t)/√2) dt`
/// (`docs/methods/reconstruction-2d.md` §5.4).
pub fn noise_information_derivative(u: f64) -> f64 {
    let a = u.abs();
    let v = a * libm::erfc(a * FRAC_1_SQRT_2) - SQRT_2_OVER_PI * libm::expm1(-0.5 * a * a);
    v.copysign(u)
}

/// `h_s′(u) = u erf(u/√2) − √(2/π) (1 − e^{−u²/2})` for `u ≥ 0`, extended as an odd function.
/// Derivative of the signal information `h_s(u) = ∫₀^{|u|} t erf((|u|−t)/√2) dt`; note
/// `h_n′ + h_s′ = u` (`docs/methods/reconstruction-2d.md` §5.4).
pub fn signal_information_derivative(u: f64) -> f64 {
    let a = u.abs();
    let v = a * libm::erf(a * FRAC_1_SQRT_2) + SQRT_2_OVER_PI * libm::expm1(-0.5 * a * a);
    v.copysign(u)
}

/// `f(x) = α h_n′(x) − h_s′(y − x)` with its first three derivatives and `h_n′(x)`, for
/// `0 ≤ x ≤ y`.
#[derive(Debug, Clone, Copy)]
struct MemEquation {
    f: f64,
    d1: f64,
    d2: f64,
    d3: f64,
    hn: f64,
}

#[inline]
fn mem_equation(y: f64, alpha: f64, x: f64) -> MemEquation {
    let t = y - x;
    let ex = (-0.5 * x * x).exp();
    let et = (-0.5 * t * t).exp();
    let erfc_x = libm::erfc(x * FRAC_1_SQRT_2);
    let erf_t = libm::erf(t * FRAC_1_SQRT_2);
    // h_n′(x) = x erfc + √(2/π)(1 − e^{−x²/2}); h_s′(t) = t erf − √(2/π)(1 − e^{−t²/2}).
    let hn = x * erfc_x + SQRT_2_OVER_PI * (1.0 - ex);
    let hs = t * erf_t - SQRT_2_OVER_PI * (1.0 - et);
    MemEquation {
        f: alpha * hn - hs,
        d1: alpha * erfc_x + erf_t,
        d2: -SQRT_2_OVER_PI * (alpha * ex + et),
        d3: SQRT_2_OVER_PI * (alpha * x * ex - t * et),
        hn,
    }
}

/// The two terms of the lower bracket `x₁ = h_s′(y)/(α + erf(y/√2))` that depend on `y` only
/// (cached per coefficient across the passes of the α search).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct YTerms {
    pub hs_y: f64,
    pub erf_y: f64,
}

impl YTerms {
    pub(crate) fn new(y: f64) -> Self {
        YTerms {
            hs_y: signal_information_derivative(y),
            erf_y: libm::erf(y * FRAC_1_SQRT_2),
        }
    }
}

/// MEM filtering of one coefficient in noise units: the minimiser `x* ∈ [0, y]` of
/// `h_s(y − x) + α h_n(x)` for `y ≥ 0`, `α ≥ 0` (`docs/methods/reconstruction-2d.md` §5.4). `α = 0`
/// gives `y`; `y = 0` gives 0.
///
/// `RootFinder` brackets the root in `[x₁, y]`, where `x₁ = h_s′(y)/(α + erf(y/√2))` is the
/// Newton step from 0 (a lower bound, by concavity), and runs Halley steps safeguarded by
/// bisection until a step is below 10⁻¹⁰ or the local cubic error model of Halley's method
/// bounds the remaining error by 10⁻¹¹. `Bisection` is the Sparse2D-compatible solver.
pub fn mem_shrink(y: f64, alpha: f64, solver: MemSolver) -> f64 {
    if y <= 0.0 {
        return 0.0;
    }
    if alpha <= 0.0 {
        return y;
    }
    match solver {
        MemSolver::RootFinder => root_finder(y, alpha, YTerms::new(y), f64::NAN).0,
        MemSolver::Bisection => bisection_compat(y, alpha),
    }
}

/// The clean solver with cached y terms and a starting guess (ignored unless inside the
/// bracket). Returns the root and `dx*/dα = −h_n′(x)/f′(x)` (for the next pass's predictor).
/// Requires `y > 0`, `α > 0`.
#[inline]
pub(crate) fn root_finder(y: f64, alpha: f64, yt: YTerms, guess: f64) -> (f64, f64) {
    let mut lo = (yt.hs_y / (alpha + yt.erf_y)).clamp(0.0, y);
    let mut hi = y;
    let mut x = if guess > lo && guess < hi { guess } else { lo };
    let mut slope = 0.0;
    for _ in 0..200 {
        let e = mem_equation(y, alpha, x);
        slope = -e.hn / e.d1;
        if e.f == 0.0 {
            return (x, slope);
        }
        if e.f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        // Halley: δ = 2 f f′ / (2 f′² − f f″); bisection when the step leaves (lo, hi).
        let den = 2.0 * e.d1 * e.d1 - e.f * e.d2;
        let delta = 2.0 * e.f * e.d1 / den;
        let next = x - delta;
        if !(next > lo && next < hi) {
            x = 0.5 * (lo + hi);
            if hi - lo <= ROOT_FINDER_TOL {
                return (x, slope);
            }
            continue;
        }
        if delta.abs() <= ROOT_FINDER_TOL {
            return (next, slope);
        }
        // Halley's error recursion e' ≈ K e³, K = (f″/2f′)² − f‴/(6f′), with e ≈ δ. The local
        // model is only trusted for steps small against every scale on which f′ varies: the unit
        // width of the Gaussians (|δ|(1 + x) ≤ 10⁻², which also bounds the relative change of
        // erfc(x/√2), ≈ x|δ|), the distance t = y − x over which erf(t/√2) ≈ 0.8 t varies
        // (|δ| ≤ t/10), and f″/f′ itself (|δ f″/f′| ≤ 0.1).
        let r = e.d2 / e.d1;
        let k = 0.25 * r * r - e.d3 / (6.0 * e.d1);
        let ad = delta.abs();
        if ad * (1.0 + next) <= 1e-2
            && ad <= 0.1 * (y - next)
            && (r * delta).abs() <= 0.1
            && k.abs() * ad * ad * ad <= 0.1 * ROOT_FINDER_TOL
        {
            return (next, slope);
        }
        x = next;
    }
    (x, slope)
}

/// Sparse2D-compatible bisection on `[0, y + 3]`: halve until the bracket is narrower than
/// 10⁻³ or 100 halvings were made; return the last midpoint. For `x > y` the equation uses the
/// odd extension of `h_s′`, so the root (and the bracket's sign change) is the same as on
/// `[0, y]`.
fn bisection_compat(y: f64, alpha: f64) -> f64 {
    bisection_with(y, |mid| {
        alpha * noise_information_derivative(mid) - signal_information_derivative(y - mid) < 0.0
    })
}

/// The bisection sequence of [`bisection_compat`] with the sign test `below(mid)` (`f(mid) < 0`).
#[inline]
fn bisection_with(y: f64, mut below: impl FnMut(f64) -> bool) -> f64 {
    let mut lo = 0.0_f64;
    let mut hi = y + 3.0;
    let mut mid = 0.5 * (lo + hi);
    for _ in 0..BISECTION_MAX_ITER {
        mid = 0.5 * (lo + hi);
        // Selects rather than branches: the decisions are unpredictable.
        let b = below(mid);
        lo = if b { mid } else { lo };
        hi = if b { hi } else { mid };
        if hi - lo < BISECTION_WIDTH {
            break;
        }
    }
    mid
}

/// Distance from the root below which [`bisection_replay`] evaluates `f` instead of comparing
/// with the root (100 × the root finder's tolerance).
const REPLAY_MARGIN: f64 = 1e-8;

/// The compat bisection replayed from an accurate root `x*` (error ≤ 10⁻¹⁰): `f(mid) < 0`
/// iff `mid < x*` since `f` is increasing, so only midpoints within 10⁻⁸ of `x*` need `f`
/// itself. Returns the same midpoint as [`bisection_compat`] whenever the rounding error of
/// `f` is below `f′ · 10⁻⁸` (always, in practice), at a fraction of its cost.
#[inline]
pub(crate) fn bisection_replay(y: f64, alpha: f64, root: f64) -> f64 {
    bisection_with(y, |mid| {
        if (mid - root).abs() > REPLAY_MARGIN {
            mid < root
        } else {
            alpha * noise_information_derivative(mid) - signal_information_derivative(y - mid) < 0.0
        }
    })
}

/// Number of coefficients whose compat bisections [`bisection_replay_lanes`] interleaves.
pub(crate) const REPLAY_LANES: usize = 8;

/// [`bisection_replay`] of `REPLAY_LANES` independent coefficients at once: the same float
/// operations per lane, interleaved so that the CPU overlaps the lanes' dependency chains
/// (one bisection is a serial chain of ~12 halvings). A lane stops updating once its bracket
/// is narrower than 10⁻³; the result of each lane equals [`bisection_compat`] as for
/// [`bisection_replay`].
#[inline]
pub(crate) fn bisection_replay_lanes(
    y: &[f64; REPLAY_LANES],
    alpha: &[f64; REPLAY_LANES],
    root: &[f64; REPLAY_LANES],
) -> [f64; REPLAY_LANES] {
    let mut lo = [0.0_f64; REPLAY_LANES];
    let mut hi = [0.0_f64; REPLAY_LANES];
    let mut mid = [0.0_f64; REPLAY_LANES];
    // All-ones while a lane runs; `near` collects midpoints within the margin of the root.
    let mut active = [u64::MAX; REPLAY_LANES];
    let mut near = [0_u64; REPLAY_LANES];
    let mut width = 0.0_f64;
    for l in 0..REPLAY_LANES {
        hi[l] = y[l] + 3.0;
        mid[l] = 0.5 * hi[l];
        width = width.max(hi[l]);
    }
    let mask = |c: bool| (c as u64).wrapping_neg();
    let select = |m: u64, a: f64, b: f64| f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m));
    // Halvings until the widest bracket is below 10⁻³ (+2 against rounding of hi − lo); lanes
    // that are done stop updating, so extra rounds change nothing.
    let rounds = ((width / BISECTION_WIDTH).log2().ceil() as usize + 2).min(BISECTION_MAX_ITER);
    for _ in 0..rounds {
        // Branch-free bit selects, lane-parallel: the decisions are unpredictable.
        for l in 0..REPLAY_LANES {
            let m = 0.5 * (lo[l] + hi[l]);
            let below = mask(m < root[l]);
            near[l] |= active[l] & mask((m - root[l]).abs() <= REPLAY_MARGIN);
            mid[l] = select(active[l], m, mid[l]);
            lo[l] = select(active[l] & below, m, lo[l]);
            hi[l] = select(active[l] & !below, m, hi[l]);
            active[l] &= mask(hi[l] - lo[l] >= BISECTION_WIDTH);
        }
    }
    for l in 0..REPLAY_LANES {
        // A midpoint within 10⁻⁸ of the root, or a lane still running: redo it exactly.
        if near[l] != 0 || active[l] != 0 {
            mid[l] = bisection_replay(y[l], alpha[l], root[l]);
        }
    }
    mid
}

/// `w̃ = sign(w) σ x*(|w|/σ; α)`: MEM filtering of a coefficient `w` with noise σ
/// (`docs/methods/reconstruction-2d.md` §5.4). Satisfies
/// `mem_filter(σu, σ, α) = σ mem_filter(u, 1, α)` and is odd in `w`.
pub fn mem_filter(w: f64, sigma: f64, alpha: f64, solver: MemSolver) -> f64 {
    (sigma * mem_shrink(w.abs() / sigma, alpha, solver)).copysign(w)
}

/// The MRLens rule for one band (`docs/methods/reconstruction-2d.md` §5.4): threshold `k_b`,
/// regularisation `α_b`, solver.
///
/// With `a = min(|w|/(k_b σ_b), 1)`: a coefficient with `a = 1` (`|w| ≥ k_b σ_b`) is kept
/// unchanged (bit-for-bit), one with `a < 10⁻⁷` is set to 0, and otherwise it is MEM-filtered
/// with the SNR-modulated `α_eff = α_b (1 − a)/a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MrLensRule {
    /// Detection threshold `k_b` in units of σ_b (> 0).
    pub k: f64,
    /// Band regularisation parameter `α_b` (≥ 0).
    pub alpha: f64,
    /// Root solver.
    pub solver: MemSolver,
}

impl MrLensRule {
    /// The filtered value of coefficient `w` with band noise `sigma_b > 0`. With `α_b = 0` the
    /// coefficient is returned unchanged.
    pub fn apply(&self, w: f64, sigma_b: f64) -> f64 {
        let y = w.abs() / sigma_b;
        let a = y / self.k;
        if a >= 1.0 || self.alpha == 0.0 {
            return w;
        }
        if a < MIN_SNR_FRACTION {
            return 0.0;
        }
        let alpha_eff = self.alpha * (1.0 - a) / a;
        (sigma_b * mem_shrink(y, alpha_eff, self.solver)).copysign(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[derive(serde::Deserialize)]
    struct MemRef {
        alpha: Vec<f64>,
        w: Vec<f64>,
        table_rows_alpha_cols_w: Vec<Vec<f64>>,
        mrlens_rule: RuleRef,
    }
    #[derive(serde::Deserialize)]
    struct RuleRef {
        sigma_b: f64,
        k_b: f64,
        alpha_b: f64,
        w: Vec<f64>,
        filtered: Vec<f64>,
    }

    fn reference() -> MemRef {
        let v = wlmap_testdata::reference_json("reconstruction_2d_values.json");
        serde_json::from_value(v["mem"].clone()).unwrap()
    }

    /// h_n(u) by composite Simpson quadrature of its defining integral (for the derivative test).
    fn h_n_quadrature(u: f64) -> f64 {
        let n = 2000;
        let h = u / n as f64;
        let g = |t: f64| t * libm::erfc((u - t) / 2f64.sqrt());
        let mut s = g(0.0) + g(u);
        for i in 1..n {
            s += g(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    #[test]
    fn information_derivatives_sum_to_u_and_match_quadrature() {
        for &u in &[0.0, 0.1, 0.7, 1.5, 3.0, 6.0] {
            // h_n′ + h_s′ = u exactly in real arithmetic; rounding of O(u) terms: 1e-15 relative.
            let s = noise_information_derivative(u) + signal_information_derivative(u);
            assert!((s - u).abs() <= 4e-16 * u.max(1.0), "u={u}: {s}");
            // Central difference of the Simpson integral: step 1e-4 gives O(1e-8) truncation
            // error on a smooth integrand with bounded third derivative; Simpson error ~1e-13.
            let d = 1e-4;
            if u > d {
                let num = (h_n_quadrature(u + d) - h_n_quadrature(u - d)) / (2.0 * d);
                assert!(
                    (num - noise_information_derivative(u)).abs() < 1e-7,
                    "u={u}"
                );
            }
        }
        assert_eq!(
            noise_information_derivative(-1.3),
            -noise_information_derivative(1.3)
        );
        assert_eq!(
            signal_information_derivative(-1.3),
            -signal_information_derivative(1.3)
        );
    }

    #[test]
    fn mem_table_matches_reference_with_the_root_finder() {
        let r = reference();
        for (i, &alpha) in r.alpha.iter().enumerate() {
            for (j, &w) in r.w.iter().enumerate() {
                let got = mem_filter(w, 1.0, alpha, MemSolver::RootFinder);
                let want = r.table_rows_alpha_cols_w[i][j];
                // Solver tolerance 1e-10; the reference is printed to 12 decimals.
                assert!(
                    (got - want).abs() < 1e-9,
                    "α={alpha} w={w}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn mem_table_matches_reference_with_the_compat_bisection() {
        let r = reference();
        for (i, &alpha) in r.alpha.iter().enumerate() {
            for (j, &w) in r.w.iter().enumerate() {
                let got = mem_filter(w, 1.0, alpha, MemSolver::Bisection);
                let want = r.table_rows_alpha_cols_w[i][j];
                // The last midpoint of a bracket narrower than 1e-3 is within 5e-4 of the root.
                assert!(
                    (got - want).abs() < 1e-3,
                    "α={alpha} w={w}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn mrlens_rule_matches_reference_examples() {
        let r = reference().mrlens_rule;
        let rule = MrLensRule {
            k: r.k_b,
            alpha: r.alpha_b,
            solver: MemSolver::RootFinder,
        };
        for (&w, &want) in r.w.iter().zip(&r.filtered) {
            let got = rule.apply(w, r.sigma_b);
            // Root-finder tolerance 1e-10 (σ_b = 1), reference printed to 12 decimals.
            assert!((got - want).abs() < 1e-9, "w={w}: {got} vs {want}");
        }
    }

    #[test]
    fn significant_coefficients_are_kept_bit_for_bit() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for _ in 0..1000 {
            let sigma_b: f64 = rng.random_range(1e-3..10.0);
            let k: f64 = rng.random_range(0.5..6.0);
            let rule = MrLensRule {
                k,
                alpha: rng.random_range(0.0..100.0),
                solver: MemSolver::RootFinder,
            };
            let w =
                k * sigma_b * rng.random_range(1.0..50.0) * if rng.random() { 1.0 } else { -1.0 };
            if w.abs() >= k * sigma_b {
                assert_eq!(rule.apply(w, sigma_b).to_bits(), w.to_bits());
            }
        }
        // Exactly at the threshold (a = 1) the coefficient is kept as well.
        let rule = MrLensRule {
            k: 3.0,
            alpha: 1.0,
            solver: MemSolver::RootFinder,
        };
        assert_eq!(rule.apply(3.0, 1.0), 3.0);
        assert_eq!(rule.apply(-3.0, 1.0), -3.0);
    }

    #[test]
    fn mem_filter_scales_with_sigma_and_is_odd() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        for _ in 0..300 {
            let u: f64 = rng.random_range(-6.0..6.0);
            let sigma: f64 = rng.random_range(1e-3..1e3);
            let alpha: f64 = rng.random_range(0.0..20.0);
            for solver in [MemSolver::RootFinder, MemSolver::Bisection] {
                let unit = mem_filter(u, 1.0, alpha, solver);
                let scaled = mem_filter(sigma * u, sigma, alpha, solver);
                // (σu)/σ rounds u by at most one ulp; the root finder's result then moves by at
                // most its tolerance (1e-10) relative to the unit solve, hence 2e-10 σ.
                // The bisection's decisions are discrete; a one-ulp change of y could flip one
                // near-zero decision only if f(mid) ≈ 0, so compare to its width 1e-3 σ.
                let tol = match solver {
                    MemSolver::RootFinder => 2e-10 * sigma,
                    MemSolver::Bisection => 1e-3 * sigma,
                };
                assert!(
                    (scaled - sigma * unit).abs() <= tol,
                    "u={u} σ={sigma} α={alpha}"
                );
                assert_eq!(mem_filter(-u, 1.0, alpha, solver), -unit);
            }
        }
    }

    #[test]
    fn root_is_a_minimum_inside_the_interval() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        for _ in 0..500 {
            let y: f64 = rng.random_range(0.0..8.0);
            let alpha: f64 = 10f64.powf(rng.random_range(-8.0..3.0));
            let x = mem_shrink(y, alpha, MemSolver::RootFinder);
            assert!((0.0..=y).contains(&x), "y={y} α={alpha} x={x}");
            // f changes sign across x ± 1e-9 (ten times the tolerance), unless clipped at 0 or y.
            let f = |x: f64| mem_equation(y, alpha, x).f;
            if x - 1e-9 > 0.0 {
                assert!(f(x - 1e-9) <= 0.0, "y={y} α={alpha}");
            }
            if x + 1e-9 < y {
                assert!(f(x + 1e-9) >= 0.0, "y={y} α={alpha}");
            }
            // Warm starts reach the same root to the tolerance (two solves, 1e-10 each).
            if y > 0.0 {
                let guess = y * rng.random::<f64>();
                let (xw, _) = root_finder(y, alpha, YTerms::new(y), guess);
                assert!((xw - x).abs() < 2e-10, "y={y} α={alpha}: {xw} vs {x}");
                // The replayed bisection (alone or in lanes) is the literal one, bit for bit.
                let mut ys = [0.0; REPLAY_LANES];
                let mut als = [0.0; REPLAY_LANES];
                let mut roots = [0.0; REPLAY_LANES];
                for l in 0..REPLAY_LANES {
                    ys[l] = y * (1.0 + l as f64) / 3.0;
                    als[l] = alpha * (0.5 + l as f64);
                    roots[l] = mem_shrink(ys[l], als[l], MemSolver::RootFinder);
                }
                let lanes = bisection_replay_lanes(&ys, &als, &roots);
                for l in 0..REPLAY_LANES {
                    assert_eq!(
                        lanes[l].to_bits(),
                        bisection_compat(ys[l], als[l]).to_bits(),
                        "y={} α={}",
                        ys[l],
                        als[l]
                    );
                }
                assert_eq!(
                    bisection_replay(y, alpha, x).to_bits(),
                    bisection_compat(y, alpha).to_bits(),
                    "y={y} α={alpha}"
                );
            }
        }
    }

    /// The root by 200 plain bisections of [0, y] (width y·2⁻²⁰⁰: exact to rounding).
    fn reference_root(y: f64, alpha: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, y);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mem_equation(y, alpha, mid).f < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn root_finder_matches_plain_bisection_over_wide_ranges() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        for _ in 0..3000 {
            let y: f64 = rng.random_range(1e-6..30.0);
            let alpha: f64 = 10f64.powf(rng.random_range(-10.0..10.0));
            let want = reference_root(y, alpha);
            // Cold, and warm from a random guess or from a nearby root (the pipeline's case).
            let guesses = [f64::NAN, y * rng.random::<f64>(), want * (1.0 + 1e-3)];
            for guess in guesses {
                let (got, _) = root_finder(y, alpha, YTerms::new(y), guess);
                // Solver tolerance 1e-10 plus the rounding of f near the root (|f| ≈ 1e-16
                // (α y + y²) over f′ ≥ erf(t/√2)): 2e-10 covers both on this range.
                assert!(
                    (got - want).abs() <= 2e-10,
                    "y={y} α={alpha} guess={guess}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn tiny_snr_coefficients_are_set_to_zero_and_zero_alpha_keeps_the_coefficient() {
        let rule = MrLensRule {
            k: 3.0,
            alpha: 1.0,
            solver: MemSolver::RootFinder,
        };
        assert_eq!(rule.apply(1e-8, 1.0), 0.0);
        assert_eq!(mem_shrink(2.5, 0.0, MemSolver::RootFinder), 2.5);
        assert_eq!(mem_shrink(0.0, 3.0, MemSolver::Bisection), 0.0);
    }
}
