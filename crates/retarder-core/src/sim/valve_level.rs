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

use super::response::{staircase_metrics, step_metrics, StaircaseMetrics, StepMetrics};
use super::series::TimeSeries;
use super::{Progress, SimError};
use crate::control::{ControlMode, Signal};
use crate::pneumatics::chamber::{pressure_rate, Flow};
use crate::real::{c, Real};
use crate::scenario::Scenario;
use crate::solver::{still_holds, Direction, OdeSystem, Outcome, SolverStats, TrBdf2};
use num_dual::Dual64;
use serde::Serialize;
use std::collections::BTreeMap;

/// Number of continuous states.
pub const N: usize = 8;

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

/// Names of the packed states, in [`ValveState::pack`]'s order.
pub const STATE_NAMES: [&str; N] = [
    "spool_position_m",
    "spool_velocity_m_s",
    "chamber_pressure_pa",
    "coil_current_a",
    "air_in_kg",
    "air_out_kg",
    "filling",
    "oil_level_m",
];

impl<T: Copy> ValveState<T> {
    /// The solver's state vector (the only place that knows the order).
    pub fn pack(&self) -> [T; N] {
        [
            self.spool_position_m,
            self.spool_velocity_m_s,
            self.chamber_pressure_pa,
            self.coil_current_a,
            self.air_in_kg,
            self.air_out_kg,
            self.filling,
            self.oil_level_m,
        ]
    }

    /// Inverse of [`Self::pack`].
    pub fn unpack(y: &[T; N]) -> Self {
        Self {
            spool_position_m: y[0],
            spool_velocity_m_s: y[1],
            chamber_pressure_pa: y[2],
            coil_current_a: y[3],
            air_in_kg: y[4],
            air_out_kg: y[5],
            filling: y[6],
            oil_level_m: y[7],
        }
    }
}

/// The spool's friction / end-stop mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spool {
    /// Held by static friction.
    Stuck,
    /// Moving; the sign of the velocity (+1 or −1), which sets the friction's direction.
    Sliding(f64),
    /// Against the end stop on this side (+1 or −1).
    AtStop(f64),
}

impl Spool {
    /// −2, −1, 0, 1, 2 for the output column `spool_mode`.
    fn code(self) -> f64 {
        match self {
            Spool::Stuck => 0.0,
            Spool::Sliding(s) => s,
            Spool::AtStop(s) => 2.0 * s,
        }
    }
}

/// The filling's clamp mode (brake level).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Oil {
    /// Between the limits.
    Free,
    /// At the largest filling (full circuit, or the sump empty).
    AtMax,
    /// Empty circuit.
    AtZero,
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
    /// Oil side (brake level only).
    pub oil: Option<OilEval<T>>,
    /// Time derivatives of the state.
    pub rate: ValveState<T>,
}

/// The valve level as an ODE system in a given spool mode.
pub struct ValveSystem<'a> {
    sc: &'a Scenario,
    current: &'a Signal,
    /// The spool's mode.
    pub spool: Spool,
    /// The filling's clamp mode (brake level).
    pub oil: Oil,
    /// Whether the oil circuit is simulated (brake level).
    pub brake: bool,
    edges: Vec<f64>,
    /// Air mass in the chamber at t = 0 [kg].
    initial_air_kg: f64,
}

/// The tiny offsets that make a switching function start strictly on its "before" side.
const F_EPS: f64 = 1e-12;
const V_EPS: f64 = 1e-12;

impl<'a> ValveSystem<'a> {
    /// The system of a scenario (its control mode must be `current`).
    pub fn new(sc: &'a Scenario, current: &'a Signal) -> Self {
        let g = &sc.valve.ports;
        let edges = match g.shape {
            crate::pneumatics::PortShape::Table { .. } => vec![],
            _ => {
                let (a, b) = (g.opening_position(), g.full_position());
                vec![a, b, -a, -b]
            }
        };
        let brake = sc.level == crate::scenario::ModelLevel::Brake;
        let p0 = sc.ambient.pressure_pa + sc.initial.chamber_pressure_gauge_pa;
        let v0 = if brake { sc.sump.air_volume(initial_oil_level(sc)) } else { sc.chamber_volume_m3 };
        let initial_air_kg = p0 * v0 / (sc.air.gas_constant_j_kg_k * sc.air.temperature_k);
        Self { sc, current, spool: Spool::Stuck, oil: Oil::Free, brake, edges, initial_air_kg }
    }

