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
    pub keep_series: bool,
    pub quiet: bool,
}

fn input_error(msg: impl std::fmt::Display) -> u8 {
    for line in msg.to_string().lines() {
        eprintln!("error: {line}");
    }
    EXIT_INPUT
}

/// A sweep over the set speed starts every run at the base's initial speed (the set speed is
/// the speed to hold, not where the vehicle starts): said, with the way to start each run at
/// its set speed.
fn set_speed_note(plan: &Plan, loaded: &retarder_io::Loaded) -> Option<String> {
    let keys: Vec<&str> = plan.varies.iter().map(|v| v.key.as_str()).collect();
    let set = *keys.iter().find(|k| k.starts_with("control.set_speed_"))?;
    if keys.iter().any(|k| k.starts_with("initial.speed_")) {
        return None;
    }
    let v0 = loaded.scenario.initial.speed_m_s / retarder_core::constants::KMH;
    Some(format!(
        "--vary {set}: every run starts at the base's initial speed, {v0:.0} km/h, and the constant-speed \
         function brings it to its set speed; to start each run at its set speed, vary initial.speed_km_h \
         with the same values and --zip"
    ))
}

/// Runs a sweep; exit code 2 on bad input, before anything runs or is written.
pub fn run(a: &Args<'_>) -> Result<(), u8> {
    let varies = a.vary.iter().map(|v| parse_vary(v)).collect::<Result<Vec<_>, _>>().map_err(input_error)?;
    let plan = Plan::new(varies, a.zip).map_err(input_error)?;
    let shard = a.shard.map(Shard::parse).transpose().map_err(input_error)?.unwrap_or_else(Shard::whole);
    // The scenario must load as it is (with the common overrides).
    let loaded = crate::simulate::load(a.file, a.sets)?;
    if let Some(w) = set_speed_note(&plan, &loaded) {
        eprintln!("warning: {w}");
    }
    let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into());
    let default = if shard.count > 1 {
        format!("sweep-{stem}-{}-of-{}", shard.index, shard.count)
    } else {
        format!("sweep-{stem}")
    };
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(default));
    crate::check_out(&dir, &loaded.input_files)?;
    let spec = SweepSpec {
        file: a.file,
        sets: a.sets,
        plan,
        shard,
        threads: a.threads,
        figures: a.plot.to_vec(),
        keep_series: a.keep_series,
    };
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
                outln!("{} runs, {} failed; wrote {}", o.runs, o.errors, o.dir.display());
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
                outln!("{} runs, {} failed; wrote {}", o.runs, o.errors, o.dir.display());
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
                    outln!(
                        "  {k} = {} {se} [{}] (from {})",
                        retarder_io::html::significant(p.value, 6),
                        p.unit,
                        p.initial
                    );
                }
                outln!(
                    "  residual RMS {:.3} of each column's standard deviation; {} runs",
                    o.fit.residual_rms,
                    o.fit.evaluations
                );
                for w in &o.fit.warnings {
                    eprintln!("warning: {w}");
                }
                outln!("  wrote {}", o.dir.display());
            }
            Ok(())
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            Err(EXIT_RUN)
        }
    }
}

/// What `retarder design` was given.
pub struct DesignArgs<'a> {
    pub file: &'a Path,
    pub also: &'a [PathBuf],
    pub minimize: Option<&'a str>,
    pub maximize: Option<&'a str>,
    pub target: Option<&'a str>,
    pub over: &'a [String],
    pub subject_to: &'a [String],
    pub budget: usize,
    pub sets: &'a [String],
    pub out: Option<PathBuf>,
    pub quiet: bool,
}

