//! Linear matter power spectrum: Eisenstein & Hu (1998) no-wiggle transfer function, normalised
//! to σ8.

use wlmap_core::{Cosmology, Error, Result};
use wlmap_cosmo::GaussLegendre;

use crate::growth_factor::GrowthFactor;

/// CMB temperature today in K (Fixsen 2009), entering EH98 through Θ_2.7 = T_CMB/2.7 K.
const T_CMB: f64 = 2.7255;
/// Integration range of the σ_R integral in ln(k / h Mpc⁻¹): below 10⁻⁶ the integrand
/// ∝ k^{3+n_s} is negligible, above 10³ it is ∝ k^{n_s−4} ln²k (kR)⁻⁴ (relative < 10⁻¹⁴).
const LN_K_MIN: f64 = -13.815510557964274; // ln 1e-6
const LN_K_MAX: f64 = 6.907755278982137; // ln 1e3

/// The linear matter power spectrum P(k, z) = D(z)² A k^{n_s} T(k)² in (h⁻¹ Mpc)³, with k in
/// h Mpc⁻¹.
///
/// - T(k): the **no-wiggle** ("zero-baryon-oscillation") fit of Eisenstein & Hu (1998, ApJ
///   496, 605), eqs. (26), (28)–(31): sound horizon s = 44.5 ln(9.83/ω_m)/sqrt(1 + 10 ω_b^{3/4})
///   Mpc, α_Γ = 1 − 0.328 ln(431 ω_m) f_b + 0.38 ln(22.3 ω_m) f_b², Γ_eff = Ω_m h [α_Γ +
///   (1 − α_Γ)/(1 + (0.43 k s)⁴)] (k s with k in Mpc⁻¹), q = k Θ_2.7²/Γ_eff (k in h Mpc⁻¹),
///   T = L₀/(L₀ + C₀ q²), L₀ = ln(2e + 1.8 q), C₀ = 14.2 + 731/(1 + 62.5 q); ω = Ω h², f_b =
///   Ω_b/Ω_m, T_CMB = 2.7255 K.
/// - A such that σ_8 (top-hat of radius 8 h⁻¹ Mpc at z = 0) equals the requested value:
///   σ_R² = (1/2π²) ∫ k² P(k) W(kR)² dk, W(x) = 3(sin x − x cos x)/x³.
/// - D(z): the linear growth factor of the flat wCDM background, D(0) = 1.
///
/// Linear theory only: it underestimates the power on small scales (k ≳ 0.2 h Mpc⁻¹ today).
#[derive(Debug, Clone)]
pub(crate) struct LinearMatterPower {
    n_s: f64,
    /// Ω_m h (the shape parameter prefactor of Γ_eff).
    omega_m_h: f64,
    alpha_gamma: f64,
    /// Sound horizon in h⁻¹ Mpc (so that 0.43 k s uses k in h Mpc⁻¹).
    sound_horizon: f64,
    theta2: f64,
    amplitude: f64,
    growth: GrowthFactor,
}

impl LinearMatterPower {
    /// Builds P(k, z) for `cosmo` with baryon density `omega_b` (0 ≤ Ω_b < Ω_m), spectral index
    /// `n_s` and normalisation `sigma8` (> 0).
    pub(crate) fn new(cosmo: &Cosmology, omega_b: f64, n_s: f64, sigma8: f64) -> Result<Self> {
        cosmo.validate()?;
        if !(omega_b.is_finite() && omega_b >= 0.0 && omega_b < cosmo.omega_m) {
            return Err(Error::param(
                "theory_omega_b",
                omega_b,
                "must be in [0, omega_m) of the survey cosmology",
            ));
        }
        if !(n_s.is_finite() && n_s > 0.0 && n_s < 2.0) {
            return Err(Error::param("theory_n_s", n_s, "must be in (0, 2)"));
        }
        if !(sigma8.is_finite() && sigma8 > 0.0) {
            return Err(Error::param(
                "theory_sigma8",
                sigma8,
                "must be finite and > 0",
            ));
        }
        let h = cosmo.h;
        let om_h2 = cosmo.omega_m * h * h;
        let ob_h2 = omega_b * h * h;
        let f_b = omega_b / cosmo.omega_m;
        let s_mpc = 44.5 * (9.83 / om_h2).ln() / (1.0 + 10.0 * ob_h2.powf(0.75)).sqrt();
        let alpha_gamma =
            1.0 - 0.328 * (431.0 * om_h2).ln() * f_b + 0.38 * (22.3 * om_h2).ln() * f_b * f_b;
        let theta = T_CMB / 2.7;
        let mut p = LinearMatterPower {
            n_s,
            omega_m_h: cosmo.omega_m * h,
            alpha_gamma,
            sound_horizon: s_mpc * h,
            theta2: theta * theta,
            amplitude: 1.0,
            growth: GrowthFactor::new(cosmo)?,
        };
        let s8 = p.sigma_r(8.0);
        if !(s8.is_finite() && s8 > 0.0) {
            return Err(Error::Numerical(format!("σ8 integral gave {s8}")));
        }
        p.amplitude = (sigma8 / s8).powi(2);
        Ok(p)
    }

    /// EH98 no-wiggle transfer function T(k), k in h Mpc⁻¹ (T → 1 as k → 0).
    pub(crate) fn transfer(&self, k: f64) -> f64 {
        let ks = 0.43 * k * self.sound_horizon;
        let gamma_eff =
            self.omega_m_h * (self.alpha_gamma + (1.0 - self.alpha_gamma) / (1.0 + ks.powi(4)));
        let q = k * self.theta2 / gamma_eff;
        let l0 = (2.0 * std::f64::consts::E + 1.8 * q).ln();
        let c0 = 14.2 + 731.0 / (1.0 + 62.5 * q);
        l0 / (l0 + c0 * q * q)
    }

