//! Background cosmology: E(z), comoving and angular-diameter distances, Σ_cr.

use std::sync::Arc;

use wlmap_core::{Cosmology, Result};

use crate::{GaussLegendre, C2_OVER_4PIG, HUBBLE_DISTANCE, RHO_CRIT0};

/// Spacing of the χ table (exact in binary).
const TABLE_STEP: f64 = 1.0 / 64.0;
/// Upper end of the χ table; beyond it χ is integrated directly.
const TABLE_Z_MAX: f64 = 6.0;
/// Points of the rule used inside one table interval at evaluation time.
const EVAL_POINTS: usize = 6;

/// Distances of a flat wCDM cosmology without radiation (`docs/methods/simulation.md` §2), built
/// once per cosmology and cheap to evaluate.
///
/// χ(z)/D_H = ∫₀^z dz′/E(z′) is tabulated at z_k = k/64 up to z = 6 with a 16-point
/// Gauss–Legendre rule per interval; between nodes χ(z) = χ(z_k) + D_H ∫_{z_k}^z dz′/E with a
/// 6-point rule. 1/E is analytic with singularities ≳ 1 away from the real axis, so both rules
/// are exact to rounding (relative error ≲ 10⁻¹⁵). Beyond z = 6 the integral is continued with
/// a composite 16-point rule. Cloning is cheap (the table is shared).
#[derive(Debug, Clone)]
pub struct Distances {
    cosmo: Cosmology,
    /// 3(1 + w): exponent of the dark-energy density (0 for a cosmological constant).
    de_exponent: f64,
    /// χ(z_k)/D_H at z_k = k · TABLE_STEP.
    chi_table: Arc<[f64]>,
    eval_x: [f64; EVAL_POINTS],
    eval_w: [f64; EVAL_POINTS],
    gl16: Arc<GaussLegendre>,
}

impl Distances {
    /// Tabulates the distances of `cosmo` (validated first: flat, Ω_m ∈ (0, 1], w < 0).
    pub fn new(cosmo: &Cosmology) -> Result<Distances> {
        cosmo.validate()?;
        let gl16 = Arc::new(GaussLegendre::new(16));
        let small = GaussLegendre::new(EVAL_POINTS);
        let mut eval_x = [0.0; EVAL_POINTS];
        let mut eval_w = [0.0; EVAL_POINTS];
        eval_x.copy_from_slice(small.nodes());
        eval_w.copy_from_slice(small.weights());
        let mut d = Distances {
            cosmo: *cosmo,
            de_exponent: 3.0 * (1.0 + cosmo.w),
            chi_table: Arc::from(Vec::new()),
            eval_x,
            eval_w,
            gl16,
        };
        let n = (TABLE_Z_MAX / TABLE_STEP).round() as usize;
        let mut table = Vec::with_capacity(n + 1);
        table.push(0.0);
        let mut acc = 0.0;
        for k in 0..n {
            let lo = k as f64 * TABLE_STEP;
            acc += d.gl16.integrate(lo, lo + TABLE_STEP, |z| 1.0 / d.e_of_z(z));
            table.push(acc);
        }
        d.chi_table = Arc::from(table);
        Ok(d)
    }

    /// The cosmology the tables were built for.
    pub fn cosmology(&self) -> &Cosmology {
        &self.cosmo
    }

    /// E(z) = H(z)/H0 = sqrt(Ω_m (1+z)³ + Ω_Λ (1+z)^{3(1+w)}) (flat, no radiation).
    #[inline]
    pub fn e_of_z(&self, z: f64) -> f64 {
        let a = 1.0 + z;
        let de = if self.de_exponent == 0.0 {
            self.cosmo.omega_lambda
        } else {
            self.cosmo.omega_lambda * a.powf(self.de_exponent)
        };
        (self.cosmo.omega_m * a * a * a + de).sqrt()
    }

    /// Ω_m(z) = Ω_m (1+z)³ / E(z)².
    pub fn omega_m_z(&self, z: f64) -> f64 {
        let e = self.e_of_z(z);
        self.cosmo.omega_m * (1.0 + z).powi(3) / (e * e)
    }

    /// Line-of-sight comoving distance χ(z) = D_H ∫₀^z dz′/E(z′) in h⁻¹ Mpc (the transverse
    /// comoving distance of a flat model). Defined for z > −1 (negative z gives −χ(|z|)-like
    /// signed integrals); NaN for NaN.
    #[inline]
    pub fn comoving(&self, z: f64) -> f64 {
        HUBBLE_DISTANCE * self.chi_over_dh(z)
    }

