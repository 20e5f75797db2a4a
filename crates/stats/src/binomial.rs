//! Uncertainties of rates.

/// z of a two-sided 95 % interval, Φ⁻¹(0.975).
pub const Z_95: f64 = 1.959_963_984_540_054;

/// Wilson score interval for a binomial proportion k/n (Wilson 1927):
/// centre = (p̂ + z²/2n)/(1 + z²/n), half-width = z sqrt(p̂(1 − p̂)/n + z²/4n²)/(1 + z²/n).
/// Returns (0, 1) for n = 0.
pub fn wilson_interval(k: u64, n: u64, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let n = n as f64;
    let p = k as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Standard error of a mean count per trial, sqrt(total)/n, for Poisson-distributed totals.
pub fn poisson_rate_error(total: u64, n: u64) -> f64 {
    if n == 0 {
        f64::NAN
    } else {
        (total as f64).sqrt() / n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_the_closed_form_example() {
        // k = 45, n = 100, z = 1.96: the textbook values 0.3561 … 0.5475 (Newcombe 1998, table I
        // style computation done by hand from the formula).
        let (lo, hi) = wilson_interval(45, 100, 1.96);
        let p = 0.45;
        let z2: f64 = 1.96 * 1.96;
        let c = (p + z2 / 200.0) / (1.0 + z2 / 100.0);
        let h = 1.96 * (p * (1.0 - p) / 100.0 + z2 / 40000.0).sqrt() / (1.0 + z2 / 100.0);
        assert!((lo - (c - h)).abs() < 1e-15 && (hi - (c + h)).abs() < 1e-15);
        assert!((lo - 0.3561).abs() < 1e-4 && (hi - 0.5475).abs() < 1e-4);
    }

    #[test]
    fn wilson_interval_stays_inside_unit_interval_at_the_extremes() {
        // For k = 0 the lower bound is exactly 0 in exact arithmetic (centre = half-width);
        // allow rounding of a few ulps of the O(0.04) centre.
        let (lo, hi) = wilson_interval(0, 50, Z_95);
        assert!(lo.abs() < 1e-16);
        assert!(hi > 0.0 && hi < 0.1);
        let (lo, hi) = wilson_interval(50, 50, Z_95);
        assert!(lo > 0.9 && (hi - 1.0).abs() < 1e-15);
        assert_eq!(wilson_interval(0, 0, Z_95), (0.0, 1.0));
    }
}
