//! `model.level = "full"`: the whole chain on a route (docs/chain.md, physics §1–§7).
//!
//! A composition of the components, coupled by named quantities:
//!
//! ```text
//! control unit ──i_c──▶ valve (spool, chamber) ──p_y──▶ sump & circuit ──p──▶ retarder torque
//!      ▲  ▲                                                  ▲ ω_p             │ T_ret
//!      │  └──────────── T_cool ◀── coolant ◀── P_ret = T_ret·ω_p               ▼
//!      └──── v, x ◀─────────────────────────────────────── vehicle on the route (eq V1)
//!                                   service brakes ──F_s──▶ vehicle;  F_s·v ──▶ brake heat
//! ```
//! - [`vehicle_level::VehicleBalance`]: the vehicle's force balance with `T_ret` as its input;
//! - [`Actuator::evaluate_with`]: the actuator (valve, chamber, oil circuit) with the coil
//!   current and the rotor speed ω_p as its inputs;
//! - [`crate::thermal`]: the coolant (fed by P_ret, cooled by the radiator behind the
//!   thermostat) and the service brakes' heat;
//! - [`ControlUnit`] (sampled): demand → torque limit → derating → coil current; the driver's
//!   service brakes (sampled);
//! - one [`DrivelinePart`] `P` (none by default, [`NoPart`]): a torque on the propeller shaft,
//!   heat into the coolant, its own states and integrals (sim::part, docs/architecture.md).
//!
//! Continuous state (packed only by [`FullState::pack`]/[`FullState::unpack`]): the vehicle's
//! distance and speed, the actuator's eight states, the coolant and brake temperatures, the
//! part's states, and the diagnostic integrals (seven energies, three heats and the part's,
//! outside the step control).

use super::actuator::{self, Actuator, ValveState};
use super::hybrid::{self, Model, StopUpdate};
use super::layout::Layout;
use super::part::{self, DrivelinePart, NoPart, Port};
use super::preview::Preview;
use super::sink::{RowSink, Tee};
use super::vehicle_level::{
    self, kinetic_energy, vehicle_direction, vehicle_events, vehicle_fire, Energies, Evaluation, EventKind,
    EventRecord, Mode, SampleClock, VehicleBalance, VehicleState,
};
use super::{EndReason, Progress, SimError};
use crate::control::blending::EngineBrakeLaw;
use crate::control::unit::{Command, ControlUnit, Sensed};
use crate::control::Driver;
use crate::real::{c, Real};
use crate::scenario::{Checked, Scenario, ScenarioRef};
use crate::solver::{Direction, Method, OdeSystem};
use crate::thermal::ZERO_C_K;

crate::named_state! {
    /// The continuous state of the full level with the driveline part `P`.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct FullState<T, P: DrivelinePart = NoPart> {
        /// Horizontal route distance x [m].
        pub distance_m: T,
        /// Speed along the road v [m/s].
        pub speed_m_s: T,
        /// The actuator: spool, chamber, filling, sump level.
        pub actuator: ValveState<T>,
        /// Coolant temperature [K].
        pub coolant_temperature_k: T,
        /// Service-brake temperature [K].
        pub service_brake_temperature_k: T,
        /// The driveline part's states.
        pub part: P::State<T> = P::PREFIX,
        /// Cumulative energies of the vehicle [J] (diagnostic integrals from here on).
        pub energy: Energies<T> = "energy_",
        /// Heat rejected by the radiator [J].
        pub heat_radiator_j: T,
        /// Heat of the engine into the coolant [J].
        pub heat_engine_j: T,
        /// Heat the service brakes lost to the air [J].
        pub heat_brake_cooling_j: T,
        /// The driveline part's integrals.
        pub part_integrals: P::Integrals<T> = P::PREFIX,
    }
}

/// The level's integrator for `simulation.method = "auto"`.
const LEVEL_METHOD: Method = Method::TrBdf2;

/// Number of continuous states (without a part).
pub const N: usize = <FullState<f64> as Layout<f64>>::LEN;

/// The number of continuous states with the part `P`: the length of its state vector.
pub const fn states_with<P: DrivelinePart>() -> usize {
    <FullState<f64, P> as Layout<f64>>::LEN
}

/// The trailing diagnostic integrals (seven energies, three heats, the part's): no rate
/// depends on them.
pub const fn passive<P: DrivelinePart>() -> usize {
    <Energies<f64> as Layout<f64>>::LEN + 3 + <P::Integrals<f64> as Layout<f64>>::LEN
}

