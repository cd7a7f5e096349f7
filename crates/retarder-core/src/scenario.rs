//! The checked description of one run.
//!
//! A [`Scenario`] is built once from raw input (the `retarder-io` crate validates a TOML file
//! into it) and is then trusted by the models: every value is finite and within its range.
//! `Scenario::default()` is the paper's bus with the 0.32 m brake on a −1.2 % grade.

use crate::control::Signal;
use crate::control::{ControlParams, DriverParams};
use crate::oil::{CircuitParams, SumpParams};
use crate::pneumatics::chamber::ChamberCoefficients;
use crate::pneumatics::{Air, ValveParams};
use crate::retarder::RetarderParams;
use crate::route::Route;
use crate::solver::SolverOptions;
use crate::vehicle::{Ambient, VehicleParams};
use serde::Serialize;

/// Which parts of the system are simulated (`model.level`, MODEL.md §10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelLevel {
    /// Vehicle on a route, the filling is the brake's input (§1–2).
    Vehicle,
    /// Current → spool → chamber pressure (§4).
    Valve,
    /// Current → filling → torque at a given rotor speed (§4–5).
    Brake,
    /// All of it on a route (§1–7).
    Full,
}

impl ModelLevel {
    /// The key's value.
    pub fn name(self) -> &'static str {
        match self {
            ModelLevel::Vehicle => "vehicle",
            ModelLevel::Valve => "valve",
            ModelLevel::Brake => "brake",
            ModelLevel::Full => "full",
        }
    }
}

/// Road surface (`road.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Road {
    /// Adhesion coefficient available to the driven axle μ [-] (`road.adhesion`).
    pub adhesion: f64,
}

impl Default for Road {
    fn default() -> Self {
        Self { adhesion: 0.8 }
    }
}

/// Run settings (`simulation.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimulationParams {
    /// Longest simulated time [s] (`simulation.duration_s`); a run also ends at the route's end.
    pub duration_s: f64,
    /// Output grid spacing [s] (`simulation.output_interval_s`).
    pub output_interval_s: f64,
    /// Integrator tolerances and limits (`simulation.rtol`, `.atol`, `.max_step_s`).
    pub solver: SolverOptions,
}

impl Default for SimulationParams {
    fn default() -> Self {
        Self { duration_s: 600.0, output_interval_s: 1.0, solver: SolverOptions::default() }
    }
}

/// Initial state (`initial.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InitialState {
    /// Speed [m/s] (`initial.speed_m_s`).
    pub speed_m_s: f64,
    /// Horizontal distance along the route [m] (`initial.distance_m`).
    pub distance_m: f64,
    /// Chamber gauge pressure [Pa] (`initial.chamber_pressure_gauge_pa`; valve and brake levels).
    pub chamber_pressure_gauge_pa: f64,
    /// Filling of the working circuit [-] (`initial.filling`; brake level).
    pub filling: f64,
}

impl Default for InitialState {
    fn default() -> Self {
        Self { speed_m_s: 50.0 * crate::constants::KMH, distance_m: 0.0, chamber_pressure_gauge_pa: 0.0, filling: 0.0 }
    }
}

/// Everything one run needs, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    /// Name used for the output folder and in summaries.
    pub name: String,
    /// Model level.
    pub level: ModelLevel,
    /// The vehicle.
    pub vehicle: VehicleParams,
    /// Ambient conditions.
    pub ambient: Ambient,
    /// The retarder.
    pub retarder: RetarderParams,
    /// The road surface.
    pub road: Road,
    /// The proportional valve (`valve.*`).
    pub valve: ValveParams,
    /// Air properties (`pneumatic.*`).
    pub air: Air,
    /// The chamber's polytropic coefficients (`pneumatic.alpha_*`).
    pub chamber: ChamberCoefficients,
    /// The chamber's volume [m³] (`valve.chamber_volume_m3`, default the sump's air space).
    pub chamber_volume_m3: f64,
    /// The oil sump (`sump.*`).
    pub sump: SumpParams,
    /// The brake's working circuit (`retarder.circuit_volume_m3`, `.entry_area_m2`, …).
    pub circuit: CircuitParams,
    /// Rotor speed at the brake level [rad/s] (`brake.rotor_speed_rad_s`, constant or signal).
    pub rotor_speed: Signal,
    /// The route.
    pub route: Route,
    /// The control unit.
    pub control: ControlParams,
    /// The driver's use of the service brakes.
    pub driver: DriverParams,
    /// Run settings.
    pub simulation: SimulationParams,
    /// Initial state.
    pub initial: InitialState,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "scenario".into(),
            level: ModelLevel::Vehicle,
            vehicle: VehicleParams::default(),
            ambient: Ambient::default(),
            retarder: RetarderParams::default(),
            road: Road::default(),
            valve: ValveParams::default(),
            air: Air::default(),
            chamber: ChamberCoefficients::default(),
            chamber_volume_m3: SumpParams::default().air_volume(SumpParams::default().full_level()),
            sump: SumpParams::default(),
            circuit: CircuitParams::default(),
            rotor_speed: Signal::Constant(RetarderParams::default().speed_for_torque(1.0, 4000.0)),
            route: Route::constant(-1.2, None),
            control: ControlParams::default(),
            driver: DriverParams::for_vehicle(&VehicleParams::default()),
            simulation: SimulationParams::default(),
            initial: InitialState::default(),
        }
    }
}
