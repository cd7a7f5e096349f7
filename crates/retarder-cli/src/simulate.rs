//! `retarder simulate`: load, run, write, summarise.

use crate::progress::Progress;
use crate::{EXIT_INPUT, EXIT_RUN};
use retarder_core::sim::sink::{OutputError, RowSink, Tee};
use retarder_core::sim::{run_checked_into, Discard, Envelope, LevelResult, SimError};
use retarder_io::arrow::ArrowSink;
use retarder_io::output::Staging;
use retarder_io::write::{write_json, write_scenario, CsvSink};
use retarder_io::{load_scenario, Loaded};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Loads and validates, printing errors and warnings; exit code 2 on bad input.
pub fn load(file: &Path, sets: &[String]) -> Result<Loaded, u8> {
    report_load(load_scenario(file, sets))
}

/// The paper's defaults with `--set` overrides, validated as a file would be.
pub fn load_defaults(sets: &[String]) -> Result<Loaded, u8> {
    report_load(retarder_io::load_scenario_str("", "(defaults)", "scenario", Path::new("."), sets))
}

fn report_load(r: Result<Loaded, retarder_io::ScenarioError>) -> Result<Loaded, u8> {
    match r {
        Ok(l) => {
            for w in &l.warnings {
                eprintln!("{w}");
            }
            Ok(l)
        }
        Err(e) => {
            for line in e.to_string().lines() {
                eprintln!("error: {line}");
            }
            Err(EXIT_INPUT)
        }
    }
}

fn fail(msg: impl std::fmt::Display) -> u8 {
    eprintln!("error: {msg}");
    EXIT_RUN
}

fn cannot_write(stage: &Staging, name: &str, e: std::io::Error) -> u8 {
    fail(format!("cannot write {}: {e}", stage.file(name).display()))
}

/// A file format of the time series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// `timeseries.csv`.
    Csv,
    /// `timeseries.arrow` (Arrow IPC file, Feather v2).
    Arrow,
}

/// The time-series files of one run, each fed every row as it comes.
struct SeriesFiles {
    csv: Option<CsvSink>,
    arrow: Option<ArrowSink>,
}

impl SeriesFiles {
    const CSV: &'static str = "timeseries.csv";
    const ARROW: &'static str = "timeseries.arrow";

    fn create(stage: &Staging, formats: &[Format], metadata: &[(&str, &str)]) -> Result<Self, u8> {
        let csv = match formats.contains(&Format::Csv) {
            true => Some(CsvSink::create(&stage.file(Self::CSV)).map_err(|e| cannot_write(stage, Self::CSV, e))?),
            false => None,
        };
        let arrow = match formats.contains(&Format::Arrow) {
            true => Some(
                ArrowSink::create(&stage.file(Self::ARROW), metadata)
                    .map_err(|e| cannot_write(stage, Self::ARROW, e))?,
            ),
            false => None,
        };
        Ok(Self { csv, arrow })
    }

    /// "writing timeseries.csv" and the like, for the progress line.
    fn writing(&self) -> String {
        let names: Vec<&str> = [(self.csv.is_some(), Self::CSV), (self.arrow.is_some(), Self::ARROW)]
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, n)| *n)
            .collect();
        format!("writing {}", names.join(" and "))
    }

    /// Completes every file (the CSV's last blocks, the Arrow file's last batch and footer).
    fn finish(self, stage: &Staging) -> Result<(), u8> {
        if let Some(csv) = self.csv {
            csv.finish().map_err(|e| cannot_write(stage, Self::CSV, e))?;
        }
        if let Some(arrow) = self.arrow {
            arrow.finish().map_err(|e| cannot_write(stage, Self::ARROW, e))?;
        }
        Ok(())
    }
}

impl RowSink for SeriesFiles {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        if let Some(c) = self.csv.as_mut() {
            c.begin(columns)?;
        }
        if let Some(a) = self.arrow.as_mut() {
            a.begin(columns)?;
        }
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), OutputError> {
        if let Some(c) = self.csv.as_mut() {
            c.push(row)?;
        }
        if let Some(a) = self.arrow.as_mut() {
            a.push(row)?;
        }
        Ok(())
    }
}

