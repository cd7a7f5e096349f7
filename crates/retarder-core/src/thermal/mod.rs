//! Heat: the engine coolant that takes the retarder's heat, the derating it causes, and the
//! service brakes' own heat (docs/physics.md §7).
//!
//! ```text
//! C_cool·dT_cool/dt = P_ret + P_eng − s(T_cool)·UA·(T_cool − T_amb)
//! s(T) = clamp((T − T_open)/(T_full − T_open), 0, 1)       thermostat opening (1 if disabled)
//! f(T) = 1 − (1 − f_min)·clamp((T − T_derate)/ΔT_derate, 0, 1)   derate factor
//! C_b·dT_b/dt = P_service − (h_0 + h_1·v)·(T_b − T_amb)
//! ```
//! All of the retarder's braking power goes through the oil–water heat exchanger into the
//! coolant (one lump), unless the retarder's oil is a lump of its own ([`retarder_oil`]:
//! `P_ret` heats the oil, the exchanger passes `Q_hx` on); the radiator behind the thermostat
//! rejects it. The thermostat's opening
//! is piecewise linear: its two corners are solver events. The service brakes are one lump per
//! vehicle, cooled by the air stream; above the fade temperature (260 °C, 500 °F) they fade.

pub mod coolant;
pub mod gsrs;
pub mod retarder_oil;
pub mod service_brakes;

pub use coolant::ThermalParams;
pub use retarder_oil::{OilProtection, RetarderOilParams};
pub use service_brakes::{BrakeHeatParams, BrakeModel};

/// 0 °C in kelvin.
pub const ZERO_C_K: f64 = 273.15;
