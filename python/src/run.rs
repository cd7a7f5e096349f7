//! `simulate` and the runs of a sweep: `run_level_into`, the command line's run.

use crate::interrupt::{self, Columns, Watch};
use crate::source::{load_released, scenario_json, Source};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use retarder_core::sim::{run_level_into, SimError};
use std::time::Instant;

/// `retarder.SimulationError(message)`.
pub fn simulation_error(py: Python<'_>, message: String) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let class = py.import("retarder._errors")?.getattr("SimulationError")?;
        Ok(PyErr::from_value(class.call1((message,))?))
    };
    build().unwrap_or_else(|e| e)
}

/// Runs a scenario: a dict with `columns` (names), `arrays` (one float64 array per column,
/// or none with `rows=False`), `summary` (`summary.json`'s text), `scenario`
/// (`scenario.json`'s text), `warnings`, `report` (what `retarder simulate` prints) and
/// `name`.
#[pyfunction]
#[pyo3(signature = (kind, value, sets, rows = true))]
pub fn simulate<'py>(
    py: Python<'py>,
    kind: &str,
    value: &str,
    sets: Vec<String>,
    rows: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let loaded = load_released(py, &Source::new(kind, value)?, &sets)?;
    let sc = &loaded.scenario;
    let (result, names, data, wall) = interrupt::run(py, |stop| {
        let t0 = Instant::now();
        if rows {
            let mut cols = Columns::new(stop);
            let r = run_level_into(sc, &mut |_| {}, &mut cols);
            (r, cols.names, cols.data, t0.elapsed().as_secs_f64())
        } else {
            let r = run_level_into(sc, &mut |_| {}, &mut Watch(stop));
            (r, vec![], vec![], t0.elapsed().as_secs_f64())
        }
    })?;
    let result = result.map_err(|e| simulation_error(py, format!("{}: simulation failed: {e}", sc.name)))?;
    let summary = result.summary_file(wall, loaded.warnings.clone());
    let out = PyDict::new(py);
    out.set_item("name", &sc.name)?;
    out.set_item("level", sc.level.name())?;
    out.set_item("columns", names)?;
    let arrays = PyList::empty(py);
    for col in data {
        arrays.append(PyArray1::from_vec(py, col))?;
    }
    out.set_item("arrays", arrays)?;
    out.set_item("summary", serde_json::to_string(&summary).unwrap_or_default())?;
    out.set_item("scenario", scenario_json(sc))?;
    let mut warnings = loaded.warnings.clone();
    warnings.extend(result.alerts().iter().cloned());
    out.set_item("warnings", warnings)?;
    out.set_item("report", result.report(wall))?;
    Ok(out)
}

/// The figures of one run (`summary_json`, the rows of `retarder sweep`), or why it failed.
fn one(src: &Source, sets: &[String], stop: &std::sync::atomic::AtomicBool) -> (Option<String>, Option<String>) {
    let loaded = match src.load(sets) {
        Ok(l) => l,
        Err(e) => return (None, Some(e.one_line())),
    };
    match run_level_into(&loaded.scenario, &mut |_| {}, &mut Watch(stop)) {
        Ok(r) => (Some(serde_json::to_string(&r.summary_json()).unwrap_or_default()), None),
        Err(SimError::Output(_)) if stop.load(std::sync::atomic::Ordering::Relaxed) => {
            (None, Some("interrupted".into()))
        }
        Err(e) => (None, Some(e.to_string())),
    }
}

/// Runs the scenario once per point (`base` overrides, then the point's) on `threads`
/// threads (0: all cores): per point `(summary_json, None)` or `(None, error)`, in order.
#[pyfunction]
#[pyo3(signature = (kind, value, base, points, threads = 0))]
pub fn summaries(
    py: Python<'_>,
    kind: &str,
    value: &str,
    base: Vec<String>,
    points: Vec<Vec<String>>,
    threads: usize,
) -> PyResult<Vec<(Option<String>, Option<String>)>> {
    use rayon::prelude::*;
    let src = Source::new(kind, value)?;
    let threads = if threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { threads };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start the threads: {e}")))?;
    interrupt::run(py, |stop| {
        pool.install(|| {
            points
                .par_iter()
                .map(|p| {
                    let mut sets = base.clone();
                    sets.extend(p.iter().cloned());
                    one(&src, &sets, stop)
                })
                .collect()
        })
    })
}
