//! Defining the brake's parameters from data: `retarder identify` fits parameters to a
//! measured time series (docs/identify.md).

pub mod dense;
pub mod identify;
pub mod knob;

pub use identify::{identify, Fit, Measured};
pub use knob::Knob;

use anyhow::{Context, Result};
use retarder_core::scenario::Scenario;
use retarder_io::output::Staging;
use retarder_plot::{save, Figure, Panel, Series};
use std::path::{Path, PathBuf};

/// Parses `--bounds KEY=LO:HI`.
pub fn parse_bounds(arg: &str) -> Result<(String, f64, f64)> {
    let err = || anyhow::anyhow!("--bounds {arg}: expected KEY=LO:HI, e.g. valve.discharge_coefficient=0.5:0.95");
    let (k, r) = arg.split_once('=').ok_or_else(err)?;
    let (lo, hi) = r.split_once(':').ok_or_else(err)?;
    let lo: f64 = lo.trim().parse().map_err(|_| err())?;
    let hi: f64 = hi.trim().parse().map_err(|_| err())?;
    Ok((k.trim().to_string(), lo, hi))
}

/// The knobs of `keys` in `sc`, narrowed by `bounds`.
pub fn knobs(sc: &Scenario, keys: &[String], bounds: &[(String, f64, f64)]) -> Result<Vec<Knob>> {
    for (k, _, _) in bounds {
        if !keys.contains(k) {
            anyhow::bail!("--bounds {k}: the key is not among --fit");
        }
    }
    keys.iter()
        .map(|k| {
            let knob = Knob::new(sc, k).with_context(|| format!("--fit {k}"))?;
            if knob.integer {
                anyhow::bail!("--fit {k}: a whole-number parameter cannot be fitted by least squares (sweep it)");
            }
            match bounds.iter().find(|b| &b.0 == k) {
                Some((_, lo, hi)) => knob.bounded(*lo, *hi),
                None => Ok(knob),
            }
        })
        .collect()
}

/// What `identify_to` wrote.
pub struct IdentifyOutput {
    /// The folder.
    pub dir: PathBuf,
    /// The fit.
    pub fit: Fit,
}

/// Fits and writes `fit.json`, `fit.csv` (measured, model and residual per column), the
/// figures and the report into `out_dir`.
pub fn identify_to(sc: &Scenario, knobs: &[Knob], data: &Measured, out_dir: &Path) -> Result<IdentifyOutput> {
    let (fit, fitted) = identify(sc, knobs, data)?;
    let model = identify::model_at(&fitted, data);
    let stage = Staging::new(out_dir)?;
    retarder_io::write::write_json(&stage.file("fit.json"), &fit)?;
    let mut csv = String::from("time_s");
    for (name, _) in &data.columns {
        csv.push_str(&format!(",{name}_measured,{name}_model,{name}_residual"));
    }
    csv.push('\n');
    for (i, t) in data.time_s.iter().enumerate() {
        csv.push_str(&t.to_string());
        for ((_, y), (_, m)) in data.columns.iter().zip(&model) {
            csv.push_str(&format!(",{},{},{}", y[i], m[i], m[i] - y[i]));
        }
        csv.push('\n');
    }
    std::fs::write(stage.file("fit.csv"), csv)?;
    let unit = |name: &str| match retarder_io::html::unit_of(name) {
        "" => "-".to_string(),
        u => u.to_string(),
    };
    let fit_panels = data
        .columns
        .iter()
        .zip(&model)
        .map(|((name, y), (_, m))| Panel {
            y_label: format!("{name} [{}]", unit(name)),
            series: vec![
                Series::new("measured", data.time_s.clone(), y.clone()),
                Series::dashed("model, fitted", data.time_s.clone(), m.clone()),
            ],
            ..Default::default()
        })
        .collect();
    let values: Vec<String> = fit
        .parameters
        .iter()
        .map(|(k, p)| match p.std_error {
            Some(s) => format!(
                "{k} = {} ± {}",
                retarder_io::html::significant(p.value, 5),
                retarder_io::html::significant(s, 2)
            ),
            None => format!("{k} = {} (undetermined)", retarder_io::html::significant(p.value, 5)),
        })
        .collect();
    save(
        &Figure {
            title: format!("{}: the fitted model against the measurement", sc.name),
            note: values.join(", "),
            x_label: "time [s]".into(),
            panels: fit_panels,
            ..Default::default()
        },
        &stage.file("fit"),
    )?;
    let residual_panels = data
        .columns
        .iter()
        .zip(&model)
        .map(|((name, y), (_, m))| Panel {
            y_label: format!("{name} residual [{}]", unit(name)),
            series: vec![Series::new("", data.time_s.clone(), m.iter().zip(y).map(|(a, b)| a - b).collect())],
            ..Default::default()
        })
        .collect();
    save(
        &Figure {
            title: format!("{}: residuals (model − measured)", sc.name),
            note: format!(
                "RMS {} of each column's standard deviation",
                retarder_io::html::significant(fit.residual_rms, 3)
            ),
            x_label: "time [s]".into(),
            panels: residual_panels,
            ..Default::default()
        },
        &stage.file("residuals"),
    )?;
    let page = retarder_io::html::Page {
        title: format!("{}: identification", sc.name),
        command: "retarder identify".into(),
        verdict: Some(values.join(", ")),
        warnings: fit.warnings.clone(),
        summary: serde_json::to_value(&fit).ok(),
        ..Default::default()
    };
    retarder_io::html::write_report(stage.dir(), &page)?;
    let dir = stage.commit()?;
    Ok(IdentifyOutput { dir, fit })
}
