//! Conversions between the conventions for a Gaussian smoothing scale
//! (`docs/methods/reconstruction-2d.md` §3).
//!
//! Kernel `exp(−r²/2σ²)`; the "θ_G" convention writes `exp(−r²/θ_G²)`, so `σ = θ_G/√2`;
//! `FWHM = 2 sqrt(2 ln 2) σ ≈ 2.35482 σ`. Angles at interfaces are arcmin; σ is used in pixels
//! internally (`σ_pix = σ_arcmin / θ_pix`).

/// `2 sqrt(2 ln 2)`, the FWHM of a unit-σ Gaussian.
pub const FWHM_PER_SIGMA: f64 = 2.354_820_045_030_949_3;

/// σ from a FWHM (same unit): `σ = FWHM / (2 sqrt(2 ln 2))`.
pub fn sigma_from_fwhm(fwhm: f64) -> f64 {
    fwhm / FWHM_PER_SIGMA
}

/// FWHM from σ (same unit).
pub fn fwhm_from_sigma(sigma: f64) -> f64 {
    sigma * FWHM_PER_SIGMA
}

/// σ from the θ_G of `exp(−r²/θ_G²)` (same unit): `σ = θ_G/√2`.
pub fn sigma_from_theta_g(theta_g: f64) -> f64 {
    theta_g / std::f64::consts::SQRT_2
}

/// θ_G from σ (same unit): `θ_G = √2 σ`.
pub fn theta_g_from_sigma(sigma: f64) -> f64 {
    sigma * std::f64::consts::SQRT_2
}

/// An angle in arcmin expressed in pixels of side `pixel_arcmin`.
pub fn arcmin_to_pixels(arcmin: f64, pixel_arcmin: f64) -> f64 {
    arcmin / pixel_arcmin
}

/// An angle in pixels of side `pixel_arcmin` expressed in arcmin.
pub fn pixels_to_arcmin(pixels: f64, pixel_arcmin: f64) -> f64 {
    pixels * pixel_arcmin
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_scale_conversions_round_trip() {
        assert!((FWHM_PER_SIGMA - 2.0 * (2.0 * 2f64.ln()).sqrt()).abs() < 1e-15);
        assert!((sigma_from_fwhm(2.35482) - 1.0).abs() < 1e-5);
        assert!((sigma_from_theta_g(2f64.sqrt() * 3.0) - 3.0).abs() < 1e-15);
        for s in [0.5, 2.0, 7.3] {
            assert!((sigma_from_fwhm(fwhm_from_sigma(s)) - s).abs() < 1e-15);
            assert!((sigma_from_theta_g(theta_g_from_sigma(s)) - s).abs() < 1e-15);
            assert!((pixels_to_arcmin(arcmin_to_pixels(s, 0.5), 0.5) - s).abs() < 1e-15);
        }
        assert_eq!(arcmin_to_pixels(2.0, 0.5), 4.0);
    }
}
