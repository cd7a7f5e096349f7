//! How long the retarder holds a power before the control unit derates it (docs/chain.md,
//! "The retarding chart"): the chart's horizons.
//!
//! With the retarder delivering a constant power `P` and the other brakes putting `Q` into
//! the coolant (the engine brake's coolant share), the two heat lumps of the full level
//! (docs/physics.md §7, docs/brakes.md) follow
//!
//! ```text
//! C_cool·dT_cool/dt = Q_in + Q + P_eng − s(T_cool)·UA·(T_cool − T_amb)
//! C_oil ·dT_oil /dt = P − UA_hx·(T_oil − T_cool)          (with the oil lump)
//! ```
//! with `Q_in = Q_hx = UA_hx·(T_oil − T_cool)` through the oil lump, `Q_in = P` without one
//! (the paper's perfect exchanger, and a water retarder). A power is **held for D** when, from
//! the scenario's initial temperatures, neither the coolant reaches its derating start nor the
//! oil its protection start within D; **sustained** when neither does in the steady state. The
//! largest such power at most the brake's capacity is found by bisection (the condition only
//! gets harder as P grows: every temperature rises with P).

use super::super::thermal::{OilProtection, RetarderOilParams, ThermalParams, ZERO_C_K};
use crate::scenario::Scenario;

/// The chart's middle horizon [s].
pub const ONE_MINUTE_S: f64 = 60.0;

/// The transient's longest step [s].
const MAX_STEP_S: f64 = 0.1;

/// Bisection steps on the power: 2⁻⁴⁰ of the capacity.
const BISECTION_STEPS: usize = 40;

/// The heat path from the retarder to the air, and where each lump starts derating.
#[derive(Debug, Clone, Copy)]
pub struct HeatPath {
    thermal: ThermalParams,
    oil: Option<(RetarderOilParams, OilProtection)>,
    /// Initial coolant temperature [K].
    coolant0_k: f64,
}

impl HeatPath {
    /// The scenario's heat path (its oil lump when it has one).
    pub fn of(sc: &Scenario) -> Self {
        HeatPath {
            thermal: sc.thermal,
            oil: sc.retarder_oil.lumped.then_some((sc.retarder_oil, sc.control.oil_protection)),
            coolant0_k: sc.initial.coolant_temperature_c + ZERO_C_K,
        }
    }

    /// The coolant's derating start [K].
    fn coolant_limit_k(&self) -> f64 {
        self.thermal.derate_start_c + ZERO_C_K
    }

