//! Writing result files: time series as CSV, figures of merit and scenarios as JSON. The
//! folder they go into is a [`crate::output::Staging`] folder, put in place whole.

use retarder_core::sim::TimeSeries;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Writes a time series as CSV (header row of column names, one row per output time).
pub fn write_csv(path: &Path, s: &TimeSeries) -> io::Result<()> {
    let mut w = BufWriter::with_capacity(1 << 16, fs::File::create(path)?);
    writeln!(w, "{}", s.columns.join(","))?;
    let mut line = String::with_capacity(32 * s.columns.len());
    for i in 0..s.len() {
        line.clear();
        for (j, v) in s.row(i).iter().enumerate() {
            if j > 0 {
                line.push(',');
            }
            use std::fmt::Write as _;
            // Shortest representation that round-trips; outputs never hold NaN (the solver
            // refuses non-finite states), infinities are written as such.
            let _ = write!(line, "{v}");
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    w.flush()
}

/// Writes a JSON value, pretty-printed.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> io::Result<()> {
    let mut w = BufWriter::new(fs::File::create(path)?);
    serde_json::to_writer_pretty(&mut w, value).map_err(io::Error::other)?;
    writeln!(w)?;
    w.flush()
}

/// Writes a scenario's resolved parameters as a scenario file in JSON (the schema of the TOML
/// scenarios): `retarder simulate` of it reproduces the run.
pub fn write_scenario(path: &Path, sc: &retarder_core::scenario::Scenario) -> io::Result<()> {
    write_json(path, &retarder_core::params::to_value(sc))
}
