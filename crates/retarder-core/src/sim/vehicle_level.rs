//! `model.level = "vehicle"`: the vehicle on a route, the filling is the brake's input
//! (docs/physics.md §1, §2, §6 at filling level).
//!
//! Continuous state (packed only by [`VehicleState::pack`]/[`VehicleState::unpack`]):
//!
//! ```text
//! dx/dt        = v·cos θ                         horizontal route distance
//! dv/dt        = a                               eq V1 (vehicle::forces)
//! dE_gravity   = F_grade·v                       (= m·g·(−dz/dt))
//! dE_retarder  = T_ret·ω_p
//! dE_drag      = T_drag·ω_p
//! dE_air       = F_air·v
//! dE_rolling   = F_roll·v
//! dE_service   = F_service·v
//! dE_final     = (1/η_fd − 1)·(T_ret + T_drag)·ω_p   final-drive loss
//! ```
//! so that `E_gravity = ΔE_kin + E_retarder + E_drag + E_air + E_rolling + E_service + E_final`
//! holds to the integration tolerance (energy closure, checked in the tests).
//!
//! Discrete mode: route piece (grade segment), gear, held brake demand (stage, PID). Events:
//! end of the piece, end of the route, standstill, up- and downshift. Time stops: controller
//! samples, the demand signal's breakpoints, the run's duration.

use super::hybrid::{self, Model, StopUpdate};
use super::sink::{RowSink, Tee};
use super::summary::{summarize, SummaryInput, VehicleFigures};
use super::{EndReason, Progress, RunResult, SimError, TimeSeries};
use crate::constants::KMH;
use crate::control::unit::{ControlUnit, IdealFilling};
use crate::control::{ControlMode, Driver, Signal};
use crate::real::Real;
use crate::scenario::Scenario;
use crate::solver::{Direction, Method, OdeSystem};
use crate::vehicle::{Coefficients, Forces, LongitudinalInput, ShiftMode};
use serde::Serialize;

/// Number of continuous states.
pub const N: usize = <VehicleState<f64> as crate::sim::layout::Layout<f64>>::LEN;

/// Speed below which a run counts as stopped [m/s].
pub const STOP_SPEED_M_S: f64 = 0.05;

crate::named_state! {
    /// Cumulative energies [J] since the start of the run (`T`: f64, or a dual number).
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    pub struct Energies<T = f64> {
        /// Work done by gravity (positive on a descent).
        pub gravity_j: T,
        /// Absorbed by the retarder.
        pub retarder_j: T,
        /// Absorbed by the engine drag.
        pub drag_j: T,
        /// Done against the air.
        pub air_j: T,
        /// Done against rolling resistance.
        pub rolling_j: T,
        /// Absorbed by the service brakes.
        pub service_j: T,
        /// Lost in the final drive.
        pub final_drive_j: T,
    }
}

impl<D: Real> Energies<D> {
    /// The rates of the energies: the power of each force [W] (docs/physics.md §1); `k` gives
    /// the final drive's loss factor 1/η_fd − 1, which the other driveline parts' torque
    /// `t_part` passes through too (their own work is their own integral, sim::part).
    pub fn rates(k: &Coefficients, v: D, omega: D, t_ret: D, t_drag: D, t_part: D, f: &Forces<D>) -> Self {
        Self {
            gravity_j: f.grade_n * v,
            retarder_j: t_ret * omega,
            drag_j: t_drag * omega,
            air_j: f.air_n * v,
            rolling_j: f.rolling_n * v,
            service_j: f.service_n * v,
            final_drive_j: (t_ret + t_drag + t_part) * omega * k.final_drive_loss,
        }
    }
}

crate::named_state! {
    /// The continuous state of the vehicle level.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct VehicleState<T = f64> {
        /// Horizontal route distance x [m].
        pub distance_m: T,
        /// Speed along the road v [m/s].
        pub speed_m_s: T,
        /// Cumulative energies.
        pub energy: Energies<T> = "energy_",
    }
}