    /// The largest retarder power at most `cap` [W] held without derating for `duration` [s]
    /// (`None`: for ever), with `other` [W] of other heat into the coolant.
    pub fn held_power(&self, cap: f64, other: f64, duration: Option<f64>) -> f64 {
        let held = |p: f64| match duration {
            None => self.held_for_ever(p, other),
            Some(d) => self.held_for(p, other, d),
        };
        if cap <= 0.0 || held(cap) {
            return cap.max(0.0);
        }
        if !held(0.0) {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0, cap);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if held(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// Whether the steady state of retarder power `p` and other heat `q` stays below both
    /// derating starts: the radiator rejects `p + q + P_eng` at most at the coolant's start,
    /// and the oil, `p/UA_hx` above the coolant, at most at its own.
    fn held_for_ever(&self, p: f64, q: f64) -> bool {
        let th = &self.thermal;
        let load = p + q + th.engine_heat_w;
        if th.radiator_heat(self.coolant_limit_k()) < load {
            return false;
        }
        let Some((oil, protection)) = &self.oil else { return true };
        // The coolant's steady temperature: the radiator's heat rises with it (bisection
        // between the air and the derating start, where the radiator takes the load).
        let (mut lo, mut hi) = (th.ambient_temperature_c + ZERO_C_K, self.coolant_limit_k());
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if th.radiator_heat(mid) < load {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi + p / oil.exchanger_conductance_w_k <= protection.start_c + ZERO_C_K
    }

    /// Whether retarder power `p` and other heat `q`, from the initial temperatures, keep
    /// both lumps below their derating starts for `d` seconds (classical Runge–Kutta, a step
    /// of at most 0.1 s and half the lumps' shortest time constant, with the temperatures
    /// checked after every step).
    fn held_for(&self, p: f64, q: f64, d: f64) -> bool {
        let limit_oil = self.oil.map(|(_, pr)| pr.start_c + ZERO_C_K);
        let within = |l: &Lumps| l.coolant_k <= self.coolant_limit_k() && limit_oil.is_none_or(|lim| l.oil_k <= lim);
        let mut lumps = Lumps::start(self);
        if !within(&lumps) {
            return false;
        }
        let steps = (d / lumps.max_step_s()).ceil().max(1.0) as usize;
        let h = d / steps as f64;
        for _ in 0..steps {
            lumps.step(p, q, h);
            if !within(&lumps) {
                return false;
            }
        }
        true
    }
}

/// The heat path's state in a transient under the control unit's derating (`retarder wss`):
/// the coolant and the oil from the initial temperatures.
#[derive(Debug, Clone, Copy)]
pub struct Lumps {
    path: HeatPath,
    /// Coolant temperature [K].
    pub coolant_k: f64,
    /// Oil temperature [K] (the coolant's without an oil lump).
    pub oil_k: f64,
}

impl Lumps {
    /// The lumps at the initial temperatures of `path`.
    pub fn start(path: &HeatPath) -> Self {
        let oil0 = path.oil.map_or(path.coolant0_k, |(o, _)| o.initial_temperature_c + ZERO_C_K);
        Lumps { path: *path, coolant_k: path.coolant0_k, oil_k: oil0 }
    }

    /// The control unit's ceiling factor now, `min(f(T_cool), f_oil(T_oil))` [-].
    pub fn factor(&self) -> f64 {
        let f = self.path.thermal.derate_factor(self.coolant_k);
        match &self.path.oil {
            Some((_, protection)) => f.min(protection.factor(self.oil_k)),
            None => f,
        }
    }

    /// The largest step that keeps the classical Runge–Kutta step accurate: 0.1 s and half the
    /// lumps' shortest time constant [s].
    pub fn max_step_s(&self) -> f64 {
        let th = &self.path.thermal;
        let tau_oil =
            self.path.oil.as_ref().map_or(f64::INFINITY, |(o, _)| o.heat_capacity_j_k / o.exchanger_conductance_w_k);
        MAX_STEP_S.min(0.5 * (th.coolant_heat_capacity_j_k / th.radiator_conductance_w_k).min(tau_oil))
    }

    /// Advances by `h` s with retarder power `p` and other heat `q` into the coolant, both held
    /// (classical Runge–Kutta).
    pub fn step(&mut self, p: f64, q: f64, h: f64) {
        let th = self.path.thermal;
        let c_cool = th.coolant_heat_capacity_j_k;
        let oil = self.path.oil;
        let rate = |x: [f64; 2]| -> [f64; 2] {
            let [t_cool, t_oil] = x;
            match &oil {
                None => [(p + q + th.engine_heat_w - th.radiator_heat(t_cool)) / c_cool, 0.0],
                Some((o, _)) => {
                    let hx = o.exchanger_heat(t_oil, t_cool);
                    [(hx + q + th.engine_heat_w - th.radiator_heat(t_cool)) / c_cool, (p - hx) / o.heat_capacity_j_k]
                }
            }
        };
        let add = |x: [f64; 2], k: [f64; 2], s: f64| [x[0] + s * k[0], x[1] + s * k[1]];
        let x = [self.coolant_k, self.oil_k];
        let k1 = rate(x);
        let k2 = rate(add(x, k1, 0.5 * h));
        let k3 = rate(add(x, k2, 0.5 * h));
        let k4 = rate(add(x, k3, h));
        self.coolant_k = x[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
        self.oil_k =
            if oil.is_some() { x[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]) } else { self.coolant_k };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default scenario without a thermostat: the radiator is `UA·(T − T_amb)`, so the
    /// coolant's response to a constant load is one exponential.
    fn linear() -> Scenario {
        let mut sc = Scenario::default();
        sc.thermal.thermostat = false;
        sc
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn sustained_without_oil_is_what_the_radiator_takes_at_the_derating_start() {
        let sc = linear();
        let th = sc.thermal;
        let path = HeatPath::of(&sc);
        // UA·(T_derate − T_amb) − P_eng − Q, with Q = 30 kW of engine-brake heat.
        let expected = th.radiator_conductance_w_k * (th.derate_start_c - th.ambient_temperature_c) - th.engine_heat_w;
        assert!(close(path.held_power(1e7, 0.0, None), expected, 1e-9));
        assert!(close(path.held_power(1e7, 30e3, None), expected - 30e3, 1e-9));
        // The capacity caps it.
        assert_eq!(path.held_power(100e3, 0.0, None), 100e3);
        // The default's thermostat is open at the derating start: the same figure.
        assert!(close(HeatPath::of(&Scenario::default()).held_power(1e7, 0.0, None), th.sustained_power_w(), 1e-9));
    }

    #[test]
    fn one_minute_without_oil_is_the_exponential_reaching_the_derating_start() {
        let sc = linear();
        let th = sc.thermal;
        // T(t) = T_eq + (T0 − T_eq)·e^(−t/τ), τ = C/UA, T_eq = T_amb + (P + P_eng)/UA; held
        // for 60 s while T(60) ≤ T_derate: T_eq = (T_derate − T0·e)/(1 − e), e = e^(−60/τ).
        let ua = th.radiator_conductance_w_k;
        let e = (-ONE_MINUTE_S * ua / th.coolant_heat_capacity_j_k).exp();
        let t_eq = (th.derate_start_c - sc.initial.coolant_temperature_c * e) / (1.0 - e);
        let expected = ua * (t_eq - th.ambient_temperature_c) - th.engine_heat_w;
        let got = HeatPath::of(&sc).held_power(1e8, 0.0, Some(ONE_MINUTE_S));
        assert!(close(got, expected, 1e-6), "{got} against {expected}");
        // More than the sustained power: the coolant's capacity buys the first minute (from
        // 85 °C, τ = 67 s: T_eq ≈ 100 °C against 94 °C, about 9 % more).
        assert!(got > HeatPath::of(&sc).held_power(1e8, 0.0, None) * 1.08);
    }

    #[test]
    fn the_oil_lump_limits_the_sustained_power_by_its_exchanger() {
        let mut sc = linear();
        sc.retarder_oil = RetarderOilParams {
            lumped: true,
            heat_capacity_j_k: 60e3,
            exchanger_conductance_w_k: 5e3,
            initial_temperature_c: sc.initial.coolant_temperature_c,
        };
        let th = sc.thermal;
        let (ua, hx) = (th.radiator_conductance_w_k, 5e3);
        // Steady: T_cool = T_amb + (P + P_eng)/UA, T_oil = T_cool + P/UA_hx ≤ T_start:
        // P = (T_start − T_amb − P_eng/UA)/(1/UA + 1/UA_hx), below the coolant's own limit.
        let t_start = sc.control.oil_protection.start_c;
        let expected = (t_start - th.ambient_temperature_c - th.engine_heat_w / ua) / (1.0 / ua + 1.0 / hx);
        let coolant_only = ua * (th.derate_start_c - th.ambient_temperature_c) - th.engine_heat_w;
        assert!(expected < coolant_only);
        let path = HeatPath::of(&sc);
        assert!(close(path.held_power(1e8, 0.0, None), expected, 1e-9));
        // The first minute: the oil (τ = 12 s) heats long before the coolant; held power
        // between the sustained and the short oil-only bound: the oil alone, its exchanger
        // to a coolant fixed at T0, would hold UA_hx·(T_start − T0)/(1 − e^(−60/τ)).
        let one = path.held_power(1e8, 0.0, Some(ONE_MINUTE_S));
        let t0 = sc.initial.coolant_temperature_c;
        let oil_only = hx * (t_start - t0) / (1.0 - (-ONE_MINUTE_S * hx / 60e3).exp());
        assert!(one > expected && one < oil_only, "{one} between {expected} and {oil_only}");
    }
}
