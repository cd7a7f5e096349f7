//! Scenario errors: each one a line naming the file, line:column and key path.

use std::fmt;
use thiserror::Error;

/// Where a value came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// The scenario file, at this line and column (1-based), if known.
    File {
        /// The file.
        path: String,
        /// Line and column of the value.
        line_col: Option<(usize, usize)>,
    },
    /// A `--set key=value` override.
    Override(String),
    /// A built-in scenario (studies).
    Builtin,
}

/// One problem with one key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError {
    /// Where the offending value came from.
    pub origin: Origin,
    /// The key path, e.g. `control.filling` or `route.segments[2].grade_percent`.
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.origin {
            Origin::File { path, line_col: Some((l, c)) } => {
                write!(f, "{path}:{l}:{c}: {}: {}", self.key, self.message)
            }
            Origin::File { path, line_col: None } => write!(f, "{path}: {}: {}", self.key, self.message),
            Origin::Override(s) => write!(f, "--set {s}: {}: {}", self.key, self.message),
            Origin::Builtin => write!(f, "{}: {}", self.key, self.message),
        }
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error("{path}:{line}:{col}: not UTF-8 text (invalid byte at byte offset {offset})")]
    NotUtf8 {
        /// The file.
        path: String,
        /// 0-based byte offset of the first invalid byte.
        offset: usize,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
    },
    /// TOML syntax error.
    #[error("{path}:{line}:{col}: TOML syntax error: {message}")]
    Syntax {
        /// The file.
        path: String,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        col: usize,
        /// The parser's message.
        message: String,
    },
    /// A `--set` argument is malformed.
    #[error("--set {arg}: {message}")]
    Override {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        message: String,
    },
    /// One or more keys are invalid.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<ConfigError>),
}

impl ScenarioError {
    /// The error on one line, its problems joined by "; " (a sweep's table cell, a log line).
    pub fn one_line(&self) -> String {
        self.to_string().lines().collect::<Vec<_>>().join("; ")
    }
}
