//! `retarder sweep`: one scenario run over the product (or zip) of varied keys, on every core,
//! into one table; `retarder merge` joins the tables of a sweep's shards.
//!
//! Each run is the scenario file with `--set key=value` for its point, validated and run as
//! `simulate` would, for its figures of merit only (no time series are kept). Runs go to a
//! rayon pool in chunks; their rows are written in run order as each chunk finishes, so memory
//! stays at one chunk of summaries however many runs, and the table is the same, bit for bit,
//! whatever the number of threads. A run that fails (bad value, solver error) is a row with
//! `status = error` and the message, never the end of the sweep.

pub mod plan;
pub mod table;

pub use plan::{parse_vary, Plan, PlanError, Shard, Vary};

use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use retarder_core::sim::{run_level_into, Discard};
use retarder_io::output::Staging;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use table::{Row, TableWriter};

/// What a sweep's folder records of it (`sweep.json`): enough to check that shards belong
/// together and to merge them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepMeta {
    /// The scenario file, as given.
    pub scenario: String,
    /// The `--set` overrides common to every run.
    pub sets: Vec<String>,
    /// The varied keys and values.
    pub plan: Plan,
    /// This folder's slice.
    pub shard: Shard,
    /// Runs of the whole sweep.
    pub total_runs: usize,
    /// Runs in this folder.
    pub runs: usize,
    /// Of which failed.
    pub errors: usize,
    /// The figures drawn over the varied keys.
    pub figures: Vec<String>,
}

/// A sweep to run.
pub struct SweepSpec<'a> {
    /// The scenario file.
    pub file: &'a Path,
    /// `--set` overrides for every run.
    pub sets: &'a [String],
    /// The varied keys.
    pub plan: Plan,
    /// The slice to run.
    pub shard: Shard,
    /// Threads (0: all cores).
    pub threads: usize,
    /// Figures (dotted summary keys) to plot over the varied keys; empty: the level's usual ones.
    pub figures: Vec<String>,
    /// Keep each run's time series too, as `runs/run-NNNNNN.csv` (streamed, as `simulate`).
    pub keep_series: bool,
}

/// What a sweep wrote.
#[derive(Debug)]
pub struct SweepOutput {
    /// The folder.
    pub dir: PathBuf,
    /// Runs done and failed.
    pub runs: usize,
    /// Failed runs.
    pub errors: usize,
}

/// Runs one point: its summary figures, or why it failed; with `series`, its time series
/// streamed into `series/run-NNNNNN.csv`.
fn run_point(file: &Path, text: &str, sets: &[String], plan: &Plan, i: usize, series: Option<&Path>) -> Row {
    let mut all = sets.to_vec();
    all.extend(plan.sets(i));
    let point: Vec<String> = plan.point(i).iter().map(|s| s.to_string()).collect();
    let run = |sc: &retarder_core::scenario::Scenario| -> Result<serde_json::Value, String> {
        match series {
            None => run_level_into(sc, &mut |_| {}, &mut Discard).map(|r| r.summary_json()).map_err(|e| e.to_string()),
            Some(dir) => {
                let path = dir.join(format!("run-{i:06}.csv"));
                let mut csv =
                    retarder_io::write::CsvSink::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
                let r = run_level_into(sc, &mut |_| {}, &mut csv).map_err(|e| e.to_string())?;
                csv.finish().map_err(|e| format!("{}: {e}", path.display()))?;
                Ok(r.summary_json())
            }
        }
    };
    let outcome =
        retarder_io::load_scenario_text(file, text, &all).map_err(|e| e.one_line()).and_then(|l| run(&l.scenario));
    Row { run: i, point, outcome }
}