    /// Evaluates the model at `(t, y)` for any number type (f64 or dual).
    pub fn evaluate<D: Real>(&self, t: f64, st: &ValveState<D>) -> ValveEval<D> {
        let sc = self.sc;
        let v = &sc.valve;
        let p_atm = sc.ambient.pressure_pa;
        let i_cmd = self.current.value(t);
        let tau = v.coil_time_constant_s;
        let current = if tau > 0.0 { st.coil_current_a } else { c(i_cmd) };
        let x = st.spool_position_m;
        let p = st.chamber_pressure_pa;
        let drive = v.driving_force(x, current, p - p_atm);
        // Oil side: flows, and the chamber volume with its rate (brake level).
        let (oil, volume, dfill, dlevel) = if self.brake {
            let omega = sc.rotor_speed.value(t).max(0.0);
            let flows = sc.circuit.flows(
                &sc.sump,
                sc.retarder.oil_density_kg_m3,
                sc.retarder.rotor_diameter_m,
                st.filling,
                st.oil_level_m,
                p - p_atm,
                c(omega),
            );
            let net = flows.q_in - flows.q_out;
            // At a limit the flows balance: a full circuit (or an empty sump) takes in only
            // what it returns; an empty circuit returns nothing.
            let mut flows = flows;
            let dfill = match self.oil {
                Oil::Free => net * (1.0 / sc.circuit.circuit_volume_m3),
                Oil::AtMax => {
                    flows.q_in = flows.q_out;
                    c(0.0)
                }
                Oil::AtZero => {
                    flows.q_out = flows.q_in;
                    c(0.0)
                }
            };
            let dlevel = dfill * (-sc.circuit.circuit_volume_m3 / sc.sump.base_area());
            let volume = (c::<D>(sc.sump.top_height_m) - st.oil_level_m) * sc.sump.base_area() + sc.sump.dead_volume_m3;
            (
                Some(OilEval { flows, driven_net_flow_m3_s: net, rotor_speed_rad_s: omega, chamber_volume_m3: volume }),
                volume,
                dfill,
                dlevel,
            )
        } else {
            (None, c(sc.chamber_volume_m3), c(0.0), c(0.0))
        };
        let dvolume = dlevel * (-sc.sump.base_area());
        let (a_s, a_e) = v.areas(x);
        let cf = v.discharge_coefficient;
        let p_s = c::<D>(p_atm + v.supply_pressure_gauge_pa);
        // Chamber temperature from its air mass: T_c = P·V/(R·m), m = m₀ + in − out.
        let mass = st.air_in_kg - st.air_out_kg + self.initial_air_kg;
        let t_c = p * volume * (1.0 / sc.air.gas_constant_j_kg_k) / mass;
        let t_s = c::<D>(sc.air.temperature_k);
        let m_in = sc.air.mass_flow(a_s * cf, p_s, t_s, p, t_c);
        let m_out = sc.air.mass_flow(a_e * cf, p, t_c, c(p_atm), t_s);
        let inflow = Flow { mass_kg_s: m_in, temperature_k: if m_in.re() >= 0.0 { t_s } else { t_c } };
        let outflow = Flow { mass_kg_s: m_out, temperature_k: if m_out.re() >= 0.0 { t_c } else { t_s } };
        let (dx, dv) = match self.spool {
            Spool::Sliding(s) => (
                st.spool_velocity_m_s,
                (drive - st.spool_velocity_m_s * v.viscous_friction_n_s_m - c::<D>(s * v.coulomb_friction_n))
                    * (1.0 / v.spool_mass_kg),
            ),
            Spool::Stuck | Spool::AtStop(_) => (c(0.0), c(0.0)),
        };
        let dp = pressure_rate(&sc.air, &sc.chamber, p, volume, dvolume, inflow, outflow);
        let di = if tau > 0.0 { (c::<D>(i_cmd) - st.coil_current_a) * (1.0 / tau) } else { c(0.0) };
        ValveEval {
            current_command_a: i_cmd,
            drive_force_n: drive,
            supply_area_m2: a_s,
            exhaust_area_m2: a_e,
            flow_in_kg_s: m_in,
            flow_out_kg_s: m_out,
            chamber_temperature_k: t_c,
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

    /// Fires event `index` at `(t, y)`: changes the spool or oil mode and puts the state on
    /// the new mode's manifold (a stopped spool, a filling on its limit). Returns whether the
    /// spool's and the oil's modes changed.
    pub fn fire(&mut self, t: f64, y: &mut [f64; N], index: usize) -> (bool, bool) {
        let sc = self.sc;
        let mut st = ValveState::unpack(y);
        let drive = self.evaluate(t, &st).drive_force_n;
        let spool_before = self.spool;
        if index >= ev::OIL_LIMIT {
            // Snap the filling onto the limit, moving the same oil volume back to the sump so
            // that l·b·h + p·V_wc stays V_oil.
            let mut snap = |to: f64| {
                let d = st.filling - to;
                st.filling = to;
                st.oil_level_m += d * sc.circuit.circuit_volume_m3 / sc.sump.base_area();
            };
            self.oil = match (self.oil, index) {
                (Oil::Free, ev::OIL_LIMIT) => {
                    snap(sc.circuit.max_filling(&sc.sump));
                    Oil::AtMax
                }
                (Oil::Free, ev::OIL_EMPTY) => {
                    snap(0.0);
                    Oil::AtZero
                }
                _ => Oil::Free,
            };
        }
        self.spool = match (self.spool, index) {
            (Spool::Stuck, ev::SLIP_UP) => Spool::Sliding(1.0),
            (Spool::Stuck, ev::SLIP_DOWN) => Spool::Sliding(-1.0),
            (Spool::AtStop(s), ev::SLIP_UP) => Spool::Sliding(-s),
            (Spool::Sliding(_), ev::VELOCITY_ZERO) => {
                st.spool_velocity_m_s = 0.0;
                self.mode_at_rest(drive)
            }
            (Spool::Sliding(s), ev::END_STOP) => {
                st.spool_position_m = s * sc.valve.max_stroke_m;
                st.spool_velocity_m_s = 0.0;
                if -s * drive > sc.valve.coulomb_friction_n {
                    Spool::Sliding(-s)
                } else {
                    Spool::AtStop(s)
                }
            }
            (mode, _) => mode, // a port edge: restart only
        };
        *y = st.pack();
        (self.spool != spool_before, index >= ev::OIL_LIMIT)
    }

    /// The spool mode that holds at a state with zero velocity: stuck if the driving force is
    /// within the friction, else sliding in its direction.
    pub fn mode_at_rest(&self, drive: f64) -> Spool {
        if drive.abs() <= self.sc.valve.coulomb_friction_n {
            Spool::Stuck
        } else {
            Spool::Sliding(drive.signum())
        }
    }
}

/// Event slots of [`ValveSystem`] (their meaning depends on the spool mode).
mod ev {
    /// Stuck: the driving force exceeds +F_c. AtStop(s): the force pulls the spool away.
    pub const SLIP_UP: usize = 0;
    /// Stuck: the driving force exceeds −F_c.
    pub const SLIP_DOWN: usize = 1;
    /// Sliding: the velocity passes through zero.
    pub const VELOCITY_ZERO: usize = 2;
    /// Sliding: the spool reaches the end stop.
    pub const END_STOP: usize = 3;
    /// First of the port-edge events (four slots).
    pub const EDGE0: usize = 4;
    /// Oil, free: the filling reaches its maximum. At a limit: the flows turn so it leaves it.
    pub const OIL_LIMIT: usize = 8;
    /// Oil, free: the filling reaches zero.
    pub const OIL_EMPTY: usize = 9;
    /// Slots in all.
    pub const COUNT: usize = 10;
    /// Smallest net flow that counts as leaving a limit [m³/s].
    pub const Q_EPS: f64 = 1e-15;
}

impl OdeSystem<N> for ValveSystem<'_> {
    fn state_names(&self) -> &[&'static str] {
        &STATE_NAMES
    }

    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        *dy = self.evaluate(t, &ValveState::unpack(y)).rate.pack();
    }

