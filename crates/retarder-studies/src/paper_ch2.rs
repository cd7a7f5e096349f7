//! The paper's §2 studies: Fig 2.6 (filling varies, slope constant), Fig 2.7 (filling
//! constant, slope varies), Fig 2.9 and 2.10 (constant-speed PID on a constant and on a sine
//! slope). The paper bus (m = 25 650 kg, i_fd = 1, gear 4) with both brakes: D = 0.32 m
//! rated 4000 N m and D = 0.25 m rated 2000 N m.
//!
//! With `i_fd = 1` (the paper's ω_p = ω_w) the propeller shaft turns at only 25 rad/s at
//! 50 km/h, where the 0.32 m brake gives at most 575 N m: the retarder alone holds the laden
//! bus at 50 km/h only down to about −1.4 % (−1.1 % with the 0.25 m brake). The slopes below
//! are chosen in that range so that the studies show the behaviour the paper describes.

use crate::runner::{vehicle_results, Study};
use retarder_core::constants::KMH;
use retarder_core::control::pid::{DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S, DEFAULT_SAMPLE_TIME_S};
use retarder_core::control::unit::chain_simc;
use retarder_core::control::{ControlMode, PidParams, Signal};
use retarder_core::retarder::RetarderParams;
use retarder_core::route::Route;
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::series::TimeSeries;
use retarder_core::sim::{LevelResult, RunResult};
use retarder_plot::{Figure, Panel, Series};
use serde_json::{json, Value};

