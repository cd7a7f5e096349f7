//! The spool's friction and end stops as modes and events (docs/physics.md §4, eq 19).
//!
//! A Karnopp model whose switches are solver events, so that no step straddles one:
//! - **stuck**: ẋ = 0 exactly while the driving force (coil, springs, feedback) stays within
//!   ±F_coulomb; it slips when |F_drive| reaches F_coulomb;
//! - **sliding** in direction s: `M_s·v̇ = F_drive − c_s·v − s·F_coulomb`; it sticks when the
//!   velocity passes through zero with |F_drive| ≤ F_coulomb, or turns round;
//! - **at a stop** on side s (x = s·x_max): held until the net force pulls it away;
//! - **riding the dither** (an averaged dither, pneumatics::dither): never stuck,
//!   `M_s·v̇ = F_drive − c_s·v − F̄(v)` with the averaged friction `F̄`; the end stops are
//!   its events, and the kinks of `F̄` at `|v| = V_d` too where the spool is weighed in the
//!   step-size control (the valve and brake levels; docs/numerics.md, "Tolerances").
//!
//! The port edges, where the area law has a kink in slope or curvature, are events too.

use super::valve::ValveParams;
use crate::real::{c, Real};
use crate::solver::Direction;

/// The spool's friction / end-stop mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpoolMode {
    /// Held by static friction.
    Stuck,
    /// Moving; the sign of the velocity (+1 or −1), which sets the friction's direction.
    Sliding(f64),
    /// Against the end stop on this side (+1 or −1).
    AtStop(f64),
    /// Moving on the dither's averaged friction (no stiction), with the dither's velocity
    /// amplitude V_d [m/s] (formed once, at the mode's start).
    Dithered(f64),
}

/// Number of event slots the spool uses.
pub const EVENTS: usize = 8;

/// Event slots (their meaning depends on the mode).
pub mod slot {
    /// Stuck: the driving force exceeds +F_c. AtStop(s): the force pulls the spool away.
    pub const SLIP_UP: usize = 0;
    /// Stuck: the driving force exceeds −F_c.
    pub const SLIP_DOWN: usize = 1;
    /// Sliding: the velocity passes through zero.
    pub const VELOCITY_ZERO: usize = 2;
    /// Sliding: the spool reaches the end stop.
    pub const END_STOP: usize = 3;
    /// First of the four port-edge slots.
    pub const EDGE0: usize = 4;
}

/// The tiny offsets that make a switching function start strictly on its "before" side.
const F_EPS: f64 = 1e-12;
const V_EPS: f64 = 1e-12;

impl SpoolMode {
    /// −2, −1, 0, 1, 2 for the output column `spool_mode`.
    pub fn code(self) -> f64 {
        match self {
            SpoolMode::Stuck => 0.0,
            SpoolMode::Sliding(s) => s,
            SpoolMode::AtStop(s) => 2.0 * s,
            SpoolMode::Dithered(_) => 3.0,
        }
    }

    /// The mode that holds at zero velocity: stuck if the driving force is within the
    /// friction, else sliding in its direction.
    pub fn at_rest(drive: f64, valve: &ValveParams) -> Self {
        if let Some(v_d) = valve.averaged_dither() {
            SpoolMode::Dithered(v_d)
        } else if drive.abs() <= valve.coulomb_friction_n {
            SpoolMode::Stuck
        } else {
            SpoolMode::Sliding(drive.signum())
        }
    }

    /// `(dx/dt, dv/dt)` of the spool (eq 19) in this mode.
    pub fn rates<D: Real>(self, valve: &ValveParams, v: D, drive: D) -> (D, D) {
        match self {
            SpoolMode::Sliding(s) => (
                v,
                (drive - v * valve.viscous_friction_n_s_m - c::<D>(s * valve.coulomb_friction_n))
                    * (1.0 / valve.spool_mass_kg),
            ),
            SpoolMode::Dithered(v_d) => {
                let friction = super::dither::averaged_friction(v, valve.coulomb_friction_n, v_d);
                (v, (drive - v * valve.viscous_friction_n_s_m - friction) * (1.0 / valve.spool_mass_kg))
            }
            SpoolMode::Stuck | SpoolMode::AtStop(_) => (c(0.0), c(0.0)),
        }
    }

    /// The friction that holds a spool at a stop: none under an averaged dither (it rides
    /// off as soon as the net force pulls it away), `F_c` otherwise.
    pub fn holding_friction(valve: &ValveParams) -> f64 {
        if valve.averaged_dither().is_some() {
            0.0
        } else {
            valve.coulomb_friction_n
        }
    }

    /// The mode of a spool leaving the stop on side `s`: riding the dither, or sliding away.
    pub fn leaving_stop(s: f64, valve: &ValveParams) -> Self {
        valve.averaged_dither().map_or(SpoolMode::Sliding(-s), SpoolMode::Dithered)
    }

