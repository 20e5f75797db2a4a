//! A truncated NFW halo in physical h-units (`docs/methods/simulation.md` §3, §5).

use wlmap_core::{Error, Result};
use wlmap_cosmo::{Distances, RHO_CRIT0};

use crate::{
    delta_c_bn98, delta_vir_wk03, nfw_m, tj03_f, tj03_g, tj03_h, Concentration, Overdensity,
};

/// Radians to arcmin.
const ARCMIN_PER_RAD: f64 = 180.0 * 60.0 / std::f64::consts::PI;

/// A Takada & Jain (2003) truncated NFW halo: ρ = ρ_s/[(r/r_s)(1 + r/r_s)²] for r ≤ r_vir and 0
/// beyond, so that the total mass is exactly M_vir. All lengths are physical h⁻¹ Mpc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruncatedNfw {
    /// Virial mass M_vir in h⁻¹ M☉.
    pub mass: f64,
    /// Halo (lens) redshift.
    pub z: f64,
    /// Concentration c = r_vir/r_s.
    pub c: f64,
    /// Virial overdensity, relative to the mean matter density (`Wk03Mean`) or to the critical
    /// density (`Bn98Critical`) at z.
    pub delta_vir: f64,
    /// Physical virial radius r_vir = [3M/(4π Δ ρ_ref(z))]^{1/3}, h⁻¹ Mpc.
    pub r_vir: f64,
    /// Scale radius r_s = r_vir/c, h⁻¹ Mpc.
    pub r_s: f64,
    /// Characteristic density ρ_s = Δ ρ_ref c³/[3 m(c)], h² M☉ Mpc⁻³ (physical).
    pub rho_s: f64,
    /// Angular-diameter distance of the lens D_A(z), h⁻¹ Mpc.
    pub d_l: f64,
}

impl TruncatedNfw {
    /// Builds the halo of mass `mass_msun_h` (h⁻¹ M☉) at redshift `z` (`docs/methods/simulation.md`
    /// §3.2): Δ from `overdensity` at Ω_m(z), ρ_ref = ρ̄_m(z) = Ω_m ρ_c0 (1+z)³ (mean) or
    /// ρ_c(z) = ρ_c0 E(z)² (critical), c from `conc`.
    ///
    /// Errors if the mass is not finite and positive, z is not in (0, ∞), or c is not finite
    /// and positive.
    pub fn new(
        dist: &Distances,
        mass_msun_h: f64,
        z: f64,
        conc: &Concentration,
        overdensity: Overdensity,
    ) -> Result<Self> {
        if !(mass_msun_h.is_finite() && mass_msun_h > 0.0) {
            return Err(Error::param(
                "mass_msun_h",
                mass_msun_h,
                "must be finite and > 0 (h^-1 Msun)",
            ));
        }
        if !(z.is_finite() && z > 0.0) {
            return Err(Error::param("z", z, "must be finite and > 0"));
        }
        let c = conc.value(mass_msun_h, z)?;
        let omz = dist.omega_m_z(z);
        let (delta_vir, rho_ref) = match overdensity {
            Overdensity::Wk03Mean => (
                delta_vir_wk03(omz, dist.cosmology().w),
                dist.rho_mean_physical(z),
            ),
            Overdensity::Bn98Critical => {
                let e = dist.e_of_z(z);
                (delta_c_bn98(omz), RHO_CRIT0 * e * e)
            }
        };
        let r_vir = (3.0 * mass_msun_h / (4.0 * std::f64::consts::PI * delta_vir * rho_ref)).cbrt();
        Ok(TruncatedNfw {
            mass: mass_msun_h,
            z,
            c,
            delta_vir,
            r_vir,
            r_s: r_vir / c,
            rho_s: delta_vir * rho_ref * c * c * c / (3.0 * nfw_m(c)),
            d_l: dist.angular_diameter(z),
        })
    }

    /// x = R/r_s for a physical projected radius R (h⁻¹ Mpc).
    pub fn x_of(&self, r: f64) -> f64 {
        r / self.r_s
    }

