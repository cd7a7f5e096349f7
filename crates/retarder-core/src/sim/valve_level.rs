//! `model.level = "valve"`: coil current → spool → chamber pressure (docs/physics.md §4, paper §3);
//! `model.level = "brake"`: the same valve on the oil sump, which fills the brake's working
//! circuit and sets its torque at a given rotor speed (docs/physics.md §5, paper §4–5).
//!
//! Continuous state (packed only by [`ValveState::pack`]/[`ValveState::unpack`]):
//!
//! ```text
//! dx_s/dt  = v_s                                           (0 while stuck or at a stop)
//! M_s·dv_s = F_drive − c_s·v_s − F_coulomb·s               (eq 19; 0 while stuck/at a stop)
//! F_drive  = K_fc·i_c − 2k_s·x_s − A_fb·(P − p_atm)
//! dP/dt    = (R·T/V)·(α_in·ṁ_in − α_out·ṁ_out)             (eq 18, fixed volume)
//! di_c/dt  = (i_cmd − i_c)/τ_coil                          (τ_coil = 0: i_c = i_cmd)
//! dm_in/dt = ṁ_in,   dm_out/dt = ṁ_out                     (cumulative air mass, for the balance)
//! ṁ_in = ṁ(C_f·A(x_s), P_s, P),   ṁ_out = ṁ(C_f·A(−x_s), P, p_atm)   (eqs 20–22)
//! brake level only (oil::circuit):
//! V_wc·dp/dt = Q_in − Q_out,   l·b·dh/dt = Q_out − Q_in,   V = V_dead + l·b·(H_top − h)
//! ```
//! At the valve level the chamber volume is fixed and p, h stay constant. At the brake level
//! the chamber's volume follows the oil level (the V̇ term of eq 18); the filling is clamped to
//! [0, p_max] by events (mode [`Oil`]): it sticks at p_max while the inflow exceeds the outflow
//! and at 0 while the outflow would exceed the inflow.
//! Friction is a Karnopp model with the switches as solver events (mode [`Spool`]): a stuck
//! spool has ẋ = 0 exactly until |F_drive| exceeds F_coulomb; a sliding spool sticks when its
//! velocity passes through zero with |F_drive| ≤ F_coulomb, or turns round; the end stops at
//! ±x_max stop it dead (v = 0) until the net force pulls it away. The port edges (where the
//! area law has a kink in slope or curvature) are events too, so no step straddles one.
//! Integrated by TR-BDF2 with the Jacobian by forward-mode AD (num-dual) of the same code.
// Index loops over state components read like the maths (y_i, J_ij).
#![allow(clippy::needless_range_loop)]

use super::hybrid::{self, Model};
use super::series::TimeSeries;
use super::sink::{RowSink, Tee};
use super::valve_summary::{brake_figures, summarize};
pub use super::valve_summary::{BrakeFigures, ValveFigures, ValveSummary, RESPONSE_REQUIREMENT_S};
use super::{EndReason, Progress, SimError};
use crate::control::{ControlMode, Signal};
use crate::oil::clamp::OilClamp;
use crate::pneumatics::chamber::{pressure_rate, wall_rate, Flow};
use crate::pneumatics::orifice::FlowLaw;
use crate::pneumatics::spool::{self, SpoolMode};
use crate::real::{c, with_slope, Real};
use crate::scenario::{Scenario, ScenarioRef};
use crate::solver::{Direction, Method, OdeSystem};

crate::named_state! {
    /// The continuous state of the valve level.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct ValveState<T> {
        /// Spool displacement x_s [m], > 0 towards supply.
        pub spool_position_m: T,
        /// Spool velocity [m/s].
        pub spool_velocity_m_s: T,
        /// Chamber pressure, absolute [Pa].
        pub chamber_pressure_pa: T,
        /// Coil current [A] (the command when the coil has no lag).
        pub coil_current_a: T,
        /// Air mass that has entered through the supply port [kg].
        pub air_in_kg: T,
        /// Air mass that has left through the exhaust port [kg].
        pub air_out_kg: T,
        /// Filling of the working circuit p [-] (brake level).
        pub filling: T,
        /// Oil level in the sump h [m] (brake level).
        pub oil_level_m: T,
    }
}

