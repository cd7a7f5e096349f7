//! Writing result files: time series as CSV, figures of merit and scenarios as JSON. The
//! folder they go into is a [`crate::output::Staging`] folder, put in place whole.

pub use crate::csv::CsvSink;
use retarder_core::sim::{RowSink, TimeSeries};
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Writes a time series as CSV (header row of column names, one row per output time).
pub fn write_csv(path: &Path, s: &TimeSeries) -> io::Result<()> {
    let mut csv = CsvSink::create(path)?;
    csv.begin(&s.columns).map_err(io::Error::other)?;
    for i in 0..s.len() {
        csv.push(s.row(i)).map_err(io::Error::other)?;
    }
    csv.finish()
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