    fn jacobian(&self, t: f64, y: &[f64; N], jac: &mut [[f64; N]; N]) {
        for j in 0..N {
            let yd: [Dual64; N] = std::array::from_fn(|i| Dual64::new(y[i], if i == j { 1.0 } else { 0.0 }));
            let r = self.evaluate(t, &ValveState::unpack(&yd)).rate.pack();
            for i in 0..N {
                jac[i][j] = r[i].eps;
            }
        }
    }

    fn event_count(&self) -> usize {
        ev::COUNT
    }

    fn events(&self, t: f64, y: &[f64; N], g: &mut [f64]) {
        let st = ValveState::unpack(y);
        let e = self.evaluate(t, &st);
        let fc = self.sc.valve.coulomb_friction_n;
        g.iter_mut().for_each(|v| *v = -1.0);
        match self.spool {
            Spool::Stuck => {
                g[ev::SLIP_UP] = e.drive_force_n - fc - F_EPS;
                g[ev::SLIP_DOWN] = -e.drive_force_n - fc - F_EPS;
            }
            Spool::AtStop(s) => g[ev::SLIP_UP] = -s * e.drive_force_n - fc - F_EPS,
            Spool::Sliding(s) => {
                g[ev::VELOCITY_ZERO] = s * st.spool_velocity_m_s + V_EPS;
                g[ev::END_STOP] = s * st.spool_position_m - self.sc.valve.max_stroke_m;
                for (k, edge) in self.edges.iter().enumerate() {
                    g[ev::EDGE0 + k] = st.spool_position_m - edge;
                }
            }
        }
        if let Some(oil) = &e.oil {
            let net = oil.driven_net_flow_m3_s;
            match self.oil {
                Oil::Free => {
                    g[ev::OIL_LIMIT] = st.filling - self.sc.circuit.max_filling(&self.sc.sump);
                    g[ev::OIL_EMPTY] = st.filling;
                }
                Oil::AtMax => g[ev::OIL_LIMIT] = -net - ev::Q_EPS,
                Oil::AtZero => g[ev::OIL_LIMIT] = net - ev::Q_EPS,
            }
        }
    }

