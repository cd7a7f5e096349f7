//! `timeseries.arrow`: the time series as an Arrow IPC file (the Feather v2 format), written
//! while the run goes.
//!
//! Every column is a non-null `float64` named as in `timeseries.csv`, with its unit (from the
//! name, as in the report) in the field's metadata under `unit`; the file's metadata holds
//! what the caller gives (the program, its version, the scenario). Rows are gathered column by
//! column into record batches of [`BATCH_ROWS`] rows, each written to the file when full, so
//! the sink holds at most one batch (29 columns: 1.9 MB) whatever the run's duration. The
//! values are the solver's doubles, bit for bit (the CSV's shortest round-trip text parses back
//! to the same numbers). pandas (`read_feather`), pyarrow and polars read it directly.

use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_ipc::writer::FileWriter;
use arrow_schema::{ArrowError, DataType, Field, Schema};
use retarder_core::sim::sink::{OutputError, RowSink};
use std::collections::HashMap;
use std::fs::File;
use std::io::{self, BufWriter};
use std::path::Path;
use std::sync::Arc;

/// Rows per record batch.
pub const BATCH_ROWS: usize = 8192;

/// Writes rows into an Arrow IPC file as they come.
pub struct ArrowSink {
    file: Option<File>,
    metadata: HashMap<String, String>,
    writer: Option<FileWriter<BufWriter<File>>>,
    /// The batch being gathered: one vector per column.
    columns: Vec<Vec<f64>>,
}

fn arrow_error(e: ArrowError) -> io::Error {
    io::Error::other(e.to_string())
}

impl ArrowSink {
    /// A sink into a new file at `path`, with `metadata` (key, value) in the file's schema.
    pub fn create(path: &Path, metadata: &[(&str, &str)]) -> io::Result<Self> {
        Ok(Self {
            file: Some(File::create(path)?),
            metadata: metadata.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
            writer: None,
            columns: vec![],
        })
    }

    fn write_batch(&mut self) -> io::Result<()> {
        let Some(writer) = self.writer.as_mut() else {
            return Ok(());
        };
        if self.columns.first().is_none_or(Vec::is_empty) {
            return Ok(());
        }
        let arrays: Vec<ArrayRef> = self
            .columns
            .iter_mut()
            .map(|c| Arc::new(Float64Array::from(std::mem::replace(c, Vec::with_capacity(BATCH_ROWS)))) as ArrayRef)
            .collect();
        let batch = RecordBatch::try_new(writer.schema().clone(), arrays).map_err(arrow_error)?;
        writer.write(&batch).map_err(arrow_error)
    }

    /// Writes the last batch and the file's footer. A sink that saw no run writes an empty
    /// file with no columns.
    pub fn finish(mut self) -> io::Result<()> {
        if self.writer.is_none() {
            self.start(&[])?;
        }
        self.write_batch()?;
        let mut writer = self.writer.take().expect("started above");
        writer.finish().map_err(arrow_error)?;
        // Taking the file out of its buffer flushes it (and reports a failed write).
        writer.into_inner().map_err(arrow_error)?.into_inner().map_err(|e| e.into_error())?;
        Ok(())
    }

    fn start(&mut self, columns: &[&'static str]) -> io::Result<()> {
        let Some(file) = self.file.take() else {
            return Err(io::Error::other("an Arrow sink takes one run"));
        };
        let fields: Vec<Field> = columns
            .iter()
            .map(|&name| {
                let unit = crate::html::unit_of(name);
                Field::new(name, DataType::Float64, false)
                    .with_metadata(HashMap::from([("unit".to_string(), unit.to_string())]))
            })
            .collect();
        let schema = Arc::new(Schema::new_with_metadata(fields, std::mem::take(&mut self.metadata)));
        let writer = FileWriter::try_new(BufWriter::with_capacity(1 << 16, file), &schema).map_err(arrow_error)?;
        self.columns = (0..columns.len()).map(|_| Vec::with_capacity(BATCH_ROWS)).collect();
        self.writer = Some(writer);
        Ok(())
    }
}

impl RowSink for ArrowSink {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        Ok(self.start(columns)?)
    }

    fn push(&mut self, row: &[f64]) -> Result<(), OutputError> {
        for (column, &v) in self.columns.iter_mut().zip(row) {
            column.push(v);
        }
        if self.columns.first().is_some_and(|c| c.len() >= BATCH_ROWS) {
            self.write_batch()?;
        }
        Ok(())
    }
}
