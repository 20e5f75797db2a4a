//! Rust errors and panics → Python exceptions. Nothing reachable from Python may abort the
//! interpreter: every computation runs under [`guarded`], which turns a panic into a
//! `RuntimeError` instead of letting it unwind into the interpreter.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use wlmap_io::IoError;
use wlmap_study::StudyError;

/// A library error: bad parameters, data or shapes are `ValueError`s (the message names the
/// key or position and the value); a numerical failure is a `RuntimeError`.
pub fn core_error(e: wlmap_core::Error) -> PyErr {
    match e {
        wlmap_core::Error::Numerical(_) => PyRuntimeError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// A file error: a missing file or directory is `FileNotFoundError`, any other failure to open,
/// read or write a file, or a file that is not in the expected format, an `OSError`; values
/// that fail validation are `ValueError`s. Messages name the file.
pub fn io_error(e: IoError) -> PyErr {
    let text = e.to_string();
    match &e {
        IoError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(text)
        }
        IoError::NoDirectory { .. } => PyFileNotFoundError::new_err(text),
        IoError::Io { .. }
        | IoError::Fits { .. }
        | IoError::MissingHdu { .. }
        | IoError::Keyword { .. }
        | IoError::Column { .. }
        | IoError::Npy { .. }
        | IoError::UnsupportedFormat { .. } => PyOSError::new_err(text),
        IoError::Shape { .. }
        | IoError::InvalidData { .. }
        | IoError::Validation { .. }
        | IoError::InvalidCard { .. } => PyValueError::new_err(text),
    }
}

/// A study error: configuration and method errors are `ValueError`s, file and results errors
/// `OSError`s.
pub fn study_error(e: StudyError) -> PyErr {
    match e {
        StudyError::Io { .. } | StudyError::Results { .. } => PyOSError::new_err(e.to_string()),
        StudyError::Core(c) => core_error(c),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Runs `f`, turning a panic into a `RuntimeError` that says it is a bug in wlmap.
pub fn guarded<T>(f: impl FnOnce() -> Result<T, PyErr>) -> Result<T, PyErr> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in wlmap (please report it): {what}"
            )))
        }
    }
}
