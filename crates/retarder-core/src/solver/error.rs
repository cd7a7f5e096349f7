//! Typed solver errors carrying where they happened.

use std::fmt;
use thiserror::Error;

/// A state vector with the names of its components, for messages.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedState {
    /// The values, in the solver's order.
    pub values: Vec<f64>,
    /// The name of each value (`y[i]` when the system names none).
    pub names: Vec<String>,
}

impl NamedState {
    /// Names a state by the system's [`super::OdeSystem::state_names`].
    pub fn new(values: &[f64], names: &[&str]) -> Self {
        let names =
            (0..values.len()).map(|i| names.get(i).map_or_else(|| format!("y[{i}]"), |n| n.to_string())).collect();
        Self { values: values.to_vec(), names }
    }
}

impl fmt::Display for NamedState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (n, v)) in self.names.iter().zip(&self.values).enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{n} = {v:.6e}")?;
        }
        Ok(())
    }
}

/// Why an integration stopped before its end.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    /// The step size fell below the floating-point resolution of the time.
    #[error("step size too small ({step_s:.3e} s) at t = {time_s} s; state: {state}")]
    StepSizeTooSmall {
        /// Time [s].
        time_s: f64,
        /// Step size [s].
        step_s: f64,
        /// State at that time.
        state: NamedState,
    },
    /// The right-hand side returned NaN or infinity (at the state itself, or at every stage
    /// however small the step).
    #[error("non-finite rate of {} at t = {time_s} s; state: {state}", if .rates.is_empty() { "a step stage".to_string() } else { .rates.join(", ") })]
    NonFinite {
        /// Time [s].
        time_s: f64,
        /// State at that time.
        state: NamedState,
        /// The states whose rates are not finite there (empty when only a stage inside the step
        /// was).
        rates: Vec<String>,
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
