//! `retarder simulate`: load, run, write, summarise.

use crate::progress::Progress;
use crate::{EXIT_INPUT, EXIT_RUN};
use retarder_core::sim::report::SummaryFile;
use retarder_core::sim::valve_level::ValveRunResult;
use retarder_core::sim::{run_level, LevelResult, RunResult};
use retarder_io::output::Staging;
use retarder_io::write::{write_csv, write_json, write_scenario};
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

/// Runs a scenario file.
pub fn run(file: &Path, out: Option<PathBuf>, sets: &[String], plot: bool, quiet: bool) -> Result<(), u8> {
    let loaded = load(file, sets)?;
    let sc = &loaded.scenario;
    let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    crate::check_out(&out_dir, &loaded.input_files)?;
    let mut progress = Progress::new(quiet);
    let t0 = Instant::now();
    let result = run_level(sc, &mut |f| progress.update(f));
    progress.finish();
    let wall = t0.elapsed().as_secs_f64();
    let result = result.map_err(|e| fail(format!("{}: simulation failed: {e}", file.display())))?;
    write_outputs(&out_dir, &loaded, &result, wall, plot).map_err(fail)?;
    if !quiet {
        match &result {
            LevelResult::Vehicle(r) => print_summary(r, wall, &out_dir),
            LevelResult::Valve(r) => print_valve_summary(r, wall, &out_dir),
        }
    }
    Ok(())
}

fn write_outputs(dir: &Path, loaded: &Loaded, r: &LevelResult, wall_s: f64, plot: bool) -> anyhow::Result<()> {
    use anyhow::Context;
    let stage = Staging::with_inputs(dir, &loaded.input_files)?;
    write_csv(&stage.file("timeseries.csv"), r.series()).context("cannot write timeseries.csv")?;
    let (end_time, warnings) = (r.end_time_s(), loaded.warnings.clone());
    let (wall_time_s, real_time_factor) = (wall_s, end_time / wall_s.max(1e-9));
    let summary = match r {
        LevelResult::Vehicle(v) => {
            serde_json::to_value(SummaryFile { figures: &v.summary, wall_time_s, real_time_factor, warnings })?
        }
        LevelResult::Valve(v) => {
            serde_json::to_value(SummaryFile { figures: &v.summary, wall_time_s, real_time_factor, warnings })?
        }
    };
    write_json(&stage.file("summary.json"), &summary).context("cannot write summary.json")?;
    write_scenario(&stage.file("scenario.json"), &loaded.scenario).context("cannot write scenario.json")?;
    if plot {
        let name = &loaded.scenario.name;
        match r {
            LevelResult::Vehicle(v) => {
                retarder_plot::save(&retarder_plot::time_figure(&v.series, name), &stage.file("over_time"))?;
                retarder_plot::save(&retarder_plot::distance_figure(&v.series, name), &stage.file("over_distance"))?;
            }
            LevelResult::Valve(v) => {
                let file = if v.summary.brake.is_some() { "brake" } else { "valve" };
                retarder_plot::save(&retarder_plot::valve_figure(&v.series, name), &stage.file(file))?;
            }
        }
    }
    stage.commit().with_context(|| format!("cannot move results into {}", dir.display()))?;
    Ok(())
}

