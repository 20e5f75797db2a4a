//! Errors of the plotting layer. Every error that a drawing function returns names the file
//! it was asked to write, so a report that draws a dozen figures says which one failed.

use std::path::PathBuf;

/// An option that is out of its valid range, found by an options struct's `validate()`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid option `{name}`: {reason}")]
pub struct InvalidOption {
    /// The option's field name, e.g. `"size.width"` or `"y_range"`.
    pub name: &'static str,
    /// What is wrong and what the valid range is.
    pub reason: String,
}

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// An option is out of range (see the options struct's `validate()`).
    #[error("{}: {source}", path.display())]
    Option {
        /// The figure that was to be written.
        path: PathBuf,
        /// The offending option.
        #[source]
        source: InvalidOption,
    },
    /// The data are structurally inconsistent (e.g. `x` and `y` of different lengths, bin edges
    /// that do not increase). Non-finite values are not an error: they are skipped.
    #[error("{}: invalid data: {reason}", path.display())]
    Data {
        /// The figure that was to be written.
        path: PathBuf,
        /// What is inconsistent, naming the series or panel.
        reason: String,
    },
    /// The drawing backend failed (e.g. the figure is too small for its panels).
    #[error("{}: drawing failed: {reason}", path.display())]
    Draw {
        /// The figure that was to be written.
        path: PathBuf,
        /// The backend's message.
        reason: String,
    },
    /// Encoding the PNG failed.
    #[error("{}: PNG encoding failed: {reason}", path.display())]
    Encode {
        /// The figure that was to be written.
        path: PathBuf,
        /// The encoder's message.
        reason: String,
    },
    /// Creating the directory, the temporary file, or renaming it onto the destination failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The figure that was to be written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The embedded font could not be registered with the text renderer.
    #[error("{}: the embedded DejaVu Sans font could not be registered", path.display())]
    Font {
        /// The figure that was to be written.
        path: PathBuf,
    },
}

/// A failure inside the drawing code, before the file name is attached.
#[derive(Debug)]
pub(crate) enum Failure {
    Option(InvalidOption),
    Data(String),
    Draw(String),
}

impl Failure {
    pub(crate) fn at(self, path: &std::path::Path) -> PlotError {
        let path = path.to_path_buf();
        match self {
            Failure::Option(source) => PlotError::Option { path, source },
            Failure::Data(reason) => PlotError::Data { path, reason },
            Failure::Draw(reason) => PlotError::Draw { path, reason },
        }
    }
}

impl From<InvalidOption> for Failure {
    fn from(e: InvalidOption) -> Self {
        Failure::Option(e)
    }
}

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for Failure
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        Failure::Draw(e.to_string())
    }
}
