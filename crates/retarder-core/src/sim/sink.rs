//! Where a run's output rows go, as the driver produces them.
//!
//! The driver of every level ([`super::hybrid`]) hands each row to a [`RowSink`] the moment it
//! is computed and keeps none itself. A [`TimeSeries`] keeps every row (the library's
//! [`super::run_level`]); the command line streams rows into its CSV file and keeps only a
//! bounded [`super::envelope::Envelope`] for the figures, so the memory of a run does not grow
//! with its duration. The figures of merit are accumulated on the way ([`Tee`]).

use super::series::TimeSeries;

/// A sink could not take a row (a full disk, a closed pipe): what it said.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct OutputError(pub String);

impl From<std::io::Error> for OutputError {
    fn from(e: std::io::Error) -> Self {
        OutputError(e.to_string())
    }
}

/// Takes output rows as they are produced.
pub trait RowSink {
    /// Called once, before the first row, with the column names (units in the names).
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError>;
    /// One row, as many values as columns, in time order.
    fn push(&mut self, row: &[f64]) -> Result<(), OutputError>;
}

/// Keeps every row.
impl RowSink for TimeSeries {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        self.columns = columns.to_vec();
        self.data.clear();
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), OutputError> {
        self.data.extend_from_slice(row);
        Ok(())
    }
}

/// Keeps nothing (a run for its figures of merit only).
#[derive(Debug, Clone, Copy, Default)]
pub struct Discard;

impl RowSink for Discard {
    fn begin(&mut self, _columns: &[&'static str]) -> Result<(), OutputError> {
        Ok(())
    }

    fn push(&mut self, _row: &[f64]) -> Result<(), OutputError> {
        Ok(())
    }
}

/// Hands every row to two sinks: first `a`, then `b`.
pub struct Tee<'a, A: RowSink + ?Sized, B: RowSink + ?Sized> {
    /// The first sink (a level's accumulator of figures).
    pub a: &'a mut A,
    /// The second sink (the caller's).
    pub b: &'a mut B,
}

impl<A: RowSink + ?Sized, B: RowSink + ?Sized> RowSink for Tee<'_, A, B> {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        self.a.begin(columns)?;
        self.b.begin(columns)
    }

    fn push(&mut self, row: &[f64]) -> Result<(), OutputError> {
        self.a.push(row)?;
        self.b.push(row)
    }
}

/// The index of a column that a level always writes.
///
/// # Panics
/// If `name` is not among `columns`: a level's accumulator asks only for its own level's
/// columns, so this is a programming error, not an input error.
pub fn column_index(columns: &[&'static str], name: &str) -> usize {
    columns.iter().position(|c| *c == name).unwrap_or_else(|| panic!("no output column {name}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tee_gives_both_sinks_every_row_in_order() {
        let (mut a, mut b) = (TimeSeries::default(), TimeSeries::default());
        let mut tee = Tee { a: &mut a, b: &mut b };
        tee.begin(&["time_s", "x_m"]).unwrap();
        for i in 0..5 {
            tee.push(&[i as f64, 2.0 * i as f64]).unwrap();
        }
        assert_eq!(a, b);
        assert_eq!(a.len(), 5);
        assert_eq!(a.row(3), &[3.0, 6.0]);
    }
}
