//! `retarder capability`: the retarding chart of a scenario's vehicle and brake, as a table,
//! a figure and a summary (retarder_core::capability has the physics).

use anyhow::Result;
use retarder_core::capability::heat::ONE_MINUTE_S;
use retarder_core::capability::{chart, ChartRow, GearCase, Horizons};
use retarder_core::constants::KMH;
use retarder_core::retarder::Mounting;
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

/// One horizon: its column prefix, its name in the figure and the table, its value.
type Horizon = (&'static str, &'static str, fn(&Horizons) -> f64);

/// The chart's three horizons.
const HORIZONS: [Horizon; 3] = [
    ("short_term", "short term", |h| h.short_term),
    ("one_minute", "1 min", |h| h.one_minute),
    ("sustained", "sustained", |h| h.sustained),
];

/// Computes and writes the chart of `base` from 2.5 km/h to `max_km_h` into `out_dir`.
pub fn capability(base: &Scenario, max_km_h: f64, out_dir: &Path) -> Result<CapabilityOutput> {
    let speeds: Vec<f64> =
        (1..).map(|k| 2.5 * k as f64).take_while(|&s| s <= max_km_h + 1e-9).map(|s| s * KMH).collect();
    let rows = chart(base, &speeds);
    let stage = Staging::new(out_dir)?;
    std::fs::write(stage.file("capability.csv"), table(base, &rows))?;
    save(&figure(base, &rows), &stage.file("capability"))?;
    write_json(
        &stage.file("summary.json"),
        &json!({
            "scenario": base.name,
            "sustained_power_w": base.thermal.sustained_power_w(),
            "one_minute_s": ONE_MINUTE_S,
            "rows": rows,
        }),
    )?;
    let report = terminal_table(base, &rows);
    retarder_io::html::write_folder_report(
        stage.dir(),
        &format!("{}: retarding capability", base.name),
        "retarder capability",
    )?;
    let dir = stage.commit()?;
    Ok(CapabilityOutput { dir, report, rows })
}

/// Whether the retarder brakes in neutral (on the propeller shaft).
fn brakes_in_neutral(sc: &Scenario) -> bool {
    sc.retarder.mounting == Mounting::Secondary
}

/// Whether the brakes' torques depend on the gear: an engine brake (its torque, and its heat
/// against the retarder's), or a primary retarder.
fn torques_by_gear(sc: &Scenario) -> bool {
    sc.engine_brake.fitted() || !brakes_in_neutral(sc)
}

/// capability.csv: one row per speed; an empty cell where a gear is outside its engine-speed
/// range. Descents positive downhill, as the chart and the terminal's table show them.
fn table(sc: &Scenario, rows: &[ChartRow]) -> String {
    let gears = sc.vehicle.gearbox.ratios.len();
    let by_gear = torques_by_gear(sc);
    let mut csv = String::from("speed_km_h,propshaft_speed_rad_s");
    for (key, _, _) in HORIZONS {
        write!(csv, ",{key}_torque_nm").unwrap();
    }
    for (key, _, _) in HORIZONS {
        write!(csv, ",{key}_descent_percent").unwrap();
    }
    for g in 1..=gears {
        for (key, _, _) in HORIZONS {
            write!(csv, ",{key}_descent_gear{g}_percent").unwrap();
        }
        if by_gear {
            for (key, _, _) in HORIZONS {
                write!(csv, ",{key}_torque_gear{g}_nm").unwrap();
            }
            if sc.engine_brake.fitted() {
                write!(csv, ",engine_brake_torque_gear{g}_nm").unwrap();
            }
        }
    }
    csv.push('\n');
    for r in rows {
        write!(csv, "{},{}", r.speed_km_h, r.propshaft_speed_rad_s).unwrap();
        for (_, _, of) in HORIZONS {
            write!(csv, ",{}", of(&r.neutral.retarder_torque_nm)).unwrap();
        }
        for (_, _, of) in HORIZONS {
            write!(csv, ",{}", descent(of(&r.neutral.grade_percent))).unwrap();
        }
        for g in &r.gears {
            let cells = 3 + if by_gear { 3 + usize::from(sc.engine_brake.fitted()) } else { 0 };
            let Some(c) = g else {
                csv.push_str(&",".repeat(cells));
                continue;
            };
            for (_, _, of) in HORIZONS {
                write!(csv, ",{}", descent(of(&c.grade_percent))).unwrap();
            }
            if by_gear {
                for (_, _, of) in HORIZONS {
                    write!(csv, ",{}", of(&c.retarder_torque_nm)).unwrap();
                }
                if sc.engine_brake.fitted() {
                    write!(csv, ",{}", c.engine_brake_torque_nm).unwrap();
                }
            }
        }
        csv.push('\n');
    }
    csv
}