    /// P(k, z = 0) in (h⁻¹ Mpc)³, k in h Mpc⁻¹ (0 for k = 0 or k = ∞).
    pub(crate) fn power_z0(&self, k: f64) -> f64 {
        if !(k > 0.0 && k.is_finite()) {
            return 0.0;
        }
        let t = self.transfer(k);
        self.amplitude * k.powf(self.n_s) * t * t
    }

    /// P(k, z) = D(z)² P(k, 0).
    pub(crate) fn power(&self, k: f64, z: f64) -> f64 {
        let d = self.growth.at(z);
        d * d * self.power_z0(k)
    }

    /// RMS linear fluctuation in a top-hat sphere of radius `r` h⁻¹ Mpc at z = 0:
    /// σ_R² = (1/2π²) ∫ k³ P(k) W(kR)² dln k (composite 8-point Gauss–Legendre, 1024 pieces
    /// over ln k ∈ [ln 10⁻⁶, ln 10³]: every oscillation of W² that carries weight is sampled by
    /// tens of nodes).
    pub(crate) fn sigma_r(&self, r: f64) -> f64 {
        let gl = GaussLegendre::new(8);
        let s2 = gl.integrate_composite(LN_K_MIN, LN_K_MAX, 1024, |lnk| {
            let k = lnk.exp();
            let w = top_hat_window(k * r);
            k * k * k * self.power_z0(k) * w * w
        });
        (s2 / (2.0 * std::f64::consts::PI * std::f64::consts::PI)).sqrt()
    }
}

/// Fourier transform of the spherical top hat, W(x) = 3(sin x − x cos x)/x³ (series
/// 1 − x²/10 + x⁴/280 below x = 10⁻² to avoid cancellation).
fn top_hat_window(x: f64) -> f64 {
    if x < 1e-2 {
        let x2 = x * x;
        1.0 - x2 / 10.0 + x2 * x2 / 280.0
    } else {
        3.0 * (x.sin() - x * x.cos()) / (x * x * x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> LinearMatterPower {
        LinearMatterPower::new(&Cosmology::paper(), 0.044, 0.96, 0.8).unwrap()
    }

    #[test]
    fn transfer_function_tends_to_one_on_large_scales() {
        // T = L₀/(L₀ + C₀q²): 1 − T ≈ C₀q²/L₀ with C₀ ≈ 745, L₀ ≈ 1.69 and q = kΘ²/Γ_eff ≈ 6k
        // (Γ_eff ≈ 0.17): 1.6e-10 at k = 1e-7 h/Mpc.
        let p = paper();
        assert!((p.transfer(1e-7) - 1.0).abs() < 1e-9);
        // Monotonic decrease over the physical range.
        let mut last = 1.0;
        for i in 0..200 {
            let k = 10f64.powf(-5.0 + 7.0 * i as f64 / 199.0);
            let t = p.transfer(k);
            assert!(t <= last && t > 0.0, "k = {k}");
            last = t;
        }
    }

    #[test]
    fn sigma8_normalisation_is_reproduced_by_an_independent_quadrature() {
        // Trapezoid rule in ln k on 2×10⁵ points (error ~h² f″/12 ~ 1e-10) vs the GL rule:
        // both converge to the same integral, relative 1e-7 on σ8.
        let p = paper();
        let n = 200_000;
        let h = (LN_K_MAX - LN_K_MIN) / n as f64;
        let mut s = 0.0;
        for i in 0..=n {
            let k = (LN_K_MIN + i as f64 * h).exp();
            let w = top_hat_window(8.0 * k);
            let f = k * k * k * p.power_z0(k) * w * w;
            s += if i == 0 || i == n { 0.5 * f } else { f };
        }
        let sigma8 = (s * h / (2.0 * std::f64::consts::PI.powi(2))).sqrt();
        assert!((sigma8 / 0.8 - 1.0).abs() < 1e-7, "σ8 = {sigma8}");
    }

    #[test]
    fn power_scales_with_the_square_of_growth_and_of_sigma8() {
        // P ∝ σ8² D² by construction; rounding only (1e-14).
        let p = paper();
        let q = LinearMatterPower::new(&Cosmology::paper(), 0.044, 0.96, 1.6).unwrap();
        let k = 0.1;
        assert!((q.power_z0(k) / p.power_z0(k) / 4.0 - 1.0).abs() < 1e-12);
        let d = p.growth.at(1.0);
        assert!((p.power(k, 1.0) / (d * d * p.power_z0(k)) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn top_hat_window_series_matches_the_closed_form_at_the_switch() {
        // The series error at x = 1e-2 is x⁶/15120 ~ 7e-17; the closed form loses ~ε/x² ≈
        // 2e-12 to cancellation there. Tolerance 1e-11.
        let x: f64 = 1e-2;
        let closed = 3.0 * (x.sin() - x * x.cos()) / (x * x * x);
        assert!((top_hat_window(x * (1.0 - 1e-12)) - closed).abs() < 1e-11);
    }

    #[test]
    fn bad_power_parameters_name_their_key() {
        let c = Cosmology::paper();
        let e = LinearMatterPower::new(&c, 0.5, 0.96, 0.8).unwrap_err();
        assert!(e.to_string().contains("theory_omega_b"), "{e}");
        let e = LinearMatterPower::new(&c, 0.044, 0.96, -1.0).unwrap_err();
        assert!(e.to_string().contains("theory_sigma8"), "{e}");
    }
}