fn print_summary(r: &RunResult, wall_s: f64, dir: &Path) {
    let s = &r.summary;
    let end = serde_json::to_value(s.end_reason).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
    println!(
        "{}: {} after {:.1} s, {:.2} km, elevation drop {:.1} m",
        s.scenario,
        end.replace('_', " "),
        s.end_time_s,
        s.distance_m / 1000.0,
        s.elevation_drop_m
    );
    println!(
        "  speed {:.1} → {:.1} km/h (min {:.1}, max {:.1}, mean {:.1})",
        s.initial_speed_km_h, s.final_speed_km_h, s.min_speed_km_h, s.max_speed_km_h, s.mean_speed_km_h
    );
    println!(
        "  retarder: {:.0} % of the gravity work, max {:.0} N m, max {:.0} kW, mean {:.0} kW, torque-limited {:.0} % of the time",
        100.0 * s.energy.retarder_share,
        s.max_retarder_torque_nm,
        s.max_retarder_power_w / 1000.0,
        s.mean_retarder_power_w / 1000.0,
        100.0 * s.torque_limited_fraction
    );
    if let Some(h) = &s.speed_hold {
        match (h.settling_time_s, h.max_error_after_settling_km_h) {
            (Some(t), Some(e)) => println!(
                "  constant speed {:.1} km/h: within ±{:.1} km/h after {:.0} s (max error then {:.2} km/h)",
                h.set_speed_km_h, h.band_km_h, t, e
            ),
            _ => println!(
                "  constant speed {:.1} km/h: NOT held within ±{:.1} km/h (max error {:.1} km/h)",
                h.set_speed_km_h, h.band_km_h, h.max_error_km_h
            ),
        }
    }
    if s.service_brake_time_s > 0.0 {
        println!(
            "  service brakes: applied {:.0} s, max {:.1} kN, {:.0} % of the gravity work",
            s.service_brake_time_s,
            s.max_service_brake_force_n / 1000.0,
            100.0 * s.energy.service_j / s.energy.gravity_j.max(1e-9)
        );
    } else {
        println!("  service brakes: not used");
    }
    let adhesion = if s.adhesion_exceeded.is_empty() {
        "ok".to_string()
    } else {
        format!("EXCEEDED in {} interval(s)", s.adhesion_exceeded.len())
    };
    println!("  adhesion use max {:.2} (road {:.2}): {adhesion}", s.max_adhesion_used, s.road_adhesion);
    println!(
        "  energy closure {:.1e} (relative); {} steps, {} rejected, {} events; {:.3} s wall ({:.0}× real time)",
        s.energy.relative_residual,
        s.solver.steps,
        s.solver.rejected_steps,
        s.solver.events,
        wall_s,
        s.end_time_s / wall_s.max(1e-9)
    );
    println!("  wrote {}", dir.display());
}

fn print_valve_summary(r: &ValveRunResult, wall_s: f64, dir: &Path) {
    let s = &r.summary;
    println!(
        "{}: {}, {:.2} s; chamber {:.3} bar gauge at the end (max {:.3}), {:.1} K",
        s.scenario,
        s.level,
        s.end_time_s,
        s.final_pressure_gauge_pa / 1e5,
        s.max_pressure_gauge_pa / 1e5,
        s.final_chamber_temperature_k
    );
    if s.regulated_pressure_limited_by_supply {
        println!(
            "  regulated pressure: the supply's {:.3} bar gauge (K_fc·i/A_fb would be above it)",
            s.regulated_pressure_gauge_pa / 1e5
        );
    } else {
        println!("  regulated pressure K_fc·i/A_fb = {:.3} bar gauge", s.regulated_pressure_gauge_pa / 1e5);
    }
    if let Some(m) = &s.pressure_step {
        let f = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3} s"));
        println!(
            "  pressure step at {} s: {:.3} → {:.3} bar, rise 10–90 % {}, t95 {}, overshoot {:.1} %",
            m.step_time_s,
            m.initial_value / 1e5,
            m.final_value / 1e5,
            f(m.rise_time_10_90_s),
            f(m.t95_s),
            m.overshoot_percent
        );
    }
    if let Some(st) = &s.staircase {
        println!(
            "  staircase: gain {:.4} bar/A, linearity {:.2} % of span, hysteresis {}",
            st.static_gain / 1e5,
            st.linearity_percent,
            st.hysteresis_percent.map_or("—".to_string(), |h| format!("{h:.2} % of span"))
        );
    }
    if let Some(b) = &s.brake {
        println!(
            "  brake: filling {:.3}, torque {:.0} N m (max {:.0}); oil conservation error {:.1e} m³",
            b.final_filling, b.final_torque_nm, b.max_torque_nm, b.max_oil_conservation_error_m3
        );
        if let Some(r) = b.response_time_90_s {
            println!(
                "  torque response: 90 % of the change {r:.3} s after the step: {} the paper's 1 s requirement",
                if r <= 1.0 { "meets" } else { "FAILS" }
            );
        }
    }
    println!(
        "  spool mode switches {}; {} steps, {} rejected, {} Jacobians, {} events; {:.3} s wall",
        s.spool_mode_switches,
        s.solver.steps,
        s.solver.rejected_steps,
        s.solver.jacobian_evaluations,
        s.solver.events,
        wall_s
    );
    println!("  wrote {}", dir.display());
}
