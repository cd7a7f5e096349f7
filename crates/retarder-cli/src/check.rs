//! `retarder check`: validate a scenario and print its resolved parameters.

use retarder_core::params::resolve::listing;
use std::path::Path;

/// Loads, validates and prints; exit code 2 on bad input.
pub fn run(file: &Path, sets: &[String]) -> Result<(), u8> {
    let loaded = crate::simulate::load(file, sets)?;
    let rows = listing(&loaded.scenario);
    let w = rows.iter().map(|r| r.0.len()).max().unwrap_or(10);
    let n = loaded.explicit_keys.len();
    outln!(
        "{}: valid ({n} key{} set, the rest are the paper's defaults)",
        file.display(),
        if n == 1 { "" } else { "s" }
    );
    // The route's resolved form comes from a file when one is given, not from a default.
    let from_file = loaded.explicit_keys.contains("route.file");
    for (k, v, unit) in rows {
        let unit = if unit == "-" { String::new() } else { format!(" [{unit}]") };
        let origin = if loaded.explicit_keys.contains(k) {
            ""
        } else if from_file
            && matches!(k, "route.profile" | "route.source" | "route.length_m" | "route.start_elevation_m")
        {
            "   (from route.file)"
        } else {
            "   (default)"
        };
        outln!("  {k:<w$} = {v}{unit}{origin}");
    }
    Ok(())
}
