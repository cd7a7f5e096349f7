//! The brake's actuator (a component of the brake and full levels, and the whole of the valve
//! level): the proportional valve's spool and its friction modes, the air chamber, and with
//! the oil circuit the sump and the working circuit with its clamp modes. Its inputs are the
//! commanded coil current and the rotor speed; [`super::valve_level::ValveSystem`] drives it
//! from signals (the valve and brake levels, a co-simulation host), the control unit and the
//! vehicle drive it at the full level. The equations: [`super::valve_level`]'s documentation
//! and docs/physics.md §4–§5.
// Index loops over state components read like the maths (y_i, J_ij).
#![allow(clippy::needless_range_loop)]

use crate::oil::clamp::OilClamp;
use crate::pneumatics::chamber::{pressure_rate, wall_rate, Flow};
use crate::pneumatics::orifice::FlowLaw;
use crate::pneumatics::spool::{self, SpoolMode};
use crate::real::{c, with_slope, Real};
use crate::scenario::{Scenario, ScenarioRef};
use crate::solver::Direction;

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

    /// The valve's scales in the whole chain (docs/numerics.md, "Tolerances"): there the valve
    /// is the vehicle's actuator, and what the chain needs of it is the sump pressure to ten
    /// pascals (at `simulation.atol` = 1e-6; the static band is 7 kPa, the working range 50 to
    /// 200 kPa) and the air it lets through, not the spool's path: the chamber's pressure is a
    /// hundred times looser than at the valve and brake levels, where it is the result, and the
    /// spool's position and velocity choose no steps at all. The spool is the chain's fastest
    /// part (its time constant ~12 ms against the 0.1 s samples and the chamber's 0.1–1 s); its
    /// local error reaches the chain only through the port areas, that is through the air
    /// masses and the pressure, which are weighed, and TR-BDF2 (L-stable) damps what it does
    /// not resolve. The coach on the pass: 41 597 → 22 977 steps, its speed within 2e-3 km/h and
    /// its sump pressure within 80 Pa of a run a hundred times tighter (tests/chain_tolerances.rs).
    pub const CHAIN_ATOL_SCALE: ValveState<f64> = ValveState {
        spool_position_m: f64::INFINITY,
        spool_velocity_m_s: f64::INFINITY,
        chamber_pressure_pa: 1e7,
        ..Self::ATOL_SCALE
    };

    /// The valve's scales in the chain under Radau IIA (`simulation.method = "radau5"`): the
    /// spool weighed as at the valve level. Left out, Radau IIA's long steps (order 5, a whole
    /// 0.1 s sample at a time) step over the ports' openings that TR-BDF2's shorter ones resolve
    /// through the air masses: measured on the first 300 s against rtol = atol = 1e-8, the coach's
    /// sump pressure 7.2 kPa and its torque 139 N m off at the onset of braking at 75 s, the 40 t
    /// truck's 11.8 kPa and 102 N m; weighed, 21 Pa and 0.85 N m, 301 Pa and 1.45 N m
    /// (docs/numerics.md, "Tolerances").
    pub const CHAIN_ATOL_SCALE_RADAU: ValveState<f64> = ValveState { chamber_pressure_pa: 1e7, ..Self::ATOL_SCALE };

    /// The chain's scales for the integrator `method` (resolved, not `auto`).
    pub fn chain_atol_scale(method: crate::solver::Method) -> ValveState<f64> {
        match method {
            crate::solver::Method::Radau5 => Self::CHAIN_ATOL_SCALE_RADAU,
            _ => Self::CHAIN_ATOL_SCALE,
        }
    }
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

