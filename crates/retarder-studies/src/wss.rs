//! `retarder wss`: the weight-specific speed table of a descent (docs/wss.md), as a table, a
//! summary, a sign and a report page (retarder_core::wss has the physics).

use anyhow::{bail, Result};
use retarder_core::route::RouteProfile;
use retarder_core::scenario::Scenario;
use retarder_core::wss::{row, Method, Stretch, WssRow};
use retarder_io::output::Staging;
use retarder_io::write::write_json;
use retarder_plot::{save_sign, Sign};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Pieces a sine route is cut into [m].
const SINE_PIECE_M: f64 = 10.0;

/// What `retarder wss` wrote.
#[derive(Debug, Clone)]
pub struct WssOutput {
    /// Folder written.
    pub dir: PathBuf,
    /// The printable table.
    pub report: String,
    /// The rows, one per mass.
    pub rows: Vec<WssTableRow>,
}

/// A row of the table: the mass's figures, and without the retarder (vehicle method).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WssTableRow {
    /// The figures with every brake the scenario fits.
    #[serde(flatten)]
    pub row: WssRow,
    /// The highest safe speed without the retarder [km/h] (vehicle method; None with GSRS's).
    pub max_safe_speed_without_retarder_km_h: Option<f64>,
}

/// The descent: one stretch of `grade_percent` (its magnitude: a downgrade) over `length_km`,
/// or the scenario's route (its segments to its end; a sine cut into 10 m pieces).
pub fn stretches(sc: &Scenario, grade_percent: Option<f64>, length_km: Option<f64>) -> Result<Vec<Stretch>> {
    match (grade_percent, length_km) {
        (Some(g), Some(l)) => {
            if !(g.is_finite() && l.is_finite() && l > 0.0) {
                bail!("--grade-percent and --length-km: expected a finite grade and a length > 0 km, got {g} % and {l} km");
            }
            Ok(vec![Stretch { length_m: 1000.0 * l, grade_percent: -g.abs() }])
        }
        (Some(_), None) | (None, Some(_)) => {
            bail!("--grade-percent and --length-km go together: give both, or neither (the scenario's route)")
        }
        (None, None) => {
            let r = &sc.route;
            let end = r.length_m.unwrap_or_else(|| r.own_length());
            if !end.is_finite() {
                bail!(
                    "route: the scenario's route has no end (a constant or sine grade without route.length_m): give \
                     route.length_m, or --grade-percent and --length-km"
                );
            }
            Ok(match &r.profile {
                RouteProfile::Segments { segments } => segments
                    .iter()
                    .filter(|s| s.start_m < end)
                    .map(|s| Stretch { length_m: s.end_m().min(end) - s.start_m, grade_percent: s.grade_percent })
                    .chain(
                        segments
                            .last()
                            .filter(|s| s.end_m() < end)
                            .map(|s| Stretch { length_m: end - s.end_m(), grade_percent: s.grade_percent }),
                    )
                    .collect(),
                RouteProfile::Sine { .. } => {
                    let n = (end / SINE_PIECE_M).ceil() as usize;
                    (0..n)
                        .map(|k| {
                            let (a, b) = (k as f64 * SINE_PIECE_M, ((k + 1) as f64 * SINE_PIECE_M).min(end));
                            Stretch { length_m: b - a, grade_percent: r.grade_at(0.5 * (a + b)) }
                        })
                        .collect()
                }
            })
        }
    }
}

/// The masses a table rates when none are given: 50, 62.5, 75, 87.5 and 100 % of the
/// scenario's `vehicle.mass_kg` [kg].
pub fn default_masses(sc: &Scenario) -> Vec<f64> {
    [0.5, 0.625, 0.75, 0.875, 1.0].iter().map(|f| f * sc.vehicle.mass_kg).collect()
}

/// The descent's horizontal length [m].
fn length_m(stretches: &[Stretch]) -> f64 {
    stretches.iter().map(|s| s.length_m).sum()
}

/// The table: one row per scenario (each with its mass), sorted by mass.
pub fn table(masses: &[Scenario], stretches: &[Stretch], method: Method, speed_limit_km_h: f64) -> Vec<WssTableRow> {
    let mut rows: Vec<WssTableRow> = masses
        .iter()
        .map(|sc| WssTableRow {
            row: row(sc, method, stretches, speed_limit_km_h, true),
            max_safe_speed_without_retarder_km_h: (method == Method::Vehicle)
                .then(|| row(sc, method, stretches, speed_limit_km_h, false).max_safe_speed_km_h),
        })
        .collect();
    rows.sort_by(|a, b| a.row.mass_kg.total_cmp(&b.row.mass_kg));
    rows
}

/// The CSV of the rows.
fn csv_of(rows: &[WssTableRow]) -> String {
    let mut out = String::from(
        "mass_kg,max_safe_speed_km_h,posted_speed_km_h,posted_speed_mph,brake_temperature_c,limit_temperature_c,\
         retarder_share,emergency_stop_k,engine_brake_share,speed_limited,gear,max_safe_speed_without_retarder_km_h\n",
    );
    for r in rows {
        let w = &r.row;
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            w.mass_kg,
            w.max_safe_speed_km_h,
            w.posted_speed_km_h,
            w.posted_speed_mph,
            w.brake_temperature_c,
            w.limit_temperature_c,
            w.retarder_share,
            w.emergency_stop_k,
            w.engine_brake_share,
            w.speed_limited,
            w.gear,
            r.max_safe_speed_without_retarder_km_h.map_or(String::new(), |v| v.to_string()),
        )
        .unwrap();
    }
    out
}

