//! Typed solver errors carrying where they happened.

use thiserror::Error;

/// Why an integration stopped before its end.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    /// The step size fell below the floating-point resolution of the time.
    #[error("step size too small ({step_s:.3e} s) at t = {time_s} s, state {state:?}")]
    StepSizeTooSmall {
        /// Time [s].
        time_s: f64,
        /// Step size [s].
        step_s: f64,
        /// State at that time.
        state: Vec<f64>,
    },
    /// The right-hand side kept returning NaN or infinity however small the step.
    #[error("non-finite derivative at t = {time_s} s, state {state:?}")]
    NonFinite {
        /// Time [s].
        time_s: f64,
        /// State at that time.
        state: Vec<f64>,
    },
    /// The step budget was spent.
    #[error("more than {max_steps} steps before t = {time_s} s")]
    TooManySteps {
        /// Time reached [s].
        time_s: f64,
        /// The budget.
        max_steps: u64,
    },
}
