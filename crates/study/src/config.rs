//! Study configuration (TOML), with the `paper` and `quick` presets built in.

use crate::StudyError;
use serde::{Deserialize, Serialize};
use std::path::Path;
use wlmap_sim::{FieldSpec, SurveyOptions};

/// The `quick` preset: a handful of fields, tens of realisations, every method — the default of
/// `cargo xtask compare`.
pub const QUICK_PRESET: &str = include_str!("../presets/quick.toml");
/// The `paper` preset: the full protocol of Leonard, Lanusse & Starck (2015).
pub const PAPER_PRESET: &str = include_str!("../presets/paper.toml");

/// A whole study: what to simulate, which methods to run, how to classify detections.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyConfig {
    /// Name, seed, realisations, fields.
    pub study: StudySection,
    /// Survey (defaults = the paper's).
    #[serde(default)]
    pub survey: SurveyOptions,
    /// How detections are classified.
    #[serde(default)]
    pub classification: ClassificationOptions,
    /// Methods: a reconstructor and a detector each.
    #[serde(rename = "method")]
    pub methods: Vec<MethodEntry>,
}

/// `[study]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    /// Name of the study (used in the report).
    pub name: String,
    /// Master seed of every random draw.
    pub seed: u64,
    /// Noise realisations per field.
    pub realisations: u64,
    /// Realisations per task (the unit of work, of resumption and of sharding).
    #[serde(default = "default_block")]
    pub block: u64,
    /// Paper field ids (1 … 96), or `"all"`.
    #[serde(default)]
    pub fields: FieldSelection,
    /// Extra fields given explicitly.
    #[serde(default, rename = "field")]
    pub extra_fields: Vec<FieldSpec>,
    /// Record every detection (position, redshift, amplitude) in the task files.
    #[serde(default)]
    pub record_detections: bool,
    /// Fields whose mean reconstruction over all realisations is accumulated (figure 5).
    /// Default: the first field.
    #[serde(default)]
    pub mean_map_fields: Option<Vec<u32>>,
}

fn default_block() -> u64 {
    50
}

/// Which paper fields a study uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FieldSelection {
    /// A list of ids.
    Ids(Vec<u32>),
    /// `"all"`: the 96 fields.
    All(String),
}

impl Default for FieldSelection {
    fn default() -> Self {
        FieldSelection::Ids(Vec::new())
    }
}

/// `[classification]`: the truth box and edge rules of `docs/methods/study.md` §1.2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClassificationOptions {
    /// Centroid box of a true detection, `[x_min, x_max, y_min, y_max]` in pixels, inclusive.
    pub truth_box: [f64; 4],
    /// False detections with a centroid closer than this to an edge are discarded (pixels).
    pub edge_margin: f64,
    /// Redshift cut of the truncated 3D statistics (detections above are ignored there).
    pub z_max: f64,
}

impl Default for ClassificationOptions {
    fn default() -> Self {
        ClassificationOptions {
            truth_box: [30.0, 34.0, 30.0, 34.0],
            edge_margin: 4.0,
            z_max: 1.5,
        }
    }
}

/// One `[[method]]`: a labelled reconstructor + detector pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodEntry {
    /// Label used in tables and figures (unique within a study).
    pub label: String,
    /// `{ name = "mrlens", … parameters }`.
    pub reconstructor: toml::Table,
    /// `{ kind = "support-clumps", … parameters }`.
    pub detector: toml::Table,
}

impl StudyConfig {
    /// Parses TOML text; `origin` (a file name or `preset quick`) prefixes every error.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, StudyError> {
        let cfg: StudyConfig = toml::from_str(text).map_err(|e| StudyError::Config {
            origin: origin.to_string(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
        cfg.validate(origin)?;
        Ok(cfg)
    }

    /// Reads and parses a TOML file.
    pub fn from_file(path: &Path) -> Result<Self, StudyError> {
        let text = std::fs::read_to_string(path).map_err(|e| StudyError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// A built-in preset by name (`quick`, `paper`).
    pub fn preset(name: &str) -> Result<Self, StudyError> {
        let text = match name {
            "quick" => QUICK_PRESET,
            "paper" => PAPER_PRESET,
            other => {
                return Err(StudyError::Config {
                    origin: "--preset".into(),
                    message: format!("unknown preset `{other}` (available: quick, paper)"),
                })
            }
        };
        Self::from_toml(text, &format!("preset {name}"))
    }

    /// Range checks that serde cannot express; errors name the key.
    pub fn validate(&self, origin: &str) -> Result<(), StudyError> {
        let err = |key: &str, message: String| StudyError::Config {
            origin: origin.to_string(),
            message: format!("`{key}`: {message}"),
        };
        if self.study.realisations == 0 {
            return Err(err("study.realisations", "must be ≥ 1".into()));
        }
        if self.study.block == 0 {
            return Err(err("study.block", "must be ≥ 1".into()));
        }
        if let FieldSelection::All(s) = &self.study.fields {
            if s != "all" {
                return Err(err(
                    "study.fields",
                    format!("expected a list of ids or \"all\", got \"{s}\""),
                ));
            }
        }
        if self
            .fields()
            .map_err(|e| err("study.fields", e.to_string()))?
            .is_empty()
        {
            return Err(err("study.fields", "no fields selected".into()));
        }
        if self.methods.is_empty() {
            return Err(err("method", "at least one [[method]] is required".into()));
        }
        let mut labels = std::collections::BTreeSet::new();
        for (i, m) in self.methods.iter().enumerate() {
            if !labels.insert(m.label.as_str()) {
                return Err(err(
                    &format!("method[{i}].label"),
                    format!("duplicate label \"{}\"", m.label),
                ));
            }
        }
        let c = &self.classification;
        if c.truth_box.iter().any(|v| !v.is_finite())
            || c.truth_box[0] > c.truth_box[1]
            || c.truth_box[2] > c.truth_box[3]
        {
            return Err(err(
                "classification.truth_box",
                format!("{:?} is not [x_min, x_max, y_min, y_max]", c.truth_box),
            ));
        }
        if !(c.edge_margin.is_finite() && c.edge_margin >= 0.0) {
            return Err(err(
                "classification.edge_margin",
                format!("{} must be ≥ 0", c.edge_margin),
            ));
        }
        self.survey
            .to_config()
            .map_err(|e| err("survey", e.to_string()))?;
        Ok(())
    }

    /// The fields of the study, paper ids first (in the given order), then explicit ones.
    pub fn fields(&self) -> Result<Vec<FieldSpec>, wlmap_core::Error> {
        let mut out = match &self.study.fields {
            FieldSelection::All(_) => FieldSpec::paper_all(),
            FieldSelection::Ids(ids) => ids
                .iter()
                .map(|&i| FieldSpec::paper(i))
                .collect::<Result<_, _>>()?,
        };
        for f in &self.study.extra_fields {
            f.validate()?;
            out.push(*f);
        }
        let mut seen = std::collections::BTreeSet::new();
        for f in &out {
            if !seen.insert(f.id) {
                return Err(wlmap_core::Error::param(
                    "field",
                    f.id,
                    "field ids must be unique within a study",
                ));
            }
        }
        Ok(out)
    }

    /// The canonical form used for the configuration hash: the parsed configuration, defaults
    /// filled in, as JSON.
    pub fn canonical_json(&self) -> String {
        serde_json::to_string(self).expect("a parsed configuration serialises")
    }
}