fn tonnes(m: f64) -> String {
    let t = m / 1000.0;
    if (t - t.round()).abs() < 1e-9 {
        format!("{t:.0} t")
    } else {
        format!("{t:.1} t")
    }
}

/// The sign: a band per mass, "up to" the first, then between neighbours.
fn sign_of(name: &str, stretches: &[Stretch], method: Method, rows: &[WssTableRow]) -> Sign {
    let length_km = length_m(stretches) / 1000.0;
    let drop: f64 = stretches.iter().map(|s| -s.grade_percent / 100.0 * s.length_m).sum();
    let grade = 100.0 * drop / (1000.0 * length_km);
    let bands = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let band = if k == 0 {
                format!("up to {}", tonnes(r.row.mass_kg))
            } else {
                format!("{}–{}", tonnes(rows[k - 1].row.mass_kg).trim_end_matches(" t"), tonnes(r.row.mass_kg))
            };
            (band, format!("{:.0} km/h", r.row.posted_speed_km_h))
        })
        .collect();
    let how = match method {
        Method::Gsrs => "the GSRS procedure",
        Method::Vehicle => "its brakes, the GSRS law",
    };
    Sign {
        heading: vec!["TRUCKS".into(), format!("{grade:.1} % GRADE  {length_km:.1} km")],
        bands,
        footer: format!("{name}: {how}; safe speeds rounded down to 10 km/h"),
    }
}

/// Computes and writes the table of `masses` (the scenario at each mass) on `stretches`.
pub fn wss(
    name: &str,
    masses: &[Scenario],
    stretches: &[Stretch],
    method: Method,
    speed_limit_km_h: f64,
    out_dir: &Path,
) -> Result<WssOutput> {
    let rows = table(masses, stretches, method, speed_limit_km_h);
    let stage = Staging::new(out_dir)?;
    std::fs::write(stage.file("wss.csv"), csv_of(&rows))?;
    let verdict = rows
        .iter()
        .map(|r| {
            let w = &r.row;
            let without = r
                .max_safe_speed_without_retarder_km_h
                .map_or(String::new(), |v| format!(", {v:.1} km/h without the retarder"));
            let limited = if w.speed_limited { " (the speed limit)" } else { "" };
            format!(
                "{}: {:.1} km/h{limited}, posted {:.0} km/h{without}",
                tonnes(w.mass_kg),
                w.max_safe_speed_km_h,
                w.posted_speed_km_h
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let summary = json!({
        "verdict": format!("safe descent speeds: {verdict}"),
        "scenario": name,
        "method": method,
        "speed_limit_km_h": speed_limit_km_h,
        "length_m": length_m(stretches),
        "rows": rows,
    });
    // summary.json for the report page (its verdict line and figures), wss.json the table.
    write_json(&stage.file("summary.json"), &summary)?;
    write_json(
        &stage.file("wss.json"),
        &json!({
            "scenario": name,
            "method": method,
            "speed_limit_km_h": speed_limit_km_h,
            "length_m": length_m(stretches),
            "stretches": stretches.len(),
            "limit_temperature_c": retarder_core::wss::limit_temperature_c(),
            "initial_brake_temperature_c": retarder_core::thermal::gsrs::f_to_c(150.0),
            "rows": rows,
        }),
    )?;
    save_sign(&sign_of(name, stretches, method, &rows), &stage.file("wss_sign"))?;
    let report = terminal_table(name, method, length_m(stretches), &rows);
    retarder_io::html::write_folder_report(stage.dir(), &format!("{name}: weight-specific speeds"), "retarder wss")?;
    let dir = stage.commit()?;
    Ok(WssOutput { dir, report, rows })
}

fn terminal_table(name: &str, method: Method, length_m: f64, rows: &[WssTableRow]) -> String {
    let mut s = String::new();
    let how = match method {
        Method::Gsrs => "GSRS's procedure (its drag and 63.3 hp engine brake)",
        Method::Vehicle => "the scenario's vehicle and endurance brakes, the GSRS brake law",
    };
    writeln!(s, "Weight-specific speeds of {name} over {:.2} km ({how}; brakes 150 °F at the top, safe while T(L) + T_e ≤ 500 °F):", length_m / 1000.0).unwrap();
    let without = rows.iter().any(|r| r.max_safe_speed_without_retarder_km_h.is_some());
    write!(
        s,
        "  {:>9}  {:>10}  {:>7}  {:>5}  {:>9}  {:>8}",
        "mass [t]", "safe km/h", "posted", "mph", "T(L) [°C]", "retarder"
    )
    .unwrap();
    if without {
        write!(s, "  {:>16}", "without retarder").unwrap();
    }
    s.push('\n');
    for r in rows {
        let w = &r.row;
        write!(
            s,
            "  {:>9.1}  {:>10.1}  {:>7.0}  {:>5.0}  {:>9.1}  {:>7.0} %",
            w.mass_kg / 1000.0,
            w.max_safe_speed_km_h,
            w.posted_speed_km_h,
            w.posted_speed_mph,
            w.brake_temperature_c,
            100.0 * w.retarder_share
        )
        .unwrap();
        if let Some(v) = r.max_safe_speed_without_retarder_km_h {
            write!(s, "  {v:>11.1} km/h").unwrap();
        }
        if w.speed_limited {
            s.push_str("  (the speed limit)");
        }
        s.push('\n');
    }
    s
}