/// The discrete mode, constant between events and time stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Route piece whose grade holds.
    pub piece: usize,
    /// Engaged gear (1-based, 0 = neutral).
    pub gear: usize,
    /// Brake demand held by a sampled controller or the stage switch (unused when the demand
    /// is a signal).
    pub held_demand: f64,
    /// Service-brake force held by the driver [N].
    pub service_force_n: f64,
    /// A grade set from outside (a co-simulation host's input) instead of the route's [%];
    /// `None` in a scenario's own run.
    pub grade_override_percent: Option<f64>,
}

/// A discrete change of the vehicle level, located by the solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EventRecord {
    /// When [s].
    pub time_s: f64,
    /// Where: horizontal route distance [m].
    pub distance_m: f64,
    /// What.
    pub kind: EventKind,
}

/// What happened at an [`EventRecord`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EventKind {
    /// A route piece ended; the next holds from here.
    PieceEnd {
        /// Index of the piece now driven.
        next_piece: usize,
    },
    /// The gearbox shifted.
    Shift {
        /// The gear now engaged.
        to_gear: usize,
    },
    /// The end of the route (the run ends).
    RouteEnd,
    /// Standstill (the run ends).
    Stopped,
}

/// The sample instants `k·T_s` of a sampled controller (none if `period` is `None`).
pub(crate) struct SampleClock {
    period: Option<f64>,
    k: u64,
}

impl SampleClock {
    pub(crate) fn new(period: Option<f64>) -> Self {
        Self { period, k: 0 }
    }

    /// The next sample instant [s] (infinite without a controller).
    pub(crate) fn next(&self) -> f64 {
        self.period.map_or(f64::INFINITY, |p| self.k as f64 * p)
    }

    /// Whether a sample is due at `t`; if so, it is consumed.
    pub(crate) fn take_if_due(&mut self, t: f64) -> bool {
        let due = t >= self.next() - 1e-12;
        if due {
            self.k += 1;
        }
        due
    }
}

/// Everything computed at one instant (the RHS and the output rows use the same values).
#[derive(Debug, Clone, Copy)]
pub struct Evaluation {
    /// Grade [%].
    pub grade_percent: f64,
    /// cos θ.
    pub cos_theta: f64,
    /// Propeller-shaft speed ω_p [rad/s].
    pub omega_p: f64,
    /// Brake demand u [-].
    pub demand: f64,
    /// Filling p after the control unit's torque limit [-].
    pub filling: f64,
    /// Whether the control unit's torque limit (or, at the full level, the derating) cut the
    /// demand: a filling below the demand, or a PID that asked for more than the limit.
    pub torque_limited: bool,
    /// Retarder torque [N m].
    pub retarder_torque_nm: f64,
    /// Engine drag torque [N m].
    pub drag_torque_nm: f64,
    /// Forces and acceleration.
    pub forces: Forces,
}

/// The vehicle level: the ODE system in its current mode, and the sampled controllers that
/// change the mode (the control unit, the driver), as one [`Model`] of the hybrid driver.
/// The control unit is the full level's, commanding an ideal actuator that sets the filling
/// ([`IdealFilling`]); the torque limit applies continuously, at the present rotor speed.
pub struct VehicleSystem<'a> {
    sc: &'a Scenario,
    balance: VehicleBalance,
    /// The current mode.
    pub mode: Mode,
    demand_signal: Option<&'a Signal>,
    /// The control unit (sampled in constant-speed mode and under a stage schedule).
    pub unit: ControlUnit<IdealFilling>,
    unit_clock: SampleClock,
    driver: Option<Driver>,
    driver_clock: SampleClock,
    breakpoints: Vec<f64>,
    /// Gear shifts so far.
    pub shifts: u32,
    /// The located events so far.
    pub events: Vec<EventRecord>,
}