/// Each state's typical magnitude (its absolute tolerance is `simulation.atol` times this);
/// infinite for the diagnostic integrals, which do not choose the steps.
fn atol_scale<P: DrivelinePart, const L: usize>(part: &P, method: Method) -> [f64; L] {
    let a = ValveState::<f64>::chain_atol_scale(method);
    let inf = f64::INFINITY;
    let part_integrals = <P::Integrals<f64> as Layout<f64>>::read(&vec![inf; <P::Integrals<f64> as Layout<f64>>::LEN]);
    FullState::<f64, P> {
        distance_m: 1.0,
        speed_m_s: 1.0,
        actuator: a,
        coolant_temperature_k: 1.0,
        service_brake_temperature_k: 1.0,
        part: part.atol_scale(),
        energy: Energies {
            gravity_j: inf,
            retarder_j: inf,
            drag_j: inf,
            air_j: inf,
            rolling_j: inf,
            service_j: inf,
            final_drive_j: inf,
        },
        heat_radiator_j: inf,
        heat_engine_j: inf,
        heat_brake_cooling_j: inf,
        part_integrals,
    }
    .pack()
}

/// Everything computed at one instant.
#[derive(Debug, Clone, Copy)]
pub struct FullEval<D, P: DrivelinePart = NoPart>
where
    D: Copy + std::fmt::Debug + PartialEq,
{
    /// The vehicle's force balance.
    pub vehicle: vehicle_level::Balance<D>,
    /// The actuator.
    pub actuator: actuator::ValveEval<D>,
    /// Retarder torque [N m].
    pub retarder_torque_nm: D,
    /// Heat the radiator rejects [W].
    pub radiator_heat_w: D,
    /// Heat the service brakes lose to the air [W].
    pub brake_cooling_w: D,
    /// What the part sees.
    pub port: Port<D>,
    /// The part's load.
    pub part: part::Load<D>,
    /// Time derivatives of the state.
    pub rate: FullState<D, P>,
}

/// The full level: the components, their modes and the sampled controllers; `L` is the
/// length of the state vector (`states_with::<P>()`, checked at compile time).
pub struct FullSystem<'a, P: DrivelinePart = NoPart, const L: usize = N> {
    sc: ScenarioRef<'a>,
    balance: VehicleBalance,
    /// The driveline part.
    pub part: P,
    /// The vehicle's mode (route piece, gear, service-brake force).
    pub mode: Mode,
    /// The actuator (its spool and clamp modes).
    pub actuator: Actuator<'a>,
    /// The control unit.
    pub unit: ControlUnit,
    /// What the control unit knows of the road ahead (`control.grade_preview_s`).
    preview: Option<Preview>,
    unit_clock: SampleClock,
    driver: Option<Driver>,
    driver_clock: SampleClock,
    breakpoints: Vec<f64>,
    /// Gear shifts so far.
    pub shifts: u32,
    /// The vehicle's events so far.
    pub events: Vec<EventRecord>,
    /// The state names (looked up once: the solver asks every step).
    names: &'static [&'static str],
    /// The atol scales.
    atol: [f64; L],
    /// The coil current's place in the state when no rate reads it (a coil without lag): its
    /// Jacobian column is zero and costs no pass.
    inert_coil: Option<usize>,
}

/// What a part sees at time `t` in `gear` at speed `v`, propshaft speed `omega`, coolant
/// temperature `t_cool` and retarder power `p_ret` under the control unit's command `cmd`.
#[allow(clippy::too_many_arguments)]
fn port_of<D: Real>(sc: &Scenario, gear: usize, t: f64, v: D, omega: D, t_cool: D, p_ret: D, cmd: &Command) -> Port<D> {
    Port {
        time_s: t,
        speed_m_s: v,
        propshaft_speed_rad_s: omega,
        gear,
        gear_ratio: sc.vehicle.gearbox.ratio(gear).unwrap_or(0.0),
        coolant_temperature_k: t_cool,
        ambient_temperature_c: sc.thermal.ambient_temperature_c,
        engine_brake_command: cmd.engine_brake_command,
        retarder_power_w: p_ret,
        oil_derate_factor: cmd.oil_derate_factor,
    }
}

/// Event slots: the vehicle's, the actuator's, the thermostat's two corners.
mod ev {
    pub const ACTUATOR0: usize = super::vehicle_level::EVENTS;
    pub const THERMOSTAT0: usize = ACTUATOR0 + super::actuator::EVENT_COUNT;
    pub const COUNT: usize = THERMOSTAT0 + 2;
}

