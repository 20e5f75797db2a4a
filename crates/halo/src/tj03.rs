//! Lensing functions of the truncated NFW profile (Takada & Jain 2003a eq. 27, 2003b eq. 17).
//!
//! With x = R/r_s and c = r_vir/r_s, the halo has Σ(R) = 2ρ_s r_s F(x),
//! Σ̄(<R) = 4ρ_s r_s h(x)/x² and ΔΣ(R) = 2ρ_s r_s G(x), G = 2h/x² − F (`docs/methods/simulation.md`
//! §5). For x < c (`docs/methods/simulation.md` §5.1):
//! B(x) = √(c² − x²)/(1+c), q(x) = (x² + c)/(x(1+c)),
//! J(x) = arccosh(q)/√(1−x²) (x < 1), arccos(q)/√(x²−1) (1 < x < c), J(1) = √((c−1)/(c+1)).
//! Everything is evaluated in the cancellation-free forms of §5.4.

use wlmap_cosmo::GaussLegendre;

/// Half-width of the window around x = 1 where F = (J − B)/(1 − x²) cancels and its integral
/// form is used instead (`docs/methods/simulation.md` §5.4).
const NEAR_1_HALF_WIDTH: f64 = 1e-4;

/// m(c) = ln(1+c) − c/(1+c): the NFW mass inside r_s·c in units of 4πρ_s r_s³.
pub fn nfw_m(c: f64) -> f64 {
    c.ln_1p() - c / (1.0 + c)
}

/// arccosh(1 + ε) = ln(1 + ε + √(ε(2 + ε))), accurate for small ε ≥ 0.
#[inline]
fn acosh_1p(eps: f64) -> f64 {
    (eps + (eps * (2.0 + eps)).sqrt()).ln_1p()
}

/// B(x) = √((c − x)(c + x))/(1 + c) for 0 < x < c.
#[inline]
fn aux_b(x: f64, c: f64) -> f64 {
    ((c - x) * (c + x)).sqrt() / (1.0 + c)
}

/// J(x) for 0 < x < c with q − 1 = (1−x)(c−x)/(x(1+c)) factored, arccosh through log1p and
/// arccos(1 − δ) = 2 arcsin(√(δ/2)): no cancellation anywhere, including x → 1.
#[inline]
fn aux_j(x: f64, c: f64) -> f64 {
    if x < 1.0 {
        let eps = (1.0 - x) * (c - x) / (x * (1.0 + c));
        acosh_1p(eps) / ((1.0 - x) * (1.0 + x)).sqrt()
    } else if x > 1.0 {
        let delta = (x - 1.0) * (c - x) / (x * (1.0 + c));
        2.0 * (0.5 * delta).sqrt().asin() / ((x - 1.0) * (x + 1.0)).sqrt()
    } else {
        ((c - 1.0) / (c + 1.0)).sqrt()
    }
}

/// F(1) = √(c² − 1)(c + 2)/[3(1+c)²] (= T/2 − T³/6, T = √((c−1)/(c+1))).
pub fn tj03_f_at_1(c: f64) -> f64 {
    ((c - 1.0) * (c + 1.0)).sqrt() * (c + 2.0) / (3.0 * (1.0 + c) * (1.0 + c))
}

/// F′(1) = −c/[(1+c)² √(c² − 1)] − T/2 + T⁵/10.
pub fn tj03_f_slope_at_1(c: f64) -> f64 {
    let t = ((c - 1.0) / (c + 1.0)).sqrt();
    -c / ((1.0 + c) * (1.0 + c) * ((c - 1.0) * (c + 1.0)).sqrt()) - 0.5 * t + t.powi(5) / 10.0
}