impl<'a> VehicleSystem<'a> {
    /// The system for a scenario, in its initial mode.
    pub fn new(sc: &'a Scenario) -> Self {
        let omega0 = sc.vehicle.propshaft_speed(sc.initial.speed_m_s);
        let (demand_signal, held) = match &sc.control.mode {
            ControlMode::Filling { demand } => (Some(demand), 0.0),
            ControlMode::Stage { stage, demands } => (None, if *stage == 0 { 0.0 } else { demands[*stage - 1] }),
            ControlMode::ConstantSpeed { .. } | ControlMode::Current { .. } => (None, 0.0),
        };
        let mode = Mode {
            piece: sc.route.piece_at(sc.initial.distance_m),
            gear: sc.vehicle.gearbox.initial_gear(omega0),
            held_demand: held,
            grade_override_percent: None,
            service_force_n: 0.0,
        };
        let t_end = sc.simulation.duration_s;
        let mut breakpoints: Vec<f64> = match &sc.control.mode {
            ControlMode::Filling { demand } => {
                demand.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end).collect()
            }
            _ => vec![],
        };
        breakpoints.sort_by(f64::total_cmp);
        let unit = ControlUnit::new(&sc.control, IdealFilling { retarder: sc.retarder.clone() }, None);
        // Sampled where its command changes between samples: the PID, a stage schedule.
        let sampled = match &sc.control.mode {
            ControlMode::ConstantSpeed { .. } => true,
            ControlMode::Stage { .. } => sc.control.stage_schedule.is_some(),
            ControlMode::Filling { .. } | ControlMode::Current { .. } => false,
        };
        let unit_clock = SampleClock::new(sampled.then(|| unit.sample_time_s()));
        let driver = Driver::new(sc.driver, sc.control.mode.set_speed_m_s());
        let driver_clock = SampleClock::new(driver.as_ref().map(|d| d.params.sample_time_s));
        Self {
            sc,
            balance: VehicleBalance::new(sc),
            mode,
            demand_signal,
            unit,
            unit_clock,
            driver,
            driver_clock,
            breakpoints,
            shifts: 0,
            events: vec![],
        }
    }

    /// Evaluates the model at `(t, state)` in the current mode.
    pub fn evaluate(&self, t: f64, st: &VehicleState) -> Evaluation {
        let sc = self.sc;
        let omega = self.balance.propshaft_speed(st.speed_m_s);
        let demand = match self.demand_signal {
            Some(s) => s.value(t),
            None => self.mode.held_demand,
        }
        .clamp(0.0, 1.0);
        // The rotor turns at k·ω_p (1 on the propeller shaft, G·s on the gearbox input); its
        // torque reaches the propeller shaft as k·T.
        let k = sc.retarder.rotor_ratio(sc.vehicle.gearbox.ratio(self.mode.gear));
        let (filling, t_rotor) = sc.retarder.limited(demand, omega * k);
        let t_ret = t_rotor * k;
        let b = self.balance.at(sc, &self.mode, st.distance_m, st.speed_m_s, t_ret, 0.0);
        Evaluation {
            grade_percent: b.grade_percent,
            cos_theta: b.cos_theta,
            omega_p: b.omega_p,
            demand,
            filling,
            torque_limited: demand > filling + 1e-12 || self.unit.pid_limited(),
            retarder_torque_nm: t_ret,
            drag_torque_nm: b.drag_torque_nm,
            forces: b.forces,
        }
    }
}

/// The vehicle's force balance at one instant, for any number type.
#[derive(Debug, Clone, Copy)]
pub struct Balance<D> {
    /// Grade [%].
    pub grade_percent: f64,
    /// cos θ.
    pub cos_theta: f64,
    /// Propeller-shaft speed ω_p [rad/s].
    pub omega_p: D,
    /// Engine drag torque [N m].
    pub drag_torque_nm: D,
    /// Forces and acceleration.
    pub forces: Forces<D>,
}

/// The vehicle component: the force balance (eq V1) of one scenario, with the retarder's
/// torque as its input (the brake's coupling). Its constant factors are formed once, in
/// [`Self::new`]: the [`Coefficients`] of eq V1, 1/ω_reg of the engine drag's sign, and
/// sin θ, cos θ of every route segment; an evaluation then divides by nothing and takes no
/// square root on a segment route.
#[derive(Debug, Clone)]
pub struct VehicleBalance {
    k: Coefficients,
    /// 1/ω_reg [s/rad], ω_reg = i_fd·v_reg/r.
    inv_omega_reg_s: f64,
    /// (grade [%], sin θ, cos θ) of each route segment (none for a sine route).
    slopes: Vec<(f64, f64, f64)>,
}

