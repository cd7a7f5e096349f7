//! `summary.json`: a level's figures of merit and the run's bookkeeping, with a JSON Schema
//! generated from these types (docs/schema/, `retarder schema`).

use schemars::JsonSchema;
use serde::Serialize;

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
    /// What the loader remarked (keys the chosen modes do not use, …), one line each.
    pub warnings: Vec<String>,
}

/// The JSON Schema of `summary.json` for a level: `"vehicle"`, or `"valve"` (valve and brake
/// levels). `None` for other names.
pub fn summary_schema(level: &str) -> Option<serde_json::Value> {
    let schema = match level {
        "vehicle" => schemars::schema_for!(SummaryFile<super::RunSummary>),
        "valve" => schemars::schema_for!(SummaryFile<super::valve_level::ValveSummary>),
        _ => return None,
    };
    Some(schema.to_value())
}
