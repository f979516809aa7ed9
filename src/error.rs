//! One error type for the library, so that the CLI can print one clear line and the
//! FMI adapter can log one clear message for any failure.

use std::fmt;

/// Every failure the library reports: bad aircraft files, bad geometry, bad inputs,
/// a diverging solution. The message is meant for a user and names the cause.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The aircraft or airfoil file could not be read or parsed (message names the
    /// file, the key and the line).
    Input(String),
    /// The geometry is degenerate or inconsistent.
    Geometry(String),
    /// An input value is out of range or not finite.
    Value(String),
    /// The solution diverged or produced non-finite numbers.
    Solver(String),
    /// Anything else (I/O, serialisation).
    Other(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Input(m) => write!(f, "input error: {m}"),
            Error::Geometry(m) => write!(f, "geometry error: {m}"),
            Error::Value(m) => write!(f, "invalid value: {m}"),
            Error::Solver(m) => write!(f, "solver error: {m}"),
            Error::Other(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for Error {}

/// Result with the library's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
