//! A **driveline part**: a component that loads the propeller shaft, owns named states, and
//! sends heat into the coolant (docs/architecture.md, "Adding a component").
//!
//! The full level is a composition of the vehicle, the actuator, the retarder, the coolant,
//! the service brakes, the control unit, and one part `P` ([`NoPart`] by default).
//! Everything the level needs from a part follows from this trait:
//!
//! - its continuous state `P::State<T>` (a [`named_state!`](crate::named_state) struct: its
//!   packing, names and units), placed among the level's step-controlled states, with its
//!   names prefixed by [`DrivelinePart::PREFIX`];
//! - its rates and its load from the [`Port`] it sees (speeds, gear, coolant temperature):
//!   a braking torque at the propeller shaft `T_P` and a heat flow into the coolant `Q_P`;
//! - its output columns;
//! - its diagnostic integrals `P::Integrals<T>` (passive: after every step-controlled state
//!   of the level, outside the step control) and its energy [`Audit`] from them:
//!   `E_P = ∫ T_P·ω_p dt`, the work it takes from the driveline (one more sink of the
//!   vehicle's energy closure), and `Q_P,cool = ∫ Q_P dt` (one more source of the coolant's
//!   heat balance). A part that stores heat in its own states closes its own balance
//!   `E_P = Q_P,cool + (heat it keeps and loses)`; [`PartEnergy`] are the usual integrals.
//!
//! - its modes and events: its discrete state lives in the part's value itself (a stage, a
//!   cut-out); its [`DrivelinePart::EVENTS`] event functions are located on the solver's
//!   dense output like the level's own, and [`DrivelinePart::fire`] switches its modes (and
//!   may reset its states) when one crosses zero.
//!
//! **More than one part**: a pair `(A, B)` of parts is a part (their states, integrals,
//! events and columns one after the other, each with its own prefix; their loads summed), so
//! `(A, (B, C))` composes three.
//!
//! The vehicle's balance (eq V1) takes the sum of the propeller-shaft torques
//! `T_ret + T_drag + T_P`; the final drive's loss `(1/η_fd − 1)·(T_ret + T_drag + T_P)·ω_p`
//! includes it (docs/physics.md §1).

use crate::real::Real;
use crate::sim::layout::Layout;
use crate::solver::Direction;
use std::fmt::Debug;

/// What a part sees of the rest of the composition at one instant (`D`: f64 or dual).
#[derive(Debug, Clone, Copy)]
pub struct Port<D> {
    /// Simulated time t [s].
    pub time_s: f64,
    /// Vehicle speed v [m/s], forward positive.
    pub speed_m_s: D,
    /// Propeller-shaft speed ω_p = v·i_fd/r [rad/s].
    pub propshaft_speed_rad_s: D,
    /// Engaged gear (1-based; 0 = neutral: the driveline is open).
    pub gear: usize,
    /// Engine speed per propeller-shaft speed, the engaged gear's ratio (0 in neutral) [-].
    pub gear_ratio: f64,
    /// Coolant temperature [K].
    pub coolant_temperature_k: D,
    /// Ambient air temperature [°C].
    pub ambient_temperature_c: f64,
    /// The control unit's command to the engine brake: the fraction of its full-stage torque
    /// (a stage's, 0 when off) [-], held between samples.
    pub engine_brake_command: f64,
    /// The retarder's braking power P_ret = T_ret·ω_p [W].
    pub retarder_power_w: D,
    /// The control unit's oil derate factor f_oil, held between samples (1 without an oil
    /// protection) [-].
    pub oil_derate_factor: f64,
}

/// A part's load on the composition at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Load<D> {
    /// Braking torque at the propeller shaft T_P [N m], positive braking.
    pub propshaft_torque_nm: D,
    /// Heat into the coolant Q_P [W].
    pub coolant_heat_w: D,
}

