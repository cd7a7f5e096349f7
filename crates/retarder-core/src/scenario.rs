//! The checked description of one run.
//!
//! A [`Scenario`] is built once from raw input (the `retarder-io` crate validates a TOML file
//! into it) and is then trusted by the models: every value is finite and within its range.
//! `Scenario::default()` is the paper's bus with the 0.32 m brake on a −1.2 % grade (every
//! key at its declared default: `params::resolve` of an empty table, implemented in `params`).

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

/// Which parts of the system are simulated (`model.level`, docs/physics.md §10).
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
    /// The default of `docs/scenario.md` (declared once, in `params::table`).
    fn default() -> Self {
        Scenario::default().road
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
    /// The default of `docs/scenario.md` (declared once, in `params::table`).
    fn default() -> Self {
        Scenario::default().simulation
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
    /// Coolant temperature [°C] (`initial.coolant_temperature_c`; full level).
    pub coolant_temperature_c: f64,
    /// Service-brake temperature [°C] (`initial.service_brake_temperature_c`; full level).
    pub service_brake_temperature_c: f64,
}

impl Default for InitialState {
    /// The default of `docs/scenario.md` (declared once, in `params::table`).
    fn default() -> Self {
        Scenario::default().initial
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
    /// The coolant, its radiator and the derating (`thermal.*`; full level).
    pub thermal: crate::thermal::ThermalParams,
    /// The service brakes' heat (`service_brakes.*`; full level).
    pub service_brakes: crate::thermal::BrakeHeatParams,
    /// The engine brake (`engine_brake.*`; full level; none by default).
    pub engine_brake: crate::engine_brake::EngineBrakeParams,
    /// The retarder's oil as a heat lump (`retarder_oil.*`; full level; none by default).
    pub retarder_oil: crate::thermal::RetarderOilParams,
}

/// Most steps (accepted and rejected) of one run before the solver gives up.
pub const MAX_STEPS: u64 = 50_000_000;

impl Scenario {
    /// The shape of a scenario with every number zero: what [`crate::params::resolve`] fills
    /// in, parameter by parameter. Not a valid scenario.
    pub fn blank() -> Self {
        use crate::control::DriverParams;
        use crate::pneumatics::PortGeometry;
        use crate::vehicle::{GearboxParams, RollingLoad, ShiftMode};
        Self {
            name: String::new(),
            level: ModelLevel::Vehicle,
            vehicle: VehicleParams {
                mass_kg: 0.0,
                wheel_radius_m: 0.0,
                wheel_inertia_kg_m2: 0.0,
                drag_coefficient: 0.0,
                frontal_area_m2: 0.0,
                rolling_c0: 0.0,
                rolling_c2_s2_m2: 0.0,
                rolling_load: RollingLoad::AllWheels,
                wheelbase_m: 0.0,
                cog_to_front_axle_m: 0.0,
                cog_height_m: 0.0,
                drag_height_m: 0.0,
                final_drive_ratio: 0.0,
                final_drive_efficiency: 0.0,
                regularisation_speed_m_s: 0.0,
                max_speed_m_s: 0.0,
                gearbox: GearboxParams {
                    ratios: vec![],
                    shift: ShiftMode::Fixed { gear: 0 },
                    drag_c0_nm: 0.0,
                    drag_c1_nm_s_rad: 0.0,
                    max_engine_rpm: 0.0,
                    braking_downshift: false,
                },
            },
            ambient: Ambient { air_density_kg_m3: 0.0, wind_speed_m_s: 0.0, pressure_pa: 0.0 },
            retarder: RetarderParams {
                rotor_diameter_m: 0.0,
                oil_density_kg_m3: 0.0,
                lambda: crate::retarder::LambdaLaw::Linear { lambda0: 0.0, lambda1: 0.0 },
                max_torque_nm: 0.0,
                max_power_w: 0.0,
                mounting: crate::retarder::Mounting::Secondary,
                fluid: crate::retarder::Fluid::Oil,
            },
            road: Road { adhesion: 0.0 },
            valve: ValveParams {
                spool_mass_kg: 0.0,
                spring_rate_n_m: 0.0,
                viscous_friction_n_s_m: 0.0,
                coulomb_friction_n: 0.0,
                coil_force_n_a: 0.0,
                coil_time_constant_s: 0.0,
                max_current_a: 0.0,
                spool_diameter_m: 0.0,
                ports: PortGeometry {
                    shape: crate::pneumatics::PortShape::Circular,
                    hole_radius_m: 0.0,
                    hole_count: 0,
                    land_half_width_m: 0.0,
                },
                feedback_area_m2: 0.0,
                max_stroke_m: 0.0,
                discharge_coefficient: 0.0,
                supply_pressure_gauge_pa: 0.0,
                dither: crate::pneumatics::dither::Dither {
                    amplitude_a: 0.0,
                    frequency_hz: 0.0,
                    model: crate::pneumatics::dither::DitherModel::Averaged,
                },
            },
            air: Air { gas_constant_j_kg_k: 0.0, heat_capacity_ratio: 0.0, temperature_k: 0.0, laminar_ratio: 0.0 },
            chamber: ChamberCoefficients {
                alpha_in: 0.0,
                alpha_out: 0.0,
                alpha_volume: 0.0,
                wall_conductance_w_k: 0.0,
                wall_temperature_k: 0.0,
            },
            chamber_volume_m3: 0.0,
            sump: SumpParams {
                length_m: 0.0,
                width_m: 0.0,
                oil_volume_m3: 0.0,
                top_height_m: 0.0,
                dead_volume_m3: 0.0,
                rotor_inlet_height_m: 0.0,
                return_height_m: 0.0,
            },
            circuit: CircuitParams {
                circuit_volume_m3: 0.0,
                entry_area_m2: 0.0,
                exit_area_m2: 0.0,
                entry_discharge_coefficient: 0.0,
                exit_discharge_coefficient: 0.0,
                dynamic_pressure_coefficient: 0.0,
                laminar_pressure_pa: 0.0,
            },
            rotor_speed: Signal::Constant(0.0),
            route: Route::constant(0.0, None),
            control: ControlParams {
                mode: crate::control::ControlMode::Filling { demand: Signal::Constant(0.0) },
                max_current_a: 0.0,
                sample_time_s: 0.0,
                stage_schedule: None,
                speed_limits: vec![],
                blending: crate::control::blending::Blending::EngineBrakeFirst,
                stage_reference: crate::control::StageReference::Current,
                oil_protection: crate::thermal::OilProtection { start_c: 0.0, band_k: 0.0, min_factor: 0.0 },
                overlap_compensation: false,
                grade_preview_s: 0.0,
                grade_preview_apply_s: None,
                preview_mass_kg: None,
                preview_band_m_s: 0.0,
                preview_entry_s: 0.0,
            },
            driver: DriverParams {
                service_brakes: false,
                target_speed_m_s: None,
                margin_m_s: 0.0,
                kp_n_s_m: 0.0,
                ki_n_m: 0.0,
                max_force_n: 0.0,
                sample_time_s: 0.0,
            },
            simulation: SimulationParams {
                duration_s: 0.0,
                output_interval_s: 0.0,
                solver: SolverOptions {
                    method: crate::solver::Method::Auto,
                    rtol: 0.0,
                    atol: 0.0,
                    max_step: 0.0,
                    max_steps: MAX_STEPS,
                },
            },
            initial: InitialState {
                speed_m_s: 0.0,
                distance_m: 0.0,
                chamber_pressure_gauge_pa: 0.0,
                coolant_temperature_c: 0.0,
                service_brake_temperature_c: 0.0,
                filling: 0.0,
            },
            thermal: crate::thermal::ThermalParams {
                coolant_heat_capacity_j_k: 0.0,
                thermostat: true,
                thermostat_open_c: 0.0,
                thermostat_full_c: 0.0,
                engine_heat_w: 0.0,
                radiator_conductance_w_k: 0.0,
                ambient_temperature_c: 0.0,
                derate_start_c: 0.0,
                derate_band_k: 0.0,
                min_derate_factor: 0.0,
                coolant_boiling_c: 0.0,
            },
            service_brakes: crate::thermal::BrakeHeatParams {
                heat_capacity_j_k: 0.0,
                cooling_w_k: 0.0,
                cooling_speed_w_s_k_m: 0.0,
                fade_temperature_c: 0.0,
                model: crate::thermal::BrakeModel::Lumped,
                gsrs: crate::thermal::gsrs::GsrsLaw::PUBLISHED,
            },
            engine_brake: crate::engine_brake::EngineBrakeParams {
                kind: crate::engine_brake::EngineBrakeKind::None,
                speed_rpm: vec![],
                torque_nm: vec![],
                stages: vec![],
                time_constant_s: 0.0,
                coolant_heat_share: 0.0,
            },
            retarder_oil: crate::thermal::RetarderOilParams {
                lumped: false,
                heat_capacity_j_k: 0.0,
                exchanger_conductance_w_k: 0.0,
                initial_temperature_c: 0.0,
            },
        }
    }
}

/// A scenario that has passed every range and rule of its declaration
/// (`Scenario::checked`, in `params`): the simulations take it and do not check again. It
/// exists only after the check and borrows the scenario, which cannot change under it.
#[derive(Debug, Clone, Copy)]
pub struct Checked<'a>(&'a Scenario);

impl<'a> Checked<'a> {
    /// A scenario `params` has just checked (the only way to make one).
    pub(crate) fn after_check(sc: &'a Scenario) -> Self {
        Self(sc)
    }

    /// The scenario, for as long as it is borrowed.
    pub fn get(self) -> &'a Scenario {
        self.0
    }
}

