//! `retarder static`: the brake's static characteristics.

use crate::EXIT_RUN;
use std::path::{Path, PathBuf};

/// Computes, prints and writes the static characteristics of the scenario's brake.
pub fn run(file: Option<&Path>, out: Option<PathBuf>, sets: &[String]) -> Result<(), u8> {
    let (base, inputs) = crate::valve_curve::base_scenario(file, sets)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join("static"));
    crate::check_out(&dir, &inputs)?;
    crate::report(retarder_studies::brake::static_characteristics(&base, &dir).map(|o| (o.report, o.dir)), EXIT_RUN)
}
