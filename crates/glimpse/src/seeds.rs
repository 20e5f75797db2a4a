//! Reproducible seeds of the plan's draws (`conventions.md`, "Seeds"): the SplitMix64 recipe,
//! implemented here because method crates do not depend on the simulation crate.

/// Purpose tag of the Monte-Carlo threshold noise.
pub const PURPOSE_MC_THRESHOLDS: u64 = 2;
/// Purpose tag of the power-iteration start vector.
pub const PURPOSE_POWER_ITERATION: u64 = 3;

/// SplitMix64's finaliser (wrapping 64-bit arithmetic):
/// z ← z + 0x9E3779B97F4A7C15; z ← (z ⊕ (z ≫ 30))·0xBF58476D1CE4E5B9;
/// z ← (z ⊕ (z ≫ 27))·0x94D049BB133111EB; z ⊕ (z ≫ 31).
pub fn splitmix64(z: u64) -> u64 {
    let mut z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// s = sm(sm(sm(sm(master) ⊕ field) ⊕ realisation) ⊕ purpose). Draws made once per plan use
/// field 0 and the draw index as the realisation (`conventions.md`).
pub fn stream_seed(master: u64, field: u64, realisation: u64, purpose: u64) -> u64 {
    splitmix64(splitmix64(splitmix64(splitmix64(master) ^ field) ^ realisation) ^ purpose)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_published_sequence() {
        // Vigna's splitmix64.c seeded with 0: first outputs 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4.
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(0x9E37_79B9_7F4A_7C15), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn stream_seed_depends_on_every_argument() {
        let s = stream_seed(1, 2, 3, PURPOSE_MC_THRESHOLDS);
        assert_ne!(s, stream_seed(0, 2, 3, PURPOSE_MC_THRESHOLDS));
        assert_ne!(s, stream_seed(1, 0, 3, PURPOSE_MC_THRESHOLDS));
        assert_ne!(s, stream_seed(1, 2, 4, PURPOSE_MC_THRESHOLDS));
        assert_ne!(s, stream_seed(1, 2, 3, PURPOSE_POWER_ITERATION));
    }
}
