//! # retarder-core
//!
//! The physics and numerics of a heavy vehicle braking with a hydrodynamic retarder on a
//! downhill route, as stated in docs/physics.md (every equation, its source and the departures
//! from the paper) after
//! Kiković, Višnjić & Debeljković, *Modelling the vehicle with hydrodynamic brakes on
//! downhill routes and defining the brake parameters with the pneumatic valve*,
//! IJISS 4(3), 2008 ("the paper"; equation numbers (1)–(22) are the paper's).
//!
//! The crate has no file-format or command-line code: a checked [`scenario::Scenario`]
//! comes in, a [`sim::RunResult`] goes out.
//!
//! Layout (one module per physical component, each a parameter struct and its equations):
//! - [`vehicle`]: longitudinal dynamics, resistances, axle loads, gearbox (docs/physics.md §1)
//! - [`pneumatics`]: the proportional valve, its ports, orifice flow and air chamber (docs/physics.md §4)
//! - [`retarder`]: the torque law `T = λ(p)·ρ·ω²·D⁵` (docs/physics.md §2)
//! - [`route`]: grade and elevation over distance (docs/physics.md §8)
//! - [`control`]: signals, the control unit's limits, the constant-speed PID (docs/physics.md §6)
//! - [`solver`]: an adaptive Dormand–Prince 5(4) integrator with dense output and events
//! - [`sim`]: the hybrid simulation of each model level, records and summaries
//! - [`scenario`]: the checked, typed description of one run

pub mod capability;
pub mod constants;
pub mod control;
pub mod linear;
pub mod oil;
pub mod params;
pub mod pneumatics;
pub mod real;
pub mod retarder;
pub mod route;
pub mod scenario;
pub mod sim;
pub mod solver;
pub mod thermal;
pub mod vehicle;