    /// Surface density Σ(R) = 2ρ_s r_s F(R/r_s), h M☉ Mpc⁻² (0 beyond r_vir; +∞ at R = 0).
    pub fn sigma(&self, r: f64) -> f64 {
        2.0 * self.rho_s * self.r_s * tj03_f(self.x_of(r), self.c)
    }

    /// Excess surface density ΔΣ(R) = Σ̄(<R) − Σ(R) = 2ρ_s r_s G(R/r_s), h M☉ Mpc⁻²;
    /// γ_t = ΔΣ Σ_cr⁻¹. ρ_s r_s at R = 0 (G(0) = ½).
    pub fn delta_sigma(&self, r: f64) -> f64 {
        2.0 * self.rho_s * self.r_s * tj03_g(self.x_of(r), self.c)
    }

    /// Mean surface density inside R, Σ̄(<R) = 4ρ_s r_s h(x)/x², h M☉ Mpc⁻² (+∞ at R = 0).
    /// Used for the θ = 0 cell-mean rule of `docs/methods/simulation.md` §6.3.
    pub fn mean_sigma_within(&self, r: f64) -> f64 {
        let x = self.x_of(r);
        if x == 0.0 {
            return f64::INFINITY;
        }
        4.0 * self.rho_s * self.r_s * tj03_h(x, self.c) / (x * x)
    }

    /// Projected mass inside R, M_2D(<R) = M_vir h(x)/m(c), h⁻¹ M☉ (= M_vir beyond r_vir).
    pub fn mass_2d_within(&self, r: f64) -> f64 {
        self.mass * tj03_h(self.x_of(r), self.c) / nfw_m(self.c)
    }

    /// Angular virial radius θ_vir = r_vir/D_A in arcmin.
    pub fn theta_vir_arcmin(&self) -> f64 {
        self.r_vir / self.d_l * ARCMIN_PER_RAD
    }

    /// Angular scale radius θ_s = r_s/D_A in arcmin.
    pub fn theta_s_arcmin(&self) -> f64 {
        self.r_s / self.d_l * ARCMIN_PER_RAD
    }

    /// Physical projected radius (h⁻¹ Mpc) at angle `theta_arcmin` from the centre.
    pub fn radius_at_arcmin(&self, theta_arcmin: f64) -> f64 {
        self.d_l * theta_arcmin / ARCMIN_PER_RAD
    }

