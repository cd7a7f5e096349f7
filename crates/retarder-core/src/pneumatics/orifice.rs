//! Compressible flow through an orifice (docs/physics.md §4, paper eqs 20–21).
//!
//! ```text
//! ṁ = C_f·A·P_u/√T·ψ(r),   r = P_d/P_u ∈ [0, 1]
//! ψ(r) = C_1                                          r ≤ P_cr          (choked)
//! ψ(r) = C_2·r^(1/k)·√(1 − r^((k−1)/k))              P_cr < r ≤ r_lam
//! ψ(r) = ψ(r_lam)·(1 − r)/(1 − r_lam)                 r > r_lam         (laminar regularisation)
//! C_1 = √(k/R·(2/(k+1))^((k+1)/(k−1))),  C_2 = √(2k/(R(k−1))),  P_cr = (2/(k+1))^(k/(k−1))
//! ```
//! Flow reverses when `P_d > P_u`. ψ is continuous with a continuous derivative at P_cr (the
//! unchoked branch has its maximum there, equal to C_1); the laminar branch (docs/physics.md §4
//! **Decision**, as in Simscape's gas orifices) keeps the derivative finite at zero pressure
//! difference, where the turbulent branch's slope is infinite.

use crate::real::{c, Real};
use serde::Serialize;

/// Air properties (`pneumatic.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Air {
    /// Specific gas constant R [J/(kg K)] (`pneumatic.gas_constant_j_kg_k`).
    pub gas_constant_j_kg_k: f64,
    /// Heat capacity ratio k [-] (`pneumatic.heat_capacity_ratio`).
    pub heat_capacity_ratio: f64,
    /// Supply (and ambient) air temperature T_s [K] (`pneumatic.air_temperature_k`).
    pub temperature_k: f64,
    /// Pressure ratio above which the flow is linear in (1 − r) (`pneumatic.laminar_ratio`).
    pub laminar_ratio: f64,
}

impl Air {
    /// C_1 [√K·s/m] of eq 21.
    pub fn c1(&self) -> f64 {
        let (k, r) = (self.heat_capacity_ratio, self.gas_constant_j_kg_k);
        (k / r * (2.0 / (k + 1.0)).powf((k + 1.0) / (k - 1.0))).sqrt()
    }

    /// C_2 [√K·s/m] of eq 21.
    pub fn c2(&self) -> f64 {
        let (k, r) = (self.heat_capacity_ratio, self.gas_constant_j_kg_k);
        (2.0 * k / (r * (k - 1.0))).sqrt()
    }

    /// Critical pressure ratio P_cr of eq 21.
    pub fn p_cr(&self) -> f64 {
        let k = self.heat_capacity_ratio;
        (2.0 / (k + 1.0)).powf(k / (k - 1.0))
    }

    /// The flow law with its constants computed once (what a simulation evaluates).
    pub fn flow_law(&self) -> FlowLaw {
        let k = self.heat_capacity_ratio;
        let rl = self.laminar_ratio;
        let c2 = self.c2();
        let psi_l = c2 * rl.powf(1.0 / k) * (1.0 - rl.powf((k - 1.0) / k)).sqrt();
        FlowLaw {
            inv_k: 1.0 / k,
            c1: self.c1(),
            c2,
            // r ≤ P_cr  ⇔  r^((k−1)/k) ≤ 2/(k + 1): the test costs no extra power.
            choked_power: 2.0 / (k + 1.0),
            laminar_ratio: rl,
            laminar_slope: psi_l / (1.0 - rl),
        }
    }

    /// The flow function ψ(r) for `r ∈ [0, 1]` (see [`FlowLaw::psi`]).
    pub fn psi<D: Real>(&self, r: D) -> D {
        self.flow_law().psi(r)
    }

    /// Mass flow [kg/s] from side 1 to side 2 (see [`FlowLaw::mass_flow`]).
    pub fn mass_flow<D: Real>(&self, cf_area: D, p1: D, t1: D, p2: D, t2: D) -> D {
        self.flow_law().mass_flow(cf_area, p1, t1, p2, t2)
    }

    /// Mass flow at the supply temperature on both sides (see [`FlowLaw::mass_flow`]).
    pub fn mass_flow_at_supply_temperature<D: Real>(&self, cf_area: D, p1: D, p2: D) -> D {
        let t = c(self.temperature_k);
        self.mass_flow(cf_area, p1, t, p2, t)
    }
}

