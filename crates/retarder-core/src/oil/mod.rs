//! The brake's oil circuit (MODEL.md §5). This version has the sump's geometry, which sets
//! the air chamber's volume for the valve level; the circuit dynamics follow with the brake
//! level.

pub mod sump;

pub use sump::SumpParams;
