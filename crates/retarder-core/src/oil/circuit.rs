//! The working circuit: oil from the sump into the brake and back (docs/physics.md §5, paper §4–5).
//!
//! ```text
//! V_wc·dp/dt = Q_in − Q_out,   l·b·dh/dt = Q_out − Q_in,   p ∈ [0, p_max]
//! Q_in  = C_d,in·A_ul·q(p_y + ρ·g·(h − H_1))                   (held to Q_out at p_max)
//! Q_out = C_d,out·A_iz·q(p_din + ρ·g·(H_1 − H) − p_y)          (0 with an empty circuit)
//! p_din = c_din·ρ·(ω_p·D/2)²·p                                 dynamic pressure at the rotor exit
//! q(Δp) = √(2Δp/ρ) for Δp ≥ Δp_lam,  √(2Δp_lam/ρ)·Δp/Δp_lam below, 0 for Δp ≤ 0
//! ```
//! `p_max = min(1, V_oil/V_wc)`: a circuit larger than the oil can never fill. The
//! regularisation `Δp_lam` (`retarder.oil_laminar_pressure_pa`, default 10 Pa) keeps the flow's
//! derivative finite where the orifice law's is infinite (docs/physics.md §0: a named regularisation).
//!
//! At dp/dt = 0 the balance `Q_in = Q_out` is linear in p (h = h₀ − p·V_wc/(l·b) and p_din ∝ p):
//! with `a = (C_d,in·A_ul/(C_d,out·A_iz))²` and `K = c_din·ρ·(D/2)²`,
//!
//! ```text
//! a·(p_y + ρg·(h₀ − p·V_wc/(lb) − H_1)) = K·ω²·p + ρg·(H_1 − H) − p_y
//! ```
//! which [`CircuitParams::static_filling`] and [`CircuitParams::static_sump_pressure`] solve
//! for p and for p_y (the static characteristics, Fig 4.1–4.4).

use super::sump::SumpParams;
use crate::constants::G;
use crate::real::{c, Real};
use serde::Serialize;

/// Working-circuit parameters (`retarder.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CircuitParams {
    /// Oil volume of the full circuit V_wc [m³] (`retarder.circuit_volume_m3`).
    pub circuit_volume_m3: f64,
    /// Entry openings A_ul [m²] (`retarder.entry_area_m2`).
    pub entry_area_m2: f64,
    /// Exit openings A_iz [m²] (`retarder.exit_area_m2`).
    pub exit_area_m2: f64,
    /// Entry discharge coefficient C_d,in (`retarder.entry_discharge_coefficient`).
    pub entry_discharge_coefficient: f64,
    /// Exit discharge coefficient C_d,out (`retarder.exit_discharge_coefficient`).
    pub exit_discharge_coefficient: f64,
    /// Dynamic-pressure coefficient c_din (`retarder.dynamic_pressure_coefficient`).
    pub dynamic_pressure_coefficient: f64,
    /// Laminar regularisation of the oil orifices Δp_lam [Pa] (`retarder.oil_laminar_pressure_pa`).
    pub laminar_pressure_pa: f64,
}

/// Oil flows and pressures at one instant.
#[derive(Debug, Clone, Copy)]
pub struct OilFlows<D> {
    /// Flow from the sump into the brake [m³/s].
    pub q_in: D,
    /// Flow from the brake back to the sump [m³/s].
    pub q_out: D,
    /// Dynamic pressure at the rotor exit [Pa].
    pub p_din: D,
    /// Pressure in the cooler, downstream of the exit openings [Pa gauge].
    pub p_cooler: D,
}

/// The regularised orifice law `q(Δp)` [m/s]: velocity through an opening at pressure drop Δp.
pub fn orifice_velocity<D: Real>(dp: D, rho: f64, dp_lam: f64) -> D {
    let x = dp.re();
    if x <= 0.0 {
        c(0.0)
    } else if x < dp_lam {
        dp * ((2.0 * dp_lam / rho).sqrt() / dp_lam)
    } else {
        (dp * (2.0 / rho)).sqrt()
    }
}

impl CircuitParams {
    /// Largest filling the oil allows, `min(1, V_oil/V_wc)`.
    pub fn max_filling(&self, sump: &SumpParams) -> f64 {
        (sump.oil_volume_m3 / self.circuit_volume_m3).min(1.0)
    }

