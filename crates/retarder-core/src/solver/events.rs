//! Event location on a step's interpolant, shared by the integrators.
//!
//! After an accepted step the event functions at its end are compared with those at its start;
//! each crossing in its direction is located by the Illinois variant of regula falsi on the
//! interpolant to ~1e-12 s (relative). The integrator stops at the earliest located time `t*`,
//! just *after* that crossing, where its event function already has its new sign.
//!
//! **Simultaneous events.** Every other event function that has also changed sign by `t*`
//! (its crossing lies within the earliest one's location tolerance, or exactly at the same
//! instant, e.g. a gear shift at a route segment's end) is reported with it, in the order of
//! their located times: [`Fired`]. Were they not, the restart at `t*` would read their new sign
//! as the starting sign and lose them. The model fires them one after the other and re-checks
//! each against its mode as changed by the earlier ones ([`still_holds`]).

use super::{Direction, OdeSystem, MAX_EVENTS};

/// The events that fired at one instant, in the order of their located crossings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fired {
    indices: [usize; MAX_EVENTS],
    count: usize,
}

impl Fired {
    /// One event.
    pub fn one(index: usize) -> Self {
        let mut indices = [0; MAX_EVENTS];
        indices[0] = index;
        Self { indices, count: 1 }
    }

    /// The event indices, earliest crossing first.
    pub fn indices(&self) -> &[usize] {
        &self.indices[..self.count]
    }

    /// The first (earliest) event.
    pub fn first(&self) -> usize {
        self.indices[0]
    }

    /// Whether event `i` is among them.
    pub fn contains(&self, i: usize) -> bool {
        self.indices().contains(&i)
    }
}

/// The events of an accepted step from `t0` to `t1` (interpolant `interp`): their values
/// `g1` at `t1` against `g`, their values at `t0`; the crossings located, if any, else `g`
/// moves on to `g1`.
pub(crate) fn step_events<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    interp: impl Fn(f64) -> [f64; N],
    t0: f64,
    t1: f64,
    g1: &[f64; MAX_EVENTS],
    g: &mut [f64; MAX_EVENTS],
) -> Option<(Fired, f64)> {
    let ne = sys.event_count();
    if ne == 0 {
        return None;
    }
    let hit = locate(sys, interp, t0, t1, &g[..ne], &g1[..ne]);
    if hit.is_none() {
        *g = *g1;
    }
    hit
}

/// Located crossings in `[t0, t1]`: the time just after the earliest, and every event that
/// has changed sign (in its direction) by then, earliest first. `None`: no crossing.
pub fn locate<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    interp: impl Fn(f64) -> [f64; N],
    t0: f64,
    t1: f64,
    g0: &[f64],
    g1: &[f64],
) -> Option<(Fired, f64)> {
    let mut gbuf = [0.0; MAX_EVENTS];
    let ne = g0.len();
    let mut located = [f64::INFINITY; MAX_EVENTS];
    let mut any = false;
    for i in 0..ne {
        let dir = sys.event_direction(i);
        if !dir.crosses(g0[i], g1[i]) {
            continue;
        }
        any = true;
        let (mut a, mut b) = (t0, t1);
        let (mut ga, mut gb) = (g0[i], g1[i]);
        let tol = 1e-12 * b.abs().max(1.0);
        let mut side = 0i32;
        for _ in 0..200 {
            if b - a <= tol {
                break;
            }
            let mut c = (a * gb - b * ga) / (gb - ga);
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            sys.events(c, &interp(c), &mut gbuf[..ne]);
            let gc = gbuf[i];
            if dir.crosses(ga, gc) || gc == 0.0 {
                b = c;
                gb = gc;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                ga = gc;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            }
        }
        located[i] = b;
    }
    if !any {
        return None;
    }
    let t_star = located[..ne].iter().copied().fold(f64::INFINITY, f64::min);
    // Which events have fired by t*: those located there, and any other whose function has
    // already turned at t* (its crossing lies inside the earliest one's bracket).
    sys.events(t_star, &interp(t_star), &mut gbuf[..ne]);
    let mut order: Vec<(f64, usize)> = (0..ne)
        .filter(|&i| located[i].is_finite())
        .filter(|&i| located[i] <= t_star || sys.event_direction(i).crosses(g0[i], gbuf[i]))
        .map(|i| (located[i], i))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut fired = Fired { indices: [0; MAX_EVENTS], count: order.len() };
    for (k, (_, i)) in order.iter().enumerate() {
        fired.indices[k] = *i;
    }
    Some((fired, t_star))
}