/// Runs a scenario file: the rows stream into `timeseries.csv` (and/or `timeseries.arrow`) of
/// a staging folder as they are computed (memory does not grow with the run; the figures draw
/// a bounded envelope of the rows), and the folder takes the results' place whole at the end.
pub fn run(
    file: &Path,
    out: Option<PathBuf>,
    sets: &[String],
    plot: bool,
    quiet: bool,
    repeat: u32,
    formats: &[Format],
) -> Result<(), u8> {
    let loaded = load(file, sets)?;
    let sc = &loaded.scenario;
    let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    crate::check_out(&out_dir, &loaded.input_files)?;
    let stage = Staging::with_inputs(&out_dir, &loaded.input_files).map_err(crate::out_error)?;
    let mut command = format!("retarder simulate {}", file.display());
    for set in sets {
        command.push_str(&format!(" --set {set}"));
    }
    let metadata = [
        ("written_by", "retarder"),
        ("version", env!("CARGO_PKG_VERSION")),
        ("scenario", sc.name.as_str()),
        ("command", command.as_str()),
    ];
    let mut files = SeriesFiles::create(&stage, formats, &metadata)?;
    let mut envelope = Envelope::default();
    // Timing runs (--repeat): the same simulation into a sink that keeps nothing.
    let mut fastest = f64::INFINITY;
    // Checked once for every repeat.
    let checked =
        sc.checked().map_err(|i| fail(format!("{}: simulation failed: {}", file.display(), SimError::Invalid(i))))?;
    for _ in 1..repeat {
        let t0 = Instant::now();
        run_checked_into(checked, &mut |_| {}, &mut Discard)
            .map_err(|e| fail(format!("{}: simulation failed: {e}", file.display())))?;
        fastest = fastest.min(t0.elapsed().as_secs_f64());
    }
    let mut progress = Progress::new(quiet, sc.simulation.duration_s);
    let t0 = Instant::now();
    let result = run_checked_into(checked, &mut |f| progress.update(f), &mut Tee { a: &mut files, b: &mut envelope });
    let wall = t0.elapsed().as_secs_f64().min(fastest);
    let mut result = result.map_err(|e| {
        progress.finish();
        fail(format!("{}: simulation failed: {e}", file.display()))
    })?;
    progress.phase(&files.writing());
    files.finish(&stage)?;
    result.set_series(envelope.series());
    if plot {
        progress.phase("drawing the figures");
    }
    let written = write_outputs(stage, &out_dir, &loaded, &result, wall, plot, &command);
    progress.finish();
    written.map_err(fail)?;
    for a in result.alerts() {
        eprintln!("warning: {a}");
    }
    if !quiet {
        out!("{}", result.report(wall));
        outln!("  wrote {}", out_dir.display());
    }
    Ok(())
}

fn write_outputs(
    stage: Staging,
    dir: &Path,
    loaded: &Loaded,
    r: &LevelResult,
    wall_s: f64,
    plot: bool,
    command: &str,
) -> anyhow::Result<()> {
    use anyhow::Context;
    let summary = r.summary_file(wall_s, loaded.warnings.clone());
    write_json(&stage.file("summary.json"), &summary).context("cannot write summary.json")?;
    write_scenario(&stage.file("scenario.json"), &loaded.scenario).context("cannot write scenario.json")?;
    if plot {
        for (file, fig) in retarder_plot::figures(r, &loaded.scenario.name) {
            retarder_plot::save(&fig, &stage.file(file))?;
        }
    }
    let verdict = summary.get("verdict").and_then(|v| v.as_str()).map(str::to_string);
    let verdict_class = summary.get("verdict_class").and_then(|v| v.as_str()).map(str::to_string);
    let page = retarder_io::html::Page {
        title: loaded.scenario.name.clone(),
        command: command.to_string(),
        verdict,
        verdict_class,
        lines: r
            .report(wall_s)
            .lines()
            .skip(1)
            .filter(|l| !l.trim_start().starts_with("verdict:"))
            .map(str::to_string)
            .collect(),
        warnings: summary
            .get("warnings")
            .and_then(|w| w.as_array())
            .map(|w| w.iter().filter_map(|x| x.as_str().map(str::to_string)).collect())
            .unwrap_or_default(),
        summary: Some(summary),
        parameters: serde_json::to_value(retarder_core::params::to_value(&loaded.scenario)).ok(),
    };
    retarder_io::html::write_report(stage.dir(), &page).context("cannot write report.html")?;
    stage.commit().with_context(|| format!("cannot move results into {}", dir.display()))?;
    Ok(())
}
