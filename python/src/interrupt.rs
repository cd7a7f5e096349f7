//! Runs with the GIL released that a Ctrl-C in Python stops cleanly.
//!
//! The work runs on a worker thread; the calling thread (holding no GIL) waits for it and,
//! every 50 ms, asks Python whether a signal arrived (`PyErr_CheckSignals`, which only the
//! main thread acts on). A `KeyboardInterrupt` raises the stop flag: the run's row sink
//! refuses its next row ([`Watch`], [`Columns`]), the run ends, and the exception is raised in
//! Python with nothing half-returned.

use pyo3::prelude::*;
use retarder_core::sim::{OutputError, RowSink};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

/// How often the waiting thread checks for signals.
const POLL: Duration = Duration::from_millis(50);

/// Runs `work(stop)` on a worker thread with the GIL released; the signal's exception if one
/// arrived meanwhile (the work's result is then dropped).
pub fn run<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let out = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel();
            let flag = &stop;
            s.spawn(move || {
                let _ = tx.send(work(flag));
            });
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(v) => return Some(v),
                    Err(RecvTimeoutError::Timeout) => {
                        if signal.is_none() {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                signal = Some(e);
                                stop.store(true, Ordering::Relaxed);
                            }
                        }
                    }
                    // The worker panicked: the scope re-raises its panic.
                    Err(RecvTimeoutError::Disconnected) => return None,
                }
            }
        })
    });
    match (signal, out) {
        (Some(e), _) => Err(e),
        (None, Some(v)) => Ok(v),
        (None, None) => Err(pyo3::exceptions::PyRuntimeError::new_err("the run's thread ended without a result")),
    }
}

fn stopped(stop: &AtomicBool) -> Result<(), OutputError> {
    if stop.load(Ordering::Relaxed) {
        Err(OutputError("interrupted".into()))
    } else {
        Ok(())
    }
}

/// Keeps no rows; refuses the next one once stopped.
pub struct Watch<'a>(pub &'a AtomicBool);

impl RowSink for Watch<'_> {
    fn begin(&mut self, _columns: &[&'static str]) -> Result<(), OutputError> {
        stopped(self.0)
    }

    fn push(&mut self, _row: &[f64]) -> Result<(), OutputError> {
        stopped(self.0)
    }
}

/// Keeps every row, one vector per column (numpy takes each vector over without a copy);
/// refuses the next row once stopped.
pub struct Columns<'a> {
    /// Column names (units in the names).
    pub names: Vec<&'static str>,
    /// The values, `data[column][row]`.
    pub data: Vec<Vec<f64>>,
    stop: &'a AtomicBool,
}

impl<'a> Columns<'a> {
    /// Empty columns watching `stop`.
    pub fn new(stop: &'a AtomicBool) -> Self {
        Self { names: vec![], data: vec![], stop }
    }
}

impl RowSink for Columns<'_> {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        self.names = columns.to_vec();
        self.data = vec![Vec::new(); columns.len()];
        stopped(self.stop)
    }

    fn push(&mut self, row: &[f64]) -> Result<(), OutputError> {
        stopped(self.stop)?;
        for (col, &v) in self.data.iter_mut().zip(row) {
            col.push(v);
        }
        Ok(())
    }
}