/// Number of continuous states.
pub const N: usize = <ValveState<f64> as crate::sim::layout::Layout<f64>>::LEN;

impl ValveState<f64> {
    /// Each state's typical magnitude in its unit: its absolute tolerance is
    /// `simulation.atol` times this (a 4.5 mm stroke, 1 bar, grams of air).
    pub const ATOL_SCALE: ValveState<f64> = ValveState {
        spool_position_m: 1e-3,
        spool_velocity_m_s: 0.1,
        chamber_pressure_pa: 1e5,
        coil_current_a: 1.0,
        air_in_kg: 1e-3,
        air_out_kg: 1e-3,
        filling: 1.0,
        oil_level_m: 0.1,
    };
}

/// Oil-side values at one instant (brake level).
#[derive(Debug, Clone, Copy)]
pub struct OilEval<T> {
    /// Flows and pressures (balanced at a limit).
    pub flows: crate::oil::circuit::OilFlows<T>,
    /// Net inflow the pressures drive, Q_in − Q_out before a limit holds it [m³/s].
    pub driven_net_flow_m3_s: T,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Chamber (air space) volume [m³].
    pub chamber_volume_m3: T,
}

/// Everything computed at one instant.
#[derive(Debug, Clone, Copy)]
pub struct ValveEval<T> {
    /// Commanded current [A].
    pub current_command_a: f64,
    /// Driving force (coil, springs, feedback) [N].
    pub drive_force_n: T,
    /// Supply-port area [m²].
    pub supply_area_m2: T,
    /// Exhaust-port area [m²].
    pub exhaust_area_m2: T,
    /// Air flow in through the supply port [kg/s].
    pub flow_in_kg_s: T,
    /// Air flow out through the exhaust port [kg/s].
    pub flow_out_kg_s: T,
    /// Chamber temperature [K].
    pub chamber_temperature_k: T,
    /// Heat from the chamber walls into the air [W].
    pub wall_heat_w: T,
    /// Oil side (brake level only).
    pub oil: Option<OilEval<T>>,
    /// Time derivatives of the state.
    pub rate: ValveState<T>,
}

/// The brake's actuator: the proportional valve (spool, [`SpoolMode`]), its chamber, and at
/// the brake and full levels the oil sump and working circuit ([`OilClamp`]). Its inputs are
/// the commanded coil current and the rotor speed: signals at the valve and brake levels, the
/// control unit and the vehicle at the full level.
pub struct ValveSystem<'a> {
    sc: ScenarioRef<'a>,
    current: Signal,
    /// The spool's mode.
    pub spool: SpoolMode,
    /// The filling's clamp mode; `None` without the oil circuit (valve level).
    pub oil: Option<OilClamp>,
    edges: Vec<f64>,
    /// The orifice law with its constants (eqs 20–21).
    flow: FlowLaw,
    /// Air mass in the chamber at t = 0 [kg].
    initial_air_kg: f64,
    breakpoints: Vec<f64>,
    /// Spool mode switches so far.
    pub spool_switches: u64,
    /// Switches of the filling's clamp so far.
    pub oil_switches: u64,
    /// A commanded coil current from outside (a co-simulation host's input) instead of the
    /// scenario's signal [A]; `None` in a scenario's own run.
    pub current_override_a: Option<f64>,
    /// A rotor speed from outside instead of the scenario's signal [rad/s].
    pub rotor_speed_override_rad_s: Option<f64>,
    /// The velocity past which a sliding spool has turned round: the integrator's absolute
    /// tolerance of the velocity [m/s] (`SpoolMode::events`).
    v_band: f64,
}

/// Event slots of [`ValveSystem`]: the spool's, then the clamp's.
mod ev {
    /// First of the clamp's slots.
    pub const OIL0: usize = crate::pneumatics::spool::EVENTS;
    /// Slots in all.
    pub const COUNT: usize = OIL0 + crate::oil::clamp::EVENTS;
}

/// Number of event slots of the actuator.
pub const EVENT_COUNT: usize = ev::COUNT;

