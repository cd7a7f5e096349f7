//! Scenario files → checked [`Scenario`]: the file formats and positions around the core's
//! resolution (`retarder_core::params`), which declares, reads and checks every parameter.
//!
//! TOML (`.toml`) and JSON (`.json`, e.g. a run's `scenario.json`) are read into one value
//! tree, `--set` overrides are applied to it, and the core resolves it. This crate adds what
//! the core cannot know: the file, line and column of each key, and the reading of the route
//! and signal files a scenario names.

use crate::error::{ConfigError, Origin, ScenarioError};
use crate::overrides;
use crate::routefile;
use crate::spans::{line_col, SpanIndex};
use retarder_core::params::{self, Issue, LoadedProfile, Loader, Value};
use retarder_core::scenario::Scenario;
use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

/// Default smoothing window for GPX elevation [m].
pub const GPX_SMOOTHING_M: f64 = 100.0;

/// A validated scenario with what else the loader noticed.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The checked scenario.
    pub scenario: Scenario,
    /// Non-fatal remarks (keys that the chosen mode does not use, …), one line each.
    pub warnings: Vec<String>,
    /// Parameters set in the file or by `--set` (canonical keys; the rest are defaults).
    pub explicit_keys: BTreeSet<String>,
    /// Every file the scenario was read from: the scenario itself, route and signal files.
    pub input_files: Vec<PathBuf>,
}

/// Loads and validates a scenario file (`.toml`, or `.json` such as a run's `scenario.json`)
/// with `--set` overrides.
pub fn load_scenario(path: &Path, sets: &[String]) -> Result<Loaded, ScenarioError> {
    load_scenario_text(path, &read_scenario_text(path)?, sets)
}

/// A scenario file's text (UTF-8), for [`load_scenario_text`].
pub fn read_scenario_text(path: &Path) -> Result<String, ScenarioError> {
    let label = path.display().to_string();
    crate::text::read(path).map_err(|e| match e {
        crate::text::TextError::Io(source) => ScenarioError::Io { path: label.clone(), source },
        crate::text::TextError::NotUtf8 { offset, line, col } => {
            ScenarioError::NotUtf8 { path: label.clone(), offset, line, col }
        }
    })
}

/// Validates the text of the scenario file `path` (read once by [`read_scenario_text`]) with
/// `--set` overrides: what a sweep does for each of its runs.
pub fn load_scenario_text(path: &Path, text: &str, sets: &[String]) -> Result<Loaded, ScenarioError> {
    let label = path.display().to_string();
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scenario".into());
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let mut loaded = if json {
        load_json_str(text, &label, &stem, &base, sets)?
    } else {
        load_scenario_str(text, &label, &stem, &base, sets)?
    };
    loaded.input_files.insert(0, path.to_path_buf());
    Ok(loaded)
}

/// Loads and validates TOML scenario text; `label` names it in errors, `stem` is the default
/// name, relative files are resolved against `base_dir`.
pub fn load_scenario_str(
    text: &str,
    label: &str,
    stem: &str,
    base_dir: &Path,
    sets: &[String],
) -> Result<Loaded, ScenarioError> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        let (line, col) = e.span().map_or((1, 1), |s| line_col(text, s.start));
        ScenarioError::Syntax { path: label.to_string(), line, col, message: e.message().trim().to_string() }
    })?;
    resolve_table(table, text, SpanIndex::new(text), label, stem, base_dir, sets)
}

/// Loads and validates JSON scenario text (the schema of the TOML files).
pub fn load_json_str(
    text: &str,
    label: &str,
    stem: &str,
    base_dir: &Path,
    sets: &[String],
) -> Result<Loaded, ScenarioError> {
    let json: serde_json::Value = serde_json::from_str(text).map_err(|e| ScenarioError::Syntax {
        path: label.to_string(),
        line: e.line().max(1),
        col: e.column().max(1),
        message: format!("JSON syntax error: {e}"),
    })?;
    let table = match json_to_toml(&json, "") {
        Ok(toml::Value::Table(t)) => t,
        Ok(_) => {
            return Err(ScenarioError::Syntax {
                path: label.into(),
                line: 1,
                col: 1,
                message: "expected a JSON object".into(),
            })
        }
        Err((key, message)) => {
            let origin = Origin::File { path: label.to_string(), line_col: None };
            return Err(ScenarioError::Invalid(vec![ConfigError { origin, key, message }]));
        }
    };
    resolve_table(table, "", SpanIndex::empty(), label, stem, base_dir, sets)
}

fn json_to_toml(v: &serde_json::Value, key: &str) -> Result<toml::Value, (String, String)> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => return Err((key.to_string(), "expected a value, got null".into())),
        J::Bool(b) => toml::Value::Boolean(*b),
        J::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        J::String(s) => toml::Value::String(s.clone()),
        J::Array(a) => toml::Value::Array(
            a.iter().enumerate().map(|(i, x)| json_to_toml(x, &format!("{key}[{i}]"))).collect::<Result<_, _>>()?,
        ),
        J::Object(o) => {
            let mut t = toml::Table::new();
            for (k, x) in o {
                let sub = if key.is_empty() { k.clone() } else { format!("{key}.{k}") };
                t.insert(k.clone(), json_to_toml(x, &sub)?);
            }
            toml::Value::Table(t)
        }
    })
}

