//! Reproducible seeds: every random draw is a pure function of
//! (master seed, field id, realisation index, purpose) — `docs/conventions.md`, "Seeds".

/// SplitMix64's finaliser (Steele, Lea & Flood 2014), wrapping 64-bit arithmetic:
/// z ← z + 0x9E3779B97F4A7C15; z ← (z ⊕ (z ≫ 30))·0xBF58476D1CE4E5B9;
/// z ← (z ⊕ (z ≫ 27))·0x94D049BB133111EB; z ⊕ (z ≫ 31).
pub fn splitmix64(z: u64) -> u64 {
    let mut z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// What a random stream is used for (`docs/conventions.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// Shape noise of the shear data.
    ShapeNoise = 0,
    /// Poisson galaxy counts.
    GalaxyCounts = 1,
    /// Monte-Carlo noise for thresholds (per plan).
    MonteCarloThresholds = 2,
    /// Start vector of power iterations (per plan).
    PowerIteration = 3,
}

/// The seed of one stream: s = sm(sm(sm(sm(master) ⊕ field) ⊕ realisation) ⊕ purpose).
pub fn stream_seed(master: u64, field: u64, realisation: u64, purpose: Purpose) -> u64 {
    stream_seed_raw(master, field, realisation, purpose as u64)
}

/// [`stream_seed`] with the purpose as its raw tag (4+ are reserved for future purposes).
pub fn stream_seed_raw(master: u64, field: u64, realisation: u64, purpose: u64) -> u64 {
    splitmix64(splitmix64(splitmix64(splitmix64(master) ^ field) ^ realisation) ^ purpose)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_published_sequence() {
        // First outputs of SplitMix64 seeded with 0 (the generator adds the constant before
        // finalising): the reference sequence of Vigna's splitmix64.c.
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(0x9E37_79B9_7F4A_7C15), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn streams_differ_by_every_argument() {
        let s = stream_seed(1, 2, 3, Purpose::ShapeNoise);
        assert_ne!(s, stream_seed(0, 2, 3, Purpose::ShapeNoise));
        assert_ne!(s, stream_seed(1, 1, 3, Purpose::ShapeNoise));
        assert_ne!(s, stream_seed(1, 2, 4, Purpose::ShapeNoise));
        assert_ne!(s, stream_seed(1, 2, 3, Purpose::GalaxyCounts));
    }
}
