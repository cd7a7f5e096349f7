//! `timeseries.arrow`: the time series as an Arrow IPC file (the Feather v2 format), written
//! while the run goes.
//!
//! Every column is a non-null `float64` named as in `timeseries.csv`, with its unit (from the
//! name, as in the report) in the field's metadata under `unit`; the file's metadata holds
//! what the caller gives (the program, its version, the scenario). Rows are gathered column by
//! column into record batches of [`BATCH_ROWS`] rows, each written to the file when full, so
//! the sink holds at most one batch (30 columns: 2.0 MB) whatever the run's duration. The
//! values are the solver's doubles, bit for bit (the CSV's shortest round-trip text parses back
//! to the same numbers). pandas (`read_feather`), pyarrow and polars read it directly.
//!
//! The file is the Arrow columnar format's IPC *file* format (format version V5), laid out by
//! this module; the flatbuffer tables (schema, record batch, footer) are the format's own
//! definitions, serialised by `polars-arrow-format`:
//!
//! ```text
//! "ARROW1" 0 0
//! message(Schema)                                   (no body)
//! message(RecordBatch) body … (one per batch)       body: per column an empty validity
//!                                                   buffer (no nulls) and n little-endian f64
//! 0xFFFFFFFF 0x00000000                             end of stream
//! Footer (schema + the batches' blocks)  i32 footer length  "ARROW1"
//! message = 0xFFFFFFFF, i32 metadata length, flatbuffer Message padded to 8 bytes
//! ```
//! Every buffer starts on an 8-byte boundary and every message's length is a multiple of 8,
//! as the format requires.

use polars_arrow_format::ipc::{
    planus::Builder, Block, Buffer, Endianness, Field, FieldNode, FloatingPoint, Footer, KeyValue, Message,
    MessageHeader, MetadataVersion, Precision, RecordBatch, Schema, Type,
};
use retarder_core::sim::sink::{OutputError, RowSink};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Rows per record batch.
pub const BATCH_ROWS: usize = 8192;

/// The file's first and last bytes.
const MAGIC: &[u8; 6] = b"ARROW1";
/// Marks the start of an encapsulated message.
const CONTINUATION: [u8; 4] = [0xFF; 4];

/// Writes rows into an Arrow IPC file as they come.
pub struct ArrowSink {
    file: Option<File>,
    metadata: Vec<KeyValue>,
    out: Option<Counted>,
    schema: Option<Schema>,
    /// The record batches written so far (for the footer).
    blocks: Vec<Block>,
    /// The batch being gathered: one vector per column.
    columns: Vec<Vec<f64>>,
    builder: Builder,
}

/// A buffered file that counts the bytes written (the messages' offsets).
struct Counted {
    w: BufWriter<File>,
    written: u64,
}

impl Counted {
    fn put(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.w.write_all(bytes)?;
        self.written += bytes.len() as u64;
        Ok(())
    }

    /// Zero bytes up to the next multiple of 8.
    fn pad(&mut self) -> io::Result<()> {
        let n = (8 - self.written % 8) % 8;
        self.put(&[0u8; 8][..n as usize])
    }

    /// One encapsulated message: its flatbuffer then its body; returns its block.
    fn message(&mut self, flatbuffer: &[u8], body: impl FnOnce(&mut Self) -> io::Result<()>) -> io::Result<Block> {
        let offset = self.written as i64;
        let padded = flatbuffer.len().next_multiple_of(8);
        self.put(&CONTINUATION)?;
        self.put(&(padded as i32).to_le_bytes())?;
        self.put(flatbuffer)?;
        self.pad()?;
        let start = self.written;
        body(self)?;
        Ok(Block { offset, meta_data_length: 8 + padded as i32, body_length: (self.written - start) as i64 })
    }
}

fn key_value(k: &str, v: &str) -> KeyValue {
    KeyValue { key: Some(k.to_string()), value: Some(v.to_string()) }
}

impl ArrowSink {
    /// A sink into a new file at `path`, with `metadata` (key, value) in the file's schema.
    pub fn create(path: &Path, metadata: &[(&str, &str)]) -> io::Result<Self> {
        Ok(Self {
            file: Some(File::create(path)?),
            metadata: metadata.iter().map(|(k, v)| key_value(k, v)).collect(),
            out: None,
            schema: None,
            blocks: vec![],
            columns: vec![],
            builder: Builder::new(),
        })
    }