/// A TOML value as the core's input value.
pub fn to_value(v: &toml::Value) -> Value {
    match v {
        toml::Value::String(s) => Value::Str(s.clone()),
        toml::Value::Integer(i) => Value::Int(*i),
        toml::Value::Float(f) => Value::Num(*f),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Datetime(d) => Value::Str(d.to_string()),
        toml::Value::Array(a) => Value::Array(a.iter().map(to_value).collect()),
        toml::Value::Table(t) => {
            Value::Table(t.iter().map(|(k, v)| (k.clone(), to_value(v))).collect::<BTreeMap<_, _>>())
        }
    }
}

/// A core value as TOML (for the TOML twin of `scenario.json`).
pub fn to_toml(v: &Value) -> toml::Value {
    match v {
        Value::Str(s) if s == "inf" => toml::Value::Float(f64::INFINITY),
        Value::Str(s) => toml::Value::String(s.clone()),
        Value::Int(i) => toml::Value::Integer(*i),
        Value::Num(f) => toml::Value::Float(*f),
        Value::Bool(b) => toml::Value::Boolean(*b),
        Value::Array(a) => toml::Value::Array(a.iter().map(to_toml).collect()),
        Value::Table(t) => toml::Value::Table(t.iter().map(|(k, v)| (k.clone(), to_toml(v))).collect()),
    }
}

fn resolve_table(
    mut table: toml::Table,
    text: &str,
    spans: SpanIndex,
    label: &str,
    stem: &str,
    base_dir: &Path,
    sets: &[String],
) -> Result<Loaded, ScenarioError> {
    let mut overridden = HashMap::new();
    for s in sets {
        let ov = overrides::parse(s)?;
        overrides::apply(&mut table, &ov)?;
        overridden.insert(ov.key.clone(), ov.arg.clone());
    }
    let input = to_value(&toml::Value::Table(table));
    let loader = FileLoader { base_dir: base_dir.to_path_buf(), read: RefCell::new(vec![]) };
    let positions = Positions { label: label.to_string(), text: text.to_string(), spans, overridden };
    match params::resolve(&input, stem, &loader) {
        Ok(r) => Ok(Loaded {
            scenario: r.scenario,
            warnings: r.warnings.iter().map(|w| format!("warning: {}", positions.error(w))).collect(),
            explicit_keys: r.explicit,
            input_files: loader.read.into_inner(),
        }),
        Err(issues) => Err(ScenarioError::Invalid(issues.iter().map(|i| positions.error(i)).collect())),
    }
}

/// Where each key of the input came from.
struct Positions {
    label: String,
    text: String,
    spans: SpanIndex,
    overridden: HashMap<String, String>,
}

impl Positions {
    fn origin(&self, key: &str) -> Origin {
        // The key itself or one of its parents may have been set from the command line.
        let mut k = key.to_string();
        loop {
            if let Some(arg) = self.overridden.get(&k) {
                return Origin::Override(arg.clone());
            }
            match k.rfind(['.', '[']) {
                Some(i) => k.truncate(i),
                None => break,
            }
        }
        let line_col = self.spans.span(key).map(|s| line_col(&self.text, s.start));
        Origin::File { path: self.label.clone(), line_col }
    }

    fn error(&self, issue: &Issue) -> ConfigError {
        ConfigError { origin: self.origin(&issue.key), key: issue.key.clone(), message: issue.message.clone() }
    }
}

/// Reads route and signal files relative to the scenario's folder, noting each.
struct FileLoader {
    base_dir: PathBuf,
    read: RefCell<Vec<PathBuf>>,
}

impl FileLoader {
    fn path(&self, file: &str) -> PathBuf {
        let p = Path::new(file);
        let p = if p.is_absolute() { p.to_path_buf() } else { self.base_dir.join(p) };
        self.read.borrow_mut().push(p.clone());
        p
    }
}

impl Loader for FileLoader {
    fn route(&self, file: &str) -> Result<LoadedProfile, String> {
        let path = self.path(file);
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        let (profile, window) = match ext.as_str() {
            "csv" => (routefile::read_csv(&path)?, 0.0),
            "gpx" => (routefile::read_gpx(&path)?, GPX_SMOOTHING_M),
            _ => return Err(format!("expected a .csv or .gpx file, got '{file}'")),
        };
        Ok(LoadedProfile {
            kind: profile.kind,
            points: profile.points,
            lines: profile.lines,
            label: path.display().to_string(),
            name: Path::new(file).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            default_window_m: window,
        })
    }

    fn signal_table(&self, file: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
        read_signal_csv(&self.path(file))
    }
}

/// Reads a `time_s,value` CSV for table signals.
fn read_signal_csv(path: &Path) -> Result<(Vec<f64>, Vec<f64>), String> {
    let text = crate::text::read_text(path)?;
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| e.to_string())?.clone();
    let tcol = header
        .iter()
        .position(|h| h == "time_s")
        .ok_or_else(|| format!("{}: the header must name 'time_s' and a value column", path.display()))?;
    let vcol = (0..header.len()).find(|&i| i != tcol).ok_or_else(|| format!("{}: no value column", path.display()))?;
    let (mut ts, mut vs) = (vec![], vec![]);
    for rec in rdr.records() {
        let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
        let line = rec.position().map_or(0, |p| routefile::line_of(&text, p.byte()));
        let parse = |i: usize| -> Result<f64, String> {
            rec.get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{}:{line}: not a finite number", path.display()))
        };
        ts.push(parse(tcol)?);
        vs.push(parse(vcol)?);
    }
    Ok((ts, vs))
}
