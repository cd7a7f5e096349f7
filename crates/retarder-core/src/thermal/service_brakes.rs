//! The service brakes' heat: one lump per vehicle (docs/physics.md §7), or the GSRS law
//! fitted to measured truck descents (docs/wss.md, [`super::gsrs`]).
//!
//! ```text
//! lumped: C_b·dT_b/dt = P_b − (h_0 + h_1·v)·(T_b − T_amb)
//! gsrs:   dT_b/dt = K1(v)/3600·(T∞ + K2(v)·P_b − T_b)
//! ```

use super::gsrs::GsrsLaw;
use super::ZERO_C_K;
use crate::real::Real;
use serde::Serialize;

/// Service-brake heat parameters (`service_brakes.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BrakeHeatParams {
    /// Heat capacity of all drums or discs C_b [J/K] (`service_brakes.heat_capacity_j_k`).
    pub heat_capacity_j_k: f64,
    /// Cooling at standstill h_0 [W/K] (`service_brakes.cooling_w_k`).
    pub cooling_w_k: f64,
    /// Cooling per speed h_1 [W s/(K m)] (`service_brakes.cooling_speed_w_s_k_m`).
    pub cooling_speed_w_s_k_m: f64,
    /// Temperature above which the brakes fade [°C] (`service_brakes.fade_temperature_c`).
    pub fade_temperature_c: f64,
    /// Which temperature law (`service_brakes.model`).
    pub model: BrakeModel,
    /// The GSRS law's constants (`service_brakes.gsrs.*`; used with `model = "gsrs"`).
    pub gsrs: GsrsLaw,
}

/// The service brakes' temperature law (`service_brakes.model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BrakeModel {
    /// One lump, `C_b`, cooled by `h_0 + h_1·v` towards the air.
    Lumped,
    /// The GSRS law (docs/wss.md).
    Gsrs,
}

impl BrakeHeatParams {
    /// Heat the brakes lose to the air at temperature `t_k` [K], speed `v` [m/s] and ambient
    /// `t_amb_c` [°C]: `(h_0 + h_1·v)·(T_b − T_amb)` [W].
    /// Under the GSRS law: `G(v)·(T_b − T∞)`, its conductance towards its own T∞.
    pub fn cooling<D: Real>(&self, t_k: D, v: D, t_amb_c: f64) -> D {
        match self.model {
            BrakeModel::Lumped => (v * self.cooling_speed_w_s_k_m + self.cooling_w_k) * (t_k - (t_amb_c + ZERO_C_K)),
            BrakeModel::Gsrs => self.gsrs.cooling(t_k, v),
        }
    }

    /// dT_b/dt [K/s] with braking power `p_w` [W] (module docs).
    pub fn rate<D: Real>(&self, t_k: D, v: D, p_w: D, t_amb_c: f64) -> D {
        match self.model {
            BrakeModel::Lumped => (p_w - self.cooling(t_k, v, t_amb_c)) * (1.0 / self.heat_capacity_j_k),
            BrakeModel::Gsrs => self.gsrs.rate(t_k, v, p_w),
        }
    }
}
