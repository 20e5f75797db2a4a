//! The lower incomplete gamma function γ(s, x) = ∫₀ˣ t^{s−1} e^{−t} dt.

/// γ(s, x) for s > 0, x ≥ 0.
///
/// For x < s + 1 the series γ = x^s e^{−x} Σₙ xⁿ / [s (s+1) ⋯ (s+n)] (all terms positive, so
/// no cancellation); otherwise Γ(s) − Γ(s, x) with the Legendre continued fraction for Γ(s, x)
/// evaluated by the modified Lentz method (Abramowitz & Stegun 6.5.29 and 6.5.31). Relative
/// accuracy ~10⁻¹⁵ in both regimes (the subtraction loses nothing since Γ(s, x) < Γ(s)/2 there).
pub(crate) fn lower_incomplete_gamma(s: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x < s + 1.0 {
        lower_incomplete_gamma_series(s, x)
    } else {
        libm::tgamma(s) - upper_incomplete_gamma_cf(s, x)
    }
}

/// γ(s, x) = x^s e^{−x} Σₙ xⁿ / [s (s+1) ⋯ (s+n)].
fn lower_incomplete_gamma_series(s: f64, x: f64) -> f64 {
    let mut term = 1.0 / s;
    let mut sum = term;
    let mut k = s;
    for _ in 0..10_000 {
        k += 1.0;
        term *= x / k;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum * (s * x.ln() - x).exp()
}

/// Γ(s, x) by the continued fraction e^{−x} x^s · 1/(x + 1 − s − 1(1−s)/(x + 3 − s − …)),
/// convergent for x > s + 1.
fn upper_incomplete_gamma_cf(s: f64, x: f64) -> f64 {
    let tiny = 1e-300;
    let mut b = x + 1.0 - s;
    let mut c = 1.0 / tiny;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..10_000 {
        let an = -(i as f64) * (i as f64 - s);
        b += 2.0;
        d = an * d + b;
        if d.abs() < tiny {
            d = tiny;
        }
        c = b + an / c;
        if c.abs() < tiny {
            c = tiny;
        }
        d = 1.0 / d;
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (s * x.ln() - x).exp() * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incomplete_gamma_of_integer_order_has_the_closed_form() {
        // γ(2, x) = 1 − (1 + x) e^{−x}; γ(1, x) = 1 − e^{−x}. Relative 1e-13: the closed form
        // for γ(2, x) loses ~log10(1/γ) digits to cancellation (γ(2, 0.3) ≈ 0.037).
        for &x in &[0.3f64, 1.0, 2.9, 3.1, 4.68, 10.0, 40.0] {
            let g2 = 1.0 - (1.0 + x) * (-x).exp();
            assert!(
                (lower_incomplete_gamma(2.0, x) / g2 - 1.0).abs() < 1e-13,
                "x = {x}"
            );
            let g1 = -(-x).exp_m1();
            assert!(
                (lower_incomplete_gamma(1.0, x) / g1 - 1.0).abs() < 1e-14,
                "x = {x}"
            );
        }
    }

    #[test]
    fn incomplete_gamma_of_small_argument_matches_its_alternating_series() {
        // γ(2, x) = Σ_k (−1)^k x^{k+2} / (k! (k+2)); 12 terms at x = 0.01 are exact to 1e-30.
        let x: f64 = 0.01;
        let mut fact = 1.0;
        let mut want = 0.0;
        for k in 0..12 {
            if k > 0 {
                fact *= k as f64;
            }
            want += (-1f64).powi(k) * x.powi(k + 2) / (fact * (k as f64 + 2.0));
        }
        assert!((lower_incomplete_gamma(2.0, x) / want - 1.0).abs() < 1e-14);
    }

    #[test]
    fn series_and_continued_fraction_agree_at_the_regime_switch() {
        // Both are accurate to ~1e-15 at x = s + 1 (the CF converges slowest there):
        // relative 1e-13 allows for tgamma's error and the subtraction.
        for &s in &[0.5, 2.0, 2.6667, 7.3] {
            let x = s + 1.0;
            let series = lower_incomplete_gamma_series(s, x);
            let cf = libm::tgamma(s) - upper_incomplete_gamma_cf(s, x);
            assert!(
                (series / cf - 1.0).abs() < 1e-13,
                "s = {s}: {series} vs {cf}"
            );
        }
    }
}