/// Convergence profile F(x) of the truncated NFW halo (TJ03a eq. 27): κ = 2κ_s F(x).
///
/// F = [J(x) − B(x)]/(1 − x²) for x < c, with (1 − x²) = (1 − x)(1 + x); for |x − 1| < 10⁻⁴,
/// where that quotient cancels (relative error ~10⁻¹⁶/|x − 1|), the 48-point Gauss–Legendre
/// integral form [`tj03_f_integral`] (error ≲ 5×10⁻¹⁵) is used — the second option of
/// `docs/methods/simulation.md` §5.4. (The first option, the linearisation F(1) + F′(1)(x − 1),
/// errs by 1.3×10⁻⁸ at c = 4 but by 1.3×10⁻⁷ at c = 2 and fails the spec's own 10⁻⁷ test there.)
/// F = 0 for x ≥ c. F(0) = +∞ (logarithmic divergence; handle θ = 0 by the cell-mean rule,
/// `docs/methods/simulation.md` §6.3); NaN for x < 0 or NaN.
pub fn tj03_f(x: f64, c: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x >= c {
        return 0.0;
    }
    if x == 0.0 {
        return f64::INFINITY;
    }
    if x == 1.0 {
        return tj03_f_at_1(c);
    }
    if (x - 1.0).abs() < NEAR_1_HALF_WIDTH {
        return tj03_f_integral(x, c);
    }
    (aux_j(x, c) - aux_b(x, c)) / ((1.0 - x) * (1.0 + x))
}

/// F(x) from its integral form F = ∫₀^{arccosh(c/x)} dv/(1 + x cosh v)²
/// (`docs/methods/simulation.md` §5.2), with a 48-point Gauss–Legendre rule (smooth bounded
/// integrand: error ≲ 5×10⁻¹⁵ for x ≳ 10⁻³). Slower than the closed form (48 cosh); used by
/// [`tj03_f`] near x = 1 and as an oracle.
pub fn tj03_f_integral(x: f64, c: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x >= c {
        return 0.0;
    }
    if x == 0.0 {
        return f64::INFINITY;
    }
    static RULE: std::sync::OnceLock<GaussLegendre> = std::sync::OnceLock::new();
    let gl = RULE.get_or_init(|| GaussLegendre::new(48));
    let vmax = acosh_1p((c - x) / x);
    gl.integrate(0.0, vmax, |v| {
        let d = 1.0 + x * v.cosh();
        1.0 / (d * d)
    })
}

/// Projected-mass function h(x) (`docs/methods/simulation.md` §5.3): M_2D(<R) = 4πρ_s r_s³ h(x),
/// and κ̄(<R) = 4κ_s h(x)/x². For 0 < x < c: h = m(c) + B(x) − arccosh(c/x) + J(x) with
/// arccosh(c/x) = arccosh(1 + (c − x)/x) via log1p; h = m(c) exactly for x ≥ c (the whole
/// halo); h(0) = 0; NaN for x < 0. For x ≪ 1 the terms cancel (h ≈ x²[ln(2/x) − …]/2 against
/// O(ln(c/x)) terms), costing ~log10(ln(c/x)/h) digits: 3×10⁻¹² relative at x = 0.01.
pub fn tj03_h(x: f64, c: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x >= c {
        return nfw_m(c);
    }
    if x == 0.0 {
        return 0.0;
    }
    nfw_m(c) + aux_b(x, c) - acosh_1p((c - x) / x) + aux_j(x, c)
}

/// Shear profile G(x) = 2h(x)/x² − F(x) (`docs/methods/simulation.md` §5.3): γ_t = 2κ_s G(x),
/// ΔΣ = 2ρ_s r_s G. For x ≥ c, G = 2m(c)/x² (point mass); G(0) = ½ (limit); NaN for x < 0.
pub fn tj03_g(x: f64, c: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x >= c {
        return 2.0 * nfw_m(c) / (x * x);
    }
    if x == 0.0 {
        return 0.5;
    }
    2.0 * tj03_h(x, c) / (x * x) - tj03_f(x, c)
}