/// Both brakes of the paper, labelled.
fn brakes() -> [(&'static str, RetarderParams); 2] {
    [
        ("D=0.32 m, 4000 N m", retarder_core::scenario::Scenario::default().retarder),
        ("D=0.25 m, 2000 N m", retarder_core::scenario::Scenario::default().retarder.paper_small()),
    ]
}

fn base(name: &str, duration: f64) -> Scenario {
    let mut sc = Scenario { name: name.into(), ..Scenario::default() };
    sc.simulation.duration_s = duration;
    sc.simulation.output_interval_s = 1.0;
    sc
}

fn panel(results: &[(String, RunResult)], col: &str, y_label: &str, scale: f64) -> Panel {
    Panel {
        y_label: y_label.into(),
        series: results
            .iter()
            .map(|(l, r)| {
                Series::new(
                    l.clone(),
                    r.series.column("time_s"),
                    r.series.column(col).iter().map(|v| v * scale).collect(),
                )
            })
            .collect(),
        ..Default::default()
    }
}

/// Mean of a column over rows with `t0 < t ≤ t1`.
fn mean_between(r: &RunResult, col: &str, t0: f64, t1: f64) -> f64 {
    let t = r.series.column("time_s");
    let v = r.series.column(col);
    let sel: Vec<f64> = t.iter().zip(&v).filter(|(ti, _)| **ti > t0 && **ti <= t1).map(|(_, x)| *x).collect();
    sel.iter().sum::<f64>() / sel.len().max(1) as f64
}

const FIG26_HOLD_S: f64 = 400.0;
const FIG26_FILLINGS: [f64; 4] = [0.25, 0.5, 0.75, 1.0];

fn fig26_scenarios() -> Vec<(String, Scenario)> {
    let times: Vec<f64> = (0..FIG26_FILLINGS.len()).map(|k| k as f64 * FIG26_HOLD_S).collect();
    let demand = Signal::Table { time_s: times, value: FIG26_FILLINGS.to_vec(), hold: true };
    let mut runs = vec![];
    for (label, brake) in brakes() {
        let mut sc = base("paper-fig-2.6", FIG26_HOLD_S * FIG26_FILLINGS.len() as f64);
        sc.retarder = brake;
        sc.route = Route::constant(-2.0, None);
        sc.initial.speed_m_s = 80.0 * KMH;
        sc.control.mode = ControlMode::Filling { demand: demand.clone() };
        runs.push((format!("{label}, laden"), sc));
    }
    let mut empty = runs[0].1.clone();
    empty.vehicle.mass_kg = 18_000.0;
    runs.push(("D=0.32 m, 4000 N m, empty".into(), empty));
    runs
}

fn fig26_figure(results: &[(String, RunResult)]) -> Figure {
    // The three runs share one filling input: one line, named so.
    let filling = results
        .first()
        .map(|(_, r)| Series::new("filling input (all runs)", r.series.column("time_s"), r.series.column("filling")));
    Figure {
        title: "Fig 2.6: filling varies, slope constant (−2 %)".into(),
        note: "the paper plots ω_p; here the vehicle speed (ω_p = i_fd·v/r_w, the same curve in km/h)".into(),
        x_label: "time [s]".into(),
        panels: vec![
            panel(results, "speed_km_h", "speed [km/h]", 1.0),
            panel(results, "retarder_torque_nm", "retarder torque [N m]", 1.0),
            Panel { y_label: "filling [-]".into(), series: filling.into_iter().collect(), ..Default::default() },
        ],
        ..Default::default()
    }
}

fn fig26_findings(results: &[(String, RunResult)]) -> Value {
    // Speed over the last quarter of each hold (near steady state).
    let speeds: Vec<Vec<f64>> = results
        .iter()
        .map(|(_, r)| {
            (0..FIG26_FILLINGS.len())
                .map(|k| {
                    mean_between(r, "speed_km_h", (k as f64 + 0.75) * FIG26_HOLD_S, (k as f64 + 1.0) * FIG26_HOLD_S)
                })
                .collect()
        })
        .collect();
    let falls = speeds.iter().all(|v| strictly_falling(v));
    // Runs: 0 large brake laden, 1 small brake laden, 2 large brake empty.
    let small_faster = above_everywhere(&speeds[1], &speeds[0]);
    let empty_slower = above_everywhere(&speeds[0], &speeds[2]);
    json!({
        "speed_falls_as_filling_rises": falls,
        "small_brake_holds_higher_speed_at_every_filling": small_faster,
        "empty_bus_slower_than_laden_at_every_filling": empty_slower,
        "runs": results.iter().zip(&speeds).map(|((l, _), v)| json!({"run": l, "filling": FIG26_FILLINGS, "speed_end_of_hold_km_h": v})).collect::<Vec<_>>(),
    })
}

/// Whether `v` falls from each value to the next (a claim of Fig 2.6: more filling, less speed).
pub fn strictly_falling(v: &[f64]) -> bool {
    v.len() >= 2 && v.windows(2).all(|w| w[1] < w[0])
}

/// Whether `a` is above `b` at every index (equally long, not empty).
pub fn above_everywhere(a: &[f64], b: &[f64]) -> bool {
    !a.is_empty() && a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x > y)
}

fn fig27_scenarios() -> Vec<(String, Scenario)> {
    brakes()
        .into_iter()
        .map(|(label, brake)| {
            let mut sc = base("paper-fig-2.7", 1200.0);
            sc.retarder = brake;
            sc.route = Route::sine(-2.0, 1.0, 2000.0, 0.0, None);
            sc.initial.speed_m_s = 70.0 * KMH;
            sc.control.mode = ControlMode::Filling { demand: Signal::Constant(0.6) };
            (label.to_string(), sc)
        })
        .collect()
}

fn fig27_figure(results: &[(String, RunResult)]) -> Figure {
    Figure {
        title: "Fig 2.7: filling constant (0.6), slope varies (−2 ± 1 %, wavelength 2 km)".into(),
        x_label: "time [s]".into(),
        panels: vec![
            panel(results, "speed_km_h", "speed [km/h]", 1.0),
            panel(results, "retarder_torque_nm", "retarder torque [N m]", 1.0),
            panel(results, "grade_percent", "grade [%]", 1.0),
        ],
        ..Default::default()
    }
}

fn swing(r: &RunResult, col: &str, t0: f64) -> f64 {
    swing_of(&r.series, col, t0)
}