impl VehicleBalance {
    /// The balance of `sc`'s vehicle on `sc`'s route.
    pub fn new(sc: &Scenario) -> Self {
        let veh = &sc.vehicle;
        let slopes = match &sc.route.profile {
            crate::route::RouteProfile::Segments { segments } => segments
                .iter()
                .map(|s| {
                    let (sin_t, cos_t) = crate::route::slope_sin_cos(s.grade_percent);
                    (s.grade_percent, sin_t, cos_t)
                })
                .collect(),
            crate::route::RouteProfile::Sine { .. } => vec![],
        };
        Self {
            k: Coefficients::new(veh, &sc.ambient),
            inv_omega_reg_s: 1.0 / veh.propshaft_speed(veh.regularisation_speed_m_s),
            slopes,
        }
    }

    /// The constant factors of eq V1.
    pub fn coefficients(&self) -> &Coefficients {
        &self.k
    }

    /// Propeller-shaft speed ω_p = v·i_fd/r [rad/s] at speed `v` [m/s].
    pub fn propshaft_speed<D: Real>(&self, v: D) -> D {
        v * self.k.propshaft_rad_m
    }

    /// (grade [%], sin θ, cos θ) in mode `mode` at distance `x`.
    fn slope(&self, sc: &Scenario, mode: &Mode, x: f64) -> (f64, f64, f64) {
        if let Some(g) = mode.grade_override_percent {
            let (sin_t, cos_t) = crate::route::slope_sin_cos(g);
            return (g, sin_t, cos_t);
        }
        match self.slopes.get(mode.piece) {
            Some(&s) => s,
            None => {
                let g = sc.route.grade_in(mode.piece, x);
                let (sin_t, cos_t) = crate::route::slope_sin_cos(g);
                (g, sin_t, cos_t)
            }
        }
    }

    /// The balance in mode `mode` at distance `x` and speed `v`, with the retarder's torque
    /// `t_ret` and the other driveline parts' `t_part` on the propeller shaft (`sc` is the
    /// scenario this balance was formed for).
    pub fn at<D: Real>(&self, sc: &Scenario, mode: &Mode, x: f64, v: D, t_ret: D, t_part: D) -> Balance<D> {
        let (grade, sin_t, cos_t) = self.slope(sc, mode, x);
        let omega = self.propshaft_speed(v);
        let t_drag = sc.vehicle.gearbox.drag_torque_of(mode.gear, omega, self.inv_omega_reg_s);
        let forces = self.k.longitudinal(&LongitudinalInput {
            speed_m_s: v,
            sin_theta: sin_t,
            cos_theta: cos_t,
            propshaft_torque_nm: t_drag + t_ret + t_part,
            service_force_n: mode.service_force_n,
        });
        Balance { grade_percent: grade, cos_theta: cos_t, omega_p: omega, drag_torque_nm: t_drag, forces }
    }
}

fn upshift(sc: &Scenario, mode: &Mode) -> Option<(f64, usize)> {
    match sc.vehicle.gearbox.shift {
        ShiftMode::Automatic { upshift_rpm, .. } if mode.gear < sc.vehicle.gearbox.ratios.len() => {
            Some((upshift_rpm, mode.gear + 1))
        }
        _ => None,
    }
}

fn downshift(sc: &Scenario, mode: &Mode) -> Option<(f64, usize)> {
    match sc.vehicle.gearbox.shift {
        ShiftMode::Automatic { downshift_rpm, .. } if mode.gear > 1 => Some((downshift_rpm, mode.gear - 1)),
        _ => None,
    }
}

/// Number of event slots of the vehicle component.
pub const EVENTS: usize = ev::COUNT;

/// The vehicle component's event functions at distance `x`, speed `v`, into `g[..EVENTS]`:
/// the end of the route piece, the end of the route, standstill, up- and downshift.
pub fn vehicle_events(sc: &Scenario, mode: &Mode, x: f64, v: f64, g: &mut [f64]) {
    let end = sc.route.piece_end(mode.piece);
    g[ev::PIECE_END] = if end.is_finite() { x - end } else { -1.0 };
    g[ev::ROUTE_END] = sc.route.length_m.map_or(-1.0, |l| x - l);
    g[ev::STOP] = v - STOP_SPEED_M_S;
    let rpm = sc.vehicle.gearbox.engine_rpm(mode.gear, sc.vehicle.propshaft_speed(v));
    g[ev::UPSHIFT] = upshift(sc, mode).map_or(-1.0, |(up, _)| rpm - up);
    g[ev::DOWNSHIFT] = downshift(sc, mode).map_or(1.0, |(down, _)| rpm - down);
}