impl<'a> ValveSystem<'a> {
    /// The actuator of a scenario driven by `current`, with the oil circuit when
    /// `with_oil` (brake and full levels).
    pub fn with_current(sc: impl Into<ScenarioRef<'a>>, current: Signal, with_oil: bool) -> Self {
        let held = sc.into();
        let sc = &*held;
        let p0 = sc.ambient.pressure_pa + sc.initial.chamber_pressure_gauge_pa;
        let v0 = chamber_volume(sc, with_oil, initial_oil_level(sc));
        let initial_air_kg = p0 * v0 / (sc.air.gas_constant_j_kg_k * sc.air.temperature_k);
        let t_end = sc.simulation.duration_s;
        let mut breakpoints: Vec<f64> = current.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end).collect();
        if with_oil {
            breakpoints.extend(sc.rotor_speed.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end));
        }
        breakpoints.sort_by(f64::total_cmp);
        let (edges, flow) = (spool::edges(&sc.valve), sc.air.flow_law());
        let v_band = sc.simulation.solver.atol * ValveState::<f64>::ATOL_SCALE.spool_velocity_m_s;
        Self {
            sc: held,
            current,
            spool: SpoolMode::Stuck,
            oil: with_oil.then_some(OilClamp::Free),
            edges,
            flow,
            initial_air_kg,
            breakpoints,
            spool_switches: 0,
            oil_switches: 0,
            current_override_a: None,
            rotor_speed_override_rad_s: None,
            v_band,
        }
    }

    /// The system of a valve- or brake-level scenario (its control mode must be `current`).
    pub fn new(sc: impl Into<ScenarioRef<'a>>, current: &Signal) -> Self {
        let sc = sc.into();
        let brake = sc.level == crate::scenario::ModelLevel::Brake;
        Self::with_current(sc, current.clone(), brake)
    }

    /// The system of a valve- or brake-level scenario with its state at t = 0 (the spool
    /// centred, its modes settled).
    pub fn start(sc: impl Into<ScenarioRef<'a>>) -> Result<(Self, ValveState<f64>), SimError> {
        let sc = sc.into();
        let ControlMode::Current { current } = &sc.control.mode else {
            return Err(SimError::NeedsCurrent);
        };
        let current = current.clone();
        let mut sys = ValveSystem::new(sc, &current);
        let x0 = sys.initial_state(current.value(0.0));
        let e0 = sys.evaluate(0.0, &x0);
        sys.settle_modes(&e0, &x0);
        Ok((sys, x0))
    }

    /// Whether the oil circuit is simulated.
    pub fn brake(&self) -> bool {
        self.oil.is_some()
    }

    /// The state at t = 0 with the current `i0` (the spool centred and at rest).
    pub fn initial_state(&self, i0: f64) -> ValveState<f64> {
        let sc = &*self.sc;
        ValveState {
            spool_position_m: 0.0,
            spool_velocity_m_s: 0.0,
            chamber_pressure_pa: sc.ambient.pressure_pa + sc.initial.chamber_pressure_gauge_pa,
            coil_current_a: i0,
            air_in_kg: 0.0,
            air_out_kg: 0.0,
            filling: if self.brake() { sc.initial.filling } else { 0.0 },
            oil_level_m: initial_oil_level(sc),
        }
    }

    /// Sets the modes that hold at a state (the spool at rest, the filling within or on its
    /// limits), for the start of a run.
    pub fn settle_modes(&mut self, e: &ValveEval<f64>, st: &ValveState<f64>) {
        self.spool = SpoolMode::at_rest(e.drive_force_n, &self.sc.valve);
        if let Some(oil) = &e.oil {
            let p_max = self.sc.circuit.max_filling(&self.sc.sump);
            self.oil = Some(OilClamp::initial(st.filling, p_max, oil.driven_net_flow_m3_s));
        }
    }

    /// After its inputs jumped (a new command of a sampled control unit): modes whose
    /// switching condition now already holds switch, as their events would have, had the
    /// jump been inside a step — a stuck spool whose driving force now exceeds the friction
    /// slips, one at a stop that is now pulled away leaves it, a filling held at a limit that
    /// the flows now drive back inside is freed.
    pub fn resettle(&mut self, e: &ValveEval<f64>, st: &ValveState<f64>) {
        let fc = self.sc.valve.coulomb_friction_n;
        let drive = e.drive_force_n;
        let before = self.spool;
        self.spool = match self.spool {
            SpoolMode::Stuck if drive.abs() > fc => SpoolMode::Sliding(drive.signum()),
            SpoolMode::AtStop(s) if -s * drive > fc => SpoolMode::Sliding(-s),
            m => m,
        };
        self.spool_switches += u64::from(self.spool != before);
        if let (Some(clamp), Some(oil)) = (self.oil, &e.oil) {
            let net = oil.driven_net_flow_m3_s;
            let freed = match clamp {
                OilClamp::AtZero => net > crate::oil::clamp::Q_EPS && st.filling <= 0.0,
                OilClamp::AtMax => net < -crate::oil::clamp::Q_EPS,
                OilClamp::Free => false,
            };
            if freed {
                self.oil = Some(OilClamp::Free);
                self.oil_switches += 1;
            }
        }
    }

    /// Evaluates the model at `(t, y)` with the inputs from its signals.
    pub fn evaluate<D: Real>(&self, t: f64, st: &ValveState<D>) -> ValveEval<D> {
        let i = self.current_override_a.unwrap_or_else(|| self.current.value(t));
        let omega = self.rotor_speed_override_rad_s.unwrap_or_else(|| self.sc.rotor_speed.value(t));
        self.evaluate_with(i, c(omega.max(0.0)), st)
    }

    /// Evaluates the model for any number type (f64 or dual) with the commanded current
    /// `i_cmd` [A] and the rotor speed `omega` [rad/s] as inputs.
    pub fn evaluate_with<D: Real>(&self, i_cmd: f64, omega: D, st: &ValveState<D>) -> ValveEval<D> {
        let sc = &*self.sc;
        let v = &sc.valve;
        let p_atm = sc.ambient.pressure_pa;
        let tau = v.coil_time_constant_s;
        let current = if tau > 0.0 { st.coil_current_a } else { c(i_cmd) };
        let x = st.spool_position_m;
        let p = st.chamber_pressure_pa;
        let drive = v.driving_force(x, current, p - p_atm);
        // Oil side: flows, and the chamber volume with its rate (brake level).
        let (oil, volume, dfill, dlevel) = match self.oil {
            Some(clamp) => {
                let mut flows = sc.circuit.flows(
                    &sc.sump,
                    sc.retarder.oil_density_kg_m3,
                    sc.retarder.rotor_diameter_m,
                    st.filling,
                    st.oil_level_m,
                    p - p_atm,
                    omega,
                );
                let net = flows.q_in - flows.q_out;
                let dfill = clamp.filling_rate(&mut flows, &sc.circuit);
                let dlevel = dfill * (-sc.circuit.circuit_volume_m3 / sc.sump.base_area());
                let volume =
                    (c::<D>(sc.sump.top_height_m) - st.oil_level_m) * sc.sump.base_area() + sc.sump.dead_volume_m3;
                let rotor_speed_rad_s = omega.re();
                (
                    Some(OilEval { flows, driven_net_flow_m3_s: net, rotor_speed_rad_s, chamber_volume_m3: volume }),
                    volume,
                    dfill,
                    dlevel,
                )
            }
            None => (None, c(sc.chamber_volume_m3), c(0.0), c(0.0)),
        };
        let dvolume = dlevel * (-sc.sump.base_area());
        // Each port's area and slope once (the circular port's costs an arccosine).
        let (supply, exhaust) = (v.ports.area_and_slope(x.re()), v.ports.area_and_slope(-x.re()));
        let (a_s, a_e) = (with_slope(x, supply.0, supply.1), with_slope(-x, exhaust.0, exhaust.1));
        let cf = v.discharge_coefficient;
        let p_s = c::<D>(p_atm + v.supply_pressure_gauge_pa);
        // Chamber temperature from its air mass: T_c = P·V/(R·m), m = m₀ + in − out.
        let mass = st.air_in_kg - st.air_out_kg + self.initial_air_kg;
        let t_c = p * volume * (1.0 / sc.air.gas_constant_j_kg_k) / mass;
        let t_s = c::<D>(sc.air.temperature_k);
        // A closed port (no area, no slope: the zero of every derivative too) passes nothing;
        // one of the two is closed most of the time, and the flow law costs a power.
        let closed = |port: (f64, f64)| port == (0.0, 0.0);
        let m_in = if closed(supply) { c(0.0) } else { self.flow.mass_flow(a_s * cf, p_s, t_s, p, t_c) };
        let m_out = if closed(exhaust) { c(0.0) } else { self.flow.mass_flow(a_e * cf, p, t_c, c(p_atm), t_s) };
        let inflow = Flow { mass_kg_s: m_in, temperature_k: if m_in.re() >= 0.0 { t_s } else { t_c } };
        let outflow = Flow { mass_kg_s: m_out, temperature_k: if m_out.re() >= 0.0 { t_c } else { t_s } };
        let (dx, dv) = self.spool.rates(v, st.spool_velocity_m_s, drive);
        let wall_heat = sc.chamber.wall_heat(t_c);
        let dp = pressure_rate(&sc.air, &sc.chamber, p, volume, dvolume, inflow, outflow)
            + wall_rate(&sc.air, wall_heat, volume);
        let di = if tau > 0.0 { (c::<D>(i_cmd) - st.coil_current_a) * (1.0 / tau) } else { c(0.0) };
        ValveEval {
            current_command_a: i_cmd,
            drive_force_n: drive,
            supply_area_m2: a_s,
            exhaust_area_m2: a_e,
            flow_in_kg_s: m_in,
            flow_out_kg_s: m_out,
            chamber_temperature_k: t_c,
            wall_heat_w: wall_heat,
            oil,
            rate: ValveState {
                spool_position_m: dx,
                spool_velocity_m_s: dv,
                chamber_pressure_pa: dp,
                coil_current_a: di,
                air_in_kg: m_in,
                air_out_kg: m_out,
                filling: dfill,
                oil_level_m: dlevel,
            },
        }
    }

    /// The event functions of an evaluation `e` at state `st`, into `g[..EVENT_COUNT]`.
    pub fn events_of(&self, e: &ValveEval<f64>, st: &ValveState<f64>, g: &mut [f64]) {
        let x = (st.spool_position_m, st.spool_velocity_m_s);
        self.spool.events(&self.sc.valve, &self.edges, x, e.drive_force_n, self.v_band, &mut g[..spool::EVENTS]);
        match (&e.oil, self.oil) {
            (Some(o), Some(clamp)) => {
                let p_max = self.sc.circuit.max_filling(&self.sc.sump);
                clamp.events(st.filling, p_max, o.driven_net_flow_m3_s, &mut g[ev::OIL0..ev::COUNT]);
            }
            _ => g[ev::OIL0..ev::COUNT].iter_mut().for_each(|v| *v = -1.0),
        }
    }

    /// Which crossings of slot `i` count.
    pub fn direction(i: usize) -> Direction {
        if i >= ev::OIL0 {
            OilClamp::direction(i - ev::OIL0)
        } else {
            SpoolMode::direction(i)
        }
    }

    /// Fires slot `index` with the driving force `drive` at the state `st`: the spool's or
    /// the clamp's mode changes and the state is put on the new mode's manifold.
    pub fn fire_on(&mut self, st: &mut ValveState<f64>, drive: f64, index: usize) {
        let sc = &*self.sc;
        if index >= ev::OIL0 {
            if let Some(clamp) = self.oil {
                self.oil =
                    Some(clamp.fire(index - ev::OIL0, &sc.circuit, &sc.sump, &mut st.filling, &mut st.oil_level_m));
                self.oil_switches += 1;
            }
        } else {
            let before = self.spool;
            self.spool = self.spool.fire(index, &sc.valve, &mut st.spool_position_m, &mut st.spool_velocity_m_s, drive);
            self.spool_switches += u64::from(self.spool != before);
        }
    }
}