    /// The flows at filling `p`, oil level `h`, sump gauge pressure `p_y`, rotor speed `omega`.
    #[allow(clippy::too_many_arguments)]
    pub fn flows<D: Real>(&self, sump: &SumpParams, rho: f64, d: f64, p: D, h: D, p_y: D, omega: D) -> OilFlows<D> {
        let g = G;
        let r = omega * (d / 2.0);
        let p_din = r * r * p * (self.dynamic_pressure_coefficient * rho);
        // No guard at h = 0: an empty sump is the clamp p = p_max (l·b·h = V_oil − p·V_wc), where
        // the simulation holds the filling; this is the inflow the pressure would drive.
        let q_in = orifice_velocity(p_y + (h - sump.rotor_inlet_height_m) * (rho * g), rho, self.laminar_pressure_pa)
            * (self.entry_discharge_coefficient * self.entry_area_m2);
        let head = rho * g * (sump.rotor_inlet_height_m - sump.return_height_m);
        let q_out = if p.re() <= 0.0 {
            c(0.0)
        } else {
            orifice_velocity(p_din + head - p_y, rho, self.laminar_pressure_pa)
                * (self.exit_discharge_coefficient * self.exit_area_m2)
        };
        let v_exit = q_out * (1.0 / (self.exit_discharge_coefficient * self.exit_area_m2));
        let p_cooler = p_din - v_exit * v_exit * (0.5 * rho);
        OilFlows { q_in, q_out, p_din, p_cooler }
    }

    /// `a = (C_d,in·A_ul/(C_d,out·A_iz))²`.
    fn area_ratio(&self) -> f64 {
        (self.entry_discharge_coefficient * self.entry_area_m2 / (self.exit_discharge_coefficient * self.exit_area_m2))
            .powi(2)
    }

    /// Static filling at sump gauge pressure `p_y` and rotor speed `omega` (both flows turbulent
    /// and positive; clamped to [0, p_max]).
    pub fn static_filling(&self, sump: &SumpParams, rho: f64, d: f64, p_y: f64, omega: f64) -> f64 {
        let a = self.area_ratio();
        let k = self.dynamic_pressure_coefficient * rho * (d / 2.0).powi(2);
        let lb = sump.base_area();
        let rg = rho * G;
        let num = a * (p_y + rg * (sump.full_level() - sump.rotor_inlet_height_m)) + p_y
            - rg * (sump.rotor_inlet_height_m - sump.return_height_m);
        let den = k * omega * omega + a * rg * self.circuit_volume_m3 / lb;
        if den <= 0.0 {
            return self.max_filling(sump);
        }
        (num / den).clamp(0.0, self.max_filling(sump))
    }

    /// Static sump gauge pressure that holds filling `p` at rotor speed `omega`.
    pub fn static_sump_pressure(&self, sump: &SumpParams, rho: f64, d: f64, p: f64, omega: f64) -> f64 {
        let a = self.area_ratio();
        let k = self.dynamic_pressure_coefficient * rho * (d / 2.0).powi(2);
        let rg = rho * G;
        let h = sump.full_level() - p * self.circuit_volume_m3 / sump.base_area();
        (k * omega * omega * p + rg * (sump.rotor_inlet_height_m - sump.return_height_m)
            - a * rg * (h - sump.rotor_inlet_height_m))
            / (1.0 + a)
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn static_maps_are_inverse_and_balance_the_flows() {
        let (mut c, s) = (crate::scenario::Scenario::default().circuit, crate::scenario::Scenario::default().sump);
        // The paper's c_din (the default is derived, docs/physics.md §5a).
        c.dynamic_pressure_coefficient = 15.0;
        for &(p, w) in &[(0.3, 40.0), (0.7, 67.8), (1.0, 67.8)] {
            let py = c.static_sump_pressure(&s, 850.0, 0.32, p, w);
            assert!((c.static_filling(&s, 850.0, 0.32, py, w) - p).abs() < 1e-12);
            let h = s.full_level() - p * c.circuit_volume_m3 / s.base_area();
            let f = c.flows(&s, 850.0, 0.32, p, h, py, w);
            assert!((f.q_in - f.q_out).abs() < 1e-12 * f.q_in, "{} {}", f.q_in, f.q_out);
        }
        // docs/physics.md §5: c_din = 15 makes p_y ≈ 2 bar hold p = 1 at 67.8 rad/s.
        let py = c.static_sump_pressure(&s, 850.0, 0.32, 1.0, 67.8);
        assert!((py - 2e5).abs() < 0.05e5, "{py}");
    }
}
