//! `retarder valve-curve`: the valve's static characteristic and port areas.

use crate::EXIT_RUN;
use retarder_core::scenario::Scenario;
use std::path::{Path, PathBuf};

/// The scenario of a tool command: the file with `--set`, or the paper's defaults with `--set`;
/// with the files it was read from.
pub fn base_scenario(file: Option<&Path>, sets: &[String]) -> Result<(Scenario, Vec<PathBuf>), u8> {
    Ok(match file {
        Some(f) => {
            let l = crate::simulate::load(f, sets)?;
            (l.scenario, l.input_files)
        }
        None if sets.is_empty() => (Scenario::default(), vec![]),
        None => (crate::simulate::load_defaults(sets)?.scenario, vec![]),
    })
}

/// Runs the static curve for the scenario's valve (or the paper's) and prints the table.
pub fn run(file: Option<&Path>, out: Option<PathBuf>, sets: &[String]) -> Result<(), u8> {
    let (base, inputs) = base_scenario(file, sets)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join("valve-curve"));
    crate::check_out(&dir, &inputs)?;
    match retarder_studies::valve::valve_curve(&base, &dir) {
        Ok(c) => {
            out!("{}", c.table);
            for (name, m) in &c.metrics {
                outln!(
                    "{name}: gain {:.4} bar/A, offset {:.4} bar, linearity {:.2} % of span, hysteresis {}",
                    m.static_gain / 1e5,
                    m.offset / 1e5,
                    m.linearity_percent,
                    m.hysteresis_percent.map_or("—".into(), |h| format!("{h:.2} % of span"))
                );
            }
            outln!("wrote {}", c.dir.display());
            Ok(())
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            Err(EXIT_RUN)
        }
    }
}
