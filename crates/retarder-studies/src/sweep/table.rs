//! `sweep.csv`: one row per run — `run` (its index in the whole sweep), a column per varied key
//! (named as the key), the run's summary figures flattened with dots (`brake.final_filling`,
//! `energy.relative_residual`; numbers in their shortest round-trip form, arrays left out),
//! `status` (`ok` or `error`) and `error`.

use super::plan::Plan;
use anyhow::{bail, Context, Result};
use retarder_io::html::unit_or_dash;
use retarder_plot::{save, Figure, Panel, Series};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fs::File;
use std::path::Path;

/// One run's outcome.
#[derive(Debug, Clone)]
pub struct Row {
    /// Index in the whole sweep.
    pub run: usize,
    /// The values of the varied keys.
    pub point: Vec<String>,
    /// The summary (`summary.json`'s figures without the wall time), or the error.
    pub outcome: Result<Value, String>,
}

/// The scalar leaves of a summary, dotted keys in order.
pub fn flatten(v: &Value) -> Vec<(String, String)> {
    fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
        let key = |k: &str| if prefix.is_empty() { k.to_string() } else { format!("{prefix}.{k}") };
        match v {
            Value::Object(m) => m.iter().for_each(|(k, x)| walk(&key(k), x, out)),
            Value::Array(_) => {}
            Value::Null => out.push((prefix.to_string(), String::new())),
            Value::String(s) => out.push((prefix.to_string(), s.clone())),
            x => out.push((prefix.to_string(), x.to_string())),
        }
    }
    let mut out = Vec::new();
    walk("", v, &mut out);
    out
}

/// What a finished table holds.
pub struct Written {
    /// The summary columns (between the varied keys and `status`).
    pub columns: Vec<String>,
    /// Runs that succeeded, and that failed.
    pub ok: usize,
    /// Failed runs.
    pub errors: usize,
}

/// Writes rows in order; the summary columns are those of the first successful run (rows
/// before it wait in memory), a later run's missing figure is an empty field.
pub struct TableWriter {
    w: csv::Writer<File>,
    keys: Vec<String>,
    columns: Option<Vec<String>>,
    waiting: Vec<Row>,
    ok: usize,
    errors: usize,
}

impl TableWriter {
    /// Creates the file for a sweep over `plan`.
    pub fn create(path: &Path, plan: &Plan) -> Result<Self> {
        let w = csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
        let keys = plan.varies.iter().map(|v| v.key.clone()).collect();
        Ok(Self { w, keys, columns: None, waiting: Vec::new(), ok: 0, errors: 0 })
    }

    /// Adds the next row (rows come in run order).
    pub fn push(&mut self, row: Row) -> Result<()> {
        match &row.outcome {
            Ok(_) => self.ok += 1,
            Err(_) => self.errors += 1,
        }
        if self.columns.is_none() {
            match &row.outcome {
                Ok(v) => {
                    self.columns = Some(flatten(v).into_iter().map(|(k, _)| k).collect());
                    self.header()?;
                    for r in std::mem::take(&mut self.waiting) {
                        self.write(&r)?;
                    }
                }
                Err(_) => {
                    self.waiting.push(row);
                    return Ok(());
                }
            }
        }
        self.write(&row)
    }

    fn header(&mut self) -> Result<()> {
        let mut h = vec!["run".to_string()];
        h.extend(self.keys.iter().cloned());
        h.extend(self.columns.iter().flatten().cloned());
        h.extend(["status".to_string(), "error".to_string()]);
        self.w.write_record(&h)?;
        Ok(())
    }

    fn write(&mut self, row: &Row) -> Result<()> {
        let cols = self.columns.as_deref().unwrap_or(&[]);
        let mut rec = vec![row.run.to_string()];
        rec.extend(row.point.iter().cloned());
        match &row.outcome {
            Ok(v) => {
                let flat: BTreeMap<String, String> = flatten(v).into_iter().collect();
                rec.extend(cols.iter().map(|c| flat.get(c).cloned().unwrap_or_default()));
                rec.extend(["ok".to_string(), String::new()]);
            }
            Err(e) => {
                rec.extend(cols.iter().map(|_| String::new()));
                rec.extend(["error".to_string(), e.clone()]);
            }
        }
        self.w.write_record(&rec)?;
        Ok(())
    }

    /// Writes what waits (every run failed: no summary columns) and flushes.
    pub fn finish(&mut self) -> Result<Written> {
        if self.columns.is_none() {
            self.columns = Some(Vec::new());
            self.header()?;
            for r in std::mem::take(&mut self.waiting) {
                self.write(&r)?;
            }
        }
        self.w.flush()?;
        Ok(Written { columns: self.columns.clone().unwrap_or_default(), ok: self.ok, errors: self.errors })
    }
}

/// The figures a sweep plots when none are asked for: those of the level that a designer reads
/// first, as far as the runs have them.
pub fn default_figures(columns: &[String]) -> Vec<String> {
    const USUAL: &[&str] = &[
        "max_speed_km_h",
        "final_speed_km_h",
        "thermal.peak_coolant_temperature_c",
        "brake_response.release_time_s",
        "final_pressure_gauge_pa",
        "pressure_step.t95_s",
        "brake.response_time_90_s",
        "brake.final_torque_nm",
    ];
    USUAL.iter().filter(|u| columns.iter().any(|c| c == *u)).take(4).map(|s| s.to_string()).collect()
}

