//! The brake's oil circuit (docs/physics.md §5, paper §4–5): the sump under the valve's air pressure
//! and the working circuit it fills.
//!
//! - [`sump`]: the sump's geometry and its air space
//! - [`circuit`]: oil flows in and out of the brake, the dynamic pressure, the static balance
//! - [`rating`]: the static map at full current, whether it reaches the rating, the derived c_din

pub mod circuit;
pub mod clamp;
pub mod rating;
pub mod sump;

pub use circuit::CircuitParams;
pub use sump::SumpParams;
