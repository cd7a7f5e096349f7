//! The coolant lump, its thermostat and the derating of the retarder (docs/physics.md §7).

use super::ZERO_C_K;
use crate::real::{c, Real};
use serde::Serialize;

/// Coolant circuit and derating parameters (`thermal.*`). Temperatures in °C as the keys give
/// them; the state is in kelvin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThermalParams {
    /// Heat capacity of the coolant circuit C_cool [J/K] (`thermal.coolant_heat_capacity_j_k`).
    pub coolant_heat_capacity_j_k: f64,
    /// Whether a thermostat throttles the radiator (`thermal.thermostat`).
    pub thermostat: bool,
    /// Thermostat starts to open T_open [°C] (`thermal.thermostat_open_c`).
    pub thermostat_open_c: f64,
    /// Thermostat fully open T_full [°C] (`thermal.thermostat_full_c`).
    pub thermostat_full_c: f64,
    /// Heat of the dragging or idling engine into the coolant P_eng [W] (`thermal.engine_heat_w`).
    pub engine_heat_w: f64,
    /// Radiator conductance UA, fully open [W/K] (`thermal.radiator_conductance_w_k`).
    pub radiator_conductance_w_k: f64,
    /// Ambient air temperature T_amb [°C] (`thermal.ambient_temperature_c`).
    pub ambient_temperature_c: f64,
    /// Coolant temperature at which derating starts T_derate [°C] (`thermal.derate_start_c`).
    pub derate_start_c: f64,
    /// Band over which the retarder is derated to its minimum ΔT_derate [K] (`thermal.derate_band_k`).
    pub derate_band_k: f64,
    /// Smallest derate factor f_min [-] (`thermal.min_derate_factor`).
    pub min_derate_factor: f64,
    /// Boiling point of the coolant under the radiator cap's pressure [°C]
    /// (`thermal.coolant_boiling_c`): a run above it is flagged.
    pub coolant_boiling_c: f64,
}

impl ThermalParams {
    /// Thermostat opening s ∈ [0, 1] at coolant temperature `t_k` [K] (1 without thermostat).
    pub fn opening(&self, t_k: f64) -> f64 {
        if !self.thermostat {
            return 1.0;
        }
        let (a, b) = (self.thermostat_open_c + ZERO_C_K, self.thermostat_full_c + ZERO_C_K);
        ((t_k - a) / (b - a)).clamp(0.0, 1.0)
    }

    /// Heat the radiator rejects at coolant temperature `t_k` [K], `s(T)·UA·(T − T_amb)` [W]
    /// (the opening's corner chosen at the value, so a dual number gets the slope in between).
    pub fn radiator_heat<D: Real>(&self, t_k: D) -> D {
        let t_amb = self.ambient_temperature_c + ZERO_C_K;
        let dt = t_k - t_amb;
        if !self.thermostat {
            return dt * self.radiator_conductance_w_k;
        }
        let (a, b) = (self.thermostat_open_c + ZERO_C_K, self.thermostat_full_c + ZERO_C_K);
        let tr = t_k.re();
        let s: D = if tr <= a {
            c(0.0)
        } else if tr >= b {
            c(1.0)
        } else {
            (t_k - a) * (1.0 / (b - a))
        };
        s * dt * self.radiator_conductance_w_k
    }

    /// The thermostat's corners [K], where the radiator's law has a kink (solver events).
    pub fn corners_k(&self) -> [f64; 2] {
        [self.thermostat_open_c + ZERO_C_K, self.thermostat_full_c + ZERO_C_K]
    }

    /// The derate factor f(T) at coolant temperature `t_k` [K].
    pub fn derate_factor(&self, t_k: f64) -> f64 {
        let x = ((t_k - ZERO_C_K - self.derate_start_c) / self.derate_band_k).clamp(0.0, 1.0);
        1.0 - (1.0 - self.min_derate_factor) * x
    }

    /// The heat flow the open radiator rejects at the derating temperature, less the engine's
    /// heat: the retarder power the coolant can take for ever without derating [W].
    pub fn sustained_power_w(&self) -> f64 {
        let t = self.derate_start_c + ZERO_C_K;
        (self.radiator_heat(t) - self.engine_heat_w).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ThermalParams {
        crate::scenario::Scenario::default().thermal
    }

    #[test]
    fn thermostat_and_derating_are_the_linear_laws() {
        let p = params();
        let k = |c: f64| c + ZERO_C_K;
        assert_eq!(p.opening(k(80.0)), 0.0);
        assert!((p.opening(k(88.0)) - 0.5).abs() < 1e-12);
        assert_eq!(p.opening(k(95.0)), 1.0);
        // Open radiator at 95 °C with 25 °C air: 4200·70 = 294 kW.
        assert!((p.radiator_heat(k(95.0)) - 4200.0 * 70.0).abs() < 1e-6);
        assert_eq!(p.derate_factor(k(94.0)), 1.0);
        assert!((p.derate_factor(k(100.0)) - 0.5).abs() < 1e-12);
        assert_eq!(p.derate_factor(k(120.0)), p.min_derate_factor);
    }
}