/// Joins shard tables (same header) into `out`, rows in run order; checks that every run of
/// the sweep is there once. Returns (runs, failed runs).
pub fn merge(inputs: &[std::path::PathBuf], total: usize, out: &Path) -> Result<(usize, usize)> {
    let mut header: Option<csv::StringRecord> = None;
    let mut rows: Vec<(usize, csv::StringRecord)> = Vec::new();
    for p in inputs {
        let mut r = csv::Reader::from_path(p).with_context(|| format!("cannot read {}", p.display()))?;
        let h = r.headers()?.clone();
        match &header {
            None => header = Some(h),
            // A shard whose runs all failed has no summary columns: its rows are padded below.
            Some(first) if first == &h || h.len() < first.len() => {}
            Some(first) if first.len() < h.len() => header = Some(h),
            Some(_) => bail!("{}: its columns differ from the other shards'", p.display()),
        }
        for rec in r.records() {
            let rec = rec.with_context(|| format!("{}: a broken row", p.display()))?;
            let run: usize = rec
                .get(0)
                .and_then(|s| s.parse().ok())
                .with_context(|| format!("{}: a row without its run index", p.display()))?;
            rows.push((run, rec));
        }
    }
    let header = header.unwrap_or_default();
    rows.sort_by_key(|(i, _)| *i);
    for (k, (i, _)) in rows.iter().enumerate() {
        if *i != k {
            bail!("run {k} of {total} is missing or doubled in the shards (found run {i} there)");
        }
    }
    if rows.len() != total {
        bail!("the shards hold {} runs of {total}", rows.len());
    }
    let mut w = csv::Writer::from_path(out)?;
    w.write_record(&header)?;
    let mut errors = 0;
    for (_, rec) in &rows {
        let status = rec.get(rec.len() - 2).unwrap_or("");
        errors += usize::from(status == "error");
        if rec.len() == header.len() {
            w.write_record(rec)?;
        } else {
            // run, keys, (no summary columns), status, error: pad the summary.
            let n_keys = rec.len() - 3;
            let mut padded: Vec<&str> = rec.iter().take(1 + n_keys).collect();
            padded.extend(std::iter::repeat_n("", header.len() - rec.len()));
            padded.extend(rec.iter().skip(1 + n_keys));
            w.write_record(&padded)?;
        }
    }
    w.flush()?;
    Ok((rows.len(), errors))
}

/// Plots each figure over the varied keys from a finished `sweep.csv`: over the one key, or
/// over the first with a line per value of the second; nothing for three or more, or for a
/// key whose values are not numbers.
pub fn plot(csv_path: &Path, plan: &Plan, figures: &[String], dir: &Path) -> Result<()> {
    if figures.is_empty() || plan.varies.len() > 2 {
        return Ok(());
    }
    let mut r = csv::Reader::from_path(csv_path)?;
    let h = r.headers()?.clone();
    let col = |name: &str| h.iter().position(|c| c == name);
    let records: Vec<csv::StringRecord> = r.records().collect::<Result<_, _>>()?;
    let num = |rec: &csv::StringRecord, j: usize| rec.get(j).and_then(|s| s.parse::<f64>().ok()).unwrap_or(f64::NAN);
    let x_key = &plan.varies[0].key;
    let Some(jx) = col(x_key) else { return Ok(()) };
    if records.iter().any(|rec| rec.get(jx).and_then(|s| s.parse::<f64>().ok()).is_none()) {
        return Ok(());
    }
    let groups: Vec<(String, Vec<&csv::StringRecord>)> = match plan.varies.get(1) {
        None => vec![(String::new(), records.iter().collect())],
        Some(second) => {
            let Some(j2) = col(&second.key) else { return Ok(()) };
            second
                .values
                .iter()
                .map(|v| {
                    (
                        format!("{} = {v}", second.key),
                        records.iter().filter(|rec| rec.get(j2) == Some(v.as_str())).collect(),
                    )
                })
                .collect()
        }
    };
    let mut panels = Vec::new();
    for f in figures {
        let Some(jf) = col(f) else { continue };
        let series = groups
            .iter()
            .map(|(label, recs)| {
                let mut pts: Vec<(f64, f64)> = recs.iter().map(|rec| (num(rec, jx), num(rec, jf))).collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let (x, y) = pts.into_iter().unzip();
                Series::new(label.clone(), x, y)
            })
            .collect();
        panels.push(Panel { y_label: format!("{f} [{}]", unit_or_dash(f)), series, ..Default::default() });
    }
    if panels.is_empty() {
        return Ok(());
    }
    let fig = Figure {
        title: format!("sweep over {x_key}"),
        note: "a failed run is a gap; sweep.csv says why".into(),
        x_label: format!("{x_key} [{}]", unit_or_dash(x_key)),
        panels,
        ..Default::default()
    };
    save(&fig, &dir.join("sweep"))?;
    Ok(())
}
