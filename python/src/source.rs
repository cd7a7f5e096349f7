//! Where a scenario comes from (a file, TOML text, a dict as JSON, the paper's defaults), and
//! its load errors as `retarder.ScenarioError` with the key path and position of each problem.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use retarder_io::error::{ConfigError, Origin};
use retarder_io::{Loaded, ScenarioError};
use std::path::{Path, PathBuf};

/// A scenario source as the Python layer names it: `kind` is `path`, `toml`, `json` or
/// `defaults`; `value` the path or the text.
#[derive(Debug, Clone)]
pub enum Source {
    /// A scenario file (`.toml`, or `.json` such as a run's `scenario.json`).
    Path(PathBuf),
    /// TOML text; relative route and signal files are read from the working directory.
    Toml(String),
    /// JSON text (a dict); relative files as for TOML text.
    Json(String),
    /// The paper's defaults.
    Defaults,
}

impl Source {
    /// The source of the Python layer's `(kind, value)`.
    pub fn new(kind: &str, value: &str) -> PyResult<Self> {
        Ok(match kind {
            "path" => Source::Path(PathBuf::from(value)),
            "toml" => Source::Toml(value.to_string()),
            "json" => Source::Json(value.to_string()),
            "defaults" => Source::Defaults,
            k => return Err(pyo3::exceptions::PyValueError::new_err(format!("unknown scenario kind '{k}'"))),
        })
    }

    /// Loads and checks it with `--set`-style overrides.
    pub fn load(&self, sets: &[String]) -> Result<Loaded, ScenarioError> {
        let here = Path::new(".");
        match self {
            Source::Path(p) => retarder_io::load_scenario(p, sets),
            Source::Toml(t) => retarder_io::load_scenario_str(t, "<toml>", "scenario", here, sets),
            Source::Json(t) => retarder_io::validate::load_json_str(t, "<dict>", "scenario", here, sets),
            Source::Defaults => retarder_io::load_scenario_str("", "(defaults)", "scenario", here, sets),
        }
    }
}

/// One problem of a load error, as the fields of `retarder.ScenarioError.errors`.
struct Detail {
    key: Option<String>,
    message: String,
    file: Option<String>,
    line: Option<usize>,
    column: Option<usize>,
    set: Option<String>,
}

fn details(e: &ScenarioError) -> Vec<Detail> {
    let plain = |file: &str, message: String, lc: Option<(usize, usize)>| Detail {
        key: None,
        message,
        file: Some(file.to_string()),
        line: lc.map(|x| x.0),
        column: lc.map(|x| x.1),
        set: None,
    };
    match e {
        ScenarioError::Io { path, source } => vec![plain(path, format!("cannot read: {source}"), None)],
        ScenarioError::NotUtf8 { path, line, col, .. } => {
            vec![plain(path, "not UTF-8 text".into(), Some((*line, *col)))]
        }
        ScenarioError::Syntax { path, line, col, message } => {
            vec![plain(path, format!("syntax error: {message}"), Some((*line, *col)))]
        }
        ScenarioError::Override { arg, message } => vec![Detail {
            key: arg.split_once('=').map(|(k, _)| k.trim().to_string()),
            message: message.clone(),
            file: None,
            line: None,
            column: None,
            set: Some(arg.clone()),
        }],
        ScenarioError::Invalid(list) => list.iter().map(config_detail).collect(),
    }
}

fn config_detail(c: &ConfigError) -> Detail {
    let (file, lc, set) = match &c.origin {
        Origin::File { path, line_col } => (Some(path.clone()), *line_col, None),
        Origin::Override(s) => (None, None, Some(s.clone())),
        Origin::Builtin => (None, None, None),
    };
    Detail {
        key: Some(c.key.clone()),
        message: c.message.clone(),
        file,
        line: lc.map(|x| x.0),
        column: lc.map(|x| x.1),
        set,
    }
}

/// `retarder.ScenarioError(message, errors)` for a load error.
pub fn scenario_error(py: Python<'_>, e: &ScenarioError) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let list = PyList::empty(py);
        for d in details(e) {
            let item = PyDict::new(py);
            item.set_item("key", d.key)?;
            item.set_item("message", d.message)?;
            item.set_item("file", d.file)?;
            item.set_item("line", d.line)?;
            item.set_item("column", d.column)?;
            item.set_item("override", d.set)?;
            list.append(item)?;
        }
        let class = py.import("retarder._errors")?.getattr("ScenarioError")?;
        Ok(PyErr::from_value(class.call1((e.to_string(), list))?))
    };
    build().unwrap_or_else(|err| err)
}

/// Loads a scenario with the GIL released; its error as `ScenarioError`.
pub fn load_released(py: Python<'_>, src: &Source, sets: &[String]) -> PyResult<Loaded> {
    py.detach(|| src.load(sets)).map_err(|e| scenario_error(py, &e))
}

/// Loads and checks a scenario: `(scenario_json, warnings, explicit_keys, name, level)`.
#[pyfunction]
pub fn load(
    py: Python<'_>,
    kind: &str,
    value: &str,
    sets: Vec<String>,
) -> PyResult<(String, Vec<String>, Vec<String>)> {
    let l = load_released(py, &Source::new(kind, value)?, &sets)?;
    Ok((scenario_json(&l.scenario), l.warnings, l.explicit_keys.into_iter().collect()))
}

/// Every parameter the scenario uses: `(key, value as text, unit, set explicitly)`.
#[pyfunction]
pub fn parameters(
    py: Python<'_>,
    kind: &str,
    value: &str,
    sets: Vec<String>,
) -> PyResult<Vec<(String, String, String, bool)>> {
    let l = load_released(py, &Source::new(kind, value)?, &sets)?;
    Ok(retarder_core::params::resolve::listing(&l.scenario)
        .into_iter()
        .map(|(k, v, u)| (k.to_string(), v, u.to_string(), l.explicit_keys.contains(k)))
        .collect())
}

/// The resolved scenario as JSON text (`scenario.json`'s content).
pub fn scenario_json(sc: &retarder_core::scenario::Scenario) -> String {
    serde_json::to_string(&retarder_core::params::to_value(sc)).unwrap_or_default()
}
