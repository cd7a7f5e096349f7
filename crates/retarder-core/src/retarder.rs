//! The hydrodynamic retarder's torque law (docs/physics.md §2, paper eqs 2 and 11).
//!
//! ```text
//! T_ret = λ(p)·ρ_oil·ω_p·|ω_p|·D⁵,     λ(p) = λ_0 + λ_1·p   (or a table),   p ∈ [0, 1]
//! ```
//! `ω·|ω|` instead of `ω²` keeps the torque opposing the rotation in both directions.
//! The plant has no torque limit; the control unit keeps `T ≤ min(T_max, P_max/ω)` by
//! limiting its command ([`RetarderParams::filling_limit`]).

use serde::Serialize;

/// The power coefficient's dependence on the filling, `λ(p)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LambdaLaw {
    /// `λ = λ_0 + λ_1·p` (paper eq 11: λ_0 = 0.025, λ_1 = 0.28).
    Linear {
        /// λ at empty circuit [-].
        lambda0: f64,
        /// dλ/dp [-].
        lambda1: f64,
    },
    /// Linear interpolation in a table of `(p, λ)`, strictly increasing in both.
    Table {
        /// Fillings [-], strictly increasing, from 0 to 1.
        filling: Vec<f64>,
        /// λ at each filling [-], strictly increasing.
        lambda: Vec<f64>,
    },
}

impl LambdaLaw {
    /// `λ(p)` for `p ∈ [0, 1]` (clamped).
    pub fn lambda(&self, p: f64) -> f64 {
        let p = p.clamp(0.0, 1.0);
        match self {
            LambdaLaw::Linear { lambda0, lambda1 } => lambda0 + lambda1 * p,
            LambdaLaw::Table { filling, lambda } => interp(filling, lambda, p),
        }
    }

    /// `λ(p)` for any number type (the table's interval chosen at the value of `p`).
    pub fn lambda_of<D: crate::real::Real>(&self, p: D) -> D {
        let pr = p.re();
        match self {
            LambdaLaw::Linear { lambda0, lambda1 } => {
                if pr <= 0.0 {
                    D::from(*lambda0)
                } else if pr >= 1.0 {
                    D::from(lambda0 + lambda1)
                } else {
                    p * *lambda1 + *lambda0
                }
            }
            LambdaLaw::Table { filling, lambda } => {
                if pr <= filling[0] || pr >= filling[filling.len() - 1] {
                    D::from(interp(filling, lambda, pr))
                } else {
                    let i = interval(filling, pr);
                    let slope = (lambda[i + 1] - lambda[i]) / (filling[i + 1] - filling[i]);
                    (p - filling[i]) * slope + lambda[i]
                }
            }
        }
    }

    /// `dλ/dp` at `p` [-] (the table's slope in the interval holding p).
    pub fn dlambda_dp(&self, p: f64) -> f64 {
        match self {
            LambdaLaw::Linear { lambda1, .. } => *lambda1,
            LambdaLaw::Table { filling, lambda } => {
                let i = interval(filling, p.clamp(0.0, 1.0));
                (lambda[i + 1] - lambda[i]) / (filling[i + 1] - filling[i])
            }
        }
    }

    /// The filling whose λ equals `target`, clamped to [0, 1] (inverse of a monotone law).
    pub fn filling_for_lambda(&self, target: f64) -> f64 {
        match self {
            LambdaLaw::Linear { lambda0, lambda1 } => ((target - lambda0) / lambda1).clamp(0.0, 1.0),
            LambdaLaw::Table { filling, lambda } => {
                if target <= lambda[0] {
                    return filling[0].max(0.0);
                }
                if target >= lambda[lambda.len() - 1] {
                    return 1.0;
                }
                interp(lambda, filling, target).clamp(0.0, 1.0)
            }
        }
    }
}

/// Index `i` of the interval `[xs[i], xs[i+1]]` that holds `x` (clamped to the ends).
fn interval(xs: &[f64], x: f64) -> usize {
    let n = xs.len();
    match xs.partition_point(|&v| v <= x) {
        0 => 0,
        k if k >= n => n - 2,
        k => k - 1,
    }
}

/// Linear interpolation in a strictly increasing table, constant beyond the ends.
pub(crate) fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[xs.len() - 1] {
        return ys[ys.len() - 1];
    }
    let i = interval(xs, x);
    let w = (x - xs[i]) / (xs[i + 1] - xs[i]);
    ys[i] + w * (ys[i + 1] - ys[i])
}