impl OdeSystem<N> for ValveSystem<'_> {
    fn state_names(&self) -> &[&'static str] {
        ValveState::state_names()
    }

    fn atol_scale(&self) -> [f64; N] {
        ValveState::<f64>::ATOL_SCALE.pack()
    }

    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        *dy = self.evaluate(t, &ValveState::unpack(y)).rate.pack();
    }

    /// At the valve level the filling and the oil level (the last two states) do not move:
    /// they stay out of the Newton block (a 6×6 system instead of 8×8).
    fn passive_tail(&self) -> usize {
        if self.brake() {
            0
        } else {
            2
        }
    }

    fn jacobian(&self, t: f64, y: &[f64; N], jac: &mut [[f64; N]; N]) {
        let active = N - self.passive_tail();
        crate::real::ad_jacobian(y, active, |yd| self.evaluate(t, &ValveState::unpack(yd)).rate.pack(), jac);
    }

    fn event_count(&self) -> usize {
        ev::COUNT
    }

    fn events(&self, t: f64, y: &[f64; N], g: &mut [f64]) {
        let st = ValveState::unpack(y);
        self.events_of(&self.evaluate(t, &st), &st, g);
    }

    fn rhs_and_events(&self, t: f64, y: &[f64; N], dy: &mut [f64; N], g: &mut [f64]) {
        let st = ValveState::unpack(y);
        let e = self.evaluate(t, &st);
        *dy = e.rate.pack();
        self.events_of(&e, &st, g);
    }

    fn event_direction(&self, i: usize) -> Direction {
        Self::direction(i)
    }
}

