//! # wlmap-testdata
//!
//! Test support, used only as a dev-dependency: the paths of the repository's reference data
//! (`tests/data/`, see its README) and example data (`data/`), and one loader for the JSON
//! reference values the unit tests of several crates compare against. Every path is inside the
//! repository, so the tests pass in a clone with nothing beside it.
//!
//! ```
//! let r = wlmap_testdata::reference_json("simulation_values.json");
//! assert!(r["distances"].is_object());
//! assert!(wlmap_testdata::clumpfind_dir().join("cases.json").is_file());
//! ```

use std::path::{Path, PathBuf};

/// The repository root (this crate lives in `crates/testdata`).
pub fn repository_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the wlmap-testdata crate lives in crates/testdata of the repository")
}

/// `tests/data/reference/NAME`: fields, paper tables and golden values (README there).
pub fn reference_path(name: &str) -> PathBuf {
    repository_root().join("tests/data/reference").join(name)
}

/// `tests/data/clumpfind/`: the CUPID label maps and `cases.json` (README there).
pub fn clumpfind_dir() -> PathBuf {
    repository_root().join("tests/data/clumpfind")
}

/// `data/REL`: the example data sets (COSMOS, GLIMPSE example; README there).
pub fn example_data_path(rel: &str) -> PathBuf {
    repository_root().join("data").join(rel)
}

/// The text of `tests/data/reference/NAME`; panics with the path if it cannot be read.
pub fn reference_text(name: &str) -> String {
    let path = reference_path(name);
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read reference file {}: {e}", path.display()))
}

/// `tests/data/reference/NAME` parsed as JSON; panics with the path if it is not valid JSON.
pub fn reference_json(name: &str) -> serde_json::Value {
    let path = reference_path(name);
    serde_json::from_str(&reference_text(name))
        .unwrap_or_else(|e| panic!("reference file {} is not valid JSON: {e}", path.display()))
}