/// Where the retarder sits in the driveline (`retarder.mounting`, docs/brakes.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
#[serde(tag = "mounting", rename_all = "snake_case")]
pub enum Mounting {
    /// On the propeller shaft, behind the gearbox (the paper's): the rotor turns at ω_p in
    /// every gear and in neutral.
    #[default]
    Secondary,
    /// On the gearbox input, at engine speed through a step-up gear: the rotor turns at
    /// `G·s·ω_p`, its torque reaches the propeller shaft multiplied by `G·s`, and it cannot
    /// brake with the driveline open (neutral).
    Primary {
        /// Rotor speed per engine speed s [-] (`retarder.step_up_ratio`).
        step_up_ratio: f64,
    },
}

/// The retarder's working fluid (`retarder.fluid`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Fluid {
    /// Oil, cooled through an oil-to-coolant heat exchanger (the paper's).
    #[default]
    Oil,
    /// The engine's coolant itself (a water retarder): its heat enters the coolant at once,
    /// no exchanger between.
    Coolant,
}

/// Parameters of one hydrodynamic retarder (docs/physics.md §2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RetarderParams {
    /// Rotor profile diameter D [m] (`retarder.rotor_diameter_m`).
    pub rotor_diameter_m: f64,
    /// Oil density ρ_oil [kg/m³] (`retarder.oil_density_kg_m3`).
    pub oil_density_kg_m3: f64,
    /// Power coefficient law λ(p) (`retarder.lambda0`, `.lambda1` or `.lambda_table`).
    pub lambda: LambdaLaw,
    /// Rated (maximum) braking torque the control unit allows [N m] (`retarder.max_torque_nm`).
    pub max_torque_nm: f64,
    /// Maximum braking power the control unit allows [W]; infinite when not given
    /// (`retarder.max_power_w`).
    pub max_power_w: f64,
    /// Where it sits: on the propeller shaft or the gearbox input (`retarder.mounting`).
    pub mounting: Mounting,
    /// Its working fluid (`retarder.fluid`).
    pub fluid: Fluid,
}

impl RetarderParams {
    /// Rotor speed per propeller-shaft speed k [-] with the engaged gear's ratio `gear_ratio`
    /// (`None`: neutral): 1 on the propeller shaft, `G·s` on the gearbox input (0 in neutral).
    /// The rotor turns at `k·ω_p`; its torque reaches the propeller shaft as `k·T`.
    pub fn rotor_ratio(&self, gear_ratio: Option<f64>) -> f64 {
        match self.mounting {
            Mounting::Secondary => 1.0,
            Mounting::Primary { step_up_ratio } => gear_ratio.map_or(0.0, |g| g * step_up_ratio),
        }
    }

    /// The paper's smaller brake, D = 0.250 m rated 2000 N m, with this brake's other
    /// parameters (of the paper's brake: `Scenario::default().retarder.paper_small()`).
    pub fn paper_small(&self) -> Self {
        Self { rotor_diameter_m: 0.25, max_torque_nm: 2000.0, ..self.clone() }
    }

    /// `ρ_oil·D⁵` [kg m²], the torque per unit λ and ω².
    pub fn torque_scale(&self) -> f64 {
        self.oil_density_kg_m3 * self.rotor_diameter_m.powi(5)
    }

    /// Braking torque `T_ret = λ(p)·ρ·ω|ω|·D⁵` [N m] at filling `p` and rotor speed `omega`
    /// [rad/s] (paper eq 2); positive opposes a positive rotation.
    pub fn torque(&self, filling: f64, omega: f64) -> f64 {
        self.lambda.lambda(filling) * self.torque_scale() * omega * omega.abs()
    }

    /// [`Self::torque`] for any number type.
    pub fn torque_of<D: crate::real::Real>(&self, filling: D, omega: D) -> D {
        let w_abs = if omega.re() < 0.0 { -omega } else { omega };
        self.lambda.lambda_of(filling) * omega * w_abs * self.torque_scale()
    }

    /// Torque limit of the control unit at rotor speed `omega`: `min(T_max, P_max/|ω|)` [N m].
    pub fn torque_limit(&self, omega: f64) -> f64 {
        let w = omega.abs();
        if w > 0.0 {
            self.max_torque_nm.min(self.max_power_w / w)
        } else {
            self.max_torque_nm
        }
    }

    /// Largest filling the control unit allows at `omega`, so that `T_ret ≤ torque_limit`
    /// (docs/physics.md §6). Zero if even the empty brake exceeds the limit (its λ_0 torque cannot
    /// be removed by the command).
    pub fn filling_limit(&self, omega: f64) -> f64 {
        let w2 = omega * omega;
        if w2 == 0.0 {
            return 1.0;
        }
        let lambda_max = self.torque_limit(omega) / (self.torque_scale() * w2);
        self.lambda.filling_for_lambda(lambda_max)
    }

