//! Numerical integration (see `docs/numerics.md`).
//!
//! [`Dopri5`] is an explicit Dormand–Prince 5(4) pair (Dormand & Prince 1980; Hairer,
//! Nørsett & Wanner, *Solving ODEs I*, §II.4–II.6) with FSAL, PI step-size control, Hairer's
//! 4th-order dense output and event location on the dense output. The simulation drives it
//! as a hybrid system: integrate until a time stop or an event, change the discrete mode,
//! restart.

pub mod dopri;
pub mod error;
pub mod events;
pub mod linalg;
pub mod radau5;
pub(crate) mod stepping;
#[cfg(test)]
mod test_problems;
pub mod trbdf2;

pub use dopri::{DenseStep, Dopri5, Outcome};
pub use error::{NamedState, SolverError};
pub use events::{still_holds, Fired};
pub use radau5::Radau5;
use serde::Serialize;
pub use trbdf2::TrBdf2;

/// The continuous part of a model, `dy/dt = f(t, y)`, with event functions `g_i(t, y)`
/// whose zero crossings end a step.
pub trait OdeSystem<const N: usize> {
    /// Right-hand side `dy/dt = f(t, y)`.
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]);
    /// The name of each state (with its unit), for error messages; empty: `y[i]`.
    fn state_names(&self) -> &[&'static str] {
        &[]
    }
    /// How many trailing states are *passive*: diagnostic integrals (energies, heats) on
    /// which no rate depends. An implicit method solves only the leading states and gets
    /// these from their rates (their Jacobian columns are zero).
    fn passive_tail(&self) -> usize {
        0
    }
    /// Each state's absolute tolerance as a multiple of `simulation.atol`: its typical
    /// magnitude in its own unit (Pa, kg and m/s are not one scale). `f64::INFINITY` leaves a
    /// state out of the step-size control: a diagnostic integral (an energy) is integrated
    /// along but does not choose the steps.
    fn atol_scale(&self) -> [f64; N] {
        [1.0; N]
    }
    /// Number of event functions (at most [`MAX_EVENTS`]).
    fn event_count(&self) -> usize {
        0
    }
    /// Values of the event functions at `(t, y)`, written to `g[..event_count()]`.
    fn events(&self, _t: f64, _y: &[f64; N], _g: &mut [f64]) {}
    /// [`OdeSystem::rhs`] and [`OdeSystem::events`] at one point (after an accepted step);
    /// a model whose events need its evaluation overrides it to evaluate once.
    fn rhs_and_events(&self, t: f64, y: &[f64; N], dy: &mut [f64; N], g: &mut [f64]) {
        self.rhs(t, y, dy);
        self.events(t, y, g);
    }
    /// Which crossings of event `i` count.
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Either
    }
    /// The Jacobian `∂f/∂y` at `(t, y)`, row-major (`jac[i][j] = ∂f_i/∂y_j`). The default is
    /// a forward difference; models override it with forward-mode AD.
    fn jacobian(&self, t: f64, y: &[f64; N], jac: &mut [[f64; N]; N]) {
        let mut f0 = [0.0; N];
        self.rhs(t, y, &mut f0);
        for j in 0..N {
            let h = 1e-7 * y[j].abs().max(1e-6);
            let mut yp = *y;
            yp[j] += h;
            let mut f1 = [0.0; N];
            self.rhs(t, &yp, &mut f1);
            for i in 0..N {
                jac[i][j] = (f1[i] - f0[i]) / h;
            }
        }
    }
}

/// One accepted step's interpolant on `[t0, t0 + h]`.
pub trait Interpolant<const N: usize> {
    /// The interpolated state at `t` within the step.
    fn eval(&self, t: f64) -> [f64; N];
}

