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
    let mut line: Vec<u8> = Vec::with_capacity(32 * s.columns.len());
    let mut num = Numbers::new();
    for i in 0..s.len() {
        line.clear();
        for (j, &v) in s.row(i).iter().enumerate() {
            if j > 0 {
                line.push(b',');
            }
            num.push(&mut line, v);
        }
        line.push(b'\n');
        w.write_all(&line)?;
    }
    w.flush()
}

/// Formatting buffers for [`Numbers::push`].
struct Numbers {
    float: zmij::Buffer,
    int: itoa::Buffer,
}

impl Numbers {
    fn new() -> Self {
        Self { float: zmij::Buffer::new(), int: itoa::Buffer::new() }
    }

    /// Appends `v` in the shortest form that reads back to the same `f64`: integral values
    /// without a fraction (`3`, `0`, `-0`), others as `0.01`, `1.5e-7`, `2.5e+20` (Żmij, the
    /// shortest round-trip digits); infinities as `inf`/`-inf` (outputs never hold NaN: the
    /// solver refuses non-finite states).
    fn push(&mut self, line: &mut Vec<u8>, v: f64) {
        if v.is_infinite() {
            line.extend_from_slice(if v > 0.0 { b"inf" } else { b"-inf" });
        } else if v == 0.0 {
            line.extend_from_slice(if v.is_sign_negative() { b"-0" } else { b"0" });
        } else if v.fract() == 0.0 && v.abs() < 1e16 {
            // Exact in i64 and printed with every digit: the same number, cheaper.
            line.extend_from_slice(self.int.format(v as i64).as_bytes());
        } else {
            line.extend_from_slice(self.float.format_finite(v).as_bytes());
        }
    }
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

#[cfg(test)]
mod tests {
    use super::Numbers;

    /// Every number reads back to the same bits, in its shortest form.
    #[test]
    fn numbers_round_trip_in_short_form() {
        let mut n = Numbers::new();
        let cases = [
            (0.0, "0"),
            (-0.0, "-0"),
            (3.0, "3"),
            (-42.0, "-42"),
            (0.01, "0.01"),
            (1e-7, "1e-7"),
            (123456.789, "123456.789"),
            (5e-324, "5e-324"),
            (1e15, "1000000000000000"),
            (2.5e20, "2.5e+20"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (v, text) in cases {
            let mut line = Vec::new();
            n.push(&mut line, v);
            let s = String::from_utf8(line).unwrap();
            assert_eq!(s, text, "{v:e}");
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{s}");
        }
        // A spread of magnitudes and digit counts.
        let mut x = 1.234_567_890_123_456_7e-300;
        while x < 1e300 {
            for v in [x, -x, x * 3.0 + 0.1] {
                let mut line = Vec::new();
                n.push(&mut line, v);
                let s = std::str::from_utf8(&line).unwrap();
                assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
            }
            x *= 7.77;
        }
    }
}
