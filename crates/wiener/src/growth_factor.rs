//! Linear growth factor D(z) of a flat wCDM model without radiation.

use wlmap_core::{Cosmology, Error, Result};

/// Scale factor where the integration starts; there Ω_m(a) = 1 − O(10⁻⁸) for any accepted
/// cosmology, so D = a, dD/dln a = a is the growing mode to that accuracy.
const A_START: f64 = 1e-3;
/// RK4 steps per unit of ln a (error ∝ h⁴ ≈ 2×10⁻¹⁰ relative).
const STEPS_PER_E_FOLD: f64 = 128.0;

/// Linear growth factor normalised to D(z = 0) = 1, tabulated once.
///
/// Solves D″ + (2 + dln E/dln a) D′ − (3/2) Ω_m(a) D = 0 (′ = d/dln a) from a = 10⁻³ (D = D′ = a)
/// to a = 1 with classical RK4 on a uniform ln a grid, storing (D, D′) at every node; between
/// nodes D is the cubic Hermite interpolant of (D, D′) (error O(h⁴)). This is valid for any
/// constant w (for w = −1 it agrees with Heath's integral, see the tests).
#[derive(Debug, Clone)]
pub(crate) struct GrowthFactor {
    ln_a0: f64,
    step: f64,
    /// (D, dD/dln a), normalised so that D(a = 1) = 1.
    table: Vec<(f64, f64)>,
    omega_m: f64,
    omega_lambda: f64,
    w: f64,
}

impl GrowthFactor {
    /// Tabulates D for `cosmo` (validated: flat, w < 0).
    pub(crate) fn new(cosmo: &Cosmology) -> Result<Self> {
        cosmo.validate()?;
        let ln_a0 = A_START.ln();
        let n = (-ln_a0 * STEPS_PER_E_FOLD).ceil() as usize;
        let step = -ln_a0 / n as f64;
        let mut g = GrowthFactor {
            ln_a0,
            step,
            table: Vec::with_capacity(n + 1),
            omega_m: cosmo.omega_m,
            omega_lambda: cosmo.omega_lambda,
            w: cosmo.w,
        };
        let mut y = [A_START, A_START];
        g.table.push((y[0], y[1]));
        for i in 0..n {
            let x = ln_a0 + i as f64 * step;
            let k1 = g.rhs(x, y);
            let k2 = g.rhs(
                x + 0.5 * step,
                [y[0] + 0.5 * step * k1[0], y[1] + 0.5 * step * k1[1]],
            );
            let k3 = g.rhs(
                x + 0.5 * step,
                [y[0] + 0.5 * step * k2[0], y[1] + 0.5 * step * k2[1]],
            );
            let k4 = g.rhs(x + step, [y[0] + step * k3[0], y[1] + step * k3[1]]);
            for c in 0..2 {
                y[c] += step / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
            }
            g.table.push((y[0], y[1]));
        }
        let d1 = y[0];
        if !(d1.is_finite() && d1 > 0.0) {
            return Err(Error::Numerical(format!(
                "growth factor integration gave D(a=1) = {d1}"
            )));
        }
        for e in &mut g.table {
            e.0 /= d1;
            e.1 /= d1;
        }
        Ok(g)
    }

    /// E² and Ω_m(a) and dln E/dln a at scale factor e^x.
    fn background(&self, x: f64) -> (f64, f64) {
        let a3 = (3.0 * x).exp();
        let m = self.omega_m / a3;
        let de = self.omega_lambda * (-3.0 * (1.0 + self.w) * x).exp();
        let e2 = m + de;
        let dln_e = (-3.0 * m - 3.0 * (1.0 + self.w) * de) / (2.0 * e2);
        (m / e2, dln_e)
    }

    fn rhs(&self, x: f64, y: [f64; 2]) -> [f64; 2] {
        let (om, dln_e) = self.background(x);
        [y[1], -(2.0 + dln_e) * y[1] + 1.5 * om * y[0]]
    }

    /// D(z)/D(0); for z beyond the table start (z > 999) the matter-dominated D ∝ a.
    pub(crate) fn at(&self, z: f64) -> f64 {
        let x = -(1.0 + z).ln();
        if x <= self.ln_a0 {
            return self.table[0].0 * (x - self.ln_a0).exp();
        }
        let last = self.table.len() - 1;
        let t = (x - self.ln_a0) / self.step;
        let i = (t.floor() as usize).min(last - 1);
        let u = t - i as f64;
        let (d0, p0) = self.table[i];
        let (d1, p1) = self.table[i + 1];
        // Cubic Hermite basis on [0, 1]; derivatives scaled by the step.
        let h00 = (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u);
        let h10 = u * (1.0 - u) * (1.0 - u);
        let h01 = u * u * (3.0 - 2.0 * u);
        let h11 = u * u * (u - 1.0);
        h00 * d0 + h10 * self.step * p0 + h01 * d1 + h11 * self.step * p1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Heath (1977) for Λ (w = −1): D(a) ∝ E(a) ∫₀^a da′/(a′E(a′))³, evaluated with a fine
    /// composite Gauss–Legendre rule in a (the integrand ~ a′^{3/2} near 0 is smooth enough
    /// after the substitution a′ = s², da′ = 2s ds).
    fn heath(c: &Cosmology, a: f64) -> f64 {
        let gl = wlmap_cosmo::GaussLegendre::new(16);
        let e = |a: f64| (c.omega_m / (a * a * a) + c.omega_lambda).sqrt();
        let integral = gl.integrate_composite(0.0, a.sqrt(), 64, |s| {
            let ap = s * s;
            2.0 * s / (ap * e(ap)).powi(3)
        });
        e(a) * integral
    }

    #[test]
    fn growth_matches_heath_integral_for_lambda() {
        // RK4 with h = 1/128 in ln a: global error ~1e-10; Hermite interpolation O(h⁴) ~ 1e-9;
        // the start at a = 1e-3 with D = a adds ~ (Ω_Λ/Ω_m) a³ ~ 3e-9. Tolerance 1e-7.
        let c = Cosmology::paper();
        let g = GrowthFactor::new(&c).unwrap();
        let h1 = heath(&c, 1.0);
        for &z in &[0.0, 0.1, 0.35, 0.777, 1.5, 3.0, 10.0] {
            let a = 1.0 / (1.0 + z);
            let want = heath(&c, a) / h1;
            assert!(
                (g.at(z) / want - 1.0).abs() < 1e-7,
                "z = {z}: {} vs {want}",
                g.at(z)
            );
        }
    }

    #[test]
    fn growth_is_the_scale_factor_in_einstein_de_sitter() {
        // Ω_m = 1: D = a exactly; only RK4 and interpolation rounding remain (1e-9).
        let c = Cosmology {
            omega_m: 1.0,
            omega_lambda: 0.0,
            h: 0.7,
            w: -1.0,
        };
        let g = GrowthFactor::new(&c).unwrap();
        for &z in &[0.0, 0.5, 2.0, 50.0] {
            assert!((g.at(z) * (1.0 + z) - 1.0).abs() < 1e-9, "z = {z}");
        }
    }

    #[test]
    fn growth_is_slower_for_quintessence_than_for_lambda_at_fixed_today() {
        // w > −1 means more dark energy in the past, hence less growth since then: D(z)/D(0)
        // is larger at z > 0 (the normalisation is today).
        let lcdm = GrowthFactor::new(&Cosmology::paper()).unwrap();
        let mut c = Cosmology::paper();
        c.w = -0.8;
        let q = GrowthFactor::new(&c).unwrap();
        assert!(q.at(1.0) > lcdm.at(1.0));
    }
}