/// Whether event `i` (fired at `(t, y)`) still stands on the far side of its crossing in the
/// system's current mode, after earlier events of the same instant have changed that mode.
/// Events that count in either direction always do.
pub fn still_holds<const N: usize, S: OdeSystem<N>>(sys: &S, t: f64, y: &[f64; N], i: usize) -> bool {
    let mut g = [0.0; MAX_EVENTS];
    let ne = sys.event_count();
    sys.events(t, y, &mut g[..ne]);
    match sys.event_direction(i) {
        Direction::Rising => g[i] >= 0.0,
        Direction::Falling => g[i] <= 0.0,
        Direction::Either => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::solver::{Dopri5, Outcome, SolverOptions};
    use std::cell::Cell;

    /// Alarms `g_i = φ(t) − φ(c_i)` on a nonlinear clock φ (so that regula falsi does not land
    /// exactly on a crossing); an alarm is silenced (g = −1) once it has fired.
    struct Alarms {
        at: Vec<f64>,
        done: Cell<u32>,
    }
    fn phi(t: f64) -> f64 {
        t + 0.3 * (3.0 * t).sin()
    }
    impl OdeSystem<1> for Alarms {
        fn rhs(&self, _t: f64, _y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = 1.0;
        }
        fn event_count(&self) -> usize {
            self.at.len()
        }
        fn events(&self, t: f64, _y: &[f64; 1], g: &mut [f64]) {
            for (i, c) in self.at.iter().enumerate() {
                g[i] = if self.done.get() & (1 << i) != 0 { -1.0 } else { phi(t) - phi(*c) };
            }
        }
        fn event_direction(&self, _i: usize) -> Direction {
            Direction::Rising
        }
    }

    /// Runs the hybrid loop to t = 3; `all`: fire every reported event, else only the first
    /// (the behaviour before simultaneous events were handled). Returns (event, time) fired.
    fn fire_alarms(at: &[f64], all: bool) -> Vec<(usize, f64)> {
        let sys = Alarms { at: at.to_vec(), done: Cell::new(0) };
        let opts = SolverOptions {
            rtol: 1e-6,
            atol: 1e-9,
            max_step: 10.0,
            ..crate::scenario::Scenario::default().simulation.solver
        };
        let mut s = Dopri5::new(0.0, [0.0], opts);
        let mut out = vec![];
        while let Outcome::Events(f) = s.advance(&sys, 3.0, |_, _| {}).unwrap() {
            let list = if all { f.indices().to_vec() } else { vec![f.first()] };
            for i in list {
                sys.done.set(sys.done.get() | 1 << i);
                out.push((i, s.time()));
            }
            let (t, y) = (s.time(), *s.state());
            s.restart(t, y);
        }
        out
    }

    #[test]
    fn no_event_is_lost_however_close_they_are() {
        for gap in [0.0, 1e-15, 1e-14, 1e-13, 1e-12, 1e-9] {
            let at = [1.0, 1.0 + gap, 1.0 + 2.0 * gap, 2.0];
            let fired = fire_alarms(&at, true);
            let mut which: Vec<usize> = fired.iter().map(|f| f.0).collect();
            which.sort();
            assert_eq!(which, vec![0, 1, 2, 3], "gap {gap}: fired {fired:?}");
            for (i, t) in &fired {
                assert!((t - at[*i]).abs() < 1e-9, "gap {gap}: event {i} at {t}, due {}", at[*i]);
            }
        }
        // Firing only the first event of an instant loses the others when they lie inside its
        // location tolerance: the case this module handles.
        let lost = [0.0, 1e-15, 1e-14]
            .iter()
            .any(|&gap| fire_alarms(&[1.0, 1.0 + gap, 1.0 + 2.0 * gap, 2.0], false).len() < 4);
        assert!(lost, "the test does not exercise coincident events");
    }

    /// Three clocks `g_i = t − c_i`: two crossing within 1e-13 s of each other, one 1e-9 s later.
    struct Clocks([f64; 3]);
    impl OdeSystem<1> for Clocks {
        fn rhs(&self, _t: f64, _y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = 1.0;
        }
        fn event_count(&self) -> usize {
            3
        }
        fn events(&self, t: f64, _y: &[f64; 1], g: &mut [f64]) {
            for (gi, c) in g.iter_mut().zip(&self.0) {
                *gi = t - c;
            }
        }
        fn event_direction(&self, _i: usize) -> Direction {
            Direction::Rising
        }
    }

    #[test]
    fn exactly_simultaneous_crossings_fire_together() {
        let sys = Clocks([0.5, 0.5, 3.0]);
        let (fired, t) = locate(&sys, |t| [t], 0.0, 1.0, &[-0.5, -0.5, -3.0], &[0.5, 0.5, -2.0]).unwrap();
        assert_eq!(fired.indices(), &[0, 1]);
        assert!((t - 0.5).abs() < 1e-11);
    }
}