/// A part's evaluation at one instant: its load, its states' rates, its integrals' rates.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation<D, S, I> {
    /// Its load on the composition.
    pub load: Load<D>,
    /// d/dt of its step-controlled state.
    pub rate: S,
    /// d/dt of its diagnostic integrals.
    pub integral_rate: I,
}

/// A part's energy audit at the end of a run [J]: what the level's closures add for it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Audit {
    /// Work it took from the driveline, ∫ T_P·ω_p dt: a sink of the vehicle's energy.
    pub shaft_work_j: f64,
    /// Heat it gave the coolant, ∫ Q_P dt: a source of the coolant's heat balance.
    pub coolant_heat_j: f64,
}

/// A component on the driveline (see the module's documentation for the contract).
pub trait DrivelinePart: Clone + Debug + PartialEq {
    /// Its continuous state (step-controlled: temperatures, lags), generic over the number.
    type State<T: Copy + Debug + PartialEq>: Layout<T> + Copy + Debug + PartialEq;
    /// Its diagnostic integrals (energies, heats: passive, outside the step control; no rate
    /// may depend on them).
    type Integrals<T: Copy + Debug + PartialEq>: Layout<T> + Copy + Debug + PartialEq;
    /// Prefix of its state names and columns (`"shaft_drag_"`).
    const PREFIX: &'static str;
    /// Whether it is a part at all (false only for [`NoPart`]: no columns, no audit).
    const FITTED: bool = true;
    /// The number of its event functions.
    const EVENTS: usize = 0;
    /// Whether it brakes the driveline (its level columns then start with its torque and
    /// power); a part that only carries heat (the retarder's oil) does not.
    const BRAKES: bool = true;
    /// Whether it takes the retarder's heat `P_ret` (the retarder's oil): the level then does
    /// not put `P_ret` into the coolant, the part passes on what it gives the coolant.
    const TAKES_RETARDER_HEAT: bool = false;
    /// Its state at t = 0.
    fn initial_state(&self) -> Self::State<f64>;
    /// Its integrals at t = 0 (zero).
    fn initial_integrals(&self) -> Self::Integrals<f64>;
    /// Each state's typical magnitude in its unit (its atol is `simulation.atol` times this).
    fn atol_scale(&self) -> Self::State<f64>;
    /// Its load and rates at `port`, in state `st`.
    fn evaluate<D: Real>(
        &self,
        port: &Port<D>,
        st: &Self::State<D>,
    ) -> Evaluation<D, Self::State<D>, Self::Integrals<D>>;
    /// Its energy audit from its integrals.
    fn audit(&self, integrals: &Self::Integrals<f64>) -> Audit;
    /// Its audit under its name (the prefix without its trailing `_`), one entry per member
    /// of a composition of parts that brakes: what the summary's energy shares name.
    fn named_audits(&self, integrals: &Self::Integrals<f64>) -> Vec<(String, Audit)> {
        if !Self::FITTED || !Self::BRAKES {
            return vec![];
        }
        vec![(Self::PREFIX.trim_end_matches('_').to_string(), self.audit(integrals))]
    }
    /// The retarder's oil temperature it senses in state `st` [K] (`None`: it has no oil).
    fn oil_temperature_k(&self, _st: &Self::State<f64>) -> Option<f64> {
        None
    }
    /// The braking torque at the propeller shaft it could give at `port` at full command
    /// [N m]: an endurance brake the control unit blends with the retarder (the engine brake)
    /// says so here; a passive part has none (0).
    fn capacity(&self, _port: &Port<f64>) -> f64 {
        0.0
    }
    /// Its own output columns (name with unit), after the level's columns of it (its torque,
    /// power, coolant heat, states and integrals); they depend on its type only.
    fn columns() -> Vec<String> {
        vec![]
    }
    /// The values of [`Self::columns`] at `port`, in state `st` with integrals `int`.
    fn row(&self, _port: &Port<f64>, _st: &Self::State<f64>, _int: &Self::Integrals<f64>, _out: &mut Vec<f64>) {}
    /// Its event functions at `port` in state `st` into `g` (`EVENTS` of them): a zero
    /// crossing in [`Self::event_direction`] is an event.
    fn events(&self, _port: &Port<f64>, _st: &Self::State<f64>, _g: &mut [f64]) {}
    /// The direction of its event `i`.
    fn event_direction(_i: usize) -> Direction {
        Direction::Either
    }
    /// Its event `i` fired at `port` in state `st`: switch its modes, reset `st` if it must.
    fn fire(&mut self, _i: usize, _port: &Port<f64>, _st: &mut Self::State<f64>) {}