/// The figure: descent held over speed (the retarder alone in neutral, the best gear with every
/// brake, each gear's sustained line), and the brakes' powers.
fn figure(sc: &Scenario, rows: &[ChartRow]) -> Figure {
    let gears = sc.vehicle.gearbox.ratios.len();
    let x: Vec<f64> = rows.iter().map(|r| r.speed_km_h).collect();
    let mut grade = Panel { y_label: "steepest descent held [%]".into(), ..Default::default() };
    let mut power = Panel { y_label: "braking power [kW]".into(), ..Default::default() };
    let kw = |r: &ChartRow, t: f64| t * r.propshaft_speed_rad_s / 1000.0;
    if brakes_in_neutral(sc) {
        for (k, (_, name, of)) in HORIZONS.iter().enumerate() {
            grade.series.push(
                Series::new(
                    format!("retarder alone, {name}"),
                    x.clone(),
                    rows.iter().map(|r| descent(of(&r.neutral.grade_percent))).collect(),
                )
                .coloured(k),
            );
        }
    }
    // The best gear's case at each speed where some gear is in range.
    let best: Vec<(f64, &ChartRow, &GearCase)> =
        rows.iter().filter_map(|r| r.best_gear().map(|(_, c)| (r.speed_km_h, r, c))).collect();
    let bx: Vec<f64> = best.iter().map(|b| b.0).collect();
    if torques_by_gear(sc) {
        for (k, (_, name, of)) in HORIZONS.iter().enumerate().take(2) {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|r| r.best_gear_by(of).map(|(_, c)| (r.speed_km_h, descent(of(&c.grade_percent)))))
                .collect();
            if pts.len() >= 2 {
                grade.series.push(
                    Series::new(
                        format!("every brake, best gear, {name}"),
                        pts.iter().map(|p| p.0).collect(),
                        pts.iter().map(|p| p.1).collect(),
                    )
                    .coloured(k + 3),
                );
            }
        }
    }
    for g in 1..=gears {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| r.gears[g - 1].map(|c| (r.speed_km_h, descent(c.grade_percent.sustained))))
            .collect();
        if pts.len() >= 2 {
            let with = if sc.engine_brake.fitted() { "engine drag and brake" } else { "engine drag" };
            grade.series.push(
                Series::dashed(
                    format!("sustained + {with}, gear {g}"),
                    pts.iter().map(|p| p.0).collect(),
                    pts.iter().map(|p| p.1).collect(),
                )
                .in_family(g - 1, gears),
            );
        }
    }
    // Powers: the retarder's in neutral on the propeller shaft, else in the best gear.
    let (px, cases): (Vec<f64>, Vec<(&ChartRow, &GearCase)>) = if brakes_in_neutral(sc) {
        (x.clone(), rows.iter().map(|r| (r, &r.neutral)).collect())
    } else {
        (bx.clone(), best.iter().map(|b| (b.1, b.2)).collect())
    };
    let (what, at) = if brakes_in_neutral(sc) { ("retarder alone", "") } else { ("retarder", ", best gear") };
    for (k, (_, name, of)) in HORIZONS.iter().enumerate() {
        power.series.push(
            Series::new(
                format!("{what}, {name}{at}"),
                px.clone(),
                cases.iter().map(|(r, c)| kw(r, of(&c.retarder_torque_nm))).collect(),
            )
            .coloured(k),
        );
    }
    if sc.engine_brake.fitted() && best.len() >= 2 {
        power.series.push(
            Series::new(
                "engine brake, full stage, best gear",
                bx,
                best.iter().map(|b| kw(b.1, b.2.engine_brake_torque_nm)).collect(),
            )
            .coloured(3),
        );
    }
    Figure {
        title: format!("{}: retarding chart", sc.name),
        x_label: "speed [km/h]".into(),
        panels: vec![grade, power],
        ..Default::default()
    }
}

/// The terminal's table at every 10 km/h.
fn terminal_table(sc: &Scenario, rows: &[ChartRow]) -> String {
    let sustained_kw = sc.thermal.sustained_power_w() / 1000.0;
    let mut report = format!(
        "Retarding chart of {} (steepest descent held at a steady speed [%]; 1 min: from the initial \
         temperatures without derating; the coolant takes {sustained_kw:.0} kW for ever):\n",
        sc.name
    );
    let _ = writeln!(
        report,
        "  speed [km/h]   retarder alone: short term   1 min   sustained   every brake, best gear: short term   1 min   sustained"
    );
    let cell = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{:.1}", descent(v)));
    for r in rows.iter().filter(|r| (r.speed_km_h / 10.0).fract().abs() < 1e-9) {
        let alone = brakes_in_neutral(sc).then_some(&r.neutral.grade_percent);
        let best = |of: fn(&Horizons) -> f64| r.best_gear_by(of).map(|(_, c)| of(&c.grade_percent));
        let gear = r.best_gear().map_or(String::new(), |(g, _)| format!(" (gear {g})"));
        let _ = writeln!(
            report,
            "  {:>12.0}   {:>26}   {:>5}   {:>9}   {:>34}   {:>5}   {:>9}{gear}",
            r.speed_km_h,
            cell(alone.map(|h| h.short_term)),
            cell(alone.map(|h| h.one_minute)),
            cell(alone.map(|h| h.sustained)),
            cell(best(HORIZONS[0].2)),
            cell(best(HORIZONS[1].2)),
            cell(best(HORIZONS[2].2)),
        );
    }
    report
}
