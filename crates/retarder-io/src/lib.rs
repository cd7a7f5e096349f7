//! # retarder-io
//!
//! The boundary between files and the physics: scenario files (TOML) are parsed, overridden
//! from the command line (`--set key=value`) and validated once into a checked
//! [`retarder_core::scenario::Scenario`]; route files (CSV, GPX) become routes; results are
//! written as CSV and JSON. Every error names the key path and, where there is one, the file,
//! line and column.

#![forbid(unsafe_code)]

pub mod arrow;
pub mod csv;
pub mod error;
pub mod html;
pub mod matlab;
pub mod output;
pub mod overrides;
pub mod routefile;
pub mod spans;
pub mod text;
pub mod validate;
pub mod write;

pub use error::{ConfigError, ScenarioError};
pub use validate::{load_scenario, load_scenario_str, load_scenario_text, read_scenario_text, Loaded};
