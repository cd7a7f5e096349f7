//! The command line's tools (static characteristics, linearisation, the retarding chart, the
//! valve curve, the paper's studies) into a result folder, and a sweep's plan.

use crate::interrupt;
use crate::source::{load_released, Source};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use retarder_core::scenario::Scenario;
use retarder_studies::sweep::plan::{parse_vary, Plan};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The scenario of a tool: the source with overrides, or the paper's defaults as they are.
fn base(py: Python<'_>, src: &Source, sets: &[String]) -> PyResult<(Scenario, Vec<PathBuf>)> {
    if matches!(src, Source::Defaults) && sets.is_empty() {
        return Ok((Scenario::default(), vec![]));
    }
    let l = load_released(py, src, sets)?;
    Ok((l.scenario, l.input_files))
}

fn number(options: &Value, key: &str, default: f64) -> PyResult<f64> {
    match options.get(key) {
        None | Some(Value::Null) => Ok(default),
        Some(v) => v
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| PyValueError::new_err(format!("{key}: expected a finite number, got {v}"))),
    }
}

/// Runs tool `tool` (`static`, `linearize`, `capability`, `valve_curve`, `study`, `wss`) into
/// `out_dir` (a folder the tool creates, or one it wrote before): `(report, folder)`.
/// `options` is JSON: `max_speed_km_h`; `at` (an object), `tau_c`, `tolerance`, `paper_set`;
/// `name`; `grade_percent`, `length_km`, `masses_kg` (an array), `method`, `speed_limit_km_h`.
#[pyfunction]
pub fn run_tool(
    py: Python<'_>,
    tool: &str,
    kind: &str,
    value: &str,
    sets: Vec<String>,
    out_dir: &str,
    options: &str,
) -> PyResult<(String, String)> {
    let options: Value = serde_json::from_str(options).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let dir = Path::new(out_dir);
    let src = Source::new(kind, value)?;
    let paper_set = options.get("paper_set").and_then(Value::as_bool).unwrap_or(false);
    let (sc, inputs) =
        if tool == "study" || paper_set { (Scenario::default(), vec![]) } else { base(py, &src, &sets)? };
    retarder_io::output::check_target(dir, &inputs).map_err(|e| {
        if e.is_refusal() {
            PyValueError::new_err(e.to_string())
        } else {
            PyOSError::new_err(e.to_string())
        }
    })?;
    // Bad arguments are ValueError, failed runs SimulationError.
    let input = |m: String| PyValueError::new_err(m);
    let result: Result<(String, PathBuf), (bool, anyhow::Error)> = match tool {
        "static" => interrupt::run(py, |_| retarder_studies::brake::static_characteristics(&sc, dir))?
            .map(|o| (o.report, o.dir))
            .map_err(|e| (false, e)),
        "capability" => {
            let v = number(&options, "max_speed_km_h", 100.0)?;
            if !(10.0..=300.0).contains(&v) {
                return Err(input(format!("max_speed_km_h must be in [10, 300], got {v}")));
            }
            interrupt::run(py, |_| retarder_studies::capability::capability(&sc, v, dir))?
                .map(|o| (o.report, o.dir))
                .map_err(|e| (false, e))
        }
        "valve_curve" => interrupt::run(py, |_| retarder_studies::valve::valve_curve(&sc, dir))?
            .map(|o| (o.table, o.dir))
            .map_err(|e| (false, e)),
        "linearize" => {
            let tolerance = number(&options, "tolerance", 0.05)?;
            let tau_c = number(&options, "tau_c", 3.0)?;
            if !(tau_c > 0.0 && tolerance > 0.0 && tolerance < 1.0) {
                return Err(input("tau_c must be > 0 s and tolerance in (0, 1)".into()));
            }
            if paper_set {
                interrupt::run(py, |_| retarder_studies::linearize::paper_set_to(dir, tolerance))?
                    .map(|o| (o.table, o.dir))
                    .map_err(|e| (false, e))
            } else {
                let mut at = vec![];
                if let Some(obj) = options.get("at").and_then(Value::as_object) {
                    for (k, v) in obj {
                        let x = v.as_f64().filter(|x| x.is_finite());
                        at.push((
                            k.clone(),
                            x.ok_or_else(|| input(format!("at {k}: expected a finite number, got {v}")))?,
                        ));
                    }
                }
                interrupt::run(py, |_| retarder_studies::linearize::linearize_at(&sc, &at, tau_c, dir))?
                    .map(|o| (o.report, o.dir))
                    .map_err(|e| (true, e))
            }
        }
        "study" => {
            let name = options.get("name").and_then(Value::as_str).unwrap_or_default().to_string();
            if !retarder_studies::all().iter().any(|s| s.name == name) {
                return Err(input(format!("no study named '{name}'; retarder.studies() lists them")));
            }
            interrupt::run(py, |_| retarder_studies::run(&name, dir))?
                .map(|o| (serde_json::to_string(&o.findings).unwrap_or_default(), o.dir))
                .map_err(|e| (false, e))
        }
        "wss" => {
            let limit = number(&options, "speed_limit_km_h", 130.0)?;
            if !(limit > 5.0 && limit <= 300.0) {
                return Err(input(format!("speed_limit_km_h: expected a speed in (5, 300] km/h, got {limit}")));
            }
            let opt = |k: &str| options.get(k).and_then(Value::as_f64);
            let method = match options.get("method").and_then(Value::as_str).unwrap_or("vehicle") {
                "gsrs" => retarder_core::wss::Method::Gsrs,
                "vehicle" => retarder_core::wss::Method::Vehicle,
                m => return Err(input(format!("method: expected \"vehicle\" or \"gsrs\", got \"{m}\""))),
            };
            let masses: Vec<f64> = match options.get("masses_kg").and_then(Value::as_array) {
                Some(a) if !a.is_empty() => a
                    .iter()
                    .map(|v| v.as_f64().ok_or_else(|| input(format!("masses_kg: expected numbers, got {v}"))))
                    .collect::<PyResult<_>>()?,
                _ => retarder_studies::wss::default_masses(&sc),
            };
            // Each mass through the scenario's checks (a mass out of range: ScenarioError).
            let mut scenarios = Vec::with_capacity(masses.len());
            for m in &masses {
                let mut with = sets.clone();
                with.push(format!("vehicle.mass_kg={m}"));
                scenarios.push(base(py, &src, &with)?.0);
            }
            let stretches = retarder_studies::wss::stretches(&sc, opt("grade_percent"), opt("length_km"))
                .map_err(|e| input(format!("{e:#}")))?;
            interrupt::run(py, |_| retarder_studies::wss::wss(&sc.name, &scenarios, &stretches, method, limit, dir))?
                .map(|o| (o.report, o.dir))
                .map_err(|e| (false, e))
        }
        t => return Err(input(format!("unknown tool '{t}'"))),
    };
    match result {
        Ok((text, d)) => Ok((text, d.display().to_string())),
        Err((true, e)) => Err(input(format!("{e:#}"))),
        Err((false, e)) => Err(crate::run::simulation_error(py, format!("{e:#}"))),
    }
}

/// Per run, its texts (overrides or values), one per key.
type Runs = Vec<String>;

/// A sweep's plan from `key=start:stop:count` or `key=v1,v2,…` texts (the command line's
/// `--vary`): the keys, and per run its `key=value` overrides and its values.
#[pyfunction]
#[pyo3(signature = (varies, zip = false))]
pub fn sweep_plan(varies: Vec<String>, zip: bool) -> PyResult<(Vec<String>, Vec<Runs>, Vec<Runs>)> {
    let vs = varies.iter().map(|v| parse_vary(v)).collect::<Result<Vec<_>, _>>();
    let plan = vs.and_then(|v| Plan::new(v, zip)).map_err(|e| PyValueError::new_err(e.0))?;
    let keys = plan.varies.iter().map(|v| v.key.clone()).collect();
    let sets = (0..plan.len()).map(|i| plan.sets(i)).collect();
    let values = (0..plan.len()).map(|i| plan.point(i).iter().map(|s| s.to_string()).collect()).collect();
    Ok((keys, sets, values))
}

/// The paper's studies: `(name, description)`.
#[pyfunction]
pub fn studies() -> Vec<(String, String)> {
    retarder_studies::all().iter().map(|s| (s.name.to_string(), s.description.to_string())).collect()
}