/// Peak-to-peak of a column from `t0` on.
fn swing_of(series: &TimeSeries, col: &str, t0: f64) -> f64 {
    let t = series.column("time_s");
    let v = series.column(col);
    let sel: Vec<f64> = t.iter().zip(&v).filter(|(ti, _)| **ti >= t0).map(|(_, x)| *x).collect();
    sel.iter().copied().fold(f64::NEG_INFINITY, f64::max) - sel.iter().copied().fold(f64::INFINITY, f64::min)
}

fn fig27_findings(results: &[(String, RunResult)]) -> Value {
    json!({
        "note": "peak-to-peak speed swing after the first 400 s, while the grade swings by 2 %",
        "runs": results.iter().map(|(l, r)| json!({"run": l, "speed_swing_km_h": swing(r, "speed_km_h", 400.0), "mean_speed_km_h": mean_between(r, "speed_km_h", 400.0, 1200.0)})).collect::<Vec<_>>(),
    })
}

/// The closed loop of Fig 2.9/2.10 at two levels for each brake: the paper's (the PID sets the
/// filling directly) and the whole chain (the PID's demand sets the coil current; the valve,
/// the sump and the working circuit set the filling). Both with SIMC gains for τ_c = 3 s, each
/// for its own plant, so that what differs is what the valve and the oil add: their delay
/// (about 0.9 s to 90 % filling) and the valve's pressure hysteresis (±8.6 kPa in its overlap).
fn pid_scenarios(name: &str, route: Route) -> Vec<(String, Scenario)> {
    let mut out = Vec::new();
    for (label, brake) in brakes() {
        let mut sc = base(name, 900.0);
        sc.retarder = brake;
        sc.route = route.clone();
        sc.initial.speed_m_s = 50.0 * KMH;
        // The paper's closed loop is the retarder alone: no service brakes.
        sc.driver.service_brakes = false;
        let v = 50.0 * KMH;
        let mut vehicle = sc.clone();
        let pid =
            PidParams::simc(&sc.vehicle, &sc.retarder, v, DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S, DEFAULT_SAMPLE_TIME_S);
        vehicle.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: v, pid };
        out.push((format!("{label}, filling input"), vehicle));
        let mut full = sc;
        full.level = ModelLevel::Full;
        let pid = chain_simc(
            &full.static_map(),
            &full.vehicle,
            v,
            DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S,
            DEFAULT_SAMPLE_TIME_S,
        );
        full.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: v, pid };
        out.push((format!("{label}, whole chain"), full));
    }
    out
}

fn fig29_scenarios() -> Vec<(String, Scenario)> {
    pid_scenarios("paper-fig-2.9", Route::constant(-1.2, None))
}

fn fig210_scenarios() -> Vec<(String, Scenario)> {
    pid_scenarios("paper-fig-2.10", Route::sine(-1.15, 0.2, 1500.0, 0.0, None))
}

fn pid_figure(title: &str, results: &[(String, LevelResult)]) -> Figure {
    // A colour per brake; its whole-chain run dashed over its filling-input run, so that
    // curves that coincide (a saturated brake at both levels) stay identifiable.
    let panel = |col: &str, y_label: &str| Panel {
        y_label: y_label.into(),
        series: results
            .iter()
            .enumerate()
            .map(|(k, (l, r))| {
                let (t, y) = (r.series().column("time_s"), r.series().column(col));
                let s = if l.contains("whole chain") {
                    Series::dashed(l.clone(), t, y)
                } else {
                    Series::new(l.clone(), t, y)
                };
                s.coloured(k / 2)
            })
            .collect(),
        ..Default::default()
    };
    let grade = results
        .first()
        .map(|(_, r)| Series::new("grade (all runs)", r.series().column("time_s"), r.series().column("grade_percent")));
    Figure {
        title: title.into(),
        note: "solid: the paper's loop (the PID sets the filling); dashed: the whole chain (the PID's demand sets the coil current)".into(),
        x_label: "time [s]".into(),
        panels: vec![
            panel("speed_km_h", "speed [km/h]"),
            panel("retarder_torque_nm", "retarder torque [N m]"),
            panel("filling", "filling [-]"),
            panel("brake_demand", "PID output [-]"),
            Panel { y_label: "grade [%]".into(), series: grade.into_iter().collect(), ..Default::default() },
        ],
        ..Default::default()
    }
}

