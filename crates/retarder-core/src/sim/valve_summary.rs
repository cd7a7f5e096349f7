//! What a valve- or brake-level run reports (`summary.json`): the figures of the pressure, area
//! and torque steps and of a staircase (sim/response.rs), the air balance, the brake's figures,
//! gathered row by row by [`ValveFigures`] and summarised at the end.

use super::response::{staircase_metrics, step_metrics, StaircaseMetrics, StepMetrics};
use super::series::TimeSeries;
use super::sink::RowSink;
use super::valve_level::{chamber_volume, initial_oil_level, ValveState};
use crate::control::Signal;
use crate::scenario::Scenario;
use crate::solver::SolverStats;
use serde::Serialize;
use std::collections::BTreeMap;

/// What a valve-level run reports in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ValveSummary {
    /// Scenario name.
    pub scenario: String,
    /// Model level.
    pub level: &'static str,
    /// Simulated time [s].
    pub end_time_s: f64,
    /// Final chamber gauge pressure [Pa].
    pub final_pressure_gauge_pa: f64,
    /// Highest chamber gauge pressure [Pa].
    pub max_pressure_gauge_pa: f64,
    /// The steady pressure the valve regulates to at the final current, K_fc·i/A_fb, capped
    /// at the supply gauge pressure [Pa] (docs/physics.md §4).
    pub regulated_pressure_gauge_pa: f64,
    /// Whether the supply caps it (a balanced valve, A_fb = 0, or a current whose K_fc·i/A_fb
    /// is above the supply).
    pub regulated_pressure_limited_by_supply: bool,
    /// Step response of the chamber pressure (current is a step; null when undefined, see
    /// `undefined`).
    pub pressure_step: Option<StepMetrics>,
    /// Step response of the supply-port area (current is a step; null when undefined).
    pub area_step: Option<StepMetrics>,
    /// Why a figure above is null although the current is a step: `{ "area_step": "…" }`.
    pub undefined: BTreeMap<&'static str, String>,
    /// Static characteristic (current is a held table, a staircase).
    pub staircase: Option<StaircaseMetrics>,
    /// Isothermal air mass balance: |m(end) − m(0) − (in − out)| / m(end) with m = P·V/(R·T_s),
    /// V the chamber's volume at that time (it follows the oil at the brake level); a
    /// conservation check when every α = 1 (else the chamber temperature moves and this is
    /// not zero).
    pub air_mass_balance_relative: f64,
    /// Final chamber temperature [K].
    pub final_chamber_temperature_k: f64,
    /// Spool mode switches (stick, slip, end stop).
    pub spool_mode_switches: u64,
    /// The brake's figures (brake level).
    pub brake: Option<BrakeFigures>,
    /// Solver work.
    pub solver: SolverStats,
    /// Number of rows in timeseries.csv [-].
    pub output_rows: usize,
}

/// Requirement of the paper (§1): "the response times may not exceed 1 second" [s].
pub const RESPONSE_REQUIREMENT_S: f64 = 1.0;

/// What a brake-level run adds to the summary.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct BrakeFigures {
    /// Final filling [-].
    pub final_filling: f64,
    /// Final torque [N m].
    pub final_torque_nm: f64,
    /// Highest torque [N m].
    pub max_torque_nm: f64,
    /// Step response of the torque (current is a step; null when undefined, see `undefined`).
    pub torque_step: Option<StepMetrics>,
    /// Time from the current step to 90 % of the final torque change [s].
    pub response_time_90_s: Option<f64>,
    /// Whether that time is within the paper's 1 s.
    pub meets_1_s_requirement: Option<bool>,
    /// Largest |l·b·h + p·V_wc − V_oil| [m³]. The rates conserve this by construction; it
    /// checks that the clamps' snaps onto a limit move no oil.
    pub max_oil_conservation_error_m3: f64,
    /// Switches of the filling's clamp (full, empty).
    pub filling_limit_switches: u64,
    /// Why a figure above is null although the current is a step.
    pub undefined: BTreeMap<&'static str, String>,
}

/// What the valve and brake figures read, kept row by row (a [`RowSink`]): the columns of the
/// step and staircase figures (whose thresholds depend on the final value, so they need the
/// whole record: 24–32 bytes a row, against 8 bytes a column a row for the full table) and
/// running extremes of the rest.
#[derive(Debug, Clone, Default)]
pub struct ValveFigures {
    /// time, chamber pressure, supply area (and torque at the brake level).
    kept: TimeSeries,
    picks: Vec<usize>,
    rows: usize,
    chamber_temperature: Option<usize>,
    final_chamber_temperature_k: Option<f64>,
    filling: Option<usize>,
    final_filling: f64,
    oil_error: Option<usize>,
    max_oil_error: f64,
    max_pressure: f64,
    row: Vec<f64>,
}

/// The columns [`ValveFigures`] keeps whole.
const KEPT: &[&str] = &["time_s", "sump_pressure_gauge_pa", "supply_area_m2", "retarder_torque_nm"];

