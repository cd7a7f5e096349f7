//! Pneumatics: the proportional valve and its air chamber (docs/physics.md §4, paper §3, eqs 17–22).
//!
//! - [`orifice`]: compressible flow through an orifice, choked and unchoked (eqs 20–21)
//! - [`ports`]: the valve's port area over spool position (eq 22), variants as functions
//! - [`valve`]: the spool's parameters and force balance (eq 19)
//! - [`chamber`]: the chamber's pressure equation (eq 18)
//! - [`dither`]: the coil driver's dither, resolved or by its averaged friction

pub mod chamber;
pub mod dither;
pub mod orifice;
pub mod ports;
pub mod spool;
pub mod valve;

pub use orifice::Air;
pub use ports::{PortGeometry, PortShape};
pub use valve::ValveParams;