/// Optimises bounded parameters for a goal under constraints; exit code 2 on bad input.
pub fn design(a: &DesignArgs<'_>) -> Result<(), u8> {
    use retarder_studies::fit::{self, design::Constraint, design::Goal, design::Problem};
    let goal = match (a.minimize, a.maximize, a.target) {
        (Some(f), None, None) => Goal::Minimize(f.trim().to_string()),
        (None, Some(f), None) => Goal::Maximize(f.trim().to_string()),
        (None, None, Some(t)) => {
            let (f, v) =
                t.split_once('=').ok_or_else(|| input_error(format!("--target {t}: expected FIGURE=VALUE")))?;
            let v: f64 =
                v.trim().parse().map_err(|_| input_error(format!("--target {t}: `{}` is not a number", v.trim())))?;
            Goal::Target(f.trim().to_string(), v)
        }
        _ => return Err(input_error("give one goal: --minimize FIGURE, --maximize FIGURE or --target FIGURE=VALUE")),
    };
    let loaded = crate::simulate::load(a.file, a.sets)?;
    let sc = &loaded.scenario;
    let mut keys = Vec::new();
    let mut bounds = Vec::new();
    for o in a.over {
        let (k, lo, hi) =
            fit::parse_bounds(o).map_err(|e| input_error(format!("{e:#}").replace("--bounds", "--over")))?;
        keys.push(k.clone());
        bounds.push((k, lo, hi));
    }
    if keys.is_empty() {
        return Err(input_error("give the parameters to design: --over KEY=LO:HI (repeat)"));
    }
    let knobs: Vec<fit::Knob> = keys
        .iter()
        .zip(&bounds)
        .map(|(k, (_, lo, hi))| fit::Knob::new(sc, k).and_then(|kn| kn.bounded(*lo, *hi)))
        .collect::<anyhow::Result<_>>()
        .map_err(|e| input_error(format!("--over: {e:#}").replace("--bounds", "--over")))?;
    let constraints = a
        .subject_to
        .iter()
        .map(|c| Constraint::parse(c))
        .collect::<anyhow::Result<Vec<_>>>()
        .map_err(|e| input_error(format!("{e:#}")))?;
    if a.budget < knobs.len() + 2 {
        return Err(input_error(format!(
            "--budget {}: need at least {} runs for {} parameters",
            a.budget,
            knobs.len() + 2,
            knobs.len()
        )));
    }
    // Companion scenarios, named by their file stems.
    let mut also = Vec::new();
    let mut inputs = loaded.input_files.clone();
    for f in a.also {
        let l = crate::simulate::load(f, a.sets)?;
        let name = f.file_stem().map(|s| s.to_string_lossy().replace('.', "_")).unwrap_or_default();
        if also.iter().any(|(n, _): &(String, retarder_core::scenario::Scenario)| *n == name) {
            return Err(input_error(format!("--also {}: two companions named {name}", f.display())));
        }
        inputs.extend(l.input_files);
        also.push((name, l.scenario));
    }
    // The goal's and the constraints' figures must exist in the runs' summaries.
    let run_one = |sc: &retarder_core::scenario::Scenario, file: &Path| {
        retarder_core::sim::run_level(sc, &mut |_| {}).map(|r| r.summary_json()).map_err(|e| {
            eprintln!("error: {}: the scenario does not run: {e}", file.display());
            EXIT_RUN
        })
    };
    let mut summary = run_one(sc, a.file)?;
    for ((name, other), f) in also.iter().zip(a.also) {
        let s = run_one(other, f)?;
        if let Some(m) = summary.as_object_mut() {
            m.insert(name.clone(), s);
        }
    }
    for f in std::iter::once(goal.figure()).chain(constraints.iter().map(|c| c.figure.as_str())) {
        if summary.pointer(&format!("/{}", f.replace('.', "/"))).is_none() {
            return Err(input_error(format!(
                "no figure `{f}` in this level's summary.json (sweep.csv or `retarder schema` lists them)"
            )));
        }
    }
    let stem = a.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "design".into());
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("design-{stem}")));
    crate::check_out(&dir, &inputs)?;
    let problem = Problem { base: sc, also, knobs: &knobs, goal, constraints };
    match fit::design_to(&problem, a.budget, &dir) {
        Ok(o) => {
            if !a.quiet {
                let d = &o.design;
                for (k, v) in &d.best.values {
                    outln!("  {k} = {}", retarder_io::html::significant(*v, 6));
                }
                outln!(
                    "  {} = {} ({}); {} runs{}",
                    problem.goal.figure(),
                    d.best.objective.map_or("—".into(), |v| retarder_io::html::significant(v, 6)),
                    if d.best.feasible { "constraints kept" } else { "NO feasible design found" },
                    d.evaluations,
                    if d.converged { "" } else { ", budget spent" }
                );
                for (name, e) in &o.references {
                    outln!(
                        "  {name}: {} = {} ({})",
                        problem.goal.figure(),
                        e.objective.map_or("—".into(), |v| retarder_io::html::significant(v, 6)),
                        if e.feasible { "constraints kept" } else { "constraints broken" }
                    );
                }
                outln!("  wrote {}", o.dir.display());
            }
            Ok(())
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            Err(EXIT_RUN)
        }
    }
}