    fn encode(&mut self, header: MessageHeader, body_length: i64) -> &[u8] {
        self.builder.clear();
        let m = Message { version: MetadataVersion::V5, header: Some(header), body_length, custom_metadata: None };
        self.builder.finish(&m, None)
    }

    fn write_batch(&mut self) -> io::Result<()> {
        let rows = self.columns.first().map_or(0, Vec::len);
        if self.out.is_none() || rows == 0 {
            return Ok(());
        }
        let bytes = 8 * rows as i64;
        let batch = RecordBatch {
            length: rows as i64,
            nodes: Some(vec![FieldNode { length: rows as i64, null_count: 0 }; self.columns.len()]),
            buffers: Some(
                (0..self.columns.len() as i64)
                    .flat_map(|i| {
                        [Buffer { offset: i * bytes, length: 0 }, Buffer { offset: i * bytes, length: bytes }]
                    })
                    .collect(),
            ),
            compression: None,
            variadic_buffer_counts: None,
        };
        let body_length = bytes * self.columns.len() as i64;
        let flatbuffer = self.encode(MessageHeader::RecordBatch(Box::new(batch)), body_length).to_vec();
        let columns = &mut self.columns;
        let out = self.out.as_mut().expect("started");
        let block = out.message(&flatbuffer, |o| {
            let mut buf = Vec::with_capacity(8 * rows);
            for c in columns.iter_mut() {
                buf.clear();
                buf.extend(c.drain(..).flat_map(f64::to_le_bytes));
                o.put(&buf)?;
            }
            Ok(())
        })?;
        self.blocks.push(block);
        Ok(())
    }

    /// Writes the last batch and the file's footer. A sink that saw no run writes an empty
    /// file with no columns.
    pub fn finish(mut self) -> io::Result<()> {
        if self.out.is_none() {
            self.start(&[])?;
        }
        self.write_batch()?;
        let footer = Footer {
            version: MetadataVersion::V5,
            schema: self.schema.take().map(Box::new),
            dictionaries: Some(vec![]),
            record_batches: Some(std::mem::take(&mut self.blocks)),
            custom_metadata: None,
        };
        self.builder.clear();
        let bytes = self.builder.finish(&footer, None).to_vec();
        let mut out = self.out.take().expect("started above");
        out.put(&CONTINUATION)?;
        out.put(&0i32.to_le_bytes())?;
        out.put(&bytes)?;
        out.put(&(bytes.len() as i32).to_le_bytes())?;
        out.put(MAGIC)?;
        // Taking the file out of its buffer flushes it (and reports a failed write).
        out.w.into_inner().map_err(|e| e.into_error())?;
        Ok(())
    }

    fn start(&mut self, columns: &[&'static str]) -> io::Result<()> {
        let Some(file) = self.file.take() else {
            return Err(io::Error::other("an Arrow sink takes one run"));
        };
        let fields = columns
            .iter()
            .map(|&name| Field {
                name: Some(name.to_string()),
                nullable: false,
                type_: Some(Type::FloatingPoint(Box::new(FloatingPoint { precision: Precision::Double }))),
                dictionary: None,
                children: Some(vec![]),
                custom_metadata: Some(vec![key_value("unit", crate::html::unit_of(name))]),
            })
            .collect();
        let schema = Schema {
            endianness: Endianness::Little,
            fields: Some(fields),
            custom_metadata: Some(std::mem::take(&mut self.metadata)),
            features: None,
        };
        let flatbuffer = self.encode(MessageHeader::Schema(Box::new(schema.clone())), 0).to_vec();
        let mut out = Counted { w: BufWriter::with_capacity(1 << 16, file), written: 0 };
        out.put(MAGIC)?;
        out.pad()?;
        out.message(&flatbuffer, |_| Ok(()))?;
        self.schema = Some(schema);
        self.out = Some(out);
        self.columns = (0..columns.len()).map(|_| Vec::with_capacity(BATCH_ROWS)).collect();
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
