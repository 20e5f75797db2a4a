//! Physical constants in the project's h-units (`docs/methods/simulation.md` §2.2).

/// Hubble distance D_H = c/H0 in h⁻¹ Mpc (c = 299 792.458 km/s, H0 = 100 h km/s/Mpc).
pub const HUBBLE_DISTANCE: f64 = 2997.92458;

/// Critical density today ρ_c0 = 3H0²/(8πG) in h² M☉ Mpc⁻³ (CODATA-2018 G, IAU nominal M☉).
///
/// Project choice (`docs/methods/simulation.md` §2.2): one self-consistent set of constants for all
/// crates. NICAEA's hard-coded 2.7754×10¹¹ is 1.2×10⁻⁵ higher; never mix the two.
pub const RHO_CRIT0: f64 = 277_536_627_245.830_8;

/// c²/(4πG) in M☉ Mpc⁻¹, derived as (2/3) ρ_c0 D_H² so that Σ_cr and ρ_c0 are consistent:
/// 3H0²/(8πG) · (c/H0)² · 2/3 = c²/(4πG).
pub const C2_OVER_4PIG: f64 = 2.0 / 3.0 * RHO_CRIT0 * HUBBLE_DISTANCE * HUBBLE_DISTANCE;

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("simulation_values.json")
    }

    #[test]
    fn constants_match_the_reference_set() {
        let r = &reference()["constants"];
        assert_eq!(HUBBLE_DISTANCE, r["c_over_H0_Mpc_per_h"].as_f64().unwrap());
        assert_eq!(RHO_CRIT0, r["rho_crit0_h2Msun_per_Mpc3"].as_f64().unwrap());
        // C2_OVER_4PIG is a product of three doubles: a few ulp (≤ 4 × 2⁻⁵³) of rounding.
        let c2 = r["c2_over_4piG_Msun_per_Mpc"].as_f64().unwrap();
        assert!((C2_OVER_4PIG / c2 - 1.0).abs() < 5e-16);
    }
}
