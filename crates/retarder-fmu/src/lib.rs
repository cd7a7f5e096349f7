//! # retarder-fmu
//!
//! The simulator as an FMI 2.0 Co-Simulation FMU (docs/fmu.md). One shared library serves
//! every FMU `retarder fmu` packs: the FMU's `resources/scenario.json` (a resolved scenario)
//! says which model level it is — `full` (the whole chain on a route), `brake` (valve, sump
//! and oil circuit at a rotor speed) or `valve` — and the variables follow from it:
//!
//! - **outputs**: every column the level writes to `timeseries.csv` (speed, retarder torque,
//!   filling, sump pressure, coolant temperature, …), units from the names;
//! - **inputs**: `current_in_a` (valve, brake), `rotor_speed_in_rad_s` (brake), `stage_in`,
//!   `demand_in`, `grade_in_percent` (full), each taking effect only when its Boolean
//!   parameter `use_…` is true — otherwise the scenario's own signal, control mode or route
//!   drives the run, and the FMU reproduces `retarder simulate`;
//! - **parameters**: every numeric, integer and Boolean scenario key (`vehicle.mass_kg`, …),
//!   checked by the loader of the command line when set (a bad value is refused with the
//!   message `retarder check` would print, through the host's logger).
//!
//! `fmi2DoStep` advances the same hybrid driver `retarder simulate` runs (`sim::hybrid`),
//! paused at the communication point: a step that passes the point is kept and the point's
//! outputs are its interpolant, so with unchanged inputs the steps are those of `simulate`.
//! A changed input restarts the integrator at the point.

pub mod description;
mod fmi2;
pub mod instance;
mod stepper;
pub mod units;
pub mod variables;

/// The FMU's model identifier: the name of its shared library and of its C functions' prefix.
pub const MODEL_IDENTIFIER: &str = "retarder_fmu";
