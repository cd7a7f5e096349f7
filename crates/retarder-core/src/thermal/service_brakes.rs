//! The service brakes' heat: one lump per vehicle (docs/physics.md §7).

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
}

impl BrakeHeatParams {
    /// Heat the brakes lose to the air at temperature `t_k` [K], speed `v` [m/s] and ambient
    /// `t_amb_c` [°C]: `(h_0 + h_1·v)·(T_b − T_amb)` [W].
    pub fn cooling<D: Real>(&self, t_k: D, v: D, t_amb_c: f64) -> D {
        (v * self.cooling_speed_w_s_k_m + self.cooling_w_k) * (t_k - (t_amb_c + ZERO_C_K))
    }
}
