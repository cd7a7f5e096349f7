//! The one hybrid driver of every level.
//!
//! A level is a [`Model`]: a continuous system in a discrete mode, with output columns,
//! sampled updates at time stops, and mode changes at events. [`run`] integrates it with the
//! integrator the scenario chooses (`simulation.method`), writes the output rows on the grid
//! `k·Δt` from each step's interpolant (plus the final instant), stops exactly at the model's
//! time stops (controller samples, signal breakpoints) and restarts after every discrete
//! change:
//!
//! ```text
//! loop: model.at_stop(t, y)                      sampled controllers, held between samples
//!       (after a stop: inputs only → resume, a mode too → restart; see StopUpdate)
//!       t_stop = min(t_end, model.next_stop(t))
//!       integrate to t_stop or the first event(s); rows on the grid up to there
//!       reached t_end        → end (duration)
//!       reached a stop       → the restart waits for at_stop
//!       events (in order)    → model.fire(t, y, i) each, re-checked; an end reason ends the run
//!                              → restart
//! ```
//!
//! Rows go to a [`RowSink`] as they are computed; the driver keeps none (one reused row
//! buffer), so a run's memory does not depend on its duration.

use super::sink::{OutputError, RowSink};
use super::SimError;
use super::{EndReason, Progress};
use crate::scenario::SimulationParams;
use crate::solver::{still_holds, Dopri5, Integrator, Interpolant, Method, OdeSystem, Outcome};
use crate::solver::{Radau5, SolverStats, TrBdf2};

/// A level as the driver sees it.
pub trait Model<const N: usize>: OdeSystem<N> {
    /// The output columns.
    fn columns(&self) -> Vec<&'static str>;
    /// Appends the output row at `(t, y)` in the current mode.
    fn row(&self, t: f64, y: &[f64; N], out: &mut Vec<f64>);
    /// The next time stop strictly after `t` (a sample, a breakpoint); infinite if none.
    fn next_stop(&self, _t: f64) -> f64 {
        f64::INFINITY
    }
    /// Discrete updates due at `t` (the integrator stands there): sampled controllers. Says
    /// whether only inputs changed or a mode too; a model that does not know says
    /// [`StopUpdate::Modes`] (a full restart).
    fn at_stop(&mut self, _t: f64, _y: &[f64; N]) -> StopUpdate {
        StopUpdate::Modes
    }
    /// Fires event `index` at `(t, y)`: changes the mode and may move the state onto the new
    /// mode's manifold. `Some(reason)` ends the run.
    fn fire(&mut self, t: f64, y: &mut [f64; N], index: usize) -> Option<EndReason>;
}

/// What a model's updates at a time stop changed: how the integrator restarts there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopUpdate {
    /// Inputs only (a new coil current, a new service-brake force), every mode as it was: the
    /// integrator resumes ([`Integrator::resume`]).
    Inputs,
    /// A mode may have changed (a gear, the spool's friction mode): a full restart.
    Modes,
}

/// What a run of the driver produced.
#[derive(Debug, Clone)]
pub struct Run<const N: usize> {
    /// Output rows handed to the sink.
    pub rows: u64,
    /// Why the run ended.
    pub end_reason: EndReason,
    /// Final time [s].
    pub end_time_s: f64,
    /// Final state.
    pub final_state: [f64; N],
    /// Solver work.
    pub stats: SolverStats,
}

