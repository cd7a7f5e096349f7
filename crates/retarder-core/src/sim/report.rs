//! `summary.json`: a level's figures of merit and the run's bookkeeping, with a JSON Schema
//! generated from these types (docs/schema/, `retarder schema`).

use super::valve_level::ValveRunResult;
use super::{LevelResult, RunResult};
use schemars::JsonSchema;
use serde::Serialize;
use std::fmt::Write;

/// What `summary.json` holds: the level's figures and the run's bookkeeping.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SummaryFile<T> {
    /// The level's figures (flattened into the file's top level).
    #[serde(flatten)]
    pub figures: T,
    /// Wall-clock time of the simulation, without writing the results [s].
    pub wall_time_s: f64,
    /// Simulated time per wall-clock time [-].
    pub real_time_factor: f64,
    /// What the loader remarked (keys the chosen modes do not use, a brake that cannot reach
    /// its rating, …) and what the run showed that the user probably did not mean (an engine
    /// over-speed, a runaway, a boiling coolant), one line each.
    pub warnings: Vec<String>,
}

/// The JSON Schema of `summary.json` for a level: `"vehicle"`, or `"valve"` (valve and brake
/// levels). `None` for other names.
pub fn summary_schema(level: &str) -> Option<serde_json::Value> {
    let schema = match level {
        "vehicle" => schemars::schema_for!(SummaryFile<super::RunSummary>),
        "valve" => schemars::schema_for!(SummaryFile<super::valve_level::ValveSummary>),
        "full" => schemars::schema_for!(SummaryFile<super::chain_summary::FullSummary>),
        _ => return None,
    };
    Some(schema.to_value())
}

impl LevelResult {
    /// The level's figures as JSON (what studies collect).
    pub fn summary_json(&self) -> serde_json::Value {
        let v = match self {
            LevelResult::Vehicle(r) => serde_json::to_value(&r.summary),
            LevelResult::Valve(r) => serde_json::to_value(&r.summary),
            LevelResult::Full(r) => serde_json::to_value(&r.summary),
        };
        v.unwrap_or(serde_json::Value::Null)
    }

    /// What the run showed that the user probably did not mean, one line each (an engine
    /// over-speed, a runaway, a boiling coolant).
    pub fn alerts(&self) -> &[String] {
        match self {
            LevelResult::Vehicle(r) => &r.summary.alerts,
            LevelResult::Full(r) => &r.summary.vehicle.alerts,
            LevelResult::Valve(_) => &[],
        }
    }

    /// `summary.json`: the figures with the run's bookkeeping; `warnings` are the loader's, the
    /// run's alerts follow them.
    pub fn summary_file(&self, wall_time_s: f64, mut warnings: Vec<String>) -> serde_json::Value {
        warnings.extend(self.alerts().iter().cloned());
        let real_time_factor = self.end_time_s() / wall_time_s.max(1e-9);
        let v = match self {
            LevelResult::Vehicle(r) => {
                serde_json::to_value(SummaryFile { figures: &r.summary, wall_time_s, real_time_factor, warnings })
            }
            LevelResult::Valve(r) => {
                serde_json::to_value(SummaryFile { figures: &r.summary, wall_time_s, real_time_factor, warnings })
            }
            LevelResult::Full(r) => {
                serde_json::to_value(SummaryFile { figures: &r.summary, wall_time_s, real_time_factor, warnings })
            }
        };
        v.unwrap_or(serde_json::Value::Null)
    }

    /// The run's report for a person, a few lines.
    pub fn report(&self, wall_s: f64) -> String {
        match self {
            LevelResult::Vehicle(r) => vehicle_report(r, wall_s),
            LevelResult::Valve(r) => valve_report(r, wall_s),
            LevelResult::Full(r) => full_report(r, wall_s),
        }
    }

    /// The vehicle level's result, if it is one.
    pub fn as_vehicle(&self) -> Option<&RunResult> {
        match self {
            LevelResult::Vehicle(r) => Some(r),
            _ => None,
        }
    }

    /// The vehicle's summary: of the vehicle level, or the vehicle part of the full level's.
    pub fn vehicle_summary(&self) -> Option<&super::RunSummary> {
        match self {
            LevelResult::Vehicle(r) => Some(&r.summary),
            LevelResult::Full(r) => Some(&r.summary.vehicle),
            LevelResult::Valve(_) => None,
        }
    }

    /// The valve or brake level's result, if it is one.
    pub fn as_valve(&self) -> Option<&ValveRunResult> {
        match self {
            LevelResult::Valve(r) => Some(r),
            _ => None,
        }
    }
}