impl Model<N> for ValveSystem<'_> {
    fn columns(&self) -> Vec<&'static str> {
        columns(self.brake())
    }

    fn row(&self, t: f64, y: &[f64; N], out: &mut Vec<f64>) {
        let st = ValveState::unpack(y);
        push_row(&self.sc, t, &st, &self.evaluate(t, &st), self.spool, out);
    }

    fn next_stop(&self, t: f64) -> f64 {
        self.breakpoints.iter().copied().find(|&b| b > t + 1e-12).unwrap_or(f64::INFINITY)
    }

    fn fire(&mut self, t: f64, y: &mut [f64; N], index: usize) -> Option<EndReason> {
        let mut st = ValveState::unpack(y);
        let drive = self.evaluate(t, &st).drive_force_n;
        self.fire_on(&mut st, drive, index);
        *y = st.pack();
        None
    }
}

/// Columns the brake level adds.
pub const BRAKE_COLUMNS: &[&str] = &[
    "rotor_speed_rad_s",
    "filling",
    "oil_level_m",
    "oil_flow_in_m3_s",
    "oil_flow_out_m3_s",
    "oil_velocity_in_m_s",
    "oil_velocity_out_m_s",
    "dynamic_pressure_pa",
    "cooler_pressure_pa",
    "chamber_volume_m3",
    "retarder_torque_nm",
    "retarder_power_w",
    "oil_conservation_error_m3",
];