/// What the hybrid driver (`sim::hybrid`) needs of an integrator: advance to a stop or an
/// event, dense output of each step, restart after a discrete change. Dormand–Prince 5(4)
/// and TR-BDF2 implement it; `simulation.method` chooses.
pub trait Integrator<const N: usize>: Sized {
    /// The interpolant of one accepted step.
    type Step: Interpolant<N> + Copy;
    /// An integrator at `(t0, y0)`.
    fn start(t0: f64, y0: [f64; N], opts: SolverOptions) -> Self;
    /// Current time [s].
    fn now(&self) -> f64;
    /// Current state.
    fn current(&self) -> &[f64; N];
    /// Restarts at `(t, y)` after a discrete change.
    fn reset(&mut self, t: f64, y: [f64; N]);
    /// Restarts at `(t, y)` after the inputs jumped with every mode unchanged (a controller's
    /// sample): the derivative is dropped; an implicit method may keep its Jacobian.
    fn resume(&mut self, t: f64, y: [f64; N]) {
        self.reset(t, y)
    }
    /// Work counters so far.
    fn work(&self) -> SolverStats;
    /// Integrates towards `t_stop`, calling `on_step(step, t_end)` for each accepted step
    /// (`t_end`: where its valid part ends, the step's end or an event); an `on_step` that
    /// returns `true` pauses the integration after that step ([`Outcome::Paused`]).
    fn step_to<S: OdeSystem<N>, R: StepControl, F: FnMut(&Self::Step, f64) -> R>(
        &mut self,
        sys: &S,
        t_stop: f64,
        on_step: F,
    ) -> Result<Outcome, SolverError>;
}

/// What an integrator's `on_step` callback returns: `()` goes on, `true` pauses after the
/// step (a co-simulation host's communication point lies within it).
pub trait StepControl {
    /// Whether to pause after this step.
    fn pause(&self) -> bool;
}

impl StepControl for () {
    fn pause(&self) -> bool {
        false
    }
}

impl StepControl for bool {
    fn pause(&self) -> bool {
        *self
    }
}

/// Implements [`Interpolant`] for a step type with an inherent `eval`; for an integrator with
/// inherent `new` and `restart`, a [`stepping::Core`] in field `c` and a
/// [`stepping::StepMethod`], its `time`, `state`, `stats` and `advance` (the shared step loop)
/// and its [`Integrator`]: the three integrators share this one adapter.
macro_rules! one_step_integrator {
    ($integrator:ident, $step:ident) => {
        impl<const N: usize> $integrator<N> {
            /// Current time [s].
            pub fn time(&self) -> f64 {
                self.c.t
            }

            /// Current state.
            pub fn state(&self) -> &[f64; N] {
                &self.c.y
            }

            /// Work counters so far.
            pub fn stats(&self) -> SolverStats {
                self.c.stats
            }

            /// Integrates towards `t_stop`, calling `on_step(step, t_end)` for each accepted
            /// step (`t_end`: where its valid part ends, the step's end or an event); an
            /// `on_step` that asks to pause ([`StepControl`]) ends the call after that step
            /// ([`Outcome::Paused`]), and the next call goes on as if uninterrupted.
            pub fn advance<S: OdeSystem<N>, R: $crate::solver::StepControl>(
                &mut self,
                sys: &S,
                t_stop: f64,
                on_step: impl FnMut(&$step<N>, f64) -> R,
            ) -> Result<$crate::solver::Outcome, SolverError> {
                $crate::solver::stepping::advance(self, sys, t_stop, on_step)
            }
        }

        impl<const N: usize> $crate::solver::Interpolant<N> for $step<N> {
            #[inline]
            fn eval(&self, t: f64) -> [f64; N] {
                $step::eval(self, t)
            }
        }

        impl<const N: usize> $crate::solver::Integrator<N> for $integrator<N> {
            type Step = $step<N>;
            fn start(t0: f64, y0: [f64; N], opts: SolverOptions) -> Self {
                Self::new(t0, y0, opts)
            }
            fn now(&self) -> f64 {
                self.time()
            }
            fn current(&self) -> &[f64; N] {
                self.state()
            }
            fn reset(&mut self, t: f64, y: [f64; N]) {
                self.restart(t, y)
            }
            fn resume(&mut self, t: f64, y: [f64; N]) {
                self.resume(t, y)
            }
            fn work(&self) -> SolverStats {
                self.stats()
            }
            fn step_to<S: OdeSystem<N>, R: $crate::solver::StepControl, F: FnMut(&Self::Step, f64) -> R>(
                &mut self,
                sys: &S,
                t_stop: f64,
                on_step: F,
            ) -> Result<$crate::solver::Outcome, SolverError> {
                self.advance(sys, t_stop, on_step)
            }
        }
    };
}
pub(crate) use one_step_integrator;

