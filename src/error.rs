//! One error type for the whole pipeline. Every variant is bad input or an I/O failure the
//! caller can report: the command line prints it as one `error: …` line and exits with 1.

use std::fmt;

/// What went wrong, with a message for a person.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A file could not be read or written.
    Io(String),
    /// The SVG document is malformed or not SVG.
    Svg(String),
    /// A number is NaN, infinite, or out of the range the pipeline accepts.
    InvalidNumber(String),
    /// The requested canvas is empty or larger than [`crate::MAX_CANVAS_PIXELS`].
    Canvas(String),
    /// An unknown or malformed `--method`.
    Method(String),
    /// The input asks for more memory than the budget allows (see [`crate::budget`]); the
    /// message names the budget, the request and the `--max-memory` option.
    Budget(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io(m) => write!(f, "{m}"),
            Error::Svg(m) => write!(f, "invalid SVG: {m}"),
            Error::InvalidNumber(m) => write!(f, "invalid number: {m}"),
            Error::Canvas(m) => write!(f, "canvas: {m}"),
            Error::Method(m) => write!(f, "method: {m}"),
            Error::Budget(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for Error {}

/// Result with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
