//! The error type shared by the library crates.

/// Errors returned by wlmap library code. Every variant names what was wrong and why, so that
/// the application edge can print it as a one-line message.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter (of a method, detector, survey, …) is out of its valid range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as the user writes it.
        name: String,
        /// The offending value, formatted.
        value: String,
        /// Why it is invalid (the valid range).
        reason: String,
    },
    /// Input data are unusable (NaN shear, empty bins, …).
    #[error("invalid data: {0}")]
    InvalidData(String),
    /// Arrays whose shapes do not agree.
    #[error("shape mismatch: {0}")]
    Shape(String),
    /// A numerical procedure failed (no bracket, no convergence).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn param(name: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        Error::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

/// `Result` with the wlmap [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
