//! railstab: lateral stability of railway vehicles from declarative models.
//!
//! The equations of motion are derived at build time from `models/` by
//! `modelgen` (see ARCHITECTURE.md); this crate evaluates the generated
//! matrices and analyses them: eigenvalues and modes, crossings of the
//! imaginary axis over a speed range, and the report's cases side by side.

pub mod cli;
pub mod command;
pub mod contact;
pub mod cycles;
pub mod matrices;
pub mod model;
pub mod nonlinear;
pub mod numeric;
pub mod output;
pub mod report;
pub mod response;
pub mod simulate;
pub mod speed;
pub mod study;

use std::fmt;

/// A user-facing error: one line that names the offending value.
#[derive(Clone, Debug, PartialEq)]
pub struct Error(pub String);

impl Error {
    pub fn new(msg: impl Into<String>) -> Error {
        Error(msg.into())
    }
    /// The same error, said of `place` (e.g. the point of a sweep where it arose).
    pub fn at(self, place: impl fmt::Display) -> Error {
        Error(format!("{place}: {}", self.0))
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}