/// The full level's report.
pub fn full_report(r: &super::full_level::FullRunResult, wall_s: f64) -> String {
    let s = &r.summary;
    let v = &s.vehicle;
    let mut out = String::new();
    let end = serde_json::to_value(v.end_reason).ok().and_then(|x| x.as_str().map(str::to_string)).unwrap_or_default();
    let _ = writeln!(
        out,
        "{}: {} after {:.1} s, {:.2} km, elevation drop {:.1} m",
        v.scenario,
        end.replace('_', " "),
        v.end_time_s,
        v.distance_m / 1000.0,
        v.elevation_drop_m
    );
    let _ = writeln!(out, "  verdict: {}", s.verdict);
    let _ = writeln!(
        out,
        "  speed {:.1} → {:.1} km/h (max {:.1} at km {:.2}); retarder max {:.0} N m, {:.0} kW, {:.0} % of the energy",
        v.initial_speed_km_h,
        v.final_speed_km_h,
        v.max_speed_km_h,
        s.max_speed_distance_m / 1000.0,
        v.max_retarder_torque_nm,
        v.max_retarder_power_w / 1000.0,
        100.0 * s.energy_shares.retarder
    );
    if !s.energy_shares.by_part.is_empty() {
        let parts: Vec<String> = s
            .energy_shares
            .by_part
            .iter()
            .map(|(name, share)| format!("{} {:.0} %", name.replace('_', " "), 100.0 * share))
            .collect();
        let _ = writeln!(out, "  also: {} of the energy", parts.join(", "));
    }
    let th = &s.thermal;
    let derate = match (th.derating_start_time_s, th.derating_start_distance_m) {
        (Some(t), Some(x)) => {
            format!("derating from {t:.0} s (km {:.2}), down to {:.0} %", x / 1000.0, 100.0 * th.min_derate_factor)
        }
        _ => "no derating".into(),
    };
    let _ = writeln!(
        out,
        "  coolant peak {:.1} °C, {derate}; sustained {:.0} kW; heat balance {:.1e}",
        th.peak_coolant_temperature_c,
        th.sustained_power_w / 1000.0,
        th.heat_balance_relative_residual
    );
    if let Some(o) = &th.retarder_oil {
        let from = match o.protection_start_time_s {
            Some(t) => format!("its protection from {t:.0} s, down to {:.0} %", 100.0 * o.min_derate_factor),
            None => "no oil protection".into(),
        };
        let _ = writeln!(out, "  retarder oil peak {:.1} °C, {from}", o.peak_temperature_c);
    }
    let b = &s.service_brakes;
    let _ = writeln!(
        out,
        "  service brakes: {}, peak {:.0} °C{}",
        b.first_use_distance_m.map_or("not used".to_string(), |x| format!("from km {:.2}", x / 1000.0)),
        b.peak_temperature_c,
        if b.fade_warning { " (FADE)" } else { "" }
    );
    let f = |x: Option<f64>| x.map_or("—".to_string(), |t| format!("{t:.3} s"));
    let _ = writeln!(
        out,
        "  brake response at {:.1} rad/s: apply {}, release {} (the paper: at most 1 s)",
        s.brake_response.rotor_speed_rad_s,
        f(s.brake_response.apply_time_s),
        f(s.brake_response.release_time_s)
    );
    let _ = writeln!(
        out,
        "  energy closure {:.1e}; {} steps, {} rejected, {} Jacobians, {} LU; {:.3} s wall ({:.0}× real time)",
        v.energy.relative_residual,
        v.solver.steps,
        v.solver.rejected_steps,
        v.solver.jacobian_evaluations,
        v.solver.lu_decompositions,
        wall_s,
        v.end_time_s / wall_s.max(1e-9)
    );
    out
}