    /// Every column the level shows of it: its torque, power and coolant heat, its states,
    /// its integrals (each name after [`Self::PREFIX`]), then [`Self::columns`].
    fn level_columns() -> Vec<String> {
        if !Self::FITTED {
            return vec![];
        }
        let loads: &[&str] =
            if Self::BRAKES { &["torque_nm", "power_w", "coolant_heat_w"] } else { &["coolant_heat_w"] };
        let mut names: Vec<String> = loads.iter().map(|n| format!("{}{n}", Self::PREFIX)).collect();
        <Self::State<f64> as Layout<f64>>::names("", Self::PREFIX, &mut names);
        <Self::Integrals<f64> as Layout<f64>>::names("", Self::PREFIX, &mut names);
        names.extend(Self::columns());
        names
    }
    /// The values of [`Self::level_columns`] at `port`, in state `st` with integrals `int`.
    fn level_row(&self, port: &Port<f64>, st: &Self::State<f64>, int: &Self::Integrals<f64>, out: &mut Vec<f64>) {
        if !Self::FITTED {
            return;
        }
        let load = self.evaluate(port, st).load;
        let torque = load.propshaft_torque_nm;
        if Self::BRAKES {
            out.extend_from_slice(&[torque, torque * port.propshaft_speed_rad_s]);
        }
        out.push(load.coolant_heat_w);
        let (ns, ni) = (<Self::State<f64> as Layout<f64>>::LEN, <Self::Integrals<f64> as Layout<f64>>::LEN);
        let at = out.len();
        out.resize(at + ns + ni, 0.0);
        let (states, integrals) = out[at..].split_at_mut(ns);
        st.write(states);
        int.write(integrals);
        self.row(port, st, int, out);
    }
}

/// A state with no scalars (a part without continuous states).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Empty<T>(std::marker::PhantomData<T>);

impl<T> Default for Empty<T> {
    fn default() -> Self {
        Self(std::marker::PhantomData)
    }
}

impl<T: Copy> Layout<T> for Empty<T> {
    const LEN: usize = 0;
    fn write(&self, _out: &mut [T]) {}
    fn read(_y: &[T]) -> Self {
        Self(std::marker::PhantomData)
    }
    fn first(&self) -> Option<T> {
        None
    }
    fn names(_field: &str, _prefix: &str, _out: &mut Vec<String>) {}
}

/// No part: the paper's configuration (no torque, no heat, no state, no column).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoPart;

impl DrivelinePart for NoPart {
    type State<T: Copy + Debug + PartialEq> = Empty<T>;
    type Integrals<T: Copy + Debug + PartialEq> = Empty<T>;
    const PREFIX: &'static str = "";
    const FITTED: bool = false;
    fn initial_state(&self) -> Empty<f64> {
        Empty::default()
    }
    fn initial_integrals(&self) -> Empty<f64> {
        Empty::default()
    }
    fn atol_scale(&self) -> Empty<f64> {
        Empty::default()
    }
    fn evaluate<D: Real>(&self, _port: &Port<D>, _st: &Empty<D>) -> Evaluation<D, Empty<D>, Empty<D>> {
        let zero = Load { propshaft_torque_nm: D::from(0.0), coolant_heat_w: D::from(0.0) };
        Evaluation { load: zero, rate: Empty::default(), integral_rate: Empty::default() }
    }
    fn audit(&self, _integrals: &Empty<f64>) -> Audit {
        Audit::default()
    }
}

