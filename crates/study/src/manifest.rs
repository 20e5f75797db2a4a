//! `manifest.json`: what produced a results directory.

use crate::{Study, StudyError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Recorded once per results directory; `merge` and reruns check it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Study name.
    pub name: String,
    /// SHA-256 of the canonical configuration.
    pub config_hash: String,
    /// The configuration, canonical JSON (parse it to recover every parameter).
    pub config: serde_json::Value,
    /// Where the configuration came from.
    pub origin: String,
    /// Master seed.
    pub seed: u64,
    /// wlmap version.
    pub code_version: String,
    /// Versions of the random-number crates (normal-variate streams may change across major
    /// versions).
    pub rng_versions: String,
    /// Method labels, in configuration order.
    pub methods: Vec<String>,
    /// Field ids, in configuration order.
    pub fields: Vec<u32>,
    /// Number of tasks of the whole study.
    pub tasks: usize,
}

impl Manifest {
    /// The manifest of a study.
    pub fn of(study: &Study) -> Manifest {
        Manifest {
            name: study.config.study.name.clone(),
            config_hash: study.hash.clone(),
            config: serde_json::from_str(&study.config.canonical_json())
                .expect("canonical JSON parses"),
            origin: study.origin.clone(),
            seed: study.config.study.seed,
            code_version: wlmap_core::CODE_VERSION.to_string(),
            rng_versions: "rand 0.9, rand_pcg 0.9 (Pcg64), rand_distr 0.5 (StandardNormal)"
                .to_string(),
            methods: study.methods.iter().map(|m| m.label.clone()).collect(),
            fields: study.fields.iter().map(|f| f.id).collect(),
            tasks: study.tasks().len(),
        }
    }

    /// Reads `dir/manifest.json`.
    pub fn read(dir: &Path) -> Result<Manifest, StudyError> {
        let p = dir.join("manifest.json");
        let text = std::fs::read_to_string(&p).map_err(|e| StudyError::io(&p, e))?;
        serde_json::from_str(&text)
            .map_err(|e| StudyError::io(&p, format!("not a wlmap manifest: {e}")))
    }
}

/// Writes `contents` to `path` atomically: a temporary file in the same directory, then rename.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), StudyError> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    let res = std::fs::write(&tmp, contents).and_then(|_| std::fs::rename(&tmp, path));
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(StudyError::io(path, e));
    }
    Ok(())
}
