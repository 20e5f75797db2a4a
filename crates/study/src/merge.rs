//! `merge`: verifies that a results directory is complete and consistent and combines its
//! task files exactly into `results.json`.

use crate::config::StudyConfig;
use crate::manifest::{write_atomic, Manifest};
use crate::runner::TaskResult;
use crate::study::Study;
use crate::tally::Tally;
use crate::StudyError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Merged results of a whole study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MergedResults {
    /// The manifest of the study.
    pub manifest: Manifest,
    /// One entry per field, in configuration order.
    pub fields: Vec<FieldResults>,
}

/// All methods' tallies for one field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldResults {
    /// Field id.
    pub id: u32,
    /// Virial mass (h⁻¹ M☉).
    pub mass_msun_h: f64,
    /// Cluster redshift.
    pub z: f64,
    /// One tally per method, in configuration order.
    pub tallies: Vec<Tally>,
}

/// Merges the task files of `dirs` (one directory, or the directories of several shards)
/// and writes `out/results.json`. Every directory must hold the same configuration; every task
/// of the study must be present (a task present in several directories must be identical).
pub fn merge(dirs: &[&Path], out: &Path) -> Result<MergedResults, StudyError> {
    let first = dirs.first().ok_or_else(|| StudyError::Results {
        path: out.display().to_string(),
        message: "no results directory given".into(),
    })?;
    let manifest = Manifest::read(first)?;
    for d in &dirs[1..] {
        let m = Manifest::read(d)?;
        if m.config_hash != manifest.config_hash {
            return Err(StudyError::Results {
                path: d.display().to_string(),
                message: format!(
                    "configuration hash {}… differs from {}… of {}: these results come from different studies",
                    &m.config_hash[..12],
                    &manifest.config_hash[..12],
                    first.display()
                ),
            });
        }
    }
    let config: StudyConfig =
        serde_json::from_value(manifest.config.clone()).map_err(|e| StudyError::Results {
            path: first.display().to_string(),
            message: format!("manifest configuration unreadable: {e}"),
        })?;
    let study = Study::new(config, &manifest.origin)?;
    if study.hash != manifest.config_hash {
        return Err(StudyError::Results {
            path: first.display().to_string(),
            message:
                "manifest hash does not match its configuration (written by another wlmap version?)"
                    .into(),
        });
    }
    let mut found: BTreeMap<String, TaskResult> = BTreeMap::new();
    for d in dirs {
        let tdir = d.join("tasks");
        let entries = std::fs::read_dir(&tdir).map_err(|e| StudyError::io(&tdir, e))?;
        for e in entries {
            let e = e.map_err(|e| StudyError::io(&tdir, e))?;
            let name = e.file_name().to_string_lossy().to_string();
            if !name.ends_with(".json") || name.starts_with('.') {
                continue;
            }
            let p = e.path();
            let bytes = std::fs::read(&p).map_err(|er| StudyError::io(&p, er))?;
            let t: TaskResult = serde_json::from_slice(&bytes)
                .map_err(|er| StudyError::io(&p, format!("not a task file: {er}")))?;
            if t.config_hash != manifest.config_hash {
                return Err(StudyError::Results {
                    path: p.display().to_string(),
                    message: "task file from a different configuration".into(),
                });
            }
            if let Some(prev) = found.get(&name) {
                if *prev != t {
                    return Err(StudyError::Results {
                        path: p.display().to_string(),
                        message: "task present twice with different contents".into(),
                    });
                }
            }
            found.insert(name, t);
        }
    }
    let tasks = study.tasks();
    let missing: Vec<String> = tasks
        .iter()
        .map(|t| t.file_name())
        .filter(|n| !found.contains_key(n))
        .collect();
    if !missing.is_empty() {
        return Err(StudyError::Results {
            path: first.display().to_string(),
            message: format!(
                "incomplete: {} of {} tasks missing (first: {}); run the remaining shards first",
                missing.len(),
                tasks.len(),
                missing[0]
            ),
        });
    }
    let (nx, ny) = (study.survey.grid.nx, study.survey.grid.ny);
    let mut fields: Vec<FieldResults> = study
        .fields
        .iter()
        .map(|f| FieldResults {
            id: f.id,
            mass_msun_h: f.mass_msun_h,
            z: f.z,
            tallies: study.methods.iter().map(|_| Tally::new(nx, ny)).collect(),
        })
        .collect();
    for t in &tasks {
        let r = &found[&t.file_name()];
        let fr = &mut fields[t.field_index];
        if r.tallies.len() != fr.tallies.len() {
            return Err(StudyError::Results {
                path: t.file_name(),
                message: "wrong number of methods".into(),
            });
        }
        for (a, b) in fr.tallies.iter_mut().zip(&r.tallies) {
            a.merge(b).map_err(|m| StudyError::Results {
                path: t.file_name(),
                message: m,
            })?;
        }
    }
    let merged = MergedResults { manifest, fields };
    std::fs::create_dir_all(out).map_err(|e| StudyError::io(out, e))?;
    let json = serde_json::to_vec(&merged).expect("results serialise");
    write_atomic(&out.join("results.json"), &json)?;
    Ok(merged)
}

/// Reads `dir/results.json`.
pub fn read_results(dir: &Path) -> Result<MergedResults, StudyError> {
    let p = dir.join("results.json");
    let bytes = std::fs::read(&p)
        .map_err(|e| StudyError::io(&p, format!("{e} (run `wlmap merge` first)")))?;
    serde_json::from_slice(&bytes)
        .map_err(|e| StudyError::io(&p, format!("not a wlmap results file: {e}")))
}
