//! The filling's limits as modes and events (docs/physics.md §5).
//!
//! The filling p is clamped to [0, p_max], p_max = min(1, V_oil/V_wc). At p_max (a full
//! circuit, or an empty sump) the circuit takes in only what it returns; at 0 it returns
//! nothing. It leaves a limit when the flows the pressures drive turn so that p moves back
//! inside.

use super::circuit::{CircuitParams, OilFlows};
use super::sump::SumpParams;
use crate::real::{c, Real};
use crate::solver::Direction;

/// The filling's clamp mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OilClamp {
    /// Between the limits.
    Free,
    /// At the largest filling (full circuit, or the sump empty).
    AtMax,
    /// Empty circuit.
    AtZero,
}

/// Number of event slots the clamp uses.
pub const EVENTS: usize = 2;

/// Free: the filling reaches its maximum. At a limit: the flows turn so that it leaves.
pub const LIMIT: usize = 0;
/// Free: the filling reaches zero.
pub const EMPTY: usize = 1;

/// Smallest net flow that counts as leaving a limit [m³/s].
pub const Q_EPS: f64 = 1e-15;

impl OilClamp {
    /// The mode at a filling with the net inflow the pressures drive.
    pub fn initial(filling: f64, p_max: f64, net: f64) -> Self {
        if filling <= 0.0 && net <= Q_EPS {
            OilClamp::AtZero
        } else if filling >= p_max && net >= -Q_EPS {
            OilClamp::AtMax
        } else {
            OilClamp::Free
        }
    }

    /// dp/dt, with the flows balanced at a limit.
    pub fn filling_rate<D: Real>(self, flows: &mut OilFlows<D>, circuit: &CircuitParams) -> D {
        match self {
            OilClamp::Free => (flows.q_in - flows.q_out) * (1.0 / circuit.circuit_volume_m3),
            OilClamp::AtMax => {
                flows.q_in = flows.q_out;
                c(0.0)
            }
            OilClamp::AtZero => {
                flows.q_out = flows.q_in;
                c(0.0)
            }
        }
    }

    /// Writes the event functions to `g[..EVENTS]` (−1 in unused slots).
    pub fn events(self, filling: f64, p_max: f64, net: f64, g: &mut [f64]) {
        g[..EVENTS].iter_mut().for_each(|x| *x = -1.0);
        match self {
            OilClamp::Free => {
                g[LIMIT] = filling - p_max;
                g[EMPTY] = filling;
            }
            OilClamp::AtMax => g[LIMIT] = -net - Q_EPS,
            OilClamp::AtZero => g[LIMIT] = net - Q_EPS,
        }
    }

    /// Which crossings of slot `i` count.
    pub fn direction(i: usize) -> Direction {
        if i == EMPTY {
            Direction::Falling
        } else {
            Direction::Rising
        }
    }

    /// The mode after slot `i`; a filling reaching a limit is snapped onto it, the same oil
    /// volume moving to the sump so that `l·b·h + p·V_wc` stays `V_oil`.
    pub fn fire(
        self,
        i: usize,
        circuit: &CircuitParams,
        sump: &SumpParams,
        filling: &mut f64,
        level: &mut f64,
    ) -> Self {
        let mut snap = |to: f64| {
            let d = *filling - to;
            *filling = to;
            *level += d * circuit.circuit_volume_m3 / sump.base_area();
        };
        match (self, i) {
            (OilClamp::Free, LIMIT) => {
                snap(circuit.max_filling(sump));
                OilClamp::AtMax
            }
            (OilClamp::Free, EMPTY) => {
                snap(0.0);
                OilClamp::AtZero
            }
            _ => OilClamp::Free,
        }
    }
}