/// The vehicle level's report.
pub fn vehicle_report(r: &RunResult, wall_s: f64) -> String {
    let mut out = String::new();
    let s = &r.summary;
    let end = serde_json::to_value(s.end_reason).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
    let _ = writeln!(
        out,
        "{}: {} after {:.1} s, {:.2} km, elevation drop {:.1} m",
        s.scenario,
        end.replace('_', " "),
        s.end_time_s,
        s.distance_m / 1000.0,
        s.elevation_drop_m
    );
    let _ = writeln!(
        out,
        "  speed {:.1} → {:.1} km/h (min {:.1}, max {:.1}, mean {:.1})",
        s.initial_speed_km_h, s.final_speed_km_h, s.min_speed_km_h, s.max_speed_km_h, s.mean_speed_km_h
    );
    let _ = writeln!(
        out,
        "  retarder: {:.0} % of the gravity work, max {:.0} N m, max {:.0} kW, mean {:.0} kW, torque-limited {:.0} % of the time",
        100.0 * s.energy.retarder_share,
        s.max_retarder_torque_nm,
        s.max_retarder_power_w / 1000.0,
        s.mean_retarder_power_w / 1000.0,
        100.0 * s.torque_limited_fraction
    );
    if let Some(h) = &s.speed_hold {
        let _ = match (h.settling_time_s, h.max_error_after_settling_km_h) {
            (Some(t), Some(e)) => writeln!(
                out,
                "  constant speed {:.1} km/h: within ±{:.1} km/h after {:.0} s (max error then {:.2} km/h){}",
                h.set_speed_km_h,
                h.band_km_h,
                t,
                e,
                h.current_ripple_a.map_or(String::new(), |r| format!("; coil current ripple {r:.3} A"))
            ),
            _ => writeln!(
                out,
                "  constant speed {:.1} km/h: NOT held within ±{:.1} km/h (max error {:.1} km/h)",
                h.set_speed_km_h, h.band_km_h, h.max_error_km_h
            ),
        };
    }
    if s.service_brake_time_s > 0.0 {
        let _ = writeln!(
            out,
            "  service brakes: applied {:.0} s, max {:.1} kN, {:.0} % of the gravity work",
            s.service_brake_time_s,
            s.max_service_brake_force_n / 1000.0,
            100.0 * s.energy.service_j / s.energy.gravity_j.max(1e-9)
        );
    } else {
        let _ = writeln!(out, "  service brakes: not used");
    }
    let adhesion = if s.adhesion_exceeded.is_empty() {
        "ok".to_string()
    } else {
        format!("EXCEEDED in {} interval(s)", s.adhesion_exceeded.len())
    };
    let _ = writeln!(out, "  adhesion use max {:.2} (road {:.2}): {adhesion}", s.max_adhesion_used, s.road_adhesion);
    let _ = writeln!(
        out,
        "  energy closure {:.1e} (relative); {} steps, {} rejected, {} events; {:.3} s wall ({:.0}× real time)",
        s.energy.relative_residual,
        s.solver.steps,
        s.solver.rejected_steps,
        s.solver.events,
        wall_s,
        s.end_time_s / wall_s.max(1e-9)
    );
    out
}

/// The valve and brake levels' report.
pub fn valve_report(r: &ValveRunResult, wall_s: f64) -> String {
    let mut out = String::new();
    let s = &r.summary;
    let _ = writeln!(
        out,
        "{}: {}, {:.2} s; chamber {:.3} bar gauge at the end (max {:.3}), {:.1} K",
        s.scenario,
        s.level,
        s.end_time_s,
        s.final_pressure_gauge_pa / 1e5,
        s.max_pressure_gauge_pa / 1e5,
        s.final_chamber_temperature_k
    );
    if s.regulated_pressure_limited_by_supply {
        let _ = writeln!(
            out,
            "  regulated pressure: the supply's {:.3} bar gauge (K_fc·i/A_fb would be above it)",
            s.regulated_pressure_gauge_pa / 1e5
        );
    } else {
        let _ =
            writeln!(out, "  regulated pressure K_fc·i/A_fb = {:.3} bar gauge", s.regulated_pressure_gauge_pa / 1e5);
    }
    if let Some(m) = &s.pressure_step {
        let f = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3} s"));
        let _ = writeln!(
            out,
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
        let _ = writeln!(
            out,
            "  staircase: gain {:.4} bar/A, linearity {:.2} % of span, hysteresis {}",
            st.static_gain / 1e5,
            st.linearity_percent,
            st.hysteresis_percent.map_or("—".to_string(), |h| format!("{h:.2} % of span"))
        );
    }
    if let Some(b) = &s.brake {
        let _ = writeln!(
            out,
            "  brake: filling {:.3}, torque {:.0} N m (max {:.0}); oil conservation error {:.1e} m³",
            b.final_filling, b.final_torque_nm, b.max_torque_nm, b.max_oil_conservation_error_m3
        );
        if let Some(r) = b.response_time_90_s {
            let _ = writeln!(
                out,
                "  torque response: 90 % of the change {r:.3} s after the step: {} the paper's 1 s requirement",
                if r <= 1.0 { "meets" } else { "FAILS" }
            );
        }
    }
    let _ = writeln!(
        out,
        "  spool mode switches {}; {} steps, {} rejected, {} Jacobians, {} events; {:.3} s wall",
        s.spool_mode_switches,
        s.solver.steps,
        s.solver.rejected_steps,
        s.solver.jacobian_evaluations,
        s.solver.events,
        wall_s
    );
    out
}
