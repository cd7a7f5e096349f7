//! The **retarder's oil** as a heat lump between the brake and the coolant (docs/brakes.md):
//!
//! ```text
//! C_oil·dT_oil/dt = P_ret − Q_hx,     Q_hx = UA_hx·(T_oil − T_cool)
//! f_oil(T_oil)    = 1 − (1 − f_min)·clamp((T_oil − T_start)/ΔT, 0, 1)
//! ```
//! The retarder's braking power heats its oil (and the brake's housing, in the same lump); the
//! oil-to-coolant heat exchanger passes `Q_hx` on to the coolant. Without a lump (the paper),
//! the exchanger is perfect and `P_ret` enters the coolant at once. The control unit's oil
//! protection `f_oil` lowers the retarder's ceiling like the coolant's derating (the smaller
//! of the two applies): on cool oil the brake gives its rating for as long as the oil takes to
//! heat to `T_start`, then falls to what the exchanger carries, the short-term peak and the
//! sustained power of published retarders.

use super::ZERO_C_K;
use serde::Serialize;

/// The oil lump (`retarder_oil.*`; full level; absent by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RetarderOilParams {
    /// Whether the oil is a lump of its own (`retarder_oil.model = "lump"`); without, the
    /// retarder's heat enters the coolant at once (the paper).
    pub lumped: bool,
    /// Heat capacity of the oil with the brake's housing C_oil [J/K]
    /// (`retarder_oil.heat_capacity_j_k`).
    pub heat_capacity_j_k: f64,
    /// Conductance of the oil-to-coolant heat exchanger UA_hx [W/K]
    /// (`retarder_oil.exchanger_conductance_w_k`).
    pub exchanger_conductance_w_k: f64,
    /// Oil temperature at t = 0 [°C] (`initial.retarder_oil_temperature_c`).
    pub initial_temperature_c: f64,
}

impl RetarderOilParams {
    /// Heat the exchanger passes to the coolant at oil and coolant temperatures [K] [W].
    pub fn exchanger_heat<D: crate::real::Real>(&self, t_oil_k: D, t_cool_k: D) -> D {
        (t_oil_k - t_cool_k) * self.exchanger_conductance_w_k
    }
}

/// The control unit's oil-temperature protection (`control.oil_derate_*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OilProtection {
    /// Oil temperature at which the retarder's ceiling starts to fall T_start [°C]
    /// (`control.oil_derate_start_c`).
    pub start_c: f64,
    /// Band over which it falls to its smallest factor ΔT [K] (`control.oil_derate_band_k`).
    pub band_k: f64,
    /// The smallest factor f_min [-] (`control.oil_min_derate_factor`).
    pub min_factor: f64,
}

impl OilProtection {
    /// The oil derate factor f_oil at oil temperature `t_k` [K].
    pub fn factor(&self, t_k: f64) -> f64 {
        let x = ((t_k - ZERO_C_K - self.start_c) / self.band_k).clamp(0.0, 1.0);
        1.0 - (1.0 - self.min_factor) * x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_protection_falls_linearly_over_its_band() {
        // Allison's transmission retarder: capacity falls above 149 °C, to about 27 %.
        let p = OilProtection { start_c: 149.0, band_k: 20.0, min_factor: 0.27 };
        assert_eq!(p.factor(140.0 + ZERO_C_K), 1.0);
        assert!((p.factor(159.0 + ZERO_C_K) - (1.0 - 0.73 * 0.5)).abs() < 1e-12);
        assert!((p.factor(200.0 + ZERO_C_K) - 0.27).abs() < 1e-12);
        let oil = RetarderOilParams {
            lumped: true,
            heat_capacity_j_k: 6e4,
            exchanger_conductance_w_k: 8e3,
            initial_temperature_c: 80.0,
        };
        // 8 kW/K across 50 K: 400 kW.
        assert!((oil.exchanger_heat(150.0 + ZERO_C_K, 100.0 + ZERO_C_K) - 400e3).abs() < 1e-6);
    }
}