impl std::ops::Deref for Checked<'_> {
    type Target = Scenario;
    fn deref(&self) -> &Scenario {
        self.0
    }
}

/// A model's hold on its scenario: borrowed for a run within a caller's scope, or shared
/// ([`std::sync::Arc`]) by a model that outlives its caller's borrow (the FMU's instance owns
/// its model and scenario together without referring into itself).
#[derive(Debug, Clone)]
pub enum ScenarioRef<'a> {
    /// Borrowed for the run.
    Borrowed(&'a Scenario),
    /// Shared ownership.
    Shared(std::sync::Arc<Scenario>),
}

impl std::ops::Deref for ScenarioRef<'_> {
    type Target = Scenario;
    fn deref(&self) -> &Scenario {
        match self {
            ScenarioRef::Borrowed(s) => s,
            ScenarioRef::Shared(s) => s,
        }
    }
}

impl<'a> From<&'a Scenario> for ScenarioRef<'a> {
    fn from(s: &'a Scenario) -> Self {
        ScenarioRef::Borrowed(s)
    }
}

impl From<std::sync::Arc<Scenario>> for ScenarioRef<'static> {
    fn from(s: std::sync::Arc<Scenario>) -> Self {
        ScenarioRef::Shared(s)
    }
}

impl Scenario {
    /// The actuator's static map (valve regulation, sump, circuit, retarder): what the
    /// control unit, the rating check and the retarding chart know of the brake.
    pub fn static_map(&self) -> crate::oil::StaticMap {
        crate::oil::StaticMap {
            coil_force_n_a: self.valve.coil_force_n_a,
            feedback_area_m2: self.valve.feedback_area_m2,
            supply_pressure_gauge_pa: self.valve.supply_pressure_gauge_pa,
            max_current_a: self.control.max_current_a,
            droop_pa: self.valve.apply_droop_pa(),
            sump: self.sump,
            circuit: self.circuit,
            retarder: self.retarder.clone(),
        }
    }
}