/// Runs a model from `y0` at t = 0 for `sim.duration_s`, with `default` as the integrator
/// when `simulation.method` is `auto`.
pub fn run<const N: usize, M: Model<N>>(
    model: &mut M,
    y0: [f64; N],
    sim: &SimulationParams,
    default: Method,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<Run<N>, SimError> {
    match method_of(sim, default) {
        Method::TrBdf2 => drive::<N, M, TrBdf2<N>>(model, y0, sim, progress, sink),
        Method::Radau5 => drive::<N, M, Radau5<N>>(model, y0, sim, progress, sink),
        _ => drive::<N, M, Dopri5<N>>(model, y0, sim, progress, sink),
    }
}

/// The integrator a run uses: `simulation.method`, or `default` for `auto`.
pub fn method_of(sim: &SimulationParams, default: Method) -> Method {
    match sim.solver.method {
        Method::Auto => default,
        m => m,
    }
}

fn drive<const N: usize, M: Model<N>, I: Integrator<N>>(
    model: &mut M,
    y0: [f64; N],
    sim: &SimulationParams,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<Run<N>, SimError> {
    let mut d = Driver::<N, I>::start(model, y0, sim, sink)?;
    d.advance(model, f64::INFINITY, progress, sink)?;
    d.finish(model, progress, sink)
}

/// Where the driver stands between two calls of [`Driver::advance`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// At a restart: the model's sampled updates are due, then a new segment.
    AtStop,
    /// Within a segment towards this time stop.
    Stepping(f64),
    /// The run has ended.
    Ended(EndReason),
}

/// What the integrator met ahead of the caller's time.
#[derive(Debug, Clone, Copy)]
enum Pending {
    /// Its time stop (a sample, a breakpoint, the end).
    Reached,
    /// Events located there.
    Events(crate::solver::Fired),
}

/// The hybrid driver as a machine that can pause: [`run`] is `start`, `advance` to the end,
/// `finish`; a co-simulation (the FMU) advances it from one communication point to the next,
/// reads the state at each, and restarts it where its inputs change ([`Driver::restart_at`]).
/// Pausing does not change the integration: a step that passes a communication point is
/// kept, and the point's state is that step's interpolant, as for an output row. So a run
/// advanced in pieces with unchanged inputs takes exactly the steps of one advanced at once.
pub struct Driver<const N: usize, I: Integrator<N>> {
    solver: I,
    t_end: f64,
    dt_out: f64,
    row: Vec<f64>,
    rows: u64,
    last_row_t: f64,
    next_out_k: u64,
    phase: Phase,
    /// What the integrator met at its time, past the caller's `until`, not yet acted on
    /// (the caller may restart before it).
    pending: Option<Pending>,
    /// The last accepted step, for states between its ends.
    last: Option<I::Step>,
    /// Whether the integrator stands at a time stop it has not restarted at yet: the model's
    /// updates there say how ([`StopUpdate`]).
    restart_due: bool,
}

impl<const N: usize, I: Integrator<N>> Driver<N, I> {
    /// A driver at t = 0 with state `y0`; tells `sink` the columns.
    pub fn start<M: Model<N>>(
        model: &M,
        y0: [f64; N],
        sim: &SimulationParams,
        sink: &mut dyn RowSink,
    ) -> Result<Self, SimError> {
        let columns = model.columns();
        sink.begin(&columns).map_err(SimError::Output)?;
        Ok(Self {
            solver: I::start(0.0, y0, sim.solver),
            t_end: sim.duration_s,
            dt_out: sim.output_interval_s,
            row: Vec::with_capacity(columns.len()),
            rows: 0,
            last_row_t: f64::NEG_INFINITY,
            next_out_k: 0,
            phase: Phase::AtStop,
            pending: None,
            last: None,
            restart_due: false,
        })
    }

    /// The integrator's time [s] (at or past the last `until`).
    pub fn now(&self) -> f64 {
        self.solver.now()
    }

    /// Why the run ended, once it has.
    pub fn ended(&self) -> Option<EndReason> {
        match self.phase {
            Phase::Ended(r) => Some(r),
            _ => None,
        }
    }

    /// The state at `t` within the last step (or at the integrator's time).
    pub fn state_at(&self, t: f64) -> [f64; N] {
        match &self.last {
            Some(step) if t < self.solver.now() => step.eval(t),
            _ => *self.solver.current(),
        }
    }

    /// Restarts the integration at `t` (≤ the integrator's time, within the last step) from
    /// the state there: the model's inputs changed at `t`. Events located after `t` are
    /// forgotten (they are located again).
    pub fn restart_at(&mut self, t: f64) {
        if self.ended().is_some() {
            return;
        }
        let y = self.state_at(t);
        self.pending = None;
        self.last = None;
        self.restart_due = false;
        self.solver.reset(t, y);
        self.phase = Phase::AtStop;
    }

    /// Advances until the integrator reaches `until` (it may stand past it, within a step)
    /// or the run ends; rows of the output grid go to `sink`. `Some(reason)` once ended.
    pub fn advance<M: Model<N>>(
        &mut self,
        model: &mut M,
        until: f64,
        progress: Progress<'_>,
        sink: &mut dyn RowSink,
    ) -> Result<Option<EndReason>, SimError> {
        loop {
            if let Phase::Ended(r) = self.phase {
                return Ok(Some(r));
            }
            // Past `until` (within a step, or at events located after it): the caller reads
            // the state there first, and may restart before the events.
            if self.solver.now() >= until {
                return Ok(None);
            }
            match self.pending.take() {
                Some(Pending::Events(fired)) => {
                    self.fire(model, &fired);
                    continue;
                }
                Some(Pending::Reached) => {
                    self.reached();
                    continue;
                }
                None => {}
            }
            let t_stop = match self.phase {
                Phase::AtStop => {
                    let t = self.solver.now();
                    let update = model.at_stop(t, self.solver.current());
                    if std::mem::take(&mut self.restart_due) {
                        let y = *self.solver.current();
                        match update {
                            StopUpdate::Inputs => self.solver.resume(t, y),
                            StopUpdate::Modes => self.solver.reset(t, y),
                        }
                    }
                    let t_stop = self.t_end.min(model.next_stop(t));
                    self.phase = Phase::Stepping(t_stop);
                    t_stop
                }
                Phase::Stepping(t_stop) => t_stop,
                Phase::Ended(_) => unreachable!("handled above"),
            };
            let (t_end, dt_out) = (self.t_end, self.dt_out);
            let (row, rows, last_row_t, next_out_k, last) =
                (&mut self.row, &mut self.rows, &mut self.last_row_t, &mut self.next_out_k, &mut self.last);
            // The sink's first error: rows stop there and the run ends with it after the step.
            let mut failed: Option<OutputError> = None;
            let outcome = {
                let m: &M = model;
                self.solver.step_to(m, t_stop, |step, t_valid| {
                    while (*next_out_k as f64) * dt_out <= t_valid + 1e-9 * dt_out {
                        let to = (*next_out_k as f64 * dt_out).min(t_valid);
                        if failed.is_none() {
                            row.clear();
                            m.row(to, &step.eval(to), row);
                            failed = sink.push(row).err();
                            *rows += 1;
                            *last_row_t = to;
                        }
                        *next_out_k += 1;
                    }
                    progress((t_valid / t_end).min(1.0));
                    *last = Some(*step);
                    t_valid >= until
                })?
            };
            if let Some(e) = failed {
                return Err(SimError::Output(e));
            }
            // What lies past `until` waits: the caller may change the inputs before it.
            let ahead = self.solver.now() > until;
            match outcome {
                Outcome::Paused => {}
                Outcome::Reached if ahead => self.pending = Some(Pending::Reached),
                Outcome::Reached => self.reached(),
                Outcome::Events(fired) if ahead => self.pending = Some(Pending::Events(fired)),
                Outcome::Events(fired) => self.fire(model, &fired),
            }
        }
    }

    /// At the segment's time stop: the end, or a restart (a breakpoint or a sample: the
    /// inputs jump).
    fn reached(&mut self) {
        let t = self.solver.now();
        if t >= self.t_end {
            self.phase = Phase::Ended(EndReason::Duration);
        } else {
            self.last = None;
            self.restart_due = true;
            self.phase = Phase::AtStop;
        }
    }

    /// Fires located events at the integrator's time, in order, each re-checked against the
    /// mode the earlier ones left; restarts, or ends the run.
    fn fire<M: Model<N>>(&mut self, model: &mut M, fired: &crate::solver::Fired) {
        let t = self.solver.now();
        let mut y = *self.solver.current();
        for (k, &index) in fired.indices().iter().enumerate() {
            if k > 0 && !still_holds(&*model, t, &y, index) {
                continue;
            }
            if let Some(reason) = model.fire(t, &mut y, index) {
                self.phase = Phase::Ended(reason);
                return;
            }
        }
        self.last = None;
        self.solver.reset(t, y);
        self.phase = Phase::AtStop;
    }

    /// Ends the run: the final instant's row if it is not on the output grid.
    pub fn finish<M: Model<N>>(
        mut self,
        model: &M,
        progress: Progress<'_>,
        sink: &mut dyn RowSink,
    ) -> Result<Run<N>, SimError> {
        let end_reason = self.ended().unwrap_or(EndReason::Duration);
        let t = self.solver.now();
        let final_state = *self.solver.current();
        if t > self.last_row_t + 1e-9 * self.dt_out {
            self.row.clear();
            model.row(t, &final_state, &mut self.row);
            sink.push(&self.row).map_err(SimError::Output)?;
            self.rows += 1;
        }
        progress(1.0);
        Ok(Run { rows: self.rows, end_reason, end_time_s: t, final_state, stats: self.solver.work() })
    }
}
