//! `timeseries.csv`, streamed: rows go to the file as a run produces them, formatted off the
//! simulation's thread.
//!
//! The run's thread only copies each row into a block (2 048 rows). Full blocks go round-robin
//! to formatting threads (started at the first full block; a shorter run is formatted at the
//! end on the caller's thread), which turn them into text; one writer thread takes the texts back in
//! block order and writes them. Blocks and texts are recycled through bounded channels, so
//! memory stays at a few blocks however long the run, and the file is byte for byte the one a
//! single thread would write. Numbers are in their shortest round-trip form (the Żmij
//! algorithm; integral values through `itoa`); a column whose value did not change from the
//! row before reuses its text.

use retarder_core::sim::{OutputError, RowSink};
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::Path;
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;

/// Rows a block holds.
const BLOCK_ROWS: usize = 2048;

/// Streams rows into a CSV file (a [`RowSink`]): a header row of column names, then one line
/// per row. [`CsvSink::finish`] waits for the last line and reports any write error.
pub struct CsvSink {
    file: Option<fs::File>,
    /// The header line, until the writer takes it.
    header: String,
    width: usize,
    block: Vec<f64>,
    /// To each formatting thread: blocks of rows.
    jobs: Vec<SyncSender<Vec<f64>>>,
    next: usize,
    /// Blocks the formatting threads are done with.
    spare: Option<Receiver<Vec<f64>>>,
    threads: Vec<JoinHandle<()>>,
    writer: Option<JoinHandle<io::Result<()>>>,
}

impl CsvSink {
    /// Creates (or truncates) the file; the threads start with the header.
    pub fn create(path: &Path) -> io::Result<Self> {
        Ok(Self {
            file: Some(fs::File::create(path)?),
            header: String::new(),
            width: 0,
            block: Vec::new(),
            jobs: Vec::new(),
            next: 0,
            spare: None,
            threads: Vec::new(),
            writer: None,
        })
    }

    /// Writes what is left and waits for the threads: the file is complete when this returns
    /// `Ok`. A run of less than one block never started them: it is written here.
    pub fn finish(mut self) -> io::Result<()> {
        if let Some(file) = self.file.take() {
            let mut w = BufWriter::with_capacity(1 << 16, file);
            w.write_all(self.header.as_bytes())?;
            let mut text = Vec::new();
            RowText::new(self.width).format_block(&self.block, &mut text);
            w.write_all(&text)?;
            return w.flush();
        }
        if !self.block.is_empty() {
            let block = std::mem::take(&mut self.block);
            if self.send(block).is_err() {
                return self.stop();
            }
        }
        self.stop()
    }

    /// Closes the queues, joins the threads; the writer's result.
    fn stop(&mut self) -> io::Result<()> {
        self.jobs.clear();
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        match self.writer.take() {
            Some(w) => w.join().unwrap_or_else(|_| Err(io::Error::other("the CSV writer thread panicked"))),
            None => Ok(()),
        }
    }

    /// Hands a full block to the next formatting thread.
    fn send(&mut self, block: Vec<f64>) -> Result<(), ()> {
        let k = self.next;
        self.next = (k + 1) % self.jobs.len();
        self.jobs[k].send(block).map_err(|_| ())
    }
}

impl Drop for CsvSink {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

impl RowSink for CsvSink {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        if self.file.is_none() || self.width > 0 {
            return Err(OutputError("a CSV sink takes one run".into()));
        }
        self.width = columns.len();
        self.header = format!("{}\n", columns.join(","));
        self.block = Vec::with_capacity(BLOCK_ROWS * self.width);
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), OutputError> {
        self.block.extend_from_slice(row);
        if self.block.len() >= BLOCK_ROWS * self.width {
            if self.jobs.is_empty() {
                self.start_threads()?;
            }
            let next = self.spare.as_ref().and_then(|s| s.try_recv().ok());
            let mut next = next.unwrap_or_else(|| Vec::with_capacity(BLOCK_ROWS * self.width));
            next.clear();
            let full = std::mem::replace(&mut self.block, next);
            if self.send(full).is_err() {
                // A thread stopped: the writer's error says why.
                let why = self.stop().err().map_or("the CSV writer stopped".to_string(), |e| e.to_string());
                return Err(OutputError(why));
            }
        }
        Ok(())
    }
}