/// Column names of the valve level's time series.
pub const COLUMNS: &[&str] = &[
    "time_s",
    "coil_current_a",
    "spool_position_m",
    "spool_velocity_m_s",
    "spool_mode",
    "supply_area_m2",
    "exhaust_area_m2",
    "air_mass_flow_in_kg_s",
    "air_mass_flow_out_kg_s",
    "sump_pressure_gauge_pa",
    "chamber_temperature_k",
    "air_mass_kg",
    "air_in_kg",
    "air_out_kg",
];

fn push_row(sc: &Scenario, t: f64, st: &ValveState<f64>, e: &ValveEval<f64>, spool: SpoolMode, out: &mut Vec<f64>) {
    let rt = sc.air.gas_constant_j_kg_k * sc.air.temperature_k;
    let current = if sc.valve.coil_time_constant_s > 0.0 { st.coil_current_a } else { e.current_command_a };
    out.extend_from_slice(&[
        t,
        current,
        st.spool_position_m,
        st.spool_velocity_m_s,
        spool.code(),
        e.supply_area_m2,
        e.exhaust_area_m2,
        e.flow_in_kg_s,
        e.flow_out_kg_s,
        st.chamber_pressure_pa - sc.ambient.pressure_pa,
        e.chamber_temperature_k,
        st.chamber_pressure_pa * e.oil.map_or(sc.chamber_volume_m3, |o| o.chamber_volume_m3) / rt,
        st.air_in_kg,
        st.air_out_kg,
    ]);
    if let Some(o) = &e.oil {
        let c = &sc.circuit;
        let torque = sc.retarder.torque(st.filling, o.rotor_speed_rad_s);
        out.extend_from_slice(&[
            o.rotor_speed_rad_s,
            st.filling,
            st.oil_level_m,
            o.flows.q_in,
            o.flows.q_out,
            o.flows.q_in / c.entry_area_m2,
            o.flows.q_out / c.exit_area_m2,
            o.flows.p_din,
            o.flows.p_cooler,
            o.chamber_volume_m3,
            torque,
            torque * o.rotor_speed_rad_s,
            sc.sump.base_area() * st.oil_level_m + st.filling * c.circuit_volume_m3 - sc.sump.oil_volume_m3,
        ]);
    }
}

