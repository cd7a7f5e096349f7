//! `retarder sweep` and `retarder merge`.

use crate::progress::Progress;
use crate::{EXIT_INPUT, EXIT_RUN};
use retarder_studies::sweep::{self, parse_vary, Plan, Shard, SweepSpec};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What `retarder sweep` was given.
pub struct Args<'a> {
    pub file: &'a Path,
    pub vary: &'a [String],
    pub zip: bool,
    pub sets: &'a [String],
    pub out: Option<PathBuf>,
    pub threads: usize,
    pub shard: Option<&'a str>,
    pub plot: &'a [String],
    pub quiet: bool,
}

fn input_error(msg: impl std::fmt::Display) -> u8 {
    for line in msg.to_string().lines() {
        eprintln!("error: {line}");
    }
    EXIT_INPUT
}

/// Runs a sweep; exit code 2 on bad input, before anything runs or is written.
pub fn run(a: &Args<'_>) -> Result<(), u8> {
    let varies = a.vary.iter().map(|v| parse_vary(v)).collect::<Result<Vec<_>, _>>().map_err(input_error)?;
    let plan = Plan::new(varies, a.zip).map_err(input_error)?;
    let shard = a.shard.map(Shard::parse).transpose().map_err(input_error)?.unwrap_or_else(Shard::whole);
    // The scenario must load as it is (with the common overrides).
    let loaded = crate::simulate::load(a.file, a.sets)?;
    let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into());
    let default = if shard.count > 1 {
        format!("sweep-{stem}-{}-of-{}", shard.index, shard.count)
    } else {
        format!("sweep-{stem}")
    };
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(default));
    crate::check_out(&dir, &loaded.input_files)?;
    let spec = SweepSpec { file: a.file, sets: a.sets, plan, shard, threads: a.threads, figures: a.plot.to_vec() };
    let runs = shard.runs(spec.plan.len()).count();
    let progress = Mutex::new(Progress::runs(a.quiet, runs));
    let tick = |done: usize, total: usize| {
        if let Ok(mut p) = progress.lock() {
            p.update(done as f64 / total.max(1) as f64);
        }
    };
    let result = sweep::sweep(&spec, &dir, &tick);
    if let Ok(mut p) = progress.lock() {
        p.finish();
    }
    match result {
        Ok(o) => {
            if !a.quiet {
                println!("{} runs, {} failed; wrote {}", o.runs, o.errors, o.dir.display());
            }
            Ok(())
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            Err(EXIT_RUN)
        }
    }
}

/// Joins shard folders into one sweep folder.
pub fn merge(shards: &[PathBuf], out: &Path, quiet: bool) -> Result<(), u8> {
    crate::check_out(out, shards)?;
    match sweep::merge(shards, out) {
        Ok(o) => {
            if !quiet {
                println!("{} runs, {} failed; wrote {}", o.runs, o.errors, o.dir.display());
            }
            Ok(())
        }
        Err(e) => Err(input_error(format!("{e:#}"))),
    }
}

/// What `retarder identify` was given.
pub struct IdentifyArgs<'a> {
    pub file: &'a Path,
    pub data: &'a Path,
    pub fit: &'a str,
    pub columns: Option<&'a str>,
    pub bounds: &'a [String],
    pub sets: &'a [String],
    pub out: Option<PathBuf>,
    pub quiet: bool,
}

fn list(s: &str) -> Vec<String> {
    s.split(',').map(|x| x.trim().to_string()).filter(|x| !x.is_empty()).collect()
}

/// Fits parameters to a measured time series; exit code 2 on bad input.
pub fn identify(a: &IdentifyArgs<'_>) -> Result<(), u8> {
    use retarder_studies::fit;
    let loaded = crate::simulate::load(a.file, a.sets)?;
    let sc = &loaded.scenario;
    let keys = list(a.fit);
    if keys.is_empty() {
        return Err(input_error(
            "--fit: give the keys to fit, e.g. --fit valve.discharge_coefficient,valve.viscous_friction_n_s_m",
        ));
    }
    let bounds = a
        .bounds
        .iter()
        .map(|b| fit::parse_bounds(b))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| input_error(format!("{e:#}")))?;
    let knobs = fit::knobs(sc, &keys, &bounds).map_err(|e| input_error(format!("{e:#}")))?;
    let columns = a.columns.map(list);
    let data = fit::Measured::read(a.data, columns.as_deref()).map_err(|e| input_error(format!("{e:#}")))?;
    let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "fit".into());
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("identify-{stem}")));
    let mut inputs = loaded.input_files.clone();
    inputs.push(a.data.to_path_buf());
    crate::check_out(&dir, &inputs)?;
    match fit::identify_to(sc, &knobs, &data, &dir) {
        Ok(o) => {
            if !a.quiet {
                for (k, p) in &o.fit.parameters {
                    let se = p
                        .std_error
                        .map_or("undetermined".to_string(), |s| format!("± {}", retarder_io::html::significant(s, 3)));
                    println!(
                        "  {k} = {} {se} [{}] (from {})",
                        retarder_io::html::significant(p.value, 6),
                        p.unit,
                        p.initial
                    );
                }
                println!(
                    "  residual RMS {:.3} of each column's standard deviation; {} runs",
                    o.fit.residual_rms, o.fit.evaluations
                );
                for w in &o.fit.warnings {
                    eprintln!("warning: {w}");
                }
                println!("  wrote {}", o.dir.display());
            }
            Ok(())
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            Err(EXIT_RUN)
        }
    }
}
