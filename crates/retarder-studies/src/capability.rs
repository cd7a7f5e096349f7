//! `retarder capability`: the retarding chart of a scenario's vehicle and brake, as a table,
//! a figure and a summary (retarder_core::capability has the physics).

use anyhow::Result;
use retarder_core::capability::{chart, ChartRow};
use retarder_core::constants::KMH;
use retarder_core::scenario::Scenario;
use retarder_io::output::Staging;
use retarder_io::write::write_json;
use retarder_plot::{save, Figure, Panel, Series};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `retarder capability` wrote.
#[derive(Debug, Clone)]
pub struct CapabilityOutput {
    /// Folder written.
    pub dir: PathBuf,
    /// The printable table.
    pub report: String,
    /// The chart.
    pub rows: Vec<ChartRow>,
}

/// Descent held as a positive number for the figure and the table [%].
fn descent(grade: f64) -> f64 {
    -grade
}

/// Computes and writes the chart of `base` from 5 km/h to `max_km_h` into `out_dir`.
pub fn capability(base: &Scenario, max_km_h: f64, out_dir: &Path) -> Result<CapabilityOutput> {
    // The chart is the secondary retarder's alone on the coolant's sustained power; what it
    // would need of the other brakes is not in it yet (docs/brakes.md, "Not yet in the model").
    let unsupported = [
        (base.engine_brake.fitted(), "engine_brake.kind: an engine brake"),
        (base.retarder_oil.lumped, "retarder_oil.model: the retarder's oil lump"),
        (
            base.retarder.mounting != retarder_core::retarder::Mounting::Secondary,
            "retarder.mounting: a primary retarder",
        ),
    ];
    if let Some((_, what)) = unsupported.iter().find(|(yes, _)| *yes) {
        anyhow::bail!(
            "{what} is not in the retarding chart yet (it charts a secondary retarder on the coolant's sustained \
             power); simulate the descent instead (retarder simulate), or chart the scenario without it"
        );
    }
    let speeds: Vec<f64> =
        (1..).map(|k| 2.5 * k as f64).take_while(|&s| s <= max_km_h + 1e-9).map(|s| s * KMH).collect();
    let rows = chart(base, &speeds);
    let gears = base.vehicle.gearbox.ratios.len();
    let stage = Staging::new(out_dir)?;
    // Table: one row per speed; an empty cell where a gear is outside its engine-speed range.
    // Descents, positive downhill, as the chart and the terminal's table show them.
    let mut csv = String::from(
        "speed_km_h,propshaft_speed_rad_s,short_term_torque_nm,sustained_torque_nm,short_term_descent_percent,sustained_descent_percent",
    );
    for g in 1..=gears {
        write!(csv, ",short_term_descent_gear{g}_percent,sustained_descent_gear{g}_percent").unwrap();
    }
    csv.push('\n');
    for r in &rows {
        write!(
            csv,
            "{},{},{},{},{},{}",
            r.speed_km_h,
            r.propshaft_speed_rad_s,
            r.short_term_torque_nm,
            r.sustained_torque_nm,
            descent(r.short_term_grade_percent),
            descent(r.sustained_grade_percent)
        )
        .unwrap();
        for g in &r.gears {
            match g {
                Some((a, b)) => write!(csv, ",{},{}", descent(*a), descent(*b)).unwrap(),
                None => csv.push_str(",,"),
            }
        }
        csv.push('\n');
    }
    std::fs::write(stage.file("capability.csv"), &csv)?;
    // Figure: descent held over speed, and the torques.
    let x: Vec<f64> = rows.iter().map(|r| r.speed_km_h).collect();
    let mut grade = Panel {
        y_label: "steepest descent held [%]".into(),
        series: vec![
            Series::new(
                "retarder, short term",
                x.clone(),
                rows.iter().map(|r| descent(r.short_term_grade_percent)).collect(),
            ),
            Series::new(
                "retarder, sustained (coolant)",
                x.clone(),
                rows.iter().map(|r| descent(r.sustained_grade_percent)).collect(),
            ),
        ],
        ..Default::default()
    };
    for g in 1..=gears {
        let pts: Vec<(f64, f64)> =
            rows.iter().filter_map(|r| r.gears[g - 1].map(|(_, sust)| (r.speed_km_h, descent(sust)))).collect();
        if pts.len() >= 2 {
            grade.series.push(
                Series::dashed(
                    format!("sustained + engine drag, gear {g}"),
                    pts.iter().map(|p| p.0).collect(),
                    pts.iter().map(|p| p.1).collect(),
                )
                .in_family(g - 1, gears),
            );
        }
    }
    let torque = Panel {
        y_label: "retarder torque [N m]".into(),
        series: vec![
            Series::new("short term", x.clone(), rows.iter().map(|r| r.short_term_torque_nm).collect()),
            Series::new("sustained", x.clone(), rows.iter().map(|r| r.sustained_torque_nm).collect()),
        ],
        ..Default::default()
    };
    let fig = Figure {
        title: format!("{}: retarding chart", base.name),
        x_label: "speed [km/h]".into(),
        panels: vec![grade, torque],
        ..Default::default()
    };
    save(&fig, &stage.file("capability"))?;
    let sustained_kw = base.thermal.sustained_power_w() / 1000.0;
    write_json(
        &stage.file("summary.json"),
        &json!({
            "scenario": base.name,
            "sustained_power_w": base.thermal.sustained_power_w(),
            "rows": rows,
        }),
    )?;
    let mut report = format!(
        "Retarding chart of {} (steepest descent held at a steady speed [%]; sustained: at most {sustained_kw:.0} kW into the coolant):\n",
        base.name
    );
    let _ = writeln!(report, "  speed [km/h]   short term   sustained   best gear, sustained with engine drag");
    for r in rows.iter().filter(|r| (r.speed_km_h / 10.0).fract().abs() < 1e-9) {
        let best = r
            .gears
            .iter()
            .enumerate()
            .filter_map(|(g, x)| x.map(|(_, s)| (g + 1, s)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("—".to_string(), |(g, s)| format!("{:.1} (gear {g})", descent(s)));
        let _ = writeln!(
            report,
            "  {:>12.0}   {:>10.1}   {:>9.1}   {best}",
            r.speed_km_h,
            descent(r.short_term_grade_percent),
            descent(r.sustained_grade_percent)
        );
    }
    retarder_io::html::write_folder_report(
        stage.dir(),
        &format!("{}: retarding capability", base.name),
        "retarder capability",
    )?;
    let dir = stage.commit()?;
    Ok(CapabilityOutput { dir, report, rows })
}
