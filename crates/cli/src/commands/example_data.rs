//! The default input of the example commands (`wlmap cosmos`, `wlmap glimpse-example`): the
//! path given on the command line, else the repository's `data/` copy.

use anyhow::{bail, Result};
use std::path::PathBuf;
use wlmap_survey::{example_data_candidates, find_example_data};

/// `given` if set, else the first existing candidate of the repository path `rel`
/// ([`wlmap_survey::find_example_data`]); the error lists the places looked at and names the
/// `option` that gives a path.
pub fn example_data(given: Option<PathBuf>, rel: &str, option: &str) -> Result<PathBuf> {
    if let Some(p) = given {
        return Ok(p);
    }
    match find_example_data(rel) {
        Some(p) => Ok(p),
        None => {
            let looked: Vec<String> = example_data_candidates(rel)
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            bail!(
                "{rel} not found (looked for {} from {}); give a path with {option}",
                looked.join(" and "),
                std::env::current_dir()
                    .map(|d| d.display().to_string())
                    .unwrap_or_else(|_| ".".into())
            )
        }
    }
}
