//! Linear models (docs/physics.md §3; paper eqs 14–16): Jacobians at operating points, their
//! eigenvalues and gains, frequency responses and margins, controller tuning.
//!
//! - [`one_state`]: the paper's one-state model (ω_p with the filling as input, the grade as
//!   disturbance), analytic and numerical Jacobians, steady states, the paper's eight models
//!   and their validity intervals
//! - [`freq`]: complex frequency responses, Bode data, gain and phase margins
//! - [`state_space`]: a named state-space model `ẋ = A·x + B·u + E·d, y = C·x + D·u` with
//!   eigenvalues, time constants, damping and DC gains

pub mod freq;
pub mod one_state;
pub mod pneumatic;
pub mod state_space;

pub use state_space::StateSpace;