fn fig29_figure(results: &[(String, LevelResult)]) -> Figure {
    pid_figure("Fig 2.9: constant speed 50 km/h, PID, constant slope −1.2 %: filling input and whole chain", results)
}

fn fig210_figure(results: &[(String, LevelResult)]) -> Figure {
    pid_figure("Fig 2.10: constant speed 50 km/h, PID, slope −1.15 ± 0.2 %: filling input and whole chain", results)
}

fn pid_findings(results: &[(String, LevelResult)]) -> Value {
    json!({
        "note": "speed_hold: settling into ±0.5 km/h and the largest error after it; a brake that reaches filling 1 has run out of torque. 'whole chain' runs the full level: the PID's demand sets the coil current, the valve and oil set the filling",
        "runs": results.iter().filter_map(|(l, r)| r.vehicle_summary().map(|s| json!({
            "run": l,
            "holds_within_band": s.speed_hold.and_then(|h| h.max_error_after_settling_km_h).is_some(),
            "speed_hold": s.speed_hold,
            "max_filling": s.max_filling,
            "max_speed_km_h": s.max_speed_km_h,
            "speed_swing_after_400_s_km_h": swing_of(r.series(), "speed_km_h", 400.0),
        }))).collect::<Vec<_>>(),
    })
}

/// The §2 studies.
pub fn studies() -> Vec<Study> {
    vec![
        Study {
            name: "paper-fig-2.6",
            description: "Fig 2.6: filling steps 0.25→1 on a constant −2 % slope, both brakes, laden and empty bus",
            scenarios: fig26_scenarios,
            figures: |r| vec![("figure", fig26_figure(&vehicle_results(r)))],
            findings: |r| fig26_findings(&vehicle_results(r)),
        },
        Study {
            name: "paper-fig-2.7",
            description: "Fig 2.7: constant filling 0.6 on a sine slope −2 ± 1 %, both brakes",
            scenarios: fig27_scenarios,
            figures: |r| vec![("figure", fig27_figure(&vehicle_results(r)))],
            findings: |r| fig27_findings(&vehicle_results(r)),
        },
        Study {
            name: "paper-fig-2.9",
            description: "Fig 2.9: constant-speed PID at 50 km/h on a constant −1.2 % slope, both brakes, filling input and whole chain",
            scenarios: fig29_scenarios,
            figures: |r| vec![("figure", fig29_figure(r))],
            findings: pid_findings,
        },
        Study {
            name: "paper-fig-2.10",
            description: "Fig 2.10: constant-speed PID at 50 km/h on a sine slope −1.15 ± 0.2 %, both brakes, filling input and whole chain",
            scenarios: fig210_scenarios,
            figures: |r| vec![("figure", fig210_figure(r))],
            findings: pid_findings,
        },
    ]
}

#[cfg(test)]
mod claim_tests {
    use super::*;

    #[test]
    fn the_claims_are_true_and_false_where_they_should_be() {
        assert!(strictly_falling(&[93.6, 83.7, 75.9, 69.9]));
        assert!(!strictly_falling(&[93.6, 83.7, 83.7, 69.9]), "a flat step is not a fall");
        assert!(!strictly_falling(&[69.9, 75.9]));
        assert!(!strictly_falling(&[50.0]), "one value says nothing");
        assert!(above_everywhere(&[2.0, 3.0], &[1.0, 2.9]));
        assert!(!above_everywhere(&[2.0, 3.0], &[1.0, 3.0]), "equal is not above");
        assert!(!above_everywhere(&[2.0], &[1.0, 0.0]), "unequal lengths");
        assert!(!above_everywhere(&[], &[]));
    }
}
