//! The scenario file as written: every key optional (absent keys take the paper's
//! defaults), unknown keys rejected. `validate` turns this into a checked `Scenario`.
//! Documented key by key in `docs/scenario.md`.

use serde::Deserialize;

/// Top level of a scenario file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawScenario {
    /// Scenario name (default: the file's stem).
    pub name: Option<String>,
    /// `[model]`.
    pub model: RawModel,
    /// `[simulation]`.
    pub simulation: RawSimulation,
    /// `[initial]`.
    pub initial: RawInitial,
    /// `[vehicle]`.
    pub vehicle: RawVehicle,
    /// `[ambient]`.
    pub ambient: RawAmbient,
    /// `[retarder]`.
    pub retarder: RawRetarder,
    /// `[road]`.
    pub road: RawRoad,
    /// `[route]`.
    pub route: RawRoute,
    /// `[control]`.
    pub control: RawControl,
    /// `[driver]`.
    pub driver: RawDriver,
    /// `[valve]`.
    pub valve: RawValve,
    /// `[pneumatic]`.
    pub pneumatic: RawPneumatic,
    /// `[sump]`.
    pub sump: RawSump,
    /// `[brake]`.
    pub brake: RawBrake,
}

/// `[model]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawModel {
    /// `model.level`.
    pub level: Option<String>,
}

/// `[simulation]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawSimulation {
    pub duration_s: Option<f64>,
    pub output_interval_s: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub max_step_s: Option<f64>,
}

/// `[initial]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawInitial {
    pub chamber_pressure_gauge_pa: Option<f64>,
    pub filling: Option<f64>,
    pub speed_m_s: Option<f64>,
    pub speed_km_h: Option<f64>,
    pub distance_m: Option<f64>,
}

/// `[vehicle]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawVehicle {
    pub mass_kg: Option<f64>,
    pub wheel_radius_m: Option<f64>,
    pub wheel_inertia_kg_m2: Option<f64>,
    pub drag_coefficient: Option<f64>,
    pub frontal_area_m2: Option<f64>,
    pub rolling_resistance: RawRolling,
    pub rolling_resistance_load: Option<String>,
    pub wheelbase_m: Option<f64>,
    pub cog_to_front_axle_m: Option<f64>,
    pub cog_height_m: Option<f64>,
    pub drag_height_m: Option<f64>,
    pub final_drive_ratio: Option<f64>,
    pub final_drive_efficiency: Option<f64>,
    pub regularisation_speed_m_s: Option<f64>,
    pub gearbox: RawGearbox,
}

/// `[vehicle.rolling_resistance]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawRolling {
    pub c0: Option<f64>,
    pub c2_s2_m2: Option<f64>,
}

/// `[vehicle.gearbox]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawGearbox {
    pub ratios: Option<Vec<f64>>,
    pub mode: Option<String>,
    pub gear: Option<i64>,
    pub upshift_rpm: Option<f64>,
    pub downshift_rpm: Option<f64>,
    pub drag_c0_nm: Option<f64>,
    pub drag_c1_nm_s_rad: Option<f64>,
}

/// `[ambient]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawAmbient {
    pub air_density_kg_m3: Option<f64>,
    pub wind_speed_m_s: Option<f64>,
    pub pressure_pa: Option<f64>,
}

/// `[retarder]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawRetarder {
    pub rotor_diameter_m: Option<f64>,
    pub oil_density_kg_m3: Option<f64>,
    pub lambda0: Option<f64>,
    pub lambda1: Option<f64>,
    pub lambda_table: Option<RawLambdaTable>,
    pub max_torque_nm: Option<f64>,
    pub max_power_w: Option<f64>,
    pub circuit_volume_m3: Option<f64>,
    pub entry_area_m2: Option<f64>,
    pub exit_area_m2: Option<f64>,
    pub entry_discharge_coefficient: Option<f64>,
    pub exit_discharge_coefficient: Option<f64>,
    pub dynamic_pressure_coefficient: Option<f64>,
    pub oil_laminar_pressure_pa: Option<f64>,
}

/// `retarder.lambda_table`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLambdaTable {
    pub filling: Vec<f64>,
    pub lambda: Vec<f64>,
}