    /// Lensing amplitude κ_s = ρ_s r_s/Σ_cr(z_l, z_s) for a source at `z_s` (0 if z_s ≤ z_l):
    /// κ = 2κ_s F(x), γ_t = 2κ_s G(x).
    pub fn kappa_s(&self, dist: &Distances, z_s: f64) -> f64 {
        self.rho_s * self.r_s * dist.sigma_crit_inv(self.z, z_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{nfw_untruncated_f, nfw_untruncated_g};
    use wlmap_core::Cosmology;
    use wlmap_cosmo::{equal_count_bins, mean_sigma_crit_inv, SmailNz, TomographyConfig};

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

    fn paper() -> Distances {
        Distances::new(&Cosmology::paper()).unwrap()
    }

    fn halo(d: &Distances, mass: f64) -> TruncatedNfw {
        TruncatedNfw::new(
            d,
            mass,
            0.35,
            &Concentration::Fixed(4.0),
            Overdensity::Wk03Mean,
        )
        .unwrap()
    }

    #[test]
    fn main_profile_case_matches_the_reference() {
        let d = paper();
        let h = halo(&d, 2e14);
        let r = &reference()["profile_case"];
        let f = |k: &str| r[k].as_f64().unwrap();
        // Spec test 7: relative 1e-9 (Δ_vir is a closed formula: 1e-12).
        assert!(rel(h.delta_vir, f("Delta_vir_mean")) < 1e-12);
        assert!(rel(h.r_vir, f("r_vir_Mpc_per_h")) < 1e-9);
        assert!(rel(h.r_s, f("r_s_Mpc_per_h")) < 1e-9);
        assert!(rel(h.rho_s, f("rho_s_h2Msun_per_Mpc3")) < 1e-9);
        assert!(rel(h.theta_vir_arcmin(), f("theta_vir_arcmin")) < 1e-9);
        assert!(rel(h.theta_s_arcmin(), f("theta_s_arcmin")) < 1e-9);
        let ks = h.kappa_s(&d, 1.0);
        assert!(rel(ks, f("kappa_s")) < 1e-9, "κ_s = {ks}");
        // The ρ_c0-free form of κ_s (docs/methods/simulation.md §3.2) agrees to rounding.
        let (dl, ds, dls) = (
            h.d_l,
            d.angular_diameter(1.0),
            d.angular_diameter_between(0.35, 1.0),
        );
        let free = h.delta_vir * 0.264 * 1.35f64.powi(3) * 64.0 * h.r_s * dl * dls
            / (2.0 * nfw_m(4.0) * wlmap_cosmo::HUBBLE_DISTANCE.powi(2) * ds);
        assert!(rel(ks, free) < 1e-13);
        let sc_inv = d.sigma_crit_inv(0.35, 1.0);
        for row in r["rows"].as_array().unwrap() {
            let v: Vec<f64> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let radius = v[0];
            assert!(rel(h.radius_at_arcmin(v[1]), radius) < 1e-9);
            let x = h.x_of(radius);
            assert!(rel(x, v[2]) < 1e-9);
            assert!(
                rel(h.sigma(radius) * sc_inv, v[3]) < 1e-9,
                "κ at R = {radius}"
            );
            assert!(
                rel(h.delta_sigma(radius) * sc_inv, v[4]) < 1e-9,
                "γ_t at R = {radius}"
            );
            assert!(
                rel(2.0 * ks * nfw_untruncated_f(x), v[5]) < 1e-9,
                "κ_NFW at {radius}"
            );
            assert!(
                rel(2.0 * ks * nfw_untruncated_g(x), v[6]) < 1e-9,
                "γ_NFW at {radius}"
            );
        }
    }

    #[test]
    fn two_d_example_matches_the_reference() {
        let d = paper();
        let h = halo(&d, 2e14);
        let ex = &reference()["example_2D"];
        let f = |k: &str| ex[k].as_f64().unwrap();
        let radius = 0.5;
        assert!(rel(h.sigma(radius), f("Sigma_h_Msun_per_Mpc2")) < 1e-9);
        assert!(rel(h.delta_sigma(radius), f("DeltaSigma_h_Msun_per_Mpc2")) < 1e-9);
        // Spec test 13: κ_2D and γ_t,2D to 1e-6 via the mean bin efficiency.
        let bins = equal_count_bins(&SmailNz::paper(), &TomographyConfig::default()).unwrap();
        let eff: f64 = bins
            .iter()
            .map(|b| mean_sigma_crit_inv(&d, b, 0.35))
            .sum::<f64>()
            / 30.0;
        assert!(rel(h.sigma(radius) * eff, f("kappa_2D")) < 1e-6);
        assert!(rel(h.delta_sigma(radius) * eff, f("gammat_2D")) < 1e-6);
    }

    #[test]
    fn projected_mass_is_conserved() {
        let d = paper();
        let h = halo(&d, 5e14);
        assert_eq!(h.mass_2d_within(h.r_vir), h.mass);
        assert_eq!(h.mass_2d_within(3.0 * h.r_vir), h.mass);
        // M = 4π ρ_s r_s³ m(c) (definition of ρ_s): rounding only.
        let m = 4.0 * std::f64::consts::PI * h.rho_s * h.r_s.powi(3) * nfw_m(h.c);
        assert!(rel(m, h.mass) < 1e-14);
        // Σ̄(<R) − Σ(R) = ΔΣ(R) identically.
        for radius in [0.05, 0.3, 0.9, 2.0] {
            let lhs = h.mean_sigma_within(radius) - h.sigma(radius);
            assert!(rel(lhs, h.delta_sigma(radius)) < 1e-13);
        }
    }

    /// Centre-sampled and 16×16-averaged (κ, γ1, γ2) of the grid example at pixel (i, j)
    /// (`docs/methods/simulation.md` §6): γ1 = −γ_t cos 2φ, γ2 = −γ_t sin 2φ, θ = 0 by the
    /// cell-mean rule.
    fn grid_pixel(h: &TruncatedNfw, ks_scale: f64, i: f64, j: f64, n: usize) -> [f64; 3] {
        let mut acc = [0.0; 3];
        for k in 0..n {
            for l in 0..n {
                let dx = i - 0.5 + (k as f64 + 0.5) / n as f64 - 32.0;
                let dy = j - 0.5 + (l as f64 + 0.5) / n as f64 - 32.0;
                let t2 = dx * dx + dy * dy;
                if t2 == 0.0 {
                    let cell = 1.0 / n as f64;
                    let r_eq = h.radius_at_arcmin(cell / std::f64::consts::PI.sqrt());
                    acc[0] += h.mean_sigma_within(r_eq) * ks_scale;
                    continue;
                }
                let radius = h.radius_at_arcmin(t2.sqrt());
                let gt = h.delta_sigma(radius) * ks_scale;
                acc[0] += h.sigma(radius) * ks_scale;
                acc[1] -= gt * (dx * dx - dy * dy) / t2;
                acc[2] -= gt * 2.0 * dx * dy / t2;
            }
        }
        acc.map(|a| a / (n * n) as f64)
    }

    #[test]
    fn profile_functions_reproduce_the_grid_reference_pixels() {
        let d = paper();
        let h = halo(&d, 5e14);
        let g = &reference()["grid_example"];
        assert!(rel(h.r_vir, g["r_vir_Mpc_per_h"].as_f64().unwrap()) < 1e-9);
        assert!(rel(h.kappa_s(&d, 1.0), g["kappa_s"].as_f64().unwrap()) < 1e-9);
        let sc_inv = d.sigma_crit_inv(0.35, 1.0);
        for row in g["pixels"].as_array().unwrap() {
            let v: Vec<f64> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let centre = grid_pixel(&h, sc_inv, v[0], v[1], 1);
            let avg = grid_pixel(&h, sc_inv, v[0], v[1], 16);
            // Spec test 8: absolute 1e-10.
            for q in 0..3 {
                assert!(
                    (centre[q] - v[2 + q]).abs() < 1e-10,
                    "pixel {v:?} centre {q}: {}",
                    centre[q]
                );
                assert!(
                    (avg[q] - v[5 + q]).abs() < 1e-10,
                    "pixel {v:?} avg {q}: {}",
                    avg[q]
                );
            }
        }
    }

    #[test]
    fn critical_overdensity_option_gives_a_smaller_halo() {
        let d = paper();
        let mean = halo(&d, 2e14);
        let crit = TruncatedNfw::new(
            &d,
            2e14,
            0.35,
            &Concentration::Fixed(4.0),
            Overdensity::Bn98Critical,
        )
        .unwrap();
        // Δ_c ρ_c = 123.09 ρ_c vs Δ_vir ρ̄_m = 120.66 ρ_c at z = 0.35: r_vir ratio
        // (120.66/123.09)^{1/3}.
        let ratio = (mean.delta_vir * 0.46879878516591744 / crit.delta_vir).cbrt();
        assert!(rel(crit.r_vir / mean.r_vir, ratio) < 1e-12);
    }

    #[test]
    fn invalid_halo_parameters_are_rejected() {
        let d = paper();
        let c = Concentration::default();
        for (m, z, name) in [
            (-1.0, 0.3, "mass_msun_h"),
            (f64::NAN, 0.3, "mass_msun_h"),
            (1e14, 0.0, "z"),
            (1e14, f64::INFINITY, "z"),
        ] {
            let e = TruncatedNfw::new(&d, m, z, &c, Overdensity::Wk03Mean).unwrap_err();
            assert!(e.to_string().contains(name), "{e}");
        }
        assert!(TruncatedNfw::new(
            &d,
            1e14,
            0.3,
            &Concentration::Fixed(0.0),
            Overdensity::Wk03Mean
        )
        .is_err());
    }
}