impl<'a> FullSystem<'a> {
    /// The system of a full-level scenario (the paper's configuration, no part), with the
    /// state at t = 0.
    pub fn new(sc: impl Into<ScenarioRef<'a>>) -> (Self, FullState<f64>) {
        Self::compose(sc, NoPart)
    }
}

impl<'a, P: DrivelinePart + 'static, const L: usize> FullSystem<'a, P, L> {
    /// The system of a full-level scenario with the driveline part `part`, with the state at
    /// t = 0.
    pub fn compose(sc: impl Into<ScenarioRef<'a>>, part: P) -> (Self, FullState<f64, P>) {
        const { assert!(states_with::<P>() == L, "L is the length of the part's full state") };
        let held: ScenarioRef<'a> = sc.into();
        let sc = &*held;
        let mut actuator = Actuator::new(held.clone(), true);
        let omega0 = sc.vehicle.propshaft_speed(sc.initial.speed_m_s);
        let mode = Mode {
            piece: sc.route.piece_at(sc.initial.distance_m),
            gear: sc.vehicle.gearbox.initial_gear(omega0),
            held_demand: 0.0,
            grade_override_percent: None,
            service_force_n: 0.0,
        };
        let law = sc
            .engine_brake
            .fitted()
            .then(|| EngineBrakeLaw { stages: sc.engine_brake.stages.clone(), blending: sc.control.blending });
        let oil = sc.retarder_oil.lumped.then_some(sc.control.oil_protection);
        let mut unit = ControlUnit::new(&sc.control, sc.static_map(), Some(&sc.thermal))
            .with_engine_brake(law)
            .with_oil_protection(oil);
        let preview = Preview::of(sc);
        let t_cool = sc.initial.coolant_temperature_c + ZERO_C_K;
        let v0 = sc.initial.speed_m_s;
        let p0 = part.initial_state();
        let port0 = port_of(sc, mode.gear, 0.0, v0, omega0, t_cool, 0.0, &unit.command);
        let k0 = sc.retarder.rotor_ratio(sc.vehicle.gearbox.ratio(mode.gear));
        let sensed = Sensed {
            coolant_temperature_k: t_cool,
            oil_temperature_k: part.oil_temperature_k(&p0),
            engine_brake_capacity_nm: part.capacity(&port0),
            rotor_ratio: k0,
            hold_torque_nm: preview
                .as_ref()
                .and_then(|p| p.hold_torque(&sc.route, mode.gear, sc.initial.distance_m, v0)),
        };
        let i0 = unit.sample_with(0.0, sc.initial.distance_m, v0, omega0 * k0, &sensed).current_a;
        let a0 = actuator.initial_state(i0);
        let e0 = actuator.evaluate_with(i0, (omega0 * k0).max(0.0), &a0);
        actuator.settle_modes(&e0, &a0);
        // The first sample happened at the start; the clock's next is one period on.
        let mut unit_clock = SampleClock::new(Some(unit.sample_time_s()));
        unit_clock.take_if_due(0.0);
        let set_speed = unit.command.set_speed_m_s;
        let driver = Driver::new(sc.driver, set_speed);
        let driver_clock = SampleClock::new(driver.as_ref().map(|d| d.params.sample_time_s));
        let t_end = sc.simulation.duration_s;
        let mut bps: Vec<f64> = sc.control.breakpoints().into_iter().filter(|&b| b > 0.0 && b < t_end).collect();
        bps.sort_by(f64::total_cmp);
        let x0 = FullState {
            distance_m: sc.initial.distance_m,
            speed_m_s: sc.initial.speed_m_s,
            actuator: a0,
            coolant_temperature_k: t_cool,
            service_brake_temperature_k: sc.initial.service_brake_temperature_c + ZERO_C_K,
            part: part.initial_state(),
            energy: Energies::default(),
            heat_radiator_j: 0.0,
            heat_engine_j: 0.0,
            heat_brake_cooling_j: 0.0,
            part_integrals: part.initial_integrals(),
        };
        let balance = VehicleBalance::new(sc);
        let method = hybrid::method_of(&sc.simulation, LEVEL_METHOD);
        let atol = atol_scale(&part, method);
        // The spool's friction kinks are events only where the spool chooses steps (Radau
        // IIA): under TR-BDF2 its error reaches the chain through the air masses and the
        // pressure, which are weighed, and the kinks' events cost a quarter of the Jacobians
        // (docs/numerics.md, "Tolerances").
        actuator.locate_kinks = ValveState::<f64>::chain_atol_scale(method).spool_velocity_m_s.is_finite();
        let inert_coil = actuator
            .coil_is_inert()
            .then(|| super::layout::index_of::<FullState<f64, P>>(|s| &mut s.actuator.coil_current_a));
        let sys = Self {
            sc: held.clone(),
            balance,
            part,
            mode,
            actuator,
            unit,
            preview,
            unit_clock,
            driver,
            driver_clock,
            breakpoints: bps,
            shifts: 0,
            events: vec![],
            names: FullState::<f64, P>::state_names(),
            atol,
            inert_coil,
        };
        (sys, x0)
    }

    /// One sample of the control unit at `(t, y)`: its new command, the actuator's modes
    /// after the current's jump, the driver's threshold from the set speed. The unit's clock
    /// calls it; a co-simulation host's demand at t = 0 too (the first sample is at t = 0).
    pub fn sample_unit(&mut self, t: f64, y: &[f64; L]) {
        let sc = &*self.sc;
        let st = FullState::<f64, P>::unpack(y);
        let omega = sc.vehicle.propshaft_speed(st.speed_m_s);
        // A braking downshift (docs/brakes.md): while a brake acting through the gear brakes
        // (the engine brake was commanded, or a primary retarder asked for), an automatic
        // gearbox takes the lowest gear that keeps the engine at most at its upshift speed.
        let last = self.unit.command;
        let primary = sc.retarder.mounting != crate::retarder::Mounting::Secondary;
        if last.engine_brake_command > 0.0 || (primary && last.demand > 0.0) {
            let g = sc.vehicle.gearbox.braking_gear(self.mode.gear, omega);
            if g != self.mode.gear {
                self.mode.gear = g;
                self.shifts += 1;
                let kind = EventKind::Shift { to_gear: g };
                self.events.push(EventRecord { time_s: t, distance_m: st.distance_m, kind });
            }
        }
        let port =
            port_of(sc, self.mode.gear, t, st.speed_m_s, omega, st.coolant_temperature_k, 0.0, &self.unit.command);
        let k = self.rotor_ratio();
        let sensed = Sensed {
            coolant_temperature_k: st.coolant_temperature_k,
            oil_temperature_k: self.part.oil_temperature_k(&st.part),
            engine_brake_capacity_nm: self.part.capacity(&port),
            rotor_ratio: k,
            hold_torque_nm: self
                .preview
                .as_ref()
                .and_then(|p| p.hold_torque(&sc.route, self.mode.gear, st.distance_m, st.speed_m_s)),
        };
        let cmd = self.unit.sample_with(t, st.distance_m, st.speed_m_s, omega * k, &sensed);
        // The coil current jumped: the actuator's modes follow.
        let e = self.evaluate(t, &st);
        self.actuator.resettle(&e.actuator, &st.actuator);
        if let (Some(d), Some(vset)) = (self.driver.as_mut(), cmd.set_speed_m_s) {
            if sc.driver.target_speed_m_s.is_none() {
                d.threshold_m_s = vset + d.params.margin_m_s;
            }
        }
    }

    /// The retarder's rotor speed per propeller-shaft speed in the engaged gear (1 on the
    /// propeller shaft).
    fn rotor_ratio(&self) -> f64 {
        let sc = &*self.sc;
        sc.retarder.rotor_ratio(sc.vehicle.gearbox.ratio(self.mode.gear))
    }

    /// The scenario it simulates.
    pub fn scenario(&self) -> &Scenario {
        &self.sc
    }

    /// Evaluates the chain at `(t, y)` for any number type (f64 or dual).
    pub fn evaluate<D: Real>(&self, t: f64, st: &FullState<D, P>) -> FullEval<D, P> {
        let sc = &*self.sc;
        let v = st.speed_m_s;
        let omega = self.balance.propshaft_speed(v);
        // The rotor turns at k·ω_p (k = 1 on the propeller shaft, G·s on the gearbox input);
        // its torque reaches the propeller shaft as k·T.
        let k = self.rotor_ratio();
        let w_rotor = omega * k;
        let rotor = if w_rotor.re() < 0.0 { c(0.0) } else { w_rotor };
        let act = self.actuator.evaluate_with(self.unit.command.current_a, rotor, &st.actuator);
        let t_ret = sc.retarder.torque_of(st.actuator.filling, w_rotor) * k;
        let th = &sc.thermal;
        let p_ret = t_ret * omega;
        let port = port_of(sc, self.mode.gear, t, v, omega, st.coolant_temperature_k, p_ret, &self.unit.command);
        let pe = self.part.evaluate(&port, &st.part);
        let t_part = pe.load.propshaft_torque_nm;
        let veh = self.balance.at(sc, &self.mode, st.distance_m.re(), v, t_ret, t_part);
        let f = &veh.forces;
        let radiator = th.radiator_heat(st.coolant_temperature_k);
        // The retarder's heat enters the coolant at once, unless a part (its oil) takes it.
        let dt_cool = if P::TAKES_RETARDER_HEAT {
            (pe.load.coolant_heat_w + th.engine_heat_w - radiator) * (1.0 / th.coolant_heat_capacity_j_k)
        } else {
            (p_ret + th.engine_heat_w + pe.load.coolant_heat_w - radiator) * (1.0 / th.coolant_heat_capacity_j_k)
        };
        let b = &sc.service_brakes;
        let cooling = b.cooling(st.service_brake_temperature_k, v, th.ambient_temperature_c);
        let dt_brake = b.rate(st.service_brake_temperature_k, v, f.service_n * v, th.ambient_temperature_c);
        let rate = FullState {
            distance_m: v * veh.cos_theta,
            speed_m_s: f.accel_m_s2,
            actuator: act.rate,
            coolant_temperature_k: dt_cool,
            service_brake_temperature_k: dt_brake,
            part: pe.rate,
            energy: Energies::rates(self.balance.coefficients(), v, omega, t_ret, veh.drag_torque_nm, t_part, f),
            heat_radiator_j: radiator,
            heat_engine_j: c(th.engine_heat_w),
            heat_brake_cooling_j: cooling,
            part_integrals: pe.integral_rate,
        };
        FullEval {
            vehicle: veh,
            actuator: act,
            retarder_torque_nm: t_ret,
            radiator_heat_w: radiator,
            brake_cooling_w: cooling,
            port,
            part: pe.load,
            rate,
        }
    }
}