/// The orifice law of eqs 20–21 with the constants of an [`Air`] computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowLaw {
    inv_k: f64,
    c1: f64,
    c2: f64,
    /// `2/(k + 1) = P_cr^((k−1)/k)`.
    choked_power: f64,
    laminar_ratio: f64,
    /// `ψ(r_lam)/(1 − r_lam)`.
    laminar_slope: f64,
}

impl FlowLaw {
    /// The flow function ψ(r) for `r ∈ [0, 1]`: one power, `r^((k−1)/k) = r/r^(1/k)`.
    pub fn psi<D: Real>(&self, r: D) -> D {
        if r.re() > self.laminar_ratio {
            return (c::<D>(1.0) - r) * self.laminar_slope;
        }
        if r.re() <= 0.0 {
            return c(self.c1);
        }
        let q = r.powf(self.inv_k);
        let s = r / q;
        if s.re() <= self.choked_power {
            c(self.c1)
        } else {
            q * (c::<D>(1.0) - s).sqrt() * self.c2
        }
    }

    /// Mass flow [kg/s] from side 1 to side 2 (absolute pressures [Pa], temperatures [K])
    /// through effective area `cf·area` [m²]; negative when the flow goes from 2 to 1. The
    /// upstream side's temperature sets the flow.
    pub fn mass_flow<D: Real>(&self, cf_area: D, p1: D, t1: D, p2: D, t2: D) -> D {
        if p1.re() >= p2.re() {
            if p1.re() <= 0.0 {
                return c(0.0);
            }
            cf_area * p1 * self.psi(p2 / p1) / t1.sqrt()
        } else {
            -(cf_area * p2 * self.psi(p1 / p2) / t2.sqrt())
        }
    }
}

#[cfg(test)]
mod tests {
    use num_dual::Dual64;

    fn d(p: f64) -> Dual64 {
        Dual64::new(p, 1.0)
    }

    #[test]
    fn constants_for_air() {
        let a = crate::scenario::Scenario::default().air;
        assert!((a.c1() - 0.040415).abs() < 5e-7, "{}", a.c1());
        assert!((a.c2() - 0.156160).abs() < 5e-7, "{}", a.c2());
        assert!((a.p_cr() - 0.528282).abs() < 5e-7, "{}", a.p_cr());
    }

    #[test]
    fn flow_and_slope_are_continuous_at_the_critical_ratio() {
        let a = crate::scenario::Scenario::default().air;
        let (pu, eps) = (5e5, 1e-7);
        let pd = a.p_cr() * pu;
        let below = a.mass_flow_at_supply_temperature(Dual64::from_re(1e-5), Dual64::from_re(pu), d(pd * (1.0 - eps)));
        let above = a.mass_flow_at_supply_temperature(Dual64::from_re(1e-5), Dual64::from_re(pu), d(pd * (1.0 + eps)));
        assert!((below.re - above.re).abs() / below.re < 1e-9);
        // dṁ/dP_d: zero on the choked side, and → 0 from the unchoked side (maximum of ψ).
        assert_eq!(below.eps, 0.0);
        let scale = below.re / pu;
        assert!(above.eps.abs() / scale < 1e-3, "slope above P_cr {}", above.eps);
    }

    #[test]
    fn zero_flow_and_finite_slope_at_equal_pressures() {
        let a = crate::scenario::Scenario::default().air;
        let f = a.mass_flow_at_supply_temperature(Dual64::from_re(1e-5), Dual64::from_re(3e5), d(3e5));
        assert_eq!(f.re, 0.0);
        assert!(f.eps.is_finite() && f.eps < 0.0);
    }

    #[test]
    fn flow_reverses_and_is_monotone_in_downstream_pressure() {
        let a = crate::scenario::Scenario::default().air;
        let f = |p2: f64| a.mass_flow_at_supply_temperature(1e-5, 4e5, p2);
        assert!((f(6e5) + a.mass_flow_at_supply_temperature(1e-5, 6e5, 4e5)).abs() < 1e-18);
        let mut last = f64::INFINITY;
        for i in 0..=400 {
            let p2 = 1e5 + i as f64 * 2e3;
            let v = f(p2);
            assert!(v <= last, "not monotone at {p2}: {v} after {last}");
            last = v;
        }
        assert!(f(9e5) < 0.0);
    }
}