/// `[road]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawRoad {
    pub adhesion: Option<f64>,
}

/// `[route]`: exactly one of `grade_percent`, `segments`, `sine`, `file`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawRoute {
    pub grade_percent: Option<f64>,
    pub length_m: Option<f64>,
    pub start_elevation_m: Option<f64>,
    pub segments: Option<Vec<RawSegment>>,
    pub sine: Option<RawSine>,
    pub file: Option<String>,
    pub smoothing_window_m: Option<f64>,
}

/// One element of `route.segments`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSegment {
    pub length_m: f64,
    pub grade_percent: f64,
}

/// `route.sine`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSine {
    pub mean_percent: f64,
    pub amplitude_percent: f64,
    pub wavelength_m: f64,
    #[serde(default)]
    pub phase_rad: f64,
}

/// `[control]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawControl {
    pub mode: Option<String>,
    /// A number or a signal table (`{ kind = "step", … }`), parsed by `validate::signal`.
    pub filling: Option<toml::Value>,
    /// Coil current: a number or a signal table.
    pub current_a: Option<toml::Value>,
    pub stage: Option<i64>,
    pub stage_demands: Option<Vec<f64>>,
    pub set_speed_m_s: Option<f64>,
    pub set_speed_km_h: Option<f64>,
    pub max_current_a: Option<f64>,
    pub pid: RawPid,
}

/// `[control.pid]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawPid {
    pub kp: Option<f64>,
    pub ki: Option<f64>,
    pub kd: Option<f64>,
    pub sample_time_s: Option<f64>,
    pub closed_loop_time_constant_s: Option<f64>,
}

/// `[driver]`: the service brakes.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawDriver {
    pub service_brakes: Option<bool>,
    pub target_speed_m_s: Option<f64>,
    pub target_speed_km_h: Option<f64>,
    pub service_brake_margin_m_s: Option<f64>,
    pub kp_n_s_m: Option<f64>,
    pub ki_n_m: Option<f64>,
    pub max_force_n: Option<f64>,
    pub sample_time_s: Option<f64>,
}

/// `[valve]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawValve {
    pub spool_mass_kg: Option<f64>,
    pub spring_rate_n_m: Option<f64>,
    pub viscous_friction_n_s_m: Option<f64>,
    pub coulomb_friction_n: Option<f64>,
    pub coil_force_n_a: Option<f64>,
    pub coil_time_constant_s: Option<f64>,
    pub max_current_a: Option<f64>,
    pub spool_diameter_m: Option<f64>,
    pub spool_land_width_m: Option<f64>,
    pub hole_radius_m: Option<f64>,
    pub hole_count: Option<i64>,
    pub port_shape: Option<String>,
    pub slot_width_m: Option<f64>,
    pub area_table: Option<RawAreaTable>,
    pub feedback_area_m2: Option<f64>,
    pub max_stroke_m: Option<f64>,
    pub discharge_coefficient: Option<f64>,
    pub supply_pressure_gauge_pa: Option<f64>,
    pub chamber_volume_m3: Option<f64>,
}

/// `valve.area_table`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAreaTable {
    pub position_m: Vec<f64>,
    pub area_m2: Vec<f64>,
}

/// `[pneumatic]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawPneumatic {
    pub gas_constant_j_kg_k: Option<f64>,
    pub heat_capacity_ratio: Option<f64>,
    pub air_temperature_k: Option<f64>,
    pub laminar_ratio: Option<f64>,
    pub alpha_in: Option<f64>,
    pub alpha_out: Option<f64>,
    pub alpha_volume: Option<f64>,
}

/// `[sump]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawSump {
    pub length_m: Option<f64>,
    pub width_m: Option<f64>,
    pub oil_volume_m3: Option<f64>,
    pub top_height_m: Option<f64>,
    pub dead_volume_m3: Option<f64>,
    pub rotor_inlet_height_m: Option<f64>,
    pub return_height_m: Option<f64>,
}

/// `[brake]` (brake level).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawBrake {
    /// Rotor speed: a number or a signal table.
    pub rotor_speed_rad_s: Option<toml::Value>,
}