impl RowSink for ValveFigures {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), super::OutputError> {
        let find = |n: &str| columns.iter().position(|c| *c == n);
        let kept: Vec<&'static str> = KEPT.iter().copied().filter(|n| find(n).is_some()).collect();
        self.picks = kept.iter().filter_map(|n| find(n)).collect();
        self.kept = TimeSeries::new(&kept);
        self.chamber_temperature = find("chamber_temperature_k");
        self.filling = find("filling");
        self.oil_error = find("oil_conservation_error_m3");
        self.max_pressure = f64::NEG_INFINITY;
        Ok(())
    }

    fn push(&mut self, r: &[f64]) -> Result<(), super::OutputError> {
        self.rows += 1;
        self.row.clear();
        self.row.extend(self.picks.iter().map(|&j| r[j]));
        self.max_pressure = self.max_pressure.max(self.row[1]);
        self.kept.data.extend_from_slice(&self.row);
        self.final_chamber_temperature_k = self.chamber_temperature.map(|j| r[j]);
        if let Some(j) = self.filling {
            self.final_filling = r[j];
        }
        if let Some(j) = self.oil_error {
            self.max_oil_error = self.max_oil_error.max(r[j].abs());
        }
        Ok(())
    }
}

pub(super) fn summarize(
    sc: &Scenario,
    current: &Signal,
    f: &ValveFigures,
    fin: &ValveState<f64>,
    t_end: f64,
    switches: u64,
    stats: SolverStats,
) -> ValveSummary {
    let s = &f.kept;
    let t = s.column("time_s");
    let p = s.column("sump_pressure_gauge_pa");
    let a = s.column("supply_area_m2");
    let mut undefined = BTreeMap::new();
    let (pressure_step, area_step) = match current {
        Signal::Step { time_s, .. } => (
            defined("pressure_step", step_metrics(&t, &p, *time_s, t_end), &mut undefined),
            defined("area_step", step_metrics(&t, &a, *time_s, t_end), &mut undefined),
        ),
        _ => (None, None),
    };
    let staircase = match current {
        Signal::Table { time_s, value, hold: true } if time_s.len() >= 2 => {
            // The steady value of each level: the last output row before the next level.
            let ends: Vec<f64> = time_s[1..].iter().copied().chain(std::iter::once(t_end)).collect();
            let levels: Vec<(f64, f64)> = value
                .iter()
                .zip(&ends)
                .filter_map(|(&i, &te)| {
                    t.iter().rposition(|&ti| ti < te - 1e-9 || (te == t_end && ti <= te)).map(|k| (i, p[k]))
                })
                .collect();
            staircase_metrics(&levels)
        }
        _ => None,
    };
    let rt = sc.air.gas_constant_j_kg_k * sc.air.temperature_k;
    let brake = sc.level == crate::scenario::ModelLevel::Brake;
    let m0 = (sc.ambient.pressure_pa + sc.initial.chamber_pressure_gauge_pa)
        * chamber_volume(sc, brake, initial_oil_level(sc))
        / rt;
    let m1 = fin.chamber_pressure_pa * chamber_volume(sc, brake, fin.oil_level_m) / rt;
    let i_end = current.value(t_end);
    ValveSummary {
        scenario: sc.name.clone(),
        level: sc.level.name(),
        end_time_s: t_end,
        final_pressure_gauge_pa: fin.chamber_pressure_pa - sc.ambient.pressure_pa,
        max_pressure_gauge_pa: f.max_pressure,
        regulated_pressure_gauge_pa: sc.valve.reachable_pressure(i_end).0,
        regulated_pressure_limited_by_supply: sc.valve.reachable_pressure(i_end).1,
        pressure_step,
        area_step,
        undefined,
        staircase,
        air_mass_balance_relative: ((m1 - m0) - (fin.air_in_kg - fin.air_out_kg)).abs() / m1,
        final_chamber_temperature_k: f.final_chamber_temperature_k.unwrap_or(sc.air.temperature_k),
        spool_mode_switches: switches,
        brake: None,
        solver: stats,
        output_rows: f.rows,
    }
}

/// The figure if defined; else None, with the reason noted under `name`.
fn defined<T>(name: &'static str, r: Result<T, String>, undefined: &mut BTreeMap<&'static str, String>) -> Option<T> {
    r.map_err(|why| undefined.insert(name, why)).ok()
}

pub(super) fn brake_figures(current: &Signal, f: &ValveFigures, t_end: f64, switches: u64) -> BrakeFigures {
    let s = &f.kept;
    let t = s.column("time_s");
    let torque = s.column("retarder_torque_nm");
    let mut undefined = BTreeMap::new();
    let torque_step = match current {
        Signal::Step { time_s, .. } => {
            defined("torque_step", step_metrics(&t, &torque, *time_s, t_end), &mut undefined)
        }
        _ => None,
    };
    let response = torque_step.and_then(|m| {
        let target = m.initial_value + 0.9 * (m.final_value - m.initial_value);
        let up = m.final_value > m.initial_value;
        t.iter()
            .zip(&torque)
            .find(|(ti, q)| **ti >= m.step_time_s && if up { **q >= target } else { **q <= target })
            .map(|(ti, _)| ti - m.step_time_s)
    });
    BrakeFigures {
        final_filling: f.final_filling,
        final_torque_nm: s.last("retarder_torque_nm").unwrap_or(0.0),
        max_torque_nm: torque.iter().copied().fold(0.0, f64::max),
        torque_step,
        response_time_90_s: response,
        meets_1_s_requirement: response.map(|r| r <= RESPONSE_REQUIREMENT_S),
        max_oil_conservation_error_m3: f.max_oil_error,
        filling_limit_switches: switches,
        undefined,
    }
}
