//! The vehicle on a slope (docs/physics.md §1, paper §2 eqs 3–13).
//!
//! - [`params`]: the vehicle's parameters with the paper's defaults
//! - [`forces`]: resistances, axle loads and the longitudinal acceleration (eq V1)
//! - [`gearbox`]: gear ratios, the engine's drag torque (eq 12) and automatic shifting

pub mod forces;
pub mod gearbox;
pub mod params;

pub use forces::{acceleration_on_grade, longitudinal, Coefficients, Forces, LongitudinalInput};
pub use gearbox::{GearboxParams, ShiftMode};
pub use params::{Ambient, RollingLoad, VehicleParams};