impl<P: DrivelinePart + 'static, const L: usize> OdeSystem<L> for FullSystem<'_, P, L> {
    fn state_names(&self) -> &[&'static str] {
        self.names
    }

    fn atol_scale(&self) -> [f64; L] {
        self.atol
    }

    fn passive_tail(&self) -> usize {
        passive::<P>()
    }

    fn rhs(&self, t: f64, y: &[f64; L], dy: &mut [f64; L]) {
        *dy = self.evaluate(t, &FullState::<f64, P>::unpack(y)).rate.pack();
    }

    fn jacobian(&self, t: f64, y: &[f64; L], jac: &mut [[f64; L]; L]) {
        crate::real::ad_jacobian(
            y,
            L - passive::<P>(),
            self.inert_coil,
            |yd| self.evaluate(t, &FullState::<_, P>::unpack(yd)).rate.pack(),
            jac,
        );
    }

    fn event_count(&self) -> usize {
        const { assert!(ev::COUNT + P::EVENTS <= crate::solver::MAX_EVENTS, "too many event functions") };
        ev::COUNT + P::EVENTS
    }

    fn events(&self, t: f64, y: &[f64; L], g: &mut [f64]) {
        let st = FullState::<f64, P>::unpack(y);
        self.events_of(&st, &self.evaluate(t, &st), g);
    }

