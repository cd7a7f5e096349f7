//! Hybrid simulation of each model level.
//!
//! A level is a continuous system (packed into a fixed-size state array in exactly one
//! place, its `pack`/`unpack`) plus a discrete mode (route piece, gear, held demand) that
//! changes only at events and time stops. [`run`] picks the level's driver.

pub mod actuator;
pub mod chain_summary;
pub mod engine_brake_part;
pub mod envelope;
pub mod full_level;
pub mod hybrid;
pub mod layout;
pub mod part;
pub mod preview;
pub mod report;
pub mod response;
pub mod retarder_oil_part;
pub mod ripple;
pub mod series;
pub mod sink;
pub mod summary;
pub mod valve_level;
pub mod valve_summary;
pub mod vehicle_level;

pub use envelope::Envelope;
pub use series::TimeSeries;
pub use sink::{Discard, OutputError, RowSink};
pub use summary::RunSummary;

use crate::scenario::{ModelLevel, Scenario};
use crate::solver::SolverError;
use thiserror::Error;

/// Why a run failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The integrator failed.
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// The level is not implemented yet.
    #[error(
        "model.level = \"{0}\" is not available yet (this version simulates \"vehicle\", \"valve\" and \"brake\")"
    )]
    UnsupportedLevel(&'static str),
    /// The valve and brake levels need `control.mode = "current"`.
    #[error("model.level = \"valve\" or \"brake\" needs control.mode = \"current\"")]
    NeedsCurrent,
    /// The output sink could not take a row (a full disk, a closed pipe).
    #[error("cannot write the output rows: {0}")]
    Output(OutputError),
    /// The scenario breaks a parameter's range or a rule between parameters.
    #[error("invalid scenario: {}", .0.iter().map(|i| i.to_string()).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<crate::params::Issue>),
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// `simulation.duration_s` was reached.
    Duration,
    /// The end of the route was reached.
    RouteEnd,
    /// The vehicle came to a stop (speed fell below 0.05 m/s).
    Stopped,
}

/// The outcome of one run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Output rows on the output grid (plus the final instant).
    pub series: TimeSeries,
    /// Figures of merit.
    pub summary: RunSummary,
    /// The located events (route pieces, gear shifts, the end), in order.
    pub events: Vec<vehicle_level::EventRecord>,
}

/// Progress callback: fraction of the run done, in [0, 1].
pub type Progress<'a> = &'a mut dyn FnMut(f64);

/// Runs a vehicle-level scenario (checked by [`vehicle_level::simulate`]).
pub fn run(scenario: &Scenario, progress: Progress<'_>) -> Result<RunResult, SimError> {
    match scenario.level {
        ModelLevel::Vehicle => vehicle_level::simulate(scenario, progress),
        other => Err(SimError::UnsupportedLevel(other.name())),
    }
}

/// The outcome of a run at any level.
#[derive(Debug, Clone)]
pub enum LevelResult {
    /// `model.level = "vehicle"`.
    Vehicle(RunResult),
    /// `model.level = "valve"` or `"brake"`.
    Valve(valve_level::ValveRunResult),
    /// `model.level = "full"`.
    Full(Box<full_level::FullRunResult>),
}

impl LevelResult {
    /// Simulated time [s].
    pub fn end_time_s(&self) -> f64 {
        match self {
            LevelResult::Vehicle(r) => r.summary.end_time_s,
            LevelResult::Valve(r) => r.summary.end_time_s,
            LevelResult::Full(r) => r.summary.vehicle.end_time_s,
        }
    }

    /// The time series.
    pub fn series(&self) -> &TimeSeries {
        match self {
            LevelResult::Vehicle(r) => &r.series,
            LevelResult::Valve(r) => &r.series,
            LevelResult::Full(r) => &r.series,
        }
    }

    /// Replaces the time series (the rows a sink kept, or a figure's envelope of them).
    pub fn set_series(&mut self, series: TimeSeries) {
        match self {
            LevelResult::Vehicle(r) => r.series = series,
            LevelResult::Valve(r) => r.series = series,
            LevelResult::Full(r) => r.series = series,
        }
    }
}

/// Runs a scenario at its model level, keeping every row in the result's series.
pub fn run_level(scenario: &Scenario, progress: Progress<'_>) -> Result<LevelResult, SimError> {
    let mut series = TimeSeries::default();
    let mut r = run_level_into(scenario, progress, &mut series)?;
    r.set_series(series);
    Ok(r)
}

/// Runs a scenario at its model level, handing each row to `sink` as it is produced; the
/// result's series is empty (its columns only). Memory does not grow with the duration, the
/// valve and brake levels' step figures aside (they keep 3–4 columns).
pub fn run_level_into(
    scenario: &Scenario,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<LevelResult, SimError> {
    run_checked_into(scenario.checked().map_err(SimError::Invalid)?, progress, sink)
}

/// [`run_level_into`] of a checked scenario (no second check: a caller that runs one scenario
/// many times checks it once).
pub fn run_checked_into(
    scenario: crate::scenario::Checked<'_>,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<LevelResult, SimError> {
    match scenario.level {
        ModelLevel::Vehicle => vehicle_level::simulate_checked(scenario, progress, sink).map(LevelResult::Vehicle),
        ModelLevel::Valve | ModelLevel::Brake => {
            valve_level::simulate_checked(scenario, progress, sink).map(LevelResult::Valve)
        }
        // The composition follows the scenario: the engine brake and the retarder's oil are
        // parts only when fitted, so a chain without them has exactly the paper's states.
        ModelLevel::Full => {
            use engine_brake_part::EngineBrake;
            use full_level::{simulate_with, states_with};
            use retarder_oil_part::RetarderOil;
            let sc = scenario;
            match (EngineBrake::of(&sc.engine_brake), RetarderOil::of(&sc.retarder_oil)) {
                (None, None) => simulate_with::<part::NoPart, { full_level::N }>(sc, part::NoPart, progress, sink),
                (Some(eb), None) => {
                    simulate_with::<EngineBrake, { states_with::<EngineBrake>() }>(sc, eb, progress, sink)
                }
                (None, Some(oil)) => {
                    simulate_with::<RetarderOil, { states_with::<RetarderOil>() }>(sc, oil, progress, sink)
                }
                (Some(eb), Some(oil)) => simulate_with::<
                    (EngineBrake, RetarderOil),
                    { states_with::<(EngineBrake, RetarderOil)>() },
                >(sc, (eb, oil), progress, sink),
            }
        }
        .map(|r| LevelResult::Full(Box::new(r))),
    }
}