/// Which crossings of slot `i` count.
pub fn vehicle_direction(i: usize) -> Direction {
    match i {
        ev::STOP | ev::DOWNSHIFT => Direction::Falling,
        _ => Direction::Rising,
    }
}

/// Fires the vehicle component's slot `index` at distance `x`: the next route piece, a gear
/// shift, or the end of the run.
pub fn vehicle_fire(sc: &Scenario, mode: &mut Mode, index: usize, x: f64) -> (EventKind, Option<EndReason>) {
    match index {
        ev::PIECE_END => {
            mode.piece = (mode.piece + 1).max(sc.route.piece_at(x));
            (EventKind::PieceEnd { next_piece: mode.piece }, None)
        }
        ev::ROUTE_END => (EventKind::RouteEnd, Some(EndReason::RouteEnd)),
        ev::STOP => (EventKind::Stopped, Some(EndReason::Stopped)),
        ev::UPSHIFT | ev::DOWNSHIFT => {
            let next = if index == ev::UPSHIFT { upshift(sc, mode) } else { downshift(sc, mode) };
            mode.gear = next.map_or(mode.gear, |(_, g)| g);
            (EventKind::Shift { to_gear: mode.gear }, None)
        }
        _ => unreachable!("the vehicle has {} event slots", ev::COUNT),
    }
}

/// Event indices of [`VehicleSystem`].
mod ev {
    pub const PIECE_END: usize = 0;
    pub const ROUTE_END: usize = 1;
    pub const STOP: usize = 2;
    pub const UPSHIFT: usize = 3;
    pub const DOWNSHIFT: usize = 4;
    pub const COUNT: usize = 5;
}

impl OdeSystem<N> for VehicleSystem<'_> {
    fn state_names(&self) -> &[&'static str] {
        VehicleState::state_names()
    }

    fn passive_tail(&self) -> usize {
        7
    }

    /// Distance and speed control the steps (absolute tolerance `simulation.atol` in m and
    /// m/s); the energies are diagnostic integrals that ride along.
    fn atol_scale(&self) -> [f64; N] {
        let mut s = [f64::INFINITY; N];
        s[0] = 1.0;
        s[1] = 1.0;
        s
    }

    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        let st = VehicleState::unpack(y);
        let e = self.evaluate(t, &st);
        let v = st.speed_m_s;
        let rate = VehicleState {
            distance_m: v * e.cos_theta,
            speed_m_s: e.forces.accel_m_s2,
            energy: Energies::rates(
                self.balance.coefficients(),
                v,
                e.omega_p,
                e.retarder_torque_nm,
                e.drag_torque_nm,
                0.0,
                &e.forces,
            ),
        };
        *dy = rate.pack();
    }

    fn event_count(&self) -> usize {
        ev::COUNT
    }

    fn events(&self, _t: f64, y: &[f64; N], g: &mut [f64]) {
        let st = VehicleState::unpack(y);
        vehicle_events(self.sc, &self.mode, st.distance_m, st.speed_m_s, g);
    }

    fn event_direction(&self, i: usize) -> Direction {
        vehicle_direction(i)
    }
}

/// The output columns of this level (docs/physics.md §10), in order, with the value of each.
macro_rules! vehicle_columns {
    ($( $name:literal => |$sc:ident, $t:ident, $st:ident, $e:ident, $m:ident| $val:expr ),* $(,)?) => {
        /// Column names of the vehicle level's time series.
        pub const COLUMNS: &[&str] = &[$($name),*];
        pub(crate) fn push_row(sc: &Scenario, t: f64, st: &VehicleState, e: &Evaluation, mode: &Mode, out: &mut Vec<f64>) {
            $( { let ($sc, $t, $st, $e, $m) = (sc, t, st, e, mode); let _ = (&$sc, &$t, &$st, &$e, &$m); out.push($val); } )*
        }
    };
}

