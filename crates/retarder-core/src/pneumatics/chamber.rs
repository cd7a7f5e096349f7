//! The air chamber (MODEL.md §4, paper eq 18).
//!
//! ```text
//! dP/dt = (R·T/V)·(α_in·ṁ_in − α_out·ṁ_out) − α·(P/V)·dV/dt                      (18)
//! ```
//! α between 1 (isothermal) and k (adiabatic): α_in = 1.4 for charging, α_out = 1.0 for
//! discharging, α = 1.2 for the volume change (`pneumatic.alpha_in`, `.alpha_out`,
//! `.alpha_volume`). With every α = 1 the equation is the isothermal mass balance
//! `d(PV/RT)/dt = ṁ_in − ṁ_out`.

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
    fn default() -> Self {
        Self { alpha_in: 1.4, alpha_out: 1.0, alpha_volume: 1.2 }
    }
}

/// dP/dt [Pa/s] of eq 18 at absolute pressure `p`, volume `v` [m³], volume rate `dv` [m³/s],
/// inflow `m_in` and outflow `m_out` [kg/s].
pub fn pressure_rate<D: Real>(air: &Air, a: &ChamberCoefficients, p: D, v: f64, dv: D, m_in: D, m_out: D) -> D {
    let rt = air.gas_constant_j_kg_k * air.temperature_k;
    (m_in * a.alpha_in - m_out * a.alpha_out) * (rt / v) - p * dv * (a.alpha_volume / v)
}
