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

pub use super::actuator::{
    chamber_volume, initial_oil_level, Actuator, OilEval, ValveEval, ValveState, EVENT_COUNT, N,
};
use super::hybrid::{self, Model};
use super::series::TimeSeries;
use super::sink::{RowSink, Tee};
use super::valve_summary::{brake_figures, summarize};
pub use super::valve_summary::{BrakeFigures, ValveFigures, ValveSummary, RESPONSE_REQUIREMENT_S};
use super::{EndReason, Progress, SimError};
use crate::control::{ControlMode, Signal};
use crate::oil::clamp::OilClamp;
use crate::pneumatics::spool::SpoolMode;
use crate::real::{c, Real};
use crate::scenario::{Scenario, ScenarioRef};
use crate::solver::{Direction, Method, OdeSystem};

/// The valve and brake levels: the [`Actuator`] driven by the scenario's signals (the coil
/// current, at the brake level the rotor speed) or by a co-simulation host's inputs, with the
/// signals' breakpoints as time stops.
pub struct ValveSystem<'a> {
    /// The actuator.
    pub actuator: Actuator<'a>,
    current: Signal,
    breakpoints: Vec<f64>,
    /// A commanded coil current from outside (a co-simulation host's input) instead of the
    /// scenario's signal [A]; `None` in a scenario's own run.
    pub current_override_a: Option<f64>,
    /// A rotor speed from outside instead of the scenario's signal [rad/s].
    pub rotor_speed_override_rad_s: Option<f64>,
}

impl<'a> ValveSystem<'a> {
    /// The valve (`with_oil`: and the oil circuit) of a scenario driven by `current`.
    pub fn with_current(sc: impl Into<ScenarioRef<'a>>, current: Signal, with_oil: bool) -> Self {
        let actuator = Actuator::new(sc, with_oil);
        let sc = actuator.scenario();
        let t_end = sc.simulation.duration_s;
        let mut breakpoints: Vec<f64> = current.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end).collect();
        if with_oil {
            breakpoints.extend(sc.rotor_speed.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end));
        }
        breakpoints.sort_by(f64::total_cmp);
        Self { actuator, current, breakpoints, current_override_a: None, rotor_speed_override_rad_s: None }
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
        let x0 = sys.actuator.initial_state(current.value(0.0));
        let e0 = sys.evaluate(0.0, &x0);
        sys.actuator.settle_modes(&e0, &x0);
        Ok((sys, x0))
    }

    /// Evaluates the model at `(t, y)` with the inputs from its signals.
    pub fn evaluate<D: Real>(&self, t: f64, st: &ValveState<D>) -> ValveEval<D> {
        // A resolved dither rides on the commanded current (pneumatics::dither).
        let dither = self.actuator.scenario().valve.dither.current_at(t);
        let i = self.current_override_a.unwrap_or_else(|| self.current.value(t)) + dither;
        let omega = self.rotor_speed_override_rad_s.unwrap_or_else(|| self.actuator.scenario().rotor_speed.value(t));
        self.actuator.evaluate_with(i, c(omega.max(0.0)), st)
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
        if self.actuator.brake() {
            0
        } else {
            2
        }
    }

    fn jacobian(&self, t: f64, y: &[f64; N], jac: &mut [[f64; N]; N]) {
        let active = N - self.passive_tail();
        /// The coil current's place in the valve's state.
        static COIL: std::sync::LazyLock<usize> =
            std::sync::LazyLock::new(|| super::layout::index_of::<ValveState<f64>>(|s| &mut s.coil_current_a));
        let inert = self.actuator.coil_is_inert().then(|| *COIL);
        crate::real::ad_jacobian(y, active, inert, |yd| self.evaluate(t, &ValveState::unpack(yd)).rate.pack(), jac);
    }

    fn event_count(&self) -> usize {
        EVENT_COUNT
    }

    fn events(&self, t: f64, y: &[f64; N], g: &mut [f64]) {
        let st = ValveState::unpack(y);
        self.actuator.events_of(&self.evaluate(t, &st), &st, g);
    }

    fn rhs_and_events(&self, t: f64, y: &[f64; N], dy: &mut [f64; N], g: &mut [f64]) {
        let st = ValveState::unpack(y);
        let e = self.evaluate(t, &st);
        *dy = e.rate.pack();
        self.actuator.events_of(&e, &st, g);
    }

    fn event_direction(&self, i: usize) -> Direction {
        Actuator::direction(i)
    }
}

impl Model<N> for ValveSystem<'_> {
    fn columns(&self) -> Vec<&'static str> {
        columns(self.actuator.brake())
    }

    fn row(&self, t: f64, y: &[f64; N], out: &mut Vec<f64>) {
        let st = ValveState::unpack(y);
        push_row(self.actuator.scenario(), t, &st, &self.evaluate(t, &st), self.actuator.spool, out);
    }

    fn next_stop(&self, t: f64) -> f64 {
        self.breakpoints.iter().copied().find(|&b| b > t + 1e-12).unwrap_or(f64::INFINITY)
    }

    fn fire(&mut self, t: f64, y: &mut [f64; N], index: usize) -> Option<EndReason> {
        let mut st = ValveState::unpack(y);
        let drive = self.evaluate(t, &st).drive_force_n;
        self.actuator.fire_on(&mut st, drive, index);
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
    simulate_checked(sc.checked().map_err(SimError::Invalid)?, progress, sink)
}

/// [`simulate_into`] of a checked scenario (no second check).
pub fn simulate_checked(
    sc: crate::scenario::Checked<'_>,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<ValveRunResult, SimError> {
    let sc = sc.get();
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
    let mut summary = summarize(sc, current, &figures, &final_state, t, sys.actuator.spool_switches, run.stats);
    if sys.actuator.brake() {
        summary.brake = Some(brake_figures(current, &figures, t, sys.actuator.oil_switches));
    }
    Ok(ValveRunResult {
        series: TimeSeries::new(&sys.columns()),
        summary,
        final_state: run.final_state,
        final_spool: sys.actuator.spool,
        final_oil: sys.actuator.oil.unwrap_or(OilClamp::Free),
    })
}