vehicle_columns! {
    "time_s" => |sc, t, st, e, m| t,
    "distance_m" => |sc, t, st, e, m| st.distance_m,
    "elevation_m" => |sc, t, st, e, m| sc.route.elevation_at(st.distance_m),
    "grade_percent" => |sc, t, st, e, m| e.grade_percent,
    "speed_m_s" => |sc, t, st, e, m| st.speed_m_s,
    "speed_km_h" => |sc, t, st, e, m| st.speed_m_s / KMH,
    "set_speed_km_h" => |sc, t, st, e, m| set_speed_in_force(sc, st.distance_m).map_or(f64::NAN, |v| v / KMH),
    "propshaft_speed_rad_s" => |sc, t, st, e, m| e.omega_p,
    "gear" => |sc, t, st, e, m| m.gear as f64,
    "engine_speed_rpm" => |sc, t, st, e, m| sc.vehicle.gearbox.engine_rpm(m.gear, e.omega_p),
    "brake_demand" => |sc, t, st, e, m| e.demand,
    "filling" => |sc, t, st, e, m| e.filling,
    "torque_limited" => |sc, t, st, e, m| if e.torque_limited { 1.0 } else { 0.0 },
    "retarder_torque_nm" => |sc, t, st, e, m| e.retarder_torque_nm,
    "retarder_power_w" => |sc, t, st, e, m| e.retarder_torque_nm * e.omega_p,
    "drag_torque_nm" => |sc, t, st, e, m| e.drag_torque_nm,
    "service_brake_force_n" => |sc, t, st, e, m| e.forces.service_n,
    "acceleration_m_s2" => |sc, t, st, e, m| e.forces.accel_m_s2,
    "rear_axle_load_n" => |sc, t, st, e, m| e.forces.rear_axle_n,
    "front_axle_load_n" => |sc, t, st, e, m| e.forces.front_axle_n,
    "adhesion_used" => |sc, t, st, e, m| adhesion_used(e),
    "adhesion_exceeded" => |sc, t, st, e, m| if adhesion_used(e) > sc.road.adhesion { 1.0 } else { 0.0 },
    "energy_gravity_j" => |sc, t, st, e, m| st.energy.gravity_j,
    "energy_retarder_j" => |sc, t, st, e, m| st.energy.retarder_j,
    "energy_drag_j" => |sc, t, st, e, m| st.energy.drag_j,
    "energy_air_j" => |sc, t, st, e, m| st.energy.air_j,
    "energy_rolling_j" => |sc, t, st, e, m| st.energy.rolling_j,
    "energy_service_j" => |sc, t, st, e, m| st.energy.service_j,
    "energy_final_drive_j" => |sc, t, st, e, m| st.energy.final_drive_j,
    "kinetic_energy_j" => |sc, t, st, e, m| kinetic_energy(sc, st.speed_m_s),
}

/// The constant-speed function's set speed in force at distance `x`, lowered where
/// `control.speed_limits` says [m/s]; None outside constant-speed mode (an empty CSV field).
fn set_speed_in_force(sc: &Scenario, x: f64) -> Option<f64> {
    match &sc.control.mode {
        ControlMode::ConstantSpeed { set_speed_m_s, .. } => {
            Some(crate::control::unit::set_speed_at(*set_speed_m_s, &sc.control.speed_limits, x))
        }
        _ => None,
    }
}

/// Rear-axle adhesion use `μ = (F_driveline + F_service,rear)/F_ra` (docs/physics.md §1); the
/// service brakes act on all wheels, their rear share is taken as the rear load's share.
fn adhesion_used(e: &Evaluation) -> f64 {
    let f = &e.forces;
    let total = f.rear_axle_n + f.front_axle_n;
    let service_rear = if total > 0.0 { f.service_n * f.rear_axle_n / total } else { 0.0 };
    if f.rear_axle_n > 0.0 {
        (f.driveline_n + service_rear).abs() / f.rear_axle_n
    } else {
        f64::INFINITY
    }
}

/// Kinetic energy with rotating inertia, `½·(m + J_w/r²)·v²` [J].
pub fn kinetic_energy(sc: &Scenario, v: f64) -> f64 {
    0.5 * sc.vehicle.equivalent_mass() * v * v
}

