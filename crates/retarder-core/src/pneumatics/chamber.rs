//! The air chamber (docs/physics.md §4, paper eq 18).
//!
//! ```text
//! dP/dt = (R/V)·(α_in·T_in·ṁ_in − α_out·T_out·ṁ_out) − α·(P/V)·dV/dt               (18)
//! T_c   = P·V/(R·m),   dm/dt = ṁ_in − ṁ_out
//! ```
//! α between 1 (isothermal) and k (adiabatic): α_in = 1.4 for charging, α_out = 1.0 for
//! discharging, α = 1.2 for the volume change (`pneumatic.alpha_in`, `.alpha_out`,
//! `.alpha_volume`). The paper writes one temperature T; here each flow carries its upstream
//! temperature (T_in = T_s for air from the supply, T_out = T_c for air leaving the chamber),
//! and the chamber temperature follows from the air mass. At T_c = T_s this is the paper's
//! eq 18 exactly. With every α = 1 it is the isothermal mass balance `d(PV/RT_s)/dt = ṁ_in −
//! ṁ_out` (T_c stays T_s); with α = k it is the adiabatic chamber (T_c follows the isentrope
//! in a blowdown, which the tests check against the closed form).

use super::orifice::Air;
use crate::real::Real;
use serde::Serialize;

/// The polytropic coefficients of eq 18.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChamberCoefficients {
    /// α_in, for air flowing in through the supply port.
    pub alpha_in: f64,
    /// α_out, for air flowing out through the exhaust port.
    pub alpha_out: f64,
    /// α for the volume change.
    pub alpha_volume: f64,
}

impl Default for ChamberCoefficients {
    /// The default of `docs/scenario.md` (declared once, in `params::table`).
    fn default() -> Self {
        crate::scenario::Scenario::default().chamber
    }
}

/// A flow and the temperature of the air it carries.
#[derive(Debug, Clone, Copy)]
pub struct Flow<D> {
    /// Mass flow [kg/s].
    pub mass_kg_s: D,
    /// Temperature of the air it carries [K].
    pub temperature_k: D,
}

/// dP/dt [Pa/s] of eq 18 at absolute pressure `p`, volume `v` [m³], volume rate `dv` [m³/s],
/// with the flow in through the supply port and out through the exhaust port.
pub fn pressure_rate<D: Real>(
    air: &Air,
    a: &ChamberCoefficients,
    p: D,
    v: D,
    dv: D,
    inflow: Flow<D>,
    outflow: Flow<D>,
) -> D {
    let r = air.gas_constant_j_kg_k;
    ((inflow.mass_kg_s * inflow.temperature_k * a.alpha_in - outflow.mass_kg_s * outflow.temperature_k * a.alpha_out)
        * r
        - p * dv * a.alpha_volume)
        / v
}