/// The columns of a run.
pub fn columns(brake: bool) -> Vec<&'static str> {
    let mut c = COLUMNS.to_vec();
    if brake {
        c.extend_from_slice(BRAKE_COLUMNS);
    }
    c
}

/// The chamber's air volume [m³]: fixed at the valve level, above the oil at the brake level.
pub fn chamber_volume(sc: &Scenario, brake: bool, oil_level_m: f64) -> f64 {
    if brake {
        sc.sump.air_volume(oil_level_m)
    } else {
        sc.chamber_volume_m3
    }
}

/// The sump's oil level with the initial filling in the circuit, `(V_oil − p₀·V_wc)/(l·b)` [m].
pub fn initial_oil_level(sc: &Scenario) -> f64 {
    (sc.sump.oil_volume_m3 - sc.initial.filling * sc.circuit.circuit_volume_m3) / sc.sump.base_area()
}

/// The outcome of a valve-level run.
#[derive(Debug, Clone)]
pub struct ValveRunResult {
    /// Output rows.
    pub series: TimeSeries,
    /// Figures of merit.
    pub summary: ValveSummary,
    /// The state at the end (for linearisation).
    pub final_state: [f64; N],
    /// The spool's mode at the end.
    pub final_spool: SpoolMode,
    /// The filling's clamp mode at the end.
    pub final_oil: OilClamp,
}

/// Simulates the valve level, keeping every row.
pub fn simulate(sc: &Scenario, progress: Progress<'_>) -> Result<ValveRunResult, SimError> {
    let mut series = TimeSeries::default();
    let r = simulate_into(sc, progress, &mut series)?;
    Ok(ValveRunResult { series, ..r })
}

/// Simulates the valve level, handing the rows to `sink` as they come (the result's series
/// is empty).
pub fn simulate_into(
    sc: &Scenario,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<ValveRunResult, SimError> {
    sc.check().map_err(SimError::Invalid)?;
    let current = match &sc.control.mode {
        ControlMode::Current { current } => current,
        _ => return Err(SimError::NeedsCurrent),
    };
    let (mut sys, x0) = ValveSystem::start(sc)?;
    let mut figures = ValveFigures::default();
    let mut tee = Tee { a: &mut figures, b: sink };
    // Radau IIA by default: at equal accuracy of the final pressure 4–9× faster than TR-BDF2
    // here (docs/numerics.md, work-precision).
    let run = hybrid::run(&mut sys, x0.pack(), &sc.simulation, Method::Radau5, progress, &mut tee)?;
    let t = run.end_time_s;
    let final_state = ValveState::unpack(&run.final_state);
    let mut summary = summarize(sc, current, &figures, &final_state, t, sys.spool_switches, run.stats);
    if sys.brake() {
        summary.brake = Some(brake_figures(current, &figures, t, sys.oil_switches));
    }
    Ok(ValveRunResult {
        series: TimeSeries::new(&sys.columns()),
        summary,
        final_state: run.final_state,
        final_spool: sys.spool,
        final_oil: sys.oil.unwrap_or(OilClamp::Free),
    })
}