    fn rhs_and_events(&self, t: f64, y: &[f64; L], dy: &mut [f64; L], g: &mut [f64]) {
        let st = FullState::<f64, P>::unpack(y);
        let e = self.evaluate(t, &st);
        *dy = e.rate.pack();
        self.events_of(&st, &e, g);
    }

    fn event_direction(&self, i: usize) -> Direction {
        if i >= ev::COUNT {
            P::event_direction(i - ev::COUNT)
        } else if i >= ev::THERMOSTAT0 {
            Direction::Either
        } else if i >= ev::ACTUATOR0 {
            Actuator::direction(i - ev::ACTUATOR0)
        } else {
            vehicle_direction(i)
        }
    }
}

impl<P: DrivelinePart + 'static, const L: usize> FullSystem<'_, P, L> {
    /// The event functions at `st`, evaluated as `e`.
    fn events_of(&self, st: &FullState<f64, P>, e: &FullEval<f64, P>, g: &mut [f64]) {
        vehicle_events(&self.sc, &self.mode, st.distance_m, st.speed_m_s, &mut g[..ev::ACTUATOR0]);
        self.actuator.events_of(&e.actuator, &st.actuator, &mut g[ev::ACTUATOR0..ev::THERMOSTAT0]);
        let [open, full] = self.sc.thermal.corners_k();
        let on = self.sc.thermal.thermostat;
        g[ev::THERMOSTAT0] = if on { st.coolant_temperature_k - open } else { -1.0 };
        g[ev::THERMOSTAT0 + 1] = if on { st.coolant_temperature_k - full } else { -1.0 };
        self.part.events(&e.port, &st.part, &mut g[ev::COUNT..ev::COUNT + P::EVENTS]);
    }
}

