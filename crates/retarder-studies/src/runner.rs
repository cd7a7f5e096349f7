//! Running a study: its scenarios, their outputs, the figure and the summary.

use anyhow::{Context, Result};
use retarder_core::scenario::Scenario;
use retarder_core::sim::{run_level, LevelResult};
use retarder_io::output::Staging;
use retarder_io::write::{write_csv, write_json};
use retarder_plot::{save, Figure};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// A named study.
pub struct Study {
    /// Name used on the command line, e.g. `paper-fig-2.6`.
    pub name: &'static str,
    /// One line saying what it shows.
    pub description: &'static str,
    /// The runs: (label, scenario).
    pub scenarios: fn() -> Vec<(String, Scenario)>,
    /// The figures from the runs, with their file stems (the first is `figure`).
    pub figures: fn(&[(String, LevelResult)]) -> Figures,
    /// Study-specific numbers (the finding).
    pub findings: fn(&[(String, LevelResult)]) -> Value,
}

/// A study's figures, with their file stems.
pub type Figures = Vec<(&'static str, Figure)>;

/// What a study wrote.
pub struct StudyOutput {
    /// The folder.
    pub dir: PathBuf,
    /// The findings.
    pub findings: Value,
}

/// A file-name-safe version of a label.
fn slug(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '-' { c } else { '_' }).collect()
}

/// Runs every scenario of the study and writes `<run>.csv`, `figure.png/svg`, `summary.json`.
pub fn execute(study: &Study, out_dir: &Path) -> Result<StudyOutput> {
    let mut results = Vec::new();
    for (label, sc) in (study.scenarios)() {
        let r = run_level(&sc, &mut |_| {}).with_context(|| format!("study {}: run '{label}'", study.name))?;
        results.push((label, r));
    }
    let stage = Staging::new(out_dir).with_context(|| format!("cannot create {}", out_dir.display()))?;
    for (label, r) in &results {
        let p = stage.file(&format!("{}.csv", slug(label)));
        write_csv(&p, r.series()).with_context(|| format!("cannot write {}", p.display()))?;
    }
    for (stem, fig) in (study.figures)(&results) {
        save(&fig, &stage.file(stem))?;
    }
    let findings = (study.findings)(&results);
    let summary = json!({
        "study": study.name,
        "description": study.description,
        "findings": findings,
        "runs": results.iter().map(|(l, r)| json!({"label": l, "file": format!("{}.csv", slug(l)), "summary": summary_of(r)})).collect::<Vec<_>>(),
    });
    write_json(&stage.file("summary.json"), &summary)?;
    retarder_io::html::write_folder_report(stage.dir(), study.name, &format!("retarder study {}", study.name))?;
    let dir = stage.commit()?;
    Ok(StudyOutput { dir, findings })
}

fn summary_of(r: &LevelResult) -> Value {
    r.summary_json()
}

/// The vehicle-level results of a study (the §2 studies run only that level).
pub fn vehicle_results(results: &[(String, LevelResult)]) -> Vec<(String, retarder_core::sim::RunResult)> {
    results.iter().filter_map(|(l, r)| r.as_vehicle().map(|v| (l.clone(), v.clone()))).collect()
}

/// A panel with one line per run: column `col` over time, scaled by `k`.
pub fn time_panel(results: &[(String, LevelResult)], col: &str, label: &str, k: f64) -> retarder_plot::Panel {
    retarder_plot::Panel {
        y_label: label.into(),
        series: results
            .iter()
            .map(|(l, r)| {
                retarder_plot::Series::new(
                    l.clone(),
                    r.series().column("time_s"),
                    r.series().column(col).iter().map(|v| v * k).collect(),
                )
            })
            .collect(),
        ..Default::default()
    }
}
