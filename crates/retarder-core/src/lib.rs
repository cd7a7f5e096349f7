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
//! Layout (one module per physical component, each a parameter struct and its equations; how
//! they compose into a level: docs/architecture.md):
//! - [`vehicle`]: longitudinal dynamics, resistances, axle loads, gearbox (docs/physics.md §1)
//! - [`pneumatics`]: the proportional valve, its ports, orifice flow and air chamber (docs/physics.md §4)
//! - [`oil`]: the oil sump, the working circuit, its clamps, the brake's rating (docs/physics.md §5, §5a)
//! - [`retarder`]: the torque law `T = λ(p)·ρ·ω²·D⁵` (docs/physics.md §2)
//! - [`engine_brake`]: the exhaust flap and compression-release brake, through the gear (docs/brakes.md)
//! - [`thermal`]: the coolant, thermostat, radiator and derating; the service brakes' heat (§7)
//! - [`route`]: grade and elevation over distance (docs/physics.md §8)
//! - [`control`]: signals, the control unit's limits, the constant-speed PID, the driver (§6)
//! - [`capability`]: the retarding chart (steady descents per gear)
//! - [`linear`]: Jacobians, the paper's linear models, state space, Bode plots and margins
//! - [`solver`]: DOPRI5, TR-BDF2 and Radau IIA behind one trait, event location, small LUs
//! - [`sim`]: the hybrid driver, the named-state layout, driveline parts, each model level,
//!   records and summaries
//! - [`params`]: every scenario key declared once (default, range, rule), the resolver
//! - [`scenario`]: the checked, typed description of one run
//! - [`real`]: the number type of the models (f64 or a dual number) and the AD Jacobian
//! - [`constants`]: g, the standard atmosphere, unit factors

#![forbid(unsafe_code)]

pub mod capability;
pub mod constants;
pub mod control;
pub mod engine_brake;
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
pub mod wss;
