//! The non-linear mass M* from the Eisenstein & Hu (1998) no-wiggle linear power spectrum
//! (`docs/methods/simulation.md` §4; optional: the project uses the documented constant
//! [`M_STAR_PAPER`]).
//!
//! [`M_STAR_PAPER`]: crate::M_STAR_PAPER

use serde::{Deserialize, Serialize};
use wlmap_core::{Cosmology, Error, Result};
use wlmap_cosmo::{brent, GaussLegendre, RHO_CRIT0};

use crate::delta_collapse;

/// Parameters of the z = 0 linear power spectrum P(k) ∝ k^{n_s} T²(k) used only for M*.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinearPowerParams {
    /// Amplitude σ8 (rms linear overdensity in spheres of 8 h⁻¹ Mpc). Project: 0.80.
    pub sigma8: f64,
    /// Primordial spectral index n_s. Project: 0.96.
    pub n_s: f64,
    /// Baryon density Ω_b. Project: 0.044.
    pub omega_b: f64,
    /// CMB temperature in K. Project: 2.725.
    pub t_cmb: f64,
}

impl Default for LinearPowerParams {
    fn default() -> Self {
        LinearPowerParams {
            sigma8: 0.80,
            n_s: 0.96,
            omega_b: 0.044,
            t_cmb: 2.725,
        }
    }
}

/// ln k range of the σ(R) integral, k in h Mpc⁻¹: the integrand k³P W² is below 10⁻¹⁵ of its
/// peak outside [10⁻⁵, 10³] for 0.5 ≤ R ≤ 10 h⁻¹ Mpc.
const LN_K_MIN: f64 = -11.512_925_464_970_229; // ln 1e-5
const LN_K_MAX: f64 = 6.907_755_278_982_137; // ln 1e3
/// Pieces of the 8-point rule in ln k: resolves the top-hat window's oscillations up to
/// kR ≈ 1300, beyond which the integrand is < 10⁻¹² of its peak.
const PIECES: usize = 2000;

/// The z = 0 linear matter power spectrum with the EH98 no-wiggle transfer function,
/// normalised to σ8, with its top-hat variance σ²(R) and the non-linear mass M*.
#[derive(Debug, Clone)]
pub struct LinearPower {
    cosmo: Cosmology,
    params: LinearPowerParams,
    /// Sound horizon s (Mpc, EH98 eq. 26).
    sound_horizon: f64,
    /// α_Γ (EH98 eq. 31).
    alpha_gamma: f64,
    /// Normalisation A of P(k) = A k^{n_s} T²(k) giving σ(8) = σ8.
    amplitude: f64,
    gl: GaussLegendre,
}

impl LinearPower {
    /// Builds and normalises the spectrum; errors for invalid cosmology or parameters.
    pub fn new(cosmo: &Cosmology, params: &LinearPowerParams) -> Result<Self> {
        cosmo.validate()?;
        if !(params.sigma8.is_finite() && params.sigma8 > 0.0) {
            return Err(Error::param(
                "sigma8",
                params.sigma8,
                "must be finite and > 0",
            ));
        }
        if !params.n_s.is_finite() {
            return Err(Error::param("n_s", params.n_s, "must be finite"));
        }
        if !(params.omega_b.is_finite() && params.omega_b >= 0.0 && params.omega_b < cosmo.omega_m)
        {
            return Err(Error::param(
                "omega_b",
                params.omega_b,
                "must be in [0, omega_m)",
            ));
        }
        if !(params.t_cmb.is_finite() && params.t_cmb > 0.0) {
            return Err(Error::param(
                "t_cmb",
                params.t_cmb,
                "must be finite and > 0 (K)",
            ));
        }
        let h2 = cosmo.h * cosmo.h;
        let om_h2 = cosmo.omega_m * h2;
        let ob_h2 = params.omega_b * h2;
        let fb = params.omega_b / cosmo.omega_m;
        let mut p = LinearPower {
            cosmo: *cosmo,
            params: *params,
            sound_horizon: 44.5 * (9.83 / om_h2).ln() / (1.0 + 10.0 * ob_h2.powf(0.75)).sqrt(),
            alpha_gamma: 1.0 - 0.328 * (431.0 * om_h2).ln() * fb
                + 0.38 * (22.3 * om_h2).ln() * fb * fb,
            amplitude: 1.0,
            gl: GaussLegendre::new(8),
        };
        let s8 = p.sigma_r(8.0);
        p.amplitude = (params.sigma8 / s8).powi(2);
        Ok(p)
    }

    /// EH98 no-wiggle transfer function T0(k) (eqs 26–31), k in h Mpc⁻¹:
    /// Γ_eff = Ω_m h [α_Γ + (1 − α_Γ)/(1 + (0.43 k h s)⁴)], q = k Θ²/Γ_eff (Θ = T_CMB/2.7),
    /// T0 = L0/(L0 + C0 q²), L0 = ln(2e + 1.8q), C0 = 14.2 + 731/(1 + 62.5q).
    pub fn transfer(&self, k: f64) -> f64 {
        let theta = self.params.t_cmb / 2.7;
        let ks = 0.43 * k * self.cosmo.h * self.sound_horizon;
        let gamma_eff = self.cosmo.omega_m
            * self.cosmo.h
            * (self.alpha_gamma + (1.0 - self.alpha_gamma) / (1.0 + ks.powi(4)));
        let q = k * theta * theta / gamma_eff;
        let l0 = (2.0 * std::f64::consts::E + 1.8 * q).ln();
        let c0 = 14.2 + 731.0 / (1.0 + 62.5 * q);
        l0 / (l0 + c0 * q * q)
    }