crate::named_state! {
    /// The usual integrals of a part that takes work from the shaft and gives heat to the
    /// coolant (a ready-made [`DrivelinePart::Integrals`]) [J].
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    pub struct PartEnergy<T = f64> {
        /// Work taken from the driveline, ∫ T_P·ω_p dt.
        pub energy_j: T,
        /// Heat given to the coolant, ∫ Q_P dt.
        pub coolant_heat_j: T,
    }
}

impl<D: Real> PartEnergy<D> {
    /// Their rates: the part's power at the shaft and its heat into the coolant.
    pub fn rates(load: &Load<D>, omega: D) -> Self {
        Self { energy_j: load.propshaft_torque_nm * omega, coolant_heat_j: load.coolant_heat_w }
    }
}

impl PartEnergy<f64> {
    /// The audit these integrals give.
    pub fn audit(&self) -> Audit {
        Audit { shaft_work_j: self.energy_j, coolant_heat_j: self.coolant_heat_j }
    }
}

/// Declares the state of a pair of parts over one of the parts' state types (`State` or
/// `Integrals`): the first part's scalars, then the second's, each named after its own part's
/// prefix.
macro_rules! pair_state {
    ($(#[$meta:meta])* $name:ident, $assoc:ident) => {
        $(#[$meta])*
        #[derive(PartialEq)]
        pub struct $name<A: DrivelinePart, B: DrivelinePart, T: Copy + Debug + PartialEq> {
            /// The first part's.
            pub a: A::$assoc<T>,
            /// The second part's.
            pub b: B::$assoc<T>,
        }

        // By hand: a derive would ask the parts themselves to be `Copy`; their states are.
        impl<A: DrivelinePart, B: DrivelinePart, T: Copy + Debug + PartialEq> Clone for $name<A, B, T> {
            fn clone(&self) -> Self {
                *self
            }
        }
        impl<A: DrivelinePart, B: DrivelinePart, T: Copy + Debug + PartialEq> Copy for $name<A, B, T> {}

        impl<A: DrivelinePart, B: DrivelinePart, T: Copy + Debug + PartialEq> Debug for $name<A, B, T> {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.debug_struct(stringify!($name)).field("a", &self.a).field("b", &self.b).finish()
            }
        }

        impl<A: DrivelinePart, B: DrivelinePart, T: Copy + Debug + PartialEq> Layout<T> for $name<A, B, T> {
            const LEN: usize = <A::$assoc<T> as Layout<T>>::LEN + <B::$assoc<T> as Layout<T>>::LEN;
            #[inline]
            fn write(&self, out: &mut [T]) {
                let (a, b) = out.split_at_mut(<A::$assoc<T> as Layout<T>>::LEN);
                self.a.write(a);
                self.b.write(b);
            }
            #[inline]
            fn read(y: &[T]) -> Self {
                let (a, b) = y.split_at(<A::$assoc<T> as Layout<T>>::LEN);
                Self { a: <A::$assoc<T> as Layout<T>>::read(a), b: <B::$assoc<T> as Layout<T>>::read(b) }
            }
            fn first(&self) -> Option<T> {
                self.a.first().or_else(|| self.b.first())
            }
            fn names(_field: &str, prefix: &str, out: &mut Vec<String>) {
                <A::$assoc<T> as Layout<T>>::names("", &format!("{prefix}{}", A::PREFIX), out);
                <B::$assoc<T> as Layout<T>>::names("", &format!("{prefix}{}", B::PREFIX), out);
            }
        }
    };
}

pair_state!(
    /// The continuous state of a pair of parts.
    PairState,
    State
);
pair_state!(
    /// The integrals of a pair of parts.
    PairIntegrals,
    Integrals
);

/// Two parts on the same propeller shaft: both see the same port, their torques and coolant
/// heats add, their states, integrals, events and columns follow one another.
impl<A: DrivelinePart, B: DrivelinePart> DrivelinePart for (A, B) {
    type State<T: Copy + Debug + PartialEq> = PairState<A, B, T>;
    type Integrals<T: Copy + Debug + PartialEq> = PairIntegrals<A, B, T>;
    /// Each member names its own (the pair adds nothing).
    const PREFIX: &'static str = "";
    const FITTED: bool = A::FITTED || B::FITTED;
    const EVENTS: usize = A::EVENTS + B::EVENTS;
    const TAKES_RETARDER_HEAT: bool = {
        assert!(!(A::TAKES_RETARDER_HEAT && B::TAKES_RETARDER_HEAT), "only one part may take the retarder's heat");
        A::TAKES_RETARDER_HEAT || B::TAKES_RETARDER_HEAT
    };

    fn initial_state(&self) -> Self::State<f64> {
        PairState { a: self.0.initial_state(), b: self.1.initial_state() }
    }
    fn initial_integrals(&self) -> Self::Integrals<f64> {
        PairIntegrals { a: self.0.initial_integrals(), b: self.1.initial_integrals() }
    }
    fn atol_scale(&self) -> Self::State<f64> {
        PairState { a: self.0.atol_scale(), b: self.1.atol_scale() }
    }
    fn evaluate<D: Real>(
        &self,
        port: &Port<D>,
        st: &Self::State<D>,
    ) -> Evaluation<D, Self::State<D>, Self::Integrals<D>> {
        let (a, b) = (self.0.evaluate(port, &st.a), self.1.evaluate(port, &st.b));
        Evaluation {
            load: Load {
                propshaft_torque_nm: a.load.propshaft_torque_nm + b.load.propshaft_torque_nm,
                coolant_heat_w: a.load.coolant_heat_w + b.load.coolant_heat_w,
            },
            rate: PairState { a: a.rate, b: b.rate },
            integral_rate: PairIntegrals { a: a.integral_rate, b: b.integral_rate },
        }
    }
    fn audit(&self, int: &Self::Integrals<f64>) -> Audit {
        let (a, b) = (self.0.audit(&int.a), self.1.audit(&int.b));
        Audit { shaft_work_j: a.shaft_work_j + b.shaft_work_j, coolant_heat_j: a.coolant_heat_j + b.coolant_heat_j }
    }
    fn oil_temperature_k(&self, st: &Self::State<f64>) -> Option<f64> {
        self.0.oil_temperature_k(&st.a).or_else(|| self.1.oil_temperature_k(&st.b))
    }
    fn named_audits(&self, int: &Self::Integrals<f64>) -> Vec<(String, Audit)> {
        let mut a = self.0.named_audits(&int.a);
        a.extend(self.1.named_audits(&int.b));
        a
    }
    fn capacity(&self, port: &Port<f64>) -> f64 {
        self.0.capacity(port) + self.1.capacity(port)
    }
    fn events(&self, port: &Port<f64>, st: &Self::State<f64>, g: &mut [f64]) {
        let (ga, gb) = g.split_at_mut(A::EVENTS);
        self.0.events(port, &st.a, ga);
        self.1.events(port, &st.b, gb);
    }
    fn event_direction(i: usize) -> Direction {
        if i < A::EVENTS {
            A::event_direction(i)
        } else {
            B::event_direction(i - A::EVENTS)
        }
    }
    fn fire(&mut self, i: usize, port: &Port<f64>, st: &mut Self::State<f64>) {
        if i < A::EVENTS {
            self.0.fire(i, port, &mut st.a);
        } else {
            self.1.fire(i - A::EVENTS, port, &mut st.b);
        }
    }
    fn level_columns() -> Vec<String> {
        let mut c = A::level_columns();
        c.extend(B::level_columns());
        c
    }
    fn level_row(&self, port: &Port<f64>, st: &Self::State<f64>, int: &Self::Integrals<f64>, out: &mut Vec<f64>) {
        self.0.level_row(port, &st.a, &int.a, out);
        self.1.level_row(port, &st.b, &int.b, out);
    }
}