    fn event_direction(&self, i: usize) -> Direction {
        match i {
            ev::VELOCITY_ZERO | ev::OIL_EMPTY => Direction::Falling,
            ev::OIL_LIMIT => Direction::Rising,
            i if i >= ev::EDGE0 => Direction::Either,
            _ => Direction::Rising,
        }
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
];

fn push_row(sc: &Scenario, t: f64, st: &ValveState<f64>, e: &ValveEval<f64>, spool: Spool, out: &mut Vec<f64>) {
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
    pub final_spool: Spool,
    /// The filling's clamp mode at the end.
    pub final_oil: Oil,
}

/// Simulates the valve level.
pub fn simulate(sc: &Scenario, progress: Progress<'_>) -> Result<ValveRunResult, SimError> {
    sc.check().map_err(SimError::Invalid)?;
    let current = match &sc.control.mode {
        ControlMode::Current { current } => current,
        _ => return Err(SimError::NeedsCurrent),
    };
    let mut sys = ValveSystem::new(sc, current);
    let p_atm = sc.ambient.pressure_pa;
    let t_end = sc.simulation.duration_s;
    let dt_out = sc.simulation.output_interval_s;
    let x0 = ValveState {
        spool_position_m: 0.0,
        spool_velocity_m_s: 0.0,
        chamber_pressure_pa: p_atm + sc.initial.chamber_pressure_gauge_pa,
        coil_current_a: current.value(0.0),
        air_in_kg: 0.0,
        air_out_kg: 0.0,
        filling: if sys.brake { sc.initial.filling } else { 0.0 },
        oil_level_m: initial_oil_level(sc),
    };
    let e0 = sys.evaluate(0.0, &x0);
    sys.spool = sys.mode_at_rest(e0.drive_force_n);
    if let Some(oil) = &e0.oil {
        let p_max = sc.circuit.max_filling(&sc.sump);
        let net = oil.driven_net_flow_m3_s;
        sys.oil = if x0.filling <= 0.0 && net <= ev::Q_EPS {
            Oil::AtZero
        } else if x0.filling >= p_max && net >= -ev::Q_EPS {
            Oil::AtMax
        } else {
            Oil::Free
        };
    }
    let mut solver = TrBdf2::new(0.0, x0.pack(), sc.simulation.solver);
    let mut series = TimeSeries::new(&columns(sys.brake));
    let mut breakpoints: Vec<f64> = current.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end).collect();
    breakpoints.sort_by(f64::total_cmp);
    let mut next_bp = 0usize;
    let mut next_out_k: u64 = 0;
    let mut switches = 0u64;
    let mut oil_switches = 0u64;
    let mut t = 0.0;
    loop {
        while next_bp < breakpoints.len() && breakpoints[next_bp] <= t + 1e-12 {
            next_bp += 1;
        }
        let t_stop = t_end.min(breakpoints.get(next_bp).copied().unwrap_or(f64::INFINITY));
        let outcome = {
            let sys_ref = &sys;
            solver.advance(sys_ref, t_stop, |step, t_valid| {
                while (next_out_k as f64) * dt_out <= t_valid + 1e-9 * dt_out {
                    let to = (next_out_k as f64 * dt_out).min(t_valid);
                    let st = ValveState::unpack(&step.eval(to));
                    let e = sys_ref.evaluate(to, &st);
                    push_row(sc, to, &st, &e, sys_ref.spool, &mut series.data);
                    next_out_k += 1;
                }
                progress((t_valid / t_end).min(1.0));
            })?
        };
        t = solver.time();
        let mut y = *solver.state();
        match outcome {
            Outcome::Reached if t >= t_end => break,
            Outcome::Reached => {}
            Outcome::Events(fired) => {
                for (k, &index) in fired.indices().iter().enumerate() {
                    // Events of the same instant fire in order, each re-checked against the
                    // modes the earlier ones left.
                    if k > 0 && !still_holds(&sys, t, &y, index) {
                        continue;
                    }
                    let (spool_switched, oil_switched) = sys.fire(t, &mut y, index);
                    switches += u64::from(spool_switched);
                    oil_switches += u64::from(oil_switched);
                }
            }
        }
        solver.restart(t, y);
    }
    let final_state = ValveState::unpack(solver.state());
    if t > series.last("time_s").unwrap_or(f64::NEG_INFINITY) + 1e-9 * dt_out {
        let e = sys.evaluate(t, &final_state);
        push_row(sc, t, &final_state, &e, sys.spool, &mut series.data);
    }
    progress(1.0);
    let mut summary = summarize(sc, current, &series, &final_state, t, switches, solver.stats);
    if sys.brake {
        summary.brake = Some(brake_figures(current, &series, t, oil_switches));
    }
    Ok(ValveRunResult { series, summary, final_state: *solver.state(), final_spool: sys.spool, final_oil: sys.oil })
}