    /// The filling the control unit lets through for a demand `demand` ∈ [0, 1] at rotor speed
    /// `omega`, and its torque: `p = min(demand, filling_limit(ω))`, `T_ret = torque(p, ω)`
    /// (docs/physics.md §6). The limit is solved for only when the demand's own torque exceeds
    /// `T_max` or `P_max/|ω|` (tested as `|T|·|ω| > P_max`, without a division); below both,
    /// `p` is the demand.
    pub fn limited(&self, demand: f64, omega: f64) -> (f64, f64) {
        let t = self.torque(demand, omega);
        let t_abs = t.abs();
        if t_abs <= self.max_torque_nm && t_abs * omega.abs() <= self.max_power_w {
            return (demand, t);
        }
        let p = demand.min(self.filling_limit(omega));
        (p, self.torque(p, omega))
    }

    /// Rotor speed [rad/s] at which the full brake reaches a torque `torque_nm` (the paper's ω_N
    /// solves `λ(p_N)·ρ·ω_N²·D⁵ = T_N`, docs/physics.md §3).
    pub fn speed_for_torque(&self, filling: f64, torque_nm: f64) -> f64 {
        (torque_nm / (self.lambda.lambda(filling) * self.torque_scale())).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn nominal_speed_of_the_large_brake() {
        // T = 0.305·850·0.32⁵·ω² = 4000 → ω = sqrt(4000/(0.305·850·0.0033554432)) = 67.80 rad/s
        // (docs/physics.md §5 quotes 67.8 rad/s for this brake).
        let r = crate::scenario::Scenario::default().retarder;
        let w = r.speed_for_torque(1.0, 4000.0);
        assert_relative_eq!(w, 67.8, epsilon = 0.05);
        assert_relative_eq!(r.torque(1.0, w), 4000.0, max_relative = 1e-12);
    }

    #[test]
    fn filling_limit_keeps_torque_at_the_limit() {
        let r = RetarderParams { max_power_w: 200e3, ..crate::scenario::Scenario::default().retarder };
        for &w in &[40.0, 60.0, 80.0, 120.0] {
            let p = r.filling_limit(w);
            let t = r.torque(p, w);
            let lim = r.torque_limit(w);
            if p > 0.0 && p < 1.0 {
                assert_relative_eq!(t, lim, max_relative = 1e-12);
            } else {
                assert!(t <= lim + 1e-9 || p == 0.0, "w={w} p={p} t={t} lim={lim}");
            }
        }
        // At 40 rad/s the full brake gives 0.305·2.852·1600 = 1392 N m < 4000: no limit.
        assert_eq!(r.filling_limit(40.0), 1.0);
    }

    #[test]
    fn limited_filling_is_the_demand_capped_by_the_filling_limit() {
        // Both limits active in turn: T_max = 4000 N m at low speed, P_max = 200 kW above
        // ω = 200e3/4000 = 50 rad/s; the full brake reaches 4000 N m at 67.8 rad/s.
        let r = RetarderParams { max_power_w: 200e3, ..crate::scenario::Scenario::default().retarder };
        for &w in &[0.0, 20.0, 40.0, 55.0, 67.0, 70.0, 90.0, 150.0, -80.0] {
            for &d in &[0.0, 0.1, 0.35, 0.6, 0.9, 1.0] {
                let (p, t) = r.limited(d, w);
                let expected = d.min(r.filling_limit(w));
                assert_relative_eq!(p, expected, max_relative = 1e-12);
                assert_relative_eq!(t, r.torque(expected, w), max_relative = 1e-12);
                assert!(t.abs() <= r.torque_limit(w) * (1.0 + 1e-12) || p == 0.0, "w={w} d={d}: {t}");
            }
        }
    }

    #[test]
    fn table_law_matches_linear_law_on_its_nodes() {
        let lin = LambdaLaw::Linear { lambda0: 0.025, lambda1: 0.28 };
        let tab = LambdaLaw::Table { filling: vec![0.0, 0.5, 1.0], lambda: vec![0.025, 0.165, 0.305] };
        for &p in &[0.0, 0.1, 0.5, 0.77, 1.0] {
            assert_relative_eq!(lin.lambda(p), tab.lambda(p), max_relative = 1e-12);
            assert_relative_eq!(tab.filling_for_lambda(tab.lambda(p)), p, epsilon = 1e-12);
        }
    }
}