impl Model<N> for VehicleSystem<'_> {
    fn columns(&self) -> Vec<&'static str> {
        COLUMNS.to_vec()
    }

    fn row(&self, t: f64, y: &[f64; N], out: &mut Vec<f64>) {
        let st = VehicleState::unpack(y);
        push_row(self.sc, t, &st, &self.evaluate(t, &st), &self.mode, out);
    }

    fn next_stop(&self, t: f64) -> f64 {
        let bp = self.breakpoints.iter().copied().find(|&b| b > t + 1e-12).unwrap_or(f64::INFINITY);
        bp.min(self.unit_clock.next()).min(self.driver_clock.next())
    }

    /// The control unit and the driver's service brakes, at their samples.
    /// Inputs only: the held demand and the service-brake force (the gear shifts at events).
    fn at_stop(&mut self, t: f64, y: &[f64; N]) -> StopUpdate {
        let sc = self.sc;
        let st = VehicleState::unpack(y);
        if self.unit_clock.take_if_due(t) {
            let omega = sc.vehicle.propshaft_speed(st.speed_m_s);
            // No coolant at this level: no derating.
            let k = self.sc.retarder.rotor_ratio(self.sc.vehicle.gearbox.ratio(self.mode.gear));
            let cmd = self.unit.sample(t, st.distance_m, st.speed_m_s, omega * k, f64::NAN);
            self.mode.held_demand = cmd.demand;
            // A lower speed limit of the route piece lowers the set speed, and the driver's
            // threshold with it (as at the full level).
            if let (Some(d), Some(vset)) = (self.driver.as_mut(), cmd.set_speed_m_s) {
                if sc.driver.target_speed_m_s.is_none() {
                    d.threshold_m_s = vset + d.params.margin_m_s;
                }
            }
        }
        if let Some(d) = self.driver.as_mut() {
            if self.driver_clock.take_if_due(t) {
                self.mode.service_force_n = d.update(st.speed_m_s);
            }
        }
        StopUpdate::Inputs
    }

    fn fire(&mut self, t: f64, y: &mut [f64; N], index: usize) -> Option<EndReason> {
        let st = VehicleState::unpack(y);
        let gear = self.mode.gear;
        let (kind, end) = vehicle_fire(self.sc, &mut self.mode, index, st.distance_m);
        self.shifts += u32::from(self.mode.gear != gear);
        self.events.push(EventRecord { time_s: t, distance_m: st.distance_m, kind });
        end
    }
}

/// Simulates the vehicle level, keeping every row.
pub fn simulate(sc: &Scenario, progress: Progress<'_>) -> Result<RunResult, SimError> {
    let mut series = TimeSeries::default();
    let r = simulate_into(sc, progress, &mut series)?;
    Ok(RunResult { series, ..r })
}

/// Simulates the vehicle level, handing the rows to `sink` as they come (the result's
/// series is empty).
pub fn simulate_into(sc: &Scenario, progress: Progress<'_>, sink: &mut dyn RowSink) -> Result<RunResult, SimError> {
    simulate_checked(sc.checked().map_err(SimError::Invalid)?, progress, sink)
}

/// [`simulate_into`] of a checked scenario (no second check).
pub fn simulate_checked(
    sc: crate::scenario::Checked<'_>,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<RunResult, SimError> {
    let sc = sc.get();
    let mut sys = VehicleSystem::new(sc);
    let x0 = VehicleState {
        distance_m: sc.initial.distance_m,
        speed_m_s: sc.initial.speed_m_s,
        energy: Energies::default(),
    };
    let mut figures = VehicleFigures::new(sc, sc.control.mode.set_speed_m_s());
    let mut tee = Tee { a: &mut figures, b: sink };
    let run = hybrid::run(&mut sys, x0.pack(), &sc.simulation, Method::Dopri5, progress, &mut tee)?;
    let final_state = VehicleState::unpack(&run.final_state);
    let input = SummaryInput {
        scenario: sc,
        end_reason: run.end_reason,
        end_time_s: run.end_time_s,
        final_energy: final_state.energy,
        part_work_j: None,
        initial_kinetic_j: kinetic_energy(sc, sc.initial.speed_m_s),
        final_kinetic_j: kinetic_energy(sc, final_state.speed_m_s),
        gear_shifts: sys.shifts,
        set_speed_m_s: sc.control.mode.set_speed_m_s(),
        stats: run.stats,
    };
    let summary = summarize(&input, &figures);
    Ok(RunResult { series: TimeSeries::new(&sys.columns()), summary, events: sys.events })
}
