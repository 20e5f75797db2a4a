//! Errors of the real-survey analyses. Each names what is wrong — the configuration field and
//! its value, the missing directory or file, the table row — so a one-line message is enough.
//! Causes from the lower crates are kept as [`std::error::Error::source`] (and not repeated in
//! the message), so `anyhow`'s chain prints `context: cause` once.

use std::path::PathBuf;

/// Why an analysis could not run or write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum SurveyError {
    /// A configuration value is out of its valid range.
    #[error("invalid configuration `{field}` = {value}: {reason}")]
    Config {
        /// The field, as named in the configuration struct.
        field: &'static str,
        /// The offending value, as written.
        value: String,
        /// The valid range.
        reason: String,
    },
    /// The input data directory does not exist (or is not a directory).
    #[error("data directory {} does not exist (it must hold {expected})", path.display())]
    MissingDataDir {
        /// The directory looked for.
        path: PathBuf,
        /// The files it must hold.
        expected: String,
    },
    /// An input file does not exist.
    #[error("{what} {} not found", path.display())]
    MissingFile {
        /// The file looked for.
        path: PathBuf,
        /// What it is (e.g. `"X-ray group table"`).
        what: &'static str,
    },
    /// An input table has a row that cannot be used.
    #[error("{}: {reason}", path.display())]
    Table {
        /// The table.
        path: PathBuf,
        /// Which row, and what is wrong with it.
        reason: String,
    },
    /// The output directory could not be created.
    #[error("cannot create output directory {}", path.display())]
    OutputDir {
        /// The directory.
        path: PathBuf,
        /// The file-system error.
        source: std::io::Error,
    },
    /// A method or detector could not be built from its parameters (registry message).
    #[error("{what}: {reason}")]
    Registry {
        /// The method or detector (e.g. `"wiener"`).
        what: String,
        /// The registry's message (unknown parameter, out of range, …).
        reason: String,
    },
    /// A plan, reconstruction or detection failed.
    #[error("{context}")]
    Core {
        /// What was being done (e.g. `"wiener: reconstructing noise realisation 3"`).
        context: String,
        /// The cause.
        source: wlmap_core::Error,
    },
    /// Reading or writing a file (catalogue, FITS, CSV); the message names the file.
    #[error(transparent)]
    Io(#[from] wlmap_io::IoError),
    /// Drawing a figure; the message names the file.
    #[error(transparent)]
    Plot(#[from] wlmap_plot::PlotError),
}

impl SurveyError {
    /// A [`SurveyError::Config`] error.
    pub(crate) fn config(field: &'static str, value: impl ToString, reason: &str) -> Self {
        SurveyError::Config {
            field,
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A [`SurveyError::Core`] error with its context.
    pub(crate) fn core(context: impl Into<String>) -> impl FnOnce(wlmap_core::Error) -> Self {
        let context = context.into();
        move |source| SurveyError::Core { context, source }
    }
}

/// Results of this crate.
pub type Result<T> = std::result::Result<T, SurveyError>;
