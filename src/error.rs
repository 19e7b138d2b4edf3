//! The crate's error type. Every message a user sees names the file (and the line and column where
//! there is one) and says what was expected.

use std::path::PathBuf;

/// Errors from reading, estimating and validating.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A malformed file: `path:line:column: message` (line and column 1-based; 0 = not applicable).
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse { path: PathBuf, line: usize, column: usize, message: String },
    /// A file-level problem (missing, unreadable, unsupported): `path: message`.
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    /// The data cannot support the requested analysis.
    #[error("cannot estimate: {0}")]
    CannotEstimate(String),
    /// A parameter out of range.
    #[error(transparent)]
    Param(#[from] crate::params::ParamError),
    /// Anything else, already worded for the user.
    #[error("{0}")]
    Other(String),
}

impl Error {
    /// A parse error at a 1-based line and column.
    pub fn parse(path: impl Into<PathBuf>, line: usize, column: usize, message: impl Into<String>) -> Self {
        Error::Parse { path: path.into(), line, column, message: message.into() }
    }
    /// A file-level error.
    pub fn file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::File { path: path.into(), message: message.into() }
    }
}

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