/// Which integrator a run uses (`simulation.method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The level's own choice: Dormand–Prince for the vehicle level, Radau IIA for the valve
    /// and brake levels, TR-BDF2 for the full level.
    Auto,
    /// Explicit Dormand–Prince 5(4) ([`Dopri5`]).
    Dopri5,
    /// Stiff TR-BDF2 ([`TrBdf2`]), order 2.
    TrBdf2,
    /// Stiff Radau IIA ([`Radau5`]), order 5.
    Radau5,
}

/// Most event functions a system may have.
pub const MAX_EVENTS: usize = 24;

/// Direction of a zero crossing that triggers an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    /// Either.
    Either,
}

impl Direction {
    /// Whether the change from `g0` to `g1` is a crossing in this direction.
    pub fn crosses(self, g0: f64, g1: f64) -> bool {
        let up = g0 < 0.0 && g1 >= 0.0;
        let down = g0 > 0.0 && g1 <= 0.0;
        match self {
            Direction::Rising => up,
            Direction::Falling => down,
            Direction::Either => up || down,
        }
    }
}

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolverOptions {
    /// Which integrator (`simulation.method`).
    pub method: Method,
    /// Relative tolerance (`simulation.rtol`).
    pub rtol: f64,
    /// Absolute tolerance, in each state's SI unit (`simulation.atol`).
    pub atol: f64,
    /// Largest step [s] (`simulation.max_step_s`; infinite by default).
    pub max_step: f64,
    /// Most steps (accepted and rejected) in one run before giving up.
    pub max_steps: u64,
}

/// Work counters of an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct SolverStats {
    /// Accepted steps [-].
    pub steps: u64,
    /// Rejected steps [-].
    pub rejected_steps: u64,
    /// Right-hand-side evaluations [-].
    pub rhs_evaluations: u64,
    /// Events located [-].
    pub events: u64,
    /// Restarts after a discrete change (events, samples, breakpoints) [-].
    pub restarts: u64,
    /// Jacobian evaluations (implicit methods) [-].
    pub jacobian_evaluations: u64,
    /// LU factorisations of the iteration matrix (implicit methods) [-].
    pub lu_decompositions: u64,
    /// Newton iterations (implicit methods) [-].
    pub newton_iterations: u64,
    /// Steps rejected because Newton did not converge (implicit methods) [-].
    pub newton_failures: u64,
}

/// The weighted RMS norm of the error control:
/// `‖v‖ = √(Σ' (vᵢ/(atolᵢ + rtol·max(|aᵢ|, |bᵢ|)))² / N')` over the states that control the step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Weights<const N: usize> {
    atol: [f64; N],
    rtol: f64,
    active: f64,
}

impl<const N: usize> Weights<N> {
    /// The weights of `sys` under `opts`.
    pub(crate) fn new<S: OdeSystem<N>>(sys: &S, opts: &SolverOptions) -> Self {
        let scale = sys.atol_scale();
        let mut atol = [0.0; N];
        for i in 0..N {
            atol[i] = opts.atol * scale[i];
        }
        let active = scale.iter().filter(|s| s.is_finite()).count().max(1) as f64;
        Self { atol, rtol: opts.rtol, active }
    }

    /// The scale of component `i` between values `a` and `b` (infinite: not controlled).
    #[inline]
    pub(crate) fn scale(&self, i: usize, a: f64, b: f64) -> f64 {
        self.atol[i] + self.rtol * a.abs().max(b.abs())
    }

    /// `‖v‖` with the scales at `y0` and `y1`.
    pub(crate) fn norm(&self, v: &[f64; N], y0: &[f64; N], y1: &[f64; N]) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            if self.atol[i].is_finite() {
                let e = v[i] / self.scale(i, y0[i], y1[i]);
                s += e * e;
            }
        }
        (s / self.active).sqrt()
    }
}