    /// Writes the event functions to `g[..EVENTS]` (−1 in unused slots). A sliding spool
    /// turns round when its velocity passes `−s·v_band`: the integrator's absolute tolerance
    /// of the velocity (at least 1e-12 m/s). A band below that resolves noise, not motion:
    /// a spool set sliding at rest with a drive a hair above the friction (`at_rest`) could
    /// otherwise "turn round" in its first step by an error of 1e-12 m/s, be set sliding the
    /// same way again, and repeat at one instant (600 000 events of a valve staircase).
    /// `(x, v)` is the spool's position and velocity. `kinks`: whether the averaged
    /// friction's kinks at `|v| = V_d` are events (where the spool is weighed in the step-size
    /// control); its slope is infinite on their inside, but `F̄` is continuous, and a step
    /// that straddles one is held to its error like any other.
    #[allow(clippy::too_many_arguments)]
    pub fn events(
        self,
        valve: &ValveParams,
        edges: &[f64],
        (x, v): (f64, f64),
        drive: f64,
        v_band: f64,
        kinks: bool,
        g: &mut [f64],
    ) {
        let fc = valve.coulomb_friction_n;
        g[..EVENTS].iter_mut().for_each(|x| *x = -1.0);
        match self {
            SpoolMode::Stuck => {
                g[slot::SLIP_UP] = drive - fc - F_EPS;
                g[slot::SLIP_DOWN] = -drive - fc - F_EPS;
            }
            SpoolMode::AtStop(s) => g[slot::SLIP_UP] = -s * drive - Self::holding_friction(valve) - F_EPS,
            // Riding the dither: the stops (slots 0 and 1, rising), the friction's kinks where
            // |v| leaves V_d (slot 2, falling) and returns inside it (slot 3, rising).
            SpoolMode::Dithered(v_d) => {
                g[slot::SLIP_UP] = x - valve.max_stroke_m;
                g[slot::SLIP_DOWN] = -x - valve.max_stroke_m;
                if kinks {
                    g[slot::VELOCITY_ZERO] = v_d - v.abs();
                    g[slot::END_STOP] = v_d - v.abs();
                }
                for (k, edge) in edges.iter().enumerate() {
                    g[slot::EDGE0 + k] = x - edge;
                }
            }
            SpoolMode::Sliding(s) => {
                g[slot::VELOCITY_ZERO] = s * v + v_band.max(V_EPS);
                g[slot::END_STOP] = s * x - valve.max_stroke_m;
                for (k, edge) in edges.iter().enumerate() {
                    g[slot::EDGE0 + k] = x - edge;
                }
            }
        }
    }

    /// Which crossings of slot `i` count.
    pub fn direction(i: usize) -> Direction {
        match i {
            slot::VELOCITY_ZERO => Direction::Falling,
            i if i >= slot::EDGE0 => Direction::Either,
            _ => Direction::Rising,
        }
    }

    /// The mode after event slot `i`, with the position and velocity put on it (a stopped
    /// spool has v = 0; at a stop x = ±x_max).
    pub fn fire(self, i: usize, valve: &ValveParams, x: &mut f64, v: &mut f64, drive: f64) -> Self {
        match (self, i) {
            (SpoolMode::Stuck, slot::SLIP_UP) => SpoolMode::Sliding(1.0),
            (SpoolMode::Stuck, slot::SLIP_DOWN) => SpoolMode::Sliding(-1.0),
            (SpoolMode::AtStop(s), slot::SLIP_UP) => Self::leaving_stop(s, valve),
            (SpoolMode::Dithered(v_d), slot::SLIP_UP | slot::SLIP_DOWN) => {
                let s = if i == slot::SLIP_UP { 1.0 } else { -1.0 };
                *x = s * valve.max_stroke_m;
                *v = 0.0;
                if -s * drive > 0.0 {
                    SpoolMode::Dithered(v_d)
                } else {
                    SpoolMode::AtStop(s)
                }
            }
            (SpoolMode::Sliding(_), slot::VELOCITY_ZERO) => {
                *v = 0.0;
                SpoolMode::at_rest(drive, valve)
            }
            (SpoolMode::Sliding(s), slot::END_STOP) => {
                *x = s * valve.max_stroke_m;
                *v = 0.0;
                if -s * drive > valve.coulomb_friction_n {
                    SpoolMode::Sliding(-s)
                } else {
                    SpoolMode::AtStop(s)
                }
            }
            (mode, _) => mode, // a port edge: restart only
        }
    }
}

/// The port edges of the valve's area law (no edges for a table).
pub fn edges(valve: &ValveParams) -> Vec<f64> {
    let g = &valve.ports;
    match g.shape {
        super::PortShape::Table { .. } => vec![],
        _ => {
            let (a, b) = (g.opening_position(), g.full_position());
            vec![a, b, -a, -b]
        }
    }
}
