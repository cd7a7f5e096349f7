//! # retarder-studies
//!
//! The project's named studies: each reproduces a figure of the paper (docs/physics.md §9) with
//! this model, writes the time series of every run, a figure and a `summary.json`, and
//! states its finding in numbers. `retarder study --list` shows them.

#![forbid(unsafe_code)]

pub mod brake;
pub mod capability;
pub mod fit;
pub mod linearize;
mod paper_ch2;
mod runner;
pub mod sweep;
pub mod valve;
pub mod wss;

pub use runner::{Study, StudyOutput};

use anyhow::{bail, Result};
use std::path::Path;

/// All studies, in the paper's order.
pub fn all() -> Vec<Study> {
    let mut all = paper_ch2::studies();
    all.extend(valve::studies());
    all.extend(brake::studies());
    all
}

/// Runs the study `name` into `out_dir`.
pub fn run(name: &str, out_dir: &Path) -> Result<StudyOutput> {
    match all().into_iter().find(|s| s.name == name) {
        Some(s) => runner::execute(&s, out_dir),
        None => bail!(
            "no study named '{name}'; `retarder study --list` shows them: {}",
            all().iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
        ),
    }
}
