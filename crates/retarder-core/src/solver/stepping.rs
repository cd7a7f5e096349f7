//! The step loop the integrators share (docs/numerics.md): each method supplies only its
//! attempt of one step; the loop chooses the step towards the stop, locates events on the
//! accepted step's interpolant, hands the step to the driver and pauses when asked.
//!
//! ```text
//! derivative at (t, y) if stale; weights; the method's first or restart step size
//! while t < t_stop:
//!     h = next_step(t, h_proposed, t_stop)          clipped to max_step, onto t_stop
//!     attempt(h) → rejected (the method proposed a smaller h) | accepted (interpolant, y₁, f₁, g₁)
//!     accepted: an event on [t, t + h] → cut there, hand over, return Events
//!               else hand over, move to (t + h, y₁, f₁), pause if asked
//! ```

use super::events::step_events;
use super::{derivative_at, next_step, Interpolant, OdeSystem, Outcome, SolverError, SolverOptions, SolverStats};
use super::{StepControl, Weights, MAX_EVENTS};

/// What every one-step method keeps between calls.
#[derive(Debug, Clone)]
pub(crate) struct Core<const N: usize> {
    /// Current time [s].
    pub t: f64,
    /// Current state.
    pub y: [f64; N],
    /// f(t, y), when `f_valid`.
    pub f: [f64; N],
    /// Whether `f` is the derivative at `(t, y)` (false after a restart or an event).
    pub f_valid: bool,
    /// The next step's proposed size [s] (0: not yet chosen).
    pub h: f64,
    /// Tolerances and limits.
    pub opts: SolverOptions,
    /// Work counters.
    pub stats: SolverStats,
    /// The end of the last accepted attempt (written by the method, in place): its time,
    /// state, derivative and event functions.
    pub t_new: f64,
    /// The state at `t_new`.
    pub y_new: [f64; N],
    /// f(t_new, y_new).
    pub f_new: [f64; N],
    /// The event functions at `(t_new, y_new)`.
    pub g1: [f64; MAX_EVENTS],
}

impl<const N: usize> Core<N> {
    /// At `(t0, y0)`, nothing computed yet.
    pub fn new(t0: f64, y0: [f64; N], opts: SolverOptions) -> Self {
        Self {
            t: t0,
            y: y0,
            f: [0.0; N],
            f_valid: false,
            h: 0.0,
            opts,
            stats: SolverStats::default(),
            t_new: t0,
            y_new: y0,
            f_new: [0.0; N],
            g1: [0.0; MAX_EVENTS],
        }
    }

    /// Restarts at `(t, y)` after a discrete change: the stored derivative is dropped, the
    /// step size kept.
    pub fn restart(&mut self, t: f64, y: [f64; N]) {
        self.t = t;
        self.y = y;
        self.f_valid = false;
        self.stats.restarts += 1;
    }
}

impl<const N: usize> Core<N> {
    /// The first step of an implicit method, `h₀ = scale/‖f‖` within the span and
    /// `max_step`, or after a restart the local estimate for a method of order `order`
    /// (`restart_step`); otherwise the step proposed last.
    pub fn implicit_begin<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        w: &Weights<N>,
        t_stop: f64,
        scale: f64,
        order: i32,
        restarted: bool,
    ) {
        if self.h <= 0.0 {
            let d1 = w.norm(&self.f, &self.y, &self.y).max(1e-10);
            self.h = (scale / d1).min(t_stop - self.t).min(self.opts.max_step).max(1e-10);
        } else if restarted {
            self.h = super::restart_step(sys, w, self.t, &self.y, &self.f, order, self.h, &mut self.stats);
        }
    }
}

/// One attempt's result.
pub(crate) enum Attempt {
    /// The step failed its error test or its iteration; the method set the next `h`.
    Rejected,
    /// The step passed: the method wrote its interpolant on `[t, t_new]` into its own storage
    /// ([`StepMethod::accepted`]) and its end (`t_new`, `y_new`, `f_new`, the events `g1`)
    /// into the [`Core`]: a step's arrays are written once, not moved at every hand-over.
    Accepted,
}

/// A one-step method: its attempt of a step of size `h` from `core`'s `(t, y, f)`.
pub(crate) trait StepMethod<const N: usize> {
    /// The interpolant of an accepted step.
    type Step: Interpolant<N>;
    /// The shared state.
    fn core(&mut self) -> &mut Core<N>;
    /// The shared state and the interpolant of the last accepted attempt.
    fn accepted(&mut self) -> (&mut Core<N>, &Self::Step);
    /// Before the first attempt of a call (`core.f` is valid): the first step size, or the
    /// step after a restart.
    fn begin<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, t_stop: f64);
    /// An event cut the last accepted step short (the state moved to the event).
    fn cut(&mut self) {}
    /// One attempt of a step of size `h`; sets `core.h` to the next proposal either way.
    fn attempt<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, h: f64, ne: usize) -> Result<Attempt, SolverError>;
}

/// Integrates towards `t_stop` with method `m`, calling `on_step(step, t_end)` for each
/// accepted step (`t_end`: the step's end, or the event that cuts it); an `on_step` that asks
/// to pause ends the call after that step ([`Outcome::Paused`]).
pub(crate) fn advance<const N: usize, M, S, R>(
    m: &mut M,
    sys: &S,
    t_stop: f64,
    mut on_step: impl FnMut(&M::Step, f64) -> R,
) -> Result<Outcome, SolverError>
where
    M: StepMethod<N>,
    S: OdeSystem<N>,
    R: StepControl,
{
    let ne = sys.event_count();
    let mut g0 = [0.0; MAX_EVENTS];
    let c = m.core();
    // The event functions at the start, with the derivative if it is stale (one evaluation).
    if c.f_valid {
        sys.events(c.t, &c.y, &mut g0[..ne]);
    } else {
        derivative_at(sys, c.t, &c.y, &mut c.f, &mut g0[..ne], &mut c.stats)?;
        c.f_valid = true;
    }
    let w = Weights::new(sys, &c.opts);
    m.begin(sys, &w, t_stop);
    loop {
        let c = m.core();
        if c.t >= t_stop {
            break;
        }
        let Some(h) = next_step(&c.opts, &c.stats, c.t, c.h, t_stop, &c.y, sys.state_names())? else {
            c.t = t_stop;
            break;
        };
        let Attempt::Accepted = m.attempt(sys, &w, h, ne)? else {
            continue;
        };
        let (c, step) = m.accepted();
        let t_new = c.t_new;
        if let Some((fired, te)) = step_events(sys, |tt| step.eval(tt), c.t, t_new, &c.g1, &mut g0) {
            on_step(step, te);
            c.t = te;
            c.y = step.eval(te);
            c.f_valid = false;
            c.stats.events += fired.indices().len() as u64;
            m.cut();
            return Ok(Outcome::Events(fired));
        }
        let pause = on_step(step, t_new).pause();
        c.t = if t_new >= t_stop { t_stop } else { t_new };
        c.y = c.y_new;
        c.f = c.f_new;
        if pause && c.t < t_stop {
            return Ok(Outcome::Paused);
        }
    }
    Ok(Outcome::Reached)
}
