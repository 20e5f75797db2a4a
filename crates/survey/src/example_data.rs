//! The example data the repository ships in `data/` (README there): where the commands find
//! them when no path is given.
//!
//! A default is a path inside the repository (`data/cosmos`, …). It is looked up relative to
//! the current directory first (a run from the repository root, the documented way), then in
//! the repository the program was built from (so `cargo run` and `target/release/wlmap` work
//! from any directory of a checkout).

use std::path::{Path, PathBuf};

/// The COSMOS data directory: shape catalogue and X-ray group table.
pub const COSMOS_DATA_DIR: &str = "data/cosmos";
/// The GLIMPSE example tomographic catalogue.
pub const GLIMPSE_EXAMPLE_CATALOGUE: &str = "data/glimpse_example/cat_3_0.fits";

/// The places a repository path `rel` is looked for, in order: relative to the current
/// directory, then inside the repository this crate was built from.
pub fn example_data_candidates(rel: &str) -> [PathBuf; 2] {
    [
        PathBuf::from(rel),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(rel),
    ]
}

/// The first of [`example_data_candidates`] that exists, if any.
pub fn find_example_data(rel: &str) -> Option<PathBuf> {
    example_data_candidates(rel)
        .into_iter()
        .find(|p| p.exists())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_example_data_are_found_from_any_directory() {
        // Unit tests run in the crate's directory, not the repository root: the second
        // candidate (the build-time repository) must find the data.
        let cosmos = find_example_data(COSMOS_DATA_DIR).expect("data/cosmos in the repository");
        assert!(cosmos.join(crate::XRAY_TABLE).is_file());
        let cat = find_example_data(GLIMPSE_EXAMPLE_CATALOGUE).expect("the GLIMPSE example");
        assert!(cat.is_file());
        assert_eq!(find_example_data("data/no-such-file"), None);
    }
}
