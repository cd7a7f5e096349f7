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
use crate::real::{c, Real};
use serde::Serialize;

/// The polytropic coefficients of eq 18 and the heat exchange with the walls.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChamberCoefficients {
    /// α_in, for air flowing in through the supply port.
    pub alpha_in: f64,
    /// α_out, for air flowing out through the exhaust port.
    pub alpha_out: f64,
    /// α for the volume change.
    pub alpha_volume: f64,
    /// Heat conductance between the chamber air and its walls hA_w [W/K]
    /// (`pneumatic.wall_heat_conductance_w_k`; 0: no exchange).
    pub wall_conductance_w_k: f64,
    /// Wall temperature T_w [K] (`pneumatic.wall_temperature_k`).
    pub wall_temperature_k: f64,
}

impl ChamberCoefficients {
    /// Heat from the walls into the air at chamber temperature `t_c`, `Q̇_w = hA_w·(T_w − T_c)` [W].
    pub fn wall_heat<D: Real>(&self, t_c: D) -> D {
        (c::<D>(self.wall_temperature_k) - t_c) * self.wall_conductance_w_k
    }
}

/// The wall heat's share of dP/dt: the chamber's internal energy `P·V/(k − 1)` gains `Q̇_w`,
/// so `dP/dt += (k − 1)·Q̇_w/V` [Pa/s].
pub fn wall_rate<D: Real>(air: &Air, heat_w: D, volume: D) -> D {
    heat_w * (air.heat_capacity_ratio - 1.0) / volume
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::{Dopri5, OdeSystem, SolverOptions};

    /// A closed chamber (no flow, fixed volume) whose air is 60 K warmer than its walls: with
    /// the wall term in eq 18 form the air temperature `T = P·V/(m·R)` relaxes to the walls'
    /// as `T_w + (T₀ − T_w)·e^(−t/τ)`, `τ = m·c_v/hA_w`, `c_v = R/(k − 1)`.
    struct Closed {
        air: Air,
        coef: ChamberCoefficients,
        v: f64,
        m: f64,
    }
    impl OdeSystem<1> for Closed {
        fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            let t_c = y[0] * self.v / (self.m * self.air.gas_constant_j_kg_k);
            let none = Flow { mass_kg_s: 0.0, temperature_k: t_c };
            dy[0] = pressure_rate(&self.air, &self.coef, y[0], self.v, 0.0, none, none)
                + wall_rate(&self.air, self.coef.wall_heat(t_c), self.v);
        }
    }

    #[test]
    fn wall_heat_relaxes_the_air_to_the_wall_temperature() {
        let air = crate::scenario::Scenario::default().air;
        let coef = ChamberCoefficients {
            wall_conductance_w_k: 1.0,
            wall_temperature_k: 293.15,
            ..crate::scenario::Scenario::default().chamber
        };
        let (v, t0, p0) = (2.5e-3, 353.15, 2e5);
        let m = p0 * v / (air.gas_constant_j_kg_k * t0);
        let tau = m * air.gas_constant_j_kg_k / (air.heat_capacity_ratio - 1.0) / coef.wall_conductance_w_k;
        // 2.5 l at 2 bar and 353 K: τ = 3.5 s ("a few seconds").
        assert!((3.0..4.0).contains(&tau), "τ = {tau}");
        let sys = Closed { air, coef, v, m };
        let mut s = Dopri5::new(
            0.0,
            [p0],
            SolverOptions { rtol: 1e-10, atol: 1e-6, ..crate::scenario::Scenario::default().simulation.solver },
        );
        s.advance(&sys, 2.0 * tau, |_, _| {}).unwrap();
        let t_end = s.state()[0] * v / (m * air.gas_constant_j_kg_k);
        let exact = 293.15 + (t0 - 293.15) * (-2.0f64).exp();
        assert!((t_end - exact).abs() < 1e-6, "{t_end} vs {exact}");
    }
}
