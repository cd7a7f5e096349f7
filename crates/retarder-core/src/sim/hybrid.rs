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
//!       t_stop = min(t_end, model.next_stop(t))
//!       integrate to t_stop or the first event(s); rows on the grid up to there
//!       reached t_end        → end (duration)
//!       reached a stop       → restart
//!       events (in order)    → model.fire(t, y, i) each, re-checked; an end reason ends the run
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
    /// Discrete updates due at `t` (the integrator stands there): sampled controllers.
    fn at_stop(&mut self, _t: f64, _y: &[f64; N]) {}
    /// Fires event `index` at `(t, y)`: changes the mode and may move the state onto the new
    /// mode's manifold. `Some(reason)` ends the run.
    fn fire(&mut self, t: f64, y: &mut [f64; N], index: usize) -> Option<EndReason>;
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
    let method = match sim.solver.method {
        Method::Auto => default,
        m => m,
    };
    match method {
        Method::TrBdf2 => drive::<N, M, TrBdf2<N>>(model, y0, sim, progress, sink),
        Method::Radau5 => drive::<N, M, Radau5<N>>(model, y0, sim, progress, sink),
        _ => drive::<N, M, Dopri5<N>>(model, y0, sim, progress, sink),
    }
}

fn drive<const N: usize, M: Model<N>, I: Integrator<N>>(
    model: &mut M,
    y0: [f64; N],
    sim: &SimulationParams,
    progress: Progress<'_>,
    sink: &mut dyn RowSink,
) -> Result<Run<N>, SimError> {
    let t_end = sim.duration_s;
    let dt_out = sim.output_interval_s;
    let mut solver = I::start(0.0, y0, sim.solver);
    let columns = model.columns();
    sink.begin(&columns).map_err(SimError::Output)?;
    let mut row: Vec<f64> = Vec::with_capacity(columns.len());
    let mut rows: u64 = 0;
    let mut last_row_t = f64::NEG_INFINITY;
    // The sink's first error: rows stop there and the run ends with it after the step.
    let mut failed: Option<OutputError> = None;
    let mut next_out_k: u64 = 0;
    let mut t = 0.0;
    let end_reason = loop {
        model.at_stop(t, solver.current());
        let t_stop = t_end.min(model.next_stop(t));
        let outcome = {
            let m: &M = model;
            solver.step_to(m, t_stop, |step, t_valid| {
                while (next_out_k as f64) * dt_out <= t_valid + 1e-9 * dt_out {
                    let to = (next_out_k as f64 * dt_out).min(t_valid);
                    if failed.is_none() {
                        row.clear();
                        m.row(to, &step.eval(to), &mut row);
                        failed = sink.push(&row).err();
                        rows += 1;
                        last_row_t = to;
                    }
                    next_out_k += 1;
                }
                progress((t_valid / t_end).min(1.0));
            })?
        };
        if let Some(e) = failed {
            return Err(SimError::Output(e));
        }
        t = solver.now();
        match outcome {
            Outcome::Reached if t >= t_end => break EndReason::Duration,
            // A breakpoint or a sample: the inputs jump, the integrator restarts.
            Outcome::Reached => solver.reset(t, *solver.current()),
            Outcome::Events(fired) => {
                let mut y = *solver.current();
                let mut ended = None;
                for (k, &index) in fired.indices().iter().enumerate() {
                    // Events of one instant fire in order, each re-checked against the mode
                    // the earlier ones left.
                    if k > 0 && !still_holds(&*model, t, &y, index) {
                        continue;
                    }
                    if let Some(reason) = model.fire(t, &mut y, index) {
                        ended = Some(reason);
                        break;
                    }
                }
                if let Some(reason) = ended {
                    break reason;
                }
                solver.reset(t, y);
            }
        }
    };
    // The final instant, if it is not on the output grid.
    let final_state = *solver.current();
    if t > last_row_t + 1e-9 * dt_out {
        row.clear();
        model.row(t, &final_state, &mut row);
        sink.push(&row).map_err(SimError::Output)?;
        rows += 1;
    }
    progress(1.0);
    Ok(Run { rows, end_reason, end_time_s: t, final_state, stats: solver.work() })
}