    /// P(k) = A k^{n_s} T²(k) in (h⁻¹ Mpc)³, k in h Mpc⁻¹, z = 0.
    pub fn power(&self, k: f64) -> f64 {
        let t = self.transfer(k);
        self.amplitude * k.powf(self.params.n_s) * t * t
    }

    /// σ(R) = [∫ k³P(k) W²(kR) d ln k / (2π²)]^{1/2}, top hat W(x) = 3(sin x − x cos x)/x³,
    /// R in comoving h⁻¹ Mpc (composite 8-point Gauss–Legendre in ln k).
    pub fn sigma_r(&self, r: f64) -> f64 {
        let var = self
            .gl
            .integrate_composite(LN_K_MIN, LN_K_MAX, PIECES, |lnk| {
                let k = lnk.exp();
                let w = top_hat(k * r);
                k * k * k * self.power(k) * w * w
            });
        (var / (2.0 * std::f64::consts::PI * std::f64::consts::PI)).sqrt()
    }

    /// σ(M) with R = [3M/(4π Ω_m ρ_c0)]^{1/3} (M in h⁻¹ M☉).
    pub fn sigma_m(&self, mass: f64) -> f64 {
        self.sigma_r(mass_to_radius(mass, self.cosmo.omega_m))
    }

    /// M* solving δ_c(z = 0)/σ(M*) = 1 (δ_c from WK03 eq. 18 at Ω_m(0)), by Brent in ln M to
    /// 10⁻¹⁰ relative.
    pub fn nonlinear_mass(&self) -> Result<f64> {
        let dc = delta_collapse(self.cosmo.omega_m, self.cosmo.w);
        let ln_m = brent(
            |lnm| self.sigma_m(lnm.exp()).ln() - dc.ln(),
            (1e8f64).ln(),
            (1e16f64).ln(),
            1e-10,
        )?;
        Ok(ln_m.exp())
    }
}

/// R = [3M/(4π Ω_m ρ_c0)]^{1/3}: the comoving top-hat radius (h⁻¹ Mpc) of mass M (h⁻¹ M☉).
pub fn mass_to_radius(mass: f64, omega_m: f64) -> f64 {
    (3.0 * mass / (4.0 * std::f64::consts::PI * omega_m * RHO_CRIT0)).cbrt()
}

/// W(x) = 3(sin x − x cos x)/x³, with the series 1 − x²/10 + x⁴/280 for x < 10⁻² (where the
/// closed form cancels).
fn top_hat(x: f64) -> f64 {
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
    use crate::M_STAR_PAPER;

    #[test]
    fn nonlinear_mass_agrees_with_the_documented_constant() {
        let p = LinearPower::new(&Cosmology::paper(), &LinearPowerParams::default()).unwrap();
        assert!((p.sigma_r(8.0) - 0.8).abs() < 1e-14);
        let m = p.nonlinear_mass().unwrap();
        // `docs/methods/simulation.md` §4: an implementation must agree with 2.8041e12 within 0.2%
        // (two independent ones give 2.8041e12 and 2.8002e12).
        assert!((m / M_STAR_PAPER - 1.0).abs() < 2e-3, "M* = {m:e}");
    }

    #[test]
    fn nonlinear_mass_follows_the_spec_table_for_other_inputs() {
        // docs/methods/simulation.md §4 table (EH98 no-wiggle, other σ8, n_s, Ω_b), printed to 5
        // digits; same 0.2% agreement as for the project constant.
        for (sigma8, n_s, omega_b, want) in [
            (0.80, 1.00, 0.044, 3.1891e12),
            (0.801, 0.963, 0.0449, 2.8350e12),
            (0.80, 0.96, 0.049, 2.6937e12),
            (0.90, 0.96, 0.044, 5.8963e12),
        ] {
            let params = LinearPowerParams {
                sigma8,
                n_s,
                omega_b,
                t_cmb: 2.725,
            };
            let m = LinearPower::new(&Cosmology::paper(), &params)
                .unwrap()
                .nonlinear_mass()
                .unwrap();
            assert!(
                (m / want - 1.0).abs() < 2e-3,
                "σ8 {sigma8}, n_s {n_s}, Ω_b {omega_b}: {m:e}"
            );
        }
    }

    #[test]
    fn top_hat_series_and_closed_form_meet() {
        // At x = 1e-2 the series error is x⁶/15120 ≈ 7e-17 and the closed form loses
        // ~log10(1/x²) digits: agreement 1e-11.
        let x: f64 = 1e-2;
        let closed = 3.0 * (x.sin() - x * x.cos()) / (x * x * x);
        assert!((top_hat(x * (1.0 - 1e-15)) - closed).abs() < 1e-11);
    }

    #[test]
    fn transfer_function_tends_to_one_on_large_scales() {
        let p = LinearPower::new(&Cosmology::paper(), &LinearPowerParams::default()).unwrap();
        // T0 = L0/(L0 + C0 q²) → 1 as q → 0 (q ~ 1e-6: 1 − T ≈ C0 q²/L0 ≈ 1e-9).
        assert!((p.transfer(1e-7) - 1.0).abs() < 1e-8);
        assert!(p.transfer(1.0) < 0.1);
    }
}