/// The actuator: its modes and the constants its laws use, formed once.
pub struct Actuator<'a> {
    sc: ScenarioRef<'a>,
    /// The spool's mode.
    pub spool: SpoolMode,
    /// The filling's clamp mode; `None` without the oil circuit (valve level).
    pub oil: Option<OilClamp>,
    edges: Vec<f64>,
    /// The orifice law with its constants (eqs 20–21).
    flow: FlowLaw,
    /// Air mass in the chamber at t = 0 [kg].
    pub initial_air_kg: f64,
    /// Spool mode switches so far.
    pub spool_switches: u64,
    /// Switches of the filling's clamp so far.
    pub oil_switches: u64,
    /// The velocity past which a sliding spool has turned round: the integrator's absolute
    /// tolerance of the velocity [m/s] (`SpoolMode::events`).
    v_band: f64,
    /// Whether the averaged dither's friction kinks (`|v| = V_d`) are events: where the spool
    /// is weighed in the step-size control (true unless its system says otherwise; the chain
    /// under TR-BDF2 leaves the spool out, docs/numerics.md, "Tolerances").
    pub locate_kinks: bool,
    /// The ports' areas and slopes at the last spool position asked for (its bits): the
    /// Jacobian's passes all stand at the position of the evaluation before them, and the
    /// circular port's area costs an arccosine.
    ports_at: std::cell::Cell<Option<(u64, PortOpening)>>,
}

/// The supply's and the exhaust's (area [m²], slope [m]) at one spool position.
type PortOpening = ((f64, f64), (f64, f64));

/// Event slots of [`Actuator`]: the spool's, then the clamp's.
mod ev {
    /// First of the clamp's slots.
    pub const OIL0: usize = crate::pneumatics::spool::EVENTS;
    /// Slots in all.
    pub const COUNT: usize = OIL0 + crate::oil::clamp::EVENTS;
}

/// Number of event slots of the actuator.
pub const EVENT_COUNT: usize = ev::COUNT;

impl<'a> Actuator<'a> {
    /// The actuator of a scenario, with the oil circuit when `with_oil` (brake and full
    /// levels).
    pub fn new(sc: impl Into<ScenarioRef<'a>>, with_oil: bool) -> Self {
        let held = sc.into();
        let sc = &*held;
        let p0 = sc.ambient.pressure_pa + sc.initial.chamber_pressure_gauge_pa;
        let v0 = chamber_volume(sc, with_oil, initial_oil_level(sc));
        let initial_air_kg = p0 * v0 / (sc.air.gas_constant_j_kg_k * sc.air.temperature_k);
        let (edges, flow) = (spool::edges(&sc.valve), sc.air.flow_law());
        let v_band = sc.simulation.solver.atol * ValveState::<f64>::ATOL_SCALE.spool_velocity_m_s;
        Self {
            sc: held,
            spool: SpoolMode::Stuck,
            oil: with_oil.then_some(OilClamp::Free),
            edges,
            flow,
            initial_air_kg,
            spool_switches: 0,
            oil_switches: 0,
            v_band,
            locate_kinks: true,
            ports_at: std::cell::Cell::new(None),
        }
    }

    /// The scenario it belongs to.
    pub fn scenario(&self) -> &Scenario {
        &self.sc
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
            SpoolMode::AtStop(s) if -s * drive > SpoolMode::holding_friction(&self.sc.valve) => {
                SpoolMode::leaving_stop(s, &self.sc.valve)
            }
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

    /// Whether no rate reads the coil-current state: a coil without lag
    /// (`valve.coil_time_constant_s = 0`) drives the spool with the command itself, and the
    /// state's rate is zero ([`Self::evaluate_with`]): its column of the Jacobian is zero.
    pub fn coil_is_inert(&self) -> bool {
        self.sc.valve.coil_time_constant_s <= 0.0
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
        let (supply, exhaust) = self.ports(x.re());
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

    /// The supply's and the exhaust's area and slope at spool position `x` [m], kept for the
    /// next call at the same position (the same numbers: a pure function of `x`).
    fn ports(&self, x: f64) -> PortOpening {
        match self.ports_at.get() {
            Some((bits, opening)) if bits == x.to_bits() => opening,
            _ => {
                let ports = &self.sc.valve.ports;
                let opening = (ports.area_and_slope(x), ports.area_and_slope(-x));
                self.ports_at.set(Some((x.to_bits(), opening)));
                opening
            }
        }
    }

    /// The event functions of an evaluation `e` at state `st`, into `g[..EVENT_COUNT]`.
    pub fn events_of(&self, e: &ValveEval<f64>, st: &ValveState<f64>, g: &mut [f64]) {
        let x = (st.spool_position_m, st.spool_velocity_m_s);
        let (valve, kinks) = (&self.sc.valve, self.locate_kinks);
        self.spool.events(valve, &self.edges, x, e.drive_force_n, self.v_band, kinks, &mut g[..spool::EVENTS]);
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
