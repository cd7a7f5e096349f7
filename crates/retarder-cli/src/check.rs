//! `retarder check`: validate a scenario and print its resolved parameters.

use retarder_io::params;
use std::path::Path;

/// Loads, validates and prints; exit code 2 on bad input.
pub fn run(file: &Path, sets: &[String]) -> Result<(), u8> {
    let loaded = crate::simulate::load(file, sets)?;
    let rows = params::resolved(&loaded.scenario, &loaded.explicit_keys);
    let w = rows.iter().map(|r| r.0.len()).max().unwrap_or(10);
    println!("{}: valid ({} keys set, the rest are the paper's defaults)", file.display(), loaded.explicit_keys.len());
    for (k, v, unit, set) in rows {
        let unit = if unit == "-" { String::new() } else { format!(" [{unit}]") };
        println!("  {k:<w$} = {v}{unit}{}", if set { "" } else { "   (default)" });
    }
    Ok(())
}
