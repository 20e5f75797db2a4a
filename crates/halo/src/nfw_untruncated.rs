//! Untruncated NFW lensing functions (Wright & Brainerd 2000, astro-ph/9908213), reference only.
//!
//! Same normalisation as the truncated functions of [`crate::tj03_f`]: Σ = 2ρ_s r_s F_NFW(x),
//! Σ̄(<R) = 4ρ_s r_s h_NFW(x)/x², ΔΣ = 2ρ_s r_s G_NFW(x). They are the c → ∞ limits of the TJ03
//! functions and valid γ_t references only at R ≲ 0.3 r_vir (`docs/methods/simulation.md` §5.3);
//! the simulation never uses them.

/// The common term A(x) = artanh(√((1−x)/(1+x)))·2/√(1−x²) (x < 1),
/// arctan(√((x−1)/(1+x)))·2/√(x²−1) (x > 1), 1 at x = 1.
fn wb_a(x: f64) -> f64 {
    if x < 1.0 {
        let s = ((1.0 - x) / (1.0 + x)).sqrt();
        // artanh(s) = ½ ln((1+s)/(1−s)) = ½ log1p(2s/(1−s))
        (2.0 * s / (1.0 - s)).ln_1p() / ((1.0 - x) * (1.0 + x)).sqrt()
    } else if x > 1.0 {
        let s = ((x - 1.0) / (1.0 + x)).sqrt();
        2.0 * s.atan() / ((x - 1.0) * (x + 1.0)).sqrt()
    } else {
        1.0
    }
}

/// F_NFW(x) = [1 − A(x)]/(x² − 1), F_NFW(1) = 1/3; linearised as 1/3 − (2/5)(x − 1) for
/// |x − 1| < 10⁻⁴ where the quotient cancels. +∞ at 0.
pub fn nfw_untruncated_f(x: f64) -> f64 {
    if x == 0.0 {
        return f64::INFINITY;
    }
    if (x - 1.0).abs() < 1e-4 {
        return 1.0 / 3.0 - 0.4 * (x - 1.0);
    }
    (1.0 - wb_a(x)) / ((x - 1.0) * (x + 1.0))
}

/// h_NFW(x) = ln(x/2) + A(x) (projected mass in units of 4πρ_s r_s³). 0 at x = 0.
pub fn nfw_untruncated_h(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    (0.5 * x).ln() + wb_a(x)
}

/// G_NFW(x) = 2h_NFW(x)/x² − F_NFW(x) (tangential shear γ_t = 2κ_s G_NFW). ½ at x = 0.
pub fn nfw_untruncated_g(x: f64) -> f64 {
    if x == 0.0 {
        return 0.5;
    }
    2.0 * nfw_untruncated_h(x) / (x * x) - nfw_untruncated_f(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{tj03_f, tj03_g, tj03_h};

    #[test]
    fn untruncated_nfw_is_the_large_c_limit_of_tj03() {
        // Truncation corrections vanish as c → ∞: at c = 1e6 they are O(x/c) ≲ 1e-5
        // relative for x ≤ 5 (F) and smaller for h; tolerance 1e-4.
        let c = 1e6;
        for &x in &[0.05, 0.3, 0.8, 1.5, 3.0, 5.0] {
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            assert!(rel(tj03_f(x, c), nfw_untruncated_f(x)) < 1e-4, "F({x})");
            assert!(rel(tj03_h(x, c), nfw_untruncated_h(x)) < 1e-4, "h({x})");
            assert!(rel(tj03_g(x, c), nfw_untruncated_g(x)) < 1e-4, "G({x})");
        }
    }

    #[test]
    fn untruncated_nfw_is_continuous_at_x_1() {
        // Across the linearised window: quadratic remainder ~ (1e-4)² ≈ 1e-8 relative.
        for x in [1.0f64 - 1e-4, 1.0 + 1e-4] {
            let inner = nfw_untruncated_f(x - 1e-13 * (x - 1.0).signum());
            assert!((inner / nfw_untruncated_f(x) - 1.0).abs() < 2e-8);
        }
        let e = 1e-9;
        assert!((nfw_untruncated_h(1.0 - e) / nfw_untruncated_h(1.0 + e) - 1.0).abs() < 1e-8);
    }
}
