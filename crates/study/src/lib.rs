//! # wlmap-study
//!
//! The detection study of Leonard, Lanusse & Starck (2015) for any set of methods: a study is a
//! survey, a list of cluster fields, a list of methods (a reconstructor and a detector each),
//! a number of noise realisations and a master seed. It runs as tasks of (field, block of
//! realisations); every realisation draws its noise once and gives the same data to every
//! method; plans are built once; realisations run in parallel (rayon) and are folded in a fixed
//! order, so results do not depend on thread count, block scheduling or shard layout. Each task
//! is written atomically to its own file, a rerun skips finished tasks, `--shard i/N` runs a
//! deterministic subset, and [`merge`] checks completeness and configuration hashes and combines
//! exactly. The method registry ([`registry`]) lives here.
//!
//! ```no_run
//! use wlmap_study::{Study, StudyConfig, RunOptions, NoProgress};
//! let cfg = StudyConfig::preset("quick").unwrap();
//! let study = Study::new(cfg, "preset quick").unwrap();
//! study.run(std::path::Path::new("results/quick"), &RunOptions::default(), &NoProgress).unwrap();
//! wlmap_study::merge(&[std::path::Path::new("results/quick")], std::path::Path::new("results/quick")).unwrap();
//! ```

mod config;
mod error;
mod estimate;
mod figures;
mod manifest;
mod mask_study;
mod merge;
mod paper_values;
pub mod registry;
mod report;
mod runner;
mod study;
mod tally;

pub use config::{
    ClassificationOptions, FieldSelection, MethodEntry, StudyConfig, StudySection, PAPER_PRESET,
    QUICK_PRESET,
};
pub use error::StudyError;
pub use estimate::{estimate, Estimate};
pub use manifest::{write_atomic, Manifest};
pub use mask_study::{
    mask_columns, mask_study, mask_study_table, strip_distance, BandRatio, MaskStudy,
    MaskStudyConfig,
};
pub use merge::{merge, read_results, FieldResults, MergedResults};
pub use paper_values::{paper_detection_rate, paper_false_detections};
pub use report::{
    false_summaries, method_kinds, report_tables, write_report, DetectionRate, FalseSummary,
    MethodKind, ReportTables,
};
pub use runner::{NoProgress, Progress, RunOptions, RunSummary, TaskResult};
pub use study::{config_hash, PreparedMethod, Study, TaskId};
pub use tally::{DetectionRecord, Tally, Z_HIST_BINS, Z_HIST_MAX};
