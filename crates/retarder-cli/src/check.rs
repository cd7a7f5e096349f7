//! `retarder check`: validate a scenario and print its resolved parameters.

use retarder_core::params::resolve::listing;
use std::path::Path;

/// Loads, validates and prints; exit code 2 on bad input.
pub fn run(file: &Path, sets: &[String]) -> Result<(), u8> {
    let loaded = crate::simulate::load(file, sets)?;
    let rows = listing(&loaded.scenario);
    let w = rows.iter().map(|r| r.0.len()).max().unwrap_or(10);
    let n = loaded.explicit_keys.len();
    println!(
        "{}: valid ({n} key{} set, the rest are the paper's defaults)",
        file.display(),
        if n == 1 { "" } else { "s" }
    );
    for (k, v, unit) in rows {
        let unit = if unit == "-" { String::new() } else { format!(" [{unit}]") };
        let set = loaded.explicit_keys.contains(k);
        println!("  {k:<w$} = {v}{unit}{}", if set { "" } else { "   (default)" });
    }
    Ok(())
}
