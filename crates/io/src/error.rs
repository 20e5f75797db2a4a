//! The error type of wlmap-io.
//!
//! Every message starts with the file it concerns and names the HDU (extension), keyword,
//! column or value that is wrong, e.g. `shear.fits: extension GAMMA2 missing` or
//! `shear.fits: NOISE value -1 in bin 0 at (x=3, y=5) must be > 0`.

use std::path::{Path, PathBuf};

/// Errors of reading and writing wlmap files.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// An operating-system I/O error (open, create, rename, …).
    #[error("{}: {source}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The destination directory of a writer does not exist (or is not a directory).
    #[error("{}: output directory {} does not exist", path.display(), dir.display())]
    NoDirectory {
        /// The file that was to be written.
        path: PathBuf,
        /// Its (missing) parent directory.
        dir: PathBuf,
    },
    /// cfitsio reported an error.
    #[error("{}: {hdu}: {action} failed: {message} (cfitsio status {status})", path.display())]
    Fits {
        /// The file concerned.
        path: PathBuf,
        /// The HDU being accessed (`primary HDU`, `extension GAMMA1`, …).
        hdu: String,
        /// What was being done.
        action: String,
        /// cfitsio status code.
        status: i32,
        /// cfitsio's text for the status.
        message: String,
    },
    /// A required extension is absent.
    #[error("{}: extension {hdu} missing", path.display())]
    MissingHdu {
        /// The file concerned.
        path: PathBuf,
        /// The missing extension's `EXTNAME`.
        hdu: String,
    },
    /// A required header keyword is absent or has the wrong type.
    #[error("{}: {hdu}: keyword {key} {problem}", path.display())]
    Keyword {
        /// The file concerned.
        path: PathBuf,
        /// The HDU whose header was read.
        hdu: String,
        /// The keyword.
        key: String,
        /// `missing`, `must be a number`, …
        problem: String,
    },
    /// A required binary-table column is absent or malformed.
    #[error("{}: {hdu}: column {column} {problem}", path.display())]
    Column {
        /// The file concerned.
        path: PathBuf,
        /// The table's `EXTNAME`.
        hdu: String,
        /// The column name.
        column: String,
        /// `missing`, `has repeat count 3 but …`, …
        problem: String,
    },
    /// Arrays whose shapes disagree (`GAMMA1 has shape [1, 64, 64] but GAMMA2 has [1, 64, 63]`).
    #[error("{}: {message}", path.display())]
    Shape {
        /// The file concerned.
        path: PathBuf,
        /// Which arrays and their shapes.
        message: String,
    },
    /// A value in the file (or about to be written) is out of range.
    #[error("{}: {message}", path.display())]
    InvalidData {
        /// The file concerned.
        path: PathBuf,
        /// HDU, position and value, and the valid range.
        message: String,
    },
    /// The data read (or to be written) fail the wlmap-core validation.
    #[error("{}: {source}", path.display())]
    Validation {
        /// The file concerned.
        path: PathBuf,
        /// The wlmap-core error.
        source: wlmap_core::Error,
    },
    /// A header card that cannot be written as a standard FITS card.
    #[error("header card `{key}`: {reason}")]
    InvalidCard {
        /// The keyword as given.
        key: String,
        /// Why it is invalid.
        reason: String,
    },
    /// Reading or writing a `.npy` file failed.
    #[error("{}: {message}", path.display())]
    Npy {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong (header, element type, size).
        message: String,
    },
    /// A file name whose extension selects no known format.
    #[error("{}: unknown file type (expected .npy, .fits, .fit or .fts)", path.display())]
    UnsupportedFormat {
        /// The file concerned.
        path: PathBuf,
    },
}

impl IoError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        IoError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn shape(path: &Path, message: impl Into<String>) -> Self {
        IoError::Shape {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn data(path: &Path, message: impl Into<String>) -> Self {
        IoError::InvalidData {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn validation(path: &Path, source: wlmap_core::Error) -> Self {
        IoError::Validation {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn keyword(path: &Path, hdu: &str, key: &str, problem: impl Into<String>) -> Self {
        IoError::Keyword {
            path: path.to_path_buf(),
            hdu: hdu.to_string(),
            key: key.to_string(),
            problem: problem.into(),
        }
    }

    pub(crate) fn column(path: &Path, hdu: &str, column: &str, problem: impl Into<String>) -> Self {
        IoError::Column {
            path: path.to_path_buf(),
            hdu: hdu.to_string(),
            column: column.to_string(),
            problem: problem.into(),
        }
    }

    pub(crate) fn missing_hdu(path: &Path, hdu: &str) -> Self {
        IoError::MissingHdu {
            path: path.to_path_buf(),
            hdu: hdu.to_string(),
        }
    }
}
