//! Virial overdensity and collapse threshold (`docs/methods/simulation.md` §3.1, §4).

use serde::{Deserialize, Serialize};

/// 18π², the Einstein–de Sitter virial overdensity.
const EDS_DELTA_VIR: f64 = 18.0 * std::f64::consts::PI * std::f64::consts::PI;

/// Which density a halo's mass definition refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Overdensity {
    /// Δ_vir of Weinberg & Kamionkowski (2003) times the **mean** matter density ρ̄_m(z)
    /// (NICAEA's convention; the project default).
    #[default]
    Wk03Mean,
    /// Δ_c of Bryan & Norman (1998) times the **critical** density ρ_c(z) (option; 2% larger
    /// at z = 0.35, moves κ and γ_t by ≈ 1% at fixed M and c).
    Bn98Critical,
}

/// Weinberg & Kamionkowski (2003, eqs 16–17) virial overdensity with respect to the mean
/// matter density:
///
/// Δ_vir = 18π² [1 + a_w W^{b_w}], W = 1/Ω_m(z) − 1,
/// a_w = 0.399 − 1.309 (|w|^0.426 − 1), b_w = 0.941 − 0.205 (|w|^0.938 − 1)
/// (a_w = 0.399, b_w = 0.941 for w = −1; Δ_vir(z = 0) = 363.668 for Ω_m = 0.264).
pub fn delta_vir_wk03(omega_m_z: f64, w: f64) -> f64 {
    let aw = 0.399 - 1.309 * (w.abs().powf(0.426) - 1.0);
    let bw = 0.941 - 0.205 * (w.abs().powf(0.938) - 1.0);
    let big_w = 1.0 / omega_m_z - 1.0;
    EDS_DELTA_VIR * (1.0 + aw * big_w.powf(bw))
}

/// Bryan & Norman (1998) overdensity with respect to the critical density,
/// Δ_c = 18π² + 82x − 39x², x = Ω_m(z) − 1 (flat ΛCDM fit).
pub fn delta_c_bn98(omega_m_z: f64) -> f64 {
    let x = omega_m_z - 1.0;
    EDS_DELTA_VIR + 82.0 * x - 39.0 * x * x
}

/// Linear collapse threshold (Weinberg & Kamionkowski 2003, eq. 18):
/// δ_c(z) = 1.68647 [1 + α_c log₁₀ Ω_m(z)],
/// α_c = 0.131 + w(0.555 + w(1.128 + w(1.044 + 0.353w))) (= 0.013 for w = −1).
pub fn delta_collapse(omega_m_z: f64, w: f64) -> f64 {
    let alpha = 0.131 + w * (0.555 + w * (1.128 + w * (1.044 + 0.353 * w)));
    1.68647 * (1.0 + alpha * omega_m_z.log10())
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlmap_core::Cosmology;
    use wlmap_cosmo::Distances;

    fn reference() -> serde_json::Value {
        wlmap_testdata::reference_json("simulation_values.json")
    }

    #[test]
    fn virial_overdensities_match_the_reference_table() {
        let d = Distances::new(&Cosmology::paper()).unwrap();
        let r = reference();
        for row in r["delta_vir"]["rows"].as_array().unwrap() {
            let v: Vec<f64> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let (z, om) = (v[0], v[1]);
            // Closed formulas: relative 1e-12 (spec test 3), from the tabulated Ω_m(z) and
            // from our own Ω_m(z) (which matches it to ~1e-16).
            assert!((d.omega_m_z(z) / om - 1.0).abs() < 1e-14);
            let dv = delta_vir_wk03(d.omega_m_z(z), -1.0);
            assert!((dv / v[2] - 1.0).abs() < 1e-12, "z = {z}: {dv} vs {}", v[2]);
            assert!((dv * om / v[3] - 1.0).abs() < 1e-12);
            assert!((delta_c_bn98(om) / v[4] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn collapse_threshold_at_z0_matches_the_reference() {
        let want = reference()["delta_vir"]["delta_c_z0"].as_f64().unwrap();
        assert!((delta_collapse(0.264, -1.0) / want - 1.0).abs() < 1e-12);
        // Einstein–de Sitter limits: δ_c = 1.68647 and Δ_vir = 18π² at Ω_m(z) = 1.
        assert_eq!(delta_collapse(1.0, -1.0), 1.68647);
        assert_eq!(delta_vir_wk03(1.0, -1.0), EDS_DELTA_VIR);
        assert_eq!(delta_c_bn98(1.0), EDS_DELTA_VIR);
    }
}
