//! `retarder static`: the brake's static characteristics.

use crate::EXIT_RUN;
use std::path::{Path, PathBuf};

/// Computes, prints and writes the static characteristics of the scenario's brake.
pub fn run(file: Option<&Path>, out: Option<PathBuf>, sets: &[String]) -> Result<(), u8> {
    let base = crate::valve_curve::base_scenario(file, sets)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join("static"));
    match retarder_studies::brake::static_characteristics(&base, &dir) {
        Ok(o) => {
            print!("{}", o.report);
            println!("wrote {}", o.dir.display());
            Ok(())
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            Err(EXIT_RUN)
        }
    }
}