impl CsvSink {
    /// Starts the formatting threads and the writer (at the first full block: a short run
    /// does not pay for threads).
    fn start_threads(&mut self) -> Result<(), OutputError> {
        let file = self.file.take().ok_or_else(|| OutputError("the CSV file is gone".into()))?;
        let header = std::mem::take(&mut self.header);
        let workers = std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, 4);
        let (spare_tx, spare_rx) = mpsc::channel();
        let mut texts = Vec::new();
        for _ in 0..workers {
            let (job_tx, job_rx) = mpsc::sync_channel::<Vec<f64>>(1);
            let (text_tx, text_rx) = mpsc::sync_channel::<Vec<u8>>(1);
            let (back_tx, back_rx) = mpsc::channel::<Vec<u8>>();
            let spare_tx = spare_tx.clone();
            let width = self.width;
            self.threads.push(std::thread::spawn(move || {
                let mut lines = RowText::new(width);
                for block in job_rx {
                    let mut text = back_rx.try_recv().unwrap_or_default();
                    text.clear();
                    lines.format_block(&block, &mut text);
                    let _ = spare_tx.send(block);
                    if text_tx.send(text).is_err() {
                        return; // the writer stopped: an error it reports
                    }
                }
            }));
            self.jobs.push(job_tx);
            texts.push((text_rx, back_tx));
        }
        self.spare = Some(spare_rx);
        self.writer = Some(std::thread::spawn(move || {
            let mut w = BufWriter::with_capacity(1 << 16, file);
            w.write_all(header.as_bytes())?;
            // Texts in block order: block k came from thread k mod n.
            'blocks: loop {
                for (rx, back) in &texts {
                    let Ok(text) = rx.recv() else { break 'blocks };
                    w.write_all(&text)?;
                    let _ = back.send(text);
                }
            }
            w.flush()
        }));
        Ok(())
    }
}

/// Formats rows into lines, reusing the text of a column whose value did not change.
struct RowText {
    num: Numbers,
    /// Per column: the last value's bits and its text.
    memo: Vec<Memo>,
}

/// A number's text, at most 24 bytes (the longest shortest-round-trip `f64`, e.g.
/// `-1.2345678901234568e-300`, and the longest `i64`).
#[derive(Clone, Copy)]
struct Memo {
    bits: u64,
    len: usize,
    text: [u8; 24],
}

impl RowText {
    fn new(width: usize) -> Self {
        Self { num: Numbers::new(), memo: vec![Memo { bits: 0, len: 0, text: [0; 24] }; width] }
    }

    /// Appends the lines of a block of rows to `out`.
    fn format_block(&mut self, block: &[f64], out: &mut Vec<u8>) {
        let width = self.memo.len();
        if width == 0 {
            return;
        }
        // A block starts afresh: the bits of a NaN, never in a row, format every value.
        for m in &mut self.memo {
            m.bits = f64::NAN.to_bits();
        }
        out.reserve(block.len() / width * (25 * width + 1));
        for row in block.chunks_exact(width) {
            // The changed values' texts first, then the line from all texts (reading a text
            // right after writing it would wait on the store buffer).
            for (m, &v) in self.memo.iter_mut().zip(row) {
                if m.bits != v.to_bits() {
                    m.bits = v.to_bits();
                    m.len = self.num.text(v, &mut m.text);
                }
            }
            for m in &self.memo {
                // A fixed-size copy (no call for a variable length), then cut to the text's.
                let at = out.len();
                out.extend_from_slice(&m.text);
                out.truncate(at + m.len);
                out.push(b',');
            }
            if let Some(last) = out.last_mut() {
                *last = b'\n';
            }
        }
    }
}

/// Formatting buffers for [`Numbers::text`].
struct Numbers {
    float: zmij::Buffer,
    int: itoa::Buffer,
}

impl Numbers {
    fn new() -> Self {
        Self { float: zmij::Buffer::new(), int: itoa::Buffer::new() }
    }

    /// Writes `v` into `out` in the shortest form that reads back to the same `f64` and
    /// returns its length: integral values without a fraction (`3`, `0`, `-0`), others as
    /// `0.01`, `1.5e-7`, `2.5e+20` (Żmij, the shortest round-trip digits); infinities as
    /// `inf`/`-inf`; NaN, which marks a value that does not apply (the set speed outside
    /// constant-speed mode; the solver refuses non-finite states), as an empty field.
    fn text(&mut self, v: f64, out: &mut [u8; 24]) -> usize {
        let s: &[u8] = if v.is_nan() {
            b""
        } else if v.is_infinite() {
            if v > 0.0 {
                b"inf"
            } else {
                b"-inf"
            }
        } else if v == 0.0 {
            if v.is_sign_negative() {
                b"-0"
            } else {
                b"0"
            }
        } else if (v as i64) as f64 == v && v.abs() < 1e16 {
            // Exact in i64 and printed with every digit: the same number, cheaper.
            self.int.format(v as i64).as_bytes()
        } else {
            self.float.format_finite(v).as_bytes()
        };
        copy_short(out, s)
    }
}