/// The step an integrator takes next towards `t_stop` from `t` with proposal `h`: clipped to
/// `max_step` and to land exactly on `t_stop`; `None` when `t_stop` is closer than the time
/// resolution (the caller snaps to it); an error when the step budget is spent or the step
/// falls below the resolution of `t`.
pub(crate) fn next_step(
    opts: &SolverOptions,
    stats: &SolverStats,
    t: f64,
    h: f64,
    t_stop: f64,
    y: &[f64],
    names: &[&str],
) -> Result<Option<f64>, SolverError> {
    if stats.steps + stats.rejected_steps >= opts.max_steps {
        return Err(SolverError::TooManySteps { time_s: t, max_steps: opts.max_steps });
    }
    let mut h = h.min(opts.max_step);
    let remaining = t_stop - t;
    if h >= remaining * (1.0 - 1e-12) {
        h = remaining;
    }
    let floor = 16.0 * f64::EPSILON * t.abs().max(1.0);
    if h < floor {
        if remaining < floor {
            return Ok(None);
        }
        return Err(SolverError::StepSizeTooSmall { time_s: t, step_s: h, state: NamedState::new(y, names) });
    }
    Ok(Some(h))
}

/// A starting step size at `(t, y)` with `f = f(t, y)` for a method of order `order`
/// (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4, `HINIT`): with d₁ = ‖f‖ and d₂ the
/// change of f over an explicit Euler step h₀ = 0.01·‖y‖/d₁, `h = min(100·h₀,
/// (0.01/max(d₁, d₂))^(1/(order+1)))`. One more evaluation of f.
fn starting_step<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    w: &Weights<N>,
    t: f64,
    y: &[f64; N],
    f: &[f64; N],
    order: i32,
    stats: &mut SolverStats,
) -> f64 {
    let d0 = w.norm(y, y, y);
    let d1 = w.norm(f, y, y);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    let mut y1 = *y;
    for i in 0..N {
        y1[i] += h0 * f[i];
    }
    let mut f1 = [0.0; N];
    sys.rhs(t + h0, &y1, &mut f1);
    stats.rhs_evaluations += 1;
    let mut df = [0.0; N];
    for i in 0..N {
        df[i] = f1[i] - f[i];
    }
    let d2 = w.norm(&df, y, y) / h0;
    let dmax = d1.max(d2);
    let h1 = if dmax.is_finite() && dmax > 1e-15 {
        (0.01 / dmax).powf(1.0 / f64::from(order + 1))
    } else {
        (h0 * 1e-3).max(1e-6)
    };
    (100.0 * h0).min(h1)
}

/// The first step after a restart: the step kept from before (`h_kept`), unless four times
/// the local [`starting_step`] estimate is shorter. After a discrete change (a controller's new
/// current) the kept step may be far too long for the transient the change starts; starting
/// from the estimate saves rejecting it twice. The estimate is cautious by design: four times
/// it halved the full level's rejections with the fewest steps (measured 1×, 4×, 16×) and
/// halved Radau IIA's Newton failures after the valve's events (16 → 8).
#[allow(clippy::too_many_arguments)]
pub(crate) fn restart_step<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    w: &Weights<N>,
    t: f64,
    y: &[f64; N],
    f: &[f64; N],
    order: i32,
    h_kept: f64,
    stats: &mut SolverStats,
) -> f64 {
    h_kept.min((4.0 * starting_step(sys, w, t, y, f, order, stats)).max(1e-10))
}

/// `f = f(t, y)` and the event functions `g` for a (re)starting step, counted, refused if
/// `f` is not finite.
pub(crate) fn derivative_at<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    f: &mut [f64; N],
    g: &mut [f64],
    stats: &mut SolverStats,
) -> Result<(), SolverError> {
    sys.rhs_and_events(t, y, f, g);
    stats.rhs_evaluations += 1;
    if f.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        let state = NamedState::new(y, sys.state_names());
        let rates = (0..N).filter(|&i| !f[i].is_finite()).map(|i| state.names[i].clone()).collect();
        Err(SolverError::NonFinite { time_s: t, state, rates })
    }
}
