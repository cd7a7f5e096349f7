//! The brake's oil circuit (docs/physics.md §5, paper §4–5): the sump under the valve's air pressure
//! and the working circuit it fills.
//!
//! - [`sump`]: the sump's geometry and its air space
//! - [`circuit`]: oil flows in and out of the brake, the dynamic pressure, the static balance
//! - [`static_map`]: the actuator's static map, current ↔ sump pressure ↔ filling ↔ torque
//! - [`clamp`]: the filling's and the sump level's bounds as modes

pub mod circuit;
pub mod clamp;
pub mod static_map;
pub mod sump;

pub use circuit::CircuitParams;
pub use static_map::StaticMap;
pub use sump::SumpParams;