/// Copies `src` (at most 24 bytes) to the start of `dst` in 8-byte words and returns its
/// length: fixed-size moves instead of a call to `memcpy` for a few bytes.
fn copy_short(dst: &mut [u8; 24], src: &[u8]) -> usize {
    let n = src.len().min(24);
    let mut i = 0;
    while i + 8 <= n {
        dst[i..i + 8].copy_from_slice(&src[i..i + 8]);
        i += 8;
    }
    if i + 4 <= n {
        dst[i..i + 4].copy_from_slice(&src[i..i + 4]);
        i += 4;
    }
    if i + 2 <= n {
        dst[i..i + 2].copy_from_slice(&src[i..i + 2]);
        i += 2;
    }
    if i < n {
        dst[i] = src[i];
    }
    n
}

#[cfg(test)]
mod tests {
    use super::{CsvSink, Numbers};
    use retarder_core::sim::RowSink;

    fn text_of(n: &mut Numbers, v: f64) -> String {
        let mut buf = [0u8; 24];
        let len = n.text(v, &mut buf);
        String::from_utf8(buf[..len].to_vec()).unwrap()
    }

    /// Rows streamed through the sink read back bit for bit and in order, across many blocks
    /// (so across the formatting threads), whether a column's value changed from the row
    /// before (formatted) or not (its text reused).
    #[test]
    fn streamed_rows_read_back_exactly_and_in_order() {
        let dir = std::env::temp_dir().join(format!("retarder-csv-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        // Less than a block (written at the end on this thread), and many blocks (threads).
        for n in [10, 5 * super::BLOCK_ROWS + 17] {
            let rows: Vec<[f64; 4]> = (0..n)
                .map(|i| [i as f64 * 0.1, 0.5, if i % 7 == 0 { -0.0 } else { 1e-7 * i as f64 }, (i / 1000) as f64])
                .collect();
            let mut csv = CsvSink::create(&path).unwrap();
            csv.begin(&["time_s", "a", "b", "c"]).unwrap();
            for r in &rows {
                csv.push(r).unwrap();
            }
            csv.finish().unwrap();
            let text = std::fs::read_to_string(&path).unwrap();
            let mut lines = text.lines();
            assert_eq!(lines.next(), Some("time_s,a,b,c"));
            for (line, r) in lines.zip(&rows) {
                let back: Vec<u64> = line.split(',').map(|x| x.parse::<f64>().unwrap().to_bits()).collect();
                assert_eq!(back, r.map(f64::to_bits).to_vec(), "{line}");
            }
            assert_eq!(text.lines().count(), rows.len() + 1);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A file that cannot be written (a full device) is an error of the run, not a panic.
    #[test]
    fn a_full_device_is_an_error() {
        let Ok(mut csv) = CsvSink::create(std::path::Path::new("/dev/full")) else { return };
        csv.begin(&["time_s"]).unwrap();
        let mut failed = false;
        for i in 0..200_000 {
            if csv.push(&[i as f64 * 1.234567]).is_err() {
                failed = true;
                break;
            }
        }
        assert!(failed || csv.finish().is_err());
    }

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
            (-1.2345678901234568e-300, "-1.2345678901234568e-300"),
            (9.999999999999998e15, "9999999999999998"),
            (1e15, "1000000000000000"),
            (2.5e20, "2.5e+20"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        assert_eq!(text_of(&mut n, f64::NAN), "", "a value that does not apply");
        for (v, text) in cases {
            let s = text_of(&mut n, v);
            assert_eq!(s, text, "{v:e}");
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{s}");
        }
        // A spread of magnitudes and digit counts.
        let mut x: f64 = 1.234_567_890_123_456_7e-300;
        while x < 1e300 {
            for v in [x, -x, x * 3.0 + 0.1, x.round(), -x.round()] {
                let s = text_of(&mut n, v);
                assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
            }
            x *= 7.77;
        }
    }
}