/// Runs a sweep into `out_dir`; `progress(done, total)` after each run (from any thread).
pub fn sweep(spec: &SweepSpec<'_>, out_dir: &Path, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<SweepOutput> {
    let text = retarder_io::read_scenario_text(spec.file)?;
    // The scenario itself must load: a sweep of a broken file is bad input, not rows of errors.
    retarder_io::load_scenario_text(spec.file, &text, spec.sets)?;
    let total = spec.plan.len();
    let runs: Vec<usize> = spec.shard.runs(total).collect();
    let threads =
        if spec.threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { spec.threads };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("cannot start the threads")?;
    let stage = Staging::new(out_dir)?;
    let series_dir = spec.keep_series.then(|| stage.file("runs"));
    if let Some(d) = &series_dir {
        std::fs::create_dir(d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    let mut table = TableWriter::create(&stage.file("sweep.csv"), &spec.plan)?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let chunk = 32 * threads;
    for part in runs.chunks(chunk) {
        let rows: Vec<Row> = pool.install(|| {
            part.par_iter()
                .map(|&i| {
                    let row = run_point(spec.file, &text, spec.sets, &spec.plan, i, series_dir.as_deref());
                    let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    progress(n, runs.len());
                    row
                })
                .collect()
        });
        for row in rows {
            table.push(row)?;
        }
    }
    let written = table.finish()?;
    let figures = if spec.figures.is_empty() { table::default_figures(&written.columns) } else { spec.figures.clone() };
    for f in &figures {
        if !written.columns.iter().any(|c| c == f) && written.ok > 0 {
            bail!("--plot {f}: no such figure in the runs' summaries (sweep.csv lists them)");
        }
    }
    let meta = SweepMeta {
        scenario: spec.file.display().to_string(),
        sets: spec.sets.to_vec(),
        plan: spec.plan.clone(),
        shard: spec.shard,
        total_runs: total,
        runs: runs.len(),
        errors: written.errors,
        figures: figures.clone(),
    };
    finish_folder(stage, &meta)
}

/// Writes `sweep.json`, the figures (from `sweep.csv`) and the report, and puts the folder in
/// place.
fn finish_folder(stage: Staging, meta: &SweepMeta) -> Result<SweepOutput> {
    retarder_io::write::write_json(&stage.file("sweep.json"), meta)?;
    let summary = serde_json::json!({
        "description": format!("sweep of {} over {}: {} runs, {} failed", meta.scenario,
            meta.plan.varies.iter().map(|v| v.key.as_str()).collect::<Vec<_>>().join(" × "), meta.runs, meta.errors),
        "runs": meta.runs,
        "errors": meta.errors,
        "total_runs": meta.total_runs,
        "shard": format!("{}/{}", meta.shard.index, meta.shard.count),
    });
    retarder_io::write::write_json(&stage.file("summary.json"), &summary)?;
    table::plot(&stage.file("sweep.csv"), &meta.plan, &meta.figures, stage.dir())?;
    retarder_io::html::write_folder_report(stage.dir(), &format!("sweep of {}", meta.scenario), "retarder sweep")?;
    let dir = stage.commit()?;
    Ok(SweepOutput { dir, runs: meta.runs, errors: meta.errors })
}

/// Joins the folders of one sweep's shards into `out_dir`: the same table an unsharded sweep
/// writes. Every shard 1…N must be there once, of the same scenario, overrides and plan.
pub fn merge(shards: &[PathBuf], out_dir: &Path) -> Result<SweepOutput> {
    if shards.is_empty() {
        bail!("give the shard folders to merge");
    }
    let metas: Vec<SweepMeta> = shards
        .iter()
        .map(|d| {
            let p = d.join("sweep.json");
            let text = std::fs::read_to_string(&p).with_context(|| format!("{}: not a sweep folder", d.display()))?;
            serde_json::from_str(&text).with_context(|| format!("{}: not a sweep's record", p.display()))
        })
        .collect::<Result<_>>()?;
    let first = &metas[0];
    for (m, d) in metas.iter().zip(shards) {
        if m.scenario != first.scenario || m.sets != first.sets || m.plan != first.plan {
            bail!("{} is a shard of another sweep than {}", d.display(), shards[0].display());
        }
        if m.shard.count != first.shard.count {
            bail!(
                "{} is shard {}/{}, {} is of {}",
                d.display(),
                m.shard.index,
                m.shard.count,
                shards[0].display(),
                first.shard.count
            );
        }
    }
    let n = first.shard.count;
    for k in 1..=n {
        match metas.iter().filter(|m| m.shard.index == k).count() {
            1 => {}
            0 => bail!("shard {k}/{n} is missing"),
            c => bail!("shard {k}/{n} is given {c} times"),
        }
    }
    let stage = Staging::new(out_dir)?;
    let csvs: Vec<PathBuf> = shards.iter().map(|d| d.join("sweep.csv")).collect();
    let (runs, errors) = table::merge(&csvs, first.total_runs, &stage.file("sweep.csv"))?;
    let meta = SweepMeta { shard: Shard::whole(), runs, errors, ..first.clone() };
    finish_folder(stage, &meta)
}