/// The independent closed form of G (Takada & Jain 2003b, eq. 17), a test oracle. With
/// p = 1+c, Q = 1 − x², r = √(c² − x²), q = (x² + c)/(x p):
/// - x < 1: G = x⁻² {[(1 + 1/Q) r − 2c]/p + 2 ln(x p/(c + r)) + (3 − 1/Q)|Q|^{−1/2} arccosh q};
/// - 1 < x ≤ c: the same with arccos q;
/// - x = 1: G = [(10 + c/p) r − 6c]/(3p) + 2 ln(p/(c + r));
/// - x > c: G = 2m(c)/x².
///
/// Evaluated literally (no special care): ill-conditioned within ~10⁻³ of x = 1.
pub fn tj03_g_closed_form(x: f64, c: f64) -> f64 {
    if x > c {
        return 2.0 * nfw_m(c) / (x * x);
    }
    let p = 1.0 + c;
    let r = (c * c - x * x).sqrt();
    if x == 1.0 {
        return ((10.0 + c / p) * r - 6.0 * c) / (3.0 * p) + 2.0 * (p / (c + r)).ln();
    }
    let big_q = 1.0 - x * x;
    let q = (x * x + c) / (x * p);
    let angle = if x < 1.0 {
        q.acosh()
    } else {
        q.min(1.0).acos()
    };
    ((((1.0 + 1.0 / big_q) * r - 2.0 * c) / p)
        + 2.0 * (x * p / (c + r)).ln()
        + (3.0 - 1.0 / big_q) * angle / big_q.abs().sqrt())
        / (x * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("simulation_values.json")
    }

    fn rel(a: f64, b: f64) -> f64 {
        if b == 0.0 {
            a.abs()
        } else {
            (a / b - 1.0).abs()
        }
    }

    #[test]
    fn tj03_functions_match_the_reference_for_c4() {
        let r = &reference()["tj03_functions_c4"];
        let c = 4.0;
        assert!(rel(nfw_m(c), r["m_c"].as_f64().unwrap()) < 1e-15);
        assert!(rel(tj03_f_at_1(c), r["F_at_1"].as_f64().unwrap()) < 1e-14);
        assert!(rel(tj03_f_slope_at_1(c), r["dF_dx_at_1"].as_f64().unwrap()) < 1e-14);
        for row in r["rows"].as_array().unwrap() {
            let v: Vec<f64> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let x = v[0];
            // Spec test 5: relative 1e-10 away from x = 1 (the reference row at x = 1 is the
            // exact F(1), which the linearisation returns exactly).
            assert!(rel(tj03_f(x, c), v[1]) < 1e-10, "F({x}) = {}", tj03_f(x, c));
            assert!(rel(tj03_h(x, c), v[2]) < 1e-10, "h({x}) = {}", tj03_h(x, c));
            assert!(rel(tj03_g(x, c), v[3]) < 1e-10, "G({x}) = {}", tj03_g(x, c));
        }
        // h(x ≥ c) = m(c) exactly: the total projected mass is M_vir.
        assert_eq!(tj03_h(4.8, c), nfw_m(c));
        assert_eq!(tj03_h(c, c), nfw_m(c));
        assert_eq!(tj03_f(4.8, c), 0.0);
    }

    #[test]
    fn tj03_functions_near_x_equal_1_match_the_reference() {
        let r = &reference()["tj03_functions_c4"]["near_x_equal_1"];
        for row in r["rows"].as_array().unwrap() {
            let v: Vec<f64> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let x = v[0];
            // The reference is the same 48-point integral (ours uses it inside |x − 1| < 1e-4,
            // and the cancelling quotient, error ~1e-16/|x − 1| ≤ 1e-12, at 1 ± 1e-4): 1e-11.
            assert!(rel(tj03_f(x, 4.0), v[1]) < 1e-11, "F({x})");
            // h has no cancellation near 1 (factored forms): 1e-10.
            assert!(rel(tj03_h(x, 4.0), v[2]) < 1e-10, "h({x})");
        }
    }

    #[test]
    fn tj03_g_closed_form_matches_the_reference_for_c4() {
        let r = &reference()["tj03_functions_c4"]["G_closed_form_TJ03b"];
        for row in r["rows"].as_array().unwrap() {
            let (x, g) = (row[0].as_f64().unwrap(), row[1].as_f64().unwrap());
            let tol = if (x - 1.0).abs() < 1e-3 { 1e-7 } else { 1e-10 };
            assert!(rel(tj03_g_closed_form(x, 4.0), g) < tol, "oracle G({x})");
            // Our G (from h and F) is well conditioned at these x (none is inside F's
            // linearisation window except x = 1, where it is exact): 1e-10.
            assert!(rel(tj03_g(x, 4.0), g) < 1e-10, "G({x})");
        }
    }

    #[test]
    fn g_from_h_and_f_equals_the_tj03b_closed_form() {
        // Spec test 5: c ∈ {2, 3, 4, 5, 7, 10}, x from 0.01 to 3c: relative 1e-10 away from
        // x = 1. Near 1 the literal oracle is the inaccurate side: its term
        // T = (3 − 1/Q)|Q|^{−1/2} acosh q ≈ −Q^{−3/2} √(2(q − 1)) cancels against the others
        // down to G ≈ 0.28, and q formed directly carries an absolute error ≈ 4ε (four
        // roundings), i.e. δT ≈ 4ε Q^{−3/2}/√(2(q − 1)). That predicts the measured 1.3e-7 at
        // c = 2, x = 1.00005 and 2e-8 at c = 5, x = 0.9999; our G is smooth there (see
        // `g_is_smooth_through_x_1`). Tolerance: 1e-10 + δT/(x² G).
        for &c in &[2.0f64, 3.0, 4.0, 5.0, 7.0, 10.0] {
            let n = 400;
            let (lo, hi) = (0.01f64.ln(), (3.0 * c).ln());
            let mut xs: Vec<f64> = (0..=n)
                .map(|i| (lo + (hi - lo) * i as f64 / n as f64).exp())
                .collect();
            xs.extend([
                0.999,
                0.9999,
                0.99995,
                1.0,
                1.00005,
                1.0001,
                1.001,
                c * 0.999,
                c,
            ]);
            for x in xs {
                let a = tj03_g(x, c);
                let b = tj03_g_closed_form(x, c);
                let q_minus_1 = ((1.0 - x) * (c - x) / (x * (1.0 + c))).abs();
                let big_q = ((1.0 - x) * (1.0 + x)).abs();
                let tol = if x == 1.0 {
                    1e-14
                } else {
                    let dt = 4.0 * f64::EPSILON / (big_q.powf(1.5) * (2.0 * q_minus_1).sqrt());
                    1e-10 + dt / (x * x * b)
                };
                assert!(rel(a, b) < tol, "c = {c}, x = {x}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn g_is_smooth_through_x_1() {
        // Second differences with step 5e-5 are G″ h² ≈ 2.5e-9 G″ (G″ = O(1)); any
        // cancellation noise above ~1e-10 would show. |Δ²G| < 1e-8 and the symmetric
        // difference matches the slope from well-conditioned points at ±1e-3 to 1e-5.
        for &c in &[2.0, 4.0, 10.0] {
            let h = 5e-5;
            for &x0 in &[1.0 - h, 1.0, 1.0 + h] {
                let d2 = tj03_g(x0 + h, c) - 2.0 * tj03_g(x0, c) + tj03_g(x0 - h, c);
                assert!(d2.abs() < 1e-8, "c = {c}, x = {x0}: Δ²G = {d2}");
            }
            let near = (tj03_g(1.0 + h, c) - tj03_g(1.0 - h, c)) / (2.0 * h);
            let far = (tj03_g(1.001, c) - tj03_g(0.999, c)) / 2e-3;
            assert!((near - far).abs() < 1e-5, "c = {c}");
        }
    }

    #[test]
    fn f_matches_its_gauss_legendre_integral() {
        // Spec test 5: 1e-12 (inside |x − 1| < 1e-4 both sides are the same integral).
        for &c in &[2.0, 4.0, 10.0] {
            for i in 0..200 {
                let x = 0.01 * (300.0f64 * c).powf(i as f64 / 200.0);
                if x >= c {
                    continue;
                }
                let tol = 1e-12;
                let (a, b) = (tj03_f(x, c), tj03_f_integral(x, c));
                assert!(rel(a, b) < tol, "c = {c}, x = {x}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn h_is_the_integral_of_x_f() {
        // h(x) = ∫₀ˣ t F(t) dt (cylinder mass of Σ). Substituting t = x s² removes the
        // t ln t behaviour at 0: ∫₀¹ 2 x² s³ F(x s²) ds, 48-point rule on 8 pieces, F from its
        // integral form: exact to ~1e-14. Tolerance 1e-11 covers h's small-x cancellation.
        let gl = GaussLegendre::new(48);
        for &c in &[3.0, 4.0] {
            for &x in &[0.01, 0.1, 0.5, 0.9, 2.0, 2.9] {
                let want = gl.integrate_composite(0.0, 1.0, 8, |s| {
                    2.0 * x * x * s * s * s * tj03_f_integral(x * s * s, c)
                });
                assert!(rel(tj03_h(x, c), want) < 1e-11, "c = {c}, x = {x}");
            }
        }
    }

    #[test]
    fn profiles_are_continuous_at_x_1_and_at_the_truncation_radius() {
        let c = 4.0;
        let e = 1e-9;
        // h and G continuous at 1 (no cancellation: 1e-12 change over 2e-9 in x).
        for f in [tj03_h, tj03_g] {
            assert!(rel(f(1.0 - e, c), f(1.0 + e, c)) < 1e-8);
            assert!(rel(f(1.0, c), f(1.0 + e, c)) < 1e-8);
        }
        // At c: F(c⁻) → 0 like √(c − x); h(c⁻) → m(c); G continuous.
        assert!(tj03_f(c * (1.0 - 1e-12), c) < 1e-6);
        assert!(rel(tj03_h(c * (1.0 - 1e-12), c), nfw_m(c)) < 1e-11);
        assert!(rel(tj03_g(c * (1.0 - 1e-12), c), tj03_g(c, c)) < 1e-6);
        // The edges of the near-1 window: the quotient there is good to ~1e-12, the
        // integral to 5e-15, so the jump is ≤ 1e-11 relative; F(1) = the closed F(1).
        for x in [1.0 - NEAR_1_HALF_WIDTH, 1.0 + NEAR_1_HALF_WIDTH] {
            let inside = tj03_f(x - 1e-12 * (x - 1.0).signum(), c);
            assert!(rel(inside, tj03_f(x, c)) < 1e-11, "window edge {x}");
        }
        assert!(rel(tj03_f_integral(1.0, c), tj03_f_at_1(c)) < 1e-14);
        // The linearisation of `docs/methods/simulation.md` §5.4 is the tangent: F(1 ± 1e-5) vs
        // F(1) ± F′(1)·1e-5 to O((1e-5)²) = 1e-10 relative.
        let lin = tj03_f_at_1(c) + tj03_f_slope_at_1(c) * 1e-5;
        assert!(rel(tj03_f(1.0 + 1e-5, c), lin) < 1e-9);
    }

    #[test]
    fn small_x_limits() {
        let c = 4.0;
        // G → ½ (γ_t → κ_s at the centre); F ≈ ln(2/x) − 1 − [ln((1+c)/c) − 1/(1+c)].
        assert!((tj03_g(1e-4, c) - 0.5).abs() < 1e-3);
        let x: f64 = 1e-5;
        let approx = (2.0 / x).ln() - 1.0 - (((1.0 + c) / c).ln() - 1.0 / (1.0 + c));
        assert!(rel(tj03_f(x, c), approx) < 1e-8);
        assert_eq!(tj03_g(0.0, c), 0.5);
        assert_eq!(tj03_h(0.0, c), 0.0);
        assert!(tj03_f(0.0, c).is_infinite());
        assert!(tj03_f(-1.0, c).is_nan());
    }
}