/// Columns the full level adds to the vehicle level's.
pub const EXTRA_COLUMNS: &[&str] = &[
    "current_command_a",
    "current_request_a",
    "full_current_a",
    "derate_factor",
    "coil_current_a",
    "spool_position_m",
    "spool_mode",
    "supply_area_m2",
    "exhaust_area_m2",
    "air_mass_flow_in_kg_s",
    "air_mass_flow_out_kg_s",
    "sump_pressure_gauge_pa",
    "chamber_temperature_k",
    "oil_level_m",
    "oil_flow_in_m3_s",
    "oil_flow_out_m3_s",
    "coolant_temperature_c",
    "radiator_heat_w",
    "service_brake_temperature_c",
    "heat_radiator_j",
    "heat_engine_j",
    "heat_brake_cooling_j",
];

/// The part's columns: its torque, power and coolant heat, its states, its integrals and
/// its own columns (none for [`NoPart`]), formed once per part type.
fn part_columns<P: DrivelinePart + 'static>() -> &'static [&'static str] {
    /// The key of the part's column table (apart from any other table kept for `P`).
    struct PartColumns<P>(std::marker::PhantomData<P>);
    super::layout::cached::<PartColumns<P>>(P::level_columns)
}

impl<P: DrivelinePart + 'static, const L: usize> Model<L> for FullSystem<'_, P, L> {
    fn columns(&self) -> Vec<&'static str> {
        let mut c = vehicle_level::COLUMNS.to_vec();
        c.extend_from_slice(EXTRA_COLUMNS);
        c.extend_from_slice(part_columns::<P>());
        c
    }

    fn row(&self, t: f64, y: &[f64; L], out: &mut Vec<f64>) {
        let sc = &*self.sc;
        let st = FullState::<f64, P>::unpack(y);
        let e = self.evaluate(t, &st);
        let veh = VehicleState { distance_m: st.distance_m, speed_m_s: st.speed_m_s, energy: st.energy };
        let cmd = &self.unit.command;
        let ve = Evaluation {
            grade_percent: e.vehicle.grade_percent,
            cos_theta: e.vehicle.cos_theta,
            omega_p: e.vehicle.omega_p,
            demand: cmd.demand,
            filling: st.actuator.filling,
            torque_limited: cmd.limited,
            retarder_torque_nm: e.retarder_torque_nm,
            drag_torque_nm: e.vehicle.drag_torque_nm,
            forces: e.vehicle.forces,
        };
        vehicle_level::push_row(sc, t, &veh, &ve, &self.mode, out);
        let a = &st.actuator;
        let oil = e.actuator.oil.expect("the full level has the oil circuit");
        let coil = if sc.valve.coil_time_constant_s > 0.0 { a.coil_current_a } else { cmd.current_a };
        out.extend_from_slice(&[
            cmd.current_a,
            cmd.request_a,
            cmd.full_current_a,
            cmd.derate_factor,
            coil,
            a.spool_position_m,
            self.actuator.spool.code(),
            e.actuator.supply_area_m2,
            e.actuator.exhaust_area_m2,
            e.actuator.flow_in_kg_s,
            e.actuator.flow_out_kg_s,
            a.chamber_pressure_pa - sc.ambient.pressure_pa,
            e.actuator.chamber_temperature_k,
            a.oil_level_m,
            oil.flows.q_in,
            oil.flows.q_out,
            st.coolant_temperature_k - ZERO_C_K,
            e.radiator_heat_w,
            st.service_brake_temperature_k - ZERO_C_K,
            st.heat_radiator_j,
            st.heat_engine_j,
            st.heat_brake_cooling_j,
        ]);
        self.part.level_row(&e.port, &st.part, &st.part_integrals, out);
    }

    fn next_stop(&self, t: f64) -> f64 {
        let bp = self.breakpoints.iter().copied().find(|&b| b > t + 1e-12).unwrap_or(f64::INFINITY);
        bp.min(self.unit_clock.next()).min(self.driver_clock.next())
    }

    /// The control unit's and the driver's samples.
    /// The control unit's and the driver's samples: inputs (the coil current, the service-brake
    /// force), and modes only if the unit's braking downshift changed the gear or the new
    /// current freed the spool or the filling's clamp.
    fn at_stop(&mut self, t: f64, y: &[f64; L]) -> StopUpdate {
        let st = FullState::<f64, P>::unpack(y);
        let modes = (self.mode.gear, self.actuator.spool, self.actuator.oil);
        if self.unit_clock.take_if_due(t) {
            self.sample_unit(t, y);
        }
        if let Some(d) = self.driver.as_mut() {
            if self.driver_clock.take_if_due(t) {
                self.mode.service_force_n = d.update(st.speed_m_s);
            }
        }
        if modes == (self.mode.gear, self.actuator.spool, self.actuator.oil) {
            StopUpdate::Inputs
        } else {
            StopUpdate::Modes
        }
    }

    fn fire(&mut self, t: f64, y: &mut [f64; L], index: usize) -> Option<EndReason> {
        let mut st = FullState::<f64, P>::unpack(y);
        if index >= ev::COUNT {
            // The part's: its modes switch (and its states may be reset).
            let port = self.evaluate(t, &st).port;
            self.part.fire(index - ev::COUNT, &port, &mut st.part);
            *y = st.pack();
            return None;
        }
        if index >= ev::THERMOSTAT0 {
            return None; // a corner of the thermostat's law: restart only
        }
        if index >= ev::ACTUATOR0 {
            let drive = self.evaluate(t, &st).actuator.drive_force_n;
            self.actuator.fire_on(&mut st.actuator, drive, index - ev::ACTUATOR0);
            *y = st.pack();
            return None;
        }
        let gear = self.mode.gear;
        let (kind, end) = vehicle_fire(&self.sc, &mut self.mode, index, st.distance_m);
        self.shifts += u32::from(self.mode.gear != gear);
        self.events.push(EventRecord { time_s: t, distance_m: st.distance_m, kind });
        end
    }
}