    fn chi_over_dh(&self, z: f64) -> f64 {
        if (0.0..=TABLE_Z_MAX).contains(&z) {
            let last = self.chi_table.len() - 1;
            let k = ((z / TABLE_STEP) as usize).min(last);
            let zk = k as f64 * TABLE_STEP;
            if z == zk {
                return self.chi_table[k];
            }
            let half = 0.5 * (z - zk);
            let mid = zk + half;
            let mut s = 0.0;
            for i in 0..EVAL_POINTS {
                s += self.eval_w[i] / self.e_of_z(mid + half * self.eval_x[i]);
            }
            self.chi_table[k] + half * s
        } else if z > TABLE_Z_MAX {
            let pieces = ((z - TABLE_Z_MAX) / 0.125).ceil() as usize;
            self.chi_table[self.chi_table.len() - 1]
                + self
                    .gl16
                    .integrate_composite(TABLE_Z_MAX, z, pieces, |x| 1.0 / self.e_of_z(x))
        } else if z < 0.0 && z > -1.0 {
            let pieces = (z.abs() / TABLE_STEP).ceil() as usize;
            self.gl16
                .integrate_composite(0.0, z, pieces, |x| 1.0 / self.e_of_z(x))
        } else {
            f64::NAN
        }
    }

    /// Angular-diameter distance D_A(z) = χ(z)/(1+z), physical h⁻¹ Mpc.
    pub fn angular_diameter(&self, z: f64) -> f64 {
        self.comoving(z) / (1.0 + z)
    }

    /// Lens–source angular-diameter distance D_A(z_l, z_s) = [χ(z_s) − χ(z_l)]/(1+z_s) for
    /// z_s > z_l (flat), and 0 for z_s ≤ z_l.
    pub fn angular_diameter_between(&self, z_l: f64, z_s: f64) -> f64 {
        if z_s > z_l {
            (self.comoving(z_s) - self.comoving(z_l)) / (1.0 + z_s)
        } else {
            0.0
        }
    }

    /// Critical surface density Σ_cr = (c²/4πG) D_s/(D_l D_ls) in h M☉ Mpc⁻² (physical);
    /// +∞ for z_s ≤ z_l (no lensing).
    pub fn sigma_crit(&self, z_l: f64, z_s: f64) -> f64 {
        let inv = self.sigma_crit_inv(z_l, z_s);
        if inv > 0.0 {
            1.0 / inv
        } else {
            f64::INFINITY
        }
    }

    /// Σ_cr⁻¹ = D_l D_ls/((c²/4πG) D_s) = D_l [1 − χ_l/χ_s]/(c²/4πG) in (h M☉ Mpc⁻²)⁻¹
    /// (flat: D_ls/D_s = 1 − χ_l/χ_s); 0 for z_s ≤ z_l or z_l ≤ 0.
    pub fn sigma_crit_inv(&self, z_l: f64, z_s: f64) -> f64 {
        if !(z_s > z_l && z_l > 0.0) {
            return 0.0;
        }
        let chi_l = self.comoving(z_l);
        let chi_s = self.comoving(z_s);
        chi_l / (1.0 + z_l) * (1.0 - chi_l / chi_s) / C2_OVER_4PIG
    }

    /// Physical mean matter density ρ̄_m(z) = Ω_m ρ_c0 (1+z)³ in h² M☉ Mpc⁻³.
    pub fn rho_mean_physical(&self, z: f64) -> f64 {
        self.cosmo.omega_m * RHO_CRIT0 * (1.0 + z).powi(3)
    }

    /// Physical critical density ρ_c(z) = ρ_c0 E(z)² in h² M☉ Mpc⁻³.
    pub fn rho_crit_physical(&self, z: f64) -> f64 {
        let e = self.e_of_z(z);
        RHO_CRIT0 * e * e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("simulation_values.json")
    }

