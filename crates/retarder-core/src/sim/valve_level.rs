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
use super::response::{staircase_metrics, step_metrics, StaircaseMetrics, StepMetrics};
use super::series::TimeSeries;
use super::sink::{RowSink, Tee};
use super::{EndReason, Progress, SimError};
use crate::control::{ControlMode, Signal};
use crate::oil::clamp::OilClamp;
use crate::pneumatics::chamber::{pressure_rate, wall_rate, Flow};
use crate::pneumatics::orifice::FlowLaw;
use crate::pneumatics::spool::{self, SpoolMode};
use crate::real::{c, with_slope, Real};
use crate::scenario::Scenario;
use crate::solver::{Direction, Method, OdeSystem, SolverStats};
use serde::Serialize;
use std::collections::BTreeMap;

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
    sc: &'a Scenario,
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
    pub fn with_current(sc: &'a Scenario, current: Signal, with_oil: bool) -> Self {
        let p0 = sc.ambient.pressure_pa + sc.initial.chamber_pressure_gauge_pa;
        let v0 = chamber_volume(sc, with_oil, initial_oil_level(sc));
        let initial_air_kg = p0 * v0 / (sc.air.gas_constant_j_kg_k * sc.air.temperature_k);
        let t_end = sc.simulation.duration_s;
        let mut breakpoints: Vec<f64> = current.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end).collect();
        if with_oil {
            breakpoints.extend(sc.rotor_speed.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end));
        }
        breakpoints.sort_by(f64::total_cmp);
        Self {
            sc,
            current,
            spool: SpoolMode::Stuck,
            oil: with_oil.then_some(OilClamp::Free),
            edges: spool::edges(&sc.valve),
            flow: sc.air.flow_law(),
            initial_air_kg,
            breakpoints,
            spool_switches: 0,
            oil_switches: 0,
            current_override_a: None,
            rotor_speed_override_rad_s: None,
            v_band: sc.simulation.solver.atol * ValveState::<f64>::ATOL_SCALE.spool_velocity_m_s,
        }
    }

    /// The system of a valve- or brake-level scenario (its control mode must be `current`).
    pub fn new(sc: &'a Scenario, current: &Signal) -> Self {
        Self::with_current(sc, current.clone(), sc.level == crate::scenario::ModelLevel::Brake)
    }

    /// The system of a valve- or brake-level scenario with its state at t = 0 (the spool
    /// centred, its modes settled).
    pub fn start(sc: &'a Scenario) -> Result<(Self, ValveState<f64>), SimError> {
        let ControlMode::Current { current } = &sc.control.mode else {
            return Err(SimError::NeedsCurrent);
        };
        let mut sys = ValveSystem::new(sc, current);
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
        let sc = self.sc;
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
        let sc = self.sc;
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
        let sc = self.sc;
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
        push_row(self.sc, t, &st, &self.evaluate(t, &st), self.spool, out);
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

fn summarize(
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

fn brake_figures(current: &Signal, f: &ValveFigures, t_end: f64, switches: u64) -> BrakeFigures {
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
