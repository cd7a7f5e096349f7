//! `retarder linearize`: linear models, the paper's eight, Bode and margins, tuning.

use crate::{EXIT_INPUT, EXIT_RUN};
use std::path::{Path, PathBuf};

/// Parses `key=value` pairs of `--at`.
fn parse_at(at: &[String]) -> Result<Vec<(String, f64)>, u8> {
    at.iter()
        .map(|a| {
            let (k, v) = a.split_once('=').ok_or_else(|| {
                eprintln!("error: --at {a}: expected key=value, e.g. --at speed_km_h=50");
                EXIT_INPUT
            })?;
            let x: f64 = v.trim().parse().ok().filter(|x: &f64| x.is_finite()).ok_or_else(|| {
                eprintln!("error: --at {a}: '{v}' is not a finite number");
                EXIT_INPUT
            })?;
            Ok((k.trim().to_string(), x))
        })
        .collect()
}

/// Runs the command.
pub fn run(
    file: Option<&Path>,
    paper_set: bool,
    at: &[String],
    sets: &[String],
    tau_c: f64,
    tolerance: f64,
    out: Option<PathBuf>,
) -> Result<(), u8> {
    let valid = tau_c > 0.0 && tau_c.is_finite() && tolerance > 0.0 && tolerance < 1.0;
    if !valid {
        eprintln!("error: --tau-c must be > 0 s and --tolerance in (0, 1)");
        return Err(EXIT_INPUT);
    }
    if paper_set && (!at.is_empty() || file.is_some() || !sets.is_empty()) {
        eprintln!("error: --paper-set computes the paper's eight models at their own operating points; it takes no scenario, --at or --set");
        return Err(EXIT_INPUT);
    }
    if paper_set {
        let dir = out.unwrap_or_else(|| PathBuf::from("out").join("linearize-paper-set"));
        crate::check_out(&dir, &[])?;
        return crate::report(
            retarder_studies::linearize::paper_set_to(&dir, tolerance).map(|o| (o.table, o.dir)),
            EXIT_RUN,
        );
    }
    let (base, inputs) = crate::valve_curve::base_scenario(file, sets)?;
    let at = parse_at(at)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("linearize-{}", base.name)));
    crate::check_out(&dir, &inputs)?;
    crate::report(
        retarder_studies::linearize::linearize_at(&base, &at, tau_c, &dir).map(|o| (o.report, o.dir)),
        EXIT_INPUT,
    )
}
