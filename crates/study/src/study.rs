//! A prepared study: validated configuration, methods built, plans made once.

use crate::config::StudyConfig;
use crate::registry::{build_detector, build_reconstructor};
use crate::StudyError;
use sha2::{Digest, Sha256};
use wlmap_core::{Dimensionality, Plan, Reconstructor, Survey};
use wlmap_detect::{Classifier, ClassifierParams, Detector, TruthBox};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};

/// One method entry, ready to run.
pub struct PreparedMethod {
    /// Label (unique).
    pub label: String,
    /// Index into the study's distinct reconstructors (entries with identical reconstructor
    /// tables share one reconstruction per realisation).
    pub reconstruction: usize,
    /// The detector.
    pub detector: Box<dyn Detector>,
}

/// A distinct reconstructor and its plan.
pub struct PreparedReconstructor {
    /// The method.
    pub method: Box<dyn Reconstructor>,
    /// Its plan on the study's survey (2D methods: the projected survey).
    pub plan: Box<dyn Plan>,
}

/// One unit of work: a block of realisations of one field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct TaskId {
    /// Index of the field in the study's field list.
    pub field_index: usize,
    /// Field id.
    pub field_id: u32,
    /// Block index within the field.
    pub block: u64,
    /// First realisation (inclusive).
    pub first: u64,
    /// Last realisation (exclusive).
    pub end: u64,
}

impl TaskId {
    /// File name of the task's results under `tasks/`.
    pub fn file_name(&self) -> String {
        format!("field{:03}_block{:04}.json", self.field_id, self.block)
    }
}

/// A validated study with its methods built and planned.
pub struct Study {
    /// The configuration.
    pub config: StudyConfig,
    /// Where it came from (file or preset), for messages.
    pub origin: String,
    /// SHA-256 of the canonical configuration.
    pub hash: String,
    /// The fields.
    pub fields: Vec<FieldSpec>,
    /// Simulation configuration (from `[survey]`).
    pub sim_config: SimConfig,
    /// The tomographic survey shared by all fields.
    pub survey: Survey,
    /// Distinct reconstructors with their plans.
    pub reconstructors: Vec<PreparedReconstructor>,
    /// Method entries.
    pub methods: Vec<PreparedMethod>,
    /// True/false classification of detections (no redshift cut: the z ≤ z_max statistics are
    /// kept alongside).
    pub classifier: Classifier,
}

impl Study {
    /// Builds every method and detector and plans every method: all configuration errors
    /// surface here, before any work.
    pub fn new(config: StudyConfig, origin: &str) -> Result<Study, StudyError> {
        config.validate(origin)?;
        let cfg_err = |message: String| StudyError::Config {
            origin: origin.to_string(),
            message,
        };
        let fields = config.fields().map_err(|e| cfg_err(e.to_string()))?;
        let sim_config = config
            .survey
            .to_config()
            .map_err(|e| cfg_err(format!("survey: {e}")))?;
        let survey = FieldSimulator::new(&sim_config, &fields[0])?
            .survey()
            .clone();
        let projected = survey.projected();
        let mut reconstructors: Vec<PreparedReconstructor> = Vec::new();
        let mut keys: Vec<String> = Vec::new();
        let mut methods = Vec::new();
        for (i, m) in config.methods.iter().enumerate() {
            let key = serde_json::to_string(&m.reconstructor).expect("TOML table serialises");
            let index = match keys.iter().position(|k| *k == key) {
                Some(j) => j,
                None => {
                    let method = build_reconstructor(&m.reconstructor).map_err(|e| {
                        cfg_err(format!("method[{i}] \"{}\": reconstructor: {e}", m.label))
                    })?;
                    let s = match method.dimensionality() {
                        Dimensionality::TwoD => &projected,
                        Dimensionality::ThreeD => &survey,
                    };
                    let plan = method.plan(s).map_err(|e| StudyError::Method {
                        label: m.label.clone(),
                        source: e,
                    })?;
                    keys.push(key);
                    reconstructors.push(PreparedReconstructor { method, plan });
                    keys.len() - 1
                }
            };
            let detector = build_detector(&m.detector)
                .map_err(|e| cfg_err(format!("method[{i}] \"{}\": detector: {e}", m.label)))?;
            methods.push(PreparedMethod {
                label: m.label.clone(),
                reconstruction: index,
                detector,
            });
        }
        let c = &config.classification;
        let classifier = Classifier::new(ClassifierParams {
            truth: TruthBox {
                x_min: c.truth_box[0],
                x_max: c.truth_box[1],
                y_min: c.truth_box[2],
                y_max: c.truth_box[3],
            },
            edge_margin: c.edge_margin,
            z_max: None,
        })
        .map_err(|e| cfg_err(format!("classification: {e}")))?;
        let hash = config_hash(&config);
        Ok(Study {
            config,
            origin: origin.to_string(),
            hash,
            fields,
            sim_config,
            survey,
            reconstructors,
            methods,
            classifier,
        })
    }

    /// Every task, field-major then block order. The list depends only on the configuration.
    pub fn tasks(&self) -> Vec<TaskId> {
        let n = self.config.study.realisations;
        let b = self.config.study.block;
        let mut out = Vec::new();
        for (fi, f) in self.fields.iter().enumerate() {
            let mut first = 0;
            let mut block = 0;
            while first < n {
                let end = (first + b).min(n);
                out.push(TaskId {
                    field_index: fi,
                    field_id: f.id,
                    block,
                    first,
                    end,
                });
                first = end;
                block += 1;
            }
        }
        out
    }

    /// The tasks of shard `i` of `n` (0-based): every n-th task starting at i.
    pub fn shard_tasks(&self, shard: Option<(usize, usize)>) -> Vec<TaskId> {
        let all = self.tasks();
        match shard {
            None => all,
            Some((i, n)) => all
                .into_iter()
                .enumerate()
                .filter(|(k, _)| k % n == i)
                .map(|(_, t)| t)
                .collect(),
        }
    }

    /// Whether the mean map of `field_id` is accumulated.
    pub fn wants_mean_map(&self, field_id: u32) -> bool {
        match &self.config.study.mean_map_fields {
            Some(ids) => ids.contains(&field_id),
            None => self.fields.first().map(|f| f.id) == Some(field_id),
        }
    }
}

/// SHA-256 (hex) of the canonical configuration JSON.
pub fn config_hash(config: &StudyConfig) -> String {
    let mut h = Sha256::new();
    h.update(config.canonical_json().as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}
