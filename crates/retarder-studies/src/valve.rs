//! The valve's static curve (`retarder valve-curve`) and the paper's Fig 3.3/3.4 studies.
//!
//! The static curve is a slow staircase of coil currents, up from 0 to the top and back down,
//! each level held long enough for the pressure to settle; the steady chamber pressure at the
//! end of each level gives the rising and falling branches. The port-area curves are the area
//! law itself over spool position.

use crate::runner::{time_panel, Study};
use anyhow::{Context, Result};
use retarder_core::control::{ControlMode, Signal};
use retarder_core::pneumatics::{PortGeometry, PortShape};
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::response::StaircaseMetrics;
use retarder_core::sim::valve_level::simulate;
use retarder_core::sim::LevelResult;
use retarder_io::output::Staging;
use retarder_io::write::write_json;
use retarder_plot::{save, Figure, Panel, Series};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Levels of the staircase and how long each is held [s].
pub const CURVE_STEPS: usize = 20;
/// Hold time of each staircase level [s].
pub const CURVE_HOLD_S: f64 = 2.0;

/// The rising-then-falling staircase from 0 to `top` A.
pub fn staircase(top: f64) -> Signal {
    let up: Vec<f64> = (0..=CURVE_STEPS).map(|k| top * k as f64 / CURVE_STEPS as f64).collect();
    let value: Vec<f64> = up.iter().copied().chain(up.iter().rev().skip(1).copied()).collect();
    let time_s = (0..value.len()).map(|k| k as f64 * CURVE_HOLD_S).collect();
    Signal::Table { time_s, value, hold: true }
}

/// A valve-level copy of `base` driven by `current` for `duration` s.
pub fn valve_scenario(base: &Scenario, current: Signal, duration: f64) -> Scenario {
    let mut sc = base.clone();
    sc.level = ModelLevel::Valve;
    sc.control.mode = ControlMode::Current { current };
    sc.simulation.duration_s = duration;
    sc.simulation.output_interval_s = sc.simulation.output_interval_s.min(0.005);
    sc
}

/// The port geometries to compare: circular and rectangular, the scenario's own in its place
/// (its slot width, or its table as a third curve).
fn geometries(base: &PortGeometry) -> Vec<(String, PortGeometry)> {
    let circular = PortGeometry { shape: PortShape::Circular, ..base.clone() };
    let rectangular =
        PortGeometry { shape: PortShape::Rectangular { slot_width_m: 2.0 * base.hole_radius_m }, ..base.clone() };
    let mut out = vec![("circular".to_string(), circular), ("rectangular".to_string(), rectangular)];
    match base.shape {
        PortShape::Circular => {}
        PortShape::Rectangular { .. } => out[1].1 = base.clone(),
        PortShape::Table { .. } => out.push(("table".to_string(), base.clone())),
    }
    out
}

/// What `valve-curve` computed.
pub struct ValveCurve {
    /// Folder written.
    pub dir: PathBuf,
    /// Static-curve metrics per geometry.
    pub metrics: Vec<(String, StaircaseMetrics)>,
    /// A printable table.
    pub table: String,
}