    fn paper() -> Distances {
        Distances::new(&Cosmology::paper()).unwrap()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a / b - 1.0).abs()
    }

    #[test]
    fn distances_match_the_reference_table() {
        // Both sides are quadratures accurate to ~1e-12 (`docs/methods/simulation.md` §2.3);
        // tolerance 1e-10.
        let d = paper();
        let r = reference();
        let arcmin = std::f64::consts::PI / (180.0 * 60.0);
        for row in r["distances"]["rows"].as_array().unwrap() {
            let v: Vec<f64> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let z = v[0];
            assert!(rel(d.e_of_z(z), v[1]) < 1e-10, "E({z})");
            assert!(rel(d.omega_m_z(z), v[2]) < 1e-10, "Ω_m({z})");
            assert!(
                rel(d.comoving(z), v[3]) < 1e-10,
                "χ({z}) = {} vs {}",
                d.comoving(z),
                v[3]
            );
            assert!(rel(d.angular_diameter(z), v[4]) < 1e-10, "D_A({z})");
            assert!(
                rel(d.angular_diameter(z) * arcmin, v[5]) < 1e-10,
                "1′ at {z}"
            );
        }
    }

    #[test]
    fn sigma_crit_matches_the_reference_with_the_project_constants() {
        // Relative 1e-10 (spec test 2); NICAEA's ρ_c0 would be off by 1.2e-5.
        let d = paper();
        let s = &reference()["sigma_crit"];
        let (zl, zs) = (0.35, 1.0);
        assert!(rel(d.angular_diameter(zl), s["D_l_Mpc_per_h"].as_f64().unwrap()) < 1e-10);
        assert!(rel(d.angular_diameter(zs), s["D_s_Mpc_per_h"].as_f64().unwrap()) < 1e-10);
        assert!(
            rel(
                d.angular_diameter_between(zl, zs),
                s["D_ls_Mpc_per_h"].as_f64().unwrap()
            ) < 1e-10
        );
        let sc = s["Sigma_cr_h_Msun_per_Mpc2"].as_f64().unwrap();
        assert!(
            rel(d.sigma_crit(zl, zs), sc) < 1e-10,
            "{} vs {sc}",
            d.sigma_crit(zl, zs)
        );
        // Σ_cr · Σ_cr⁻¹ = 1 to rounding.
        assert!(rel(d.sigma_crit(zl, zs) * d.sigma_crit_inv(zl, zs), 1.0) < 1e-15);
    }

    #[test]
    fn no_lensing_behind_or_at_the_lens() {
        let d = paper();
        assert_eq!(d.sigma_crit_inv(0.5, 0.5), 0.0);
        assert_eq!(d.sigma_crit_inv(0.5, 0.3), 0.0);
        assert_eq!(d.sigma_crit(0.5, 0.3), f64::INFINITY);
        assert_eq!(d.angular_diameter_between(0.5, 0.3), 0.0);
    }

    #[test]
    fn comoving_distance_is_continuous_across_table_nodes_and_ends() {
        // Between-node evaluation and node values come from different rules; they must agree
        // to rounding (relative 1e-14, a few ulp accumulated over the table).
        let d = paper();
        for &z in &[1.0 / 64.0, 0.5, 2.0, 5.984375, TABLE_Z_MAX] {
            let eps = 1e-9;
            let lo = d.comoving(z - eps);
            let hi = d.comoving(z + eps);
            let slope = HUBBLE_DISTANCE / d.e_of_z(z);
            assert!(
                ((hi - lo) / (2.0 * eps) / slope - 1.0).abs() < 1e-5,
                "z = {z}"
            );
            assert!(rel(d.comoving(z), 0.5 * (lo + hi)) < 1e-14, "z = {z}");
        }
        // dχ/dz = D_H/E on a few random points (central difference, h = 1e-5: error
        // ~h² χ‴/6 ≈ 1e-10 relative plus rounding 1e-16 χ/h ≈ 1e-11).
        for &z in &[0.123, 0.777, 1.9, 3.3, 7.5] {
            let h = 1e-5;
            let der = (d.comoving(z + h) - d.comoving(z - h)) / (2.0 * h);
            assert!(rel(der, HUBBLE_DISTANCE / d.e_of_z(z)) < 1e-9, "z = {z}");
        }
    }

    #[test]
    fn comoving_distance_matches_a_direct_quadrature() {
        // An independent 48-point rule on [0, z] in the scale factor a = 1/(1+z):
        // χ = D_H ∫_a^1 da/(a² E(a)). Relative 1e-13 (both exact to rounding).
        let d = paper();
        let gl = GaussLegendre::new(48);
        for &z in &[0.05, 0.35, 1.0, 2.0, 4.2, 6.5] {
            let a0 = 1.0 / (1.0 + z);
            let direct = HUBBLE_DISTANCE
                * gl.integrate_composite(a0, 1.0, 4, |a| 1.0 / (a * a * d.e_of_z(1.0 / a - 1.0)));
            assert!(rel(d.comoving(z), direct) < 1e-13, "z = {z}");
        }
    }

    #[test]
    fn non_flat_cosmologies_are_rejected() {
        let mut c = Cosmology::paper();
        c.omega_lambda = 0.7;
        assert!(Distances::new(&c).is_err());
    }
}
