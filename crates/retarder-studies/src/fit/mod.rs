//! Defining the brake's parameters from data: `retarder identify` fits parameters to a
//! measured time series (docs/identify.md).

pub mod dense;
pub mod design;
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
    let unit = retarder_io::html::unit_or_dash;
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

/// What `design_to` wrote.
pub struct DesignOutput {
    /// The folder.
    pub dir: PathBuf,
    /// The result.
    pub design: design::Design,
    /// The paper's designs evaluated alike (valve and brake levels).
    pub references: Vec<(String, design::Evaluated)>,
}

/// Designs and writes `design.json` (`best`, `start`, `references`, `evaluations`), the
/// report into `out_dir`. At the valve and brake levels the paper's two port designs (circular
/// holes, 4 mm rectangular slots; the other parameters as in the scenario) are evaluated
/// alike for comparison.
pub fn design_to(problem: &design::Problem<'_>, budget: usize, out_dir: &Path) -> Result<DesignOutput> {
    use retarder_core::pneumatics::PortShape;
    use retarder_core::scenario::ModelLevel;
    let result = design::design(problem, budget)?;
    let mut references = Vec::new();
    if matches!(problem.base.level, ModelLevel::Valve | ModelLevel::Brake) {
        for (name, shape) in [
            ("the paper's circular holes", PortShape::Circular),
            ("the paper's rectangular slots (4 mm)", PortShape::Rectangular { slot_width_m: 0.004 }),
        ] {
            let mut sc = problem.base.clone();
            sc.valve.ports.shape = shape.clone();
            let values: Vec<f64> = problem.knobs.iter().map(|k| k.get(&sc)).collect();
            let tweak = move |o: &mut Scenario| o.valve.ports.shape = shape.clone();
            references.push((name.to_string(), problem.evaluate_with(&sc, &values, &tweak)));
        }
    }
    let stage = Staging::new(out_dir)?;
    let goal = match &problem.goal {
        design::Goal::Minimize(f) => format!("minimize {f}"),
        design::Goal::Maximize(f) => format!("maximize {f}"),
        design::Goal::Target(f, v) => format!("{f} as close as possible to {v}"),
    };
    let json = serde_json::json!({
        "goal": goal,
        "subject_to": problem.constraints,
        "best": result.best,
        "start": result.start,
        "evaluations": result.evaluations,
        "converged": result.converged,
        "references": references.iter().map(|(n, e)| serde_json::json!({"name": n, "design": e})).collect::<Vec<_>>(),
    });
    retarder_io::write::write_json(&stage.file("design.json"), &json)?;
    let best: Vec<String> =
        result.best.values.iter().map(|(k, v)| format!("{k} = {}", retarder_io::html::significant(*v, 5))).collect();
    let page = retarder_io::html::Page {
        title: format!("{}: design", problem.base.name),
        command: "retarder design".into(),
        verdict: Some(format!(
            "{goal}: {} → {} ({}, {} runs)",
            best.join(", "),
            result.best.objective.map_or("—".into(), |v| retarder_io::html::significant(v, 5)),
            if result.best.feasible { "every constraint kept" } else { "NO design found that keeps the constraints" },
            result.evaluations
        )),
        summary: Some(json),
        ..Default::default()
    };
    retarder_io::html::write_report(stage.dir(), &page)?;
    let dir = stage.commit()?;
    Ok(DesignOutput { dir, design: result, references })
}