/// Runs the static curve of `base`'s valve for each port geometry and writes CSV, figure and
/// summary into `out_dir`.
pub fn valve_curve(base: &Scenario, out_dir: &Path) -> Result<ValveCurve> {
    let top = base.control.max_current_a;
    let duration = CURVE_HOLD_S * (2 * CURVE_STEPS + 1) as f64;
    let mut curves = Vec::new();
    for (name, ports) in geometries(&base.valve.ports) {
        let mut sc = valve_scenario(base, staircase(top), duration);
        sc.valve.ports = ports.clone();
        sc.valve.max_stroke_m = ports.full_position();
        let r = simulate(&sc, &mut |_| {}).with_context(|| format!("valve curve, {name} ports"))?;
        let st = r.summary.staircase.clone().context("staircase metrics")?;
        curves.push((name, ports, st));
    }
    let stage = Staging::new(out_dir)?;
    let mut csv = String::from("geometry,branch,current_a,pressure_gauge_pa\n");
    let mut table = String::new();
    let _ = writeln!(table, "{:>10}  {:>9}  {:>14}  {:>14}", "geometry", "current", "rising [bar]", "falling [bar]");
    let n_up = CURVE_STEPS + 1;
    for (name, _, st) in &curves {
        for (k, (i, p)) in st.levels.iter().enumerate() {
            let branch = if k < n_up { "rising" } else { "falling" };
            let _ = writeln!(csv, "{name},{branch},{i},{p}");
        }
        for k in 0..n_up {
            let (i, up) = st.levels[k];
            let down = st.levels.iter().skip(n_up).find(|l| (l.0 - i).abs() < 1e-12).map(|l| l.1).unwrap_or(up);
            let _ = writeln!(table, "{name:>10}  {i:>7.2} A  {:>14.4}  {:>14.4}", up / 1e5, down / 1e5);
        }
    }
    std::fs::write(stage.file("static_curve.csv"), &csv)?;
    let mut area_csv = String::from("geometry,spool_position_m,area_m2\n");
    let mut area_panel = Panel { y_label: "port area [mm²]".into(), series: vec![], ..Default::default() };
    for (name, ports, _) in &curves {
        let (x0, x1) = (ports.opening_position() - 0.5e-3, ports.full_position() + 0.5e-3);
        let xs: Vec<f64> = (0..=400).map(|k| x0 + (x1 - x0) * k as f64 / 400.0).collect();
        let areas: Vec<f64> = xs.iter().map(|&x| ports.area_and_slope(x).0).collect();
        for (x, a) in xs.iter().zip(&areas) {
            let _ = writeln!(area_csv, "{name},{x},{a}");
        }
        area_panel.series.push(Series::new(
            name.clone(),
            xs.iter().map(|x| x * 1e3).collect(),
            areas.iter().map(|a| a * 1e6).collect(),
        ));
    }
    std::fs::write(stage.file("port_area.csv"), &area_csv)?;
    let mut curve_panel = Panel { y_label: "p_y [bar gauge]".into(), series: vec![], ..Default::default() };
    for (k, (name, _, st)) in curves.iter().enumerate() {
        let (up, down) = st.levels.split_at(n_up);
        curve_panel.series.push(
            Series::new(
                format!("{name} rising"),
                up.iter().map(|l| l.0).collect(),
                up.iter().map(|l| l.1 / 1e5).collect(),
            )
            .coloured(k),
        );
        // The falling branch starts where the rising one ends (the top level is held once).
        let falling: Vec<&(f64, f64)> = up.last().into_iter().chain(down).collect();
        curve_panel.series.push(
            Series::dashed(
                format!("{name} falling"),
                falling.iter().map(|l| l.0).collect(),
                falling.iter().map(|l| l.1 / 1e5).collect(),
            )
            .coloured(k),
        );
    }
    save(
        &Figure {
            title: "Valve static curve: chamber pressure over coil current".into(),
            x_label: "coil current [A]".into(),
            panels: vec![curve_panel],
            ..Default::default()
        },
        &stage.file("static_curve"),
    )?;
    save(
        &Figure {
            title: "Port area over spool position".into(),
            x_label: "spool position x_s [mm]".into(),
            panels: vec![area_panel],
            ..Default::default()
        },
        &stage.file("port_area"),
    )?;
    let metrics: Vec<(String, StaircaseMetrics)> = curves.iter().map(|(n, _, st)| (n.clone(), st.clone())).collect();
    write_json(
        &stage.file("summary.json"),
        &json!({
            "hold_s": CURVE_HOLD_S,
            "levels": 2 * CURVE_STEPS + 1,
            "geometries": metrics.iter().map(|(n, m)| json!({"geometry": n, "static_gain_pa_per_a": m.static_gain, "offset_pa": m.offset, "linearity_percent": m.linearity_percent, "hysteresis_percent": m.hysteresis_percent, "levels": m.levels})).collect::<Vec<_>>(),
        }),
    )?;
    retarder_io::html::write_folder_report(
        stage.dir(),
        &format!("{}: valve static curve", base.name),
        "retarder valve-curve",
    )?;
    let dir = stage.commit()?;
    Ok(ValveCurve { dir, metrics, table })
}

