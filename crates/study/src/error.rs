//! Errors of the study harness.

/// Errors of configuration, running, merging and reporting. Messages name the file, key or
/// method concerned.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The configuration is invalid.
    #[error("{origin}: {message}")]
    Config {
        /// File name or preset.
        origin: String,
        /// What is wrong (key and value).
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS error or what is wrong with its content.
        message: String,
    },
    /// A method failed while planning or reconstructing.
    #[error("method \"{label}\": {source}")]
    Method {
        /// Method label.
        label: String,
        /// The library error.
        source: wlmap_core::Error,
    },
    /// A results directory is incomplete or inconsistent.
    #[error("{path}: {message}")]
    Results {
        /// Results directory.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A library error outside a method (simulation, …).
    #[error(transparent)]
    Core(#[from] wlmap_core::Error),
}

impl StudyError {
    /// Shorthand for an I/O error on `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        StudyError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