fn summarize(
    sc: &Scenario,
    current: &Signal,
    s: &TimeSeries,
    fin: &ValveState<f64>,
    t_end: f64,
    switches: u64,
    stats: SolverStats,
) -> ValveSummary {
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
        max_pressure_gauge_pa: p.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        regulated_pressure_gauge_pa: sc.valve.reachable_pressure(i_end).0,
        regulated_pressure_limited_by_supply: sc.valve.reachable_pressure(i_end).1,
        pressure_step,
        area_step,
        undefined,
        staircase,
        air_mass_balance_relative: ((m1 - m0) - (fin.air_in_kg - fin.air_out_kg)).abs() / m1,
        final_chamber_temperature_k: s.last("chamber_temperature_k").unwrap_or(sc.air.temperature_k),
        spool_mode_switches: switches,
        brake: None,
        solver: stats,
        output_rows: s.len(),
    }
}

/// The figure if defined; else None, with the reason noted under `name`.
fn defined<T>(name: &'static str, r: Result<T, String>, undefined: &mut BTreeMap<&'static str, String>) -> Option<T> {
    r.map_err(|why| undefined.insert(name, why)).ok()
}

fn brake_figures(current: &Signal, s: &TimeSeries, t_end: f64, switches: u64) -> BrakeFigures {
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
        final_filling: s.last("filling").unwrap_or(0.0),
        final_torque_nm: s.last("retarder_torque_nm").unwrap_or(0.0),
        max_torque_nm: torque.iter().copied().fold(0.0, f64::max),
        torque_step,
        response_time_90_s: response,
        meets_1_s_requirement: response.map(|r| r <= RESPONSE_REQUIREMENT_S),
        max_oil_conservation_error_m3: s
            .column("oil_conservation_error_m3")
            .iter()
            .fold(0.0, |a: f64, e| a.max(e.abs())),
        filling_limit_switches: switches,
        undefined,
    }
}