/// Step heights of the Fig 3.3/3.4 studies [A].
const STEPS_A: [f64; 2] = [0.5, 1.0];
const STEP_AT_S: f64 = 0.2;
const STEP_RUN_S: f64 = 3.0;

fn port_scenarios(shape: PortShape) -> Vec<(String, Scenario)> {
    STEPS_A
        .iter()
        .map(|&i| {
            let mut sc = valve_scenario(
                &Scenario::default(),
                Signal::Step { time_s: STEP_AT_S, before: 0.0, after: i },
                STEP_RUN_S,
            );
            sc.name = format!("step {i} A");
            sc.valve.ports.shape = shape.clone();
            sc.simulation.output_interval_s = 0.001;
            (format!("step 0 → {i} A"), sc)
        })
        .collect()
}

fn rect_scenarios() -> Vec<(String, Scenario)> {
    port_scenarios(PortShape::Rectangular { slot_width_m: 0.004 })
}

fn circ_scenarios() -> Vec<(String, Scenario)> {
    port_scenarios(PortShape::Circular)
}

/// The step responses: `figure`, the 0.4 s around the step where the spool and the ports
/// move; `figure_whole`, the whole 3 s, where the pressure's slow settling (the charged air
/// cooling at the walls) sets t95.
fn port_figures(title: &str, results: &[(String, LevelResult)]) -> crate::runner::Figures {
    let panel = |col: &str, label: &str, k: f64| time_panel(results, col, label, k);
    let whole = Figure {
        title: format!("{title} (the whole run)"),
        x_label: "time [s]".into(),
        panels: vec![
            panel("sump_pressure_gauge_pa", "p_y [bar gauge]", 1e-5),
            panel("supply_area_m2", "supply area A_v [mm²]", 1e6),
            panel("exhaust_area_m2", "exhaust area [mm²]", 1e6),
            panel("spool_position_m", "spool x_s [mm]", 1e3),
        ],
        ..Default::default()
    };
    let zoom = Figure {
        title: title.into(),
        note: format!(
            "{:.2}–{:.2} s, around the step at {STEP_AT_S} s; the slow settling (the charged air cooling at the walls) is in figure_whole",
            STEP_AT_S - 0.05,
            STEP_AT_S + 0.4
        ),
        x_range: Some((STEP_AT_S - 0.05, STEP_AT_S + 0.4)),
        ..whole.clone()
    };
    vec![("figure", zoom), ("figure_whole", whole)]
}

fn rect_figures(results: &[(String, LevelResult)]) -> crate::runner::Figures {
    port_figures("Fig 3.3: rectangular ports, current steps 0 → 0.5 A and 0 → 1 A", results)
}

fn circ_figures(results: &[(String, LevelResult)]) -> crate::runner::Figures {
    port_figures("Fig 3.4: circular ports, current steps 0 → 0.5 A and 0 → 1 A", results)
}

fn port_findings(results: &[(String, LevelResult)]) -> Value {
    let steps: Vec<Value> = results
        .iter()
        .map(|(l, r)| match r.as_valve() {
            Some(v) => json!({"run": l, "pressure_step": v.summary.pressure_step, "final_pressure_gauge_pa": v.summary.final_pressure_gauge_pa}),
            None => json!({}),
        })
        .collect();
    let finals: Vec<f64> =
        results.iter().filter_map(|(_, r)| r.as_valve().map(|v| v.summary.final_pressure_gauge_pa)).collect();
    json!({
        "steps": steps,
        // A proportional valve doubles its pressure when the current doubles.
        "pressure_ratio_1a_over_0_5a": finals.get(1).zip(finals.first()).map(|(b, a)| b / a),
    })
}

/// The §3 studies.
pub fn studies() -> Vec<Study> {
    vec![
        Study {
            name: "paper-fig-3.3",
            description: "Fig 3.3: rectangular ports, pressure and area step responses for 0.5 A and 1 A",
            scenarios: rect_scenarios,
            figures: rect_figures,
            findings: port_findings,
        },
        Study {
            name: "paper-fig-3.4",
            description: "Fig 3.4: circular ports, pressure and area step responses for 0.5 A and 1 A",
            scenarios: circ_scenarios,
            figures: circ_figures,
            findings: port_findings,
        },
    ]
}
