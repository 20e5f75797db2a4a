//! Reproducible seeds of the plan's draws (`docs/conventions.md`, "Seeds"): the shared SplitMix64
//! recipe of wlmap-core, with the purposes GLIMPSE uses. Draws made once per plan use field 0
//! and the draw index as the realisation.

pub use wlmap_core::{splitmix64, stream_seed_raw as stream_seed, Purpose};

/// Purpose tag of the Monte-Carlo threshold noise.
pub const PURPOSE_MC_THRESHOLDS: u64 = Purpose::MonteCarloThresholds as u64;
/// Purpose tag of the power-iteration start vector.
pub const PURPOSE_POWER_ITERATION: u64 = Purpose::PowerIteration as u64;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_purpose_seeds_equal_the_core_recipe() {
        assert_eq!(
            stream_seed(1, 2, 3, PURPOSE_MC_THRESHOLDS),
            wlmap_core::stream_seed(1, 2, 3, Purpose::MonteCarloThresholds)
        );
        assert_eq!(
            stream_seed(9, 0, 4, PURPOSE_POWER_ITERATION),
            wlmap_core::stream_seed(9, 0, 4, Purpose::PowerIteration)
        );
    }
}
