//! `retarder._native`: the simulator's library behind the Python package `retarder`.
//!
//! Nothing here is a second implementation: scenarios are loaded and checked by
//! `retarder-io` (the command line's loader, the same errors), runs are `retarder-core`'s
//! `run_level_into`, tools are `retarder-studies`' functions. This module only moves values
//! across the boundary: rows into one `Vec<f64>` per column (handed to numpy without a copy),
//! summaries and scenarios as JSON text (parsed by Python's `json`: every float exact), errors
//! into `retarder.ScenarioError`. Every run releases the GIL, on a worker thread, while the
//! calling thread watches for Ctrl-C ([`interrupt`]). The Python layer (`retarder/__init__.py`)
//! turns these into result objects.

#![forbid(unsafe_code)]

mod interrupt;
mod run;
mod source;
mod tools;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(source::load, m)?)?;
    m.add_function(wrap_pyfunction!(source::parameters, m)?)?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run::summaries, m)?)?;
    m.add_function(wrap_pyfunction!(tools::run_tool, m)?)?;
    m.add_function(wrap_pyfunction!(tools::sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(tools::studies, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
