//! What can be wrong with a description, located in it.

use std::path::PathBuf;

/// One mistake, located by an RFC 6901 JSON pointer into the description.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Where (e.g. `/joints/3`).
    pub pointer: String,
    /// What is wrong.
    pub message: String,
}

impl Problem {
    /// A problem at `pointer`.
    pub fn new(pointer: impl Into<String>, message: impl Into<String>) -> Problem {
        Problem {
            pointer: pointer.into(),
            message: message.into(),
        }
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "at {}: {}", self.pointer, self.message)
    }
}

/// Why a description could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be read.
    #[error("robot description {0}: {1}")]
    Io(PathBuf, std::io::Error),
    /// It is not a description's JSON.
    #[error("robot description {path} line {line}, column {column}: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// serde's message.
        message: String,
    },
    /// It parses but says something impossible.
    #[error("robot description {}:\n{}", .0.display(), listed(.1))]
    Invalid(PathBuf, Vec<Problem>),
    /// No description has that name.
    #[error("no robot `{0}`; the shipped robots are {1} (or give a description file's path)")]
    Unknown(String, String),
}

/// Problems one to a line, indented.
pub fn listed(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| format!("  {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}