/// The outcome of a full-level run.
#[derive(Debug, Clone)]
pub struct FullRunResult {
    /// Output rows.
    pub series: super::TimeSeries,
    /// Figures of merit.
    pub summary: super::chain_summary::FullSummary,
    /// The vehicle's events.
    pub events: Vec<EventRecord>,
}

/// Simulates the full level, keeping every row.
pub fn simulate(sc: &Scenario, progress: Progress<'_>) -> Result<FullRunResult, SimError> {
    let mut series = super::TimeSeries::default();
    let r = simulate_into(sc, progress, &mut series)?;
    Ok(FullRunResult { series, ..r })
}

/// Simulates the full level, handing the rows to `sink` as they come (the result's series is
/// empty).
pub fn simulate_into(sc: &Scenario, progress: Progress<'_>, sink: &mut dyn RowSink) -> Result<FullRunResult, SimError> {
    simulate_with::<NoPart, N>(sc.checked().map_err(SimError::Invalid)?, NoPart, progress, sink)
}

/// Simulates the full level of a checked scenario composed with the driveline part `part`
/// (`L` = `states_with::<P>()`), handing the rows to `sink`.
pub fn simulate_with<P: DrivelinePart + 'static, const L: usize>(
    sc: Checked<'_>,
    part: P,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<FullRunResult, SimError> {
    let sc = sc.get();
    // The brake's step response, a brake-level run of its own (3 ms, 7 % of the coach's
    // pass), on another core while the pass runs: it depends on the brake alone.
    std::thread::scope(|scope| {
        let response = scope.spawn(|| super::chain_summary::brake_response(sc));
        let (mut sys, x0) = FullSystem::<P, L>::compose(sc, part);
        let mut figures = super::chain_summary::ChainFigures::new(sc);
        let mut tee = Tee { a: &mut figures, b: sink };
        // TR-BDF2 by default: the whole chain's steps are bound by its samples and the spool's
        // stick-slip events, not by the order; Radau IIA took 1.07 s against 0.89 s on the
        // benchmark (docs/numerics.md).
        let run = hybrid::run(&mut sys, x0.pack(), &sc.simulation, LEVEL_METHOD, progress, &mut tee)?;
        let fin = FullState::<f64, P>::unpack(&run.final_state);
        let end = super::chain_summary::FinalState {
            energy: fin.energy,
            coolant_temperature_k: fin.coolant_temperature_k,
            heat_radiator_j: fin.heat_radiator_j,
            heat_engine_j: fin.heat_engine_j,
            part: P::FITTED.then(|| sys.part.audit(&fin.part_integrals)),
            named_parts: sys.part.named_audits(&fin.part_integrals),
            retarder_heat_to_coolant: !P::TAKES_RETARDER_HEAT,
        };
        let response = response.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        let summary = super::chain_summary::summarize(
            sc,
            &run,
            &figures,
            &end,
            kinetic_energy(sc, sc.initial.speed_m_s),
            kinetic_energy(sc, fin.speed_m_s),
            sys.shifts,
            response,
        );
        Ok(FullRunResult { series: super::TimeSeries::new(&sys.columns()), summary, events: sys.events })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The full chain's Jacobian with every active column formed by its own pass (no column
    /// skipped).
    fn every_column(sys: &FullSystem<'_>, y: &[f64; N]) -> [[f64; N]; N] {
        let mut jac = [[0.0; N]; N];
        let f = |yd: &[num_dual::Dual64; N]| sys.evaluate(0.0, &FullState::<_>::unpack(yd)).rate.pack();
        crate::real::ad_jacobian(y, N - passive::<NoPart>(), None, f, &mut jac);
        jac
    }

    /// A coil without lag (the default, `valve.coil_time_constant_s = 0`): no rate reads its
    /// current's state, so that column is zero, and skipping its pass leaves every entry as
    /// it was (to the bit but for the sign of a zero) at states across the spool's travel,
    /// coil currents and pressures.
    /// With a lag of 10 ms the column is formed, and it is not zero: the spool's acceleration
    /// follows the coil's force (`∂v̇/∂i ≠ 0`).
    #[test]
    fn a_coil_without_lag_costs_no_pass_and_changes_no_entry_of_the_jacobian() {
        let sc = Scenario { level: crate::scenario::ModelLevel::Full, ..Scenario::default() };
        let (sys, x0) = FullSystem::new(&sc);
        let coil = crate::sim::layout::index_of::<FullState<f64>>(|s| &mut s.actuator.coil_current_a);
        assert_eq!(sys.inert_coil, Some(coil));
        for k in 0..6 {
            let mut st = x0;
            st.actuator.spool_position_m = -1.5e-3 + 6e-4 * f64::from(k);
            st.actuator.coil_current_a = 0.2 * f64::from(k);
            st.actuator.chamber_pressure_pa = 1.2e5 + 6e4 * f64::from(k);
            let y = st.pack();
            let mut skipped = [[0.0; N]; N];
            sys.jacobian(0.0, &y, &mut skipped);
            let full = every_column(&sys, &y);
            assert!(full.iter().all(|row| row[coil] == 0.0), "state {k}: a rate reads the coil's state");
            // Equal as numbers (a skipped zero is +0 where the pass may give −0).
            assert_eq!(skipped, full, "state {k}");
        }
        let mut lagged = sc.clone();
        lagged.valve.coil_time_constant_s = 0.01;
        let (sys, x0) = FullSystem::new(&lagged);
        assert_eq!(sys.inert_coil, None);
        let mut jac = [[0.0; N]; N];
        sys.jacobian(0.0, &x0.pack(), &mut jac);
        let velocity = crate::sim::layout::index_of::<FullState<f64>>(|s| &mut s.actuator.spool_velocity_m_s);
        assert!(jac[velocity][coil] != 0.0, "the coil's force moves the spool");
    }

    /// The averaged dither's friction kinks (`|v| = V_d`) are events where the spool chooses
    /// steps: in the chain under Radau IIA (its atol scale weighs the spool), at the valve and
    /// brake levels (the actuator's default); under TR-BDF2 the chain leaves the spool out of
    /// the step-size control and steps over them (docs/numerics.md, "Tolerances").
    #[test]
    fn the_dithers_kinks_are_events_where_the_spool_chooses_steps() {
        let sc = Scenario { level: crate::scenario::ModelLevel::Full, ..Scenario::default() };
        assert!(sc.valve.averaged_dither().is_some(), "the default dither is averaged");
        assert!(!FullSystem::new(&sc).0.actuator.locate_kinks);
        let mut radau = sc.clone();
        radau.simulation.solver.method = Method::Radau5;
        assert!(FullSystem::new(&radau).0.actuator.locate_kinks);
        assert!(Actuator::new(&sc, true).locate_kinks);
        // Riding the dither at |v| < V_d, the kinks' slots are −1 (never cross) when not
        // located, and V_d − |v| > 0 when they are.
        let v_d = sc.valve.averaged_dither().unwrap();
        let mode = crate::pneumatics::spool::SpoolMode::Dithered(v_d);
        let slots = |kinks: bool| {
            let mut g = [0.0; crate::pneumatics::spool::EVENTS];
            mode.events(&sc.valve, &[], (0.0, 0.5 * v_d), 0.0, 1e-9, kinks, &mut g);
            g
        };
        let (on, off) = (slots(true), slots(false));
        let kinked: Vec<usize> = (0..on.len()).filter(|&i| on[i] != off[i]).collect();
        assert_eq!(kinked.len(), 2, "{on:?} against {off:?}");
        for i in kinked {
            assert_eq!((on[i], off[i]), (0.5 * v_d, -1.0));
        }
    }
}
